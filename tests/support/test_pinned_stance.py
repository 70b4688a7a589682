"""A single support with the stance foot pinned flat: exact contact, exact derivatives."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.inverse.nominal_motion import nominal_motion
from sagittal.model.contact import constraint_drift, constraint_jacobian, constraint_residual
from sagittal.reference.segment_reference import builtin_segment_reference
from tests.support.pinned_stance import pinned_stance_motion


@pytest.fixture(scope="module")
def model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


def test_stance_foot_is_pinned_and_the_rest_follows_the_gait(model) -> None:
    gait = builtin_segment_reference()
    t = np.linspace(0.14, 0.46, 33)
    motion = nominal_motion(model, gait, t, base="winter_zmp")
    pinned = pinned_stance_motion(model, motion, ankle_x_m=0.25)
    c = pinned.contact
    assert c.kind == "flat" and c.reference[0] == 0.25
    S = np.asarray(model.kernels.SEGMENT_ANGLE_MAP)
    for i in range(len(pinned)):
        q, v, a = pinned.state(i)
        assert np.abs(constraint_residual(model, q, [c])).max() < 1e-14
        assert np.abs(constraint_jacobian(model, q, [c]) @ v).max() < 1e-13
        drift = constraint_jacobian(model, q, [c]) @ a + constraint_drift(model, q, v, [c])
        assert np.abs(drift).max() < 1e-11
    # Stance shank and thigh, trunk, swing leg and arms turn in space as the gait's.
    rows = [sg.conventions.FullSegment.RIGHT_SHANK, sg.conventions.FullSegment.RIGHT_THIGH,
            sg.conventions.FullSegment.TRUNK, sg.conventions.FullSegment.LEFT_THIGH,
            sg.conventions.FullSegment.LEFT_SHANK, sg.conventions.FullSegment.LEFT_FOOT]
    np.testing.assert_allclose(S[rows] @ pinned.q, S[rows] @ motion.q, atol=1e-12)
    np.testing.assert_allclose(S[sg.conventions.FullSegment.RIGHT_FOOT] @ pinned.q, 0.0, atol=1e-12)
    # Rates and accelerations are the exact derivatives.
    h = 1e-5
    plus, minus = (pinned_stance_motion(model, nominal_motion(model, gait, t + d, base="winter_zmp"),
                                        ankle_x_m=0.25) for d in (h, -h))
    np.testing.assert_allclose((plus.q - minus.q) / (2 * h), pinned.qd, atol=1e-6)
    np.testing.assert_allclose((plus.qd - minus.qd) / (2 * h), pinned.qdd, atol=2e-4)


def test_samples_outside_the_single_support_are_refused(model) -> None:
    motion = nominal_motion(model, builtin_segment_reference(), [0.02, 0.2], base="winter_zmp")
    with pytest.raises(sg.errors.ParameterError, match="right_support"):
        pinned_stance_motion(model, motion)
