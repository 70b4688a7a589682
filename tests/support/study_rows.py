"""Rows of a study's table made up for tests of the table, the maps and the report (no walk runs)."""

from __future__ import annotations

from typing import Any

from sagittal.study.results import JOINTS, schema
from sagittal.study.study_config import Study, StudyPoint


def made_up_row(point: StudyPoint, status: str, rms_deg: float = 0.5, end_s: float = 2.0) -> dict[str, Any]:
    """A complete row of ``point`` with ``status``, every joint's RMS ``rms_deg`` and the end time."""
    row: dict[str, Any] = dict.fromkeys(schema().names)
    row.update(point.settings, point_id=point.point_id, point_index=point.index, status=status,
               reason="" if status == "COMPLETED" else f"{status.lower()} for the test", end_time_s=end_s,
               simulated_s=end_s, rms_mean_deg=rms_deg, rms_max_deg=rms_deg, wall_time_s=1.0,
               fall_time_s=None if status == "COMPLETED" else end_s)
    row.update({f"rms_{j}_deg": rms_deg for j in JOINTS})
    return row


def made_up_rows(study: Study, survives: Any) -> list[dict[str, Any]]:
    """A row per point: COMPLETED where ``survives(axes)`` is true (RMS = the push impulse's size),
    else FALLEN."""
    return [made_up_row(p, "COMPLETED" if survives(p.axes) else "FALLEN",
                        rms_deg=abs(float(p.axes.get("push_N_s", 1.0))))
            for p in study.points]
