"""How far the compiled walk parts from the Python walk, beside how far the Python walk parts from itself.

The two engines compute the same equations in different orders, so they differ by rounding from
the first step (the torques by ~4e-14 N·m), and a walk — impacts, contact switches, an unstable
body — grows such differences by an amount set by the trajectory, not by the engines. The yardstick
for the engines' agreement is therefore the Python walk's own spread: its distance from itself when
its start's leg angles move by a rounding-level ``perturb_rad`` (1e-15 rad is ~20 rounding units of
a 0.3 rad angle). Used by ``tests/sim/test_compiled_walk.py`` and ``scripts/walk_rounding_spread.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sagittal.conventions import LEG_COORDINATES
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, simulate_python_walk, walk_parts

__all__ = ["per_cycle_gap", "python_walk"]


def python_walk(config: WalkConfig, perturb_rad: float = 0.0) -> WalkRecord:
    """The Python walk of ``config``'s parts, its start's leg angles moved by ``perturb_rad``.

    Parameters
    ----------
    config : WalkConfig
        The walk; its parts are built afresh, so that no controller state is shared with another walk.
    perturb_rad : float
        Added to every leg joint's starting angle [rad].

    Returns
    -------
    WalkRecord
    """
    parts = walk_parts(config)
    q0 = parts.start.q.copy()
    q0[LEG_COORDINATES] += perturb_rad
    moved = dataclasses.replace(parts, start=dataclasses.replace(parts.start, q=q0))
    return simulate_python_walk(moved, config.mu_rad_s, config.controller)


def per_cycle_gap(a: WalkRecord, b: WalkRecord) -> list[float]:
    """The largest |Δq| [rad and m] over each gait cycle (``a.period_s``) of the samples both
    records have.

    Parameters
    ----------
    a, b : WalkRecord
        Two records of walks from the same start time, sampled alike.

    Returns
    -------
    list of float
        One entry per cycle, from the first.
    """
    n = min(a.time_s.size, b.time_s.size)
    gap = np.abs(a.q[:, :n] - b.q[:, :n]).max(axis=0)
    cycle = np.floor((a.time_s[:n] - a.time_s[0]) / a.period_s).astype(int)
    return [float(gap[cycle == k].max()) for k in range(cycle.max() + 1)]
