"""A study's table: one row per walk, kept as Parquet part files appended as walks finish.

Layout, in the study folder::

    results/part-<ns>-<pid>-<n>.parquet    one part per batch of finished walks

A part is written whole to a hidden temporary file beside it and renamed into place
(:func:`~sagittal.files.write_atomic`), so a part is complete or absent: a run killed mid-write
leaves at most a hidden ``.part-….tmp``, which no reader reads. The table is every part read
together (:func:`read_results`); a part that cannot be read is an error naming it, never a
silent loss. Rows are never rewritten: a re-run appends the points not done yet.

Columns (:func:`schema`): the point's id and index, every :class:`~sagittal.sim.walk_setup.WalkConfig`
field (its resolved settings, in the field's type), then the outcome: ``status`` (the walk's,
or ``"ERROR"`` for a walk that raised: ``reason`` holds the exception, ``traceback`` its
traceback), ``reason``, ``end_time_s`` (when the walk ended, s after its start, as
``push_time_s``), ``fall_time_s`` (the same unless COMPLETED), and the flattened metrics of
:func:`~sagittal.sim.walk_setup.walk_metrics`: per leg joint the RMS and largest tracking error
from cycle 2 [deg], their mean and largest over the six joints, the trunk's range, heel strikes
and their error peaks, the landings that bounced, the simulated and wall time; where the walk
ran and when it finished.
"""

from __future__ import annotations

import functools
import io
import os
import time
import traceback as tb
from collections.abc import Iterable, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from sagittal.errors import DataFileError
from sagittal.files import write_atomic
from sagittal.sim.walk_record import LEG_JOINT_NAMES, WalkRecord
from sagittal.study.study_config import WALK_FIELDS

__all__ = ["ERROR", "JOINTS", "OUTCOME_COLUMNS", "RESULTS_DIR", "SURVIVED", "VOLATILE_COLUMNS", "done_ids",
           "error_row", "part_files", "read_results", "record_row", "schema", "select_points", "write_part"]

#: The folder of the part files, in the study folder.
RESULTS_DIR = "results"
#: The status of a walk that raised instead of ending.
ERROR = "ERROR"
#: The status of a walk that survived.
SURVIVED = "COMPLETED"
#: The leg joints, in walk_metrics' order.
JOINTS = LEG_JOINT_NAMES
_ARROW = {str: pa.string(), int: pa.int64(), float: pa.float64(), bool: pa.bool_()}
#: The outcome's columns and their types, after the point's id, index and settings.
OUTCOME_COLUMNS: tuple[tuple[str, pa.DataType], ...] = (
    ("status", pa.string()), ("reason", pa.string()), ("end_time_s", pa.float64()),
    ("fall_time_s", pa.float64()), ("heel_strikes", pa.int64()), ("simulated_s", pa.float64()),
    *((f"rms_{j}_deg", pa.float64()) for j in JOINTS), ("rms_mean_deg", pa.float64()),
    ("rms_max_deg", pa.float64()), *((f"max_{j}_deg", pa.float64()) for j in JOINTS),
    ("trunk_min_deg", pa.float64()), ("trunk_max_deg", pa.float64()),
    ("heel_strike_peak_error_deg_max", pa.float64()), ("heel_strike_decay_s_max", pa.float64()),
    ("heel_strikes_unsettled", pa.int64()), ("bounced_landings", pa.int64()), ("phases_visited", pa.string()),
    ("wall_time_s", pa.float64()), ("compile_time_s", pa.float64()), ("worker", pa.string()),
    ("finished_at", pa.string()), ("traceback", pa.string()))
#: Columns that differ between two runs of the same walk (timing, where, when).
VOLATILE_COLUMNS = ("wall_time_s", "compile_time_s", "worker", "finished_at")
_part_counter = iter(range(1 << 62))


def schema() -> pa.Schema:
    """The table's schema (module docstring)."""
    settings = [(name, _ARROW[kind]) for name, kind in WALK_FIELDS.items()]
    return pa.schema([("point_id", pa.string()), ("point_index", pa.int64()), *settings, *OUTCOME_COLUMNS])


def _where() -> dict[str, Any]:
    return {"worker": f"{os.uname().nodename}:{os.getpid()}",
            "finished_at": datetime.now(UTC).isoformat(timespec="milliseconds")}


def _head(point_id: str, index: int, settings: Mapping[str, Any]) -> dict[str, Any]:
    return {"point_id": point_id, "point_index": index, **{k: settings[k] for k in WALK_FIELDS}}


def record_row(record: WalkRecord, point_id: str, index: int, settings: Mapping[str, Any]) -> dict[str, Any]:
    """One walk's row (module docstring) from its record.

    Parameters
    ----------
    record : WalkRecord
        What :func:`~sagittal.sim.walk_setup.run_walk` returned (its ``metrics`` filled).
    point_id : str
    index : int
    settings : mapping
        The walk's resolved WalkConfig as a dict.

    Returns
    -------
    dict
        Column → value, every column of :func:`schema`.
    """
    m = record.metrics
    rms = [float(m["rms_error_deg_from_cycle_2"][j]) for j in JOINTS]
    peaks = [float(m["max_error_deg_from_cycle_2"][j]) for j in JOINTS]
    strikes = m["heel_strike_errors"]
    decays = [s["decay_s"] for s in strikes if s["decay_s"] is not None]
    end = float(m["simulated_s"])
    row = {**_head(point_id, index, settings), "status": record.status, "reason": record.reason,
           "end_time_s": end, "fall_time_s": None if record.status == SURVIVED else end,
           "heel_strikes": int(m["heel_strikes"]), "simulated_s": end,
           **{f"rms_{j}_deg": v for j, v in zip(JOINTS, rms, strict=True)},
           "rms_mean_deg": float(np.mean(rms)), "rms_max_deg": max(rms),
           **{f"max_{j}_deg": v for j, v in zip(JOINTS, peaks, strict=True)},
           "trunk_min_deg": float(m["trunk_deg_range_from_cycle_2"][0]),
           "trunk_max_deg": float(m["trunk_deg_range_from_cycle_2"][1]),
           "heel_strike_peak_error_deg_max": max((s["peak_error_deg"] for s in strikes), default=None),
           "heel_strike_decay_s_max": max(decays, default=None),
           "heel_strikes_unsettled": len(strikes) - len(decays),
           "bounced_landings": len(m["bounced_landings"]),
           "phases_visited": ",".join(m["phases_visited"]),
           "wall_time_s": float(m["wall_time_s"]), "compile_time_s": float(m["compile_time_s"]),
           **_where(), "traceback": None}
    return _complete(row)


def error_row(error: BaseException, point_id: str, index: int, settings: Mapping[str, Any],
              wall_s: float) -> dict[str, Any]:
    """The row of a walk that raised ``error`` after ``wall_s`` seconds: status :data:`ERROR`,
    ``reason`` the exception's type and message, ``traceback`` its traceback (cut to 8000
    characters), no metrics."""
    text = "".join(tb.format_exception(error))
    reason = f"{type(error).__name__}: {error}".strip()
    row = {**_head(point_id, index, settings), "status": ERROR, "reason": reason, "wall_time_s": wall_s,
           **_where(), "traceback": text[-8000:]}
    return _complete(row)


@functools.cache
def _columns() -> tuple[str, ...]:
    """The schema's column names (made once: the schema is the same every row)."""
    return tuple(schema().names)


def _complete(row: dict[str, Any]) -> dict[str, Any]:
    """``row`` with every column of the schema (None where it has none)."""
    return {name: row.get(name) for name in _columns()}


def write_part(folder: str | os.PathLike[str], rows: Sequence[Mapping[str, Any]]) -> Path | None:
    """Append ``rows`` to the table in study folder ``folder`` as one new part, atomically.

    Returns
    -------
    Path or None
        The part written (None for no rows).
    """
    if not rows:
        return None
    table = pa.Table.from_pylist([dict(r) for r in rows], schema=schema())
    sink = io.BytesIO()
    pq.write_table(table, sink, compression="zstd")
    name = f"part-{time.time_ns()}-{os.getpid()}-{next(_part_counter):06d}.parquet"
    return write_atomic(Path(folder) / RESULTS_DIR / name, sink.getvalue())


def part_files(folder: str | os.PathLike[str]) -> list[Path]:
    """The table's complete parts in study folder ``folder``, oldest first (a hidden temporary
    file of an unfinished write is none)."""
    results = Path(folder) / RESULTS_DIR
    if not results.is_dir():
        return []
    return sorted(p for p in results.iterdir() if p.name.startswith("part-") and p.suffix == ".parquet")


def select_points(table: pa.Table, point_ids: Iterable[str]) -> pa.Table:
    """The rows of ``table`` whose point is one of ``point_ids``."""
    wanted = pa.array(sorted(set(point_ids)), pa.string())
    return table.filter(pc.is_in(table["point_id"], value_set=wanted))


def read_results(folder: str | os.PathLike[str], point_ids: Iterable[str] | None = None) -> pa.Table:
    """The study's table: every part in ``folder`` read together, in the order written.

    Parameters
    ----------
    folder : path-like
        The study folder.
    point_ids : iterable of str, optional
        Keep only these points' rows (:func:`select_points`).

    Raises
    ------
    DataFileError
        A part that cannot be read as Parquet (named, to be removed: its walks then run again).
    """
    tables = []
    for part in part_files(folder):
        try:
            tables.append(pq.read_table(part))
        except (pa.ArrowException, OSError) as exc:
            raise DataFileError(str(part), f"not a readable Parquet part ({exc}); remove it, and the next "
                                           "run of the study walks its points again") from None
    table = (pa.concat_tables(tables, promote_options="default") if tables
             else schema().empty_table())
    return table if point_ids is None else select_points(table, point_ids)


def done_ids(folder: str | os.PathLike[str]) -> set[str]:
    """The ids of the points with a row in the table (any status: ERROR too)."""
    return set(read_results(folder).column("point_id").to_pylist())
