"""Winter's (2009) force plate under the right foot (Appendix A, Table A.5): the MSIP's target.

The paper compares the MSIP's vertical ground reaction force with force-plate measurements
(Fig. 4, its reference [13]); :func:`load_winter_force_plate` reads the measurement this package
fits (:mod:`sagittal.reference.msip_walk`).

Data (``sagittal/data/winter2009``, see its ``PROVENANCE.md``)
--------------------------------------------------------------
* ``winter2009_A5_grf_cop.csv``: 106 frames at ≈ 70 Hz, t = 0 … 1.501 s (times as printed,
  rounded to 1 ms). The **ground's force on the right foot**: horizontal + forward (propulsive),
  − braking, and vertical + up [N]; the centre of pressure x [m] in the lab frame (empty while the
  foot is unloaded). The plate caught one step: the foot is loaded on frames 28–69 only (the next
  heel contact, frame 97, is off the plate). There is no left-foot plate.
* ``winter2009_events.csv``: right heel contacts (HCR, frames 28 and 97: 0.386 s and 1.373 s)
  and toe offs (TOR, frames 1 and 70: 0 s and 0.987 s) from the source's STATE column, and the
  left events estimated by half-stride symmetry (``TOL_est``, ``HCL_est``; flagged as
  estimates: the source has no left-foot data).
* Body mass 56.7 kg, so one body weight is 56.7 × 9.81 = 556.2 N (Winter normalises with 9.81).

The folder is, in this order, the ``data_dir`` argument, ``$SAGITTAL_WINTER_DIR``, or the
copy shipped with the package (:data:`~sagittal.reference.gait.PACKAGED_WINTER_DIR`). Every
problem with a file raises :class:`~sagittal.errors.DataFileError` naming the file and, where it
applies, the column and the 1-based data row.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sagittal.conventions import GRAVITY_M_S2, FloatArray
from sagittal.errors import DataFileError, ParameterError
from sagittal.reference.gait import WINTER_DIR_ENV, default_winter_dir
from sagittal.tables import parse_number, read_csv

__all__ = [
    "MAX_VERTICAL_BW",
    "PLATE_NOISE_BW",
    "WINTER_BODY_MASS_KG",
    "WINTER_DIR_ENV",
    "ForcePlate",
    "GaitEvent",
    "load_winter_force_plate",
    "winter_data_dir",
]

#: Winter's (2009) Appendix A subject [kg] (PROVENANCE.md §3).
WINTER_BODY_MASS_KG = 56.7
#: A plate's vertical force may read this far below zero [body weights] (its noise about zero
#: in swing); lower, the ground would pull the foot.
PLATE_NOISE_BW = 0.05
#: ... and at most this [body weights]: walking loads peak near 1.2, running near 3, landings
#: from a jump below 10.
MAX_VERTICAL_BW = 10.0

_GRF_FILE = "winter2009_A5_grf_cop.csv"
_EVENTS_FILE = "winter2009_events.csv"
_GRF_COLUMNS = ("frame", "time_s", "grf_horizontal_N", "grf_vertical_N")
_COP_COLUMN = "cop_x_m"


@dataclass(frozen=True)
class GaitEvent:
    """One gait event of Winter's trial.

    Attributes
    ----------
    name : str
        ``"HCR"`` (right heel contact), ``"TOR"`` (right toe off), or an estimate such as
        ``"TOL_est"``, ``"HCL_est"``.
    frame : float
        Frame number (1-based; estimates may fall between frames).
    time_s : float
        [s].
    estimate : bool
        True for events not in the source (the left foot's, by symmetry).
    description : str
    """

    name: str
    frame: float
    time_s: float
    estimate: bool
    description: str


@dataclass(frozen=True)
class ForcePlate:
    """Ground reaction force on the right foot over Winter's trial (Table A.5).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        Frame times as printed [s], strictly increasing.
    frame : ndarray of int, shape (n,)
        Frame numbers (1-based).
    horizontal_N : ndarray, shape (n,)
        Ground's force on the foot, + forward (propulsive) [N].
    vertical_N : ndarray, shape (n,)
        Ground's force on the foot, + up [N].
    cop_x_m : ndarray, shape (n,)
        Centre of pressure, lab x [m]; NaN where the foot is unloaded (vertical force 0).
    body_weight_N : float
        56.7 kg × 9.81 m/s² = 556.2 N.
    events : tuple of GaitEvent
        In the order of the events file.
    source : str
        The file read.
    """

    time_s: FloatArray
    frame: npt.NDArray[np.int_]
    horizontal_N: FloatArray
    vertical_N: FloatArray
    cop_x_m: FloatArray
    body_weight_N: float
    events: tuple[GaitEvent, ...]
    source: str

    @property
    def horizontal_bw(self) -> FloatArray:
        """Horizontal force in body weights, shape (n,)."""
        return np.asarray(self.horizontal_N / self.body_weight_N)

    @property
    def vertical_bw(self) -> FloatArray:
        """Vertical force in body weights, shape (n,)."""
        return np.asarray(self.vertical_N / self.body_weight_N)

    @property
    def loaded(self) -> npt.NDArray[np.bool_]:
        """Frames where the right foot carries load (vertical force > 0), shape (n,)."""
        return np.asarray(self.vertical_N > 0.0)

    def event_times(self, name: str) -> FloatArray:
        """Times [s] of every event called ``name`` (e.g. ``"HCR"``), increasing."""
        return np.array(sorted(e.time_s for e in self.events if e.name == name))

    def stance_window(self, index: int = 0) -> tuple[float, float]:
        """(heel contact, toe off) [s] of the index-th complete right stance: (0.386, 0.987) for 0."""
        hcr, tor = self.event_times("HCR"), self.event_times("TOR")
        windows = [(float(h), float(tor[tor > h][0])) for h in hcr if np.any(tor > h)]
        if not 0 <= index < len(windows):
            raise IndexError(f"stance {index} of {len(windows)} complete right stance(s)")
        return windows[index]

    def both_feet_bw(self, t_from_heel_strike_s: npt.ArrayLike) -> FloatArray:
        """Ground force on both feet [BW], (horizontal, vertical), by half-cycle symmetry.

        Winter's plate is under the right foot only. With the gait taken as symmetric (as the
        left-foot events of the events file are), the left foot's force at t is the right foot's
        half a stride later: total(t) = right(t) + right(t + T/2), T the first HCR → HCR stride,
        the right force periodic over it and linearly interpolated between frames.

        Parameters
        ----------
        t_from_heel_strike_s : array_like, shape (m,)
            Times from the first right heel contact [s]; any values (periodic in T).

        Returns
        -------
        ndarray, shape (2, m)
        """
        hcr = self.event_times("HCR")
        if hcr.size < 2:
            raise ParameterError("plate", self.source, "two right heel contacts (one stride)")
        period = float(hcr[1] - hcr[0])
        rel = self.time_s - hcr[0]
        stride = (rel >= -1e-9) & (rel < period - 1e-9)
        knots = np.r_[rel[stride], period]
        t = np.asarray(t_from_heel_strike_s, dtype=float)
        out = np.zeros((2, *t.shape))
        for k, force in enumerate((self.horizontal_bw, self.vertical_bw)):
            values = np.r_[force[stride], force[stride][0]]
            for shift in (0.0, 0.5 * period):
                out[k] += np.interp(np.mod(t + shift, period), knots, values)
        return out

    def stance_mask(self, index: int = 0) -> npt.NDArray[np.bool_]:
        """Frames within :meth:`stance_window` (both ends included), shape (n,)."""
        t0, t1 = self.stance_window(index)
        return np.asarray((self.time_s >= t0 - 1e-9) & (self.time_s <= t1 + 1e-9))


def winter_data_dir(data_dir: str | os.PathLike[str] | None = None) -> Path:
    """The folder of Winter's tables: ``data_dir``, else :func:`~.gait.default_winter_dir`."""
    return Path(data_dir) if data_dir is not None else default_winter_dir()


def _read(path: Path) -> tuple[list[str], list[list[str]]]:
    hint = f"pass data_dir= or set {WINTER_DIR_ENV} to the folder of Winter's tables"
    header, rows, _ = read_csv(path, hint)
    return header, rows


def _index(path: Path, header: list[str], name: str) -> int:
    if name not in header:
        raise DataFileError(str(path), f"missing column (the header has: {', '.join(header)})", column=name)
    return header.index(name)


def _cell(path: Path, rows: list[list[str]], r: int, i: int, column: str, optional: bool = False) -> float:
    """The number in 0-based data row ``r``, column ``i`` (:func:`~sagittal.tables.parse_number`);
    an empty or NaN cell is NaN where ``optional``."""
    row = rows[r]
    text = row[i].strip() if i < len(row) else ""
    if optional and (not text or text.lower() in ("nan", "na", "n/a")):
        return math.nan
    return parse_number(path, text, column, r + 1)


def _load_events(path: Path) -> tuple[GaitEvent, ...]:
    header, rows = _read(path)
    i_name, i_frame, i_time = (_index(path, header, c) for c in ("event", "frame", "time_s"))
    i_desc = header.index("description") if "description" in header else None
    events = []
    for r, row in enumerate(rows):
        name = row[i_name].strip() if i_name < len(row) else ""
        if not name:
            raise DataFileError(str(path), "missing event name", column="event", row=r + 1)
        frame = _cell(path, rows, r, i_frame, "frame")
        time_s = _cell(path, rows, r, i_time, "time_s")
        desc = row[i_desc].strip() if i_desc is not None and i_desc < len(row) else ""
        events.append(GaitEvent(name, frame, time_s, name.endswith("_est") or "ESTIMATE" in desc, desc))
    return tuple(events)


def load_winter_force_plate(data_dir: str | os.PathLike[str] | None = None) -> ForcePlate:
    """Winter's (2009) Table A.5 ground reaction force and centre of pressure, right foot.

    Parameters
    ----------
    data_dir : path, optional
        Folder holding ``winter2009_A5_grf_cop.csv`` and ``winter2009_events.csv``; by default
        ``$SAGITTAL_WINTER_DIR``, else the packaged copy (:func:`winter_data_dir`).

    Returns
    -------
    ForcePlate
        106 frames; forces [N] (+ forward, + up), COP [m] (NaN when unloaded), BW = 556.2 N.

    Raises
    ------
    DataFileError
        A file is missing or unreadable, a column is missing, a force or time cell is empty, NaN or
        not a number (naming column and 1-based data row), time is not strictly increasing, the
        COP is missing while the foot is loaded, or a right heel contact / toe off of the events
        file does not match the loading of the plate.
    """
    folder = winter_data_dir(data_dir)
    path = folder / _GRF_FILE
    cols, cop = _read_plate_columns(path)
    time_s = cols["time_s"]
    _check_increasing_time(path, time_s)
    vertical = cols["grf_vertical_N"]
    body_weight = WINTER_BODY_MASS_KG * GRAVITY_M_S2
    _check_vertical_force(path, vertical, body_weight)
    loaded = vertical > 0.0
    missing = np.flatnonzero(loaded & np.isnan(cop))
    if missing.size:
        r = int(missing[0])
        raise DataFileError(str(path), f"centre of pressure missing while the foot is loaded "
                            f"(vertical force {vertical[r]:g} N)", column=_COP_COLUMN, row=r + 1)
    cop = np.where(loaded, cop, np.nan)

    events_path = folder / _EVENTS_FILE
    events = _load_events(events_path)
    frames = cols["frame"]
    _check_events_match_loading(events_path, events, path, frames, loaded)

    for a in (time_s, cols["grf_horizontal_N"], vertical, cop):
        a.setflags(write=False)
    frame_int = frames.astype(int)
    frame_int.setflags(write=False)
    return ForcePlate(time_s=time_s, frame=frame_int, horizontal_N=cols["grf_horizontal_N"],
                      vertical_N=vertical, cop_x_m=cop, body_weight_N=body_weight,
                      events=events, source=str(path))


def _read_plate_columns(path: Path) -> tuple[dict[str, FloatArray], FloatArray]:
    """Table A.5's force and time columns (every cell a number) and its COP column (NaN where
    empty); at least 2 rows."""
    header, rows = _read(path)
    index = {c: _index(path, header, c) for c in (*_GRF_COLUMNS, _COP_COLUMN)}
    if len(rows) < 2:
        raise DataFileError(str(path), f"has {len(rows)} data row(s); at least 2 are needed")
    cols = {c: np.array([_cell(path, rows, r, index[c], c) for r in range(len(rows))]) for c in _GRF_COLUMNS}
    cop = np.array([_cell(path, rows, r, index[_COP_COLUMN], _COP_COLUMN, optional=True)
                    for r in range(len(rows))])
    return cols, cop


def _check_increasing_time(path: Path, time_s: FloatArray) -> None:
    bad = np.flatnonzero(np.diff(time_s) <= 0.0)
    if bad.size:
        r = int(bad[0]) + 1
        raise DataFileError(str(path), f"time is not increasing ({time_s[r]:g} after {time_s[r - 1]:g})",
                            column="time_s", row=r + 1)


def _check_vertical_force(path: Path, vertical: FloatArray, body_weight: float) -> None:
    """Refuse a vertical force a walking subject of Winter's mass does not put on a plate."""
    for r, fy in enumerate(vertical):
        if not -PLATE_NOISE_BW * body_weight <= fy <= MAX_VERTICAL_BW * body_weight:
            low, high = -PLATE_NOISE_BW * body_weight, MAX_VERTICAL_BW * body_weight
            raise DataFileError(str(path), f"vertical force {fy:.6g} N is not one a walking subject of "
                                f"{WINTER_BODY_MASS_KG:g} kg puts on a plate: expected {low:.4g} … "
                                f"{high:.4g} N (−{PLATE_NOISE_BW:g} … {MAX_VERTICAL_BW:g} body weights)",
                                column="grf_vertical_N", row=r + 1)


def _check_events_match_loading(events_path: Path, events: tuple[GaitEvent, ...], path: Path,
                                frames: FloatArray, loaded: npt.NDArray[np.bool_]) -> None:
    """Each right heel contact and toe off of the events file on a frame of the plate, matching
    its loading: the plate caught one step, so a heel contact must not fall inside a loaded
    stretch and a toe off must be unloaded (the second heel contact, frame 97, is off the plate)."""
    for r, e in enumerate(events):
        if e.name not in ("HCR", "TOR"):
            continue
        hit = np.flatnonzero(frames == e.frame)
        if hit.size == 0:
            raise DataFileError(str(events_path), f"{e.name} at frame {e.frame:g}, which {path.name} does "
                                "not hold", column="frame", row=r + 1)
        j = int(hit[0])
        ok = (j == 0 or not loaded[j - 1]) if e.name == "HCR" else not loaded[j]
        if not ok:
            raise DataFileError(str(events_path), f"{e.name} at frame {e.frame:g} does not match the loading "
                                f"of the right foot in {path.name}", column="frame", row=r + 1)
