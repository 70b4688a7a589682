"""Clinical joint angles ↔ the full model's joint coordinates (paper §2.2.1, Fig. 9 → Fig. 6).

The paper's Fig. 9 gives hip, knee and ankle angles with "positive angles denote
flexion/dorsiflexion". The full model (``docs/conventions.md``) measures every angle CCW, the
walker seen from its right side walking left to right, and a joint angle is the child segment's
absolute angle minus the parent's. So, per leg::

    model hip   q_hip   = + hip flexion
    model knee  q_knee  = − knee flexion          (knee flexion turns the shank CW relative to the thigh)
    model ankle q_ankle = + ankle dorsiflexion + δ

Velocities and accelerations map with the same signs and no offset (call the functions with
``ankle_offset_rad=0``, the default).

The ankle offset δ
------------------
A clinical ankle angle is zero when the foot's reference line is perpendicular to the shank's.
The model's ankle is zero when the **sole is flat** with the shank vertical (foot angle 0 =
foot flat on level ground, pointing forward). The two agree when the clinical foot line is
parallel to the sole, as in OpenSim models and in marker sets calibrated on a standing trial:
there δ = 0, the default here.

Winter's (2009) A.4 ankle angle is ``θ(heel→MT5) − θ(malleolus→fibula head) + 90°`` (PROVENANCE
§4): its foot line runs from the heel marker to the 5th-metatarsal marker, and the heel marker
sits about 1 cm higher than MT5 on the flat foot, so that line points 3.6° below the sole.
:data:`WINTER_ANKLE_OFFSET_RAD` = +3.6° is that tilt, measured where the foot lies flat and still:
the stance frames 37–43 with |ω_foot| < 0.5 rad/s (Table A.3), over which the model foot angle
built from A.4 and the ½HAT angle is −3.59° ± 0.04° without the offset. With δ = 3.6° the model
foot is flat (within 0.1°) in mid-stance; without it the robot would stand on its toes by 3.6°.

From Winter's segment angles (Table A.3) to the model's absolute segment angles
-------------------------------------------------------------------------------
Winter gives each segment's angle θ from +x, CCW, of the line **from the distal to the
proximal** marker. The model's absolute angles (``FullModel.segment_angles``) are CCW rotations
from each segment's neutral direction: **up** for the trunk (hip → shoulder), **down** for the
thigh and shank (proximal → distal), **forward** for the foot (heel → toe). Hence
(:func:`lab_to_model_segment_angle`):

* trunk: the ½HAT line hip → rib cage points up at θ = 90° when upright → ``φ = θ − 90°``
  (+ = leaning back);
* thigh, shank: the model's line runs proximal → distal, the opposite of Winter's line, at
  θ + 180°; the downward vertical is at 270°, so ``φ = θ + 180° − 270° = θ − 90°`` (+ = the
  distal end forward, e.g. thigh flexed);
* foot: the model's line runs heel → toe along the sole, horizontal at rest → ``φ = θ_sole``.

Then the model's joint angles are differences of these: hip = φ_thigh − φ_trunk = θ_thigh −
θ_HAT = Winter's hip flexion, knee = φ_shank − φ_thigh = θ_shank − θ_thigh = −(Winter's knee
flexion), ankle = φ_foot − φ_shank = θ_sole − θ_shank + 90° = Winter's dorsiflexion + δ.

**Winter's shank line.** Winter's knee and ankle angles use the line malleolus → **fibula head**,
while his A.3 "leg" segment uses malleolus → lateral femoral epicondyle (the knee marker). The
two lines differ by −2.1° … +6.8° over the recording (PROVENANCE §4: "reaches 6.9°"), nearly
linearly in knee flexion (0.13 × flexion − 2.1°), because the epicondyle marker is on the femur
and moves about the tibia as the knee bends. Both Winter's knee and ankle use the same fibula
line, so the chain trunk → thigh → shank → foot built from A.4 is consistent and puts the foot
where Winter's foot line is; only the shank in between follows the fibula line and not A.3's.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError

__all__ = [
    "CLINICAL_TO_MODEL_SIGNS",
    "WINTER_ANKLE_OFFSET_RAD",
    "clinical_to_full_joints",
    "full_joints_to_clinical",
    "lab_to_model_segment_angle",
]

#: Model joint coordinate = sign × clinical angle (+ offset), for (hip, knee, ankle).
CLINICAL_TO_MODEL_SIGNS = (1.0, -1.0, 1.0)

#: The ankle offset δ for Winter's (2009) A.4 ankle angle [rad]: +3.6°, the tilt of his
#: heel → MT5 foot line below the sole (see the module docstring for how it was measured).
WINTER_ANKLE_OFFSET_RAD = math.radians(3.6)

_SEGMENTS = ("trunk", "thigh", "shank", "foot")


def _offset(ankle_offset_rad: float) -> float:
    if isinstance(ankle_offset_rad, bool) or not isinstance(ankle_offset_rad, int | float) \
            or not math.isfinite(ankle_offset_rad):
        raise ParameterError("ankle_offset_rad", ankle_offset_rad, "a finite angle [rad]")
    return float(ankle_offset_rad)


def clinical_to_full_joints(hip_flexion: npt.ArrayLike, knee_flexion: npt.ArrayLike,
                            ankle_dorsiflexion: npt.ArrayLike, *, ankle_offset_rad: float = 0.0
                            ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Clinical angles of one leg → the full model's (hip, knee, ankle) joint coordinates.

    Parameters
    ----------
    hip_flexion, knee_flexion, ankle_dorsiflexion : array_like, same shape
        Clinical angles [rad] (+ = flexion, flexion, dorsiflexion), or their rates [rad/s, rad/s²].
    ankle_offset_rad : float
        δ added to the ankle [rad]: 0 (default) when the clinical ankle is 0 with the sole flat
        and the shank vertical, :data:`WINTER_ANKLE_OFFSET_RAD` for Winter's (2009) A.4 angles.
        Use 0 for rates.

    Returns
    -------
    hip, knee, ankle : arrays of the input shape
        ``hip = hip_flexion``, ``knee = −knee_flexion``, ``ankle = ankle_dorsiflexion + δ`` [rad]:
        the values of ``FullCoordinate.RIGHT_HIP … RIGHT_ANKLE`` (or the left ones).
    """
    delta = _offset(ankle_offset_rad)
    hip = np.array(hip_flexion, dtype=float)
    knee = -np.asarray(knee_flexion, dtype=float)
    ankle = np.asarray(ankle_dorsiflexion, dtype=float) + delta
    if not hip.shape == knee.shape == ankle.shape:
        raise ParameterError("hip_flexion, knee_flexion, ankle_dorsiflexion",
                             f"<shapes {hip.shape}, {knee.shape}, {ankle.shape}>", "arrays of one shape")
    return hip, knee, ankle


def full_joints_to_clinical(hip: npt.ArrayLike, knee: npt.ArrayLike, ankle: npt.ArrayLike, *,
                            ankle_offset_rad: float = 0.0) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The inverse of :func:`clinical_to_full_joints`.

    Returns
    -------
    hip_flexion, knee_flexion, ankle_dorsiflexion : arrays of the input shape
        ``hip``, ``−knee``, ``ankle − δ`` [rad].
    """
    delta = _offset(ankle_offset_rad)
    hip_flexion = np.array(hip, dtype=float)
    knee_flexion = -np.asarray(knee, dtype=float)
    dorsiflexion = np.asarray(ankle, dtype=float) - delta
    if not hip_flexion.shape == knee_flexion.shape == dorsiflexion.shape:
        raise ParameterError("hip, knee, ankle", f"<shapes {hip_flexion.shape}, {knee_flexion.shape}, "
                             f"{dorsiflexion.shape}>", "arrays of one shape")
    return hip_flexion, knee_flexion, dorsiflexion


def lab_to_model_segment_angle(theta_rad: npt.ArrayLike, segment: str) -> FloatArray:
    """A segment line's angle from +x (Winter's A.3 convention) → the model's absolute angle.

    Parameters
    ----------
    theta_rad : array_like
        CCW angle from +x [rad] of: the line hip → shoulder (``"trunk"``, Winter's ½HAT); the line
        distal → proximal marker (``"thigh"``: knee → hip, ``"shank"``: ankle → knee, as Winter's
        A.3); the sole line heel → toe (``"foot"``).
    segment : {"trunk", "thigh", "shank", "foot"}

    Returns
    -------
    array
        The model's absolute segment angle [rad] (``FullModel.segment_angles`` convention:
        CCW from up for the trunk, from down for thigh and shank, from forward for the foot),
        wrapped to (−π, π]: θ − π/2 for trunk, thigh and shank, θ for the foot.
    """
    if segment not in _SEGMENTS:
        raise ParameterError("segment", segment, f"one of {', '.join(_SEGMENTS)}")
    theta = np.asarray(theta_rad, dtype=float)
    phi = theta if segment == "foot" else theta - 0.5 * math.pi
    return np.asarray(-np.remainder(-phi + math.pi, 2.0 * math.pi) + math.pi, dtype=float)
