"""Figures and series of the MSIP reference model: the paper's Figs. 4 and 5 (§1.2).

Plot functions take ``ax=None`` and return the figure; they never show it. Body weights appear
only here, at the edge.
"""

from __future__ import annotations

import csv
import io

import matplotlib

matplotlib.use("Agg")  # library figures are written, never shown
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from sagittal.reference.msip import MSIPSamples
from sagittal.reference.msip_walk import ForcePlateFit

__all__ = ["fit_series_csv", "plot_msip_energies", "plot_msip_ground_force", "samples_csv"]


def _axes(ax: Axes | None, size: tuple[float, float] = (7.0, 4.2)) -> tuple[Figure, Axes]:
    if ax is None:
        fig, ax = plt.subplots(figsize=size)
        return fig, ax
    return ax.get_figure(), ax  # type: ignore[return-value]


def plot_msip_ground_force(fit: ForcePlateFit | None = None, samples: MSIPSamples | None = None,
                           body_weight_N: float | None = None, ax: Axes | None = None) -> Figure:
    """Fig. 4: the MSIP's ground reaction force against the force plate [BW].

    With a :class:`ForcePlateFit`, the right spring (the one on the plate) against Winter's
    plate over the right stance, with its metrics in the legend; otherwise the per-leg forces of
    ``samples`` (e.g. a periodic walk) divided by ``body_weight_N``.
    """
    fig, ax = _axes(ax)
    if fit is not None:
        t = fit.time_s - fit.time_s[0]
        for k, (name, colour) in enumerate((("horizontal", "tab:orange"), ("vertical", "tab:blue"))):
            rms = fit.rms_vertical_bw if k else fit.rms_horizontal_bw
            r = fit.r_vertical if k else fit.r_horizontal
            ax.plot(t, fit.measured_bw[:, k], "o", ms=3, color=colour,
                    label=f"force plate, {name} (Winter 2009, A.5)")
            ax.plot(t, fit.model_right_bw[:, k], "-", color=colour, lw=1.8,
                    label=f"MSIP right spring, {name}: RMS {rms:.3f} BW, r = {r:.3f}")
            if fit.two_springs:
                ax.plot(t, fit.model_left_bw[:, k], ":", color=colour, lw=1.2,
                        label=f"MSIP left spring, {name}" if k else None)
        ax.set_xlabel("time from right heel contact [s]")
        ax.set_title("Fig. 4: ground reaction force, MSIP fitted to the right stance")
    elif samples is not None and body_weight_N is not None:
        for leg, style in ((0, "-"), (1, "--")):
            for k, colour in ((0, "tab:orange"), (1, "tab:blue")):
                force = samples.grf_N[:, leg, k] / body_weight_N
                ax.plot(samples.t, force, style, color=colour, lw=1.6,
                        label=f"{('right', 'left')[leg]} leg, {('horizontal', 'vertical')[k]}")
        ax.set_xlabel("time [s]")
        ax.set_title("Fig. 4: ground reaction force of the periodic MSIP walk")
    else:
        raise ValueError("plot_msip_ground_force needs a fit, or samples and body_weight_N")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_ylabel("force [body weights]")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig


def plot_msip_energies(samples: MSIPSamples, ax: Axes | None = None) -> Figure:
    """Fig. 5: potential (gravity + spring), kinetic and total mechanical energy, each relative to
    its initial value [J]."""
    fig, ax = _axes(ax)
    potential = samples.energy_gravitational_J + samples.energy_spring_J
    kinetic, total = samples.energy_kinetic_J, samples.energy_total_J
    ax.plot(samples.t, potential - potential[0], color="tab:blue", label="potential (gravity + spring)")
    ax.plot(samples.t, kinetic - kinetic[0], color="tab:orange", label="kinetic")
    ax.plot(samples.t, total - total[0], color="k", lw=1.8, label="total")
    if np.any(samples.dissipated_J > 0):
        ax.plot(samples.t, -samples.dissipated_J, ":", color="0.4", label="− dissipated by the damper")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("change from the initial value [J]")
    ax.set_title("Fig. 5: energy of the MSIP walk")
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


def fit_series_csv(fit: ForcePlateFit) -> str:
    """The fitted and measured forces on the plate's time base, as CSV [s, BW]."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["time_s", "plate_horizontal_bw", "plate_vertical_bw", "model_right_horizontal_bw",
                "model_right_vertical_bw", "model_left_horizontal_bw", "model_left_vertical_bw"])
    for i, t in enumerate(fit.time_s):
        w.writerow([f"{t:.4f}", *(f"{x:.6g}" for x in (*fit.measured_bw[i], *fit.model_right_bw[i],
                                                       *fit.model_left_bw[i]))])
    return out.getvalue()


def samples_csv(samples: MSIPSamples) -> str:
    """COM, per-leg ground forces and energies over time, as CSV (SI units)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["time_s", "com_x_m", "com_y_m", "com_vx_m_s", "com_vy_m_s",
                "right_fx_N", "right_fy_N", "left_fx_N", "left_fy_N",
                "energy_gravitational_J", "energy_spring_J", "energy_kinetic_J", "energy_total_J",
                "dissipated_J"])
    for i, t in enumerate(samples.t):
        w.writerow([f"{t:.5f}", *(f"{x:.9g}" for x in (
            *samples.com_position[i], *samples.com_velocity[i], *samples.grf_N[i, 0], *samples.grf_N[i, 1],
            samples.energy_gravitational_J[i], samples.energy_spring_J[i], samples.energy_kinetic_J[i],
            samples.energy_total_J[i], samples.dissipated_J[i]))])
    return out.getvalue()
