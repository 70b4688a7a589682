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
from sagittal.reference.force_plate import ForcePlate, load_winter_force_plate
from sagittal.reference.segment_reference import SegmentReference, builtin_segment_reference

__all__ = ["SPEED_RANGE_M_S", "GaitTiming", "WinterTargets", "gait_timing", "winter_targets"]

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
    """

    time_s: FloatArray
    joints: FloatArray
    forces_bw: FloatArray


@lru_cache(maxsize=1)
def _plate() -> ForcePlate:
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


def winter_targets(timing: GaitTiming, time_s: npt.ArrayLike) -> WinterTargets:
    """Winter's joint angles and per-foot ground forces at times ``time_s`` of a stride at
    ``timing`` (time scaled to his cycle).

    Parameters
    ----------
    timing : GaitTiming
    time_s : array_like, shape (n,)
        [s] from right heel strike.
    """
    ref = _reference()
    t = np.asarray(time_s, dtype=float)
    fraction = t / timing.period_s
    joints = np.asarray(ref.full_joints(fraction * ref.period_s)[0], dtype=float)
    plate = _plate()
    right = right_foot_force_bw(plate, fraction)
    left = right_foot_force_bw(plate, fraction + ref.left_phase_shift)
    return WinterTargets(t, joints, np.stack([right, left]))
