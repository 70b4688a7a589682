"""The robustness maps and the report, drawn from made-up rows (no walk runs)."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from sagittal.study import maps
from sagittal.study.report import REPORT_NAME, write_study_outputs
from sagittal.study.results import ERROR, schema, write_part
from sagittal.study.study_config import Study, study_from_text
from tests.support.study_rows import made_up_row, made_up_rows

GRID = """
[study]
name = "made up"
[base]
cycles = 3
[axes]
controller = ["scheduled", "pid"]
push_N_s = [-3.0, 3.0, 6.0]
push_time_s = [1.0, 1.5]
seed = [0, 1]
[maps]
survival = ["push_time_s", "push_N_s"]
"""


def _survives(axes: dict[str, Any]) -> bool:
    return axes["controller"] == "scheduled" and (abs(axes["push_N_s"]) < 5.0 or axes["seed"] == 0)


def _columns(rows: list[dict[str, Any]]) -> dict[str, list[Any]]:
    return pa.Table.from_pylist(rows, schema=schema()).to_pydict()


def _cell_texts(fig: Any, study: Study) -> dict[tuple[str, float, float], str]:
    """(facet, x value, y value) → the text written in that cell, read off the drawn panels."""
    xs = sorted(study.axis(study.maps.survival[0]).grid_values())
    ys = sorted(study.axis(study.maps.survival[1]).grid_values())
    out = {}
    for ax in fig.axes:
        if not ax.get_title().startswith("controller = "):
            continue  # the colour bar
        facet = ax.get_title().removeprefix("controller = ")
        for t in ax.texts:
            i, j = t.get_position()
            out[(facet, xs[round(i)], ys[round(j)])] = t.get_text()
    return out


def _expected(study: Study, rows: list[dict[str, Any]], kind: str) -> dict[tuple[str, float, float], str]:
    """The same cells computed from the rows directly."""
    cells: dict[tuple[str, float, float], list[dict[str, Any]]] = {}
    for r in rows:
        if r["status"] != ERROR:
            cells.setdefault((r["controller"], r["push_time_s"], r["push_N_s"]), []).append(r)
    out = {}
    for key, here in cells.items():
        alive = [r["rms_mean_deg"] for r in here if r["status"] == "COMPLETED"]
        out[key] = (f"{len(alive)}/{len(here)}" if kind == "survival"
                    else f"{np.mean(alive):.2f}" if alive else "fell")
    return out


def test_the_survival_map_counts_the_walks_that_survived_per_cell_and_controller() -> None:
    study = study_from_text(GRID, "grid.toml")
    rows = made_up_rows(study, _survives)
    rows[0] = made_up_row(study.points[0], ERROR)  # left out of the maps
    fig = maps.survival_map(study, _columns(rows))
    texts = _cell_texts(fig, study)
    assert texts == _expected(study, rows, "survival")
    assert Counter(texts.values())["1/2"] > 0 and "0/2" in texts.values() and "1/1" in texts.values()
    assert fig.get_suptitle() == f"Survive or fall: made up ({len(rows) - 1} walks; 1 raised, left out)"


def test_the_rms_map_averages_the_surviving_walks_and_marks_cells_where_none_did() -> None:
    study = study_from_text(GRID, "grid.toml")
    rows = made_up_rows(study, _survives)
    texts = _cell_texts(maps.rms_map(study, _columns(rows)), study)
    assert texts == _expected(study, rows, "rms")
    assert "fell" in texts.values() and "3.00" in texts.values()


def test_a_study_still_running_leaves_its_cells_without_walks_blank() -> None:
    study = study_from_text(GRID, "grid.toml")
    rows = made_up_rows(study, _survives)[:5]
    texts = _cell_texts(maps.survival_map(study, _columns(rows)), study)
    assert texts == _expected(study, rows, "survival") and len(texts) < 12


def test_a_random_study_draws_a_mark_per_walk() -> None:
    text = ('[study]\nmode = "random"\nsamples = 25\n[axes]\npush_N_s = { range = [-8.0, 8.0] }\n'
            "push_time_s = { range = [1.0, 2.0] }\n")
    study = study_from_text(text, "r.toml")
    rows = [made_up_row(p, "COMPLETED" if abs(p.axes["push_N_s"]) < 4 else "FALLEN", rms_deg=1.0)
            for p in study.points]
    fig = maps.survival_map(study, _columns(rows))
    marks = sum(len(c.get_offsets()) for c in fig.axes[0].collections)
    assert marks == len(rows)
    fig = maps.rms_map(study, _columns(rows))
    assert sum(len(c.get_offsets()) for c in fig.axes[0].collections) == len(rows)


def test_the_study_folder_gets_its_maps_and_page(tmp_path: Path) -> None:
    study = study_from_text(GRID, "grid.toml")
    rows = made_up_rows(study, _survives)
    write_part(tmp_path, rows[:10])
    write_part(tmp_path, rows[10:])
    other = study_from_text(GRID.replace("cycles = 3", "cycles = 4"), "older.toml")
    write_part(tmp_path, [made_up_row(other.points[0], "COMPLETED")])  # a point of an earlier version
    written = write_study_outputs(study, tmp_path)
    assert [p.name for p in written] == ["survival_map.png", "rms_map.png", REPORT_NAME]
    for png in written[:2]:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page = (tmp_path / REPORT_NAME).read_text(encoding="utf-8")
    survived = sum(_survives(p.axes) for p in study.points)
    counts = re.search(r"<tr><td>COMPLETED</td>(.*?)</tr>", page)
    assert counts is not None
    assert re.findall(r'class="n">(\d+)<', counts.group(1)) == [str(survived), str(survived), "0"]
    assert f"{len(study.points)} points (grid mode); {len(study.points)} done" in page
    assert "1 rows of points not in this study" in page and "3 Parquet part files" in page
    assert page.count("data:image/png;base64,") == 2 and "push_time_s = [1.0, 1.5]" in page
