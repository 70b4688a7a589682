"""The gait folder of ``sagittal synthesize``: the solution, loadable back as a reference motion.

Layout (written inside :func:`~sagittal.files.atomic_directory`: complete or absent)::

    <folder>/
      gait.csv        one row per collocation point of the half stride (nodes and midpoints):
                      time, phase, node flag, q, q̇, q̈ (13 each), τ (10), each foot's force and
                      contact point x; SI units in the header; every number to 17 digits
      gait.toml       metadata: speed, stride, period, phases (times, intervals, feet), the feet's
                      rolling references, sole, weights, trunk setting, solver status
      summary.json    solver status, iterations, times, objective terms, every residual of
                      :func:`~sagittal.synthesis.checks.consistency`, the human-likeness figures
      *.png           :data:`~sagittal.synthesis.figures.FIGURES`

:func:`load_gait` reads a folder back into a :class:`SynthesizedGait`, whose :meth:`~SynthesizedGait.
motion` gives q, q̇, q̈ at any time of the (whole, mirror-unfolded, periodic) stride: the quintic
Hermite through the stored (q, q̇, q̈) of consecutive points (:mod:`sagittal.interpolation`), so
the rates at the points are the solution's exactly and consistent in between.
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import tomli_w

from sagittal.conventions import FloatArray, FullCoordinate, FullJoint
from sagittal.errors import DataFileError, ParameterError
from sagittal.files import RUN_MARKER, atomic_directory
from sagittal.interpolation import QUINTIC_HERMITE
from sagittal.params.body import BodyParameters
from sagittal.synthesis.soles import with_sole, with_sole_parameters
from sagittal.synthesis.symmetry import MIRROR
from sagittal.tables import numeric_columns, read_csv

if TYPE_CHECKING:
    from sagittal.synthesis.problem import GaitSolution

__all__ = [
    "DEFAULT_GAIT_DIR",
    "ELLIPSE_HEEL_APPROACH_M_S",
    "ELLIPSE_HEEL_STRIKE_GAIT_DIR",
    "FORMAT",
    "HEEL_STRIKE_GAIT_DIR",
    "HEEL_STRIKE_M_S",
    "StoredPoints",
    "SynthesizedGait",
    "default_gait",
    "ellipse_heel_strike_gait",
    "gait_columns",
    "heel_strike_gait",
    "load_gait",
    "write_gait_folder",
]

FORMAT = "sagittal-gait-1"
#: The shipped default gait (Winter's speed, the two-arc sole, default weights), written by
#: ``scripts/regenerate_default_gait.py``: package data, read without CasADi.
DEFAULT_GAIT_DIR = Path(__file__).resolve().parent / "data" / "default_gait"
#: The shipped heel-strike gait: the default problem with a plastic heel strike at
#: :data:`HEEL_STRIKE_M_S` (``GaitProblem.heel_strike_m_s``), the rolling walk's reference.
HEEL_STRIKE_GAIT_DIR = Path(__file__).resolve().parent / "data" / "heel_strike_gait"
#: The heel's speed at the shipped heel-strike gaits' landing [m/s].
HEEL_STRIKE_M_S = 0.2
#: The shipped heel-strike gait on the ellipse soles (``sagittal synthesize --sole ellipse``):
#: :func:`~sagittal.synthesis.problem.heel_strike_problem` ``("ellipse")``. The rolling walk
#: along it completes undisturbed; the paper's scenario (the arms unmodelled, 10 % mass mismatch,
#: 5 ms delay, 0.1° noise) it does not (it fails at 0.57–0.68 s for noise seeds 0–4).
ELLIPSE_HEEL_STRIKE_GAIT_DIR = Path(__file__).resolve().parent / "data" / "ellipse_heel_strike_gait"
#: The heel's horizontal speed bound over the end of the swing of the shipped ellipse gait
#: (``GaitProblem.heel_approach_m_s``) [m/s], measured: unbounded its walk falls (its docstring).
ELLIPSE_HEEL_APPROACH_M_S = 0.5
_Q = [c.name.lower() for c in FullCoordinate]
_TAU = [j.name.lower() for j in FullJoint]


def _unit(i: int, order: int) -> str:
    base = "m" if i in (FullCoordinate.HIP_X, FullCoordinate.HIP_Y) else "rad"
    return base + ("", "_s", "_s2")[order]


def gait_columns() -> list[str]:
    """The CSV header (names with SI units)."""
    cols = ["time_s", "phase", "node"]
    for order, prefix in enumerate(("q", "v", "a")):
        cols += [f"{prefix}_{n}_{_unit(i, order)}" for i, n in enumerate(_Q)]
    cols += [f"tau_{n}_N_m" for n in _TAU]
    for side in ("right", "left"):
        cols += [f"force_{side}_x_N", f"force_{side}_y_N", f"contact_{side}_x_m"]
    return cols


def _contact_x(solution: GaitSolution, q: FloatArray, side: str) -> float:
    from sagittal.model.contact import lowest_sole_point

    return float(lowest_sole_point(solution.problem.model, q, side)[0][0])  # type: ignore[arg-type]


def _csv(solution: GaitSolution) -> str:
    lines = [",".join(gait_columns())]
    for ph in solution.phases:
        for j in range(ph.time_s.size):
            row: list[str] = [repr(float(ph.time_s[j])), ph.name, "1" if j % 2 == 0 else "0"]
            for arr in (ph.q, ph.v, ph.a, ph.tau):
                row += [repr(float(x)) for x in arr[:, j]]
            for f, side in enumerate(("right", "left")):
                on = side in ph.feet
                cx = _contact_x(solution, ph.q[:, j], side) if on else math.nan
                row += [repr(float(ph.forces[f, 0, j])), repr(float(ph.forces[f, 1, j])), repr(cx)]
            lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def _metadata(solution: GaitSolution, extra: dict[str, Any]) -> dict[str, Any]:
    p = solution.problem
    t = p.timing
    return {
        "format": FORMAT,
        "gait": {"speed_m_s": t.speed_m_s, "stride_length_m": t.stride_length_m, "period_s": t.period_s,
                 "double_support_s": t.double_support_s,
                 "symmetry": "half stride; the second half is the first with left and right exchanged"},
        "phases": [{"name": ph.name, "start_s": float(ph.time_s[0]), "end_s": float(ph.time_s[-1]),
                    "intervals": (ph.time_s.size - 1) // 2, "feet": list(ph.feet)} for ph in solution.phases],
        "contact": {"kind": "rolling", "ground_height_m": 0.0,
                    "reference_x_m": {k: float(v) for k, v in solution.references.items()},
                    "friction_coefficient": p.limits.friction_coefficient},
        "model": {"total_mass_kg": p.model.total_mass_kg, **extra},
        "weights": {k: float(v) for k, v in p.weights.__dict__.items()},
        "trunk": p.trunk,
        "solver": {"status": solution.status, "success": solution.success,
                   "iterations": solution.iterations, "solve_s": solution.solve_s},
    }


def write_gait_folder(solution: GaitSolution, folder: str | os.PathLike[str], summary: dict[str, Any],
                      model_info: dict[str, Any] | None = None, figures: bool = True) -> Path:
    """Write the gait folder (module docstring) atomically; returns its path."""
    target = Path(folder)
    with atomic_directory(target) as work:
        (work / "gait.csv").write_text(_csv(solution), encoding="utf-8")
        metadata = tomli_w.dumps(_metadata(solution, model_info or {}))
        (work / "gait.toml").write_text(metadata, encoding="utf-8")
        names: list[str] = []
        if figures:
            from sagittal.synthesis.figures import write_figures

            names = write_figures(solution, work)
        summary = {**summary, "files": [RUN_MARKER, "gait.csv", "gait.toml", "summary.json", *names]}
        (work / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=True) + "\n",
                                           encoding="utf-8")
    return target


@dataclass(frozen=True)
class StoredPoints:
    """The collocation points of a folder's ``gait.csv`` and its ``gait.toml``.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        The collocation points [s] (a phase junction appears twice).
    phase : tuple of str, length n
    q, v, a : ndarray, shape (13, n)
    tau : ndarray, shape (10, n)
    forces : ndarray, shape (2, 2, n)
        [foot (right, left), (F_x, F_y)] [N].
    metadata : dict
        ``gait.toml``.
    """

    time_s: FloatArray
    phase: tuple[str, ...]
    q: FloatArray
    v: FloatArray
    a: FloatArray
    tau: FloatArray
    forces: FloatArray
    metadata: dict[str, Any]


@dataclass(frozen=True)
class SynthesizedGait(StoredPoints):
    """A gait read back from its folder: its half stride's points (:class:`StoredPoints`)."""

    @property
    def period_s(self) -> float:
        """The stride's period [s]."""
        return float(self.metadata["gait"]["period_s"])

    @property
    def stride_length_m(self) -> float:
        """[m]."""
        return float(self.metadata["gait"]["stride_length_m"])

    def body_for(self, body: BodyParameters) -> BodyParameters:
        """``body`` with the soles this gait was synthesized on (its ``model.sole`` and, where the
        folder records them, their fitted ``sole_parameters_m``), for a walk along it.

        Raises
        ------
        ParameterError
            ``body`` is not the one the gait was made for (its total mass differs by more than
            1e-9 relative from the gait's ``model.total_mass_kg``).
        """
        model = self.metadata.get("model", {})
        mass = float(model.get("total_mass_kg", body.total_mass_kg))
        if abs(body.total_mass_kg - mass) > 1e-9 * mass:
            raise ParameterError("gait", f"a gait for a body of {mass:.4g} kg",
                                 f"a gait synthesized for this body ({body.total_mass_kg:.4g} kg)")
        shaped = with_sole(body, str(model.get("sole", "two_arc")))
        values = model.get("sole_parameters_m")
        return with_sole_parameters(shaped, values) if values else shaped

    def _stride_points(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The stride's points: the half stride, its mirror, the first point a stride later. A
        contact event's time appears twice, with each side's acceleration (q̈ jumps there): the
        stored toe off, the heel strike between the halves (the half's last point, then the
        mirror of its first) and the one at the stride's end."""
        half = 0.5 * self.period_s
        t, q, v, a = self.time_s, self.q, self.v, self.a
        q2 = q[MIRROR].copy()
        q2[0] += 0.5 * self.stride_length_m
        q3 = q[:, :1].copy()
        q3[0] += self.stride_length_m
        return (np.r_[t, t + half, 2 * half], np.hstack([q, q2, q3]), np.hstack([v, v[MIRROR], v[:, :1]]),
                np.hstack([a, a[MIRROR], a[:, :1]]))

    def motion(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """q, q̇, q̈ at times t [s] (any; periodic in the stride, the base x advancing by the
        stride length each period), each (13, *shape(t)).

        Quintic Hermite through the stored points: exactly the solution's at the points; each
        interval between two of them uses its own side's values at a contact event (a time at
        an event is read as just after it).
        """
        T = self.period_s
        times = np.asarray(t, dtype=float)
        cycles = np.floor(times / T)
        q, v, a = _through_points(*self._stride_points(), times - cycles * T)
        q[0] = q[0] + cycles * self.stride_length_m
        return q, v, a


def _through_points(tp: FloatArray, qp: FloatArray, vp: FloatArray, ap: FloatArray, times: FloatArray
                    ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """q, q̇, q̈ (13, *shape(times)) at ``times`` inside [tp[0], tp[-1]] [s]: the quintic Hermite
    through the points (tp (n,), states (13, n)) of the interval each time is in (a time stored
    twice, a contact event, read as the later interval's)."""
    k = np.clip(np.searchsorted(tp, times, side="right") - 1, 0, tp.size - 2)
    dt = tp[k + 1] - tp[k]
    tau = (times - tp[k]) / dt
    q, v, a = (np.zeros((13, *times.shape)) for _ in range(3))
    for i in range(13):
        boundary = np.stack([qp[i, k], vp[i, k] * dt, ap[i, k] * dt**2,
                             qp[i, k + 1], vp[i, k + 1] * dt, ap[i, k + 1] * dt**2])
        p, dp, ddp = _hermite_columns(boundary, tau)
        q[i], v[i], a[i] = p, dp / dt, ddp / dt**2
    return q, v, a


def _hermite_columns(boundary: FloatArray, tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The quintic Hermite of :mod:`sagittal.interpolation` with one curve per sample: boundary
    (6, *shape(tau)) in τ units, returns p, dp/dτ, d²p/dτ² of the shape of τ."""
    c = QUINTIC_HERMITE @ boundary.reshape(6, -1)  # (6, m)
    t = np.asarray(tau, dtype=float).reshape(-1)
    k = np.arange(6)[:, None]
    powers = t[None, :] ** k  # (6, m)
    p = np.sum(c * powers, axis=0)
    dp = np.sum(k[1:] * c[1:] * powers[:5], axis=0)
    ddp = np.sum(k[2:] * (k[2:] - 1) * c[2:] * powers[:4], axis=0)
    shape = np.shape(tau)
    return p.reshape(shape), dp.reshape(shape), ddp.reshape(shape)


def load_gait(folder: str | os.PathLike[str]) -> SynthesizedGait:
    """Read a gait folder written by :func:`write_gait_folder`.

    Raises
    ------
    DataFileError
        A missing or malformed ``gait.csv`` or ``gait.toml``.
    """
    return SynthesizedGait(*_read_points(Path(folder), FORMAT))


def _read_points(root: Path, expected_format: str) -> tuple[Any, ...]:
    """time (n,), phases, q, q̇, q̈ (13, n), τ (10, n), forces (2, 2, n) and the metadata of the
    folder ``root`` (``gait.csv``, ``gait.toml`` of format ``expected_format``)."""
    meta_path = root / "gait.toml"
    try:
        metadata = tomllib.loads(meta_path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFileError(str(meta_path), "not found (a gait folder of `sagittal synthesize`)") from None
    except tomllib.TOMLDecodeError as err:
        raise DataFileError(str(meta_path), f"not TOML: {err}") from None
    if metadata.get("format") != expected_format:
        raise DataFileError(str(meta_path),
                            f"format {metadata.get('format')!r}, expected {expected_format!r}")
    csv_path = root / "gait.csv"
    header, rows, _ = read_csv(csv_path)
    expected = gait_columns()
    if header != expected:
        raise DataFileError(str(csv_path), f"header differs from {FORMAT}'s columns")
    # The contact points are informational (NaN off the ground); everything else is read.
    numeric = [c for c in expected if c != "phase" and not c.startswith("contact_")]
    values = numeric_columns(csv_path, header, rows, numeric)
    phase = tuple(r[header.index("phase")] for r in rows)

    def block(prefix: str) -> FloatArray:
        return np.stack([np.asarray(values[c], dtype=float) for c in numeric if c.startswith(prefix)])

    q, v, a = (block(f"{p}_") for p in ("q", "v", "a"))
    tau = block("tau_")
    forces = np.stack([np.stack([np.asarray(values[f"force_{s}_{c}_N"], dtype=float) for c in "xy"])
                       for s in ("right", "left")])
    return np.asarray(values["time_s"], dtype=float), phase, q, v, a, tau, forces, metadata


def default_gait() -> SynthesizedGait:
    """The shipped default gait (:data:`DEFAULT_GAIT_DIR`), without solving (or CasADi)."""
    return load_gait(DEFAULT_GAIT_DIR)


def heel_strike_gait() -> SynthesizedGait:
    """The shipped heel-strike gait (:data:`HEEL_STRIKE_GAIT_DIR`), without solving (or CasADi)."""
    return load_gait(HEEL_STRIKE_GAIT_DIR)


def ellipse_heel_strike_gait() -> SynthesizedGait:
    """The shipped heel-strike gait on the ellipse soles (:data:`ELLIPSE_HEEL_STRIKE_GAIT_DIR`),
    without solving (or CasADi)."""
    return load_gait(ELLIPSE_HEEL_STRIKE_GAIT_DIR)
