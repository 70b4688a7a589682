"""The run folder of ``sagittal walk``: configuration, time series, summary, figures, GIF, HTML.

:func:`write_run_folder` builds the whole folder inside :func:`~sagittal.files.atomic_directory`,
so it is complete or absent: if anything raises while writing, no folder (and no partial one)
is left. Layout::

    <folder>/
      config.toml          the resolved configuration (the text given; re-runnable with --config)
      timeseries.csv       one row per control step, SI units named in the header
      summary.json         status, reason, metrics, μ-bound, contact and ZMP checks, events
      fig15_nominal_torques.png  fig16_ankle_tracking.png  fig17_knee_tracking.png
      fig18_ground_force.png     fig19_trunk_angle.png     tracking_errors.png
      zmp.png                    mu_bound.png
      walk.gif             the animated stick figure (:mod:`~sagittal.analysis.walk_animation`)
      report.html          a self-contained page showing all of it (relative links only)
"""

from __future__ import annotations

import html
import io
import json
import math
import os
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from sagittal.analysis import walk_animation, walk_figures
from sagittal.conventions import FullCoordinate, FullJoint
from sagittal.files import atomic_directory
from sagittal.reference.force_plate import ForcePlate
from sagittal.sim.integrator import COP_OFF_SOLE, PULLS, SLIPS
from sagittal.sim.walk_record import CONTACT_NAMES, PHASE_NAMES, WalkRecord

__all__ = ["FIGURES", "GIF_NAME", "contact_violations", "report_html", "summary", "timeseries_columns",
           "timeseries_csv", "write_run_folder"]

#: (file name, plot function of :mod:`~sagittal.analysis.walk_figures`, caption), in report order.
FIGURES: tuple[tuple[str, str, str], ...] = (
    ("fig15_nominal_torques.png", "plot_nominal_torques",
     "Fig. 15: nominal (inverse plant) torques of the right leg [BW·LL]"),
    ("fig16_ankle_tracking.png", "plot_ankle_tracking", "Fig. 16: ankle tracking, second cycle"),
    ("fig17_knee_tracking.png", "plot_knee_tracking", "Fig. 17: knee tracking, second cycle"),
    ("fig18_ground_force.png", "plot_ground_force", "Fig. 18: ground reaction force, second cycle [BW]"),
    ("fig19_trunk_angle.png", "plot_trunk_angle", "Fig. 19: trunk angle from the vertical"),
    ("tracking_errors.png", "plot_tracking_errors", "Tracking errors of the six leg joints"),
    ("zmp.png", "plot_zmp", "ZMP and the support interval"),
    ("mu_bound.png", "plot_mu_bound", "Frozen-time bound ‖q̇_des‖₁ ≤ μ (eq. 28)"),
)
GIF_NAME = "walk.gif"
_FLAG_KINDS = (("pulls", PULLS), ("slips", SLIPS), ("cop_off_sole", COP_OFF_SOLE))
_SIDES = ("right", "left")


def _short(name: str) -> str:
    return name.lower().replace("right_", "r_").replace("left_", "l_")


def _coordinate_unit(c: FullCoordinate) -> str:
    return "m" if c in (FullCoordinate.HIP_X, FullCoordinate.HIP_Y) else "rad"


def timeseries_columns() -> tuple[str, ...]:
    """Header of ``timeseries.csv``: each name ends in its SI unit (``_m``, ``_rad``, ``_m_s``,
    ``_rad_s``, ``_N``, ``_Nm``); the last seven columns are names and integer flag words."""
    coords = list(FullCoordinate)
    cols = ["time_s"]
    cols += [f"{_short(c.name)}_{_coordinate_unit(c)}" for c in coords]
    cols += [f"{_short(c.name)}_vel_{_coordinate_unit(c)}_s" for c in coords]
    cols += [f"{_short(c.name)}_des_{_coordinate_unit(c)}" for c in coords]
    cols += [f"{_short(c.name)}_vel_des_{_coordinate_unit(c)}_s" for c in coords]
    cols += [f"tau_{_short(j.name)}_Nm" for j in FullJoint]
    cols += [f"tau_nom_{_short(j.name)}_Nm" for j in FullJoint]
    for s in ("r", "l"):
        cols += [f"{s}_foot_fx_N", f"{s}_foot_fy_N", f"{s}_foot_m_Nm"]
    cols += ["r_cop_x_m", "l_cop_x_m", "zmp_x_m", "support_min_x_m", "support_max_x_m", "rate_norm_rad_s"]
    cols += ["phase", "r_contact", "l_contact", "r_flags", "l_flags"]
    return tuple(cols)


def _name(names: tuple[str, ...], code: int) -> str:
    return names[code] if 0 <= code < len(names) else f"code_{code}"


def timeseries_csv(record: WalkRecord) -> str:
    """The record as CSV text: one header row (:func:`timeseries_columns`) and n data rows.

    Floats are written with 9 significant digits (``nan`` where undefined); phase and contact
    as their names (:data:`~sagittal.sim.walk_record.PHASE_NAMES`, ``CONTACT_NAMES``); flags
    as the integer bit words of :func:`~sagittal.sim.integrator.contact_flags`.
    """
    n = len(record)
    numeric = np.vstack([
        record.time_s[None, :], record.q, record.v, record.q_desired, record.v_desired,
        record.tau_Nm, record.tau_nominal_Nm, record.foot_forces_N.reshape(6, n), record.cop_x_m,
        record.zmp_x_m[None, :], record.support_min_m[None, :], record.support_max_m[None, :],
        record.rate_norm_rad_s[None, :],
    ]).T.astype(float)
    fmt = ",".join(["%.9g"] * numeric.shape[1])
    out = io.StringIO()
    out.write(",".join(timeseries_columns()) + "\n")
    for i in range(n):
        words = (_name(PHASE_NAMES, int(record.phase[i])), _name(CONTACT_NAMES, int(record.contact[0, i])),
                 _name(CONTACT_NAMES, int(record.contact[1, i])), str(int(record.flags[0, i])),
                 str(int(record.flags[1, i])))
        out.write(fmt % tuple(numeric[i]) + "," + ",".join(words) + "\n")
    return out.getvalue()


def contact_violations(record: WalkRecord) -> dict[str, dict[str, int]]:
    """Samples with each unilateral-contact violation bit set, per foot and in total.

    Returns
    -------
    dict
        ``{"pulls" | "slips" | "cop_off_sole" | "any": {"right": int, "left": int, "total": int}}``;
        ``total`` counts samples where either foot has the bit.
    """
    flags = np.asarray(record.flags, dtype=np.int64).reshape(2, -1)
    out: dict[str, dict[str, int]] = {}
    for kind, bit in (*_FLAG_KINDS, ("any", PULLS | SLIPS | COP_OFF_SOLE)):
        hit = (flags & bit) != 0
        out[kind] = {"right": int(hit[0].sum()), "left": int(hit[1].sum()),
                     "total": int(np.any(hit, axis=0).sum())}
    return out


def _jsonable(x: Any) -> Any:
    """Plain JSON values: numpy scalars and arrays unpacked, NaN and ±inf as None."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.bool_ | bool):
        return bool(x)
    if isinstance(x, np.integer | int):
        return int(x)
    if isinstance(x, np.floating | float):
        return float(x) if math.isfinite(float(x)) else None
    if x is None or isinstance(x, str):
        return x
    return str(x)


def _first_violation(record: WalkRecord) -> dict[str, Any]:
    """The first sample a foot carried a force a real foot cannot: time, sample, foot, kinds."""
    flags = np.asarray(record.flags, dtype=np.int64).reshape(2, -1)
    i = int(np.flatnonzero(flags.any(axis=0))[0])
    f = int(np.flatnonzero(flags[:, i])[0])
    return {"time_s": float(record.time_s[i]), "sample": i, "foot": _SIDES[f],
            "kinds": [kind for kind, bit in _FLAG_KINDS if flags[f, i] & bit]}


def summary(record: WalkRecord) -> dict[str, Any]:
    """The run's summary (what ``summary.json`` holds), JSON-ready (NaN → None).

    Keys: ``status``, ``reason``, ``controller``, ``samples``, ``dt_s``, ``duration_s``,
    ``period_s``, ``cycles`` (duration / period), ``wall_time_s`` (from ``metrics`` if there),
    ``mu_bound`` (``mu_rad_s``, ``violation_samples``, ``violation_time_s`` = samples × dt,
    ``violation_fraction`` of all samples, ``max_rate_rad_s``, ``max_excess_rad_s``),
    ``contact_violations`` (:func:`contact_violations`), ``zmp`` (``defined_samples``,
    ``inside_samples``, ``inside_fraction`` of the defined ones, ``min_margin_m``), ``events``
    (``count``, ``by_kind``, the ``fall`` time or None), ``first_contact_violation`` (a
    CONTACT_VIOLATED run's first offending sample: ``time_s``, ``sample``, ``foot``, ``kinds``;
    else None), ``metrics`` (the record's, verbatim).
    """
    n = len(record)
    t = np.asarray(record.time_s, dtype=float)
    rate = np.asarray(record.rate_norm_rad_s, dtype=float)
    mu = float(record.mu_rad_s)
    over = rate > mu
    defined, inside = walk_figures.zmp_inside(record)
    with np.errstate(invalid="ignore"):
        margin = np.minimum(record.zmp_x_m - record.support_min_m, record.support_max_m - record.zmp_x_m)
    falls = [e.time_s for e in record.events if e.kind == "fall"]
    violations = [e for e in record.events if e.kind == "contact_violation"]
    duration = float(t[-1] - t[0] + record.dt_s) if n else 0.0
    wall = record.metrics.get("wall_time_s")
    out = {
        "status": record.status,
        "reason": record.reason,
        "controller": record.controller,
        "samples": n,
        "dt_s": float(record.dt_s),
        "duration_s": duration,
        "period_s": float(record.period_s),
        "cycles": duration / float(record.period_s),
        "wall_time_s": wall,
        "mu_bound": {
            "mu_rad_s": mu,
            "violation_samples": int(over.sum()),
            "violation_time_s": float(over.sum() * record.dt_s),
            "violation_fraction": float(over.sum() / n) if n else 0.0,
            "max_rate_rad_s": float(np.max(rate)) if n else None,
            "max_excess_rad_s": float(max(np.max(rate) - mu, 0.0)) if n else None,
        },
        "contact_violations": contact_violations(record),
        "zmp": {
            "defined_samples": int(defined.sum()),
            "inside_samples": int(inside.sum()),
            "inside_fraction": float(inside.sum() / defined.sum()) if np.any(defined) else None,
            "min_margin_m": float(np.min(margin[defined])) if np.any(defined) else None,
        },
        "events": {
            "count": len(record.events),
            "by_kind": dict(Counter(e.kind for e in record.events)),
            "fall_time_s": falls[0] if falls else None,
        },
        "first_contact_violation": _first_violation(record) if violations else None,
        "metrics": dict(record.metrics),
    }
    return dict(_jsonable(out))


def _rows(d: dict[str, Any], prefix: str = "") -> list[tuple[str, str]]:
    rows: list[tuple[str, str]] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            rows += _rows(v, f"{key}.")
        elif isinstance(v, float):
            rows.append((key, f"{v:.6g}"))
        else:
            rows.append((key, "—" if v is None else str(v)))
    return rows


_CSS = """
body { font-family: sans-serif; max-width: 1000px; margin: 1em auto; color: #222; }
.status { padding: 0.8em 1em; border-radius: 6px; font-size: 1.4em; font-weight: bold; color: white; }
.COMPLETED { background: #2e7d32; } .FALLEN { background: #c62828; } .FAILED { background: #6a1b9a; }
table { border-collapse: collapse; font-size: 0.9em; }
td { padding: 2px 10px; border-bottom: 1px solid #ddd; }
td:first-child { font-family: monospace; } figure { margin: 1.5em 0; } img { max-width: 100%; }
"""


def report_html(record: WalkRecord, summary_: dict[str, Any], figures: tuple[str, ...] | None = None,
                gif: str = GIF_NAME) -> str:
    """The run's HTML page: status banner first (a FALLEN or FAILED run says so at the top),
    the summary table, the GIF and every figure, all by relative links; no external resources."""
    names = figures if figures is not None else tuple(f for f, _, _ in FIGURES)
    captions = {f: c for f, _, c in FIGURES}
    status = html.escape(record.status)
    cls = status if status in ("COMPLETED", "FALLEN", "FAILED") else "FAILED"
    banner = f"{status}" + (f": {html.escape(record.reason)}" if record.reason else "")
    if record.status == "FALLEN" and summary_["events"]["fall_time_s"] is not None:
        banner += f" (at t = {summary_['events']['fall_time_s']:.3f} s)"
    rows = "\n".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                     for k, v in _rows(summary_))
    figs = "\n".join(f'<figure><a href="{html.escape(f)}"><img src="{html.escape(f)}" '
                     f'alt="{html.escape(captions.get(f, f))}"></a>'
                     f"<figcaption>{html.escape(captions.get(f, f))}</figcaption></figure>" for f in names)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>sagittal walk: {status}</title>
<style>{_CSS}</style></head><body>
<div class="status {cls}">{banner}</div>
<h1>sagittal walk: {html.escape(record.controller)} controller</h1>
<p>{summary_['samples']} samples at dt = {1000.0 * record.dt_s:g} ms, {summary_['duration_s']:.3f} s
({summary_['cycles']:.2f} cycles of {record.period_s:.4f} s).
Files: <a href="config.toml">config.toml</a>, <a href="timeseries.csv">timeseries.csv</a>,
<a href="summary.json">summary.json</a>.</p>
<h2>Walk</h2>
<figure><a href="{html.escape(gif)}"><img src="{html.escape(gif)}" alt="animated stick figure"></a>
<figcaption>Stick figure (camera follows the hip)</figcaption></figure>
<h2>Summary</h2>
<table>
{rows}
</table>
<h2>Figures</h2>
{figs}
</body></html>
"""


def write_run_folder(record: WalkRecord, folder: str | os.PathLike[str], config_toml_text: str,
                     plate: ForcePlate | None = None, gif_fps: float = 25.0, gif_max_frames: int = 300,
                     dpi: int = 110) -> Path:
    """Write the run folder of ``record`` (module docstring), atomically.

    Parameters
    ----------
    record : WalkRecord
    folder : path-like
        The run folder; an existing one is replaced only once the new one is complete.
    config_toml_text : str
        The resolved configuration, written verbatim to ``config.toml``.
    plate : ForcePlate, optional
        Winter's force plate, overlaid on Fig. 18.
    gif_fps, gif_max_frames : float, int
        The GIF's frame rate in simulated time and frame cap
        (:func:`~sagittal.analysis.walk_animation.write_walk_gif`).
    dpi : int
        Resolution of the PNG figures.

    Returns
    -------
    Path
        ``folder``.
    """
    import matplotlib.pyplot as plt

    target = Path(folder)
    with atomic_directory(target) as work:
        (work / "config.toml").write_text(config_toml_text, encoding="utf-8")
        (work / "timeseries.csv").write_text(timeseries_csv(record), encoding="utf-8")
        summ = summary(record)
        summ["files"] = ["config.toml", "timeseries.csv", "summary.json",
                         *(f for f, _, _ in FIGURES), GIF_NAME, "report.html"]
        for name, function, _ in FIGURES:
            plot = getattr(walk_figures, function)
            fig = plot(record, plate=plate) if function == "plot_ground_force" else plot(record)
            try:
                fig.savefig(work / name, dpi=dpi)
            finally:
                plt.close(fig)
        walk_animation.write_walk_gif(record, work / GIF_NAME, fps=gif_fps, max_frames=gif_max_frames)
        (work / "summary.json").write_text(json.dumps(summ, indent=2, allow_nan=False) + "\n",
                                           encoding="utf-8")
        (work / "report.html").write_text(report_html(record, summ), encoding="utf-8")
    return target
