"""The absolute segment-angle reference (Table A.3): committed fit, joint map, rates, foot offset."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import sagittal as sg
from sagittal.conventions import FullSegment
from sagittal.reference import _winter_segment_fourier as committed
from sagittal.reference.builtin import builtin_gait
from sagittal.reference.joint_mapping import lab_to_model_segment_angle
from sagittal.reference.segment_reference import (
    SegmentReference,
    builtin_segment_reference,
    fit_winter_body_com,
    fit_winter_cop_from_ankle,
    fit_winter_hat_com,
    fit_winter_segments,
    generate_segment_module,
)
from tests.support import WINTER_DIR


@pytest.fixture(scope="module")
def ref() -> SegmentReference:
    return builtin_segment_reference()


def test_events_match_the_joint_reference(ref) -> None:
    gait = builtin_gait()
    assert ref.period_s == pytest.approx(gait.period_s, abs=1e-12)
    for side in ("right", "left"):
        assert ref.heel_strike_s(side) == pytest.approx(gait.heel_strike_s(side), abs=1e-12)
        assert ref.toe_off_s(side) == pytest.approx(gait.toe_off_s(side), abs=1e-12)
    assert ref.right.n_harmonics == gait.right.n_harmonics == 9
    assert math.degrees(ref.foot_offset_rad) == pytest.approx(-149.5, abs=0.05)


def test_joints_are_segment_differences_and_the_model_reproduces_the_segments(ref) -> None:
    model = sg.FullModel(sg.presets.winter_subject())
    t = np.linspace(-0.2, 2.0, 37)
    trunk = (0.05 * np.sin(t), 0.05 * np.cos(t), -0.05 * np.sin(t))
    joints = ref.full_joints(t, trunk)
    S = np.asarray(model.kernels.SEGMENT_ANGLE_MAP)
    rows = {"right": (FullSegment.RIGHT_THIGH, FullSegment.RIGHT_SHANK, FullSegment.RIGHT_FOOT),
            "left": (FullSegment.LEFT_THIGH, FullSegment.LEFT_SHANK, FullSegment.LEFT_FOOT)}
    for k in range(3):  # q, q̇, q̈: the map is linear
        x = np.zeros((13, t.size))
        x[2] = trunk[k]
        x[3:9] = joints[k]
        angles = S @ x
        for side in ("right", "left"):
            np.testing.assert_allclose(angles[list(rows[side])], ref.segments(t, side)[k], atol=1e-12)
    # The left leg is the right one half a cycle later.
    np.testing.assert_allclose(ref.segments(t, "left").q, ref.segments(t - 0.5 * ref.period_s).q, atol=1e-12)


def test_rates_are_exact(ref) -> None:
    t, h = np.linspace(0.0, ref.period_s, 23), 1e-6
    plus, minus, mid = ref.full_joints(t + h), ref.full_joints(t - h), ref.full_joints(t)
    np.testing.assert_allclose((plus.q - minus.q) / (2 * h), mid.qd, atol=1e-6)
    np.testing.assert_allclose((plus.qd - minus.qd) / (2 * h), mid.qdd, atol=1e-4)


def test_foot_is_flat_in_mid_stance(ref) -> None:
    # Frames 37–43 (from HCR frame 28), where Winter's foot lies still.
    t = (np.arange(37, 44) - 28) * committed.FRAME_INTERVAL_S
    foot = ref.segments(t).q[2]
    assert np.abs(np.degrees(foot)).max() < 0.5


def test_committed_coefficients_equal_a_fresh_fit() -> None:
    series, toe_off, offset = fit_winter_segments(WINTER_DIR)
    fresh = np.vstack([series.offset[None], series.cosine, series.sine])
    stored = np.vstack([np.asarray(committed.OFFSET)[None], committed.COSINE, committed.SINE])
    # To a fit's rounding: a least-squares fit's last bits differ between BLAS builds and CPUs.
    np.testing.assert_allclose(stored, fresh, rtol=0.0, atol=1e-12)
    assert committed.RIGHT_TOE_OFF_FRACTION == toe_off
    assert abs(committed.FOOT_OFFSET_RAD - offset) <= 1e-12
    hat, speed = fit_winter_hat_com(WINTER_DIR)
    body, _ = fit_winter_body_com(WINTER_DIR)
    cop = fit_winter_cop_from_ankle(WINTER_DIR)
    fresh_module: dict[str, object] = {}
    exec(generate_segment_module(series, toe_off, offset, hat, speed, body, cop), fresh_module)
    stored_module: dict[str, object] = {}
    exec(Path(committed.__file__).read_text(encoding="utf-8"), stored_module)
    names = {k for k in stored_module if k.isupper()}
    assert names == {k for k in fresh_module if k.isupper()}, "stale: run scripts/fit_segment_reference.py"
    for name in names:
        a, b = stored_module[name], fresh_module[name]
        if isinstance(a, str) or (isinstance(a, tuple) and a and isinstance(a[0], str)):
            assert a == b, name
        else:
            # (the centre of pressure's polynomial is ill-conditioned: 2e-13 relative between CPUs)
            np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=1e-10,
                                       atol=1e-12, err_msg=name)


def test_com_paths_are_periodic_with_exact_rates(ref) -> None:
    t = np.linspace(0.0, 2.0, 41)
    assert ref.body_com is not None
    for path in (ref.hat_com_path, ref.body_com.evaluate):
        a, b = path(t), path(t + ref.period_s)
        np.testing.assert_allclose(b.qd, a.qd, atol=1e-12)
        np.testing.assert_allclose(b.qdd, a.qdd, atol=1e-12)
        h = 1e-5
        np.testing.assert_allclose((path(t + h).q - path(t - h).q) / (2 * h), a.qd, atol=1e-6)
        np.testing.assert_allclose((path(t + h).qd - path(t - h).qd) / (2 * h), a.qdd, atol=1e-4)
    x = ref.hat_com_path(np.array([0.0, ref.period_s])).q[0]
    assert x[1] - x[0] == pytest.approx(ref.hat_com_speed_m_s * ref.period_s)
    with pytest.raises(sg.errors.ParameterError):
        SegmentReference(ref.right, 1.4, 1.4, 0.6, "x", hat_com=ref.right)


def test_com_fits_reproduce_table_a3_and_the_plate() -> None:
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.tables import numeric_columns, read_csv

    ref = builtin_segment_reference()
    path = WINTER_DIR / "winter2009_A3_segment_kinematics.csv"
    header, rows, _ = read_csv(path)
    cols = ("frame", "half_hat_com_x_m", "half_hat_com_y_m", "half_hat_com_ax_m_s2", "half_hat_com_ay_m_s2")
    table = numeric_columns(path, header, rows, cols, exact_width=False)
    stride = (table["frame"] >= 28) & (table["frame"] < 97)
    t = (table["frame"][stride] - 28) * committed.FRAME_INTERVAL_S
    hat = ref.hat_com_path(t)
    # Measured RMS: x, y 0.3, 0.7 mm (the table prints 1 mm); ẍ, ÿ 0.21, 0.31 m/s².
    assert np.sqrt(np.mean((hat.q[0] - table["half_hat_com_x_m"][stride]) ** 2)) < 1e-3
    assert np.sqrt(np.mean((hat.q[1] - table["half_hat_com_y_m"][stride]) ** 2)) < 1e-3
    assert np.sqrt(np.mean((hat.qdd[0] - table["half_hat_com_ax_m_s2"][stride]) ** 2)) < 0.3
    assert np.sqrt(np.mean((hat.qdd[1] - table["half_hat_com_ay_m_s2"][stride]) ** 2)) < 0.4
    # Newton with the plate over right single support (frames 36 … 62, between TOL and HCL):
    # the whole-body COM's ÿ against F_y/m − g, measured correlation 0.963, RMS 0.085 BW; the ½HAT
    # COM alone 0.63, 0.135 BW (the legs matter).
    plate = load_winter_force_plate(WINTER_DIR)
    single = (plate.frame >= 36) & (plate.frame <= 62)
    ts = (plate.frame[single] - 28) * committed.FRAME_INTERVAL_S
    g = 9.81
    force = plate.vertical_N[single] / plate.body_weight_N * g - g
    assert ref.body_com is not None
    body = ref.body_com.evaluate(ts).qdd[1]
    assert np.corrcoef(body, force)[0, 1] > 0.95


def test_fit_reproduces_table_a3() -> None:
    from sagittal.inverse.human import load_winter_kinematics

    ref = builtin_segment_reference()
    k = load_winter_kinematics(WINTER_DIR)
    frames = (k.frame >= 28) & (k.frame < 97)
    t = (k.frame[frames] - 28) * committed.FRAME_INTERVAL_S
    fitted = ref.right.evaluate(t)
    by_name = {s.name: s for s in k.segments}
    for row, (name, segment) in enumerate((("thigh", "thigh"), ("leg", "shank"), ("foot", "foot"))):
        seg = by_name[name]
        angle = lab_to_model_segment_angle(seg.angle_rad[frames], segment)
        # Measured RMS (thigh, shank, foot): 0.07°, 0.10°, 0.14°; ω 0.07, 0.10, 0.17 rad/s;
        # α 2.9, 4.0, 6.2 rad/s² (lab and model angles differ by a constant, so ω and α agree).
        assert np.degrees(np.sqrt(np.mean((fitted.q[row] - angle) ** 2))) < 0.2
        assert np.sqrt(np.mean((fitted.qd[row] - seg.omega_rad_s[frames]) ** 2)) < 0.2
        assert np.sqrt(np.mean((fitted.qdd[row] - seg.alpha_rad_s2[frames]) ** 2)) < 7.0


def test_centre_of_pressure_ahead_of_the_ankle_follows_winter() -> None:
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.tables import numeric_columns, read_csv

    plate = load_winter_force_plate(WINTER_DIR)
    path = WINTER_DIR / "winter2009_A2_filtered_markers.csv"
    header, rows, _ = read_csv(path)
    ankle = numeric_columns(path, header, rows, ("frame", "ankle_lateral_malleolus_x_m"), exact_width=False)
    frames = np.arange(28, 70)
    ahead = plate.cop_x_m[np.searchsorted(plate.frame, frames)] - ankle["ankle_lateral_malleolus_x_m"][
        np.searchsorted(ankle["frame"], frames)]
    ref = builtin_segment_reference()
    fitted = ref.cop_ahead_of_ankle((frames - 28) / 42)
    rms = float(np.sqrt(np.mean((fitted - ahead) ** 2)))
    print(f"\nCoP ahead of the ankle, polynomial fit: RMS {1000 * rms:.2f} mm, "
          f"max {1000 * np.abs(fitted - ahead).max():.2f} mm; peak {ahead.max():.3f} m")
    assert rms < 0.004 and np.abs(fitted - ahead).max() < 0.01
    # Heel strike behind the ankle, the forefoot late in stance; clipped outside the stance.
    assert ref.cop_ahead_of_ankle(0.0) < 0.0 < 0.1 < ref.cop_ahead_of_ankle(0.8)
    assert ref.cop_ahead_of_ankle(1.5) == ref.cop_ahead_of_ankle(1.0)
    with pytest.raises(sg.errors.ParameterError, match="cop_from_ankle"):
        SegmentReference(ref.right, 1.0, 1.0, 0.6, "", cop_from_ankle=(float("nan"),))


@pytest.mark.parametrize("step", [1e-3, 5e-3, 2.5e-4, 0.03])
def test_on_grid_puts_the_period_and_every_event_on_whole_steps(ref, step: float) -> None:
    grid = ref.on_grid(step)
    T, T0 = grid.period_s, ref.period_s
    n = T / step
    assert abs(n - round(n)) < 1e-9 and round(n) % 2 == 0  # the half-cycle shift whole too
    assert abs(T - T0) <= step  # the nearest even count of steps
    for side in ("right", "left"):
        for event in (grid.heel_strike_s(side), grid.toe_off_s(side)):
            assert abs(event / step - round(event / step)) < 1e-9
        # Each event within half a step of the retimed original's.
        assert abs(grid.toe_off_s(side) - ref.toe_off_s(side) * T / T0) <= 0.5 * step + 1e-12
    # The same motion, time-scaled: at the same phase the same angles, the rates scaled by T0 / T.
    phase = np.linspace(0.0, 1.0, 7)
    a, b = ref.segments(phase * T0), grid.segments(phase * T)
    np.testing.assert_allclose(b.q, a.q, atol=1e-12)
    np.testing.assert_allclose(b.qd, a.qd * T0 / T, rtol=1e-12, atol=1e-12)
    assert grid.speed_m_s == pytest.approx(ref.speed_m_s * T0 / T)
    assert grid.stride_length_m == ref.stride_length_m
    assert grid.hat_com is not None and grid.hat_com.period_s == T


@pytest.mark.parametrize("step", [0.0, -1e-3, math.nan, 0.2, True])
def test_on_grid_refuses_a_bad_step(ref, step: float) -> None:
    with pytest.raises(sg.errors.ParameterError, match="step_s"):
        ref.on_grid(step)
