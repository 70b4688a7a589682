"""The run folder of ``sagittal walk``: configuration, time series, summary, figures, GIF, HTML.

:func:`write_run_folder` builds the whole folder inside :func:`~sagittal.files.atomic_directory`,
so it is complete or absent: if anything raises while writing, no folder (and no partial one)
is left. Layout::

    <folder>/
      config.toml          the resolved configuration (the text given; re-runnable with --config)
      timeseries.csv       one row per control step, SI units named in the header
      summary.json         status, reason, metrics, μ-bound, contact and ZMP checks, events, and the
                           human likeness (:func:`~sagittal.analysis.human_likeness.human_likeness`)
      fig15_nominal_torques.png  fig16_ankle_tracking.png  fig17_knee_tracking.png
      hip_tracking.png           fig18_ground_force.png    fig19_trunk_angle.png
      torques_along_walk.png     trunk_along_walk.png      tracking_errors.png
      zmp.png                    mu_bound.png

Figs. 15–19 and the hip are drawn over one stride in % gait with Winter's (2009) right leg beside
the model's (:mod:`~sagittal.analysis.walk_figures`); the torques and the trunk along the whole
walk in time are kept beside them (the start and the heel strikes show only there).
      walk.gif             the animated stick figure (:mod:`~sagittal.analysis.walk_animation`)
      report.html          a self-contained page (images embedded) showing all of it
"""

from __future__ import annotations

import base64
import concurrent.futures
import contextlib
import html
import io
import json
import math
import multiprocessing
import os
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sagittal.analysis import human_likeness, walk_animation, walk_figures
from sagittal.conventions import FullCoordinate, FullJoint
from sagittal.files import atomic_directory
from sagittal.reference.force_plate import ForcePlate
from sagittal.sim.integrator import COP_OFF_SOLE, PULLS, SLIPS, SOLE_IN_FLOOR
from sagittal.sim.walk_record import BOUNCE_WINDOW_S, CONTACT_NAMES, PHASE_NAMES, WalkRecord

__all__ = ["FIGURES", "GIF_NAME", "KEY_FIGURES", "contact_violations", "disturbance_sentence",
           "mu_bound_sentence", "reading", "report_html", "status_line", "summary", "timeseries_columns",
           "timeseries_csv", "write_run_folder"]

#: (file name, plot function of :mod:`~sagittal.analysis.walk_figures`, caption), in report order.
FIGURES: tuple[tuple[str, str, str], ...] = (
    ("fig15_nominal_torques.png", "plot_nominal_torques",
     "Fig. 15: nominal (inverse plant) torques of the right leg beside Winter's bottom-up moments, "
     "second cycle [N·m/kg]"),
    ("fig16_ankle_tracking.png", "plot_ankle_tracking",
     "Fig. 16: ankle tracking beside Winter's, second cycle"),
    ("fig17_knee_tracking.png", "plot_knee_tracking", "Fig. 17: knee tracking beside Winter's, second cycle"),
    ("hip_tracking.png", "plot_hip_tracking", "Hip tracking beside Winter's, second cycle"),
    ("fig18_ground_force.png", "plot_ground_force",
     "Fig. 18: ground reaction force beside Winter's force plate, second cycle [BW]"),
    ("fig19_trunk_angle.png", "plot_trunk_angle", "Fig. 19: trunk angle from the vertical, second cycle"),
    ("torques_along_walk.png", "plot_torques_along_walk",
     "Nominal and applied torques of the right leg along the walk [BW·LL]"),
    ("trunk_along_walk.png", "plot_trunk_along_walk", "Trunk angle from the vertical along the walk"),
    ("tracking_errors.png", "plot_tracking_errors", "Tracking errors of the six leg joints"),
    ("zmp.png", "plot_zmp", "ZMP and the support interval"),
    ("mu_bound.png", "plot_mu_bound", "Frozen-time bound ‖q̇_des‖₁ ≤ μ (eq. 28)"),
)
GIF_NAME = "walk.gif"
_FLAG_KINDS = (("pulls", PULLS), ("slips", SLIPS), ("cop_off_sole", COP_OFF_SOLE),
               ("sole_in_floor", SOLE_IN_FLOOR))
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
    for kind, bit in (*_FLAG_KINDS, ("any", PULLS | SLIPS | COP_OFF_SOLE | SOLE_IN_FLOOR)):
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


def _mu_bound(record: WalkRecord) -> dict[str, Any]:
    """The summary's ``mu_bound`` (:func:`summary`)."""
    n = len(record)
    rate = np.asarray(record.rate_norm_rad_s, dtype=float)
    mu = float(record.mu_rad_s)
    over = rate > mu
    return {"mu_rad_s": mu, "violation_samples": int(over.sum()),
            "violation_time_s": float(over.sum() * record.dt_s),
            "violation_fraction": float(over.sum() / n) if n else 0.0,
            "max_rate_rad_s": float(np.max(rate)) if n else None,
            "max_excess_rad_s": float(max(np.max(rate) - mu, 0.0)) if n else None}


def summary(record: WalkRecord) -> dict[str, Any]:
    """The run's summary (what ``summary.json`` holds), JSON-ready (NaN → None).

    Keys: ``status``, ``reason``, ``controller``, ``samples``, ``dt_s``, ``duration_s``,
    ``period_s``, ``cycles`` (duration / period), ``wall_time_s`` (from ``metrics`` if there:
    the set-up and walk without numba's compiling, which ``metrics.compile_time_s`` holds),
    ``mu_bound`` (``mu_rad_s``, ``violation_samples``, ``violation_time_s`` = samples × dt,
    ``violation_fraction`` of all samples, ``max_rate_rad_s``, ``max_excess_rad_s``),
    ``contact_violations`` (:func:`contact_violations`), ``zmp`` (``defined_samples``,
    ``inside_samples``, ``inside_fraction`` of the defined ones, ``min_margin_m``), ``events``
    (``count``, ``by_kind``, the ``fall`` time or None), ``first_contact_violation`` (a
    CONTACT_VIOLATED run's first offending sample: ``time_s``, ``sample``, ``foot``, ``kinds``;
    else None), ``metrics`` (the record's, verbatim), ``human_likeness`` (the right leg's strides
    of cycles 3 on against Winter's, :meth:`~sagittal.analysis.human_likeness.HumanLikeness.as_dict`).
    """
    n = len(record)
    t = np.asarray(record.time_s, dtype=float)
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
        "mu_bound": _mu_bound(record),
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
        "human_likeness": human_likeness.human_likeness(record).as_dict(),
    }
    return dict(_jsonable(out))


#: The figures shown first, after the status and the reading (the GIF follows them); the others
#: come after the tables.
KEY_FIGURES = ("fig15_nominal_torques.png", "fig16_ankle_tracking.png", "fig17_knee_tracking.png",
               "hip_tracking.png", "fig18_ground_force.png", "fig19_trunk_angle.png")
_ANGLES_HOW = ("Wide light curves: desired; thin curves on them: actual (blue right, orange left); faint "
               "blue: the right leg's other strides from cycle 2 on. Black dashes: Winter's right leg (his "
               "Table A.3 segments as the model's joints, the trunk upright), the one compared; grey dots: "
               "his Table A.4 as published (other landmarks). 0 % and 100 %: the right heel strikes; dashed "
               "grey lines: heel strikes (R/L).")
#: How to read a figure, under its caption.
_HOW_TO_READ = {
    "fig15_nominal_torques.png": ("Winter's clinical convention: hip and knee extensor, ankle plantarflexor "
                                  "+. Blue: the model's nominal torque per kg (thin: applied; faint: the "
                                  "other strides); black dots: Winter's bottom-up moments where his plate "
                                  "saw the foot."),
    "fig16_ankle_tracking.png": _ANGLES_HOW,
    "fig17_knee_tracking.png": _ANGLES_HOW,
    "hip_tracking.png": _ANGLES_HOW,
    "fig18_ground_force.png": "Solid: the right foot; dotted: both feet together; faint: the right foot's "
                              "other strides; markers and dashes: Winter's force plate where it is given.",
    "fig19_trunk_angle.png": "Green band: the ±0.5° acceptance band; wide light curve: the desired trunk "
                             "angle; thin: the actual one; faint: the other strides from cycle 2 on.",
    "zmp.png": "ZMP samples farther than the view from the support interval are drawn at its edge.",
}
#: Status banner styles; any other status (a new one included) is drawn in the warning style.
_STATUS_CLASS = {"COMPLETED": "status-completed", "FALLEN": "status-fallen", "FAILED": "status-failed"}
_JOINTS = ("hip", "knee", "ankle")
_FLAG_LABELS = {"pulls": "pulls on the floor", "slips": "slips", "cop_off_sole": "CoP off the sole",
                "any": "any of these"}
_FLAG_SENTENCE = {"pulls": "pulling on the floor", "slips": "slipping",
                  "cop_off_sole": "with the centre of pressure off the sole",
                  "sole_in_floor": "with a sole in the floor"}
#: The summary keys the report's own tables show; any other key goes to the table "Other".
_SHOWN = {"status", "reason", "controller", "samples", "dt_s", "duration_s", "period_s", "cycles",
          "wall_time_s", "mu_bound", "contact_violations", "first_contact_violation", "zmp", "events",
          "metrics", "files", "human_likeness"}
_SHOWN_METRICS = {"rms_error_deg_from_cycle_2", "max_error_deg_from_cycle_2", "trunk_deg_range_from_cycle_2",
                  "heel_strikes", "simulated_s", "wall_time_s", "compile_time_s", "heel_strike_errors",
                  "bounced_landings", "tracking_by_phase_from_cycle_2"}


def _num(x: Any, digits: int = 3) -> str:
    """A number for a reader: an int with spaces between thousands; a float with ``digits``
    decimals, or three significant digits (e-notation where needed) from 1e5 up and below
    10^−digits; "—" for a missing or non-finite one, yes/no for a bool."""
    if x is None or isinstance(x, bool):
        return "—" if x is None else ("yes" if x else "no")
    if isinstance(x, int):
        return f"{x:,}".replace(",", " ")
    v = float(x)
    if not math.isfinite(v):
        return "—"
    if v != 0.0 and (abs(v) >= 1e5 or abs(v) < 10.0 ** -digits):
        return f"{v:.3g}"
    return f"{v:.{digits}f}"


def _pct(fraction: Any) -> str:
    """A fraction as a percentage with one decimal; never 0.0 % or 100.0 % for a part."""
    if fraction is None:
        return "—"
    f = float(fraction)
    if 0.0 < f < 0.0005:
        return "< 0.1 %"
    if 0.9995 < f < 1.0:
        return "> 99.9 %"
    return f"{100.0 * f:.1f} %"


def _count(n: int, noun: str) -> str:
    """``n noun`` with the noun in the plural unless n is 1."""
    return f"{_num(int(n))} {noun}{'' if int(n) == 1 else 's'}"


def _length(m: float) -> str:
    """A length [m] as mm below a metre, else in m."""
    return f"{1000.0 * m:.1f} mm" if abs(m) < 1.0 else f"{m:.2f} m"


def _plain(v: Any) -> str:
    """Any JSON value as plain text (no brackets, quotes or ``None``)."""
    if isinstance(v, dict):
        return "; ".join(f"{_label(k)} {_plain(x)}" for k, x in v.items()) or "—"
    if isinstance(v, list | tuple):
        return ", ".join(_plain(x) for x in v) or "—"
    if isinstance(v, str):
        return v or "—"
    return _num(v)


def _label(key: str) -> str:
    return str(key).replace("_", " ")


def _flat_rows(d: dict[str, Any], prefix: str = "") -> list[tuple[str, str]]:
    rows: list[tuple[str, str]] = []
    for k, v in d.items():
        key = f"{prefix}{_label(k)}"
        if isinstance(v, dict) and v:
            rows += _flat_rows(v, f"{key}: ")
        else:
            rows.append((key, _plain(v)))
    return rows


def _esc(x: Any) -> str:
    return html.escape(str(x))


def _table(caption: str, header: tuple[str, ...], rows: Sequence[Sequence[str]], note: str = "") -> str:
    """An HTML table: a caption, a header row, data rows (the first column a row label)."""
    head = "".join(f"<th>{_esc(h)}</th>" for h in header)
    body = "\n".join("<tr>" + "".join(f"<t{'h' if k == 0 else 'd'}>{_esc(c)}</t{'h' if k == 0 else 'd'}>"
                                      for k, c in enumerate(r)) + "</tr>" for r in rows)
    foot = f'<p class="note">{_esc(note)}</p>' if note else ""
    return (f'<section class="table"><h3>{_esc(caption)}</h3><table><thead><tr>{head}</tr></thead>'
            f"<tbody>\n{body}\n</tbody></table>{foot}</section>")


def _end_time(s: dict[str, Any]) -> float | None:
    fall = s.get("events", {}).get("fall_time_s")
    return float(fall) if fall is not None else None


def status_line(summary_: dict[str, Any]) -> str:
    """The banner's text: the status, the reason and, for a fall whose reason does not say
    when, the fall's time (plain text)."""
    status = str(summary_.get("status") or "UNKNOWN")
    reason = str(summary_.get("reason") or "")
    line = status + (f": {reason}" if reason else "")
    when = _end_time(summary_)
    if status == "FALLEN" and when is not None and f"{when:.3f}" not in reason:
        line += f" (at t = {when:.3f} s)"
    return line


def mu_bound_sentence(summary_: dict[str, Any]) -> str:
    """What the μ-bound figure means for this run: whether the desired gait's own rates
    ‖q̇_des‖₁ exceed eq. (28)'s frozen-time bound μ, on how many samples (plain text)."""
    mu = summary_.get("mu_bound") or {}
    if not mu or mu.get("mu_rad_s") is None:
        return ""
    bound = float(mu["mu_rad_s"])
    top = mu.get("max_rate_rad_s")
    if int(mu.get("violation_samples") or 0) > 0:
        return (f"The eq. 28 frozen-time bound μ = {bound:g} rad/s is exceeded on "
                f"{_pct(mu.get('violation_fraction'))} of samples ({_num(mu.get('violation_time_s'), 2)} s; "
                f"‖q̇_des‖₁ reaches {_num(top, 2)} rad/s): the desired gait's own rates exceed μ, so the "
                "bound as printed does not hold for this gait, whatever the run's status.")
    return (f"The desired gait's rates stay within the eq. 28 frozen-time bound μ = {bound:g} rad/s "
            f"throughout (largest ‖q̇_des‖₁ {_num(top, 2)} rad/s).")


def reading(summary_: dict[str, Any]) -> list[tuple[str, bool]]:
    """The run in plain language, from its summary: (sentence, is_caveat) pairs.

    What was walked and how it ended; the RMS tracking errors and the trunk's range from cycle
    2 on; where the ZMP lay; the unilateral-contact violations; the μ bound
    (:func:`mu_bound_sentence`). Caveats are the sentences a reader of the status and the
    figures could otherwise miss: a fall or failure, contact violations, the bound exceeded.
    Sentences whose numbers the summary lacks are left out.
    """
    s = summary_
    m = s.get("metrics") or {}
    out = _ending_sentences(s, m)
    rms = m.get("rms_error_deg_from_cycle_2")
    if isinstance(rms, dict) and all(f"{sd}_{j}" in rms for sd in _SIDES for j in _JOINTS):
        parts = [f"{_num(rms[f'right_{j}'], 2)}/{_num(rms[f'left_{j}'], 2)}° at the {j}s" for j in
                 ("ankle", "knee", "hip")]
        worst = max(rms, key=lambda k: float(rms[k] if rms[k] is not None else -1.0))
        out.append((f"From cycle 2 on, the RMS tracking errors are {parts[0]}, {parts[1]} and {parts[2]} "
                    f"(right/left); the largest is the {_label(worst)}'s, {_num(rms[worst], 2)}°.", False))
    trunk = m.get("trunk_deg_range_from_cycle_2")
    if isinstance(trunk, list) and len(trunk) == 2 and None not in trunk:
        lo, hi = float(trunk[0]), float(trunk[1])
        out.append((f"The trunk stays between {lo:.2f}° and {hi:.2f}° from the vertical (a {hi - lo:.2f}° "
                    "range; the paper reports a 1° range).", hi - lo > 1.0))
    by_phase = _phase_share_sentence(m.get("tracking_by_phase_from_cycle_2"))
    if by_phase:
        out.append((by_phase, False))
    out += _support_sentences(s)
    mu = mu_bound_sentence(s)
    if mu:
        out.append((mu, int((s.get("mu_bound") or {}).get("violation_samples") or 0) > 0))
    return out


def _phase_share_sentence(by_phase: Any) -> str:
    """How much of the ankles' squared error the double supports hold (:func:`reading`), from the
    metrics' ``tracking_by_phase_from_cycle_2``; "" without a double support in it."""
    double = by_phase.get("double_support") if isinstance(by_phase, dict) else None
    if not isinstance(double, dict):
        return ""
    share = double.get("squared_error_share") or {}
    if not all(isinstance(share.get(f"{side}_ankle"), int | float) for side in _SIDES):
        return ""
    right, left = (100.0 * float(share[f"{side}_ankle"]) for side in _SIDES)
    return (f"The double supports take {100.0 * float(double.get('time_share', 0.0)):.0f} % of the time "
            f"from cycle 2 on and hold {right:.0f}/{left:.0f} % of the ankles' squared error (right/left).")


def _ending_sentences(s: dict[str, Any], m: dict[str, Any]) -> list[tuple[str, bool]]:
    """What was walked, and how the run ended (:func:`reading`); ``m`` the summary's metrics."""
    out: list[tuple[str, bool]] = []
    strikes = m.get("heel_strikes", (s.get("events") or {}).get("by_kind", {}).get("heel_strike", 0))
    duration = m.get("simulated_s", s.get("duration_s"))
    walked = f"The {s.get('controller', '')} controller walked {_num(duration, 2)} s"
    if s.get("cycles") is not None and s.get("period_s") is not None:
        walked += f" ({float(s['cycles']):.1f} cycles of the desired gait's {float(s['period_s']):.3f} s)"
    if s.get("dt_s") is not None:
        walked += f" at a {1000.0 * float(s['dt_s']):g} ms control step"
    out.append((walked + f", with {_count(strikes, 'heel strike')}.", False))
    bounced = m.get("bounced_landings") or []
    if bounced:
        first = bounced[0]
        out.append((f"{_count(len(bounced), 'landing')} bounced: the foot left the floor again within "
                    f"{1e3 * BOUNCE_WINDOW_S:.0f} ms (the first, the {first['side']} foot's at "
                    f"{_num(first['time_s'], 3)} s, after {1e3 * first['lifted_after_s']:.0f} ms).", True))
    if isinstance(m.get("disturbances"), dict):
        out.append((disturbance_sentence(m["disturbances"]), False))
    status = str(s.get("status") or "UNKNOWN")
    reason = str(s.get("reason") or "")
    when = _end_time(s)
    if status == "COMPLETED":
        out.append(("The simulation ran to its planned end.", False))
    elif status == "FALLEN" and reason.startswith("fell "):  # the walk's own reason: "fell at t = …: …"
        out.append((f"The robot {reason}.", True))
    elif status == "FALLEN":
        at = f" at t = {when:.3f} s" if when is not None and f"{when:.3f}" not in reason else ""
        out.append((f"The robot fell{at}" + (f": {reason}." if reason else "."), True))
    elif status == "FAILED":
        out.append(("The simulation failed" + (f": {reason}." if reason else "."), True))
    else:
        out.append((f"The run ended {status}" + (f": {reason}." if reason else "."), True))
    return out


def disturbance_sentence(d: dict[str, Any]) -> str:
    """What disturbed the walk, in words, from the summary's ``metrics.disturbances``
    (:func:`~sagittal.sim.walk_setup.walk_disturbances`)."""
    parts = []
    if d.get("arms") == "unmodelled":
        parts.append("the arms left out of the controller's feedback design, held by their own servos")
    if d.get("mass_mismatch"):
        more = "heavier" if float(d["mass_mismatch"]) > 0 else "lighter"
        parts.append(f"the controller's model {abs(100 * float(d['mass_mismatch'])):.3g} % {more} than the "
                     "body in every segment")
    if d.get("sensor_delay_ms"):
        parts.append(f"a {float(d['sensor_delay_ms']):g} ms sensor delay")
    noise = [f"{float(d[k]):g}{unit}" for k, unit in (("noise_deg", "°"), ("noise_deg_s", "°/s")) if d.get(k)]
    if noise:
        parts.append(f"{' and '.join(noise)} of measurement noise (s.d., seed {d.get('seed')})")
    if d.get("push_N_s"):
        parts.append(f"a {float(d['push_N_s']):g} N·s push at the hip at t = {float(d['push_time_s']):g} s")
    if not parts:
        return ("Nothing disturbed the walk: the controller's model is the body, measured without delay "
                "or noise.")
    named = " (the paper's disturbances)" if d.get("name") == "paper" else ""
    return "Disturbances" + named + ": " + "; ".join(parts) + "."


def _support_sentences(s: dict[str, Any]) -> list[tuple[str, bool]]:
    """Where the ZMP lay, and the unilateral-contact violations (:func:`reading`)."""
    out: list[tuple[str, bool]] = []
    z = s.get("zmp") or {}
    if z.get("inside_fraction") is not None:
        text = (f"The ZMP lies inside the support interval on {_pct(z['inside_fraction'])} of the "
                f"{_count(z.get('defined_samples') or 0, 'sample')} where it is defined")
        margin = z.get("min_margin_m")
        if margin is not None and float(margin) < 0.0:
            text += f", and up to {_length(-float(margin))} outside it"
        elif margin is not None:
            text += f" (smallest margin {_length(float(margin))})"
        out.append((text + ".", float(z["inside_fraction"]) < 1.0))
    cv = s.get("contact_violations") or {}
    if "any" in cv:
        total = int(cv["any"].get("total", 0))
        n = int(s.get("samples") or 0)
        if total == 0:
            out.append(("No sample broke the unilateral-contact conditions: no foot pulled on the floor, "
                        "slipped, had its centre of pressure off its sole or its sole in the floor.", False))
        else:
            kinds = ", ".join(f"{int(cv[k]['total'])} {_FLAG_SENTENCE[k]}" for k, _ in _FLAG_KINDS
                              if int((cv.get(k) or {}).get("total") or 0) > 0)
            text = (f"On {_count(total, 'sample')} ({_pct(total / n) if n else '—'}) a foot did what a "
                    f"real foot cannot ({kinds}): the plant's feet are held to the floor at their "
                    "contact points while in contact, which a real foot's are not")
            first = s.get("first_contact_violation")
            if first:
                text += (f". The run stops at the first such sample (t = {_num(first.get('time_s'))} s, the "
                         f"{first.get('foot')} foot): what would follow is no real body's motion")
            out.append((text + ".", True))
    return out


def _tables(s: dict[str, Any]) -> list[str]:
    """The summary as grouped tables; the keys they do not show go to a last table "Other"."""
    m = s.get("metrics") or {}
    out = [*_tracking_tables(m), *_likeness_tables(s.get("human_likeness") or {}), *_support_tables(s)]
    ev = s.get("events") or {}
    if ev:
        rows = [(_label(k), _num(v)) for k, v in sorted((ev.get("by_kind") or {}).items())]
        rows.append(("all", _num(ev.get("count"))))
        if ev.get("fall_time_s") is not None:
            rows.append(("fall at [s]", _num(ev["fall_time_s"])))
        out.append(_table("Events", ("kind", "count"), rows))
    out.append(_timing_table(s, m))
    other = {k: v for k, v in s.items() if k not in _SHOWN}
    other.update({f"metrics: {k}": v for k, v in m.items() if k not in _SHOWN_METRICS})
    if other:
        out.append(_table("Other", ("", "value"), _flat_rows(other)))
    return out


def _tracking_tables(m: dict[str, Any]) -> list[str]:
    """The tracking errors, the trunk's range and the heel strikes' errors (``m``: the metrics)."""
    out: list[str] = []
    rms, peak = m.get("rms_error_deg_from_cycle_2"), m.get("max_error_deg_from_cycle_2")
    if isinstance(rms, dict):
        peak = peak if isinstance(peak, dict) else {}
        out.append(_table("Tracking error from cycle 2 on [deg]",
                          ("joint", "RMS right", "RMS left", "largest right", "largest left"),
                          [(j, _num(rms.get(f"right_{j}")), _num(rms.get(f"left_{j}")),
                            _num(peak.get(f"right_{j}")), _num(peak.get(f"left_{j}"))) for j in _JOINTS]))
    out += _phase_table(m.get("tracking_by_phase_from_cycle_2"))
    trunk = m.get("trunk_deg_range_from_cycle_2")
    if isinstance(trunk, list) and len(trunk) == 2 and None not in trunk:
        out.append(_table("Trunk angle from the vertical, from cycle 2 on [deg]",
                          ("", "lowest", "highest", "range", "paper's range"),
                          [("trunk", _num(trunk[0]), _num(trunk[1]), _num(float(trunk[1]) - float(trunk[0])),
                            "1.000")]))
    strikes = m.get("heel_strike_errors")
    if isinstance(strikes, list) and strikes:
        out.append(_table(
            "Heel strikes", ("#", "time [s]", "foot", "largest leg-joint error [deg]", "settled after [s]"),
            [(str(k + 1), _num(h.get("time_s")), str(h.get("side", "")), _num(h.get("peak_error_deg")),
              "does not settle" if h.get("decay_s") is None else _num(h.get("decay_s")))
             for k, h in enumerate(strikes)],
            "Largest error of the six leg joints until the next heel strike, and the time after the strike "
            "from which it stays below the settling threshold (0.1° by default) to the next one."))
    return out


def _phase_table(by_phase: Any) -> list[str]:
    """The tracking error by support phase (the metrics' ``tracking_by_phase_from_cycle_2``) as a
    table, or nothing."""
    if not isinstance(by_phase, dict) or not by_phase:
        return []

    def pair(values: dict[str, Any], joint: str, scale: float, digits: int) -> str:
        return "/".join(_num(None if values.get(f"{side}_{joint}") is None
                             else scale * float(values[f"{side}_{joint}"]), digits) for side in _SIDES)

    rows = []
    for name, p in by_phase.items():
        rms, share = p.get("rms_error_deg") or {}, p.get("squared_error_share") or {}
        rows.append((_label(name), _num(100.0 * float(p.get("time_share", math.nan)), 0),
                     *(cell for j in _JOINTS for cell in (pair(rms, j, 1.0, 2), pair(share, j, 100.0, 0)))))
    header = ("phase", "time [%]",
              *(c for j in _JOINTS for c in (f"{j} RMS R/L [deg]", f"{j} share R/L [%]")))
    return [_table("Tracking error by support phase, from cycle 2 on", header, rows,
                   "The controller's support configuration at each sample; a joint's share is the part of "
                   "its squared error, summed from cycle 2 on, that falls in the phase.")]


#: The issue's human-likeness targets, said under the table.
_LIKENESS_TARGETS = ("Targets (issue 16): angles ≤ 4° RMS, ≤ 2.5° with the offset removed; vertical "
                     "force ≤ 0.08 BW RMS, correlation ≥ 0.97; moments ≤ 0.2 N·m/kg RMS; speed within 5 % "
                     "of 1.41 m/s.")


def _likeness_tables(h: dict[str, Any]) -> list[str]:
    """The human likeness (``h``: the summary's ``human_likeness``) as one table, or a note."""
    if not h:
        return []
    caption = (f"Human likeness: the right leg's mean stride from cycle {h.get('first_cycle')} on "
               "against Winter's")
    if "angles_deg" not in h:
        return [_table(caption, ("", ""), [("strides", _num(h.get("strides")))], str(h.get("note", "")))]
    rows = []
    for group, unit, names in (("angles_deg", "deg", _JOINTS), ("moments_Nm_per_kg", "N·m/kg", _JOINTS),
                               ("grf_bw", "BW", ("vertical", "horizontal"))):
        what = {"angles_deg": "angle", "moments_Nm_per_kg": "moment", "grf_bw": "force"}[group]
        for name in names:
            c = h[group][name]
            rows.append((f"{name} {what} [{unit}]", _num(c.get("rms")), _num(c.get("offset")),
                         _num(c.get("rms_without_offset")), _num(c.get("correlation"))))
    note = (f"{_count(int(h.get('strides') or 0), 'stride')} (cycles {_plain(h.get('cycles'))}), right "
            "heel strike to right heel strike, averaged in % gait. Mean speed "
            f"{_num(h.get('speed_m_s'), 2)} m/s "
            f"(Winter {_num(h.get('winter_speed_m_s'), 2)}). Angles in clinical signs (flexion, dorsiflexion "
            "+), moments in Winter's (extensor, plantarflexor +), nominal torques. " + _LIKENESS_TARGETS)
    return [_table(caption, ("", "RMS", "offset (model − Winter)", "RMS without offset", "correlation"),
                   rows, note)]


def _support_tables(s: dict[str, Any]) -> list[str]:
    """The unilateral-contact checks, the ZMP and the μ bound of eq. 28."""
    out: list[str] = []
    cv = s.get("contact_violations") or {}
    n = int(s.get("samples") or 0)
    if cv:
        out.append(_table("Unilateral-contact checks [samples]",
                          ("condition broken", "right foot", "left foot", "either foot", "of all samples"),
                          [(_FLAG_LABELS.get(k, _label(k)), _num(v.get("right")), _num(v.get("left")),
                            _num(v.get("total")), _pct(int(v.get("total") or 0) / n) if n else "—")
                           for k, v in cv.items()]))
    z = s.get("zmp") or {}
    if z:
        margin = z.get("min_margin_m")
        out.append(_table("Zero-moment point", ("", "value"), [
            ("samples where defined", _num(z.get("defined_samples"))),
            ("inside the support interval", _num(z.get("inside_samples"))),
            ("inside, of the defined", _pct(z.get("inside_fraction"))),
            ("smallest margin (− outside)", "—" if margin is None else _length(float(margin)))]))
    mu = s.get("mu_bound") or {}
    if mu:
        out.append(_table("Frozen-time bound of eq. 28", ("", "value"), [
            ("μ [rad/s]", _num(mu.get("mu_rad_s"), 2)),
            ("samples above μ", _num(mu.get("violation_samples"))),
            ("time above μ [s]", _num(mu.get("violation_time_s"))),
            ("above μ, of all samples", _pct(mu.get("violation_fraction"))),
            ("largest ‖q̇_des‖₁ [rad/s]", _num(mu.get("max_rate_rad_s"), 2)),
            ("largest excess over μ [rad/s]", _num(mu.get("max_excess_rad_s"), 2))], mu_bound_sentence(s)))
    return out


def _timing_table(s: dict[str, Any], m: dict[str, Any]) -> str:
    """Samples, step, simulated and wall time."""
    wall = s.get("wall_time_s", m.get("wall_time_s"))
    simulated = m.get("simulated_s", s.get("duration_s"))
    timing = [("samples", _num(s.get("samples"))),
              ("control step [ms]", _num(1000.0 * float(s["dt_s"])) if s.get("dt_s") is not None else "—"),
              ("simulated [s]", _num(simulated)), ("gait cycles", _num(s.get("cycles"), 2)),
              ("gait period [s]", _num(s.get("period_s"), 4)),
              ("wall time, set-up and walk [s]", _num(wall, 2)),
              ("numba compiling, apart [s]", _num(m.get("compile_time_s"), 2))]
    if wall and simulated:
        timing.append(("simulated per wall-clock second", _num(float(simulated) / float(wall), 2)))
    return _table("Timing", ("", "value"), timing)


_CSS = """
body { font-family: sans-serif; max-width: 1000px; margin: 1em auto; padding: 0 1em; color: #222; }
.status { padding: 0.8em 1em; border-radius: 6px; font-size: 1.4em; font-weight: bold; color: white; }
.status-completed { background: #2e7d32; } .status-fallen { background: #c62828; }
.status-failed { background: #6a1b9a; }
.status-other { background: #ffe082; color: #3e2723; border: 2px solid #ff8f00; }
.reading { font-size: 1.05em; line-height: 1.5; }
.caveat { background: #fff3e0; border-bottom: 2px solid #ff8f00; }
section.table { display: inline-block; vertical-align: top; margin: 0 2em 1.5em 0; }
h3 { font-size: 1em; margin: 0 0 0.3em 0; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { padding: 2px 10px; border-bottom: 1px solid #ddd; text-align: right; }
thead th { border-bottom: 2px solid #999; } tbody th { text-align: left; font-weight: normal; }
p.note { font-size: 0.8em; color: #555; max-width: 36em; }
figure { margin: 1.5em 0; } img { max-width: 100%; } figcaption { font-size: 0.9em; }
figcaption .how { color: #555; }
"""


def _data_uri(path: Path) -> str | None:
    if not path.is_file():
        return None
    kind = {".png": "image/png", ".gif": "image/gif"}.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{kind};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def _figure(folder: Path | None, name: str, caption: str, how: str = "") -> str:
    uri = _data_uri(folder / name) if folder is not None else None
    image = (f'<img src="{uri}" alt="{_esc(caption)}">' if uri is not None
             else f'<p class="note">({_esc(name)} was not written)</p>')
    extra = f'<br><span class="how">{_esc(how)}</span>' if how else ""
    return f"<figure>{image}<figcaption>{_esc(caption)} ({_esc(name)}){extra}</figcaption></figure>"


def report_html(record: WalkRecord, summary_: dict[str, Any], figures: tuple[str, ...] | None = None,
                gif: str = GIF_NAME, folder: str | os.PathLike[str] | None = None) -> str:
    """The run's HTML page, self-contained: every image is embedded as a base64 data URI.

    In order: the status banner (COMPLETED green, FALLEN red, FAILED purple, any other status in
    a warning style, each with its reason); the run in plain language (:func:`reading`), its
    caveats highlighted; the key figures (:data:`KEY_FIGURES`) and the GIF; the summary as
    grouped tables (tracking error per joint and side, trunk, heel strikes, contact checks, ZMP,
    the μ bound, events, timing, then any other key); the remaining figures.

    Parameters
    ----------
    record : WalkRecord
        The run (its controller names the page).
    summary_ : dict
        :func:`summary` of the run; every number shown comes from it.
    figures : tuple of str, optional
        The figure files to show (default: all of :data:`FIGURES`).
    gif : str
        The GIF's file name.
    folder : path-like, optional
        Where the figures and the GIF are read from to be embedded; a file not there (or no
        ``folder``) is shown as a note saying it was not written.

    Returns
    -------
    str
        The page; besides the images it refers to nothing but the run folder's own files
        (relative links to ``config.toml``, ``timeseries.csv``, ``summary.json``).
    """
    where = Path(folder) if folder is not None else None
    names = figures if figures is not None else tuple(f for f, _, _ in FIGURES)
    status = str(summary_.get("status") or record.status or "UNKNOWN")
    cls = _STATUS_CLASS.get(status, "status-other")
    sentences = " ".join(f'<span class="caveat">{_esc(t)}</span>' if caveat else _esc(t)
                         for t, caveat in reading(summary_))
    key, walk, rest = _figure_sections(where, names, gif, summary_)
    links = _data_links(summary_)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>sagittal walk: {_esc(status)}</title>
<style>{_CSS}</style></head><body>
<div class="status {cls}">{_esc(status_line(summary_))}</div>
<h1>sagittal walk: {_esc(summary_.get("controller", record.controller))} controller</h1>
<p class="reading">{sentences}</p>
<h2>Key figures</h2>
{key}
{walk}
<h2>Numbers</h2>
{"".join(_tables(summary_))}
<h2>More figures</h2>
{rest}
<p class="note">The images are embedded in this page; the run folder holds them as files too,
and the data beside it: {links}.</p>
</body></html>
"""


def _figure_sections(where: Path | None, names: tuple[str, ...], gif: str,
                     summary_: dict[str, Any]) -> tuple[str, str, str]:
    """The page's key figures (:data:`KEY_FIGURES` among ``names``), the GIF and the remaining
    figures, each as HTML."""
    captions = {f: c for f, _, c in FIGURES}

    def fig(name: str) -> str:
        how = mu_bound_sentence(summary_) if name == "mu_bound.png" else _HOW_TO_READ.get(name, "")
        return _figure(where, name, captions.get(name, name), how)

    key = "\n".join(fig(f) for f in KEY_FIGURES if f in names)
    rest = "\n".join(fig(f) for f in names if f not in KEY_FIGURES)
    walk = _figure(where, gif, "Stick figure, the camera following the hip",
                   "Blue: legs; orange with dots: arms; grey bar: trunk; the far (left) side lighter; "
                   "red dot: the ZMP.")
    return key, walk, rest


def _data_links(summary_: dict[str, Any]) -> str:
    """Relative links to the run folder's data files (not its images or pages)."""
    files = [f for f in summary_.get("files", ["config.toml", "timeseries.csv", "summary.json"])
             if not f.endswith((".png", ".gif", ".html"))]
    return ", ".join(f'<a href="{_esc(f)}">{_esc(f)}</a>' for f in files)


#: How many of :data:`FIGURES` the GIF's process draws after it: measured on the default walk, the
#: GIF 0.8 s and the first three figures 0.4 s, beside 0.9 s of the other eight and 0.3 s of the
#: time series and the summary here.
_FIGURES_BESIDE_GIF = 3


def _draw_figures(record: WalkRecord, folder: Path, figures: Sequence[tuple[str, str, str]],
                  plate: ForcePlate | None, dpi: int) -> None:
    """Draw ``figures`` (rows of :data:`FIGURES`) of ``record`` into ``folder`` as PNG at ``dpi``."""
    import matplotlib.pyplot as plt

    for name, function, _ in figures:
        plot = getattr(walk_figures, function)
        fig = plot(record, plate=plate) if function == "plot_ground_force" else plot(record)
        try:
            fig.savefig(folder / name, dpi=dpi)
        finally:
            plt.close(fig)


def _draw_gif_and_figures(record: WalkRecord, folder: Path, figures: Sequence[tuple[str, str, str]],
                          plate: ForcePlate | None, dpi: int, gif_fps: float, gif_max_frames: int) -> None:
    """The GIF of ``record`` into ``folder``, then ``figures`` (:func:`_draw_figures`)."""
    walk_animation.write_walk_gif(record, folder / GIF_NAME, fps=gif_fps, max_frames=gif_max_frames)
    _draw_figures(record, folder, figures, plate, dpi)


@contextlib.contextmanager
def _beside(function: Callable[..., Any], *args: Any, **kwargs: Any) -> Iterator[None]:
    """Run ``function(*args, **kwargs)`` in a forked process while the ``with`` block runs, and
    wait for it at the block's end (its exception raised here): the run folder's drawing, side by
    side on a machine with a second core. With one core, or without ``fork``, it runs first, in
    this process."""
    if (os.cpu_count() or 1) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        function(*args, **kwargs)
        yield
        return
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as pool:
        job = pool.submit(function, *args, **kwargs)
        try:
            yield
        except BaseException:
            job.cancel()
            raise
        job.result()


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
    target = Path(folder)
    with atomic_directory(target) as work:
        # The GIF and the first figures in a second process, the other figures and files here.
        with _beside(_draw_gif_and_figures, record, work, FIGURES[:_FIGURES_BESIDE_GIF], plate, dpi,
                     gif_fps, gif_max_frames):
            (work / "config.toml").write_text(config_toml_text, encoding="utf-8")
            (work / "timeseries.csv").write_text(timeseries_csv(record), encoding="utf-8")
            summ = summary(record)
            summ["files"] = ["config.toml", "timeseries.csv", "summary.json",
                             *(f for f, _, _ in FIGURES), GIF_NAME, "report.html"]
            _draw_figures(record, work, FIGURES[_FIGURES_BESIDE_GIF:], plate, dpi)
        (work / "summary.json").write_text(json.dumps(summ, indent=2, allow_nan=False) + "\n",
                                           encoding="utf-8")
        (work / "report.html").write_text(report_html(record, summ, folder=work), encoding="utf-8")
    return target
