"""Human joint-angle data for the desired robot motion (paper §2.2.1, Fig. 9): loaders and gait events.

The paper drives its robot with "angular trajectories for the hip, knee and ankle joints recorded
[from] a typical human walking" (§2.2.1, Figs. 9–11). This module reads such trajectories into
:class:`JointAngles` (SI: seconds and **radians**, whatever the file's units) and finds the gait
events that cut a recording into strides.

Clinical angle conventions (Winter 2009, Appendix A; OpenSim's hip_flexion and ankle_angle)
--------------------------------------------------------------------------------------------
* ``hip_flexion``: thigh relative to the trunk, **+ = flexion** (thigh forward).
* ``knee_flexion``: shank relative to the thigh, **+ = flexion**, − = hyperextension.
* ``ankle_dorsiflexion``: foot relative to the shank, **+ = dorsiflexion** (toes up), − =
  plantarflexion.

:mod:`sagittal.reference.joint_mapping` turns these into the full model's joint coordinates.

Sources
-------
* **Winter (2009)**, *Biomechanics and Motor Control of Human Movement*, 4th ed., Appendix A,
  Table A.4: one stride of one subject, **right side only** (shipped with the package in
  ``sagittal/data/winter2009``; see its ``PROVENANCE.md``), read by :func:`load_winter_angles`.
  The folder is, in this order, the ``data_dir`` argument, the environment variable
  ``SAGITTAL_WINTER_DIR``, or the packaged copy (:data:`PACKAGED_WINTER_DIR`).
* **A plain CSV file**, read by :func:`load_joint_angle_csv`, laid out as follows::

      # side: left                  <- optional; "right" when absent. Other "#" lines are ignored.
      time_s,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg
      0.000,12.8,-0.6,-0.4
      0.0143,12.2,1.1,-2.5
      ...

  - The header must hold ``time_s`` and the three angles, each named ``<angle>_deg`` (degrees) or
    ``<angle>_rad`` (radians); the suffix sets the unit of that column. Columns may come in any
    order; other columns are ignored. Comma-separated, one header line, then one row per sample.
  - Every cell of the used columns must be a finite number; time must strictly increase; at least
    two rows.
* **An OpenSim motion file** (``.mot`` / ``.sto``), read by :func:`load_opensim_motion`: a header
  block ending with the line ``endheader`` (holding ``inDegrees=yes|no``), then a tab-separated
  row of column labels and the data. It uses ``time``, ``hip_flexion_<s>``, ``knee_angle_<s>``
  and ``ankle_angle_<s>`` (``s`` = ``r`` or ``l``), or OpenSim 4 labels ending in
  ``/<name>/value``. **OpenSim's knee sign depends on the model**: in gait2392/gait2354 (Delp et
  al. 1990) ``knee_angle_r`` is **negative in flexion** (range −120°…10°), in Rajagopal et al.
  (2016) it is positive in flexion (up to about 120°); pass ``knee_flexion_sign`` accordingly.

Every problem with a file raises :class:`~sagittal.errors.DataFileError` naming the file, the
column and the 1-based data row (the first row after the header is row 1): a missing column, a
missing/NaN value, time not increasing, fewer than two rows, and **values in the wrong unit** —
a radian column (``_rad``, or an OpenSim file with ``inDegrees=no``) holding a value beyond ±2π,
or a degree column whose values all lie within ±0.5 (a gait's joint angles span tens of degrees,
so these look like radians). The unit checks can be switched off with ``check_units=False`` for
data that really are that small or large.

Gait events
-----------
:func:`detect_gait_events` finds heel strikes and toe offs in a vertical ground reaction force;
:func:`normalise_stride` resamples one stride on % gait cycle; :func:`left_from_right` makes the
unmeasured left side from the right by the half-cycle shift of a symmetric gait.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray
from sagittal.errors import DataFileError, ParameterError
from sagittal.tables import numeric_columns, parse_number, read_csv

__all__ = [
    "JOINT_NAMES",
    "PACKAGED_WINTER_DIR",
    "WINTER_DIR_ENV",
    "WINTER_FRAME_INTERVAL_S",
    "GaitEvents",
    "JointAngles",
    "NormalisedStride",
    "WinterAngles",
    "default_winter_dir",
    "detect_gait_events",
    "left_from_right",
    "load_joint_angle_csv",
    "load_opensim_motion",
    "load_winter_angles",
    "normalise_stride",
    "winter_folder",
]

#: The three clinical angles, in the row order every (3, n) array of this package uses.
JOINT_NAMES = ("hip_flexion", "knee_flexion", "ankle_dorsiflexion")

#: Environment variable naming the folder of Winter's tables (overrides the default location).
WINTER_DIR_ENV = "SAGITTAL_WINTER_DIR"
#: Winter's (2009) tables as shipped with the package (``sagittal/data/winter2009``: the CSV
#: files, their ``PROVENANCE.md`` and a ``README.md`` with the citation).
PACKAGED_WINTER_DIR = Path(__file__).resolve().parents[1] / "data" / "winter2009"

#: Frame interval of Winter's Appendix A [s]. The tables print times rounded to 1 ms; the only
#: interval that reproduces all 106 printed times is exactly 0.0143 s (69.93 Hz), which
#: PROVENANCE.md §3 quotes as 69.95 Hz / 0.0142952 s (= 1.501 s / 105, from the rounded last
#: time). With 0.0142952 s frame 97 would print as 1.372 s, not 1.373 s.
WINTER_FRAME_INTERVAL_S = 0.0143

_WINTER_FILES = {"angles": "winter2009_A4_joint_angles.csv", "events": "winter2009_events.csv"}
#: Column stems in Table A.4 for each clinical angle (``<stem>_omega_rad_s`` etc.).
_WINTER_STEMS = {"hip_flexion": "hip", "knee_flexion": "knee", "ankle_dorsiflexion": "ankle"}
_SIDES = ("right", "left")
_TWO_PI = 2.0 * math.pi
#: A degree column whose values all lie within this bound looks like radians.
_DEGREE_FLOOR = 0.5


def _side(side: object, field: str = "side") -> str:
    if side not in _SIDES:
        raise ParameterError(field, side, "'right' or 'left'")
    return str(side)


def _frozen(values: npt.ArrayLike, field: str, shape: tuple[int, ...] | None = None) -> FloatArray:
    array = np.array(values, dtype=float)
    if shape is not None and array.shape != shape:
        raise ParameterError(field, f"<array of shape {array.shape}>", f"an array of shape {shape}")
    if not np.all(np.isfinite(array)):
        raise ParameterError(field, "<array with NaN or inf>", "finite values")
    array.setflags(write=False)
    return array


def _increasing(time_s: FloatArray, field: str) -> None:
    if time_s.size >= 2 and not np.all(np.diff(time_s) > 0):
        i = int(np.flatnonzero(np.diff(time_s) <= 0)[0])
        raise ParameterError(field, f"<{time_s[i + 1]} after {time_s[i]} at index {i + 1}>",
                             "strictly increasing times [s]")


@dataclass(frozen=True)
class JointAngles:
    """Clinical sagittal joint angles of one leg over time (radians inside, whatever the source).

    Parameters
    ----------
    time_s : (n,) array
        Sample times [s], strictly increasing.
    hip_flexion, knee_flexion, ankle_dorsiflexion : (n,) arrays
        Joint angles [rad]: hip + = flexion, knee + = flexion, ankle + = dorsiflexion.
    side : {"right", "left"}
        The leg these angles belong to.
    source : str
        Where the numbers come from (a file, a table, a derivation).

    The arrays are stored as read-only copies.
    """

    time_s: FloatArray
    hip_flexion: FloatArray
    knee_flexion: FloatArray
    ankle_dorsiflexion: FloatArray
    side: str = "right"
    source: str = ""

    def __post_init__(self) -> None:
        time_s = np.asarray(self.time_s, dtype=float)
        if time_s.ndim != 1 or time_s.size < 1:
            raise ParameterError("time_s", f"<array of shape {time_s.shape}>", "a 1-D array of times [s]")
        n = time_s.size
        object.__setattr__(self, "time_s", _frozen(time_s, "time_s"))
        _increasing(self.time_s, "time_s")
        for name in JOINT_NAMES:
            object.__setattr__(self, name, _frozen(getattr(self, name), name, (n,)))
        _side(self.side)
        if not isinstance(self.source, str):
            raise ParameterError("source", self.source, "a string")

    @property
    def n_samples(self) -> int:
        """Number of samples n."""
        return int(self.time_s.size)

    def as_array(self) -> FloatArray:
        """The angles stacked as (3, n) [rad], rows in :data:`JOINT_NAMES` order."""
        return np.vstack([self.hip_flexion, self.knee_flexion, self.ankle_dorsiflexion])


@dataclass(frozen=True)
class GaitEvents:
    """Heel strikes and toe offs of one foot.

    Parameters
    ----------
    heel_strike_s, toe_off_s : (k,), (m,) arrays
        Event times [s], increasing.
    side : {"right", "left"}
    source : str
        Where they come from (a table, a force threshold).
    """

    heel_strike_s: FloatArray
    toe_off_s: FloatArray
    side: str = "right"
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("heel_strike_s", "toe_off_s"):
            value = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
            if value.ndim != 1:
                raise ParameterError(name, f"<array of shape {value.shape}>", "a 1-D array of times [s]")
            object.__setattr__(self, name, _frozen(value, name))
            _increasing(getattr(self, name), name)
        _side(self.side)


@dataclass(frozen=True)
class WinterAngles:
    """Winter (2009) Table A.4: right-side joint angles of all 106 frames, their tabulated
    derivatives and the gait events.

    Parameters
    ----------
    angles : JointAngles
        Right side, n = 106 frames, time ``(frame − 1) × WINTER_FRAME_INTERVAL_S`` [s] (the exact
        frame times; the table prints them rounded to 1 ms).
    omega_rad_s : (3, n) array
        Winter's joint angular velocities [rad/s], rows in :data:`JOINT_NAMES` order, same signs.
    alpha_rad_s2 : (3, n) array
        Winter's joint angular accelerations [rad/s²], same layout.
    frames : (n,) int array
        Winter's frame numbers, 1…106.
    events : GaitEvents
        Right heel contacts (HCR, frames 28 and 97) and toe offs (TOR, frames 1 and 70) from the
        STATE column (``winter2009_events.csv``); the file's left-side estimates are not events
        and are left out.
    heel_strike_frames, toe_off_frames : tuple of int
        The same events as frame numbers. One stride runs from HCR frame 28 to HCR frame 97.
    """

    angles: JointAngles
    omega_rad_s: FloatArray
    alpha_rad_s2: FloatArray
    frames: npt.NDArray[np.int_]
    events: GaitEvents
    heel_strike_frames: tuple[int, ...]
    toe_off_frames: tuple[int, ...]


# --- locating Winter's tables --------------------------------------------------------------------
def default_winter_dir() -> Path:
    """The folder of Winter's tables when no ``data_dir`` is given.

    ``$SAGITTAL_WINTER_DIR`` if set, else the copy shipped inside the package
    (:data:`PACKAGED_WINTER_DIR`, with its ``PROVENANCE.md`` and citation).
    """
    env = os.environ.get(WINTER_DIR_ENV)
    if env:
        return Path(env)
    return PACKAGED_WINTER_DIR


def winter_folder(data_dir: str | os.PathLike[str] | None, needed_file: str) -> Path:
    """The folder of Winter's tables (``data_dir`` or :func:`default_winter_dir`), checked to exist.

    Raises
    ------
    DataFileError
        Naming the folder, where it came from and the file that was wanted from it.
    """
    folder = Path(data_dir) if data_dir is not None else default_winter_dir()
    if not folder.is_dir():
        how = ("the data_dir argument" if data_dir is not None else
               f"${WINTER_DIR_ENV}" if os.environ.get(WINTER_DIR_ENV) else "the default location")
        raise DataFileError(str(folder), f"folder of Winter (2009) tables not found (from {how}); pass "
                            f"data_dir= or set {WINTER_DIR_ENV} to the folder holding {needed_file}")
    return folder


# --- reading tables ------------------------------------------------------------------------------
def _check_time(path: Path, time_s: FloatArray, column: str) -> None:
    if time_s.size < 2:
        raise DataFileError(str(path), f"has {time_s.size} data row(s); at least 2 are needed")
    bad = np.flatnonzero(np.diff(time_s) <= 0)
    if bad.size:
        i = int(bad[0]) + 1  # 0-based index of the offending sample = 1-based row - 1
        raise DataFileError(str(path), f"time is not increasing ({time_s[i]:g} after {time_s[i - 1]:g})",
                            column=column, row=i + 1)


def _check_angle_range(path: Path, values: FloatArray, column: str, in_degrees: bool) -> None:
    """No joint angle beyond a full turn (±360°, ±2π): such a value is a corrupt file, whatever
    the unit check says."""
    limit = 360.0 if in_degrees else _TWO_PI
    bad = np.flatnonzero(np.abs(values) > limit)
    if bad.size:
        r = int(bad[0])
        unit = "deg" if in_degrees else "rad"
        raise DataFileError(str(path), f"{values[r]:.6g} is not a joint angle: expected one within "
                            f"±{limit:g} {unit}", column=column, row=r + 1)


def _check_units(path: Path, values: FloatArray, column: str, in_degrees: bool) -> None:
    """Radian columns must stay within ±2π; degree columns must not all lie within ±0.5."""
    magnitude = np.abs(values)
    if not in_degrees:
        bad = np.flatnonzero(magnitude > _TWO_PI)
        if bad.size:
            r = int(bad[0])
            raise DataFileError(str(path), f"{values[r]:g} exceeds 2π in magnitude, but the header says "
                                "radians: these look like degrees (fix the header, or pass "
                                "check_units=False if the values are right)", column=column, row=r + 1)
    elif magnitude.max() <= _DEGREE_FLOOR:
        r = int(np.argmax(magnitude))
        raise DataFileError(str(path), f"every value lies within ±{_DEGREE_FLOOR:g} (the largest, "
                            f"{values[r]:g}, is at row {r + 1}), but the header says degrees: over a "
                            "gait these look like radians (fix the header, or pass check_units=False "
                            "if the values are right)", column=column)


# --- Winter (2009) -------------------------------------------------------------------------------
def load_winter_angles(data_dir: str | os.PathLike[str] | None = None) -> WinterAngles:
    """Winter's (2009) Table A.4 right-side joint angles, ω and α, and the gait events.

    Paper §2.2.1 / Fig. 9 ("Desired Robot Motion"): the human hip, knee and ankle trajectories.

    Parameters
    ----------
    data_dir : path, optional
        Folder holding ``winter2009_A4_joint_angles.csv`` and ``winter2009_events.csv``. Default
        :func:`default_winter_dir` (``$SAGITTAL_WINTER_DIR``, else the
        packaged copy).

    Returns
    -------
    WinterAngles
        All 106 frames (t = 0 … 1.5015 s); angles in radians, ω [rad/s], α [rad/s²] as
        tabulated. Right side only: the data hold no left leg.

    Raises
    ------
    DataFileError
        The folder or a file is missing, a column is missing, a value is not a number, the frames
        are not 1, 2, …, or a printed time differs from ``(frame − 1) × 0.0143 s`` by more than
        its 0.5 ms rounding.
    """
    folder = winter_folder(data_dir, _WINTER_FILES["angles"])
    path = folder / _WINTER_FILES["angles"]
    cols, frames, time_s = _read_winter_angle_table(path)
    hip, knee, ankle = (np.radians(cols[f"{j}_deg"]) for j in JOINT_NAMES)
    angles = JointAngles(time_s, hip, knee, ankle, side="right",
                         source=f"Winter (2009) Table A.4, right side ({path})")
    omega = np.vstack([cols[f"{_WINTER_STEMS[j]}_omega_rad_s"] for j in JOINT_NAMES])
    alpha = np.vstack([cols[f"{_WINTER_STEMS[j]}_alpha_rad_s2"] for j in JOINT_NAMES])
    for array in (omega, alpha, frames):
        array.setflags(write=False)

    events_path = folder / _WINTER_FILES["events"]
    found = _read_right_events(events_path, int(frames[-1]))
    hcr, tor = tuple(sorted(found["HCR"])), tuple(sorted(found["TOR"]))
    events = GaitEvents((np.array(hcr) - 1) * WINTER_FRAME_INTERVAL_S,
                        (np.array(tor) - 1) * WINTER_FRAME_INTERVAL_S, side="right",
                        source=f"Winter (2009) STATE column ({events_path})")
    return WinterAngles(angles, omega, alpha, frames, events, hcr, tor)


def _read_winter_angle_table(path: Path) -> tuple[dict[str, FloatArray], npt.NDArray[np.int_], FloatArray]:
    """Table A.4's columns, its frames (1, 2, … checked) and their times (the printed times checked
    against them to their 0.5 ms rounding)."""
    header, rows, _ = read_csv(path)
    names = ["frame", "time_s"]
    for joint, stem in _WINTER_STEMS.items():
        names += [f"{joint}_deg", f"{stem}_omega_rad_s", f"{stem}_alpha_rad_s2"]
    cols = numeric_columns(path, header, rows, names)
    if len(rows) < 2:
        raise DataFileError(str(path), f"has {len(rows)} data row(s); at least 2 are needed")
    bad = np.flatnonzero(cols["frame"] != np.arange(1, len(rows) + 1))
    if bad.size:
        raise DataFileError(str(path), f"frame {cols['frame'][bad[0]]:g} out of order: the frames must "
                            "run 1, 2, 3, … (one row per frame)", column="frame", row=int(bad[0]) + 1)
    frames = cols["frame"].astype(int)
    time_s = (frames - 1) * WINTER_FRAME_INTERVAL_S
    off = np.flatnonzero(np.abs(cols["time_s"] - time_s) > 0.0005 + 1e-9)
    if off.size:
        r = int(off[0])
        raise DataFileError(str(path), f"time {cols['time_s'][r]:g} s is not frame {frames[r]} × "
                            f"{WINTER_FRAME_INTERVAL_S} s rounded to 1 ms", column="time_s", row=r + 1)
    return cols, frames, time_s


def _read_right_events(events_path: Path, last_frame: int) -> dict[str, list[int]]:
    """The frames of the right heel contacts (HCR) and toe offs (TOR) in the events file, each
    one of the table's frames 1 … last_frame; at least one of each."""
    header, rows, _ = read_csv(events_path)
    for name in ("event", "frame"):
        if name not in header:
            raise DataFileError(str(events_path), f"missing column (the header has: {', '.join(header)})",
                                column=name)
    found: dict[str, list[int]] = {"HCR": [], "TOR": []}
    for r, row in enumerate(rows, start=1):
        if len(row) != len(header):
            raise DataFileError(str(events_path), f"has {len(row)} fields; the header has {len(header)}",
                                row=r)
        kind = row[header.index("event")].strip()
        if kind in found:  # TOL_est / HCL_est are estimates, not events
            frame = parse_number(events_path, row[header.index("frame")], "frame", r)
            if frame != int(frame) or not 1 <= frame <= last_frame:
                raise DataFileError(str(events_path), f"frame {frame:g} is not one of the table's frames "
                                    f"1…{last_frame}", column="frame", row=r)
            found[kind].append(int(frame))
    for kind, label in (("HCR", "right heel contact"), ("TOR", "right toe off")):
        if not found[kind]:
            raise DataFileError(str(events_path), f"no {kind} ({label}) event", column="event")
    return found


# --- generic files -------------------------------------------------------------------------------
def load_joint_angle_csv(path: str | os.PathLike[str], *, check_units: bool = True) -> JointAngles:
    """Joint angles from a CSV file in the layout of this module's docstring.

    Parameters
    ----------
    path : path
        The file: header ``time_s,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg`` (each
        angle may be ``_rad`` instead), an optional ``# side: left`` line.
    check_units : bool
        Reject radian columns beyond ±2π and degree columns entirely within ±0.5 (default).

    Returns
    -------
    JointAngles
        Angles converted to radians; ``source`` is the path.

    Raises
    ------
    DataFileError
        Naming file, column and row: see the module docstring.
    """
    file = Path(path)
    header, rows, comments = read_csv(file)
    side = "right"
    for comment in comments:
        match = re.fullmatch(r"side\s*[:=]\s*(\S+)", comment, flags=re.IGNORECASE)
        if match:
            side = match.group(1).lower()
            if side not in _SIDES:
                raise DataFileError(str(file), f"'# side: {match.group(1)}': the side must be 'right' or "
                                    "'left'")
    columns = {"time_s": "time_s"}
    degrees: dict[str, bool] = {}
    for joint in JOINT_NAMES:
        present = [f"{joint}_{unit}" for unit in ("deg", "rad") if f"{joint}_{unit}" in header]
        if len(present) == 2:
            raise DataFileError(str(file), f"both {joint}_deg and {joint}_rad are given; keep one",
                                column=f"{joint}_rad")
        if not present:
            raise DataFileError(str(file), f"missing column (the header has: {', '.join(header)}; "
                                f"expected {joint}_deg or {joint}_rad)", column=f"{joint}_deg")
        columns[joint] = present[0]
        degrees[joint] = present[0].endswith("_deg")
    cols = numeric_columns(file, header, rows, list(columns.values()))
    time_s = cols["time_s"]
    _check_time(file, time_s, "time_s")
    values = {}
    for joint in JOINT_NAMES:
        raw = cols[columns[joint]]
        if check_units:
            _check_units(file, raw, columns[joint], degrees[joint])
        values[joint] = np.radians(raw) if degrees[joint] else raw
    return JointAngles(time_s, values["hip_flexion"], values["knee_flexion"], values["ankle_dorsiflexion"],
                       side=side, source=str(file))


def _opensim_column(header: Sequence[str], name: str) -> int | None:
    for i, label in enumerate(header):
        if label == name or label.endswith(f"/{name}/value") or label.endswith(f"/{name}"):
            return i
    return None


def _opensim_header(file: Path, lines: list[str]) -> tuple[int, bool | None]:
    """The index of an OpenSim file's ``endheader`` line, and its header's ``inDegrees`` (None
    without one)."""
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise DataFileError(str(file), "no 'endheader' line: not an OpenSim .mot/.sto file")
    declared: bool | None = None
    for line in lines[:end]:
        match = re.fullmatch(r"\s*indegrees\s*=\s*(\S+)\s*", line, flags=re.IGNORECASE)
        if match:
            word = match.group(1).lower()
            if word not in ("yes", "no"):
                raise DataFileError(str(file), f"inDegrees={match.group(1)}: expected yes or no")
            declared = word == "yes"
    return end, declared


def _opensim_columns(file: Path, lines: list[str], labels: list[str], index: dict[str, int]
                     ) -> dict[str, FloatArray]:
    """The columns ``index`` names (key → column) of an OpenSim file's data ``lines``, each (n,)."""
    rows = [line.split() for line in lines]
    data: dict[str, FloatArray] = {key: np.empty(len(rows)) for key in index}
    for r, row in enumerate(rows, start=1):
        if len(row) != len(labels):
            raise DataFileError(str(file), f"has {len(row)} fields; there are {len(labels)} column labels",
                                row=r)
        for key, i in index.items():
            data[key][r - 1] = parse_number(file, row[i], labels[i], r)
    return data


def load_opensim_motion(path: str | os.PathLike[str], side: str = "right", *, knee_flexion_sign: int = -1,
                        in_degrees: bool | None = None, check_units: bool = True) -> JointAngles:
    """Joint angles of one leg from an OpenSim motion (``.mot``) or storage (``.sto``) file.

    Parameters
    ----------
    path : path
        Header block ending with ``endheader`` (with ``inDegrees=yes|no``), then a row of
        tab-separated column labels, then whitespace-separated numbers. Columns used: ``time``,
        ``hip_flexion_<s>``, ``knee_angle_<s>``, ``ankle_angle_<s>`` with ``<s>`` = ``r`` or
        ``l`` (OpenSim 4 labels such as ``/jointset/hip_r/hip_flexion_r/value`` also match).
    side : {"right", "left"}
        Which leg's columns to read.
    knee_flexion_sign : {-1, +1}
        The sign of the file's knee angle in flexion: knee flexion = ``knee_flexion_sign ×
        knee_angle``. **−1 (default): gait2392/gait2354 and the other Delp (1990)-knee models**,
        whose ``knee_angle_r`` is negative in flexion (range −120°…10°); +1 for Rajagopal et al.
        (2016) and models derived from it, positive in flexion (up to about 120°). ``hip_flexion``
        (+ = flexion) and ``ankle_angle`` (+ = dorsiflexion) have the clinical signs in all of them.
        Check the ``<range>`` of ``knee_angle_r`` in the ``.osim`` model when unsure.
    in_degrees : bool, optional
        The unit of the angles; by default read from the header's ``inDegrees``. Give it for old
        SIMM-style headers without that line.
    check_units : bool
        Reject radians beyond ±2π and degrees entirely within ±0.5 (default).

    Returns
    -------
    JointAngles
        In radians. OpenSim's ankle_angle is 0 with the foot in the model's neutral position
        (sole roughly flat with the shank vertical), which is also the full model's ankle 0.

    Raises
    ------
    DataFileError
        No ``endheader``, no ``inDegrees`` (and ``in_degrees`` not given), a missing column, a
        short row, a non-number or NaN, time not increasing, fewer than two rows, wrong units.
    """
    file = Path(path)
    s = {"right": "r", "left": "l"}[_side(side)]
    if knee_flexion_sign not in (-1, 1):
        raise ParameterError("knee_flexion_sign", knee_flexion_sign,
                             "-1 (knee_angle negative in flexion, gait2392) or +1 (Rajagopal 2016)")
    lines = _read_lines(file)
    end, declared = _opensim_header(file, lines)
    degrees = in_degrees if in_degrees is not None else declared
    if degrees is None:
        raise DataFileError(str(file), "the header has no inDegrees=yes|no line, so the unit of the "
                            "angles is unknown; pass in_degrees=True or False")
    body = _opensim_body(file, lines, end)
    labels = [label.strip() for label in (body[0].split("\t") if "\t" in body[0] else body[0].split())]
    index = _opensim_index(file, labels, s)
    data = _opensim_columns(file, body[1:], labels, index)
    _check_time(file, data["time"], labels[index["time"]])
    values = _opensim_angles(file, data, [labels[index[joint]] for joint in JOINT_NAMES], degrees,
                             check_units, knee_flexion_sign)
    return JointAngles(data["time"], values["hip_flexion"], values["knee_flexion"],
                       values["ankle_dorsiflexion"], side=side,
                       source=f"{file} (OpenSim, knee_flexion_sign={knee_flexion_sign:+d})")


def _opensim_angles(file: Path, data: dict[str, FloatArray], labels: list[str], degrees: bool,
                    check_units: bool, knee_flexion_sign: int) -> dict[str, FloatArray]:
    """Each joint's angles in radians (``labels``: their columns' labels, in JOINT_NAMES order),
    units and range checked, the knee's sign made + in flexion."""
    values = {}
    for joint, label in zip(JOINT_NAMES, labels, strict=True):
        raw = data[joint]
        if check_units:
            _check_units(file, raw, label, degrees)
        _check_angle_range(file, raw, label, degrees)
        values[joint] = np.radians(raw) if degrees else raw
    values["knee_flexion"] = knee_flexion_sign * values["knee_flexion"]
    return values


def _read_lines(file: Path) -> list[str]:
    """The file's lines (UTF-8, a byte-order mark dropped)."""
    if not file.is_file():
        raise DataFileError(str(file), "file not found")
    try:
        return file.read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFileError(str(file), f"cannot be read as UTF-8 text ({exc})") from None


def _opensim_body(file: Path, lines: list[str], end: int) -> list[str]:
    """The lines after ``endheader`` (line ``end``), blank lines at either end dropped: the column
    labels, then the rows."""
    body = lines[end + 1:]
    while body and not body[0].strip():
        body.pop(0)
    while body and not body[-1].strip():
        body.pop()
    if not body:
        raise DataFileError(str(file), "no column labels after 'endheader'")
    return body


def _opensim_index(file: Path, labels: list[str], s: str) -> dict[str, int]:
    """The column of time and of each joint angle of side ``s`` ("r" or "l") among the labels."""
    wanted = {"time": "time", "hip_flexion": f"hip_flexion_{s}", "knee_flexion": f"knee_angle_{s}",
              "ankle_dorsiflexion": f"ankle_angle_{s}"}
    index: dict[str, int] = {}
    for key, name in wanted.items():
        i = _opensim_column(labels, name)
        if i is None:
            raise DataFileError(str(file), f"missing column (the labels are: {', '.join(labels)})",
                                column=name)
        index[key] = i
    return index


# --- events and strides --------------------------------------------------------------------------
def detect_gait_events(time_s: npt.ArrayLike, vertical_grf_N: npt.ArrayLike, threshold_N: float = 20.0,
                       side: str = "right", source: str = "") -> GaitEvents:
    """Heel strikes and toe offs where the vertical ground reaction force crosses a threshold.

    Paper §2.2.1: the configuration change (double ↔ single support) "can be determined based on
    the ground force reaction", and the toe-off instant matters for the nominal torques.

    A heel strike is an upward crossing (a sample at or below the threshold followed by one above
    it), a toe off a downward crossing. The crossing time is **interpolated linearly** between the
    two samples, ``t = t_i + (F* − F_i)/(F_{i+1} − F_i) (t_{i+1} − t_i)``, so it lies strictly
    inside the sample interval; it is therefore earlier than "the first frame with force" that
    Winter's STATE column marks for a heel contact, and earlier than "the first frame without
    force" it marks for a toe off, by less than one frame. A crossing exactly at the start or end
    of the record is not an event.

    Parameters
    ----------
    time_s : (n,) array
        Sample times [s], strictly increasing.
    vertical_grf_N : (n,) array
        Vertical force of the ground on the foot [N], + up.
    threshold_N : float
        Force threshold [N] (default 20 N, a usual force-plate contact threshold above the noise
        floor; Winter's A.5 force is exactly 0 in swing).
    side : {"right", "left"}
        The foot, recorded in the result.
    source : str
        Recorded in the result.

    Returns
    -------
    GaitEvents
    """
    t = np.asarray(time_s, dtype=float)
    f = np.asarray(vertical_grf_N, dtype=float)
    if t.ndim != 1 or f.shape != t.shape or t.size < 2:
        raise ParameterError("time_s, vertical_grf_N", f"<arrays of shapes {t.shape}, {f.shape}>",
                             "two 1-D arrays of the same length >= 2")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
        raise ParameterError("time_s, vertical_grf_N", "<NaN or inf>", "finite values")
    _increasing(t, "time_s")
    if not (isinstance(threshold_N, int | float) and math.isfinite(threshold_N)):
        raise ParameterError("threshold_N", threshold_N, "a finite force [N]")
    _side(side)
    above = f > threshold_N

    def crossings(start: Any) -> FloatArray:
        i = np.flatnonzero(start)
        fraction = (threshold_N - f[i]) / (f[i + 1] - f[i])
        return t[i] + fraction * (t[i + 1] - t[i])

    strikes = crossings(~above[:-1] & above[1:])
    offs = crossings(above[:-1] & ~above[1:])
    label = source or f"vertical GRF crossing {threshold_N:g} N, linear interpolation"
    return GaitEvents(strikes, offs, side=side, source=label)


@dataclass(frozen=True)
class NormalisedStride:
    """One stride's joint angles on % gait cycle, heel strike at 0 %.

    Parameters
    ----------
    cycle_pct : (m,) array
        Uniform grid ``100 k / m``, k = 0 … m − 1, in [0, 100) [% gait cycle].
    hip_flexion, knee_flexion, ankle_dorsiflexion : (m,) arrays
        Angles [rad].
    stride_time_s : float
        Duration of the stride [s].
    side : {"right", "left"}
    source : str
    """

    cycle_pct: FloatArray
    hip_flexion: FloatArray
    knee_flexion: FloatArray
    ankle_dorsiflexion: FloatArray
    stride_time_s: float
    side: str = "right"
    source: str = ""

    def __post_init__(self) -> None:
        pct = _frozen(self.cycle_pct, "cycle_pct")
        if pct.ndim != 1 or pct.size < 2:
            raise ParameterError("cycle_pct", f"<array of shape {pct.shape}>", "a 1-D grid of >= 2 points")
        object.__setattr__(self, "cycle_pct", pct)
        for name in JOINT_NAMES:
            object.__setattr__(self, name, _frozen(getattr(self, name), name, pct.shape))
        if not (math.isfinite(self.stride_time_s) and self.stride_time_s > 0):
            raise ParameterError("stride_time_s", self.stride_time_s, "a duration > 0 [s]")
        _side(self.side)

    def as_array(self) -> FloatArray:
        """The angles stacked as (3, m) [rad], rows in :data:`JOINT_NAMES` order."""
        return np.vstack([self.hip_flexion, self.knee_flexion, self.ankle_dorsiflexion])


def normalise_stride(angles: JointAngles, heel_strike_s: float, next_heel_strike_s: float,
                     n_points: int = 100) -> NormalisedStride:
    """Resample the stride between two heel strikes of the same foot onto % gait cycle.

    Parameters
    ----------
    angles : JointAngles
        A recording that covers [heel_strike_s, next_heel_strike_s].
    heel_strike_s, next_heel_strike_s : float
        The stride's heel strike and the next one of the same foot [s].
    n_points : int
        Grid size m: the angles at 0, 100/m, …, 100 (m − 1)/m % (the next heel strike, 100 %, is
        the next cycle's 0 % and is not repeated).

    Returns
    -------
    NormalisedStride
        Linear interpolation of the samples (at 70 Hz the error is below 0.1° for walking).
    """
    if not isinstance(angles, JointAngles):
        raise ParameterError("angles", angles, "a JointAngles")
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 2:
        raise ParameterError("n_points", n_points, "an integer >= 2")
    t0, t1 = float(heel_strike_s), float(next_heel_strike_s)
    first, last = float(angles.time_s[0]), float(angles.time_s[-1])
    if not (math.isfinite(t0) and math.isfinite(t1) and first <= t0 < t1 <= last):
        raise ParameterError("heel_strike_s, next_heel_strike_s", (heel_strike_s, next_heel_strike_s),
                             f"two times with {first:g} <= heel strike < next heel strike <= {last:g} s "
                             "(inside the recording)")
    fraction = np.arange(n_points) / n_points
    t = t0 + fraction * (t1 - t0)
    hip, knee, ankle = (np.interp(t, angles.time_s, getattr(angles, name)) for name in JOINT_NAMES)
    return NormalisedStride(100.0 * fraction, hip, knee, ankle, stride_time_s=t1 - t0, side=angles.side,
                            source=f"{angles.source}; stride {t0:g}–{t1:g} s")


def left_from_right(stride: NormalisedStride, shift: float = 0.5) -> NormalisedStride:
    """The left leg's stride made from the right leg's, shifted by a fraction of the cycle.

    **The data hold the right side only** (Winter 2009 measured one side; PROVENANCE §3, §7):
    in a symmetric gait the left leg repeats the right leg's motion half a cycle later, with the
    left heel strike at ``shift`` = 50 % of the right cycle. So
    ``left(p) = right((p − 100·shift) mod 100)``, evaluated by periodic linear interpolation (an
    exact rotation of the samples when ``shift × m`` is an integer). This is an assumption, not a
    measurement; real gaits are asymmetric by a few percent and degrees.

    Parameters
    ----------
    stride : NormalisedStride
        The right side.
    shift : float
        Phase of the left heel strike in the right cycle, in [0, 1) (default 0.5).

    Returns
    -------
    NormalisedStride
        The left side on the same grid; its 0 % is still the **right** heel strike.
    """
    if not isinstance(stride, NormalisedStride):
        raise ParameterError("stride", stride, "a NormalisedStride")
    if stride.side != "right":
        raise ParameterError("stride.side", stride.side, "'right' (the left side is made from the right)")
    if isinstance(shift, bool) or not isinstance(shift, int | float) or not 0.0 <= shift < 1.0:
        raise ParameterError("shift", shift, "a fraction of the cycle in [0, 1)")
    pct = stride.cycle_pct
    source_pct = np.mod(pct - 100.0 * shift, 100.0)
    hip, knee, ankle = (np.interp(source_pct, pct, getattr(stride, name), period=100.0)
                        for name in JOINT_NAMES)
    return NormalisedStride(pct, hip, knee, ankle, stride_time_s=stride.stride_time_s, side="left",
                            source=f"{stride.source}; left = right shifted by {shift:g} cycle "
                                   "(symmetry assumed, not measured)")
