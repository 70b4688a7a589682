"""Clinical → model joint angles, checked against Winter's segment angles (Tables A.1–A.4).

Winter's A.3 gives absolute segment angles (from +x, CCW, distal → proximal marker) and A.4 the
joint angles. Mapping A.4 to the full model's joints, adding the trunk angle from ½HAT and
running the model's own ``segment_angles`` must give back Winter's segment lines in the model's
convention: the thigh exactly (to the tables' rounding), the shank and foot along the lines
Winter's knee and ankle angles use (fibula head; heel → MT5), which A.2/A.1 markers give.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sagittal as sg
from sagittal.conventions import FullCoordinate, FullSegment
from sagittal.errors import ParameterError
from sagittal.reference.gait import load_winter_angles
from sagittal.reference.joint_mapping import (
    WINTER_ANKLE_OFFSET_RAD,
    clinical_to_full_joints,
    full_joints_to_clinical,
    lab_to_model_segment_angle,
)
from tests.support import WINTER_DIR


def _table(name: str) -> np.ndarray:
    return np.genfromtxt(WINTER_DIR / name, delimiter=",", names=True)


def _wrapped_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(np.angle(np.exp(1j * (a - b))))


Marker = tuple[np.ndarray, np.ndarray]


def _line(start: Marker, end: Marker) -> np.ndarray:
    return np.arctan2(end[1] - start[1], end[0] - start[0])


@pytest.fixture(scope="module")
def winter_segments() -> dict[str, np.ndarray]:
    """Model segment angles built from A.4 + the ½HAT angle, and Winter's lines (model convention)."""
    a1, a2, a3 = (_table(f) for f in ("winter2009_A1_raw_markers.csv", "winter2009_A2_filtered_markers.csv",
                                      "winter2009_A3_segment_kinematics.csv"))
    angles = load_winter_angles(WINTER_DIR).angles
    n = angles.n_samples
    q = np.zeros((13, n))
    q[FullCoordinate.TRUNK] = lab_to_model_segment_angle(np.radians(a3["half_hat_angle_deg"]), "trunk")
    hip, knee, ankle = clinical_to_full_joints(*angles.as_array(), ankle_offset_rad=WINTER_ANKLE_OFFSET_RAD)
    q[FullCoordinate.RIGHT_HIP], q[FullCoordinate.RIGHT_KNEE] = hip, knee
    q[FullCoordinate.RIGHT_ANKLE] = ankle
    model = sg.FullModel(sg.presets.winter_subject())
    segments = np.array([model.segment_angles(q[:, i]) for i in range(n)]).T

    def marker(table: np.ndarray, name: str) -> Marker:
        return table[f"{name}_x_m"], table[f"{name}_y_m"]

    fibula = _line(marker(a2, "ankle_lateral_malleolus"), marker(a2, "fibula_head"))
    foot_line = _line(marker(a2, "heel"), marker(a1, "mt5"))  # A.2 has no MT5 (PROVENANCE §7)
    return {
        "trunk": segments[FullSegment.TRUNK], "thigh": segments[FullSegment.RIGHT_THIGH],
        "shank": segments[FullSegment.RIGHT_SHANK], "foot": segments[FullSegment.RIGHT_FOOT],
        "a3_trunk": lab_to_model_segment_angle(np.radians(a3["half_hat_angle_deg"]), "trunk"),
        "a3_thigh": lab_to_model_segment_angle(np.radians(a3["thigh_angle_deg"]), "thigh"),
        "a3_leg": lab_to_model_segment_angle(np.radians(a3["leg_angle_deg"]), "shank"),
        "fibula_shank": lab_to_model_segment_angle(fibula, "shank"),
        "heel_mt5_foot": lab_to_model_segment_angle(foot_line, "foot") + WINTER_ANKLE_OFFSET_RAD,
        "foot_omega": a3["foot_omega_rad_s"],
    }


def test_hip_sign_thigh_matches_table_a3(winter_segments: dict[str, np.ndarray]) -> None:
    """model thigh = trunk + hip: Winter's hip flexion = θ_thigh − θ_HAT (PROVENANCE §4)."""
    s = winter_segments
    assert np.max(np.abs(_wrapped_deg(s["trunk"], s["a3_trunk"]))) < 1e-9
    error = np.max(np.abs(_wrapped_deg(s["thigh"], s["a3_thigh"])))
    print(f"thigh: model (A.4 + ½HAT) − A.3 max {error:.3f}°")
    assert error < 0.15  # three table values each rounded to 0.1°


def test_knee_sign_shank_follows_winters_fibula_line(winter_segments: dict[str, np.ndarray]) -> None:
    """model shank = thigh + knee, knee = −flexion: the shank lies along malleolus → fibula head
    (A.2 markers), the line of Winter's knee angle; A.3's leg line (to the knee marker) differs
    by up to the documented 6.9°."""
    s = winter_segments
    exact = np.max(np.abs(_wrapped_deg(s["shank"], s["fibula_shank"])))
    versus_a3 = _wrapped_deg(s["shank"], s["a3_leg"])
    print(f"shank: vs fibula line max {exact:.3f}°, "
          f"vs A.3 leg line {versus_a3.min():.2f}° … {versus_a3.max():.2f}°")
    assert exact < 0.2
    assert np.max(np.abs(versus_a3)) < 6.9
    # the wrong knee sign would be off by twice the knee flexion (up to 133°)
    assert np.max(np.abs(versus_a3)) > 1.0  # and the two shank lines really differ


def test_ankle_sign_and_offset_foot_matches_heel_mt5_line(winter_segments: dict[str, np.ndarray]) -> None:
    """model foot = shank + ankle: along heel → MT5 (+ δ), within the raw MT5 marker's noise."""
    s = winter_segments
    error = _wrapped_deg(s["foot"], s["heel_mt5_foot"])
    print(f"foot: vs heel → MT5 line mean {error.mean():.2f}°, sd {error.std():.2f}°, "
          f"max {np.abs(error).max():.2f}°")
    assert abs(error.mean()) < 0.5 and error.std() < 1.5 and np.max(np.abs(error)) < 4.0


def test_winter_ankle_offset_puts_the_foot_flat_in_mid_stance(winter_segments: dict[str, np.ndarray]) -> None:
    """δ = 3.6° is the foot angle of the chain where the foot lies flat and still (frames 37–43)."""
    s = winter_segments
    flat = np.flatnonzero(np.abs(s["foot_omega"]) < 0.5)
    flat = flat[(flat >= 27) & (flat < 69)]  # in stance (frames 28–69)
    assert list(flat + 1) == [37, 38, 39, 40, 41, 42, 43]
    measured = math.degrees(WINTER_ANKLE_OFFSET_RAD) - np.degrees(s["foot"][flat]).mean()
    print(f"ankle offset: measured {measured:.3f}°, used {math.degrees(WINTER_ANKLE_OFFSET_RAD):.1f}°; "
          f"foot angle in mid-stance {np.degrees(s['foot'][flat]).round(3)}°")
    assert measured == pytest.approx(3.6, abs=0.05)
    assert np.max(np.abs(np.degrees(s["foot"][flat]))) < 0.15


def test_mapping_signs_and_inverse() -> None:
    hip, knee, ankle = clinical_to_full_joints(0.3, 1.0, -0.2, ankle_offset_rad=0.05)
    assert (float(hip), float(knee), float(ankle)) == pytest.approx((0.3, -1.0, -0.15))
    rng = np.random.default_rng(3)
    clinical = rng.uniform(-1, 1, (3, 7))
    model = clinical_to_full_joints(*clinical, ankle_offset_rad=0.1)
    back = full_joints_to_clinical(*model, ankle_offset_rad=0.1)
    assert np.allclose(np.array(back), clinical, atol=1e-15)
    with pytest.raises(ParameterError):
        clinical_to_full_joints(np.zeros(3), np.zeros(2), np.zeros(3))
    with pytest.raises(ParameterError):
        clinical_to_full_joints(0, 0, 0, ankle_offset_rad=float("nan"))


def test_lab_angles_to_model_convention() -> None:
    """Upright trunk and hanging limbs (Winter's lines pointing up at 90°) are the model's 0."""
    assert lab_to_model_segment_angle(math.pi / 2, "trunk") == 0.0
    assert lab_to_model_segment_angle(math.pi / 2, "thigh") == 0.0
    # hip flexed: the knee is ahead of the hip, so Winter's knee → hip line points up and back
    # (θ > 90°), and the model's thigh has turned CCW from the downward vertical (φ > 0)
    assert lab_to_model_segment_angle(math.radians(100), "thigh") == pytest.approx(math.radians(10))
    assert lab_to_model_segment_angle(0.1, "foot") == pytest.approx(0.1)
    assert lab_to_model_segment_angle(math.radians(-100), "shank") == pytest.approx(math.radians(170))
    assert lab_to_model_segment_angle(-math.pi / 2, "shank") == pytest.approx(math.pi)
    with pytest.raises(ParameterError):
        lab_to_model_segment_angle(0.0, "arm")
