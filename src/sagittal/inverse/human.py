"""Human inverse dynamics from Winter's (2009) data: net ankle, knee and hip loads of the right leg.

The net joint forces and moments are computed **bottom-up**, Newton–Euler,
segment by segment, from measured kinematics and the force plate:

1. **foot**: the ground reaction force (Table A.5) acts at the centre of pressure
   ``(cop_x, 0)`` (the floor is y = 0; no free moment is measured, so none is applied) → the
   force and moment of the leg on the foot at the **ankle** (lateral malleolus);
2. **leg** (shank): minus the ankle load (Newton's third law) at the ankle → the load of the
   thigh on the leg at the **knee** (lateral femoral epicondyle);
3. **thigh**: minus the knee load at the knee → the load of the pelvis on the thigh at the
   **hip** (greater trochanter).

For each segment of mass m, centroidal inertia I, centre of mass c with acceleration a and
angular acceleration α, carrying the known distal load (F_d at r_d, couple M_d)::

    F_p = m a − m g − F_d                                   (g = (0, −9.81) m/s²)
    M_p = I α − M_d − (r_p − c) × F_p − (r_d − c) × F_d     (2-D cross product, CCW +)

``F_p, M_p`` is the load **on this (distal) segment** at its proximal joint r_p, lab frame.
In swing (vertical GRF 0) the foot is a free body: F_d = 0.

Data (``sagittal/data/winter2009``, see its ``PROVENANCE.md``)
--------------------------------------------------------------
* ``winter2009_A3_segment_kinematics.csv`` (Table A.3): per segment (foot, leg, thigh, ½HAT) the
  angle [deg, from +x, CCW], ω [rad/s], α [rad/s²] and COM x, y [m], v [m/s], a [m/s²]. The COM
  positions and accelerations and α are used as tabulated (Winter's own filtered derivatives).
* ``winter2009_A2_filtered_markers.csv`` (Table A.2): the filtered joint markers — ankle =
  lateral malleolus, knee = lateral femoral epicondyle, hip = greater trochanter — taken as the
  joint centres, as Winter does.
* ``winter2009_A5_grf_cop.csv`` and ``winter2009_events.csv``, through
  :func:`~sagittal.reference.force_plate.load_winter_force_plate`.
* ``winter_anthropometrics_table4_1.csv`` (Table 4.1): mass fractions; masses = 56.7 kg × fraction
  (foot 0.8222, leg 2.6366, thigh 5.67 kg).
* ``winter2009_subject_segment_parameters.csv``: the centroidal inertias, two sets
  (:data:`INERTIA_SETS`):

  - ``"table_4_1"`` (default): Table 4.1 radius of gyration × the subject's mean marker length,
    foot 0.00273, leg 0.04177, thigh 0.05816 kg m². The values of the ``winter_subject`` preset,
    so the result compares directly with the model's inverse dynamics.
  - ``"implied_by_tables"``: the least-squares inertias that make Winter's own Table A.5 moments
    consistent with A.3 (PROVENANCE §4, §6): foot 0.00279, leg 0.0350, thigh 0.0535 kg m². Use
    these to reproduce Winter's published moments (which are not in the data folder).

  The inertia only enters through I α: the two sets differ by ≤ 0.0068 kg m² (leg), which moves
  the moments by at most 0.6 N m (≈ 0.011 N m/kg, knee and hip in late swing, where the leg's α
  reaches 90 rad/s²) and the stride's peaks by < 0.005 N m/kg.

Conventions (PROVENANCE §4; ``docs/conventions.md``)
-----------------------------------------------------
* Lab frame: x forward, y up, moments CCW positive; SI. Forces and moments are those **acting on
  the distal segment** at the joint: ankle on the foot, knee on the leg, hip on the thigh
  (Winter's Table A.5 convention).
* Clinical (Winter's net internal moments, :data:`CLINICAL_SIGN`): hip extensor = −M(hip, on
  thigh), knee extensor = +M(knee, on leg), ankle plantarflexor = −M(ankle, on foot); per kg of
  body mass in ``clinical_Nm_per_kg``.
* Every (3, n) array has rows in :data:`JOINTS` order: **hip, knee, ankle** (the package's
  :data:`~sagittal.reference.gait.JOINT_NAMES` order).
* Time base: ``time_s = (frame − 1) × 0.0143 s``, as :func:`~sagittal.reference.gait.load_winter_angles`
  (the printed, 1 ms-rounded times are kept in :attr:`WinterKinematics.printed_time_s`);
  ``gait_cycle_pct = (frame − HCR₁)/(HCR₂ − HCR₁) × 100`` (frames 28 → 97 for Winter).

**Frames with an unknown ground load.** The plate caught one step: from the second right heel
contact (frame 97) the foot is on the ground but off the plate, so the force plate reads 0 and the
moments there are not the real ones. :attr:`HumanJointMoments.grf_known` is False on those
frames; :func:`clinical_peaks` ignores them (the stride 28 → 97 is evaluated on frames 28–96).

Every problem with a file raises :class:`~sagittal.errors.DataFileError` naming the file and,
where it applies, the column and the 1-based data row.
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
from sagittal.reference.force_plate import WINTER_BODY_MASS_KG, ForcePlate, load_winter_force_plate
from sagittal.reference.gait import WINTER_DIR_ENV, WINTER_FRAME_INTERVAL_S, winter_folder
from sagittal.tables import numeric_columns, parse_number, read_csv

__all__ = [
    "CLINICAL_NAMES",
    "CLINICAL_SIGN",
    "INERTIA_SETS",
    "JOINTS",
    "SEGMENTS",
    "HumanJointMoments",
    "JointMomentPeak",
    "LegSegmentParameters",
    "SegmentKinematics",
    "WinterKinematics",
    "bottom_up_inverse_dynamics",
    "clinical_peaks",
    "leg_inverse_dynamics",
    "load_winter_kinematics",
    "winter_joint_moments",
    "winter_leg_parameters",
]

#: Joints, in the row order of every (3, n) array here (the package's hip, knee, ankle order).
JOINTS = ("hip", "knee", "ankle")
#: The segment distal to each joint of :data:`JOINTS` (the one the moment acts on).
SEGMENTS = ("thigh", "leg", "foot")
#: Winter's clinical names of the positive senses, :data:`JOINTS` order.
CLINICAL_NAMES = ("hip_extensor", "knee_extensor", "ankle_plantarflexor")
#: clinical = CLINICAL_SIGN × (moment on the distal segment, CCW +), :data:`JOINTS` order
#: (PROVENANCE §4: hip extensor = −M(hip, on thigh), knee extensor = +M(knee, on leg), ankle
#: plantarflexor = −M(ankle, on foot)).
CLINICAL_SIGN = (-1.0, 1.0, -1.0)
#: Selectable centroidal inertia sets (see the module docstring).
INERTIA_SETS = ("table_4_1", "implied_by_tables")

_A2_FILE = "winter2009_A2_filtered_markers.csv"
_A3_FILE = "winter2009_A3_segment_kinematics.csv"
_TABLE_4_1_FILE = "winter_anthropometrics_table4_1.csv"
_SUBJECT_FILE = "winter2009_subject_segment_parameters.csv"
#: Table A.2 marker taken as each joint centre, :data:`JOINTS` order.
_JOINT_MARKERS = ("hip_greater_trochanter", "knee_lateral_epicondyle", "ankle_lateral_malleolus")
#: Table A.3 segments.
_A3_SEGMENTS = ("foot", "leg", "thigh", "half_hat")
#: Row of each leg segment in Table 4.1 and the subject file.
_TABLE_4_1_ROWS = {"thigh": "Thigh", "leg": "Leg", "foot": "Foot"}
_INERTIA_COLUMNS = {"table_4_1": "inertia_com_from_mean_length_kg_m2",
                    "implied_by_tables": "inertia_com_implied_by_tables_A3_A5_kg_m2"}
#: Half the printed times' 1 ms rounding, plus slack.
_TIME_TOLERANCE_S = 0.0005 + 1e-9


# --- results ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SegmentKinematics:
    """One segment's Table A.3 kinematics (SI; angle converted to radians).

    Attributes
    ----------
    name : str
        ``"foot"``, ``"leg"``, ``"thigh"`` or ``"half_hat"``.
    angle_rad : ndarray, shape (n,)
        Angle of the distal → proximal marker line from +x, CCW [rad].
    omega_rad_s, alpha_rad_s2 : ndarray, shape (n,)
        Angular velocity [rad/s] and acceleration [rad/s²], CCW +.
    com_m, com_velocity_m_s, com_acceleration_m_s2 : ndarray, shape (n, 2)
        Centre of mass position [m], velocity [m/s], acceleration [m/s²], lab (x, y).
    """

    name: str
    angle_rad: FloatArray
    omega_rad_s: FloatArray
    alpha_rad_s2: FloatArray
    com_m: FloatArray
    com_velocity_m_s: FloatArray
    com_acceleration_m_s2: FloatArray


@dataclass(frozen=True)
class WinterKinematics:
    """Winter's (2009) Tables A.2 (joint markers) and A.3 (segment kinematics), right side.

    Attributes
    ----------
    frame : ndarray of int, shape (n,)
        1, 2, …, n (n = 106 for Winter).
    time_s : ndarray, shape (n,)
        ``(frame − 1) × 0.0143`` [s] (:data:`~sagittal.reference.gait.WINTER_FRAME_INTERVAL_S`).
    printed_time_s : ndarray, shape (n,)
        The times as printed in Table A.3 (rounded to 1 ms) [s].
    segments : tuple of SegmentKinematics
        foot, leg, thigh, half_hat (Table A.3 order); see :meth:`segment`.
    joint_centres_m : ndarray, shape (3, n, 2)
        Filtered joint markers (x, y) [m], :data:`JOINTS` order: hip = greater trochanter, knee =
        lateral femoral epicondyle, ankle = lateral malleolus.
    source : tuple of str
        The two files read (A.2, A.3).
    """

    frame: npt.NDArray[np.int_]
    time_s: FloatArray
    printed_time_s: FloatArray
    segments: tuple[SegmentKinematics, ...]
    joint_centres_m: FloatArray
    source: tuple[str, ...]

    @property
    def n_frames(self) -> int:
        """Number of frames n."""
        return int(self.frame.size)

    def segment(self, name: str) -> SegmentKinematics:
        """The segment called ``name`` (``"foot"``, ``"leg"``, ``"thigh"``, ``"half_hat"``)."""
        for seg in self.segments:
            if seg.name == name:
                return seg
        raise ParameterError("segment", name, f"one of {', '.join(s.name for s in self.segments)}")

    def joint_centre(self, joint: str) -> FloatArray:
        """Joint centre (x, y) [m] of ``"hip"``, ``"knee"`` or ``"ankle"``, shape (n, 2)."""
        return np.asarray(self.joint_centres_m[_joint_index(joint)])


@dataclass(frozen=True)
class LegSegmentParameters:
    """Masses and centroidal inertias of the right thigh, leg and foot.

    Attributes
    ----------
    mass_kg : ndarray, shape (3,)
        [kg], :data:`SEGMENTS` order (thigh, leg, foot).
    inertia_kg_m2 : ndarray, shape (3,)
        About each segment's centre of mass [kg m²], same order.
    inertia_set : str
        ``"table_4_1"``, ``"implied_by_tables"`` or ``"custom"``.
    body_mass_kg : float
        The whole body [kg], for the per-kg moments.
    source : str
        Where the numbers come from.
    """

    mass_kg: FloatArray
    inertia_kg_m2: FloatArray
    inertia_set: str
    body_mass_kg: float
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("mass_kg", "inertia_kg_m2"):
            value = np.array(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)) or np.any(value <= 0.0):
                raise ParameterError(name, value.tolist(), "three finite numbers > 0 (thigh, leg, foot)")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if not (math.isfinite(self.body_mass_kg) and self.body_mass_kg > 0.0):
            raise ParameterError("body_mass_kg", self.body_mass_kg, "a finite number > 0 (kg)")


@dataclass(frozen=True)
class HumanJointMoments:
    """Net joint loads of the right leg, bottom-up from the ground (frozen; read-only arrays).

    Attributes
    ----------
    frame : ndarray of int, shape (n,)
        Frame numbers (1-based).
    time_s : ndarray, shape (n,)
        ``(frame − 1) × 0.0143`` [s] for Winter's data.
    gait_cycle_pct : ndarray, shape (n,)
        ``(frame − HCR₁)/(HCR₂ − HCR₁) × 100`` from the first two right heel contacts (28, 97):
        < 0 before, > 100 after the stride; NaN if the events hold fewer than two.
    moment_Nm : ndarray, shape (3, n)
        Moment **on the distal segment** at the joint, lab frame, CCW + [N m], :data:`JOINTS`
        order: hip on the thigh, knee on the leg, ankle on the foot.
    force_N : ndarray, shape (3, n, 2)
        Force on the distal segment at the joint, lab (x, y) [N], same order.
    clinical_Nm : ndarray, shape (3, n)
        Winter's clinical moments [N m]: hip extensor +, knee extensor +, ankle plantarflexor +
        (``CLINICAL_SIGN[:, None] * moment_Nm``).
    clinical_Nm_per_kg : ndarray, shape (3, n)
        ``clinical_Nm / body_mass_kg`` [N m/kg].
    grf_N : ndarray, shape (n, 2)
        The ground's force on the foot used (x, y) [N]; 0 in swing.
    cop_x_m : ndarray, shape (n,)
        Centre of pressure x [m] (y = 0); NaN where the foot is unloaded.
    loaded : ndarray of bool, shape (n,)
        Vertical GRF > 0 (stance on the plate).
    grf_known : ndarray of bool, shape (n,)
        False from a right heel contact the plate did not register until the next toe off
        (Winter: frames 97–106, the foot is on the floor beyond the plate): there the moments
        assume GRF = 0 and are not the real ones.
    parameters : LegSegmentParameters
        Masses and inertias used.
    gravity_m_s2 : float
    source : tuple of str
        The files read (empty for in-memory inputs).
    """

    frame: npt.NDArray[np.int_]
    time_s: FloatArray
    gait_cycle_pct: FloatArray
    moment_Nm: FloatArray
    force_N: FloatArray
    clinical_Nm: FloatArray
    clinical_Nm_per_kg: FloatArray
    grf_N: FloatArray
    cop_x_m: FloatArray
    loaded: npt.NDArray[np.bool_]
    grf_known: npt.NDArray[np.bool_]
    parameters: LegSegmentParameters
    gravity_m_s2: float
    source: tuple[str, ...] = ()

    @property
    def body_mass_kg(self) -> float:
        """Whole-body mass used for the per-kg moments [kg]."""
        return self.parameters.body_mass_kg

    @property
    def n_frames(self) -> int:
        """Number of frames n."""
        return int(self.frame.size)

    def moment(self, joint: str) -> FloatArray:
        """Moment on the distal segment at ``joint`` (lab, CCW +) [N m], shape (n,)."""
        return np.asarray(self.moment_Nm[_joint_index(joint)])

    def force(self, joint: str) -> FloatArray:
        """Force on the distal segment at ``joint`` (lab x, y) [N], shape (n, 2)."""
        return np.asarray(self.force_N[_joint_index(joint)])

    def clinical(self, joint: str, per_kg: bool = True) -> FloatArray:
        """Clinical moment at ``joint`` (extensor / plantarflexor +), [N m/kg] or [N m], shape (n,)."""
        i = _joint_index(joint)
        return np.asarray(self.clinical_Nm_per_kg[i] if per_kg else self.clinical_Nm[i])

    def stride_mask(self, start_frame: int | None = None,
                    end_frame: int | None = None) -> npt.NDArray[np.bool_]:
        """Frames in [start_frame, end_frame] (default: the stride 0 ≤ % cycle ≤ 100), shape (n,)."""
        if start_frame is None and end_frame is None:
            pct = self.gait_cycle_pct
            return np.asarray((pct >= -1e-9) & (pct <= 100.0 + 1e-9))
        lo = int(self.frame[0]) if start_frame is None else start_frame
        hi = int(self.frame[-1]) if end_frame is None else end_frame
        return np.asarray((self.frame >= lo) & (self.frame <= hi))


@dataclass(frozen=True)
class JointMomentPeak:
    """The largest clinical moment of one sense at one joint within a window.

    Attributes
    ----------
    joint : str
        ``"hip"``, ``"knee"`` or ``"ankle"``.
    sense : str
        e.g. ``"ankle_plantarflexor"`` (clinical +) or ``"ankle_dorsiflexor"`` (clinical −).
    value_Nm_per_kg : float
        Signed clinical value at the peak [N m/kg] (> 0 for extensor/plantarflexor peaks).
    value_Nm : float
        [N m].
    frame : int
    time_s : float
    gait_cycle_pct : float
    """

    joint: str
    sense: str
    value_Nm_per_kg: float
    value_Nm: float
    frame: int
    time_s: float
    gait_cycle_pct: float


_NEGATIVE_SENSE = {"hip": "hip_flexor", "knee": "knee_flexor", "ankle": "ankle_dorsiflexor"}


def _joint_index(joint: str) -> int:
    if joint not in JOINTS:
        raise ParameterError("joint", joint, "'hip', 'knee' or 'ankle'")
    return JOINTS.index(joint)


def _readonly(array: npt.ArrayLike) -> FloatArray:
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


def _readonly_int(array: npt.ArrayLike) -> npt.NDArray[np.int_]:
    out = np.array(array, dtype=int)
    out.setflags(write=False)
    return out


def _readonly_bool(array: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    out = np.array(array, dtype=bool)
    out.setflags(write=False)
    return out


# --- reading ---------------------------------------------------------------------------------------
def _frames_and_time(path: Path, cols: dict[str, FloatArray]) -> tuple[npt.NDArray[np.int_], FloatArray]:
    frames = cols["frame"]
    if frames.size < 2:
        raise DataFileError(str(path), f"has {frames.size} data row(s); at least 2 are needed")
    bad = np.flatnonzero(frames != np.arange(1, frames.size + 1))
    if bad.size:
        raise DataFileError(str(path), f"frame {frames[bad[0]]:g} out of order: the frames must run 1, 2, "
                            "3, … (one row per frame)", column="frame", row=int(bad[0]) + 1)
    time_s = (frames - 1) * WINTER_FRAME_INTERVAL_S
    off = np.flatnonzero(np.abs(cols["time_s"] - time_s) > _TIME_TOLERANCE_S)
    if off.size:
        r = int(off[0])
        raise DataFileError(str(path), f"time {cols['time_s'][r]:g} s does not match frame {frames[r]:g} "
                            f"(expected {time_s[r]:.4f} s = (frame − 1) × {WINTER_FRAME_INTERVAL_S} s, "
                            "rounded to 1 ms)", column="time_s", row=r + 1)
    return frames.astype(int), time_s


def load_winter_kinematics(data_dir: str | os.PathLike[str] | None = None) -> WinterKinematics:
    """Winter's (2009) Tables A.2 (filtered joint markers) and A.3 (segment kinematics).

    Parameters
    ----------
    data_dir : path, optional
        Folder holding ``winter2009_A2_filtered_markers.csv`` and
        ``winter2009_A3_segment_kinematics.csv``; default
        :func:`~sagittal.reference.gait.default_winter_dir` (``$SAGITTAL_WINTER_DIR``, else
        the packaged copy).

    Returns
    -------
    WinterKinematics
        All frames (106 for Winter); segment angles converted to radians, everything else SI as
        tabulated.

    Raises
    ------
    DataFileError
        The folder or a file is missing or unreadable, a column is missing, a cell is empty, NaN
        or not a number (naming the column and 1-based data row), the frames are not 1, 2, …, a
        printed time differs from ``(frame − 1) × 0.0143 s`` by more than its 1 ms rounding, or
        the two tables hold different frames.
    """
    folder = winter_folder(data_dir, _A3_FILE)
    a3_path = folder / _A3_FILE
    a3, frame, time_s = _read_a3(a3_path)
    a2_path = folder / _A2_FILE
    a2, frame2 = _read_a2(a2_path)
    if frame2.size != frame.size:
        raise DataFileError(str(a2_path), f"has {frame2.size} frames; {a3_path.name} has {frame.size}",
                            column="frame")
    segments = tuple(_segment_kinematics(seg, a3) for seg in _A3_SEGMENTS)
    joints = _readonly(np.stack([_xy(m, "x_m", "y_m", a2) for m in _JOINT_MARKERS]))
    return WinterKinematics(frame=_readonly_int(frame), time_s=_readonly(time_s),
                            printed_time_s=_readonly(a3["time_s"]), segments=segments,
                            joint_centres_m=joints, source=(str(a2_path), str(a3_path)))


def _read_a3(a3_path: Path) -> tuple[dict[str, FloatArray], npt.NDArray[np.int_], FloatArray]:
    """Table A.3's columns (each segment's angle, rates and COM kinematics), its frames and times."""
    header, rows = _read_table(a3_path)
    names = ["frame", "time_s"]
    for seg in _A3_SEGMENTS:
        names += [f"{seg}_angle_deg", f"{seg}_omega_rad_s", f"{seg}_alpha_rad_s2"]
        names += [f"{seg}_com_{q}" for q in ("x_m", "y_m", "vx_m_s", "vy_m_s", "ax_m_s2", "ay_m_s2")]
    a3 = numeric_columns(a3_path, header, rows, names, exact_width=False)
    frame, time_s = _frames_and_time(a3_path, a3)
    return a3, frame, time_s


def _read_a2(a2_path: Path) -> tuple[dict[str, FloatArray], npt.NDArray[np.int_]]:
    """Table A.2's columns (the joint markers' x and y) and its frames."""
    header, rows = _read_table(a2_path)
    names = ["frame", "time_s"] + [f"{m}_{q}" for m in _JOINT_MARKERS for q in ("x_m", "y_m")]
    a2 = numeric_columns(a2_path, header, rows, names, exact_width=False)
    frame2, _ = _frames_and_time(a2_path, a2)
    return a2, frame2


def _xy(stem: str, x: str, y: str, cols: dict[str, FloatArray]) -> FloatArray:
    return _readonly(np.column_stack([cols[f"{stem}_{x}"], cols[f"{stem}_{y}"]]))


def _segment_kinematics(seg: str, a3: dict[str, FloatArray]) -> SegmentKinematics:
    """One segment's kinematics from Table A.3's columns, its angle in radians."""
    return SegmentKinematics(
        name=seg,
        angle_rad=_readonly(np.deg2rad(a3[f"{seg}_angle_deg"])),
        omega_rad_s=_readonly(a3[f"{seg}_omega_rad_s"]),
        alpha_rad_s2=_readonly(a3[f"{seg}_alpha_rad_s2"]),
        com_m=_xy(f"{seg}_com", "x_m", "y_m", a3),
        com_velocity_m_s=_xy(f"{seg}_com", "vx_m_s", "vy_m_s", a3),
        com_acceleration_m_s2=_xy(f"{seg}_com", "ax_m_s2", "ay_m_s2", a3),
    )


def _rows_by_key(path: Path, key: str) -> tuple[list[str], dict[str, tuple[int, list[str]]]]:
    header, rows = _read_table(path)
    if key not in header:
        raise DataFileError(str(path), f"missing column (the header has: {', '.join(header)})", column=key)
    i = header.index(key)
    return header, {row[i].strip(): (r, row) for r, row in enumerate(rows, start=1) if i < len(row)}


def _lookup(path: Path, header: list[str], table: dict[str, tuple[int, list[str]]], key_column: str,
            key: str, column: str) -> float:
    if key not in table:
        raise DataFileError(str(path), f"no row with {key_column} = {key!r} (rows: {', '.join(table)})",
                            column=key_column)
    if column not in header:
        raise DataFileError(str(path), f"missing column (the header has: {', '.join(header)})", column=column)
    r, row = table[key]
    i = header.index(column)
    value = parse_number(path, row[i] if i < len(row) else "", column, r)
    if value <= 0.0:
        raise DataFileError(str(path), f"{value:g} for {key}: expected a number > 0", column=column, row=r)
    return value


def winter_leg_parameters(inertia: str = "table_4_1", data_dir: str | os.PathLike[str] | None = None,
                          body_mass_kg: float = WINTER_BODY_MASS_KG) -> LegSegmentParameters:
    """Masses (body mass × Table 4.1 fractions) and centroidal inertias of the right leg's segments.

    Parameters
    ----------
    inertia : {"table_4_1", "implied_by_tables"}
        ``"table_4_1"``: Table 4.1 radius of gyration × the subject's mean marker lengths (0.00273,
        0.04177, 0.05816 kg m² for foot, leg, thigh; the ``winter_subject`` preset's values).
        ``"implied_by_tables"``: the inertias that make Winter's A.5 moments consistent with A.3
        (0.00279, 0.03500, 0.05348 kg m²).
    data_dir : path, optional
        Folder holding ``winter_anthropometrics_table4_1.csv`` and
        ``winter2009_subject_segment_parameters.csv``; default as :func:`load_winter_kinematics`.
    body_mass_kg : float
        Whole-body mass [kg] (Winter's subject: 56.7).

    Returns
    -------
    LegSegmentParameters
        Arrays in :data:`SEGMENTS` order (thigh, leg, foot).

    Raises
    ------
    ParameterError
        ``inertia`` is not one of :data:`INERTIA_SETS`, or the body mass is not > 0.
    DataFileError
        A file, row or column is missing, or a value is not a number > 0.
    """
    if inertia not in INERTIA_SETS:
        raise ParameterError("inertia", inertia, f"one of {', '.join(map(repr, INERTIA_SETS))}")
    if not (isinstance(body_mass_kg, int | float) and math.isfinite(body_mass_kg) and body_mass_kg > 0):
        raise ParameterError("body_mass_kg", body_mass_kg, "a finite number > 0 (kg)")
    folder = winter_folder(data_dir, _A3_FILE)
    t41_path, subject_path = folder / _TABLE_4_1_FILE, folder / _SUBJECT_FILE
    t41_header, t41 = _rows_by_key(t41_path, "segment")
    subj_header, subj = _rows_by_key(subject_path, "segment")
    mass = [body_mass_kg * _lookup(t41_path, t41_header, t41, "segment", _TABLE_4_1_ROWS[s],
                                   "mass_fraction_of_body_mass") for s in SEGMENTS]
    moment = [_lookup(subject_path, subj_header, subj, "segment", s, _INERTIA_COLUMNS[inertia])
              for s in SEGMENTS]
    return LegSegmentParameters(mass_kg=np.array(mass), inertia_kg_m2=np.array(moment), inertia_set=inertia,
                                body_mass_kg=float(body_mass_kg),
                                source=f"{t41_path} (mass fractions); "
                                       f"{subject_path} ({_INERTIA_COLUMNS[inertia]})")


# --- Newton–Euler ----------------------------------------------------------------------------------
def _cross(r: FloatArray, f: FloatArray) -> FloatArray:
    """z of r × f for (n, 2) arrays, shape (n,)."""
    return np.asarray(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0])


def bottom_up_inverse_dynamics(kinematics: WinterKinematics, grf_N: npt.ArrayLike, cop_x_m: npt.ArrayLike,
                               parameters: LegSegmentParameters, gravity_m_s2: float = GRAVITY_M_S2,
                               ) -> tuple[FloatArray, FloatArray]:
    """Net joint forces and moments on the distal segments, foot → leg → thigh (Newton–Euler).

    Parameters
    ----------
    kinematics : WinterKinematics
        Segment COM positions and accelerations, α, and joint centres, n frames.
    grf_N : array_like, shape (n, 2)
        The ground's force on the foot (x, y) [N]; rows of zeros in swing.
    cop_x_m : array_like, shape (n,)
        Centre of pressure x [m] on the floor y = 0; ignored (may be NaN) where ``grf_N`` is 0.
    parameters : LegSegmentParameters
        Masses and centroidal inertias (thigh, leg, foot).
    gravity_m_s2 : float
        g [m/s²], acting along −y.

    Returns
    -------
    moment_Nm : ndarray, shape (3, n)
        Moment on the distal segment at hip, knee, ankle (lab, CCW +) [N m].
    force_N : ndarray, shape (3, n, 2)
        Force on the distal segment at hip, knee, ankle (lab x, y) [N].

    Raises
    ------
    ParameterError
        Shapes disagree, or a non-zero GRF has no finite COP.
    """
    n = kinematics.n_frames
    grf = np.array(grf_N, dtype=float)
    cop = np.array(cop_x_m, dtype=float)
    free = _check_ground_load(grf, cop, n)
    if not (math.isfinite(gravity_m_s2) and gravity_m_s2 >= 0.0):
        raise ParameterError("gravity_m_s2", gravity_m_s2, "a finite number ≥ 0 (m/s²)")
    moments, forces = _newton_euler_up(kinematics, grf, cop, free, parameters, gravity_m_s2)
    moments.setflags(write=False)
    forces.setflags(write=False)
    return moments, forces


def _check_ground_load(grf: FloatArray, cop: FloatArray, n: int) -> npt.NDArray[np.bool_]:
    """The frames where the foot is free (GRF 0), the GRF (n, 2) and COP (n,) checked: finite,
    and a finite COP wherever the GRF is not 0."""
    if grf.shape != (n, 2) or not np.all(np.isfinite(grf)):
        raise ParameterError("grf_N", f"<array of shape {grf.shape}>", f"finite values of shape ({n}, 2)")
    if cop.shape != (n,):
        raise ParameterError("cop_x_m", f"<array of shape {cop.shape}>", f"an array of shape ({n},)")
    free = np.all(grf == 0.0, axis=1)
    if np.any(~free & ~np.isfinite(cop)):
        i = int(np.flatnonzero(~free & ~np.isfinite(cop))[0])
        raise ParameterError("cop_x_m", f"<{cop[i]} at frame index {i}>",
                             "a finite COP where the GRF is not 0")
    return free


def _newton_euler_up(kinematics: WinterKinematics, grf: FloatArray, cop: FloatArray,
                     free: npt.NDArray[np.bool_], parameters: LegSegmentParameters,
                     gravity_m_s2: float) -> tuple[FloatArray, FloatArray]:
    """The moments (3, n) and forces (3, n, 2) on the distal segments, foot, leg, thigh in turn."""
    n = kinematics.n_frames
    g = np.array([0.0, -gravity_m_s2])
    # Distal load on the foot: the GRF at the COP on the floor (lever 0 where the foot is free).
    r_distal = np.column_stack([np.where(free, 0.0, cop), np.zeros(n)])
    f_distal = grf
    m_distal = np.zeros(n)
    moments = np.empty((3, n))
    forces = np.empty((3, n, 2))
    for i in (2, 1, 0):  # ankle (foot), knee (leg), hip (thigh): bottom-up
        seg = kinematics.segment(SEGMENTS[i])
        mass, inertia = parameters.mass_kg[i], parameters.inertia_kg_m2[i]
        c = seg.com_m
        r_prox = kinematics.joint_centres_m[i]
        f_prox = mass * (seg.com_acceleration_m_s2 - g) - f_distal
        m_prox = (inertia * seg.alpha_rad_s2 - m_distal - _cross(r_prox - c, f_prox)
                  - _cross(r_distal - c, f_distal))
        moments[i], forces[i] = m_prox, f_prox
        # Newton's third law: the next segment up carries the opposite load at this joint.
        r_distal, f_distal, m_distal = r_prox, -f_prox, -m_prox
    return moments, forces


def _cycle_pct(frame: npt.NDArray[np.int_], plate: ForcePlate) -> FloatArray:
    hcr = sorted(e.frame for e in plate.events if e.name == "HCR")
    if len(hcr) < 2:
        return np.full(frame.size, np.nan)
    return np.asarray((frame - hcr[0]) / (hcr[1] - hcr[0]) * 100.0)


def _grf_known(frame: npt.NDArray[np.int_], plate: ForcePlate) -> npt.NDArray[np.bool_]:
    """False from a right heel contact the plate did not register until the next right toe off."""
    known = np.ones(frame.size, dtype=bool)
    loaded = plate.loaded
    tor = sorted(e.frame for e in plate.events if e.name == "TOR")
    for e in plate.events:
        if e.name != "HCR":
            continue
        hit = np.flatnonzero(plate.frame == e.frame)
        if hit.size and not loaded[hit[0]]:
            later = [t for t in tor if t > e.frame]
            end = later[0] if later else math.inf
            known &= ~((frame >= e.frame) & (frame < end))
    return known


def leg_inverse_dynamics(kinematics: WinterKinematics, plate: ForcePlate, parameters: LegSegmentParameters,
                         gravity_m_s2: float = GRAVITY_M_S2) -> HumanJointMoments:
    """Bottom-up net joint loads of the right leg from kinematics and a force plate.

    Parameters
    ----------
    kinematics : WinterKinematics
        From :func:`load_winter_kinematics` (n frames).
    plate : ForcePlate
        From :func:`~sagittal.reference.force_plate.load_winter_force_plate`, the same n frames.
    parameters : LegSegmentParameters
        From :func:`winter_leg_parameters` (or custom).
    gravity_m_s2 : float
        [m/s²]; Winter uses 9.81.

    Returns
    -------
    HumanJointMoments

    Raises
    ------
    ParameterError
        The plate's frames or times do not match the kinematics'.
    """
    frame = kinematics.frame
    if plate.frame.shape != frame.shape or np.any(plate.frame != frame):
        raise ParameterError("plate.frame", f"<{plate.frame.size} frames>",
                             f"the kinematics' frames 1 … {frame.size} ({plate.source})")
    off = np.flatnonzero(np.abs(plate.time_s - kinematics.time_s) > _TIME_TOLERANCE_S)
    if off.size:
        i = int(off[0])
        raise ParameterError("plate.time_s", f"<{plate.time_s[i]:g} s at frame {frame[i]}>",
                             f"the kinematics' time {kinematics.time_s[i]:.4f} s within 0.5 ms")
    grf = np.column_stack([plate.horizontal_N, plate.vertical_N])
    moment, force = bottom_up_inverse_dynamics(kinematics, grf, plate.cop_x_m, parameters, gravity_m_s2)
    clinical = np.asarray(CLINICAL_SIGN)[:, None] * moment
    return HumanJointMoments(
        frame=kinematics.frame, time_s=kinematics.time_s,
        gait_cycle_pct=_readonly(_cycle_pct(frame, plate)),
        moment_Nm=moment, force_N=force, clinical_Nm=_readonly(clinical),
        clinical_Nm_per_kg=_readonly(clinical / parameters.body_mass_kg),
        grf_N=_readonly(grf), cop_x_m=_readonly(plate.cop_x_m), loaded=_readonly_bool(plate.loaded),
        grf_known=_readonly_bool(_grf_known(frame, plate)), parameters=parameters,
        gravity_m_s2=float(gravity_m_s2), source=(*kinematics.source, plate.source, parameters.source))


def winter_joint_moments(data_dir: str | os.PathLike[str] | None = None, inertia: str = "table_4_1",
                         ) -> HumanJointMoments:
    """Winter's (2009) right-leg net joint moments and forces, bottom-up, over all 106 frames.

    Parameters
    ----------
    data_dir : path, optional
        Folder of Winter's tables; default :func:`~sagittal.reference.gait.default_winter_dir`.
    inertia : {"table_4_1", "implied_by_tables"}
        Centroidal inertia set (:func:`winter_leg_parameters`).

    Returns
    -------
    HumanJointMoments
        Body mass 56.7 kg, g = 9.81 m/s².

    Raises
    ------
    DataFileError
        Any of the files is missing or malformed.
    ParameterError
        ``inertia`` is unknown, or the force plate's frames do not match the kinematics'.
    """
    parameters = winter_leg_parameters(inertia, data_dir)
    kinematics = load_winter_kinematics(data_dir)
    plate = load_winter_force_plate(winter_folder(data_dir, _A3_FILE))
    return leg_inverse_dynamics(kinematics, plate, parameters)


def clinical_peaks(result: HumanJointMoments, start_frame: int | None = None,
                   end_frame: int | None = None) -> tuple[JointMomentPeak, ...]:
    """The positive and negative clinical peaks of each joint within a window of frames.

    Parameters
    ----------
    result : HumanJointMoments
    start_frame, end_frame : int, optional
        Window, both ends included; default the stride (0 ≤ % cycle ≤ 100, frames 28–97 for
        Winter). Frames where the ground load is unknown (``grf_known`` False) are left out.

    Returns
    -------
    tuple of JointMomentPeak
        Six peaks: for hip, knee, ankle in turn the largest clinical + (extensor /
        plantarflexor) value, then the most negative (flexor / dorsiflexor).

    Raises
    ------
    ParameterError
        The window holds no usable frame.
    """
    mask = result.stride_mask(start_frame, end_frame) & result.grf_known
    if not np.any(mask):
        raise ParameterError("window", (start_frame, end_frame), "a window holding frames with a known GRF")
    idx = np.flatnonzero(mask)
    peaks = []
    for j, joint in enumerate(JOINTS):
        values = result.clinical_Nm_per_kg[j, idx]
        for sense, k in ((CLINICAL_NAMES[j], int(idx[np.argmax(values)])),
                         (_NEGATIVE_SENSE[joint], int(idx[np.argmin(values)]))):
            peaks.append(JointMomentPeak(joint=joint, sense=sense,
                                         value_Nm_per_kg=float(result.clinical_Nm_per_kg[j, k]),
                                         value_Nm=float(result.clinical_Nm[j, k]), frame=int(result.frame[k]),
                                         time_s=float(result.time_s[k]),
                                         gait_cycle_pct=float(result.gait_cycle_pct[k])))
    return tuple(peaks)


def _read_table(path: Path) -> tuple[list[str], list[list[str]]]:
    hint = f"pass data_dir= or set {WINTER_DIR_ENV} to the folder of Winter's tables"
    header, rows, _ = read_csv(path, hint)
    return header, rows
