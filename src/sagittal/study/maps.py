"""Robustness maps of a study (matplotlib, Agg): survive or fall, and the tracking error, over two axes.

* :func:`survival_map`: over the two axes of ``[maps] survival`` (e.g. push impulse × push
  time), in each cell the share of the walks that survived (COMPLETED) among those there —
  more than one when the study has other axes — from red (none) to green (all), with the
  counts written in; in random mode each walk is a mark (green dot: survived; red cross: not).
* :func:`rms_map`: over ``[maps] rms`` (e.g. mass mismatch × sensor delay), the RMS tracking
  error from cycle 2, the mean over the six leg joints [deg] (``rms_mean_deg``), averaged over
  the cell's surviving walks; a cell with none is grey ("fell").
* Each map draws one panel per value of ``[maps] by`` (by default the controller, when it is an
  axis), side by side on one colour scale.

A cell of no walk yet (a study still running) is left white. Walks that raised (ERROR) are left
out of the maps (the report lists them). A push time's axis shows the gait phase the push hits
too (% of the cycle from the right heel strike), read from the point's own gait.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import Colormap
from matplotlib.figure import Figure

from sagittal.study.results import ERROR, SURVIVED
from sagittal.study.study_config import Study

__all__ = ["AXIS_LABELS", "RMS_COLUMN", "map_files", "rms_map", "survival_map"]

#: The column the tracking-error map shows.
RMS_COLUMN = "rms_mean_deg"
#: Axis labels of the usual study fields (any other field is labelled by its name).
AXIS_LABELS = {"push_N_s": "push impulse at the hip [N·s] (+ forward)",
               "push_time_s": "push time after the start [s]",
               "mass_mismatch": "mass mismatch (controller's model / plant − 1)",
               "sensor_delay_ms": "sensor delay [ms]", "noise_deg": "angle noise (s.d.) [deg]",
               "noise_deg_s": "rate noise (s.d.) [deg/s]", "initial_error_deg": "initial joint error [deg]",
               "bandwidth_hz": "controller bandwidth [Hz]", "seed": "noise seed", "cycles": "gait cycles"}
Columns = Mapping[str, Sequence[Any]]


def map_files(study: Study) -> dict[str, str]:
    """The maps a study draws: file name → which (``"survival"`` or ``"rms"``); none without
    numeric axes."""
    files = {}
    if study.maps.survival:
        files["survival_map.png"] = "survival"
    if study.maps.rms:
        files["rms_map.png"] = "rms"
    return files


def survival_map(study: Study, columns: Columns, dpi: int = 110) -> Figure:
    """The survive/fall map (module docstring) of the study's rows ``columns`` (column → values,
    e.g. ``pyarrow.Table.to_pydict()``)."""
    return _faceted(study, columns, study.maps.survival, "survival", dpi)


def rms_map(study: Study, columns: Columns, dpi: int = 110) -> Figure:
    """The tracking-error map (module docstring) of the study's rows ``columns``."""
    return _faceted(study, columns, study.maps.rms, "rms", dpi)


def _faceted(study: Study, columns: Columns, axes: tuple[str, ...], kind: str, dpi: int) -> Figure:
    """One panel per value of ``maps.by`` (or one), on one colour scale, with its colour bar."""
    by = study.maps.by
    facets: list[Any] = list(study.axis(by).grid_values()) if by else [None]
    status = np.asarray(columns.get("status", []), dtype=object)
    rms = np.array([np.nan if v is None else v for v in columns.get(RMS_COLUMN, [])], dtype=float)
    kept = status != ERROR
    width = 4.6 if len(axes) == 2 else 5.2
    fig = Figure(figsize=(width * len(facets) + 1.2, 4.4 if len(axes) == 2 else 2.6), dpi=dpi,
                 layout="constrained")
    panels = fig.subplots(1, len(facets), squeeze=False, sharey=True)[0]
    cmap, vmax = _scale(kind, rms[kept & (status == SURVIVED)])
    image = None
    for ax, facet in zip(panels, facets, strict=True):
        here = kept & (np.asarray(columns.get(by, []), dtype=object) == facet) if by else kept
        data = {name: np.asarray(columns.get(name, []), dtype=float)[here] for name in axes}
        survived, values = status[here] == SURVIVED, rms[here]
        draw = _grid_panel if study.mode == "grid" else _scatter_panel
        image = draw(ax, study, axes, data, survived, values, kind, cmap, vmax) or image
        ax.set_title(f"{by} = {facet}" if by else study.name, fontsize=10)
        if ax is not panels[0]:
            ax.set_ylabel("")
    if image is not None:
        label = ("share of the walks that survived" if kind == "survival"
                 else "RMS error from cycle 2, mean of 6 leg joints [deg]")
        fig.colorbar(image, ax=list(panels), label=label, shrink=0.9)
    what = "Survive or fall" if kind == "survival" else "Tracking error of the surviving walks"
    raised = int((~kept).sum())
    note = f"; {raised} raised, left out" if raised else ""
    fig.suptitle(f"{what}: {study.name} ({int(kept.sum())} walks{note})", fontsize=11)
    return fig


def _scale(kind: str, survived_rms: np.ndarray) -> tuple[Colormap, float]:
    """The colour map and its top: survival from red (0) to green (1); RMS from 0 to the
    largest surviving walk's."""
    from matplotlib import colormaps

    if kind == "survival":
        return colormaps["RdYlGn"], 1.0
    finite = survived_rms[np.isfinite(survived_rms)]
    top = float(finite.max()) if finite.size else 0.0
    return colormaps["viridis"], top if top > 0.0 else 1.0


def _cells(values: Sequence[Any]) -> np.ndarray:
    return np.array(sorted({float(v) for v in values}), dtype=float)


def _grid_panel(ax: Axes, study: Study, axes: tuple[str, ...], data: dict[str, np.ndarray],
                survived: np.ndarray, values: np.ndarray, kind: str, cmap: Colormap, vmax: float) -> Any:
    """A grid study's panel: a cell per pair of axis values, coloured, its numbers written in."""
    xs = _cells(study.axis(axes[0]).grid_values())
    ys = _cells(study.axis(axes[1]).grid_values()) if len(axes) == 2 else np.array([0.0])
    shade = np.full((ys.size, xs.size), np.nan)
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            at = data[axes[0]] == x
            if len(axes) == 2:
                at &= data[axes[1]] == y
            n, k = int(at.sum()), int(survived[at].sum())
            text, shade[j, i] = _cell(kind, n, k, values[at & survived])
            if n and np.isnan(shade[j, i]):
                ax.add_patch(_grey_cell(i, j))
            if text:
                ax.text(i, j, text, ha="center", va="center", fontsize=8,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})
    image = ax.imshow(shade, origin="lower", cmap=cmap, vmin=0.0, vmax=vmax, aspect="auto")
    ax.set_xticks(range(xs.size), [_tick(study, axes[0], x) for x in xs], fontsize=8)
    ax.set_xlabel(_label(study, axes[0]), fontsize=9)
    if len(axes) == 2:
        ax.set_yticks(range(ys.size), [_tick(study, axes[1], y) for y in ys], fontsize=8)
        ax.set_ylabel(_label(study, axes[1]), fontsize=9)
    else:
        ax.set_yticks([])
    return image


def _cell(kind: str, n: int, k: int, rms: np.ndarray) -> tuple[str, float]:
    """A cell's text and shade: survival "k/n" and k/n; RMS the mean of its survivors (NaN and
    "fell" if none); "" and NaN for no walk."""
    if n == 0:
        return "", np.nan
    if kind == "survival":
        return f"{k}/{n}", k / n
    return ("fell", np.nan) if rms.size == 0 else (f"{rms.mean():.2f}", float(rms.mean()))


def _grey_cell(i: int, j: int) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((i - 0.5, j - 0.5), 1.0, 1.0, facecolor="0.8", edgecolor="none", zorder=0)


def _scatter_panel(ax: Axes, study: Study, axes: tuple[str, ...], data: dict[str, np.ndarray],
                   survived: np.ndarray, values: np.ndarray, kind: str, cmap: Colormap, vmax: float) -> Any:
    """A random study's panel: a mark per walk (survival: green dot or red cross; RMS: a dot
    coloured by its error, a grey cross for one that did not survive)."""
    x = data[axes[0]]
    y = data[axes[1]] if len(axes) == 2 else np.zeros_like(x)
    ax.scatter(x[~survived], y[~survived], marker="x", s=22,
               c="tab:red" if kind == "survival" else "0.55", label="did not survive")
    if kind == "survival":
        ax.scatter(x[survived], y[survived], marker="o", s=18, c="tab:green", label="survived")
        image = None
    else:
        image = ax.scatter(x[survived], y[survived], c=values[survived], cmap=cmap, vmin=0.0, vmax=vmax,
                           s=22, label="survived")
    ax.set_xlabel(AXIS_LABELS.get(axes[0], axes[0]), fontsize=9)
    if len(axes) == 2:
        ax.set_ylabel(AXIS_LABELS.get(axes[1], axes[1]), fontsize=9)
    else:
        ax.set_yticks([])
    ax.legend(fontsize=7, loc="best")
    return image


def _label(study: Study, name: str) -> str:
    """An axis's label; a push time's on a grid says its ticks give the gait phase too."""
    text = AXIS_LABELS.get(name, name)
    if name == "push_time_s" and study.points and _phase_percent(study.points[0].settings, 0.0) is not None:
        text += " (gait phase, % from the right heel strike)"
    return text


def _tick(study: Study, name: str, value: float) -> str:
    """An axis value as a tick label; a push time with the gait phase it falls at."""
    text = f"{value:g}"
    if name != "push_time_s" or not study.points:
        return text
    phase = _phase_percent(study.points[0].settings, value)
    return text if phase is None else f"{text}\n({phase:.0f} %)"


def _phase_percent(settings: Mapping[str, Any], push_time_s: float) -> float | None:
    """Where in the gait cycle a push at ``push_time_s`` after the start falls [% from the right
    heel strike], for a single-support start (None from standing: its clock starts before the
    cycle)."""
    from sagittal.sim.walk_setup import WalkConfig

    if settings.get("start") != "single_support":
        return None
    config = WalkConfig(**settings)
    dt = config.dt_s
    start = round(config.start_time_s / dt) * dt  # on the control grid, as the walk starts
    return 100.0 * ((start + push_time_s) % config.period_s) / config.period_s
