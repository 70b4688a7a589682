"""A reference of the legs' ABSOLUTE segment angles from Winter's (2009) Table A.3.

Why
---
The built-in joint-angle reference (:mod:`sagittal.reference.builtin`, Table A.4) gives the hip
angle relative to Winter's ½HAT line (greater trochanter → rib cage), which sways by ±9° over the
stride (PROVENANCE §4; most likely a marker artefact, not a trunk rotation). Applied with the
model's trunk held upright, the A.4 hip angle turns the thighs by that sway: the model's hip
barely advances in mid stance and the stride shrinks from 1.414 m to 0.80 m. This module instead
fits the **absolute** angles of the right thigh, shank and foot (Table A.3 lines, converted with
:func:`~sagittal.reference.joint_mapping.lab_to_model_segment_angle`), so the legs move in space
as Winter's did whatever the trunk does; the model's joint angles follow as differences.

The data and the fit
--------------------
* Table A.3, right leg, segment angles of the lines MT5 → lateral malleolus (foot), malleolus →
  lateral epicondyle (leg = shank), epicondyle → greater trochanter (thigh), over the same stride
  as the built-in reference (HCR frame 28 … 96, T = 69 × 0.0143 s = 0.9867 s; right toe off at
  frame 70, 60.9 %), fitted by least squares with the same :data:`~sagittal.reference.builtin.
  BUILTIN_HARMONICS` = 9 harmonics (:meth:`FourierSeries.fit`).
* Converted to the model's absolute angles: thigh, shank ``φ = θ − 90°`` (+ = distal end
  forward); the foot line is not the sole, so ``φ_foot = θ_foot + δ_foot`` with
  :attr:`SegmentReference.foot_offset_rad` = −149.5°, **measured** as minus the mean A.3 foot
  angle over the right stance frames where the foot lies flat and still
  (|ω_foot| < :data:`FLAT_FOOT_OMEGA_RAD_S` = 0.5 rad/s: frames 37–43, 149.0° … 149.7°), so the
  model's foot is flat in mid stance (within 0.5° over those frames), as
  :data:`~sagittal.reference.joint_mapping.WINTER_ANKLE_OFFSET_RAD` was measured for A.4.
* The committed coefficients are in :mod:`sagittal.reference._winter_segment_fourier`, written
  by ``scripts/fit_segment_reference.py`` with :func:`fit_winter_segments`; a test checks they
  equal a fresh fit. Nothing here needs the data at run time.
* The left leg is the right one half a cycle later (``left_phase_shift`` = 0.5; the data hold
  the right side only). The trunk is upright (0) unless the caller prescribes it.

Joint coordinates
-----------------
With the trunk angle θ_trunk (default 0) the full model's joint coordinates of a leg are
``hip = φ_thigh − θ_trunk``, ``knee = φ_shank − φ_thigh``, ``ankle = φ_foot − φ_shank``, with
exact rates and accelerations (the map is linear): :meth:`SegmentReference.full_joints` gives
``q[3:9]``. The knee and ankle differ from A.4's: A.3's shank line uses the femoral epicondyle
marker, A.4's the fibula head (PROVENANCE §4, up to 6.9°); the foot, thigh and shank in space
are A.3's.
"""

from __future__ import annotations

import math
import os
import textwrap
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray
from sagittal.errors import DataFileError, ParameterError
from sagittal.reference.builtin import (
    BUILTIN_HARMONICS,
    FULL_JOINT_ROWS,
    WINTER_SPEED_M_S,
    WINTER_STRIDE_FRAMES,
    WINTER_STRIDE_LENGTH_M,
    PeriodicLegReference,
)
from sagittal.reference.force_plate import load_winter_force_plate
from sagittal.reference.gait import WINTER_FRAME_INTERVAL_S, default_winter_dir, load_winter_angles
from sagittal.reference.joint_mapping import lab_to_model_segment_angle
from sagittal.reference.periodic import FourierSeries, Trajectory
from sagittal.tables import numeric_columns, read_csv

__all__ = [
    "FLAT_FOOT_OMEGA_RAD_S",
    "FULL_JOINT_ROWS",
    "HAT_COM_NAMES",
    "SEGMENT_NAMES",
    "SegmentReference",
    "builtin_segment_reference",
    "fit_winter_body_com",
    "fit_winter_cop_from_ankle",
    "fit_winter_hat_com",
    "fit_winter_segments",
    "generate_segment_module",
]

#: Rows of :attr:`SegmentReference.right`: the model's absolute angles [rad] (the foot's without
#: its offset: the A.3 foot line, ``lab_to_model_segment_angle(θ, "foot")``).
SEGMENT_NAMES = ("thigh", "shank", "foot_line")
#: Trunk angle, rate and acceleration (θ, θ̇, θ̈) [rad, rad/s, rad/s²], scalars or arrays.
TrunkState = tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike]
#: Winter's Table A.3 file (segment kinematics) in the data folder.
A3_FILE = "winter2009_A3_segment_kinematics.csv"
_A3_COLUMNS = ("frame", "foot_angle_deg", "foot_omega_rad_s", "leg_angle_deg", "thigh_angle_deg")
#: Rows of :attr:`SegmentReference.hat_com`: the ½HAT COM's x minus the mean speed times t, and y [m].
HAT_COM_NAMES = ("x_minus_mean_speed_t", "y")
_HAT_COLUMNS = tuple(f"half_hat_com_{c}" for c in ("x_m", "vx_m_s", "ax_m_s2", "y_m", "vy_m_s", "ay_m_s2"))
#: Noise scales of the ½HAT COM's position, velocity and acceleration columns in the joint fit
#: (:func:`fit_winter_hat_com`): the table prints positions to 1 mm [m, m/s, m/s²].
HAT_COM_FIT_SCALES = (5e-4, 0.02, 0.3)
#: |ω_foot| below which a right-stance frame counts as foot flat and still [rad/s].
FLAT_FOOT_OMEGA_RAD_S = 0.5
#: Winter's Table A.2 file (filtered markers) in the data folder.
A2_FILE = "winter2009_A2_filtered_markers.csv"
#: Degree of the polynomial fit of the centre of pressure ahead of the ankle over the stance
#: (:func:`fit_winter_cop_from_ankle`): the lowest with an RMS residual under 4 mm (3.7 mm;
#: degree 5: 5.5 mm, 8: 2.8 mm but a larger maximum).
COP_POLYNOMIAL_DEGREE = 6
#: Right stance frames with the foot loaded (HCR frame 28 to frame 69; toe off at frame 70).
COP_STANCE_FRAMES = (28, 70)

CITATION = ("Winter DA (2009). Biomechanics and Motor Control of Human Movement, 4th ed. Wiley. "
            "Appendix A, Table A.3: right thigh, leg and foot segment angles, stride HCR frame 28 to "
            "HCR frame 97; periodic least-squares fit by sagittal (scripts/fit_segment_reference.py)")


@dataclass(frozen=True)
class SegmentReference(PeriodicLegReference):
    """A periodic desired motion of both legs as absolute segment angles.

    Offers the event interface of :class:`~sagittal.reference.builtin.GaitReference`
    (``period_s``, ``heel_strike_s``, ``toe_off_s``) so that
    :func:`~sagittal.inverse.nominal_motion.nominal_motion` accepts either.

    Parameters
    ----------
    right : FourierSeries
        The right leg's absolute angles [rad], rows :data:`SEGMENT_NAMES` (model convention:
        thigh and shank from the downward vertical, the foot line from +x), t = 0 at right heel
        contact.
    speed_m_s, stride_length_m : float
        Winter's mean speed [m/s] and stride length [m].
    right_toe_off_fraction : float
        Right toe off as a fraction of the cycle.
    citation : str
    foot_offset_rad : float
        δ_foot added to the foot line's angle to give the sole's [rad].
    left_phase_shift : float
        Left heel contact as a fraction of the cycle: left(t) = right(t − shift·T).
    hat_com : FourierSeries, optional
        Winter's ½HAT centre of mass, rows :data:`HAT_COM_NAMES` (x − ``hat_com_speed_m_s``·t, y)
        [m], t = 0 at right heel contact, Winter's lab frame (floor y = 0); used by
        ``nominal_motion(..., base="winter_hat_com")``.
    hat_com_speed_m_s : float
        The ½HAT COM's mean forward speed over the stride [m/s] (0 without ``hat_com``), also
        the mean speed of ``body_com``.
    body_com : FourierSeries, optional
        Winter's whole-body COM (:func:`fit_winter_body_com`), rows as ``hat_com``; used by
        ``nominal_motion(..., base="winter_body_com")`` and ``"winter_zmp"``.
    cop_from_ankle : tuple of float, optional
        Polynomial coefficients (increasing powers of the stance fraction s ∈ [0, 1], heel strike
        to toe off) of Winter's centre of pressure ahead of the ankle [m]
        (:func:`fit_winter_cop_from_ankle`, :meth:`cop_ahead_of_ankle`); used by
        ``nominal_motion(..., base="winter_zmp")``.
    """

    right: FourierSeries
    speed_m_s: float
    stride_length_m: float
    right_toe_off_fraction: float
    citation: str
    foot_offset_rad: float = 0.0
    left_phase_shift: float = 0.5
    hat_com: FourierSeries | None = None
    hat_com_speed_m_s: float = 0.0
    body_com: FourierSeries | None = None
    cop_from_ankle: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        self._check_timing("thigh, shank, foot", "foot_offset_rad")
        for name in ("hat_com", "body_com"):
            path = getattr(self, name)
            if path is not None and (not isinstance(path, FourierSeries) or path.n_signals != 2
                                     or not math.isclose(path.period_s, self.right.period_s)):
                raise ParameterError(name, path, "a FourierSeries of 2 signals (x − v·t, y) "
                                     "with the legs' period")
        if not math.isfinite(self.hat_com_speed_m_s):
            raise ParameterError("hat_com_speed_m_s", self.hat_com_speed_m_s, "a finite speed [m/s]")
        if self.cop_from_ankle is not None and (
                len(self.cop_from_ankle) < 1 or not all(math.isfinite(c) for c in self.cop_from_ankle)):
            raise ParameterError("cop_from_ankle", self.cop_from_ankle,
                                 "finite polynomial coefficients [m] (increasing powers)")

    def on_grid(self, step_s: float) -> SegmentReference:
        """This gait retimed so that its period and its events fall on a grid of ``step_s``.

        A controller that holds its torque over each step of ``step_s`` (zero-order hold) can
        meet a contact event exactly only at a step boundary: an event inside a step gets one
        torque for both sides of it. The period becomes the nearest N·``step_s`` with
        N·``left_phase_shift`` whole (N even for the half-cycle shift), the toe off and the
        shift the nearest whole steps; the motion is Winter's, time-scaled by T′/T (mean speeds
        scaled by T/T′, stride kept). At 1 ms the built-in gait's period goes from 0.9867 to
        0.986 s.

        Parameters
        ----------
        step_s : float
            The grid's step [s], at most a tenth of the period.

        Returns
        -------
        SegmentReference

        Raises
        ------
        ParameterError
            A step that is not a positive number ≤ T / 10.
        """
        T = self.period_s
        if isinstance(step_s, bool) or not isinstance(step_s, int | float) or not (
                math.isfinite(step_s) and 0.0 < step_s <= T / 10.0):
            raise ParameterError("step_s", step_s, f"a grid step in (0, {T / 10.0:g}] s")
        shift = self.left_phase_shift
        # The smallest multiple m with m·shift whole, within a millionth (0.5 → 2; 0 → 1).
        m = next((k for k in range(1, 1001) if abs(k * shift - round(k * shift)) < 1e-6), 1)
        n = max(m, m * round(T / (m * step_s)))
        period = n * step_s
        scale = T / period

        def retimed(series: FourierSeries | None) -> FourierSeries | None:
            return None if series is None else replace(series, period_s=period)

        right = retimed(self.right)
        assert right is not None
        return replace(self, right=right, speed_m_s=self.speed_m_s * scale,
                       right_toe_off_fraction=(round(self.right_toe_off_fraction * n) % n) / n,
                       left_phase_shift=(round(shift * n) % n) / n, hat_com=retimed(self.hat_com),
                       hat_com_speed_m_s=self.hat_com_speed_m_s * scale, body_com=retimed(self.body_com))

    def cop_ahead_of_ankle(self, stance_fraction: npt.ArrayLike) -> FloatArray:
        """Winter's centre of pressure ahead of the stance ankle [m] at stance fractions s.

        Parameters
        ----------
        stance_fraction : array_like
            (t − heel strike) / (toe off − heel strike); clipped to [0, 1].

        Returns
        -------
        ndarray, the shape of ``stance_fraction``

        Raises
        ------
        ParameterError
            The reference has no centre-of-pressure fit.
        """
        if self.cop_from_ankle is None:
            raise ParameterError("cop_from_ankle", None, "a SegmentReference with Winter's centre of "
                                 "pressure (builtin_segment_reference())")
        s = np.clip(np.asarray(stance_fraction, dtype=float), 0.0, 1.0)
        return np.asarray(np.polynomial.polynomial.polyval(s, self.cop_from_ankle))

    def segments(self, t: npt.ArrayLike, side: str = "right") -> Trajectory:
        """Absolute thigh, shank and foot (sole) angles of one leg at time(s) t.

        Parameters
        ----------
        t : float or array
            Time [s] from a right heel contact; any value.
        side : {"right", "left"}

        Returns
        -------
        Trajectory
            Rows thigh, shank (CCW from the downward vertical), foot (sole, CCW from +x; 0 = flat)
            [rad, rad/s, rad/s²], each ``(3, *np.shape(t))``.
        """
        q, qd, qdd = self.right.evaluate(np.asarray(t, dtype=float) - self._shift(side) * self.period_s)
        q = np.array(q)
        q[2] = q[2] + self.foot_offset_rad
        return Trajectory(q, qd, qdd)

    def hat_com_path(self, t: npt.ArrayLike) -> Trajectory:
        """Winter's ½HAT centre of mass (x, y) at time(s) t, Winter's lab frame.

        Returns
        -------
        Trajectory
            ``x = hat_com_speed_m_s·t + series_x(t)``, ``y = series_y(t)`` [m, m/s, m/s²], each
            ``(2, *np.shape(t))``.

        Raises
        ------
        ParameterError
            Without :attr:`hat_com`.
        """
        if self.hat_com is None:
            raise ParameterError("hat_com", None, "a reference with the ½HAT COM path")
        times = np.asarray(t, dtype=float)
        q, qd, qdd = self.hat_com.evaluate(times)
        q, qd = np.array(q), np.array(qd)
        q[0] = q[0] + self.hat_com_speed_m_s * times
        qd[0] = qd[0] + self.hat_com_speed_m_s
        return Trajectory(q, qd, np.array(qdd))

    def joints(self, t: npt.ArrayLike, side: str = "right",
               trunk: TrunkState = (0.0, 0.0, 0.0)) -> Trajectory:
        """The full model's (hip, knee, ankle) coordinates of one leg.

        Parameters
        ----------
        t : float or array
        side : {"right", "left"}
        trunk : (θ, θ̇, θ̈)
            Trunk angle from the upward vertical and its rates [rad, rad/s, rad/s²], scalars or
            broadcastable to t; default upright and still.

        Returns
        -------
        Trajectory
            ``hip = φ_thigh − θ_trunk``, ``knee = φ_shank − φ_thigh``, ``ankle = φ_foot − φ_shank``
            and their rates, each ``(3, *np.shape(t))``.
        """
        phi = self.segments(t, side)
        out = []
        for k, x in enumerate(phi):
            trunk_k = np.asarray(trunk[k], dtype=float)
            out.append(np.stack([x[0] - trunk_k, x[1] - x[0], x[2] - x[1]]))
        return Trajectory(*out)

    def full_joints(self, t: npt.ArrayLike,
                    trunk: TrunkState = (0.0, 0.0, 0.0)) -> Trajectory:
        """Both legs' joint coordinates: rows :data:`FULL_JOINT_ROWS` = ``q[3:9]`` of the full model.

        Parameters
        ----------
        t : float or array
        trunk : (θ, θ̇, θ̈)
            As :meth:`joints`.

        Returns
        -------
        Trajectory
            Each ``(6, *np.shape(t))``: right hip, knee, ankle, left hip, knee, ankle.
        """
        right, left = self.joints(t, "right", trunk), self.joints(t, "left", trunk)
        return Trajectory(*(np.concatenate([r, lft]) for r, lft in zip(right, left, strict=True)))


def builtin_segment_reference() -> SegmentReference:
    """Winter's (2009) stride as absolute segment angles (9 harmonics), without data files.

    Returns
    -------
    SegmentReference
        Period 0.9867 s, right toe off 60.9 %, left half a cycle later, trunk-independent legs,
        foot offset −149.5° (module docstring).
    """
    from sagittal.reference import _winter_segment_fourier as g  # generated; imported late

    series = FourierSeries(g.PERIOD_S, np.array(g.OFFSET), np.array(g.COSINE), np.array(g.SINE),
                           tuple(g.SIGNALS))
    hat = FourierSeries(g.PERIOD_S, np.array(g.HAT_COM_OFFSET), np.array(g.HAT_COM_COSINE),
                        np.array(g.HAT_COM_SINE), tuple(g.HAT_COM_SIGNALS))
    body = FourierSeries(g.PERIOD_S, np.array(g.BODY_COM_OFFSET), np.array(g.BODY_COM_COSINE),
                         np.array(g.BODY_COM_SINE), tuple(g.HAT_COM_SIGNALS))
    return SegmentReference(series, WINTER_SPEED_M_S, WINTER_STRIDE_LENGTH_M, g.RIGHT_TOE_OFF_FRACTION,
                            g.CITATION, g.FOOT_OFFSET_RAD, 0.5, hat, g.HAT_COM_SPEED_M_S, body,
                            tuple(g.COP_FROM_ANKLE))


def fit_winter_segments(data_dir: str | os.PathLike[str] | None = None,
                        harmonics: int = BUILTIN_HARMONICS) -> tuple[FourierSeries, float, float]:
    """Fit Winter's right thigh, shank and foot line angles (Table A.3, frames 28 … 96).

    Parameters
    ----------
    data_dir : path, optional
        Winter's folder (default :func:`~sagittal.reference.gait.default_winter_dir`).
    harmonics : int
        H (default 9, as the built-in joint-angle reference).

    Returns
    -------
    series : FourierSeries
        Rows :data:`SEGMENT_NAMES` [rad], t = 0 at HCR frame 28, T = 69 × 0.0143 s.
    right_toe_off_fraction : float
        (TOR frame − 28) / 69.
    foot_offset_rad : float
        −(mean A.3 foot angle over the right-stance frames with |ω_foot| < 0.5 rad/s) [rad].

    Raises
    ------
    DataFileError
        Missing or malformed files, or not the expected events.
    """
    winter = load_winter_angles(data_dir)
    folder = Path(data_dir) if data_dir is not None else default_winter_dir()
    table = _read_a3(folder / A3_FILE)
    events = str(folder / "winter2009_events.csv")
    first, last = WINTER_STRIDE_FRAMES
    toe_offs = [f for f in winter.toe_off_frames if first < f < last]
    if first not in winter.heel_strike_frames or last not in winter.heel_strike_frames or len(toe_offs) != 1:
        raise DataFileError(events, f"expected HCR at frames {first}, {last} and one TOR between, found "
                            f"HCR {winter.heel_strike_frames}, TOR {winter.toe_off_frames}", column="event")
    frames = table["frame"].astype(int)
    stride = (frames >= first) & (frames < last)
    angles = np.array([lab_to_model_segment_angle(np.unwrap(np.radians(table[f"{name}_angle_deg"])), seg)
                       for name, seg in (("thigh", "thigh"), ("leg", "shank"), ("foot", "foot"))])
    angles = np.unwrap(angles, axis=1)
    still = np.abs(table["foot_omega_rad_s"]) < FLAT_FOOT_OMEGA_RAD_S
    flat = (frames >= first) & (frames < toe_offs[0]) & still
    if not np.any(flat) or np.count_nonzero(stride) != last - first:
        raise DataFileError(str(folder / A3_FILE), f"expected frames {first} … {last - 1} and a right-stance "
                            "frame with the foot still", column="frame")
    offset = -float(np.mean(angles[2, flat]))
    time_s = (frames[stride] - first) * WINTER_FRAME_INTERVAL_S
    period_s = (last - first) * WINTER_FRAME_INTERVAL_S
    series = FourierSeries.fit(time_s, angles[:, stride], period_s, harmonics, names=SEGMENT_NAMES)
    return series, (toe_offs[0] - first) / (last - first), offset


def _joint_fourier_fit(time_s: FloatArray, columns: tuple[FloatArray, FloatArray, FloatArray],
                       period_s: float, harmonics: int) -> FloatArray:
    """[c₀, a₁ … a_H, b₁ … b_H] of one signal fitted to its position, velocity and acceleration
    columns at once (each row scaled by :data:`HAT_COM_FIT_SCALES`), so the series' derivatives
    follow the table's filtered rates rather than the 1 mm rounding of its positions."""
    w = 2.0 * np.pi * np.arange(1, harmonics + 1) / period_s
    phase = np.outer(time_s, w)
    c, s = np.cos(phase), np.sin(phase)
    one, zero = np.ones((time_s.size, 1)), np.zeros((time_s.size, 1))
    blocks = (np.hstack([one, c, s]), np.hstack([zero, -s * w, c * w]),
              np.hstack([zero, -c * w**2, -s * w**2]))
    a = np.vstack([b / k for b, k in zip(blocks, HAT_COM_FIT_SCALES, strict=True)])
    rhs = np.concatenate([v / k for v, k in zip(columns, HAT_COM_FIT_SCALES, strict=True)])
    return np.asarray(np.linalg.lstsq(a, rhs, rcond=None)[0])


#: Winter's segments whose COM Table A.3 gives (right side; ``half_hat`` is half the HAT).
_COM_SEGMENTS = ("foot", "leg", "thigh", "half_hat")
#: The subject's segment masses (PROVENANCE: Winter's Table 4.1 fractions of 56.7 kg).
SUBJECT_FILE = "winter2009_subject_segment_parameters.csv"


def _com_columns(prefix: str) -> tuple[str, ...]:
    return tuple(f"{prefix}_com_{c}" for c in ("x_m", "vx_m_s", "ax_m_s2", "y_m", "vy_m_s", "ay_m_s2"))


def _fit_winter_coms(data_dir: str | os.PathLike[str] | None, harmonics: int
                     ) -> tuple[dict[str, FloatArray], float, float]:
    """Joint fits (:func:`_joint_fourier_fit`) of each A.3 segment COM's (x − v·t, y): coefficient
    arrays (2, 1 + 2H) by segment, v from the ½HAT COM, and T."""
    folder = Path(data_dir) if data_dir is not None else default_winter_dir()
    path = folder / A3_FILE
    header, rows, _ = read_csv(path)
    columns = [c for seg in _COM_SEGMENTS for c in _com_columns(seg)]
    table = numeric_columns(path, header, rows, ("frame", *columns), exact_width=False)
    frames = table["frame"].astype(int)
    first, last = WINTER_STRIDE_FRAMES
    stride = (frames >= first) & (frames < last)
    if np.count_nonzero(stride) != last - first or np.count_nonzero(frames == last) != 1:
        raise DataFileError(str(path), f"expected frames {first} … {last}", column="frame")
    period_s = (last - first) * WINTER_FRAME_INTERVAL_S
    x = table["half_hat_com_x_m"]
    speed = float((x[frames == last][0] - x[frames == first][0]) / period_s)
    time_s = (frames[stride] - first) * WINTER_FRAME_INTERVAL_S
    out = {}
    for seg in _COM_SEGMENTS:
        px, vx, ax, py, vy, ay = (table[c][stride] for c in _com_columns(seg))
        out[seg] = np.array([
            _joint_fourier_fit(time_s, (px - speed * time_s, vx - speed, ax), period_s, harmonics),
            _joint_fourier_fit(time_s, (py, vy, ay), period_s, harmonics)])
    return out, speed, period_s


def _series(coef: FloatArray, period_s: float, harmonics: int) -> FourierSeries:
    return FourierSeries(period_s, coef[:, 0], coef[:, 1:harmonics + 1].T, coef[:, harmonics + 1:].T,
                         HAT_COM_NAMES)


def fit_winter_hat_com(data_dir: str | os.PathLike[str] | None = None,
                       harmonics: int = BUILTIN_HARMONICS) -> tuple[FourierSeries, float]:
    """Fit Winter's ½HAT centre-of-mass path (Table A.3, frames 28 … 96) as a periodic series.

    The mean speed v is the x advance from HCR frame 28 to HCR frame 97 over T; x − v·t and y are
    each fitted (H harmonics) to their position, velocity and acceleration columns jointly
    (:data:`HAT_COM_FIT_SCALES`), so x, ẋ, ẍ, y, ẏ, ÿ are exact derivatives of one periodic series.

    Returns
    -------
    series : FourierSeries
        Rows :data:`HAT_COM_NAMES` [m], t = 0 at HCR frame 28.
    speed_m_s : float
        v [m/s].

    Raises
    ------
    DataFileError
        Missing or malformed file.
    """
    coms, speed, period_s = _fit_winter_coms(data_dir, harmonics)
    return _series(coms["half_hat"], period_s, harmonics), speed


def fit_winter_body_com(data_dir: str | os.PathLike[str] | None = None,
                        harmonics: int = BUILTIN_HARMONICS) -> tuple[FourierSeries, float]:
    """Winter's whole-body centre-of-mass path: the mass-weighted sum of the A.3 COMs.

    Each right segment (foot, leg, thigh) and the ½HAT is fitted as :func:`fit_winter_hat_com`;
    the left side (leg and ½HAT) is the right one half a cycle later (harmonic k times (−1)^k:
    odd harmonics cancel); weights are the subject's mass fractions (:data:`SUBJECT_FILE`,
    summing to 1 over both sides). The ½HAT is treated as a right-side segment (Winter derives
    it from the right greater trochanter and rib cage markers): its odd harmonics (a 3rd
    harmonic of 6 mm in y, 2.4 m/s² in ÿ), which the symmetric left side cannot produce, cancel.
    Measured against the plate over right single support: vertical correlation 0.96 with the
    symmetric ½HAT, 0.76 with twice the right ½HAT.

    Returns
    -------
    series : FourierSeries
        Rows :data:`HAT_COM_NAMES` (x − v·t, y) [m].
    speed_m_s : float
        v [m/s] (the ½HAT's).
    """
    folder = Path(data_dir) if data_dir is not None else default_winter_dir()
    path = folder / SUBJECT_FILE
    header, rows, _ = read_csv(path)
    if "segment" not in header or "mass_fraction" not in header:
        raise DataFileError(str(path), "expected columns segment, mass_fraction", column="segment")
    fraction = {r[header.index("segment")]: float(r[header.index("mass_fraction")]) for r in rows}
    if any(seg not in fraction for seg in _COM_SEGMENTS):
        raise DataFileError(str(path), f"expected segments {_COM_SEGMENTS}", column="segment")
    coms, speed, period_s = _fit_winter_coms(data_dir, harmonics)
    alternate = (-1.0) ** np.arange(1, harmonics + 1)
    sign = np.concatenate([[1.0], alternate, alternate])  # the half-cycle shift of [c₀, a_k, b_k]
    total = sum(fraction[seg] * coms[seg] * (1.0 + sign) for seg in _COM_SEGMENTS)
    weight = 2.0 * sum(fraction.values())
    if not math.isclose(weight, 1.0, abs_tol=1e-3):
        raise DataFileError(str(path), f"mass fractions sum to {weight / 2:.4f} per side, expected 0.5",
                            column="mass_fraction")
    return _series(np.asarray(total) / weight, period_s, harmonics), speed


def fit_winter_cop_from_ankle(data_dir: str | os.PathLike[str] | None = None,
                              degree: int = COP_POLYNOMIAL_DEGREE) -> FloatArray:
    """Winter's centre of pressure ahead of his ankle over the right stance, as a polynomial.

    The Table A.5 centre of pressure minus the Table A.2 lateral malleolus x at the loaded right
    stance frames 28 … 69 (:data:`COP_STANCE_FRAMES`), against the stance fraction
    s = (frame − 28) / (70 − 28), fitted by least squares (``numpy.polynomial``). It runs from
    2.7 cm behind the ankle at heel strike to 12.8 cm ahead at 80 % of the stance, then back to
    2.4 cm ahead as the load leaves the foot.

    Returns
    -------
    ndarray, shape (degree + 1,)
        Coefficients, increasing powers of s [m].

    Raises
    ------
    DataFileError
        Missing or malformed files, or a stance frame without a centre of pressure.
    """
    folder = Path(data_dir) if data_dir is not None else default_winter_dir()
    plate = load_winter_force_plate(folder)
    path = folder / A2_FILE
    header, rows, _ = read_csv(path)
    markers = numeric_columns(path, header, rows, ("frame", "ankle_lateral_malleolus_x_m"), exact_width=False)
    first, toe_off = COP_STANCE_FRAMES
    frames = np.arange(first, toe_off)
    ankle = dict(zip(markers["frame"].astype(int), markers["ankle_lateral_malleolus_x_m"], strict=True))
    cop = dict(zip(plate.frame.astype(int), plate.cop_x_m, strict=True))
    for f in frames:
        if f not in ankle or f not in cop or not math.isfinite(cop[f]):
            raise DataFileError(str(path if f not in ankle else plate.source),
                                f"no {'ankle marker' if f not in ankle else 'centre of pressure'} "
                                f"at stance frame {f}", column="frame")
    ahead = np.array([cop[f] - ankle[f] for f in frames])
    s = (frames - first) / (toe_off - first)
    return np.asarray(np.polynomial.polynomial.polyfit(s, ahead, degree))


def _read_a3(path: Path) -> dict[str, FloatArray]:
    """The columns of Table A.3 this fit needs, as floats (checked: present, finite)."""
    header, rows, _ = read_csv(path)
    return numeric_columns(path, header, rows, _A3_COLUMNS, exact_width=False)


def _string_literal(text: str, width: int = 90) -> str:
    chunks = []
    while len(text) > width:
        cut = text.rfind(" ", 0, width) + 1 or width
        chunks.append(text[:cut])
        text = text[cut:]
    chunks.append(text)
    return "(\n" + "".join(f"    {chunk!r}\n" for chunk in chunks) + ")"


def _tuple(values: npt.ArrayLike) -> str:
    return "(" + ", ".join(repr(float(v)) for v in np.ravel(values)) + ",)"


def generate_segment_module(series: FourierSeries, right_toe_off_fraction: float,
                            foot_offset_rad: float, hat_com: FourierSeries, hat_com_speed_m_s: float,
                            body_com: FourierSeries, cop_from_ankle: FloatArray) -> str:
    """Source text of :mod:`sagittal.reference._winter_segment_fourier` (floats by ``repr``).

    Parameters
    ----------
    series, right_toe_off_fraction, foot_offset_rad
        As returned by :func:`fit_winter_segments`.
    hat_com, hat_com_speed_m_s
        As returned by :func:`fit_winter_hat_com`.
    body_com
        As returned by :func:`fit_winter_body_com`.
    cop_from_ankle
        As returned by :func:`fit_winter_cop_from_ankle`.

    Returns
    -------
    str
    """
    return (_segment_module_head(series, right_toe_off_fraction, foot_offset_rad)
            + _segment_module_paths(hat_com, hat_com_speed_m_s, body_com, cop_from_ankle))


def _segment_module_head(series: FourierSeries, right_toe_off_fraction: float, foot_offset_rad: float) -> str:
    """The generated module's docstring, constants and segment-angle series."""
    rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(series.cosine))
    sine_rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(series.sine))
    source = textwrap.fill(f"Source: {CITATION}.", width=100, break_on_hyphens=False)
    return f'''"""GENERATED by scripts/fit_segment_reference.py from ../shared/data/winter2009: do not edit.

{source}

phi(t) = OFFSET + sum_k COSINE[k-1] cos(2 pi k t / PERIOD_S) + SINE[k-1] sin(2 pi k t / PERIOD_S),
k = 1 ... {series.n_harmonics}; t [s] from right heel contact; phi [rad], rows as SIGNALS: the model's
absolute thigh and shank angles (CCW from the downward vertical) and the A.3 foot line's angle from
+x; the sole's angle is foot_line + FOOT_OFFSET_RAD. Right side only (the data hold no left leg).
"""

CITATION = {_string_literal(CITATION)}
SIGNALS = {tuple(series.names)!r}
FRAME_INTERVAL_S = {WINTER_FRAME_INTERVAL_S!r}
STRIDE_FRAMES = {WINTER_STRIDE_FRAMES!r}
PERIOD_S = {series.period_s!r}
RIGHT_TOE_OFF_FRACTION = {float(right_toe_off_fraction)!r}
FOOT_OFFSET_RAD = {float(foot_offset_rad)!r}
HARMONICS = {series.n_harmonics}

OFFSET = {_tuple(series.offset)}

COSINE = (
{rows},
)

SINE = (
{sine_rows},
)

'''


def _segment_module_paths(hat_com: FourierSeries, hat_com_speed_m_s: float, body_com: FourierSeries,
                          cop_from_ankle: FloatArray) -> str:
    """The generated module's centre-of-mass paths and centre of pressure."""
    hat_rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(hat_com.cosine))
    hat_sine_rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(hat_com.sine))
    body_rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(body_com.cosine))
    body_sine_rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(body_com.sine))
    cop_rows = "\n".join(f"    {float(c)!r}," for c in np.ravel(cop_from_ankle))
    return f'''# The ½HAT centre of mass (Table A.3): x = HAT_COM_SPEED_M_S * t + series row 0, y = row 1 [m],
# fitted jointly to the position, velocity and acceleration columns (fit_winter_hat_com).
HAT_COM_SIGNALS = {tuple(hat_com.names)!r}
HAT_COM_SPEED_M_S = {float(hat_com_speed_m_s)!r}
HAT_COM_OFFSET = {_tuple(hat_com.offset)}

HAT_COM_COSINE = (
{hat_rows},
)

HAT_COM_SINE = (
{hat_sine_rows},
)

# The whole-body centre of mass (fit_winter_body_com), rows and speed as HAT_COM.
BODY_COM_OFFSET = {_tuple(body_com.offset)}

BODY_COM_COSINE = (
{body_rows},
)

BODY_COM_SINE = (
{body_sine_rows},
)

# Winter's centre of pressure ahead of the ankle [m] over the right stance (Tables A.5, A.2):
# sum_k COP_FROM_ANKLE[k] s**k, s = stance fraction (heel strike 0, toe off 1).
COP_FROM_ANKLE = (
{cop_rows}
)
'''
