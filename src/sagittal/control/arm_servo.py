"""The arms unmodelled by the walk's feedback design, held to the gait by their own joint servos.

The paper designs its controller with "the influence of the arms relative dynamics with respect to
the trunk ... neglected and considered as a disturbance whose effect has to be minimized by the
controller" (§2.2.4). With ``WalkConfig.arms = "unmodelled"`` (the paper's scenario):

* the scheduled controller's feedback design leaves the arms out: its single supports' designs
  hold the arm joints at their nominal angles (``arms=False`` of
  :func:`~sagittal.control.time_varying.time_varying_stance_channel`), as its double supports'
  leg channels do anyway; its nominal torques are still the inverse plant's along the whole gait,
  arms included;
* each arm joint gets, beside its nominal torque, an independent PD servo on its own measured
  angle and rate (the same delayed, noisy measurement) against the gait's: gains
  k_p = I ω², k_d = 2 I ω (critically damped at ω = 2π · :data:`ARM_SERVO_HZ`), I the joint's
  effective inertia 1 / (M⁻¹)_jj on the controller's model at the gait's first sample (the other
  coordinates free, as :func:`~sagittal.control.gain_design.bandwidth_weights` reads it). With
  the diagonal M_jj instead (the others held) the elbows, whose effective inertia is far smaller,
  loop well above ω and the 5 ms delay makes them diverge.

The arms' swing reacts on the trunk through the servos' errors, which the leg and trunk feedback
does not see coming: that is the disturbance. Measured on the paper's scenario (10 cycles, noise
seed 0, RMS from cycle 3): with the arms' servos at 4, 8 and 12 Hz, the worse ankle 1.60°, 1.41°,
and FAILED at 0.44 s (the 5 ms delay). The stiffer arms cost push robustness: of the 20 hip
pushes of ``sagittal sweep --example push`` (−6 … 9 N·s through the second cycle, 3 cycles), 17
survive with the servos at 4 Hz, 13 at 6 Hz and 12 at 8 Hz (18 with the arms modelled).
"""

from __future__ import annotations

import math

import numpy as np

from sagittal.conventions import FloatArray, FullJoint
from sagittal.model.planar import FullModel

__all__ = ["ARM_COORDINATES", "ARM_JOINTS", "ARM_SERVO_HZ", "arm_servo_gains"]

#: The arm joints' torque indices (shoulders and elbows) and their coordinates (joint j drives j + 3).
ARM_JOINTS = np.array([int(FullJoint.RIGHT_SHOULDER), int(FullJoint.RIGHT_ELBOW),
                       int(FullJoint.LEFT_SHOULDER), int(FullJoint.LEFT_ELBOW)])
ARM_COORDINATES = ARM_JOINTS + 3
#: The arm servos' bandwidth [Hz] (module docstring).
ARM_SERVO_HZ = 8.0


def arm_servo_gains(model: FullModel, q: FloatArray, bandwidth_hz: float = ARM_SERVO_HZ) -> FloatArray:
    """(k_p, k_d) of the four arm servos (module docstring), shape (2, 4) [N·m/rad, N·m·s/rad],
    on ``model`` at the configuration ``q`` (13,)."""
    mass = model.mass_matrix(np.ascontiguousarray(q, dtype=float))
    inertia = 1.0 / np.diag(np.linalg.inv(mass))[ARM_COORDINATES]
    w = 2.0 * math.pi * bandwidth_hz
    return np.array([inertia * w**2, 2.0 * inertia * w])
