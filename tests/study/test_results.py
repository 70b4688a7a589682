"""The study's table: a walk's row from its record, parts written whole, read together, never half."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from types import SimpleNamespace

import pyarrow.parquet as pq
import pytest

from sagittal.errors import DataFileError
from sagittal.sim.walk_setup import WalkConfig
from sagittal.study.results import (
    ERROR,
    JOINTS,
    RESULTS_DIR,
    done_ids,
    error_row,
    part_files,
    read_results,
    record_row,
    schema,
    write_part,
)
from sagittal.study.study_config import WALK_FIELDS, point_id, study_from_text
from tests.support.study_rows import made_up_row

SETTINGS = dataclasses.asdict(WalkConfig(cycles=2, push_N_s=3.0))


def _record(status: str) -> SimpleNamespace:
    rms = {j: 0.1 * (k + 1) for k, j in enumerate(JOINTS)}
    metrics = {"rms_error_deg_from_cycle_2": rms,
               "max_error_deg_from_cycle_2": {j: 1.0 + k for k, j in enumerate(JOINTS)},
               "trunk_deg_range_from_cycle_2": [-1.5, 2.5], "heel_strikes": 3, "simulated_s": 1.25,
               "wall_time_s": 4.0, "compile_time_s": 0.5, "phases_visited": ["left_support", "right_support"],
               "heel_strike_errors": [
                   {"time_s": 0.5, "side": "left", "peak_error_deg": 2.0, "decay_s": 0.1},
                   {"time_s": 1.0, "side": "right", "peak_error_deg": 3.0, "decay_s": None}],
               "bounced_landings": [{"time_s": 1.0, "side": "right", "lifted_after_s": 0.006}]}
    return SimpleNamespace(status=status, reason="" if status == "COMPLETED" else "fell at t = 1.5 s",
                           metrics=metrics)


def test_a_walks_row_flattens_its_metrics() -> None:
    record = _record("FALLEN")
    row = record_row(record, "abc", 7, SETTINGS)  # type: ignore[arg-type]
    assert set(row) == set(schema().names)
    assert {k: row[k] for k in WALK_FIELDS} == SETTINGS
    assert (row["point_id"], row["point_index"], row["status"]) == ("abc", 7, "FALLEN")
    assert row["reason"] == record.reason and row["end_time_s"] == row["fall_time_s"] == 1.25
    m = record.metrics
    for j in JOINTS:
        assert row[f"rms_{j}_deg"] == m["rms_error_deg_from_cycle_2"][j]
        assert row[f"max_{j}_deg"] == m["max_error_deg_from_cycle_2"][j]
    rms = list(m["rms_error_deg_from_cycle_2"].values())
    assert row["rms_mean_deg"] == pytest.approx(sum(rms) / 6) and row["rms_max_deg"] == max(rms)
    assert (row["trunk_min_deg"], row["trunk_max_deg"], row["heel_strikes"]) == (-1.5, 2.5, 3)
    assert (row["heel_strike_peak_error_deg_max"], row["heel_strike_decay_s_max"],
            row["heel_strikes_unsettled"]) == (3.0, 0.1, 1)
    assert row["bounced_landings"] == 1
    assert row["phases_visited"] == "left_support,right_support"
    assert (row["wall_time_s"], row["compile_time_s"]) == (4.0, 0.5)
    assert record_row(_record("COMPLETED"), "abc", 7, SETTINGS)["fall_time_s"] is None  # type: ignore[arg-type]


def test_a_walk_that_raised_is_an_error_row_with_its_message() -> None:
    try:
        raise ValueError("no such gait")
    except ValueError as exc:
        row = error_row(exc, "abc", 2, SETTINGS, 0.25)
    assert row["status"] == ERROR and row["reason"] == "ValueError: no such gait"
    assert "raise ValueError" in row["traceback"] and row["rms_mean_deg"] is None
    assert row["wall_time_s"] == 0.25
    assert set(row) == set(schema().names)


def test_parts_are_appended_and_read_together_and_a_half_written_one_is_never_read(tmp_path: Path) -> None:
    study = study_from_text("[axes]\npush_N_s = [1.0, 2.0, 3.0]\n", "s.toml")
    statuses = ("COMPLETED", "FALLEN", "COMPLETED")
    rows = [made_up_row(p, s) for p, s in zip(study.points, statuses, strict=True)]
    assert write_part(tmp_path, []) is None
    write_part(tmp_path, rows[:2])
    write_part(tmp_path, rows[2:])
    assert len(part_files(tmp_path)) == 2
    # what a write killed half-way leaves: a hidden temporary file (write_atomic's name for it)
    (tmp_path / RESULTS_DIR / ".part-999-1-000009.parquet.x1y2.tmp").write_bytes(b"PAR1\x00half")
    table = read_results(tmp_path)
    assert table.schema == schema()
    assert table.column("point_id").to_pylist() == [p.point_id for p in study.points]
    assert table.column("status").to_pylist() == ["COMPLETED", "FALLEN", "COMPLETED"]
    assert done_ids(tmp_path) == {p.point_id for p in study.points}
    assert read_results(tmp_path, [study.points[1].point_id]).column("push_N_s").to_pylist() == [2.0]
    # the folder reads as one Parquet dataset too (hidden files are not part of it)
    assert pq.read_table(tmp_path / RESULTS_DIR).num_rows == 3


def test_an_unreadable_part_is_an_error_naming_it(tmp_path: Path) -> None:
    bad = tmp_path / RESULTS_DIR / "part-1-1-000000.parquet"
    bad.parent.mkdir()
    bad.write_bytes(b"not parquet")
    with pytest.raises(DataFileError, match=r"part-1-1-000000\.parquet: not a readable Parquet part"):
        read_results(tmp_path)


def test_an_empty_folder_has_an_empty_table(tmp_path: Path) -> None:
    assert read_results(tmp_path).num_rows == 0 and done_ids(tmp_path) == set()
    assert point_id(SETTINGS) == point_id(dict(reversed(list(SETTINGS.items()))))
