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


def test_winters_trunk_repeats_every_half_stride_and_the_hips_follow_it() -> None:
    from sagittal.inverse.human import load_winter_kinematics, winter_joint_moments
    from sagittal.reference.joint_mapping import lab_to_model_segment_angle
    from sagittal.synthesis.targets import winter_trunk

    s = np.linspace(0.0, 1.0, 37, endpoint=False)
    np.testing.assert_allclose(winter_trunk(s + 0.5), winter_trunk(s), atol=1e-12)
    human = winter_joint_moments()
    stride = human.stride_mask() & (human.gait_cycle_pct < 100.0)
    hat = lab_to_model_segment_angle(load_winter_kinematics().segment("half_hat").angle_rad, "trunk")[stride]
    # The half-stride part keeps the ½HAT line's mean (its lean) and drops its once-a-stride sway.
    assert math.isclose(float(winter_trunk(human.gait_cycle_pct[stride] / 100).mean()), float(hat.mean()),
                        abs_tol=2e-3)
    assert np.ptp(winter_trunk(s)) < 0.5 * np.ptp(hat)
    timing = gait_timing()
    t = s * timing.period_s
    upright, leaning = winter_targets(timing, t), winter_targets(timing, t, "winter")
    np.testing.assert_allclose(leaning.joints[[0, 3]] + leaning.trunk, upright.joints[[0, 3]], atol=1e-12)
    np.testing.assert_allclose(leaning.joints[[1, 2, 4, 5]], upright.joints[[1, 2, 4, 5]], atol=1e-12)
    with pytest.raises(ParameterError, match="trunk"):
        winter_targets(timing, t, "slouched")


def test_human_moments_are_the_bottom_up_right_leg_and_the_left_half_a_stride_later() -> None:
    from sagittal.inverse.human import CLINICAL_SIGN, winter_joint_moments
    from sagittal.synthesis.targets import human_moments

    human = winter_joint_moments()
    frames = human.stride_mask() & (human.gait_cycle_pct < 100.0)
    s = human.gait_cycle_pct[frames] / 100.0
    model_signs = human_moments(s)
    np.testing.assert_allclose(model_signs[:3] * np.asarray(CLINICAL_SIGN)[:, None],
                               human.clinical_Nm_per_kg[:, frames], atol=1e-12)
    np.testing.assert_allclose(human_moments(s - 0.5)[3:], model_signs[:3], atol=1e-12)
