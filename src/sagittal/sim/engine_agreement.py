"""How far the compiled walk parts from the Python walk, beside how far the Python walk parts from itself.

The two engines compute the same equations in different orders, so they differ by rounding from
the first step (the torques by ~4e-14 N·m), and a walk — impacts, contact switches, an unstable
body — grows such differences by an amount set by the trajectory, not by the engines. The yardstick
for the engines' agreement is therefore the Python walk's own spread: its distance from itself when
its start's leg angles move by a rounding-level ``perturb_rad`` (1e-15 rad is ~20 rounding units of
a 0.3 rad angle). One such probe is one sample of how rounding moves the walk, and samples differ
by an order of magnitude (measured, the undisturbed walk by its tenth cycle: 3.9e-13 rad for
+1e-15 rad, 1.6e-12 for −1e-15), so :func:`rounding_spread` takes the largest of several
(:data:`PROBES_RAD`). Used by ``tests/sim/test_compiled_walk.py`` and
``scripts/walk_rounding_spread.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sagittal.conventions import LEG_COORDINATES
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, simulate_python_walk, walk_parts

__all__ = ["PROBES_RAD", "per_cycle_gap", "python_walk", "rounding_spread"]

#: The start's leg-angle offsets of :func:`rounding_spread`'s probes [rad].
PROBES_RAD = (1e-15, -1e-15, 2e-15, -2e-15)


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


def rounding_spread(config: WalkConfig, python: WalkRecord,
                    probes_rad: tuple[float, ...] = PROBES_RAD) -> np.ndarray:
    """The Python walk's spread from itself: over the probes, the largest |Δq| up to each cycle.

    Parameters
    ----------
    config : WalkConfig
    python : WalkRecord
        :func:`python_walk` of ``config``, unperturbed.
    probes_rad : tuple of float
        The start's leg-angle offsets [rad], one walk each.

    Returns
    -------
    ndarray, shape (cycles,)
        Per cycle, the largest |Δq| [rad and m] of any probe from ``python`` up to that cycle.

    Raises
    ------
    AssertionError
        If a probe's events differ from ``python``'s: its distance is then another walk's, not
        rounding's.
    """
    spread = None
    for offset in probes_rad:
        perturbed = python_walk(config, offset)
        if perturbed.events != python.events:
            raise AssertionError(f"the probe {offset:g} rad walks another walk: its events differ")
        gap = np.maximum.accumulate(per_cycle_gap(perturbed, python))
        spread = gap if spread is None else np.maximum(spread, gap)
    assert spread is not None
    return spread
