"""Winter's (2009) Table A.5 force plate: loading, location of the data, and errors on bad files."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from sagittal.errors import DataFileError
from sagittal.reference import force_plate as fp
from tests.support import WINTER_DIR

GRF = "winter2009_A5_grf_cop.csv"
EVENTS = "winter2009_events.csv"


def _copy(tmp_path: Path) -> Path:
    for name in (GRF, EVENTS):
        shutil.copy(WINTER_DIR / name, tmp_path / name)
    return tmp_path


def _edit(path: Path, row: int, column: str, value: str) -> None:
    """Set one cell (1-based data row) of a CSV file."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    cells = lines[row].split(",")
    cells[header.index(column)] = value
    lines[row] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")


def test_default_folder_is_the_shared_winter_folder(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(fp.WINTER_DIR_ENV, raising=False)
    assert fp.winter_data_dir() == WINTER_DIR  # <checkout>/../shared/data/winter2009


def test_loads_the_right_foot_plate() -> None:
    plate = fp.load_winter_force_plate()
    assert plate.time_s.shape == plate.vertical_N.shape == plate.horizontal_N.shape == (106,)
    assert plate.body_weight_N == pytest.approx(56.7 * 9.81)
    assert plate.body_weight_N == pytest.approx(556.2, abs=0.05)
    assert np.all(np.diff(plate.time_s) > 0)
    # PROVENANCE.md §6: peaks of the stride HCR 28 -> HCR 97.
    assert plate.vertical_bw.max() == pytest.approx(1.100, abs=5e-4)
    assert plate.vertical_bw[:50].max() == pytest.approx(1.087, abs=5e-4)
    assert plate.horizontal_bw.min() == pytest.approx(-0.205, abs=5e-4)
    assert plate.horizontal_bw.max() == pytest.approx(0.208, abs=5e-4)
    assert plate.stance_window() == (0.386, 0.987)
    assert int(plate.stance_mask().sum()) == 43  # frames 28..70, toe-off frame included
    loaded = plate.loaded
    assert np.flatnonzero(loaded)[[0, -1]].tolist() == [27, 68]  # frames 28 and 69
    assert np.all(np.isnan(plate.cop_x_m[~loaded])) and np.all(np.isfinite(plate.cop_x_m[loaded]))
    assert plate.cop_x_m[27] == pytest.approx(1.227) and plate.cop_x_m[68] == pytest.approx(1.486)
    names = {e.name: e for e in plate.events}
    assert not names["HCR"].estimate and names["TOL_est"].estimate and names["HCL_est"].estimate
    assert plate.event_times("HCR").tolist() == [0.386, 1.373]
    assert plate.event_times("TOR").tolist() == [0.0, 0.987]
    with pytest.raises(ValueError):
        plate.vertical_N[0] = 1.0  # read-only


def test_folder_from_argument_and_environment(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = _copy(tmp_path)
    assert fp.load_winter_force_plate(folder).source == str(folder / GRF)
    monkeypatch.setenv(fp.WINTER_DIR_ENV, str(folder))
    assert fp.winter_data_dir() == folder
    assert fp.load_winter_force_plate().source == str(folder / GRF)


def test_missing_file_names_the_path(tmp_path: Path) -> None:
    with pytest.raises(DataFileError) as err:
        fp.load_winter_force_plate(tmp_path)
    assert err.value.path == str(tmp_path / GRF)
    assert str(tmp_path / GRF) in str(err.value) and "not found" in str(err.value)


def test_missing_events_file_names_the_path(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    (folder / EVENTS).unlink()
    with pytest.raises(DataFileError, match=r"winter2009_events\.csv: file not found"):
        fp.load_winter_force_plate(folder)


@pytest.mark.parametrize("value", ["", "nan", "abc"])
def test_bad_force_cell_names_column_and_row(tmp_path: Path, value: str) -> None:
    folder = _copy(tmp_path)
    _edit(folder / GRF, 40, "grf_vertical_N", value)
    with pytest.raises(DataFileError) as err:
        fp.load_winter_force_plate(folder)
    assert (err.value.column, err.value.row) == ("grf_vertical_N", 40)
    assert str(err.value).startswith(f"{folder / GRF}, column 'grf_vertical_N', row 40: ")


def test_time_not_increasing_names_column_and_row(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    _edit(folder / GRF, 12, "time_s", "0.1")  # row 11 holds 0.143
    with pytest.raises(DataFileError) as err:
        fp.load_winter_force_plate(folder)
    assert (err.value.column, err.value.row) == ("time_s", 12)
    assert "time is not increasing (0.1 after 0.143)" in str(err.value)


def test_missing_column_and_missing_cop(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    text = (folder / GRF).read_text().replace("grf_horizontal_N", "fx", 1)
    (folder / GRF).write_text(text)
    with pytest.raises(DataFileError) as err:
        fp.load_winter_force_plate(folder)
    assert err.value.column == "grf_horizontal_N" and "missing column" in err.value.problem

    folder = _copy(tmp_path)
    _edit(folder / GRF, 30, "cop_x_m", "")
    with pytest.raises(DataFileError) as err:
        fp.load_winter_force_plate(folder)
    assert (err.value.column, err.value.row) == ("cop_x_m", 30)


def test_events_inconsistent_with_the_plate(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    _edit(folder / EVENTS, 3, "frame", "60")  # TOR at a loaded frame
    with pytest.raises(DataFileError) as err:
        fp.load_winter_force_plate(folder)
    assert err.value.path == str(folder / EVENTS) and (err.value.column, err.value.row) == ("frame", 3)


def test_both_feet_total_is_the_right_foot_plus_itself_half_a_stride_later() -> None:
    plate = fp.load_winter_force_plate()
    hcr = plate.event_times("HCR")
    period = float(hcr[1] - hcr[0])
    frames = plate.time_s - hcr[0]
    stride = (frames >= -1e-9) & (frames < period - 1e-9)
    t = frames[stride]
    total = plate.both_feet_bw(t)
    # At a frame the right force is the plate's own; the left one is the frame half a stride on.
    right = np.array([plate.horizontal_bw[stride], plate.vertical_bw[stride]])
    later = np.array([np.interp(np.mod(t + period / 2, period), np.r_[t, period],
                                np.r_[f[stride], f[stride][0]])
                      for f in (plate.horizontal_bw, plate.vertical_bw)])
    np.testing.assert_allclose(total, right + later, atol=1e-12)
    # Periodic in the stride; about one body weight on average vertically and no net horizontal
    # impulse. Measured: vertical mean 0.958 BW (Winter's plate carries 4 % less than the body
    # weight over the stride), horizontal mean below 0.01 BW.
    np.testing.assert_allclose(plate.both_feet_bw(t + 3 * period), total, atol=1e-12)
    print(f"\nboth feet over the stride: mean vertical {total[1].mean():.4f} BW, "
          f"horizontal {total[0].mean():+.4f} BW")
    assert abs(total[1].mean() - 1.0) < 0.05 and abs(total[0].mean()) < 0.02
    # In right single support (the shifted right foot is in swing) it is the right foot alone.
    single = later[1] == 0.0
    assert single.sum() > 20
    np.testing.assert_allclose(total[:, single], right[:, single], atol=1e-12)
