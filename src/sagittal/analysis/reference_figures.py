"""Figures and series of the reference motion: the paper's Figs. 9, 10 and 11 (§2.2.1).

Plot functions take ``ax=None`` and return the figure; they never show it. Degrees, degrees per
second and % gait cycle appear only here, at the edge.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")  # library figures are written, never shown
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from sagittal.conventions import FloatArray
from sagittal.reference.builtin import GaitReference
from sagittal.reference.gait import WinterAngles

__all__ = [
    "ReferenceSeries",
    "plot_joint_accelerations",
    "plot_joint_angles",
    "plot_joint_velocities",
    "reference_series",
]

JOINTS = ("hip", "knee", "ankle")
_LABELS = ("hip flexion", "knee flexion", "ankle dorsiflexion")
_COLOURS = ("tab:blue", "tab:orange", "tab:green")


@dataclass(frozen=True)
class ReferenceSeries:
    """Clinical angles of one leg over one cycle, signal × time.

    Attributes
    ----------
    percent_cycle : ndarray, shape (n,)
        % gait cycle from right heel contact.
    time_s : ndarray, shape (n,)
    q, qd, qdd : ndarray, shape (3, n)
        Hip flexion, knee flexion, ankle dorsiflexion [rad, rad/s, rad/s²].
    side : str
    toe_off_percent : float
        That leg's toe off [% cycle].
    """

    percent_cycle: FloatArray
    time_s: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    side: str
    toe_off_percent: float

    def to_csv(self) -> str:
        """The series as CSV text (SI units; the cycle in %)."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        names = [f"{j}_{kind}" for kind in ("rad", "rad_s", "rad_s2") for j in JOINTS]
        writer.writerow(["gait_cycle_pct", "time_s", *names])
        for i in range(self.time_s.size):
            writer.writerow([f"{self.percent_cycle[i]:.4f}", f"{self.time_s[i]:.6f}",
                             *(f"{x:.9g}" for x in np.concatenate([self.q[:, i], self.qd[:, i],
                                                                   self.qdd[:, i]]))])
        return out.getvalue()


def reference_series(gait: GaitReference, side: str = "right", points: int = 201) -> ReferenceSeries:
    """Sample one cycle of a reference gait (clinical angles) at ``points`` instants."""
    pct = np.linspace(0.0, 100.0, points)
    t = pct / 100.0 * gait.period_s
    q, qd, qdd = gait.clinical(t, side)
    return ReferenceSeries(pct, t, q, qd, qdd, side, 100.0 * gait.toe_off_s(side) / gait.period_s)


def _plot(series: ReferenceSeries, which: int, scale: float, ylabel: str, title: str,
          winter: WinterAngles | None, ax: Axes | None) -> Figure:
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 4.2))
    else:
        fig = ax.get_figure()  # type: ignore[assignment]
    values = (series.q, series.qd, series.qdd)[which]
    for row, (label, colour) in enumerate(zip(_LABELS, _COLOURS, strict=True)):
        ax.plot(series.percent_cycle, scale * values[row], color=colour, lw=1.8, label=label)
    if winter is not None:
        data = (winter.angles.as_array(), winter.omega_rad_s, winter.alpha_rad_s2)[which]
        hs0, hs1 = winter.events.heel_strike_s[0], winter.events.heel_strike_s[1]
        t = winter.angles.time_s
        inside = (t >= hs0) & (t <= hs1)
        pct = (t[inside] - hs0) / (hs1 - hs0) * 100.0
        for row, colour in enumerate(_COLOURS):
            ax.plot(pct, scale * np.asarray(data)[row, inside], "o", ms=2.5, color=colour, alpha=0.6,
                    label="Winter (2009) Table A.4" if row == 0 else None)
    ax.axvline(series.toe_off_percent, color="0.4", ls="--", lw=0.8)
    ax.text(series.toe_off_percent, ax.get_ylim()[1], " toe off", fontsize=8, va="top", color="0.3")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlim(0.0, 100.0)
    ax.set_xlabel("gait cycle [% from right heel contact]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


def plot_joint_angles(series: ReferenceSeries, winter: WinterAngles | None = None,
                      ax: Axes | None = None) -> Figure:
    """Fig. 9: hip, knee and ankle angles over the cycle (+ = flexion/dorsiflexion) [deg]."""
    return _plot(series, 0, 180.0 / np.pi, "angle [deg]",
                 f"Fig. 9: joint trajectories ({series.side} leg)", winter, ax)


def plot_joint_velocities(series: ReferenceSeries, winter: WinterAngles | None = None,
                          ax: Axes | None = None) -> Figure:
    """Fig. 10: joint angular velocities [rad/s]."""
    return _plot(series, 1, 1.0, "angular velocity [rad/s]",
                 f"Fig. 10: joint angular velocities ({series.side} leg)", winter, ax)


def plot_joint_accelerations(series: ReferenceSeries, winter: WinterAngles | None = None,
                             ax: Axes | None = None) -> Figure:
    """Fig. 11: joint angular accelerations [rad/s²]."""
    return _plot(series, 2, 1.0, "angular acceleration [rad/s²]",
                 f"Fig. 11: joint angular accelerations ({series.side} leg)", winter, ax)
