"""How the walk figures draw: the desired curve beneath the actual one (Figs. 16–17, 19), every
legend outside the axes, heel-strike lines that a reader can see (on the synthetic record of
test_walk_report, no simulation)."""

from __future__ import annotations

from collections.abc import Callable

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from sagittal.analysis import walk_figures, walk_report
from tests.analysis.test_walk_report import RECORD

TRACKING = (walk_figures.plot_ankle_tracking, walk_figures.plot_knee_tracking)


def _line(fig: Figure, label: str) -> Line2D:
    (found,) = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == label]
    return found


@pytest.mark.parametrize("plot", TRACKING)
def test_desired_beneath_the_actual_and_wider(plot: Callable[..., Figure]) -> None:
    fig = plot(RECORD)
    try:
        for side in ("right", "left"):
            desired, actual = _line(fig, f"{side}, desired"), _line(fig, f"{side}, actual")
            assert desired.get_zorder() < actual.get_zorder()
            # wide enough to show on both sides of the actual curve lying on it
            assert desired.get_linewidth() >= 2.5 * actual.get_linewidth()
            assert desired.get_linestyle() == "-"  # a band, not a dash pattern broken by the actual
            assert 0.15 <= (desired.get_alpha() or 1.0) <= 0.6  # light: the actual shows on it
            assert actual.get_alpha() in (None, 1.0)
            np.testing.assert_array_equal(desired.get_xdata(), actual.get_xdata())
    finally:
        plt.close(fig)


def test_trunk_desired_beneath_the_actual() -> None:
    fig = walk_figures.plot_trunk_angle(RECORD)
    try:
        desired, actual = _line(fig, "desired"), _line(fig, "actual")
        assert desired.get_zorder() < actual.get_zorder()
        assert desired.get_linewidth() >= 2.5 * actual.get_linewidth()
    finally:
        plt.close(fig)


@pytest.mark.parametrize("function", [f for _, f, _ in walk_report.FIGURES])
def test_legends_lie_outside_every_axes(function: str) -> None:
    fig = getattr(walk_figures, function)(RECORD)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
        legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
        assert legends, "the figure has a legend"
        page = fig.bbox
        for legend in legends:
            box = legend.get_window_extent(renderer)
            for ax in fig.axes:  # no data area (nor its tick labels) under the legend
                assert not box.overlaps(ax.get_window_extent(renderer)), (function, ax.get_title())
                ticks = ax.xaxis.get_tightbbox(renderer)
                assert ticks is None or not box.overlaps(ticks), function
            assert box.x0 >= page.x0 - 1 and box.x1 <= page.x1 + 1  # on the page, not cut off
            assert box.y0 >= page.y0 - 1 and box.y1 <= page.y1 + 1
    finally:
        plt.close(fig)


def _heel_strike_lines(fig: Figure) -> list[Line2D]:
    ax = fig.axes[0]
    return [ln for ln in ax.get_lines() if np.size(ln.get_xdata()) == 2
            and np.ptp(np.asarray(ln.get_xdata(), dtype=float)) == 0.0
            and tuple(np.asarray(ln.get_ydata(), dtype=float)) == (0.0, 1.0)  # axvline: full height
            and ln.get_color() != "tab:red"]


@pytest.mark.parametrize("plot", TRACKING)
def test_heel_strike_lines_are_visible_and_beneath_the_data(plot: Callable[..., Figure]) -> None:
    window = walk_figures.cycle_window(RECORD, 2)
    expected = sorted(100.0 * (e.time_s - window.start_s) / RECORD.period_s for e in RECORD.events
                      if e.kind == "heel_strike"
                      and 0.0 <= 100.0 * (e.time_s - window.start_s) / RECORD.period_s <= 100.0)
    assert len(expected) >= 2
    fig = plot(RECORD)
    try:
        lines = _heel_strike_lines(fig)
        assert sorted(float(ln.get_xdata()[0]) for ln in lines) == pytest.approx(expected)  # type: ignore[index]
        data = [ln for ln in fig.axes[0].get_lines() if str(ln.get_label()).endswith(("desired", "actual"))]
        for ln in lines:
            grey = np.mean(to_rgb(ln.get_color()))
            assert 0.2 <= grey <= 0.6  # mid grey: visible on white, unlike a data colour
            assert (ln.get_alpha() or 1.0) >= 0.6
            assert ln.get_linewidth() >= 0.8
            assert ln.get_linestyle() not in ("-", "None")  # dashed
            assert ln.get_zorder() < min(d.get_zorder() for d in data)
        labels = [t.get_text() for t in fig.axes[0].texts]
        assert sorted(x for x in labels if x in ("R", "L")) == sorted(
            "R" if e.side == "right" else "L" for e in RECORD.events if e.kind == "heel_strike"
            and 0.0 <= 100.0 * (e.time_s - window.start_s) / RECORD.period_s <= 100.0)
    finally:
        plt.close(fig)
