"""Human inverse dynamics from Winter's data (sagittal.inverse.human): oracles, signs, files, Winter.

Oracles that do not need Winter's tables (they write synthetic tables in the same format to a
temporary folder and read them back through the public loaders):

* a rigid, straight leg swinging at constant ω about a fixed hip, foot free (swing): every joint
  moment is the gravity moment of the segments below it, g Σ m (c_x − joint_x), whatever ω and I;
* a static pose on the ground: the gravity moments minus the moment of the GRF about the joint;
* a general three-segment motion (exact analytic derivatives) with and without ground load: the
  moment about each joint of all the loads below it (Σ I α + (c − j) × m (a − g) − (cop − j) × GRF),
  which never uses the intermediate joints, so it checks the segment-by-segment recursion.

With Winter's tables (skipped when absent): peaks against the physiological normal-gait shapes,
the inertia-set choice, the free foot in swing, and the same whole-chain identity on real data.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from sagittal.conventions import GRAVITY_M_S2
from sagittal.errors import DataFileError, ParameterError
from sagittal.inverse import human
from sagittal.inverse.human import (
    CLINICAL_SIGN,
    JOINTS,
    SEGMENTS,
    HumanJointMoments,
    LegSegmentParameters,
    bottom_up_inverse_dynamics,
    clinical_peaks,
    leg_inverse_dynamics,
    load_winter_kinematics,
    winter_joint_moments,
    winter_leg_parameters,
)
from sagittal.reference.force_plate import load_winter_force_plate
from tests.support import WINTER_DIR

G = GRAVITY_M_S2
BODY = 56.7
DT = 0.0143
#: Synthetic Table 4.1 mass fractions (thigh, leg, foot) → 5.67, 2.835, 0.8505 kg with 56.7 kg.
FRACTIONS = {"thigh": 0.1, "leg": 0.05, "foot": 0.015}
#: Synthetic inertias (thigh, leg, foot) [kg m²], two sets so that the selection shows.
INERTIA = {"table_4_1": {"thigh": 0.06, "leg": 0.04, "foot": 0.003},
           "implied_by_tables": {"thigh": 0.05, "leg": 0.035, "foot": 0.0028}}
MASS = np.array([BODY * FRACTIONS[s] for s in SEGMENTS])
A3_SEGMENTS = ("foot", "leg", "thigh", "half_hat")
A2_MARKERS = {"hip": "hip_greater_trochanter", "knee": "knee_lateral_epicondyle",
              "ankle": "ankle_lateral_malleolus"}



# --- synthetic tables ---------------------------------------------------------------------------------
@dataclass
class Motion:
    """A synthetic recording: per frame, joint centres, segment COM kinematics, GRF (SI)."""

    joints: dict[str, np.ndarray]  # (n, 2) hip, knee, ankle
    angle: dict[str, np.ndarray]  # (n,) rad, foot, leg, thigh
    omega: dict[str, np.ndarray]
    alpha: dict[str, np.ndarray]
    com: dict[str, np.ndarray]  # (n, 2)
    vel: dict[str, np.ndarray]
    acc: dict[str, np.ndarray]
    grf: np.ndarray  # (n, 2)
    cop: np.ndarray  # (n,), NaN when unloaded
    events: list[tuple[str, int]]

    @property
    def n(self) -> int:
        return int(self.grf.shape[0])


def _u(theta: np.ndarray) -> np.ndarray:
    return np.column_stack([np.cos(theta), np.sin(theta)])


def _nrm(theta: np.ndarray) -> np.ndarray:
    return np.column_stack([-np.sin(theta), np.cos(theta)])


def chain_motion(n: int, hip, thigh, leg, foot, loaded: slice | None = None,
                 grf=None, cop=None, events=None) -> Motion:
    """A three-segment chain from a hip path and segment angle functions, exact derivatives.

    ``hip(t)`` → (p, v, a), each (n, 2); ``thigh(t)`` etc. → (θ, ω, α), each (n,). Segment angles
    follow Winter: the line distal → proximal marker from +x. Thigh and leg COMs at 0.433 from the
    proximal end on the marker line; the foot COM off the malleolus–MT5 line (0.06 m along it,
    0.02 m above it), so that nothing is collinear.
    """
    t = np.arange(n) * DT
    h, hv, ha = hip(t)
    lengths = {"thigh": 0.31, "leg": 0.42, "foot": 0.14}
    ang = {"thigh": thigh(t), "leg": leg(t), "foot": foot(t)}

    def point(base: tuple[np.ndarray, np.ndarray, np.ndarray], seg: str, along: float, up: float = 0.0):
        """base − along·u(θ) + up·n(θ), with its velocity and acceleration."""
        th, w, al = ang[seg]
        u, nn = _u(th), _nrm(th)
        p = base[0] - along * u + up * nn
        v = base[1] - along * w[:, None] * nn - up * w[:, None] * u
        a = (base[2] - along * (al[:, None] * nn - (w**2)[:, None] * u)
             + up * (-al[:, None] * u - (w**2)[:, None] * nn))
        return p, v, a

    hip_k = (h, hv, ha)
    knee_k = point(hip_k, "thigh", lengths["thigh"])
    ankle_k = point(knee_k, "leg", lengths["leg"])
    com = {"thigh": point(hip_k, "thigh", 0.433 * lengths["thigh"]),
           "leg": point(knee_k, "leg", 0.433 * lengths["leg"]),
           "foot": point(ankle_k, "foot", -0.06, -0.02)}  # MT5 is ankle − L u(θ): forward is −u
    n_grf = np.zeros((n, 2)) if grf is None else grf(t)
    n_cop = np.full(n, np.nan) if cop is None else cop(t)
    if loaded is not None:
        mask = np.zeros(n, dtype=bool)
        mask[loaded] = True
        n_grf = np.where(mask[:, None], n_grf, 0.0)
        n_cop = np.where(mask, n_cop, np.nan)
    return Motion(joints={"hip": h, "knee": knee_k[0], "ankle": ankle_k[0]},
                  angle={s: ang[s][0] for s in ang}, omega={s: ang[s][1] for s in ang},
                  alpha={s: ang[s][2] for s in ang}, com={s: com[s][0] for s in com},
                  vel={s: com[s][1] for s in com}, acc={s: com[s][2] for s in com},
                  grf=n_grf, cop=n_cop, events=events or [("TOR", 1)])


def _write(path: Path, header: list[str], rows: Sequence[Sequence[object]]) -> None:
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([repr(float(v)) if isinstance(v, float | np.floating) else v for v in row])


def write_tables(folder: Path, m: Motion) -> Path:
    """Write A.2, A.3, A.5, events, Table 4.1 and the subject file for ``m``; return the folder."""
    folder.mkdir(parents=True, exist_ok=True)
    frames = np.arange(1, m.n + 1)
    printed = [round((f - 1) * DT, 3) for f in frames]
    header = ["frame", "time_s"]
    for marker in A2_MARKERS.values():
        header += [f"{marker}_x_m", f"{marker}_y_m"]
    markers = [[int(f), printed[i]] + [float(m.joints[j][i, k]) for j in A2_MARKERS for k in (0, 1)]
               for i, f in enumerate(frames)]
    _write(folder / "winter2009_A2_filtered_markers.csv", header, markers)

    header = ["frame", "time_s"]
    for seg in A3_SEGMENTS:
        header += [f"{seg}_angle_deg", f"{seg}_omega_rad_s", f"{seg}_alpha_rad_s2", f"{seg}_com_x_m",
                   f"{seg}_com_vx_m_s", f"{seg}_com_ax_m_s2", f"{seg}_com_y_m", f"{seg}_com_vy_m_s",
                   f"{seg}_com_ay_m_s2"]
    rows: list[list[object]] = []
    for i, f in enumerate(frames):
        row: list[object] = [int(f), printed[i]]
        for seg in A3_SEGMENTS:
            if seg == "half_hat":
                row += [90.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
                continue
            row += [float(np.rad2deg(m.angle[seg][i])), float(m.omega[seg][i]), float(m.alpha[seg][i]),
                    float(m.com[seg][i, 0]), float(m.vel[seg][i, 0]), float(m.acc[seg][i, 0]),
                    float(m.com[seg][i, 1]), float(m.vel[seg][i, 1]), float(m.acc[seg][i, 1])]
        rows.append(row)
    _write(folder / "winter2009_A3_segment_kinematics.csv", header, rows)

    plate: list[list[object]] = [[int(f), printed[i], float(m.grf[i, 0]), float(m.grf[i, 1]),
             "" if math.isnan(m.cop[i]) else float(m.cop[i])] for i, f in enumerate(frames)]
    _write(folder / "winter2009_A5_grf_cop.csv",
           ["frame", "time_s", "grf_horizontal_N", "grf_vertical_N", "cop_x_m"], plate)
    _write(folder / "winter2009_events.csv", ["event", "frame", "time_s", "description"],
           [[name, frame, printed[frame - 1], "synthetic"] for name, frame in m.events])
    _write(folder / "winter_anthropometrics_table4_1.csv", ["segment", "mass_fraction_of_body_mass"],
           [[s.capitalize(), FRACTIONS[s]] for s in ("foot", "leg", "thigh")])
    _write(folder / "winter2009_subject_segment_parameters.csv",
           ["segment", "inertia_com_from_mean_length_kg_m2", "inertia_com_implied_by_tables_A3_A5_kg_m2"],
           [[s, INERTIA["table_4_1"][s], INERTIA["implied_by_tables"][s]] for s in ("foot", "leg", "thigh")])
    return folder


def chain_oracle(m: Motion, inertia: dict[str, float], mass: np.ndarray = MASS) -> np.ndarray:
    """Moment on the distal segment at each joint (hip, knee, ankle) as the moment about that joint
    of everything below it: Σ_i [I_i α_i + (c_i − j) × m_i (a_i − g)] − (cop − j) × GRF."""
    g = np.array([0.0, -G])
    grf = m.grf
    cop = np.column_stack([np.nan_to_num(m.cop), np.zeros(m.n)])
    out = np.zeros((3, m.n))
    for j, joint in enumerate(JOINTS):
        r = m.joints[joint]
        for i in range(j, 3):
            seg = SEGMENTS[i]
            d = m.com[seg] - r
            f = mass[i] * (m.acc[seg] - g)
            out[j] += inertia[seg] * m.alpha[seg] + d[:, 0] * f[:, 1] - d[:, 1] * f[:, 0]
        d = cop - r
        out[j] -= d[:, 0] * grf[:, 1] - d[:, 1] * grf[:, 0]
    return out


def _const(value: float, rate: float = 0.0):
    return lambda t: (value + rate * t, np.full_like(t, rate), np.zeros_like(t))


def _sine(mean: float, amp: float, w: float, phase: float = 0.0):
    return lambda t: (mean + amp * np.sin(w * t + phase), amp * w * np.cos(w * t + phase),
                      -amp * w**2 * np.sin(w * t + phase))


def _fixed_hip(x: float = 0.3, y: float = 0.9):
    return lambda t: (np.column_stack([np.full_like(t, x), np.full_like(t, y)]),
                      np.zeros((t.size, 2)), np.zeros((t.size, 2)))


def _moving_hip(t: np.ndarray):
    p = np.column_stack([0.2 + 1.4 * t, 0.85 + 0.02 * np.sin(12.0 * t)])
    v = np.column_stack([np.full_like(t, 1.4), 0.24 * np.cos(12.0 * t)])
    a = np.column_stack([np.zeros_like(t), -2.88 * np.sin(12.0 * t)])
    return p, v, a


def _general_motion(loaded: bool) -> Motion:
    """40 frames: HCR at 5, TOR at 26, a second HCR at 36 off the plate (unknown GRF from there)."""
    return chain_motion(
        40, _moving_hip, _sine(math.radians(95), 0.35, 6.0), _sine(math.radians(80), 0.5, 6.0, 0.7),
        _sine(math.radians(170), 0.3, 7.0, 0.2), loaded=slice(4, 25) if loaded else None,
        grf=(lambda t: np.column_stack([60.0 * np.sin(9.0 * t), 550.0 + 80.0 * np.cos(5.0 * t)]))
        if loaded else None,
        cop=(lambda t: 0.1 + 0.5 * t) if loaded else None,
        events=[("TOR", 1), ("HCR", 5), ("TOR", 26), ("HCR", 36)] if loaded else [("TOR", 1)])


# --- (ii) synthetic oracles -----------------------------------------------------------------------
@pytest.mark.parametrize("inertia", ["table_4_1", "implied_by_tables"])
def test_general_motion_matches_whole_chain_oracle(tmp_path: Path, inertia: str) -> None:
    m = _general_motion(loaded=True)
    res = winter_joint_moments(write_tables(tmp_path, m), inertia=inertia)
    assert res.parameters.inertia_set == inertia
    np.testing.assert_allclose(res.parameters.mass_kg, MASS, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.parameters.inertia_kg_m2, [INERTIA[inertia][s] for s in SEGMENTS])
    np.testing.assert_allclose(res.moment_Nm, chain_oracle(m, INERTIA[inertia]), rtol=0, atol=1e-9)
    assert np.ptp(res.moment_Nm[0]) > 10.0  # a non-trivial motion
    # Forces: the whole chain below the joint, Newton's second law.
    g = np.array([0.0, -G])
    for j in range(3):
        expected = sum(MASS[i] * (m.acc[SEGMENTS[i]] - g) for i in range(j, 3)) - m.grf
        np.testing.assert_allclose(res.force_N[j], expected, rtol=0, atol=1e-9)


def test_rigid_straight_leg_at_constant_omega_gives_gravity_moments(tmp_path: Path) -> None:
    """Swing about a fixed hip, straight leg and foot in line (foot COM put on the line), ω const:
    the centripetal forces point at the hip and pass through every joint on the line, α = 0, so
    M_joint = g Σ_{below} m_i (c_ix − joint_x), independent of ω and of the inertias."""
    w = 2.5
    line = _const(math.radians(60.0), w)
    m = chain_motion(30, _fixed_hip(), line, line, line)
    # Put the foot COM on the leg's line (beyond the ankle), with its exact rigid-body kinematics.
    th = m.angle["foot"]
    d = 0.42 + 0.31 + 0.05
    m.com["foot"] = m.joints["hip"] - d * _u(th)
    m.vel["foot"] = -d * w * _nrm(th)
    m.acc["foot"] = d * w**2 * _u(th)
    res = winter_joint_moments(write_tables(tmp_path, m))
    for j, joint in enumerate(JOINTS):
        expected = G * sum(MASS[i] * (m.com[SEGMENTS[i]][:, 0] - m.joints[joint][:, 0]) for i in range(j, 3))
        np.testing.assert_allclose(res.moment_Nm[j], expected, rtol=0, atol=1e-9)
    # ... and the hip force is the pull that keeps the COMs on their circles, plus the weight.
    pull = sum(MASS[i] * (m.acc[SEGMENTS[i]] - np.array([0.0, -G])) for i in range(3))
    np.testing.assert_allclose(res.force_N[0], pull, rtol=0, atol=1e-9)
    assert np.ptp(res.moment_Nm[0]) > 5.0  # the leg swings through the vertical


def test_static_pose_on_the_ground(tmp_path: Path) -> None:
    """Still, with a constant GRF at a fixed COP: gravity moments minus the GRF's moment, by hand."""
    m = chain_motion(20, _fixed_hip(0.2, 0.85), _const(math.radians(100)), _const(math.radians(85)),
                     _const(math.radians(165)), loaded=slice(0, 20),
                     grf=lambda t: np.column_stack([np.full_like(t, -40.0), np.full_like(t, 520.0)]),
                     cop=lambda t: np.full_like(t, 0.27), events=[("HCR", 1)])
    for seg in SEGMENTS:
        assert np.all(m.acc[seg] == 0.0) and np.all(m.alpha[seg] == 0.0)
    res = winter_joint_moments(write_tables(tmp_path, m))
    fx, fy = -40.0, 520.0
    for j, joint in enumerate(JOINTS):
        jx, jy = m.joints[joint][0]
        gravity = G * sum(MASS[i] * (m.com[SEGMENTS[i]][0, 0] - jx) for i in range(j, 3))
        grf = (0.27 - jx) * fy - (0.0 - jy) * fx
        np.testing.assert_allclose(res.moment_Nm[j], gravity - grf, rtol=0, atol=1e-9)
    assert np.all(np.isnan(res.gait_cycle_pct))  # one heel contact: no cycle
    assert res.grf_known.all() and res.loaded.all()


# --- (iii) swing: the free foot ---------------------------------------------------------------------
def test_swing_with_zero_grf_is_the_free_body_result(tmp_path: Path) -> None:
    m = _general_motion(loaded=False)
    res = winter_joint_moments(write_tables(tmp_path, m))
    assert not res.loaded.any() and np.all(res.grf_N == 0.0) and np.all(np.isnan(res.cop_x_m))
    g = np.array([0.0, -G])
    foot = "foot"
    f = MASS[2] * (m.acc[foot] - g)
    np.testing.assert_allclose(res.force("ankle"), f, rtol=0, atol=1e-12)
    d = m.com[foot] - m.joints["ankle"]
    free_body = INERTIA["table_4_1"][foot] * m.alpha[foot] + d[:, 0] * f[:, 1] - d[:, 1] * f[:, 0]
    np.testing.assert_allclose(res.moment("ankle"), free_body, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.moment_Nm, chain_oracle(m, INERTIA["table_4_1"]), rtol=0, atol=1e-9)


def test_heel_contact_off_the_plate_marks_the_grf_unknown(tmp_path: Path) -> None:
    res = winter_joint_moments(write_tables(tmp_path, _general_motion(loaded=True)))
    assert np.array_equal(np.flatnonzero(~res.grf_known) + 1, np.arange(36, 41))
    np.testing.assert_allclose(res.gait_cycle_pct, (res.frame - 5) / 31 * 100, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.time_s, (res.frame - 1) * DT, rtol=0, atol=1e-15)
    peaks = clinical_peaks(res)
    assert [p.sense for p in peaks] == ["hip_extensor", "hip_flexor", "knee_extensor", "knee_flexor",
                                        "ankle_plantarflexor", "ankle_dorsiflexor"]
    assert all(5 <= p.frame <= 35 for p in peaks)
    for p in peaks:
        k = p.frame - 1
        window = res.clinical(p.joint)[4:35]
        assert p.value_Nm_per_kg == pytest.approx(res.clinical(p.joint)[k])
        assert p.value_Nm_per_kg == (window.max() if p.sense.endswith(("extensor", "plantarflexor"))
                                     else window.min())


def test_in_memory_api_matches_the_file_route(tmp_path: Path) -> None:
    folder = write_tables(tmp_path, _general_motion(loaded=True))
    kin = load_winter_kinematics(folder)
    plate = load_winter_force_plate(folder)
    params = LegSegmentParameters(MASS, np.array([0.06, 0.04, 0.003]), "custom", BODY)
    res = leg_inverse_dynamics(kin, plate, params)
    assert np.array_equal(res.moment_Nm, winter_joint_moments(folder).moment_Nm)
    grf = np.column_stack([plate.horizontal_N, plate.vertical_N])
    moment, force = bottom_up_inverse_dynamics(kin, grf, plate.cop_x_m, params)
    assert np.array_equal(moment, res.moment_Nm) and np.array_equal(force, res.force_N)
    # Zero gravity and zero inertia: a still chain with no ground load carries nothing.
    still = replace(kin, segments=tuple(replace(s, alpha_rad_s2=0 * s.alpha_rad_s2,
                                                com_acceleration_m_s2=0 * s.com_acceleration_m_s2)
                                        for s in kin.segments))
    moment, force = bottom_up_inverse_dynamics(still, np.zeros((40, 2)), np.full(40, np.nan), params, 0.0)
    assert np.all(moment == 0.0) and np.all(force == 0.0)
    with pytest.raises(ParameterError, match="cop_x_m"):
        bottom_up_inverse_dynamics(kin, grf, np.full(40, np.nan), params)
    with pytest.raises(ParameterError, match="grf_N"):
        bottom_up_inverse_dynamics(kin, grf[:-1], plate.cop_x_m, params)
    with pytest.raises(ParameterError, match="mass_kg"):
        LegSegmentParameters(np.array([1.0, -1.0, 1.0]), np.ones(3), "custom", BODY)


def test_result_is_frozen_and_read_only(tmp_path: Path) -> None:
    res = winter_joint_moments(write_tables(tmp_path, _general_motion(loaded=True)))
    with pytest.raises(AttributeError):
        res.moment_Nm = res.moment_Nm  # type: ignore[misc]
    for name in ("moment_Nm", "force_N", "clinical_Nm", "clinical_Nm_per_kg", "time_s", "gait_cycle_pct",
                 "grf_N", "grf_known"):
        with pytest.raises(ValueError):
            getattr(res, name).flat[0] = 1
    with pytest.raises(ParameterError, match="joint"):
        res.moment("elbow")


# --- (iv) sign conventions -------------------------------------------------------------------------
def test_clinical_conversion_follows_provenance(tmp_path: Path) -> None:
    """PROVENANCE §4: ankle plantarflexor = −M(ankle, on foot), knee extensor = +M(knee, on leg),
    hip extensor = −M(hip, on thigh)."""
    assert dict(zip(JOINTS, CLINICAL_SIGN, strict=True)) == {"hip": -1.0, "knee": 1.0, "ankle": -1.0}
    res = winter_joint_moments(write_tables(tmp_path, _general_motion(loaded=True)))
    np.testing.assert_array_equal(res.clinical("ankle", per_kg=False), -res.moment("ankle"))
    np.testing.assert_array_equal(res.clinical("knee", per_kg=False), res.moment("knee"))
    np.testing.assert_array_equal(res.clinical("hip", per_kg=False), -res.moment("hip"))
    np.testing.assert_allclose(res.clinical_Nm_per_kg, res.clinical_Nm / BODY, rtol=1e-15)


def test_clinical_signs_have_their_physical_meaning(tmp_path: Path) -> None:
    """A still, crouched stance, a large vertical GRF (gravity of the leg negligible beside it) under
    the forefoot: the ground pushes the toes up (plantarflexors must hold), passes behind the
    forward knee (extensors must hold) and in front of the hip (hip extensors must hold)."""
    # Hip at x = 0.2; thigh down and forward to the knee (knee ahead), leg back down to the ankle.
    m = chain_motion(10, _fixed_hip(0.2, 0.8), _const(math.radians(115)), _const(math.radians(75)),
                     _const(math.radians(170)), loaded=slice(0, 10),
                     grf=lambda t: np.column_stack([np.zeros_like(t), np.full_like(t, 2000.0)]),
                     cop=lambda t: np.full_like(t, 0.0), events=[("HCR", 1)])
    knee_x, ankle_x = m.joints["knee"][0, 0], m.joints["ankle"][0, 0]
    cop = ankle_x + 0.08  # under the forefoot
    assert ankle_x < cop < knee_x and cop > 0.2  # behind the knee, in front of the hip
    m.cop[:] = cop
    res = winter_joint_moments(write_tables(tmp_path, m))
    assert np.all(res.clinical("ankle") > 0.5)  # plantarflexor
    assert np.all(res.clinical("knee") > 0.5)  # extensor
    assert np.all(res.clinical("hip") > 0.1)  # extensor


# --- (v) bad files ----------------------------------------------------------------------------------
def _edit(path: Path, row: int, column: str, value: str) -> None:
    lines = list(csv.reader(path.read_text(encoding="utf-8").splitlines()))
    lines[row][lines[0].index(column)] = value
    with path.open("w", newline="", encoding="utf-8") as fh:
        csv.writer(fh).writerows(lines)


@pytest.fixture
def tables(tmp_path: Path) -> Path:
    return write_tables(tmp_path / "t", _general_motion(loaded=True))


def test_missing_folder_and_file(tmp_path: Path, tables: Path) -> None:
    with pytest.raises(DataFileError, match="folder of Winter"):
        load_winter_kinematics(tmp_path / "nowhere")
    (tables / "winter2009_A2_filtered_markers.csv").unlink()
    with pytest.raises(DataFileError, match=r"winter2009_A2_filtered_markers\.csv: file not found"):
        load_winter_kinematics(tables)


@pytest.mark.parametrize(("file", "row", "column", "value", "message"), [
    ("winter2009_A3_segment_kinematics.csv", 7, "leg_com_ax_m_s2", "abc", "not a number: 'abc'"),
    ("winter2009_A3_segment_kinematics.csv", 3, "thigh_alpha_rad_s2", "", "missing or NaN value"),
    ("winter2009_A3_segment_kinematics.csv", 4, "foot_com_y_m", "inf", "not a finite number"),
    ("winter2009_A2_filtered_markers.csv", 12, "ankle_lateral_malleolus_y_m", "nan", "missing or NaN"),
    ("winter2009_A3_segment_kinematics.csv", 9, "time_s", "0.5", "does not match frame 9"),
    ("winter2009_A3_segment_kinematics.csv", 6, "frame", "7", "frame 7 out of order"),
])
def test_bad_cells_name_file_column_and_row(tables: Path, file: str, row: int, column: str, value: str,
                                           message: str) -> None:
    _edit(tables / file, row, column, value)
    with pytest.raises(DataFileError, match=message) as info:
        winter_joint_moments(tables)
    err = info.value
    assert Path(err.path).name == file and err.column == column and err.row == row
    assert f"column {column!r}, row {row}" in str(err)


def test_missing_column_is_named(tables: Path) -> None:
    path = tables / "winter2009_A3_segment_kinematics.csv"
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace("leg_alpha_rad_s2", "leg_alpha"), encoding="utf-8")
    with pytest.raises(DataFileError, match="missing column") as info:
        load_winter_kinematics(tables)
    assert info.value.column == "leg_alpha_rad_s2"


def test_tables_of_different_length(tables: Path) -> None:
    path = tables / "winter2009_A2_filtered_markers.csv"
    path.write_text("\n".join(path.read_text(encoding="utf-8").splitlines()[:-3]) + "\n", encoding="utf-8")
    with pytest.raises(DataFileError, match="has 37 frames"):
        load_winter_kinematics(tables)


def test_segment_parameter_files(tables: Path) -> None:
    with pytest.raises(ParameterError, match="inertia"):
        winter_leg_parameters("dempster", tables)
    path = tables / "winter_anthropometrics_table4_1.csv"
    path.write_text(path.read_text(encoding="utf-8").replace("Thigh", "Thighs"), encoding="utf-8")
    with pytest.raises(DataFileError, match="no row with segment = 'Thigh'"):
        winter_leg_parameters(data_dir=tables)
    path = tables / "winter2009_subject_segment_parameters.csv"
    _edit(path, 2, "inertia_com_implied_by_tables_A3_A5_kg_m2", "-0.035")
    path2 = tables / "winter_anthropometrics_table4_1.csv"
    path2.write_text(path2.read_text(encoding="utf-8").replace("Thighs", "Thigh"), encoding="utf-8")
    with pytest.raises(DataFileError, match="expected a number > 0") as info:
        winter_leg_parameters("implied_by_tables", tables)
    assert info.value.row == 2


def test_force_plate_problems_come_from_its_loader(tables: Path) -> None:
    _edit(tables / "winter2009_A5_grf_cop.csv", 10, "cop_x_m", "")
    with pytest.raises(DataFileError, match="centre of pressure missing") as info:
        winter_joint_moments(tables)
    assert info.value.row == 10


# --- Winter's data ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def winter() -> HumanJointMoments:
    return winter_joint_moments(WINTER_DIR)


def _peaks(res: HumanJointMoments) -> dict[str, human.JointMomentPeak]:
    return {p.sense: p for p in clinical_peaks(res, 28, 97)}


def test_winter_data_shape_and_time_base(winter: HumanJointMoments) -> None:
    assert winter.n_frames == 106
    assert winter.moment_Nm.shape == (3, 106) and winter.force_N.shape == (3, 106, 2)
    np.testing.assert_allclose(winter.gait_cycle_pct, (winter.frame - 28) / 69 * 100, atol=1e-12)
    kin = load_winter_kinematics(WINTER_DIR)
    assert np.all(np.abs(kin.printed_time_s - winter.time_s) <= 0.0005 + 1e-9)
    # The plate caught one step: frames 97-106 are on the floor off the plate.
    assert np.array_equal(np.flatnonzero(~winter.grf_known) + 1, np.arange(97, 107))
    assert np.array_equal(np.flatnonzero(winter.loaded) + 1, np.arange(28, 70))
    np.testing.assert_allclose(winter.parameters.mass_kg, [5.67, 2.63655, 0.82215], atol=1e-12)
    np.testing.assert_allclose(winter.parameters.inertia_kg_m2, [0.05816, 0.04177, 0.00273])
    implied = winter_leg_parameters("implied_by_tables", WINTER_DIR)
    np.testing.assert_allclose(implied.inertia_kg_m2, [0.05348, 0.0350, 0.00279])


def test_winter_whole_chain_identity(winter: HumanJointMoments) -> None:
    """On the real data, the recursion equals the moment about each joint of every load below it."""
    kin = load_winter_kinematics(WINTER_DIR)
    m = Motion(joints={j: kin.joint_centre(j) for j in JOINTS},
               angle={s: kin.segment(s).angle_rad for s in SEGMENTS},
               omega={s: kin.segment(s).omega_rad_s for s in SEGMENTS},
               alpha={s: kin.segment(s).alpha_rad_s2 for s in SEGMENTS},
               com={s: kin.segment(s).com_m for s in SEGMENTS},
               vel={s: kin.segment(s).com_velocity_m_s for s in SEGMENTS},
               acc={s: kin.segment(s).com_acceleration_m_s2 for s in SEGMENTS},
               grf=np.asarray(winter.grf_N), cop=np.asarray(winter.cop_x_m), events=[])
    inertia = dict(zip(SEGMENTS, winter.parameters.inertia_kg_m2, strict=True))
    oracle = chain_oracle(m, inertia, np.asarray(winter.parameters.mass_kg))
    np.testing.assert_allclose(winter.moment_Nm, oracle, rtol=0, atol=1e-9)


def test_winter_peaks_have_the_normal_gait_shape(winter: HumanJointMoments) -> None:
    """Loose physiological bounds (Winter's normal adult gait: ankle plantarflexor ≈ 1.3–1.6 N m/kg
    in late stance, knee extensor in early stance, hip extensor at/after heel contact and a hip
    flexor moment in late stance). Measured here (Table 4.1 inertias), stride frames 28–96:
    ankle plantarflexor +1.58 N m/kg at 47.8 %, dorsiflexor −0.15 at 2.9 %; knee extensor +0.66 at
    13.0 %, flexor −0.60 at 0 % (late-swing deceleration carried into heel contact); hip extensor
    +0.97 at 0 %, flexor −0.66 at 49.3 %."""
    p = _peaks(winter)
    print("\nbottom-up peaks, stride frames 28-96: " + "; ".join(
        f"{k} {v.value_Nm_per_kg:+.3f} N·m/kg at {v.gait_cycle_pct:.1f} %" for k, v in p.items()))
    ankle = p["ankle_plantarflexor"]
    assert 1.2 < ankle.value_Nm_per_kg < 1.8 and 40.0 <= ankle.gait_cycle_pct <= 55.0
    assert -0.4 < p["ankle_dorsiflexor"].value_Nm_per_kg < 0.0 and p["ankle_dorsiflexor"].gait_cycle_pct < 15
    knee = p["knee_extensor"]
    assert 0.3 < knee.value_Nm_per_kg < 1.2 and 5.0 <= knee.gait_cycle_pct <= 25.0
    assert -1.0 < p["knee_flexor"].value_Nm_per_kg < -0.2
    hip = p["hip_extensor"]
    assert 0.4 < hip.value_Nm_per_kg < 1.5 and hip.gait_cycle_pct <= 15.0
    flexor = p["hip_flexor"]
    assert -1.2 < flexor.value_Nm_per_kg < -0.3 and 35.0 <= flexor.gait_cycle_pct <= 62.0
    # The peaks are those of the stride's frames with known GRF (frame 97 is left out).
    assert all(28 <= q.frame <= 96 for q in p.values())


def test_winter_swing_foot_is_nearly_unloaded(winter: HumanJointMoments) -> None:
    """Swing (frames 70–96): the ankle carries only the light foot, |M| < 0.05 N m/kg, and the ankle
    force is the foot's m (a − g), a few tens of newtons at most."""
    swing = (winter.frame >= 70) & (winter.frame <= 96)
    assert np.all(np.abs(winter.clinical("ankle")[swing]) < 0.05)
    kin = load_winter_kinematics(WINTER_DIR)
    foot = kin.segment("foot")
    expected = winter.parameters.mass_kg[2] * (foot.com_acceleration_m_s2 - np.array([0.0, -G]))
    np.testing.assert_allclose(winter.force("ankle")[swing], expected[swing], rtol=0, atol=1e-12)
    assert np.all(np.linalg.norm(winter.force("ankle")[swing], axis=1) < 60.0)


def test_winter_inertia_choice_matters_little(winter: HumanJointMoments) -> None:
    """The sets differ by ΔI = 0.0047 (thigh), 0.0068 (leg), 0.00006 (foot) kg m²; measured: at most
    0.53 N m (hip), 0.60 N m (knee, 0.011 N m/kg), 0.009 N m (ankle), in late swing (frames 71, 93),
    where the leg's α reaches 90 rad/s². The peaks move by < 0.005 N m/kg."""
    implied = winter_joint_moments(WINTER_DIR, inertia="implied_by_tables")
    diff = np.abs(implied.clinical_Nm - winter.clinical_Nm)
    assert diff.max() < 0.7
    assert np.all(diff[2] < 0.02)
    p, q = _peaks(winter), _peaks(implied)
    assert all(abs(p[k].value_Nm_per_kg - q[k].value_Nm_per_kg) < 0.005 for k in p)


def test_winter_stance_joint_forces_carry_the_body(winter: HumanJointMoments) -> None:
    """Mid-stance: the force on the foot at the ankle is ≈ −GRF (the foot is light), pointing down;
    the hip force on the thigh is downward too (it carries the body above)."""
    stance = (winter.frame >= 30) & (winter.frame <= 65)
    ankle = winter.force("ankle")[stance]
    assert np.all(ankle[:, 1] < 0.0)
    np.testing.assert_allclose(ankle, -winter.grf_N[stance], atol=40.0)
    assert np.all(winter.force("hip")[stance, 1] < -100.0)
