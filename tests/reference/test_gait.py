"""Joint-angle loaders, gait events and strides (paper §2.2.1): Winter's tables and bad files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from sagittal.errors import DataFileError, ParameterError
from sagittal.reference import gait
from sagittal.reference.gait import (
    JointAngles,
    detect_gait_events,
    left_from_right,
    load_joint_angle_csv,
    load_opensim_motion,
    load_winter_angles,
    normalise_stride,
)
from tests.support import WINTER_DIR

DT = gait.WINTER_FRAME_INTERVAL_S


def _winter_grf() -> tuple[np.ndarray, np.ndarray]:
    table = np.genfromtxt(WINTER_DIR / "winter2009_A5_grf_cop.csv", delimiter=",", names=True)
    return (table["frame"] - 1) * DT, table["grf_vertical_N"]


# --- Winter's tables -----------------------------------------------------------------------------
def test_default_folder_is_the_packaged_copy(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(gait.WINTER_DIR_ENV, raising=False)
    expected = Path(gait.__file__).resolve().parents[1] / "data" / "winter2009"
    assert gait.default_winter_dir() == expected == gait.PACKAGED_WINTER_DIR
    assert (expected / "winter2009_A4_joint_angles.csv").is_file()
    assert expected == WINTER_DIR  # the same folder tests/support.py names


def test_environment_variable_moves_the_folder(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv(gait.WINTER_DIR_ENV, str(tmp_path))
    assert gait.default_winter_dir() == tmp_path
    with pytest.raises(DataFileError) as err:
        load_winter_angles()
    assert str(tmp_path / "winter2009_A4_joint_angles.csv") in str(err.value)
    assert "file not found" in str(err.value)


def test_missing_folder_is_named(tmp_path: Path) -> None:
    missing = tmp_path / "no_such_folder"
    with pytest.raises(DataFileError) as err:
        load_winter_angles(missing)
    assert err.value.path == str(missing)
    assert "folder of Winter (2009) tables not found" in str(err.value)
    assert gait.WINTER_DIR_ENV in str(err.value)


def test_winter_angles_events_and_units() -> None:
    w = load_winter_angles(WINTER_DIR)
    assert w.angles.n_samples == 106 and w.angles.side == "right"
    assert np.array_equal(w.frames, np.arange(1, 107))
    assert w.heel_strike_frames == (28, 97) and w.toe_off_frames == (1, 70)
    assert w.events.heel_strike_s == pytest.approx([0.386, 1.373], abs=5e-4)
    assert w.events.toe_off_s == pytest.approx([0.0, 0.987], abs=5e-4)
    # radians inside: the stride's peaks of PROVENANCE §6 (knee 66.6° in swing, hip +22.6°/−6.2°)
    stride = slice(27, 97)
    assert math.degrees(w.angles.knee_flexion[stride].max()) == pytest.approx(66.6, abs=0.05)
    assert math.degrees(w.angles.hip_flexion[stride].max()) == pytest.approx(22.6, abs=0.05)
    assert math.degrees(w.angles.hip_flexion[stride].min()) == pytest.approx(-6.2, abs=0.05)
    assert math.degrees(w.angles.ankle_dorsiflexion[stride].min()) == pytest.approx(-20.5, abs=0.05)
    assert w.omega_rad_s.shape == w.alpha_rad_s2.shape == (3, 106)
    # ω is the tabulated rad/s: it matches the central difference of the angles
    q = w.angles.as_array()
    central = (q[:, 2:] - q[:, :-2]) / (2 * DT)
    assert np.max(np.abs(central - w.omega_rad_s[:, 1:-1])) < 0.1
    with pytest.raises(ValueError):
        w.angles.hip_flexion[0] = 1.0  # read-only


def test_the_printed_times_fix_the_frame_interval() -> None:
    """0.0143 s is the only interval that reproduces all 106 printed (1 ms) times."""
    table = np.genfromtxt(WINTER_DIR / "winter2009_A4_joint_angles.csv", delimiter=",", names=True)
    k = table["frame"][1:] - 1
    low = np.max((table["time_s"][1:] - 0.0005) / k)
    high = np.min((table["time_s"][1:] + 0.0005) / k)
    assert low - 1e-12 <= DT <= high + 1e-12 and abs(high - low) < 1e-12
    assert not low <= 1.501 / 105 <= high  # PROVENANCE's 0.0142952 s


# --- CSV layout ----------------------------------------------------------------------------------
HEADER = "time_s,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg"


def _gait_rows(n: int = 20, unit: str = "deg") -> list[str]:
    t = np.arange(n) * 0.01
    hip, knee, ankle = 20 * np.sin(6 * t), 30 + 30 * np.sin(6 * t), -10 * np.cos(6 * t)
    if unit == "rad":
        hip, knee, ankle = np.radians(hip), np.radians(knee), np.radians(ankle)
    return [f"{a:.6f},{b:.8f},{c:.8f},{d:.8f}" for a, b, c, d in zip(t, hip, knee, ankle, strict=True)]


def _write(tmp_path: Path, lines: list[str], name: str = "angles.csv") -> Path:
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_csv_in_degrees_and_radians_give_the_same_angles(tmp_path: Path) -> None:
    deg = load_joint_angle_csv(_write(tmp_path, [HEADER, *_gait_rows()], "deg.csv"))
    rad_header = HEADER.replace("_deg", "_rad")
    rad = load_joint_angle_csv(_write(tmp_path, [rad_header, *_gait_rows(unit="rad")], "rad.csv"))
    assert deg.side == rad.side == "right"
    assert np.allclose(deg.as_array(), rad.as_array(), atol=1e-7)
    assert deg.knee_flexion.max() == pytest.approx(math.radians(30 + 30 * math.sin(6 * 0.19)), abs=1e-7)
    assert deg.source.endswith("deg.csv")


def test_csv_side_comment_column_order_and_extra_columns(tmp_path: Path) -> None:
    lines = ["# recorded 2024", "# side: left",
             "ankle_dorsiflexion_rad,note,time_s,knee_flexion_deg,hip_flexion_deg"]
    lines += ["-0.1,a,0.0,10,5", "-0.2,b,0.1,20,6", "-0.05,c,0.2,65,7"]
    angles = load_joint_angle_csv(_write(tmp_path, lines))
    assert angles.side == "left"
    assert np.allclose(angles.ankle_dorsiflexion, [-0.1, -0.2, -0.05])
    assert np.allclose(np.degrees(angles.knee_flexion), [10, 20, 65])


def _csv_error(tmp_path: Path, lines: list[str], **kwargs: object) -> DataFileError:
    path = _write(tmp_path, lines)
    with pytest.raises(DataFileError) as err:
        load_joint_angle_csv(path, **kwargs)  # type: ignore[arg-type]
    assert str(path) in str(err.value)
    return err.value


def test_csv_missing_column(tmp_path: Path) -> None:
    err = _csv_error(tmp_path, ["time_s,hip_flexion_deg,ankle_dorsiflexion_deg", "0,1,2", "1,2,3"])
    assert err.column == "knee_flexion_deg" and "missing column" in err.problem
    assert "knee_flexion_deg" in str(err)


def test_csv_nan_names_column_and_row(tmp_path: Path) -> None:
    rows = _gait_rows()
    rows[6] = rows[6].split(",")[0] + ",NaN," + ",".join(rows[6].split(",")[2:])
    err = _csv_error(tmp_path, [HEADER, *rows])
    assert (err.column, err.row) == ("hip_flexion_deg", 7)
    assert "NaN" in err.problem and "column 'hip_flexion_deg', row 7" in str(err)


def test_csv_empty_cell_and_text(tmp_path: Path) -> None:
    err = _csv_error(tmp_path, [HEADER, "0,1,2,3", "0.1,1,,3"])
    assert (err.column, err.row) == ("knee_flexion_deg", 2)
    err = _csv_error(tmp_path, [HEADER, "0,1,2,3", "0.1,1,2,abc"])
    assert (err.column, err.row) == ("ankle_dorsiflexion_deg", 2) and "not a number" in err.problem


def test_csv_time_not_increasing_names_the_row(tmp_path: Path) -> None:
    rows = _gait_rows()
    rows[9] = "0.05" + rows[9][rows[9].index(","):]
    err = _csv_error(tmp_path, [HEADER, *rows])
    assert (err.column, err.row) == ("time_s", 10)
    assert "time is not increasing (0.05 after 0.08)" in err.problem


def test_csv_needs_two_rows(tmp_path: Path) -> None:
    err = _csv_error(tmp_path, [HEADER, "0,1,2,3"])
    assert "at least 2" in err.problem
    err = _csv_error(tmp_path, [HEADER])
    assert "0 data row" in err.problem


def test_csv_short_row(tmp_path: Path) -> None:
    err = _csv_error(tmp_path, [HEADER, "0,1,2,3", "0.1,1,2"])
    assert err.row == 2 and "3 fields" in err.problem


def test_csv_degrees_under_a_radian_header(tmp_path: Path) -> None:
    header = HEADER.replace("knee_flexion_deg", "knee_flexion_rad")
    rows = [f"{i * 0.01},{5 + i},{0.2 + 0.1 * i},{-3}" for i in range(5)]
    rows[3] = "0.03,8,45.0,-3"
    err = _csv_error(tmp_path, [header, *rows])
    assert (err.column, err.row) == ("knee_flexion_rad", 4)
    assert "exceeds 2π" in err.problem and "look like degrees" in err.problem
    assert load_joint_angle_csv(_write(tmp_path, [header, *rows]), check_units=False).knee_flexion[3] == 45.0


def test_csv_radians_under_a_degree_header(tmp_path: Path) -> None:
    rows = _gait_rows(unit="rad")
    err = _csv_error(tmp_path, [HEADER, *rows])
    assert err.column == "hip_flexion_deg" and err.row is None
    assert "within ±0.5" in err.problem and "look like radians" in err.problem


def test_csv_both_units_for_one_angle(tmp_path: Path) -> None:
    err = _csv_error(tmp_path, [HEADER + ",hip_flexion_rad", "0,1,2,3,0", "1,2,3,4,0"])
    assert "both" in err.problem and err.column == "hip_flexion_rad"


def test_csv_bad_side(tmp_path: Path) -> None:
    err = _csv_error(tmp_path, ["# side: middle", HEADER, *_gait_rows()])
    assert "side" in err.problem


# --- OpenSim -------------------------------------------------------------------------------------
def _mot(tmp_path: Path, body: list[str], header: list[str] | None = None, name: str = "walk.mot") -> Path:
    head = header if header is not None else ["walk_ik", "version=1", "nRows=3", "inDegrees=yes"]
    return _write(tmp_path, [*head, "endheader", *body], name)


LABELS = "time\thip_flexion_r\tknee_angle_r\tankle_angle_r\thip_flexion_l\tknee_angle_l\tankle_angle_l"
ROWS = ["0.00\t20.0\t-5.0\t2.0\t-10.0\t-60.0\t-15.0",
        "0.01\t21.0\t-6.0\t3.0\t-9.0\t-62.0\t-14.0",
        "0.02\t22.0\t-8.0\t4.0\t-8.0\t-63.0\t-13.0"]


def test_opensim_gait2392_knee_is_negative_in_flexion(tmp_path: Path) -> None:
    path = _mot(tmp_path, [LABELS, *ROWS])
    right = load_opensim_motion(path)
    assert np.allclose(np.degrees(right.knee_flexion), [5, 6, 8])  # default sign −1 (gait2392)
    assert np.allclose(np.degrees(right.hip_flexion), [20, 21, 22])
    assert np.allclose(np.degrees(right.ankle_dorsiflexion), [2, 3, 4])
    left = load_opensim_motion(path, "left")
    assert left.side == "left" and np.allclose(np.degrees(left.knee_flexion), [60, 62, 63])
    rajagopal = load_opensim_motion(path, "left", knee_flexion_sign=+1)
    assert np.allclose(np.degrees(rajagopal.knee_flexion), [-60, -62, -63])
    with pytest.raises(ParameterError):
        load_opensim_motion(path, knee_flexion_sign=2)


def test_opensim_radians_and_version4_labels(tmp_path: Path) -> None:
    labels = "time\t/jointset/hip_r/hip_flexion_r/value\t/jointset/knee_r/knee_angle_r/value\t" \
             "/jointset/ankle_r/ankle_angle_r/value"
    rows = ["0.0\t0.3\t0.1\t-0.2", "0.01\t0.31\t0.5\t-0.21"]
    path = _mot(tmp_path, [labels, *rows], ["Coordinates", "inDegrees=no"], "walk.sto")
    angles = load_opensim_motion(path, knee_flexion_sign=+1)
    assert np.allclose(angles.knee_flexion, [0.1, 0.5]) and np.allclose(angles.hip_flexion, [0.3, 0.31])


def test_opensim_old_header_without_indegrees(tmp_path: Path) -> None:
    path = _mot(tmp_path, [LABELS, *ROWS], ["name walk", "datacolumns 7", "range 0 0.02"])
    with pytest.raises(DataFileError) as err:
        load_opensim_motion(path)
    assert "inDegrees" in err.value.problem and err.value.path == str(path)
    assert load_opensim_motion(path, in_degrees=True).hip_flexion[0] == pytest.approx(math.radians(20))


def _mot_error(tmp_path: Path, body: list[str], header: list[str] | None = None) -> DataFileError:
    path = _mot(tmp_path, body, header)
    with pytest.raises(DataFileError) as err:
        load_opensim_motion(path)
    assert str(path) in str(err.value)
    return err.value


def test_opensim_bad_files(tmp_path: Path) -> None:
    err = _mot_error(tmp_path, [LABELS.replace("knee_angle_r", "knee_r"), *ROWS])
    assert err.column == "knee_angle_r" and "missing column" in err.problem
    rows = list(ROWS)
    rows[1] = rows[1].replace("21.0", "nan")
    err = _mot_error(tmp_path, [LABELS, *rows])
    assert (err.column, err.row) == ("hip_flexion_r", 2)
    rows = list(ROWS)
    rows[2] = rows[2].replace("0.02", "0.005", 1)
    err = _mot_error(tmp_path, [LABELS, *rows])
    assert (err.column, err.row) == ("time", 3) and "not increasing" in err.problem
    err = _mot_error(tmp_path, [LABELS, ROWS[0]])
    assert "at least 2" in err.problem
    radians = ["0.00\t0.30\t-0.1\t0.03\t-0.2\t-1.0\t-0.3", "0.01\t0.31\t-0.1\t0.05\t-0.2\t-1.1\t-0.3"]
    err = _mot_error(tmp_path, [LABELS, *radians])
    assert err.column == "hip_flexion_r" and "look like radians" in err.problem
    err = _mot_error(tmp_path, [LABELS, *ROWS], ["inDegrees=no"])
    assert (err.column, err.row) == ("hip_flexion_r", 1) and "exceeds 2π" in err.problem
    path = _write(tmp_path, ["version=1", LABELS, *ROWS], "noend.mot")
    with pytest.raises(DataFileError, match="endheader"):
        load_opensim_motion(path)


# --- events and strides --------------------------------------------------------------------------
def test_events_from_winter_vertical_grf() -> None:
    time_s, fy = _winter_grf()
    events = detect_gait_events(time_s, fy, threshold_N=20.0)
    print(f"Winter A.5, 20 N threshold: heel strike {events.heel_strike_s[0]:.4f} s (table 0.386), "
          f"toe off {events.toe_off_s[0]:.4f} s (table 0.987)")
    assert events.heel_strike_s.size == 1 and events.toe_off_s.size == 1
    assert abs(events.heel_strike_s[0] - 0.386) < DT
    assert abs(events.toe_off_s[0] - 0.987) < DT
    # linear interpolation: between the last unloaded and the first loaded frame (27, 28) ...
    assert 26 * DT < events.heel_strike_s[0] < 27 * DT
    assert events.heel_strike_s[0] == pytest.approx(26 * DT + 20.0 / fy[27] * DT, rel=1e-12)
    # ... and between the last loaded and the first unloaded one (69, 70)
    assert 68 * DT < events.toe_off_s[0] < 69 * DT


def test_events_interpolate_linearly() -> None:
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    f = np.array([0.0, 100.0, 100.0, 0.0, 50.0])
    events = detect_gait_events(t, f, threshold_N=25.0, side="left")
    assert np.allclose(events.heel_strike_s, [0.25, 3.5])
    assert np.allclose(events.toe_off_s, [2.75])
    assert events.side == "left"
    with pytest.raises(ParameterError):
        detect_gait_events(t, f[:-1])
    with pytest.raises(ParameterError):
        detect_gait_events(t[::-1], f)


def test_normalise_stride_and_the_left_side() -> None:
    w = load_winter_angles(WINTER_DIR)
    hs = w.events.heel_strike_s
    stride = normalise_stride(w.angles, hs[0], hs[1], n_points=69)
    assert stride.cycle_pct[0] == 0.0 and stride.cycle_pct[-1] < 100.0
    assert stride.stride_time_s == pytest.approx(69 * DT)
    # 69 points on a 69-frame stride land on the frames themselves
    assert np.allclose(stride.as_array(), w.angles.as_array()[:, 27:96], atol=1e-12)
    left = left_from_right(stride)
    assert left.side == "left" and "symmetry assumed" in left.source
    # 50 % of 69 frames is 34.5 frames: each left sample is the mean of two right samples
    right = stride.as_array()
    expected = 0.5 * (np.roll(right, 35, axis=1) + np.roll(right, 34, axis=1))
    assert np.allclose(left.as_array(), expected, atol=1e-12)


def test_left_from_right_is_a_rotation_on_an_even_grid() -> None:
    t = np.linspace(0.0, 1.0, 201)
    angles = JointAngles(t, np.sin(2 * np.pi * t), np.cos(2 * np.pi * t), t * 0.1)
    stride = normalise_stride(angles, 0.0, 1.0, n_points=100)
    left = left_from_right(stride, shift=0.5)
    assert np.allclose(left.hip_flexion, np.roll(stride.hip_flexion, 50), atol=1e-12)
    assert np.allclose(left.hip_flexion, -stride.hip_flexion, atol=1e-3)  # half a period of a sine
    with pytest.raises(ParameterError):
        left_from_right(left)
    with pytest.raises(ParameterError):
        left_from_right(stride, shift=1.0)
    with pytest.raises(ParameterError):
        normalise_stride(angles, 0.5, 1.5)


def test_joint_angles_validate() -> None:
    t = np.arange(3.0)
    with pytest.raises(ParameterError):
        JointAngles(t, np.zeros(3), np.zeros(2), np.zeros(3))
    with pytest.raises(ParameterError):
        JointAngles(t, np.zeros(3), np.zeros(3), np.zeros(3), side="up")
    with pytest.raises(ParameterError):
        JointAngles(np.array([0.0, 2.0, 1.0]), np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ParameterError):
        JointAngles(t, np.array([0.0, np.nan, 0.0]), np.zeros(3), np.zeros(3))
