"""A study folder's maps and its page: ``survival_map.png``, ``rms_map.png``, ``report.html``.

:func:`write_study_outputs` draws them again from the table after every run (each file
replaced atomically), from the rows of the study's own points: a folder whose study grew or
changed keeps the rows of points no longer in it, which the table holds and the page counts,
but the maps leave out. The page is static and self-contained (the maps embedded): the study's
settings, its points done and to do, the counts by status (per ``[maps] by`` value too), the
maps, the walks that raised, and how to read the table.
"""

from __future__ import annotations

import base64
import html
import io
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sagittal.files import write_atomic
from sagittal.study import maps
from sagittal.study.results import ERROR, RESULTS_DIR, SURVIVED, part_files, read_results, select_points
from sagittal.study.study_config import Study

__all__ = ["REPORT_NAME", "report_html", "write_study_outputs"]

#: The study's page, in the study folder.
REPORT_NAME = "report.html"
_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 70em; padding: 0 1em; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
td.n { text-align: right; } pre { background: #f5f5f5; padding: 0.8em; overflow-x: auto; }
p.note { color: #555; font-size: 0.9em; } img { max-width: 100%; }
"""
_HOW = ("Survive or fall: in each cell, the walks that survived / the walks there (the study's other "
        "axes pooled); in random mode a mark per walk. Tracking error: the RMS error from cycle 2, "
        "mean of the six leg joints, averaged over the cell's surviving walks; grey: none survived. "
        "White: no walk done there yet. Walks that raised are left out.")


def write_study_outputs(study: Study, folder: str | Path, dpi: int = 110) -> list[Path]:
    """Draw the maps and write the page into study folder ``folder`` (module docstring).

    Returns
    -------
    list of Path
        The files written.
    """
    folder = Path(folder)
    table = read_results(folder)
    rows = select_points(table, [p.point_id for p in study.points]).to_pydict()
    written = []
    for name, kind in maps.map_files(study).items():
        figure = (maps.survival_map if kind == "survival" else maps.rms_map)(study, rows, dpi=dpi)
        image = io.BytesIO()
        figure.savefig(image, format="png")
        written.append(write_atomic(folder / name, image.getvalue()))
    others = table.num_rows - len(rows.get("point_id", []))
    page = report_html(study, rows, {f.name: f.read_bytes() for f in written}, others,
                       len(part_files(folder)))
    written.append(write_atomic(folder / REPORT_NAME, page))
    return written


def _esc(x: Any) -> str:
    return html.escape(str(x))


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    head = "".join(f"<th>{_esc(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f'<td class="n">{_esc(c)}</td>' if isinstance(c, int) else
                                    f"<td>{_esc(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _counts(study: Study, rows: Mapping[str, Sequence[Any]]) -> str:
    """Rows by status: one column in all, and one per ``maps.by`` value."""
    status = list(rows.get("status", []))
    by = study.maps.by
    facets = list(study.axis(by).grid_values()) if by else []
    groups = [("all", Counter(status))]
    groups += [(f"{by} = {f}", Counter(s for s, v in zip(status, rows[by], strict=True) if v == f))
               for f in facets]
    order = [SURVIVED, *sorted(set(status) - {SURVIVED, ERROR}), ERROR]
    body = [[s, *(c[s] for _, c in groups)] for s in order if any(c[s] for _, c in groups)]
    body.append(["walks done", *(sum(c.values()) for _, c in groups)])
    return _table(["status", *(g for g, _ in groups)], body)


def _axes_table(study: Study) -> str:
    rows = []
    for a in study.axes:
        if a.values is not None:
            what = ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in a.values)
        else:
            assert a.range is not None
            how = f", {a.count} values" if a.count else ", drawn uniformly"
            what = f"{a.range[0]:g} … {a.range[1]:g}{how}"
        rows.append([a.name, what])
    return _table(["axis", "values"], rows)


def _errors(rows: Mapping[str, Sequence[Any]], study: Study, limit: int = 20) -> str:
    """The walks that raised (at most ``limit``), with their axes and message."""
    status = list(rows.get("status", []))
    hit = [k for k, s in enumerate(status) if s == ERROR]
    if not hit:
        return ""
    names = [a.name for a in study.axes]
    body = [[", ".join(f"{n} = {rows[n][k]}" for n in names), str(rows["reason"][k])[:300]]
            for k in hit[:limit]]
    more = (f'<p class="note">… and {len(hit) - limit} more (the table has them all).</p>'
            if len(hit) > limit else "")
    return ('<h2>Walks that raised</h2><p class="note">A walk that raised an exception is a row with '
            "status ERROR, its message in <code>reason</code> and its traceback in <code>traceback</code>; "
            "a re-run does not walk it again (remove its part file, or name a new folder, to retry).</p>"
            + _table(["point", "reason"], body) + more)


def report_html(study: Study, rows: Mapping[str, Sequence[Any]], images: Mapping[str, bytes],
                other_rows: int = 0, parts: int = 0) -> str:
    """The study's page (module docstring).

    Parameters
    ----------
    study : Study
    rows : mapping
        The study's rows, column → values.
    images : mapping
        Map file name → PNG bytes, embedded in this order.
    other_rows : int
        Rows in the table of points not in this study.
    parts : int
        Part files of the table.
    """
    done = len(rows.get("point_id", []))
    figures = "".join(f'<figure><img alt="{_esc(n)}" src="data:image/png;base64,'
                      f'{base64.b64encode(b).decode("ascii")}"><figcaption>{_esc(n)}</figcaption></figure>'
                      for n, b in images.items())
    figures = figures or '<p class="note">No map: the study has no numeric axis.</p>'
    extra = (f" The table also holds {other_rows} rows of points not in this study (of an earlier version "
             "of it)." if other_rows else "")
    desc = f"<p>{_esc(study.description)}</p>" if study.description else ""
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>sagittal sweep: {_esc(study.name)}</title>
<style>{_CSS}</style></head><body>
<h1>sagittal sweep: {_esc(study.name)}</h1>{desc}
<p>{len(study.points)} points ({_esc(study.mode)} mode{_esc(_dupes(study))}); {done} done,
{len(study.points) - done} to do.{_esc(extra)}</p>
<h2>Walks by status</h2>{_counts(study, rows)}
<p class="note">COMPLETED: the walk survived all its cycles; any other status ended it early
(FALLEN, FAILED, CONTACT_VIOLATED, CONTACT_UNSOLVED: see <code>reason</code>).</p>
<h2>Maps</h2>{figures}
<p class="note">{_esc(_HOW)}</p>
{_errors(rows, study)}
<h2>Axes</h2>{_axes_table(study)}
<h2>The study</h2><pre>{_esc(study.text)}</pre>
<h2>The table</h2><p class="note">One row per walk in {parts} Parquet part files under
<code>{RESULTS_DIR}/</code> (the point's settings, status, end time, tracking errors per joint,
trunk range, wall time). Read it whole with <code>pyarrow.parquet.read_table("{RESULTS_DIR}")</code>
or <code>sagittal.study.results.read_results(folder)</code>.</p>
</body></html>
"""


def _dupes(study: Study) -> str:
    if not study.duplicates:
        return ""
    return f"; {study.duplicates} repeated points run once"
