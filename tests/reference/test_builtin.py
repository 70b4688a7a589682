"""The built-in reference gait: committed coefficients, accuracy against Winter, both legs, no data needed."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sagittal.conventions import FullCoordinate
from sagittal.errors import ParameterError
from sagittal.reference import _winter_fourier, builtin
from sagittal.reference.builtin import FULL_JOINT_ROWS, builtin_gait, fit_winter_stride
from sagittal.reference.filtering import lowpass, smooth_trajectory, zero_phase_gain
from sagittal.reference.gait import WINTER_FRAME_INTERVAL_S, load_winter_angles
from sagittal.reference.joint_mapping import WINTER_ANKLE_OFFSET_RAD, clinical_to_full_joints
from tests.support import WINTER_DIR

DT = WINTER_FRAME_INTERVAL_S
STRIDE = slice(27, 96)  # frames 28 … 96
SRC = Path(builtin.__file__).resolve().parents[2]


def test_committed_coefficients_equal_a_fresh_fit() -> None:
    series, toe_off = fit_winter_stride(WINTER_DIR)
    committed = builtin_gait().right
    for name in ("offset", "cosine", "sine"):
        assert np.max(np.abs(getattr(series, name) - getattr(committed, name))) <= 1e-12, (
            "stale coefficients: run `python scripts/fit_builtin_gait.py`")
    assert series.period_s == committed.period_s == 69 * DT
    assert toe_off == _winter_fourier.RIGHT_TOE_OFF_FRACTION == 42 / 69


def test_committed_module_is_what_the_generator_writes() -> None:
    reference = builtin_gait()
    text = builtin.generate_coefficient_module(reference.right, reference.right_toe_off_fraction)
    assert text == Path(_winter_fourier.__file__).read_text(encoding="utf-8"), "hand-edited generated module"
    assert _winter_fourier.HARMONICS == builtin.BUILTIN_HARMONICS == reference.right.n_harmonics


def test_builtin_works_without_the_data_folder(tmp_path: Path) -> None:
    code = ("import numpy as np\n"
            "from sagittal.errors import DataFileError\n"
            "from sagittal.reference.builtin import builtin_gait\n"
            "from sagittal.reference.gait import load_winter_angles\n"
            "g = builtin_gait()\n"
            "q = g.full_joints(np.linspace(0, 2, 5)).q\n"
            "assert q.shape == (6, 5) and np.all(np.isfinite(q))\n"
            "try:\n"
            "    load_winter_angles()\n"
            "except DataFileError as exc:\n"
            "    print('hidden:', exc.path)\n")
    env = {**os.environ, "SAGITTAL_WINTER_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True,
                         cwd=tmp_path)
    assert out.stdout.strip().startswith(f"hidden: {tmp_path}")


def test_fit_reproduces_winter_angles_velocities_and_accelerations() -> None:
    """Acceptance figures: RMS per joint over the stride against Table A.4."""
    w = load_winter_angles(WINTER_DIR)
    t = np.arange(69) * DT
    q, qd, qdd = builtin_gait().clinical(t)
    angle = np.degrees(np.sqrt(np.mean((q - w.angles.as_array()[:, STRIDE]) ** 2, axis=1)))
    omega = np.sqrt(np.mean((qd - w.omega_rad_s[:, STRIDE]) ** 2, axis=1))
    alpha = np.sqrt(np.mean((qdd - w.alpha_rad_s2[:, STRIDE]) ** 2, axis=1))
    print(f"built-in fit vs Table A.4, RMS (hip, knee, ankle): angle {np.round(angle, 3)}°, "
          f"ω {np.round(omega, 3)} rad/s, α {np.round(alpha, 2)} rad/s²")
    assert np.all(angle <= 1.0)
    assert np.all(angle < 0.15) and np.all(omega < 0.15) and np.all(alpha < 5.0)
    knee_peak = math.degrees(builtin_gait().clinical(np.linspace(0, 0.9867, 2000)).q[1].max())
    assert knee_peak == pytest.approx(66.6, abs=0.3)  # PROVENANCE §6: 66.6° in swing


def test_continuity_at_heel_strike() -> None:
    g = builtin_gait()
    T = g.period_s
    eps = 1e-13
    residuals = [float(np.max(np.abs(a - b))) for a, b in
                 zip(g.full_joints(T - eps), g.full_joints(T + eps), strict=True)]
    print(f"built-in continuity at T ± 1e-13 s: q {residuals[0]:.1e}, q̇ {residuals[1]:.1e}, "
          f"q̈ {residuals[2]:.1e}")
    assert max(residuals) < 1e-9
    assert all(np.array_equal(a, b) for a, b in zip(g.full_joints(0.0), g.full_joints(T), strict=True))


def test_left_leg_is_the_right_half_a_cycle_later() -> None:
    g = builtin_gait()
    T = g.period_s
    t = np.linspace(-1.0, 3.0, 37)
    for a, b in zip(g.clinical(t, "left"), g.clinical(t - 0.5 * T, "right"), strict=True):
        assert np.allclose(a, b, atol=1e-12)
    assert g.heel_strike_s("right") == 0.0 and g.heel_strike_s("left") == pytest.approx(0.5 * T)
    assert g.toe_off_s("right") == pytest.approx(42 * DT)
    assert g.toe_off_s("left") == pytest.approx((42 / 69 - 0.5) * T)
    with pytest.raises(ParameterError):
        g.clinical(0.0, "middle")


def test_model_joints_follow_the_joint_mapping() -> None:
    g = builtin_gait()
    t = np.linspace(0.0, g.period_s, 25)
    q, qd, qdd = g.clinical(t, "left")
    model = g.joints(t, "left")
    mapped = clinical_to_full_joints(*q, ankle_offset_rad=WINTER_ANKLE_OFFSET_RAD)
    assert np.allclose(np.array(mapped), model.q)
    assert np.allclose(np.array(clinical_to_full_joints(*qd)), model.qd)
    assert np.allclose(np.array(clinical_to_full_joints(*qdd)), model.qdd)
    full = g.full_joints(t)
    assert full.q.shape == (6, 25)
    assert FULL_JOINT_ROWS == tuple(FullCoordinate(i) for i in range(3, 9))
    assert np.array_equal(full.q[3:], model.q) and np.array_equal(full.q[:3], g.joints(t).q)
    # model knee: − = flexion, down to −66.6° in swing; Winter's knee hyperextends by up to 3.0°
    # at the end of swing (frame 95), the fit by 2.9°
    assert math.degrees(full.q[1].min()) < -60.0 and math.degrees(full.q[1].max()) < 3.0


def test_metadata() -> None:
    g = builtin_gait()
    assert g.period_s == pytest.approx(0.9867)
    assert (g.speed_m_s, g.stride_length_m) == (1.41, 1.414)
    assert g.speed_m_s * g.period_s == pytest.approx(g.stride_length_m, rel=0.02)
    assert "Winter" in g.citation and "Table A.4" in g.citation
    assert g.right.names == ("hip_flexion", "knee_flexion", "ankle_dorsiflexion")


def test_lowpassed_reference_is_the_periodic_filter_exactly() -> None:
    """The paper's 30 rad/s filter on the periodic reference = gains per harmonic."""
    g = builtin_gait()
    t = np.arange(69) * DT
    q = g.clinical(t).q
    paper = g.lowpassed()
    assert np.allclose(paper.clinical(t).q, lowpass(q, 1 / DT, periodic=True), atol=1e-12)
    assert np.allclose(paper.clinical(t).q, smooth_trajectory(t, q, periodic=True).q, atol=1e-12)
    gains = zero_phase_gain(g.right.fundamental_rad_s * np.arange(1, 10), 1 / DT)
    print(f"30 rad/s zero-phase gains on harmonics 1-9: {np.round(gains, 3)}")
    assert gains[0] > 0.999 and np.all(np.diff(gains) < 0) and gains[8] < 0.05
    change = np.degrees(np.max(np.abs(paper.clinical(t).q - q), axis=1))
    print(f"the paper's 30 rad/s filter changes the built-in angles by up to {np.round(change, 2)}° "
          "(hip, knee, ankle)")
    assert np.all(change < 3.0)
    assert "30 rad/s" in paper.citation
