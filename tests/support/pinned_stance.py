"""A single-support desired motion that a plant with a pinned (flat) stance foot can follow exactly.

The gait's desired motion (:func:`~sagittal.inverse.nominal_motion.nominal_motion`) lets the
stance foot roll and drift by millimetres; a plant whose stance foot is *pinned* flat on the
ground (:class:`~sagittal.model.contact.FootContact` ``"flat"``) cannot follow it exactly. This
module turns one single-support stretch of that motion into one it can: the stance foot flat and
fixed, the stance shank and thigh turning in space as in the given motion, the trunk, swing leg
and arms as given, and the base (hip x, y) from the chain above the fixed ankle::

    hip = ankle − L_shank·down(θ_shank) − L_thigh·down(θ_thigh),   down(θ) = (sin θ, −cos θ),

with exact rates and accelerations. The stance joints follow from the absolute angles:
ankle = θ_foot − θ_shank (θ_foot = 0, flat), knee = θ_shank − θ_thigh, hip = θ_thigh − θ_trunk.
With the foot pinned the full model is fully actuated (10 coordinates left, 10 torques), so any
such motion is consistent and its constrained inverse dynamics is unique: the exact-tracking
benchmark of the closed loop (issue 5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sagittal.conventions import FloatArray, FullCoordinate, FullSegment, Side
from sagittal.errors import ParameterError
from sagittal.inverse.nominal_motion import NominalMotion
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel

__all__ = ["PinnedStanceMotion", "pinned_stance_motion"]

_FIRST_JOINT = {"right": FullCoordinate.RIGHT_HIP, "left": FullCoordinate.LEFT_HIP}
_SEGMENTS = {"right": (FullSegment.RIGHT_THIGH, FullSegment.RIGHT_SHANK),
             "left": (FullSegment.LEFT_THIGH, FullSegment.LEFT_SHANK)}


@dataclass(frozen=True)
class PinnedStanceMotion:
    """A desired motion over one single support with the stance foot pinned flat.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    q, qd, qdd : ndarray, shape (13, n)
        Coordinates, rates, accelerations [m, rad; m/s, rad/s; m/s², rad/s²].
    contact : FootContact
        The pinned stance foot (``"flat"``, reference (ankle x, ankle y, 0)).
    """

    time_s: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    contact: FootContact

    def __len__(self) -> int:
        return int(self.time_s.size)

    def state(self, i: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(q, q̇, q̈) at sample i, each (13,), contiguous."""
        return (np.ascontiguousarray(self.q[:, i]), np.ascontiguousarray(self.qd[:, i]),
                np.ascontiguousarray(self.qdd[:, i]))


def pinned_stance_motion(model: FullModel, motion: NominalMotion, side: Side = Side.RIGHT,
                         ankle_x_m: float | None = None) -> PinnedStanceMotion:
    """The pinned-stance version of ``motion`` (module docstring).

    Parameters
    ----------
    model : FullModel
        Built from BodyParameters.
    motion : NominalMotion
        Samples within one single support of ``side`` (e.g. ``nominal_motion`` at those times).
    side : {"right", "left"}
        The stance foot.
    ankle_x_m : float, optional
        Where the ankle is pinned [m]; default the mean of ``motion``'s stance ankle x.

    Returns
    -------
    PinnedStanceMotion

    Raises
    ------
    ParameterError
        A sample outside ``side``'s single support, or a bad side.
    """
    if side not in _FIRST_JOINT:
        raise ParameterError("side", side, "'right' or 'left'")
    if model.body is None:
        raise ParameterError("model", model, "a FullModel built from BodyParameters")
    wanted = f"{side}_support"
    bad = [i for i, p in enumerate(motion.phase) if p != wanted]
    if bad:
        t_bad = motion.time_s[bad[0]]
        raise ParameterError("motion", motion.phase[bad[0]],
                             f"samples in {wanted} only (sample {bad[0]} at t = {t_bad:.4f} s)")
    S = np.asarray(model.kernels.SEGMENT_ANGLE_MAP, dtype=float)
    thigh_row, shank_row = (S[s] for s in _SEGMENTS[side])
    th = [np.array([thigh_row @ x, shank_row @ x]) for x in (motion.q, motion.qd, motion.qdd)]
    trunk = [x[FullCoordinate.TRUNK] for x in (motion.q, motion.qd, motion.qdd)]
    leg = model.body.leg(side)
    ankle_index = model.point_names.index(f"{side[0]}_ankle")
    if ankle_x_m is None:
        ankle_x_m = float(np.mean([model.point_positions(motion.state(i)[0])[ankle_index, 0]
                                   for i in range(len(motion))]))
    ankle = np.array([ankle_x_m, leg.foot.ankle_height_m])
    q, qd, qdd = motion.q.copy(), motion.qd.copy(), motion.qdd.copy()
    first = _FIRST_JOINT[side]
    for arr, (a_thigh, a_shank), a_trunk in zip((q, qd, qdd), th, trunk, strict=True):
        arr[first] = a_thigh - a_trunk
        arr[first + 1] = a_shank - a_thigh
        arr[first + 2] = -a_shank  # foot flat: θ_foot = 0
    pos = np.repeat(ankle[:, None], len(motion), axis=1)
    vel, acc = np.zeros_like(pos), np.zeros_like(pos)
    for length, k in ((leg.shank.length_m, 1), (leg.thigh.length_m, 0)):
        angle, rate, accel = th[0][k], th[1][k], th[2][k]
        s, c = np.sin(angle), np.cos(angle)
        pos = pos - length * np.array([s, -c])
        vel = vel - length * np.array([c, s]) * rate
        acc = acc - length * (np.array([c, s]) * accel + np.array([-s, c]) * rate**2)
    q[:2], qd[:2], qdd[:2] = pos, vel, acc
    return PinnedStanceMotion(np.asarray(motion.time_s, dtype=float), q, qd, qdd,
                              FootContact(side, "flat", (float(ankle[0]), float(ankle[1]), 0.0)))



#: A stretch of the built-in gait's right single support (its 0.13 … 0.47 s lie inside it).
RIGHT_SINGLE_SUPPORT_S = (0.13, 0.47)


def pinned_stance_run(model: FullModel, dt_s: float,
                      window_s: tuple[float, float] = RIGHT_SINGLE_SUPPORT_S,
                      ankle_x_m: float = 0.0) -> tuple[PinnedStanceMotion, FloatArray]:
    """The pinned right-stance desired motion of the built-in gait at the control steps, and the
    nominal torques to hold over each step.

    The motion follows :func:`pinned_stance_motion` of ``nominal_motion(..., base="winter_zmp")``
    at t = window start + k dt. The torques are the constrained inverse dynamics (unique: the
    pinned foot makes the model fully actuated) at the *middles* of the steps: a torque held over
    a step acts, to second order in dt, as the one at its middle.

    Parameters
    ----------
    model : FullModel
    dt_s : float
        Control period [s].
    window_s : (float, float)
        Within the right single support of the built-in gait [s].
    ankle_x_m : float
        Where the stance ankle is pinned [m].

    Returns
    -------
    desired : PinnedStanceMotion
        N samples.
    tau_Nm : ndarray, shape (10, N)
    """
    from sagittal.inverse.nominal_motion import nominal_motion
    from sagittal.model.contact import constrained_inverse_dynamics
    from sagittal.reference.segment_reference import builtin_segment_reference

    if not (np.isfinite(dt_s) and dt_s > 0.0):
        raise ParameterError("dt_s", dt_s, "a control period > 0 [s]")
    gait = builtin_segment_reference()
    t = np.arange(window_s[0], window_s[1], dt_s)
    steps, middles = (pinned_stance_motion(model, nominal_motion(model, gait, x, base="winter_zmp"),
                                           ankle_x_m=ankle_x_m) for x in (t, t + dt_s / 2))
    tau = np.column_stack([constrained_inverse_dynamics(model, *middles.state(i), [middles.contact]).tau
                           for i in range(len(t))])
    return steps, tau
