"""The start folder: a synthesized start from standing (:mod:`sagittal.synthesis.start`) as data.

The same layout as the gait folder (:mod:`sagittal.synthesis.gait_folder`: ``gait.csv`` with one
row per collocation point of its four phases, the phase named in each row; ``gait.toml``;
``summary.json``), of format :data:`START_FORMAT`; ``gait.toml`` has, besides the phases (with
each one's feet and their rolling references), the ``[start]`` table: its duration, the first
step, the standing knee bend and the join — the gait it joins (``gait``), at its right heel
strike (``event``), ``time_s`` after standing, the left foot's footprint x₀ there
(``footprint_m``). :func:`load_start` reads it back without CasADi into a :class:`StartGait`.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import tomli_w

from sagittal.conventions import FloatArray, Side
from sagittal.errors import DataFileError
from sagittal.files import RUN_MARKER, atomic_directory
from sagittal.synthesis.gait_folder import StoredPoints, _csv, _read_points, _through_points

if TYPE_CHECKING:
    from sagittal.synthesis.start import StartSolution

__all__ = ["ROLLING_START_DIR", "ROLLING_START_GAIT", "START_FORMAT", "StartGait", "load_start",
           "rolling_start", "write_start_folder"]

START_FORMAT = "sagittal-start-1"
#: The shipped start from standing into the shipped heel-strike gait (the default problem of
#: :func:`~sagittal.synthesis.start.default_start_problem`), written by
#: ``scripts/regenerate_default_gait.py start``: package data, read without CasADi.
ROLLING_START_DIR = Path(__file__).resolve().parent / "data" / "rolling_start"
#: The gait the shipped start joins, as ``WalkConfig.gait`` names it (its folder's own, tested).
ROLLING_START_GAIT = "heel_strike"


def _metadata(solution: StartSolution, gait_name: str) -> dict[str, Any]:
    p = solution.problem
    return {
        "format": START_FORMAT,
        "start": {"duration_s": p.duration_s, "standing_s": p.standing_s, "first_step_s": p.first_step_s,
                  "first_step_m": solution.first_step_m, "knee_bend_rad": p.knee_bend_rad,
                  "standing_tilt_rad": p.standing_tilt_rad,
                  "stance_tilt_rad": p.standing_tilt_rad if p.stance_tilt_rad is None else p.stance_tilt_rad,
                  "standing_spread_m": p.standing_spread_m,
                  "standing_margin_m": p.standing_margin_m, "spread_s": p.spread_s, "unload_s": p.unload_s,
                  "first_heel_strike_impulse_N_s": [float(x) for x in solution.impulse],
                  "join": {"gait": gait_name, "event": "right_heel_strike", "time_s": p.duration_s,
                           "footprint_m": solution.first_step_m}},
        "phases": [{"name": ph.name, "start_s": float(ph.time_s[0]), "end_s": float(ph.time_s[-1]),
                    "intervals": (ph.time_s.size - 1) // 2, "feet": list(ph.feet),
                    "reference_x_m": dict(ph.references or {})} for ph in solution.phases],
        "contact": {"kind": "rolling", "ground_height_m": 0.0,
                    "friction_coefficient": p.limits.friction_coefficient},
        "model": {"total_mass_kg": p.model.total_mass_kg, "sole": "two_arc"},
        "weights": {k: float(v) for k, v in p.weights.__dict__.items()},
        "solver": {"status": solution.status, "success": solution.success,
                   "iterations": solution.iterations, "solve_s": solution.solve_s},
    }


def write_start_folder(solution: StartSolution, folder: str | os.PathLike[str], summary: dict[str, Any],
                       gait_name: str = "heel_strike") -> Path:
    """Write the start folder (module docstring) atomically; ``gait_name`` names the joined gait
    as ``WalkConfig.gait`` does. Returns its path."""
    target = Path(folder)
    with atomic_directory(target) as work:
        (work / "gait.csv").write_text(_csv(solution), encoding="utf-8")  # type: ignore[arg-type]
        (work / "gait.toml").write_text(tomli_w.dumps(_metadata(solution, gait_name)), encoding="utf-8")
        summary = {**summary, "files": [RUN_MARKER, "gait.csv", "gait.toml", "summary.json"]}
        (work / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=True) + "\n",
                                           encoding="utf-8")
    return target


@dataclass(frozen=True)
class StartGait(StoredPoints):
    """A start read back from its folder (t = 0 standing): its four phases' points
    (:class:`~sagittal.synthesis.gait_folder.StoredPoints`)."""

    @property
    def duration_s(self) -> float:
        """From standing to the joined right heel strike [s]."""
        return float(self.metadata["start"]["duration_s"])

    @property
    def footprint_m(self) -> float:
        """The left foot's rolling reference x₀ at the join [m] (the right foot's is 0)."""
        return float(self.metadata["start"]["join"]["footprint_m"])

    @property
    def joined_gait(self) -> str:
        """The gait joined, as ``WalkConfig.gait`` names it."""
        return str(self.metadata["start"]["join"]["gait"])

    def feet(self, t: float) -> list[Side]:
        """The feet on the ground at time t [s] (a time on a phase junction: the later phase's),
        the leading one (the last to land; the right while standing) first."""
        phases = self.metadata["phases"]
        current = next((p for p in reversed(phases) if t >= p["start_s"] - 1e-12), phases[0])
        feet = [Side(s) for s in current["feet"]]
        lead = Side.LEFT if current["name"].startswith("second") else Side.RIGHT
        return sorted(feet, key=lambda s: s != lead)

    def references(self, t: float) -> dict[str, float]:
        """The rolling references x₀ [m] of the feet on the ground at time t [s]."""
        phases = self.metadata["phases"]
        current = next((p for p in reversed(phases) if t >= p["start_s"] - 1e-12), phases[0])
        return {k: float(v) for k, v in current["reference_x_m"].items()}

    def motion(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """q, q̇, q̈ at times t [s] in [0, :attr:`duration_s`], each (13, *shape(t)): the quintic
        Hermite through the stored points (exactly the solution's at them)."""
        times = np.clip(np.asarray(t, dtype=float), self.time_s[0], self.time_s[-1])
        return _through_points(self.time_s, self.q, self.v, self.a, times)

    def torques_and_forces(self, t: float, feet: list[Side]) -> tuple[FloatArray, FloatArray]:
        """The start's torques (10,) [N·m] and the ``feet``'s (F_x, F_y) stacked [N] at time t,
        linearly between its points (a junction's time: the later phase's)."""
        k = int(np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0, self.time_s.size - 2))
        span = self.time_s[k + 1] - self.time_s[k]
        f = float(np.clip((t - self.time_s[k]) / span, 0.0, 1.0))
        tau = (1 - f) * self.tau[:, k] + f * self.tau[:, k + 1]
        lam = [(1 - f) * self.forces[s.row, c, k] + f * self.forces[s.row, c, k + 1]
               for s in feet for c in (0, 1)]
        return tau, np.array(lam)


def load_start(folder: str | os.PathLike[str]) -> StartGait:
    """Read a start folder written by :func:`write_start_folder`.

    Raises
    ------
    DataFileError
        A missing or malformed ``gait.csv`` or ``gait.toml``.
    """
    start = StartGait(*_read_points(Path(folder), START_FORMAT))
    if "start" not in start.metadata:
        raise DataFileError(str(Path(folder) / "gait.toml"), "no [start] table")
    return start


def rolling_start() -> StartGait:
    """The shipped start from standing (:data:`ROLLING_START_DIR`), without solving (or CasADi)."""
    return load_start(ROLLING_START_DIR)
