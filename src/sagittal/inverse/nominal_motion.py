"""The desired whole-body motion of the full model along a reference gait (input of eq. 13).

The inverse plant (paper §2.2.2, eq. 13) turns a desired motion into nominal torques. For the
full model (13 coordinates, :class:`~sagittal.model.planar.FullModel`) the gait reference gives
only the six leg joints; this module completes the motion:

* **legs** — ``q[3:9]`` from the leg reference ``gait`` (exact q̇, q̈), either

  - a :class:`~sagittal.reference.builtin.GaitReference` (:func:`~sagittal.reference.builtin.
    builtin_gait`, Table A.4 **joint** angles): the hip angle is Winter's thigh relative to his
    ½HAT line, which sways ±9°, so with the model's trunk held upright the thighs turn by that
    sway (measured along the built-in gait: stride 0.80 m instead of 1.414 m, hip vx −0.08 …
    2.19 m/s); kept for compatibility; or
  - a :class:`~sagittal.reference.segment_reference.SegmentReference` (:func:`~sagittal.
    reference.segment_reference.builtin_segment_reference`, Table A.3 **absolute** segment
    angles, the recommended input): the thighs, shanks and feet turn in space as Winter's, and
    the hip joint takes up the trunk motion (hip = θ_thigh − θ_trunk). Measured with the Winter
    subject: stride 1.29 m, hip vx 1.04 … 1.76 m/s (mean 1.31);
* **trunk** — held at a constant angle, default 0 (upright). Winter's Table A.4 has no trunk
  angle; the paper's hip controller regulates the trunk to the vertical (§3, Fig. 19);
* **arms** — held at constant shoulder and elbow angles, default 0 (hanging). The data hold no
  arm motion; fixed arms are the simplest choice and keep the arms out of the torque figures;
* **base** (hip x, y) — from the *base foot*, which rolls on its sole without slip on level
  ground at height 0 (:mod:`sagittal.model.soles`): ankle ``a_y = h(θ_f)``,
  ``a_x + H(θ_f) = x₀``, and the hip follows from the leg chain
  ``hip = ankle − L_thigh·down(θ_thigh) − L_shank·down(θ_shank)``, with exact first and second
  derivatives (chain rule through h, h′, h″).

Phases and the double-support resolution
----------------------------------------
Phases come from the gait's events only (:meth:`GaitReference.heel_strike_s` and
:meth:`~GaitReference.toe_off_s`): a foot is in stance from its heel strike to its toe off;
both feet in stance is double support. **The base foot is the foot that struck last**: each foot
carries the base from its own heel strike to the other's heel strike, i.e. through its loading
response (double support, leading) and its single support. In the following double support
(pre-swing, trailing) the other foot has taken over.

Why not follow the trailing foot until its toe off: with human angles the trailing foot turns
to about −66° at toe off, while a rolling contact leaves the sole of the Fig. 7 profiles at
≈ −30° (winter subject, toe arc); the trailing foot pivots on its toe edge in late pre-swing,
which a rolling contact cannot describe. The leading foot stays within its sole's range
(+16° at heel strike, −15° at the other's heel strike).

Consequences, measured by the tests and reported by :class:`NominalMotion`:

* In double support the base foot satisfies its contact exactly; the trailing foot does not
  (human angles with model lengths): :attr:`NominalMotion.trailing_violation` is its rolling
  constraint residual against where it rolled in its own single support [m], NaN where its
  contact point has left the sole.
* At each heel strike the base switches. The new foot's rolling reference x₀ is chosen so that
  the hip's x is continuous; the ground stays level (height 0 for every step), so the hip's y
  jumps by the new foot's height error at strike, and q̇, q̈ of the base jump (the swing foot
  does not land at rest in the model). :func:`switch_jumps` measures them.

Each cycle the motion repeats, translated by the model's stride (:attr:`NominalMotion.stride_m`,
not Winter's 1.414 m: model lengths).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from scipy.optimize import brentq

from sagittal.conventions import FloatArray, FullCoordinate
from sagittal.errors import ContactError, ParameterError
from sagittal.model.contact import FootContact, constraint_residual
from sagittal.model.planar import FullModel
from sagittal.model.soles import SoleGeometry
from sagittal.params.body import Leg
from sagittal.reference.builtin import GaitReference
from sagittal.reference.segment_reference import SegmentReference

__all__ = [
    "DOUBLE_SUPPORT",
    "LEFT_SUPPORT",
    "RIGHT_SUPPORT",
    "NominalMotion",
    "Phase",
    "SwitchJump",
    "nominal_motion",
    "switch_jumps",
]

Side = Literal["right", "left"]
Phase = Literal["right_support", "left_support", "double_support"]
RIGHT_SUPPORT: Phase = "right_support"
LEFT_SUPPORT: Phase = "left_support"
DOUBLE_SUPPORT: Phase = "double_support"
#: A constant trunk angle [rad], or t (n,) → (θ, θ̇, θ̈), each (n,) [rad, rad/s, rad/s²].
TrunkMotion = float | Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]
#: What the legs follow: joint angles (Table A.4) or absolute segment angles (Table A.3).
LegReference = GaitReference | SegmentReference
_OTHER: dict[Side, Side] = {"right": "left", "left": "right"}
_LEG_ROWS: dict[Side, slice] = {"right": slice(0, 3), "left": slice(3, 6)}


@dataclass(frozen=True)
class NominalMotion:
    """The full model's desired motion at n times.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        Time from a right heel strike [s].
    cycle_fraction : ndarray, shape (n,)
        ``(t mod T) / T`` in [0, 1).
    q, qd, qdd : ndarray, shape (13, n)
        Coordinates (:class:`~sagittal.conventions.FullCoordinate` rows) [m, rad], their rates
        [m/s, rad/s] and accelerations [m/s², rad/s²].
    phase : tuple of str, length n
        ``"right_support"``, ``"left_support"`` or ``"double_support"``.
    base_side : tuple of str, length n
        The foot whose rolling contact defines the base.
    contacts : tuple of tuple of FootContact, length n
        The stance feet, right first. The base foot's is its rolling reference of this step
        (satisfied exactly). The trailing foot's, in double support, holds it where it is at
        that time (``FootContact.at``): rolling while its contact point is on the sole, else
        flat; it serves inverse dynamics (Jacobian and admissibility), not the kinematics.
    trailing_violation : ndarray, shape (2, n)
        Rolling constraint residual (x, y) [m] of the trailing foot against its own reference
        of its previous step; NaN in single support and where its contact has left the sole.
    trailing_slip_m_s : ndarray, shape (2, n)
        Velocity of the trailing foot's contact material point (x, y) [m/s]; NaN likewise.
    stride_m : float
        Base translation per cycle [m].
    period_s : float
    """

    time_s: FloatArray
    cycle_fraction: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    phase: tuple[Phase, ...]
    base_side: tuple[Side, ...]
    contacts: tuple[tuple[FootContact, ...], ...]
    trailing_violation: FloatArray
    trailing_slip_m_s: FloatArray
    stride_m: float
    period_s: float

    def __len__(self) -> int:
        return int(self.time_s.size)

    def state(self, i: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(q, q̇, q̈) at sample i, each (13,), contiguous."""
        return (np.ascontiguousarray(self.q[:, i]), np.ascontiguousarray(self.qd[:, i]),
                np.ascontiguousarray(self.qdd[:, i]))


@dataclass(frozen=True)
class SwitchJump:
    """Jump of the base at one base-foot switch (a heel strike): after minus before.

    Attributes
    ----------
    time_s : float
        The heel strike [s].
    side : str
        The foot that strikes and becomes the base.
    position_m, velocity_m_s, acceleration_m_s2 : ndarray, shape (2,)
        Jump of the hip's (x, y) position [m], velocity [m/s] and acceleration [m/s²].
    """

    time_s: float
    side: Side
    position_m: FloatArray
    velocity_m_s: FloatArray
    acceleration_m_s2: FloatArray


def _leg(model: FullModel, side: Side) -> Leg:
    if model.body is None:
        raise ParameterError("model", model, "a FullModel built from BodyParameters")
    return model.body.right_leg if side == "right" else model.body.left_leg


def _unit(theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """down(θ) = (sin θ, −cos θ), its θ-derivative (cos θ, sin θ) and second (−sin θ, cos θ)."""
    s, c = np.sin(theta), np.cos(theta)
    return np.array([s, -c]), np.array([c, s]), np.array([-s, c])


@dataclass(frozen=True)
class _Edge:
    """A sole edge: the foot angle where the rolling contact reaches it and the edge's foot-frame
    vector from the ankle (the point the foot pivots on beyond that angle)."""

    theta: float
    p: tuple[float, float]
    H: float


def _edges(sole: SoleGeometry) -> tuple[_Edge, _Edge]:
    """(toe edge, heel edge) of a sole: contact_forward(θ) decreases with θ."""
    out = []
    for target, bracket in ((sole.foot.toe_m, (-1.5, 0.0)), (-sole.foot.heel_m, (0.0, 1.5))):
        theta = float(brentq(lambda th: sole.contact_forward(th) - target, *bracket, xtol=1e-14))
        h, dh, _ = sole.height(theta)
        s, c = math.sin(theta), math.cos(theta)
        # World contact − ankle = (−h′, −h) = R(θ) p  ⇒  p = R(θ)ᵀ (−h′, −h).
        p = (c * -dh + s * -h, -s * -dh + c * -h)
        out.append(_Edge(theta, p, sole.rolled(theta)))
    return out[0], out[1]


def _height(sole: SoleGeometry, edges: tuple[_Edge, _Edge] | None,
            theta: float) -> tuple[float, float, float, float]:
    """h, h′, h″, H at θ; past a sole edge (``edges`` given) the foot pivots on that edge:
    ankle = edge point − R(θ) p, continuous in position and rate with the rolling at the edge."""
    if edges is not None:
        toe, heel = edges
        edge = toe if theta < toe.theta else heel if theta > heel.theta else None
        if edge is not None:
            s, c = math.sin(theta), math.cos(theta)
            se, ce = math.sin(edge.theta), math.cos(edge.theta)
            px, py = edge.p
            return (-(s * px + c * py), -(c * px - s * py), s * px + c * py,
                    edge.H + (c * px - s * py) - (ce * px - se * py))
    sole.check_range(theta)
    h, dh, ddh = sole.height(theta)
    return h, dh, ddh, sole.rolled(theta)


def _base_from_foot(model: FullModel, side: Side, q: FloatArray, qd: FloatArray, qdd: FloatArray,
                    x0: FloatArray, pivot: bool = False) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Hip (x, y) position, velocity, acceleration, each (2, n), with ``side`` rolling at x₀ (n,).

    ``pivot``: past the sole's toe (heel) the foot pivots on that edge instead of raising
    :class:`ContactError` (used for the trailing foot of double support, which leaves its sole at
    the toe in late pre-swing).
    """
    leg = _leg(model, side)
    sole = SoleGeometry(leg.foot)
    edges = _edges(sole) if pivot else None
    first = FullCoordinate.RIGHT_HIP if side == "right" else FullCoordinate.LEFT_HIP
    rows = slice(first, first + 3)
    # Absolute thigh, shank and foot angles: trunk plus the cumulative joint angles.
    th = q[FullCoordinate.TRUNK] + np.cumsum(q[rows], axis=0)
    thd = qd[FullCoordinate.TRUNK] + np.cumsum(qd[rows], axis=0)
    thdd = qdd[FullCoordinate.TRUNK] + np.cumsum(qdd[rows], axis=0)
    n = th.shape[1]
    h, dh, ddh, H = (np.empty(n) for _ in range(4))
    for i, theta in enumerate(th[2]):
        h[i], dh[i], ddh[i], H[i] = _height(sole, edges, float(theta))
    w, wd, wdd = thd[2], thdd[2], thd[2] ** 2
    pos = np.array([x0 - H, h])
    vel = np.array([-h * w, dh * w])
    acc = np.array([-dh * wdd - h * wd, ddh * wdd + dh * wd])
    for length, k in ((leg.thigh.length_m, 0), (leg.shank.length_m, 1)):
        u, du, ddu = _unit(th[k])
        pos = pos - length * u
        vel = vel - length * du * thd[k]
        acc = acc - length * (du * thdd[k] + ddu * thd[k] ** 2)
    return pos, vel, acc


def smoothstep5(tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Quintic smoothstep s = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] and its τ-derivatives s′, s″
    (s′ = s″ = 0 at both ends: a C² blend weight)."""
    x = np.clip(tau, 0.0, 1.0)
    return (x ** 3 * (10.0 - 15.0 * x + 6.0 * x * x), 30.0 * x * x * (1.0 - x) ** 2,
            60.0 * x * (1.0 - x) * (1.0 - 2.0 * x))


def _full_state(model: FullModel, gait: LegReference, t: FloatArray, trunk: TrunkMotion,
                arm_rad: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """q, q̇, q̈ (13, n) with the base at zero (filled in later)."""
    n = t.size
    q, qd, qdd = np.zeros((13, n)), np.zeros((13, n)), np.zeros((13, n))
    if callable(trunk):
        q[FullCoordinate.TRUNK], qd[FullCoordinate.TRUNK], qdd[FullCoordinate.TRUNK] = trunk(t)
    else:
        q[FullCoordinate.TRUNK] = trunk
    if isinstance(gait, SegmentReference):
        # Absolute leg segments: the hip joint takes up the trunk motion.
        legs = gait.full_joints(t, (q[FullCoordinate.TRUNK], qd[FullCoordinate.TRUNK],
                                    qdd[FullCoordinate.TRUNK]))
    else:
        legs = gait.full_joints(t)
    q[FullCoordinate.RIGHT_HIP:FullCoordinate.LEFT_ANKLE + 1] = legs.q
    qd[FullCoordinate.RIGHT_HIP:FullCoordinate.LEFT_ANKLE + 1] = legs.qd
    qdd[FullCoordinate.RIGHT_HIP:FullCoordinate.LEFT_ANKLE + 1] = legs.qdd
    q[FullCoordinate.RIGHT_SHOULDER:] = arm_rad[:, None]
    return q, qd, qdd


class _Plan:
    """Which foot is the base at each time, and its rolling reference x₀ (level ground, y = 0)."""

    def __init__(self, model: FullModel, gait: LegReference, trunk_rad: TrunkMotion, arm_rad: FloatArray):
        self.T = gait.period_s
        self.hs = {s: gait.heel_strike_s(s) for s in ("right", "left")}
        self.to = {s: gait.toe_off_s(s) for s in ("right", "left")}
        if not self.hs["right"] < self.hs["left"] < self.hs["right"] + self.T:
            raise ParameterError("gait", gait, "a gait with the left heel strike inside the cycle")
        # Hip x of each chain at x₀ = 0, at the two heel strikes (left, then the next right).
        t = np.array([self.hs["left"], self.hs["right"] + self.T])
        q, qd, qdd = _full_state(model, gait, t, trunk_rad, arm_rad)
        xr = _base_from_foot(model, "right", q, qd, qdd, np.zeros(2))[0][0]
        xl = _base_from_foot(model, "left", q, qd, qdd, np.zeros(2))[0][0]
        self.d_left = float(xr[0] - xl[0])  # left step's x₀ relative to the right step's
        self.stride = self.d_left + float(xl[1] - xr[1])

    def base(self, t: FloatArray) -> tuple[npt.NDArray[np.bool_], FloatArray, FloatArray]:
        """(right is base, base x₀, trailing foot's previous-step x₀), each (n,)."""
        rel = t - self.hs["right"]
        cycle = np.floor(rel / self.T)
        within = rel - cycle * self.T
        right = within < self.hs["left"] - self.hs["right"]
        x_right, x_left = cycle * self.stride, cycle * self.stride + self.d_left
        base = np.where(right, x_right, x_left)
        trailing = np.where(right, x_left - self.stride, x_right)
        return right, base, trailing

    def in_stance(self, side: Side, t: FloatArray) -> npt.NDArray[np.bool_]:
        since = np.mod(t - self.hs[side], self.T)
        return np.asarray(since < np.mod(self.to[side] - self.hs[side], self.T))


def nominal_motion(model: FullModel, gait: LegReference, t: npt.ArrayLike, trunk_rad: TrunkMotion = 0.0,
                   arm_rad: npt.ArrayLike = (0.0, 0.0, 0.0, 0.0)) -> NominalMotion:
    """The full model's desired motion along ``gait`` at times t (module docstring).

    Parameters
    ----------
    model : FullModel
        Built from BodyParameters (its legs' lengths and soles are used).
    gait : GaitReference or SegmentReference
        The legs' reference (module docstring), t = 0 at a right heel strike: joint angles, e.g.
        :func:`~sagittal.reference.builtin.builtin_gait`, or absolute segment angles, e.g.
        :func:`~sagittal.reference.segment_reference.builtin_segment_reference` (recommended:
        the legs then move in space as Winter's whatever ``trunk_rad`` is).
    t : float or array, shape (n,)
        Times [s]; any values (the motion repeats every period, translated by a stride).
    trunk_rad : float or callable
        Trunk angle from the upward vertical [rad] (+ = leaning back): a constant (default 0,
        upright), or ``t (n,) → (θ, θ̇, θ̈)``, each (n,), for a prescribed trunk motion.
    arm_rad : array, shape (4,)
        Constant right shoulder, right elbow, left shoulder, left elbow angles [rad].

    Returns
    -------
    NominalMotion

    Raises
    ------
    ContactError
        If the base foot's contact point leaves its sole (not for the built-in gait).
    """
    times = np.atleast_1d(np.asarray(t, dtype=float))
    if times.ndim != 1 or not np.all(np.isfinite(times)):
        raise ParameterError("t", t, "finite times [s], a scalar or a 1-D array")
    if not callable(trunk_rad) and not math.isfinite(trunk_rad):
        raise ParameterError("trunk_rad", trunk_rad, "a finite angle [rad]")
    arms = np.asarray(arm_rad, dtype=float)
    if arms.shape != (4,) or not np.all(np.isfinite(arms)):
        raise ParameterError("arm_rad", arm_rad, "4 finite angles [rad]")
    plan = _Plan(model, gait, trunk_rad, arms)
    q, qd, qdd = _full_state(model, gait, times, trunk_rad, arms)
    right_base, x0, x0_trailing = plan.base(times)
    halves: tuple[tuple[Side, npt.NDArray[np.bool_]], ...] = (("right", right_base), ("left", ~right_base))
    for side, mask in halves:
        if np.any(mask):
            pos, vel, acc = _base_from_foot(model, side, q[:, mask], qd[:, mask], qdd[:, mask],
                                            x0[mask])
            q[:2, mask], qd[:2, mask], qdd[:2, mask] = pos, vel, acc
    n = times.size
    violation, slip = np.full((2, n), np.nan), np.full((2, n), np.nan)
    phases: list[Phase] = []
    bases: list[Side] = []
    contacts: list[tuple[FootContact, ...]] = []
    stance = {s: plan.in_stance(s, times) for s in ("right", "left")}
    for i in range(n):
        base: Side = "right" if right_base[i] else "left"
        trail = _OTHER[base]
        qi = np.ascontiguousarray(q[:, i])
        own = FootContact(base, "rolling", (float(x0[i]), 0.0))
        bases.append(base)
        if not stance[trail][i]:
            phases.append(RIGHT_SUPPORT if base == "right" else LEFT_SUPPORT)
            contacts.append((own,))
            continue
        phases.append(DOUBLE_SUPPORT)
        previous = FootContact(trail, "rolling", (float(x0_trailing[i]), 0.0))
        try:
            violation[:, i] = constraint_residual(model, qi, [previous])
            slip[:, i] = model.constraint_jacobian(qi, [previous]) @ qd[:, i]
            other = FootContact.at(model, qi, trail, "rolling")
        except ContactError:
            other = FootContact.at(model, qi, trail, "flat")
        contacts.append((own, other) if base == "right" else (other, own))
    fraction = np.mod(times - plan.hs["right"], plan.T) / plan.T
    return NominalMotion(times, fraction, q, qd, qdd, tuple(phases), tuple(bases), tuple(contacts),
                         violation, slip, plan.stride, plan.T)


def switch_jumps(model: FullModel, gait: LegReference, trunk_rad: TrunkMotion = 0.0,
                 arm_rad: npt.ArrayLike = (0.0, 0.0, 0.0, 0.0)) -> tuple[SwitchJump, ...]:
    """The base's jumps at the two base switches of one cycle (right, then left heel strike).

    Each is the new foot's chain minus the old foot's chain at the heel strike, both evaluated
    exactly at that instant (no finite differences).
    """
    arms = np.asarray(arm_rad, dtype=float)
    plan = _Plan(model, gait, trunk_rad, arms)
    out = []
    for side, t in (("left", plan.hs["left"]), ("right", plan.hs["right"] + plan.T)):
        times = np.array([t])
        q, qd, qdd = _full_state(model, gait, times, trunk_rad, arms)
        new_side: Side = "left" if side == "left" else "right"
        old_side = _OTHER[new_side]
        if new_side == "left":
            x_new, x_old = plan.d_left, 0.0
        else:
            x_new, x_old = plan.stride, plan.d_left
        new = _base_from_foot(model, new_side, q, qd, qdd, np.array([x_new]))
        old = _base_from_foot(model, old_side, q, qd, qdd, np.array([x_old]))
        out.append(SwitchJump(float(t), new_side, new[0][:, 0] - old[0][:, 0],
                              new[1][:, 0] - old[1][:, 0], new[2][:, 0] - old[2][:, 0]))
    return tuple(out)
