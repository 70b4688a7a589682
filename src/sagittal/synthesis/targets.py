"""What the synthesised gait tracks: Winter's (2009) legs and ground forces on a time grid.

* Joint angles: the built-in A.3 segment reference
  (:func:`~sagittal.reference.segment_reference.builtin_segment_reference`: the legs' absolute
  segment angles, so the legs move in space as Winter's whatever the model's trunk does),
  converted to the full model's hip, knee and ankle coordinates with the trunk upright
  (:meth:`~sagittal.reference.segment_reference.SegmentReference.full_joints`).
* Ground forces: Winter's force plate (Table A.5, right foot,
  :func:`~sagittal.reference.force_plate.load_winter_force_plate`) over his first HCR → HCR
  stride, linearly interpolated, in body weights; the left foot's is the right's half a stride
  later (the gait taken as symmetric, as :meth:`~sagittal.reference.force_plate.ForcePlate.
  both_feet_bw` does for the total).
* Trunk (``trunk="winter"``): Winter's ½HAT line (Table A.3, greater trochanter → rib cage) as
  the model's trunk angle (:func:`~sagittal.reference.joint_mapping.lab_to_model_segment_angle`),
  its half-stride-periodic part ½(φ(s) + φ(s + ½)) over his stride (s the cycle fraction): a
  mirrored half stride repeats its trunk motion every half stride, and the once-per-stride part
  (−11° … +8°, right-side markers; most likely the pelvis turning, PROVENANCE §4) is not a
  motion a symmetric gait can have. The legs' targets are then ``hip = φ_thigh − θ_trunk``
  (the legs in space stay Winter's); ``trunk="upright"`` holds θ_trunk = 0.
* Joint moments: the project's bottom-up moments of Winter's right leg
  (:func:`~sagittal.inverse.human.winter_joint_moments`, his plate and centre of pressure) over
  his stride, in the model's torque signs per kg (clinical sign undone), linearly interpolated in
  the cycle fraction; the left leg's are the right's half a stride later.
* Speed: at another speed V than Winter's V_w = L_w / T_w (stride 1.414 m, period 0.9867 s,
  1.433 m/s) the stride length and the period scale as L = L_w (V/V_w)^½, T = L / V (cadence and
  step length both ∝ √V, a common human scaling); the tracked curves are Winter's on the
  normalised cycle (time scaled by T/T_w), the events at his fractions of the cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError
from sagittal.inverse.human import (
    CLINICAL_SIGN,
    HumanJointMoments,
    load_winter_kinematics,
    winter_joint_moments,
)
from sagittal.reference.force_plate import ForcePlate, load_winter_force_plate
from sagittal.reference.joint_mapping import lab_to_model_segment_angle
from sagittal.reference.segment_reference import SegmentReference, builtin_segment_reference

__all__ = ["SPEED_RANGE_M_S", "TRUNK_SETTINGS", "GaitTiming", "WinterTargets", "gait_timing",
           "human_moments", "winter_plate", "winter_targets", "winter_trunk"]

#: The trunk the gait tracks: upright (the paper's controller regulates it to 0) or Winter's.
TRUNK_SETTINGS = ("upright", "winter")

#: Speeds the scaling of :func:`gait_timing` is offered for [m/s] (a human walking range).
SPEED_RANGE_M_S = (0.5, 2.2)


@dataclass(frozen=True)
class GaitTiming:
    """A stride's size and events at one speed.

    Attributes
    ----------
    speed_m_s, stride_length_m, period_s : float
        V = L / T [m/s], L [m], T [s].
    double_support_s : float
        Right heel strike → left toe off [s] (Winter's fraction of the cycle times T).
    """

    speed_m_s: float
    stride_length_m: float
    period_s: float
    double_support_s: float

    @property
    def half_period_s(self) -> float:
        """Right heel strike → left heel strike [s]."""
        return 0.5 * self.period_s

    @property
    def single_support_s(self) -> float:
        """Left toe off → left heel strike [s]."""
        return self.half_period_s - self.double_support_s


def _reference() -> SegmentReference:
    return builtin_segment_reference()


def winter_speed_m_s() -> float:
    """Winter's stride length over his period [m/s]."""
    ref = _reference()
    return ref.stride_length_m / ref.period_s


def gait_timing(speed_m_s: float | None = None) -> GaitTiming:
    """The stride at ``speed_m_s`` (default Winter's, L_w / T_w); see the module docstring.

    Raises
    ------
    ParameterError
        A speed that is not a number within :data:`SPEED_RANGE_M_S`.
    """
    ref = _reference()
    v_w = ref.stride_length_m / ref.period_s
    v = v_w if speed_m_s is None else speed_m_s
    lo, hi = SPEED_RANGE_M_S
    if isinstance(v, bool) or not isinstance(v, int | float) or not (math.isfinite(v) and lo <= v <= hi):
        raise ParameterError("speed", speed_m_s, f"a walking speed in [{lo}, {hi}] m/s")
    length = ref.stride_length_m * math.sqrt(v / v_w)
    period = length / v
    ds = (ref.right_toe_off_fraction - ref.left_phase_shift) * period
    return GaitTiming(float(v), length, period, ds)


@dataclass(frozen=True)
class WinterTargets:
    """Winter's gait on a time grid of one half stride (t = 0 at right heel strike).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    joints : ndarray, shape (6, n)
        Right hip, knee, ankle, left hip, knee, ankle: ``q[3:9]`` of the full model [rad].
    forces_bw : ndarray, shape (2, 2, n)
        [foot (right, left), component (x, y)] ground force on each foot [BW].
    trunk : ndarray, shape (n,)
        The trunk angle tracked, ``q[2]`` [rad] (0 when upright).
    moments_Nm_per_kg : ndarray, shape (6, n)
        The human's joint moments as the model's torques ``tau[0:6]`` (right hip, knee, ankle,
        left hip, knee, ankle) per kg of body mass [N·m/kg].
    """

    time_s: FloatArray
    joints: FloatArray
    forces_bw: FloatArray
    trunk: FloatArray
    moments_Nm_per_kg: FloatArray


@lru_cache(maxsize=1)
def winter_plate() -> ForcePlate:
    """Winter's force-plate record (:func:`~sagittal.reference.force_plate.load_winter_force_plate`),
    loaded once and shared by the targets, the evaluation and the figures."""
    return load_winter_force_plate()


def right_foot_force_bw(plate: ForcePlate, cycle_fraction: npt.ArrayLike) -> FloatArray:
    """Winter's right-foot force (x, y) [BW] at fractions of his first HCR → HCR stride, (2, n)."""
    hcr = plate.event_times("HCR")
    period = float(hcr[1] - hcr[0])
    rel = plate.time_s - hcr[0]
    stride = (rel >= -1e-9) & (rel < period - 1e-9)
    knots = np.r_[rel[stride], period] / period
    s = np.mod(np.asarray(cycle_fraction, dtype=float), 1.0)
    return np.stack([np.interp(s, knots, np.r_[f[stride], f[stride][0]])
                     for f in (plate.horizontal_bw, plate.vertical_bw)])


@lru_cache(maxsize=1)
def human_moment_data() -> HumanJointMoments:
    """The project's bottom-up moments of Winter's right leg (cached)."""
    return winter_joint_moments()


@lru_cache(maxsize=1)
def _stride_curves() -> tuple[FloatArray, FloatArray, FloatArray]:
    """Knots s ∈ [0, 1] of Winter's stride, his ½HAT angle as the model's trunk [rad] and the
    right leg's moments in model signs per kg (3, knots), both closed periodically at s = 1."""
    human = human_moment_data()
    stride = human.stride_mask() & human.grf_known & (human.gait_cycle_pct < 100.0 - 1e-9)
    hat = lab_to_model_segment_angle(load_winter_kinematics().segment("half_hat").angle_rad, "trunk")[stride]
    moments = np.asarray(CLINICAL_SIGN)[:, None] * human.clinical_Nm_per_kg[:, stride]
    return (np.r_[human.gait_cycle_pct[stride] / 100.0, 1.0], np.r_[hat, hat[0]],
            np.hstack([moments, moments[:, :1]]))


def _periodic(knots: FloatArray, y: FloatArray, s: FloatArray) -> FloatArray:
    return np.asarray(np.interp(np.mod(s, 1.0), knots, y))


def winter_trunk(cycle_fraction: npt.ArrayLike) -> FloatArray:
    """Winter's trunk as the model's ``q[2]`` [rad] at fractions of the cycle: ½(φ(s) + φ(s + ½))
    of his ½HAT angle φ (module docstring)."""
    knots, hat, _ = _stride_curves()
    s = np.asarray(cycle_fraction, dtype=float)
    return 0.5 * (_periodic(knots, hat, s) + _periodic(knots, hat, s + 0.5))


def human_moments(cycle_fraction: npt.ArrayLike) -> FloatArray:
    """The human's moments as the model's ``tau[0:6]`` per kg [N·m/kg], (6, n), at fractions of
    the cycle from right heel strike (the left leg half a cycle later)."""
    knots, _, moments = _stride_curves()
    s = np.asarray(cycle_fraction, dtype=float)
    return np.stack([_periodic(knots, m, s + shift) for shift in (0.0, 0.5) for m in moments])


def winter_targets(timing: GaitTiming, time_s: npt.ArrayLike, trunk: str = "upright") -> WinterTargets:
    """Winter's joint angles, per-foot ground forces, trunk and joint moments at times ``time_s``
    of a stride at ``timing`` (time scaled to his cycle).

    Parameters
    ----------
    timing : GaitTiming
    time_s : array_like, shape (n,)
        [s] from right heel strike.
    trunk : {"upright", "winter"}
        The trunk tracked (:data:`TRUNK_SETTINGS`, module docstring); the hips follow it.
    """
    if trunk not in TRUNK_SETTINGS:
        raise ParameterError("trunk", trunk, f"one of {', '.join(TRUNK_SETTINGS)}")
    ref = _reference()
    t = np.asarray(time_s, dtype=float)
    fraction = t / timing.period_s
    theta = winter_trunk(fraction) if trunk == "winter" else np.zeros(t.shape)
    zero = np.zeros(t.shape)
    joints = np.asarray(ref.full_joints(fraction * ref.period_s, (theta, zero, zero))[0], dtype=float)
    plate = winter_plate()
    right = right_foot_force_bw(plate, fraction)
    left = right_foot_force_bw(plate, fraction + ref.left_phase_shift)
    return WinterTargets(t, joints, np.stack([right, left]), theta, human_moments(fraction))
