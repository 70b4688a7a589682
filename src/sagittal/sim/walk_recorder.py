"""The walk's recorder: one sample per control step, and the
:class:`~sagittal.sim.walk_record.WalkRecord` built from them."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from sagittal.conventions import SIDES, Configuration, FloatArray, Side
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel
from sagittal.sim.integrator import contact_flags
from sagittal.sim.walk_events import StepForces
from sagittal.sim.walk_record import CONTACT_NAMES, WalkEvent, WalkRecord

__all__ = ["SERIES", "ZMP_MIN_LOAD", "WalkRecorder", "walk_record"]

#: The ZMP is recorded only while the ground carries more than this [body weights]: the ZMP of a
#: body the ground hardly carries (a flicker of force, a pull) is no point of the floor worth drawing.
ZMP_MIN_LOAD = 0.05

#: The series of a sample (:func:`walk_record`).
SERIES = ("t", "q", "v", "qd", "vd", "tau", "tnom", "F", "cop", "zmp", "lo", "hi", "contact", "phase",
          "flags", "rate")
_KEYS = SERIES


class WalkRecorder:
    """Collects the samples of a walk (the state at each step's start, what the step read) and
    builds its record; the read-outs the record keeps beside the state (ZMP, support polygon,
    contact checks, codes) are computed here.

    Parameters
    ----------
    plant : FullModel
    """

    def __init__(self, plant: FullModel) -> None:
        self.plant = plant
        self._p = plant.parameter_vector
        self._body_weight = plant.total_mass_kg * plant.gravity_m_s2
        self._rows: dict[str, list[Any]] = {k: [] for k in _KEYS}

    @property
    def last(self) -> tuple[FloatArray, FloatArray]:
        """The feet's (Fx, Fy, M) (2, 3) and centres of pressure (2,) of the last sample."""
        return self._rows["F"][-1], self._rows["cop"][-1]

    def add(self, t: float, q: FloatArray, v: FloatArray, desired: tuple[FloatArray, FloatArray],
            tau: FloatArray, tau_nominal: FloatArray, taken: StepForces,
            contacts: dict[Side, FootContact | None], configuration: Configuration, rate: float,
            points: FloatArray, extra_flags: np.ndarray | None = None) -> np.ndarray:
        """One sample of the welded plant: the state (q, v) (13,) at t, its point positions
        (n_points, 2) [m] and the step from it (``taken``); its contact checks (2,)
        (:func:`~sagittal.sim.integrator.contact_flags`, OR ``extra_flags`` (2,): the walk's own
        checks' bits)."""
        forces, cop, arrays = taken.forces, taken.cop, taken.arrays
        flags = np.array(contact_flags(q, arrays.kinds, arrays.friction, arrays.soles, forces, cop, self._p))
        if extra_flags is not None:
            flags |= extra_flags
        kinds = {s: (c.kind if (c := contacts[s]) is not None else None) for s in SIDES}
        self.add_sample(t, q, v, desired, tau, tau_nominal, forces, cop, kinds, flags, configuration, rate,
                        points)
        return flags

    def add_sample(self, t: float, q: FloatArray, v: FloatArray, desired: tuple[FloatArray, FloatArray],
                   tau: FloatArray, tau_nominal: FloatArray, forces: FloatArray, cop: FloatArray,
                   kinds: Mapping[Side, str | None], flags: np.ndarray, configuration: Configuration,
                   rate: float, points: FloatArray) -> None:
        """One sample of any plant: the state (q, v) (13,) at t, the feet's (Fx, Fy, M) (2, 3)
        [N, N, N·m] and centres of pressure x (2,) [m] over the step from it, each foot's contact
        kind (``"flat"``, ``"rolling"`` or None in the air), check bits (2,) and the point
        positions at q (n_points, 2) [m]."""
        fy = forces[:, 1]
        total = float(fy.sum())
        loaded = np.where(fy > 0, fy * np.nan_to_num(cop), 0.0)
        zmp = float(np.nansum(loaded) / total) if total > ZMP_MIN_LOAD * self._body_weight else math.nan
        names = self.plant.point_names
        stance_x = [points[names.index(f"{s.value[0]}_{pt}"), 0]
                    for s in SIDES if kinds[s] is not None for pt in ("heel", "toe")]
        codes = [CONTACT_NAMES.index(kinds[s] or "none") for s in SIDES]
        for key, value in (("t", t), ("q", q), ("v", v), ("qd", desired[0]), ("vd", desired[1]), ("tau", tau),
                           ("tnom", tau_nominal), ("F", forces), ("cop", cop), ("zmp", zmp),
                           ("lo", min(stance_x) if stance_x else math.nan),
                           ("hi", max(stance_x) if stance_x else math.nan), ("contact", codes),
                           ("phase", configuration.phase.code), ("flags", flags), ("rate", rate)):
            self._rows[key].append(value)

    def truncate(self) -> None:
        """Drop a sample left half-added (a step that raised): every series ends at the same one."""
        shortest = min(len(x) for x in self._rows.values())
        for key in self._rows:
            del self._rows[key][shortest:]

    def record(self, events: list[WalkEvent], status: str, reason: str, mu_rad_s: float, period_s: float,
               dt_s: float, controller_name: str) -> WalkRecord:
        """The record of the samples so far."""
        return walk_record({k: np.array(v_) for k, v_ in self._rows.items()}, self.plant, events, status,
                           reason, mu_rad_s, period_s, dt_s, controller_name)


def walk_record(series: Mapping[str, np.ndarray], plant: FullModel, events: list[WalkEvent], status: str,
                reason: str, mu_rad_s: float, period_s: float, dt_s: float, controller_name: str
                ) -> WalkRecord:
    """The record of a walk's samples, each series sample-major: ``series[k][n]`` is sample n's
    (the keys :data:`SERIES`; e.g. ``"q"`` (n, 13), ``"F"`` (n, 2, 3))."""
    arr = series
    return WalkRecord(arr["t"], arr["q"].T, arr["v"].T, arr["qd"].T, arr["vd"].T, arr["tau"].T,
                      arr["tnom"].T, np.moveaxis(arr["F"], 0, -1), arr["cop"].T, arr["zmp"], arr["lo"],
                      arr["hi"], arr["contact"].T, arr["phase"], arr["flags"].T, arr["rate"], mu_rad_s,
                      tuple(events), status, reason, period_s, dt_s, controller_name, plant.body)
