"""Figures of a synthesised gait against Winter's (matplotlib, Agg; one function per figure).

Each ``plot_*`` takes a :class:`~sagittal.synthesis.problem.GaitSolution` and returns a figure;
:func:`write_figures` saves them all as :data:`FIGURES` into a folder. Degrees, % gait cycle and
body weights appear here only (the edges); the series are the unfolded stride of
:func:`~sagittal.synthesis.evaluation.stride_series`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from sagittal.conventions import FullSegment, Side
from sagittal.inverse.human import JOINTS
from sagittal.reference.segment_reference import builtin_segment_reference
from sagittal.synthesis.evaluation import (
    body_weight_N,
    clinical_moments,
    cop_ahead_of_ankle,
    stride_series,
    time_in_stance,
)
from sagittal.synthesis.problem import GaitSolution
from sagittal.synthesis.targets import human_moment_data, right_foot_force_bw, winter_plate, winter_targets

__all__ = ["FIGURES", "plot_centre_of_pressure", "plot_ground_forces", "plot_joint_angles",
           "plot_joint_moments", "plot_stick_figures", "write_figures"]

#: (file name, plot function name).
FIGURES = (("joint_angles.png", "plot_joint_angles"), ("ground_forces.png", "plot_ground_forces"),
           ("joint_moments.png", "plot_joint_moments"), ("centre_of_pressure.png", "plot_centre_of_pressure"),
           ("stick_figures.png", "plot_stick_figures"))


def _pct(solution: GaitSolution, t: Any) -> Any:
    return 100.0 * np.asarray(t) / solution.problem.timing.period_s


def plot_joint_angles(solution: GaitSolution) -> Any:
    """Right hip, knee, ankle over the stride [°] against the tracked Winter reference."""
    s = stride_series(solution)
    target = winter_targets(solution.problem.timing, s.time_s, solution.problem.trunk)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, JOINTS, strict=True)):
        ax.plot(_pct(solution, s.time_s), np.degrees(s.q[3 + i]), label="synthesised")
        ax.plot(_pct(solution, s.time_s), np.degrees(target.joints[i]), "--", label="Winter (A.3)")
        ax.set_ylabel(f"right {name} [°]")
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("% gait cycle (right heel strike = 0)")
    fig.tight_layout()
    return fig


def plot_ground_forces(solution: GaitSolution) -> Any:
    """Each foot's ground force (x, y) [BW] against Winter's plate (the left half a stride later)."""
    s = stride_series(solution)
    timing = solution.problem.timing
    bw = body_weight_N(solution)
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    pct = _pct(solution, s.time_s)
    for f, side in enumerate(("right", "left")):
        plate = right_foot_force_bw(winter_plate(), s.time_s / timing.period_s + 0.5 * f)
        for c, ax in enumerate(axes):
            line = ax.plot(pct, s.forces[f, c] / bw, label=f"{side} foot")[0]
            ax.plot(pct, plate[c], "--", color=line.get_color(), label=f"Winter, {side}")
    axes[0].set_ylabel("horizontal [BW]")
    axes[1].set_ylabel("vertical [BW]")
    axes[1].set_xlabel("% gait cycle")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_joint_moments(solution: GaitSolution) -> Any:
    """Right-leg torques (clinical: extensor / plantarflexor +) [N·m/kg] against the project's
    bottom-up moments of Winter's subject."""
    s = stride_series(solution)
    human = human_moment_data()
    mask = human.stride_mask() & human.grf_known
    moments = clinical_moments(solution, s)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, JOINTS, strict=True)):
        ax.plot(_pct(solution, s.time_s), moments[i], label="synthesised")
        ax.plot(human.gait_cycle_pct[mask], human.clinical(name)[mask], "--", label="bottom-up (Winter)")
        ax.set_ylabel(f"{name} [N·m/kg]")
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("% gait cycle")
    fig.tight_layout()
    return fig


def plot_centre_of_pressure(solution: GaitSolution) -> Any:
    """Each foot's contact point (its centre of pressure) ahead of its ankle over its stance [m],
    against Winter's; and the foot angle that decides it on a rolling sole [°]."""
    s = stride_series(solution)
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    stance = np.linspace(0.0, 1.0, 101)
    axes[0].plot(100 * stance, builtin_segment_reference().cop_ahead_of_ankle(stance), "k--",
                 label="Winter (force plate)")
    model = solution.problem.model
    for side, segment in ((Side.RIGHT, FullSegment.RIGHT_FOOT), (Side.LEFT, FullSegment.LEFT_FOOT)):
        fraction, ahead = cop_ahead_of_ankle(solution, s, side)
        axes[0].plot(100 * fraction, ahead, label=f"{side.value} foot (rolling contact point)")
        since, stance_s = time_in_stance(solution, s, side)
        order = np.argsort(since)
        on = order[since[order] <= stance_s]
        foot = model.segment_angles(s.q[:, on])[segment]
        axes[1].plot(100 * since[on] / stance_s, np.degrees(foot), label=f"{side.value} foot")
    axes[0].set_ylabel("ahead of the ankle [m]")
    axes[0].legend(fontsize=8)
    axes[1].set_ylabel("foot angle [°]")
    axes[1].set_xlabel("% of the foot's stance")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_stick_figures(solution: GaitSolution, frames: int = 12) -> Any:
    """A strip of stick figures over the stride (legs, trunk, arms)."""
    s = stride_series(solution)
    model = solution.problem.model
    names = model.point_names
    chains = [("hip", "r_knee", "r_ankle", "r_heel", "r_toe", "r_ankle"),
              ("hip", "l_knee", "l_ankle", "l_heel", "l_toe", "l_ankle"), ("hip", "shoulder"),
              ("shoulder", "r_elbow", "r_hand"), ("shoulder", "l_elbow", "l_hand")]
    fig, ax = plt.subplots(figsize=(11, 3.5))
    for k in np.linspace(0, s.time_s.size - 1, frames).astype(int):
        P = model.point_positions(s.q[:, k])
        for chain in chains:
            xy = np.array([P[names.index(n)] for n in chain])
            ax.plot(xy[:, 0], xy[:, 1], "-", color="C0" if chain[1].startswith("r") else "C1", lw=1.2)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.tight_layout()
    return fig


def write_figures(solution: GaitSolution, folder: Path, dpi: int = 110) -> list[str]:
    """Save every figure of :data:`FIGURES` into ``folder``; returns the file names."""
    for name, function in FIGURES:
        fig = globals()[function](solution)
        try:
            fig.savefig(folder / name, dpi=dpi)
        finally:
            plt.close(fig)
    return [name for name, _ in FIGURES]
