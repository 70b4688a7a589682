"""How human a gait is: the centre of pressure under each foot over its own stance."""

from __future__ import annotations

import numpy as np

from sagittal.conventions import Side
from sagittal.synthesis.evaluation import cop_ahead_of_ankle, stride_series


def test_each_foot_has_its_own_stance_and_the_mirror_makes_them_alike(default_gait) -> None:  # type: ignore[no-untyped-def]
    series = stride_series(default_gait)
    right, left = (cop_ahead_of_ankle(default_gait, series, side) for side in (Side.RIGHT, Side.LEFT))
    for fraction, ahead in (right, left):
        assert np.all(np.diff(fraction) > 0.0) and fraction[0] < 0.01 and fraction[-1] > 0.98
        foot = default_gait.problem.model.body.right_leg.foot
        assert np.all((ahead >= -foot.heel_m - 1e-9) & (ahead <= foot.toe_m + 1e-9))  # on the sole
    # The left stance is the right one half a stride later (the unfolded stride is mirrored).
    np.testing.assert_allclose(np.interp(right[0], left[0], left[1]), right[1], atol=2e-3)
