"""Winter's targets on the grid: timing, speed scaling, per-foot forces."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sagittal.errors import ParameterError
from sagittal.reference.force_plate import load_winter_force_plate
from sagittal.reference.segment_reference import builtin_segment_reference
from sagittal.synthesis.targets import gait_timing, winter_targets


def test_default_timing_is_winters_stride() -> None:
    ref = builtin_segment_reference()
    t = gait_timing()
    assert t.stride_length_m == ref.stride_length_m and math.isclose(t.period_s, ref.period_s)
    assert math.isclose(t.double_support_s, (ref.right_toe_off_fraction - 0.5) * ref.period_s)


@pytest.mark.parametrize("speed", [0.8, 1.8])
def test_speed_scales_stride_and_cadence_by_its_square_root(speed: float) -> None:
    w, t = gait_timing(), gait_timing(speed)
    assert math.isclose(t.stride_length_m / t.period_s, speed)
    assert math.isclose(t.stride_length_m / w.stride_length_m, math.sqrt(speed / w.speed_m_s))


@pytest.mark.parametrize("bad", [0.1, 5.0, float("nan"), "fast", True])
def test_unreachable_speed_is_named(bad: object) -> None:
    with pytest.raises(ParameterError, match="speed"):
        gait_timing(bad)  # type: ignore[arg-type]


def test_both_feet_sum_to_the_plates_symmetric_total() -> None:
    timing = gait_timing()
    plate = load_winter_force_plate()
    t = np.linspace(0.0, timing.period_s, 97, endpoint=False)
    per_foot = winter_targets(timing, t).forces_bw
    hcr = plate.event_times("HCR")
    plate_period = float(hcr[1] - hcr[0])
    # Same data and interpolation; the targets' clock is the angle reference's period (0.9867 s),
    # the plate's own HCR → HCR is 0.987 s: 0.3 ms apart, 2 mBW where the force changes fastest.
    np.testing.assert_allclose(per_foot.sum(axis=0), plate.both_feet_bw(t * plate_period / timing.period_s),
                               atol=1e-9)
