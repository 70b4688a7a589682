"""The desired whole-body motion of the full model along a reference gait (input of eq. 13).

The inverse plant (paper §2.2.2, eq. 13) turns a desired motion into nominal torques. For the
full model (13 coordinates, :class:`~sagittal.model.planar.FullModel`) the gait reference gives
only the six leg joints; this module completes the motion:

* **legs** — ``q[3:9]`` from the leg reference ``gait`` (exact q̇, q̈), either

  - a :class:`~sagittal.reference.builtin.GaitReference` (:func:`~sagittal.reference.builtin.
    builtin_gait`, Table A.4 **joint** angles): the hip angle is Winter's thigh relative to his
    ½HAT line, which sways ±9°, so with the model's trunk held upright the thighs turn by that
    sway (measured along the built-in gait: stride 0.80 m instead of 1.414 m, hip vx −0.08 …
    2.19 m/s); or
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

Alternative bases: Winter's centre-of-mass paths and the ZMP design (``base=...``)
-----------------------------------------------------------------------------------
With a :class:`~sagittal.reference.segment_reference.SegmentReference` the base can instead put a
centre of mass on Winter's Table A.3 path (committed Fourier series, exact x, ẋ, ẍ, y, ẏ, ÿ): its
fluctuation about a line at the model's mean speed (stride / T), placed to match the rolling
base on average over single support; legs, trunk and arms as above. The feet then no longer
satisfy their rolling references exactly (:attr:`NominalMotion.base_drift`) and every stance
foot is held where it is (``FootContact.at``), for the wrench feet of the inverse plant.
Measured, Winter subject, against the plate over right single support (vertical correlation,
RMS; rolling foot 0.53, 0.21 BW):

* ``"winter_hat_com"`` — the trunk COM on the ½HAT COM: 0.49, 0.16 BW; stance-foot drift x
  −21 … 27 mm, y −34 … 12 mm. The HAT alone does not carry the vertical force: Winter's own ½HAT
  ÿ against F_y/m − g correlates 0.63 (legs omitted);
* ``"winter_body_com"`` — the whole-body COM on Winter's (A.3 segment COMs, left side = right
  half a cycle later, :func:`~sagittal.reference.segment_reference.fit_winter_body_com`):
  0.963, 0.085 BW (horizontal 0.92, 0.056 BW); drift x −8 … 11 mm, y −18 … 12 mm; 94 % of
  samples admissible (rolling foot 57 %). Its horizontal acceleration, from Winter's
  kinematics, disagrees with his plate in double support (up to 0.3 BW: −4.2 m/s² at 9 % of
  the cycle where the plate's two feet give −1.2 m/s²), which puts the ZMP 14 cm ahead of
  Winter's centre of pressure in early single support and gives a spurious ankle
  plantarflexion peak there (0.20 BW·LL at 11 %);
* ``"winter_zmp"`` (the commands' default) — the whole-body COM's *height* on Winter's as
  ``"winter_body_com"``, its *forward* motion designed so that the ZMP (eq. 19) follows a
  centre-of-pressure reference, the way ZMP-based walking pattern generators work: under each
  stance foot Winter's centre of pressure ahead of his ankle at that foot's stance fraction
  (:meth:`~sagittal.reference.segment_reference.SegmentReference.cop_ahead_of_ankle`, Tables
  A.5 − A.2, 2.7 cm behind the ankle at heel strike to 12.8 cm ahead), shifted by a constant δ
  and kept 5 mm inside the foot's heel and toe; in double support the trailing foot's point
  moves into the leading foot's linearly in time (:func:`zmp_transfer_weight`; the plate's
  load transfer is nearly linear), which is also the motion's load share. The ZMP is affine
  in the hip's horizontal acceleration (all else fixed), so the acceleration that puts it on
  the reference is solved on a grid of one cycle, fitted with :data:`ZMP_BASE_HARMONICS`
  harmonics and integrated exactly. δ is fixed by periodicity (zero mean acceleration): the
  model with Winter's angles, an upright trunk and fixed arms needs the ZMP on average
  δ = 7.0 cm further forward than Winter's plate puts it (3.4 cm without the toe limit).
  Measured, Winter subject: ZMP on the reference to 1.9 mm; against the plate over the right
  stance, vertical, least-torque right-foot force 0.982 / 0.073 BW, both feet by symmetry
  0.960 / 0.067 BW; right ankle plantarflexion peak 0.201 BW·LL at 44.5 % (Winter bottom-up
  0.195 BW·LL at 47.8 %); 94 % of samples admissible (the rest: the centre of pressure past the
  toe of the rigid foot in late stance); drift x −20 … 12 mm, y −18 … 12 mm.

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

The double-support blend (C² base)
----------------------------------
At each heel strike the single-foot solutions disagree: the new foot's rolling reference x₀ is
chosen so that the hip's x agrees, but the ground is level (height 0 for every step), so the
hips' y differ by the new foot's height error at strike, and their q̇, q̈ differ too (the swing
foot does not land at rest in the model). :func:`switch_jumps` measures these differences
(trailing minus leading chain at the strike, trailing through its toe pivot, below). Segment
reference, Winter subject: Δy 10.9 mm, Δv (−0.21, +0.42) m/s, Δa (+13.2, −7.3) m/s².

The base does not jump: over the double support the strike opens, of duration D, the hip is
the leading foot's solution plus the quintic c(t) that starts at the jump (c, ċ, c̈ = trailing −
leading at the strike, τ = 0) and reaches 0 with zero rate and acceleration at the trailing
foot's toe off (τ = 1, τ = (t − t_strike)/D): the quintic Hermite basis, exact q̇, q̈. So q, q̇, q̈
of the base are continuous at every heel strike and toe off (C²), and single support, from
τ = 1 on, is the leading foot's exact rolling solution.

Why not a weighted blend of the two feet's full solutions: the trailing foot's chain (rolling,
then pivoting on its toe edge once its contact point leaves the sole at ≈ −30°) drifts from the
leading foot's by up to 64 mm in y by its toe off (segment reference), and s̈·(difference) of a
quintic weight makes the vertical hip acceleration swing by ±20 m/s² in double support (force
plate vertical correlation 0.29 instead of 0.70). The fade uses the trailing foot only at the
strike, where the two chains are closest.

The price, measured and reported by :class:`NominalMotion`: in double support neither foot
satisfies its rolling reference. :attr:`NominalMotion.leading_violation` is the leading foot's
offset (= c, minus the jump at the strike, 0 at the toe off; segment reference ≤ 17 mm in y,
2.2 mm in x); :attr:`NominalMotion.trailing_violation` the trailing foot's against its
rolling-then-toe-pivot reference (segment reference ≤ 64 mm y, 14 mm x; joint-angle reference
≤ 120 mm x). :attr:`NominalMotion.load_share` is the timing-based load transfer between the
feet, s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on the leading foot and 1 − s on the trailing, used for a fair
single-plate comparison (:func:`~sagittal.inverse.inverse_plant.compare_with_force_plate`).

Each cycle the motion repeats, translated by the model's stride (:attr:`NominalMotion.stride_m`,
not Winter's 1.414 m: model lengths).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import numpy.typing as npt

from sagittal.balance.zmp import zero_moment_point
from sagittal.conventions import SIDES, FloatArray, FullCoordinate, Phase, Side
from sagittal.errors import ContactError, ParameterError
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel
from sagittal.model.soles import SoleGeometry, sole_geometry
from sagittal.params.body import Leg
from sagittal.reference.builtin import GaitReference
from sagittal.reference.periodic import FourierSeries
from sagittal.reference.segment_reference import SegmentReference

__all__ = [
    "DOUBLE_SUPPORT",
    "EVENT_TOLERANCE_S",
    "LEFT_SUPPORT",
    "RIGHT_SUPPORT",
    "NominalMotion",
    "Phase",
    "SwitchJump",
    "nominal_motion",
    "switch_jumps",
]

RIGHT_SUPPORT = Phase.RIGHT_SUPPORT
LEFT_SUPPORT = Phase.LEFT_SUPPORT
DOUBLE_SUPPORT = Phase.DOUBLE_SUPPORT
#: A sample this close to a contact event [s] is after it (the event's sample opens the new
#: phase), whichever way the event time rounded: a gait on the control grid
#: (:meth:`~sagittal.reference.segment_reference.SegmentReference.on_grid`) has its events on
#: samples, as fractions × period, and 600/986 × 0.986 s is 0.6000000000000001 s.
EVENT_TOLERANCE_S = 1e-9
#: A constant trunk angle [rad], or t (n,) → (θ, θ̇, θ̈), each (n,) [rad, rad/s, rad/s²].
TrunkMotion = float | Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]
#: What the legs follow: joint angles (Table A.4) or absolute segment angles (Table A.3).
LegReference = GaitReference | SegmentReference
#: Where the base (hip x, y) comes from (:func:`nominal_motion`).
BaseModel = Literal["rolling_foot", "winter_hat_com", "winter_body_com", "winter_zmp"]
_BASES = ("rolling_foot", "winter_hat_com", "winter_body_com", "winter_zmp")
#: Samples of one cycle used to place the ½HAT COM path on the rolling base (and to solve the
#: ZMP base's horizontal acceleration).
_OFFSET_SAMPLES = 276
#: Harmonics of the ZMP base's horizontal acceleration (the grid resolves up to 137).
ZMP_BASE_HARMONICS = 80
#: How far inside a stance foot's heel and toe the designed ZMP stays [m].
ZMP_SOLE_MARGIN_M = 0.005
_ZMP_SHIFT_ITERATIONS = 30
_LEG_ROWS: dict[Side, slice] = {Side.RIGHT: slice(0, 3), Side.LEFT: slice(3, 6)}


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
        The stance feet, right first. In single support the base foot's rolling reference of
        this step (satisfied exactly). In double support both feet are held where they are at
        that time (``FootContact.at``: rolling while the contact point is on the sole, else
        flat); they serve inverse dynamics (Jacobian and admissibility), not the kinematics.
    trailing_violation : ndarray, shape (2, n)
        Offset (x, y) [m] of the trailing foot from its own reference of its previous step
        (rolling, then pivoting on its toe edge past the sole); NaN in single support.
    trailing_slip_m_s : ndarray, shape (2, n)
        The same offset's rate (x, y) [m/s]; NaN in single support.
    stride_m : float
        Base translation per cycle [m].
    period_s : float
    leading_violation : ndarray, shape (2, n)
        Offset (x, y) [m] of the leading (base) foot from its rolling reference of this step:
        the fading quintic (module docstring); NaN in single support, where it is 0.
    load_share : ndarray, shape (2, n)
        Timing-based load transfer of the [right, left] foot: 1 / 0 in single support, the
        quintic smoothstep of the double-support phase on the leading foot (1 − it on the
        trailing) in double support; the columns sum to 1.
    base_drift : ndarray, shape (2, n)
        The base (hip x, y) minus the rolling-foot base [m]: 0 for ``base="rolling_foot"``; for
        the other bases the stance foot's offset from its rolling reference in single support
        (the leading and trailing violations include it in double support).
    zmp_reference_x_m : ndarray, shape (n,), optional
        ``base="winter_zmp"``: the designed ZMP x [m] (module docstring), which the motion's ZMP
        (eq. 19) follows; None for the other bases.
    zmp_shift_m : float
        ``base="winter_zmp"``: the constant δ added to Winter's centre-of-pressure progression so
        that the periodic gait has zero mean acceleration [m]; 0 for the other bases.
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
    leading_violation: FloatArray
    load_share: FloatArray
    base_drift: FloatArray
    zmp_reference_x_m: FloatArray | None = None
    zmp_shift_m: float = 0.0

    def __len__(self) -> int:
        return int(self.time_s.size)

    def samples(self, s: slice) -> NominalMotion:
        """The motion at the samples ``s`` (every per-sample field sliced; stride, period and
        shift kept)."""
        zmp = None if self.zmp_reference_x_m is None else self.zmp_reference_x_m[s]
        return replace(self, time_s=self.time_s[s], cycle_fraction=self.cycle_fraction[s], q=self.q[:, s],
                       qd=self.qd[:, s], qdd=self.qdd[:, s], phase=self.phase[s], base_side=self.base_side[s],
                       contacts=self.contacts[s], trailing_violation=self.trailing_violation[:, s],
                       trailing_slip_m_s=self.trailing_slip_m_s[:, s],
                       leading_violation=self.leading_violation[:, s], load_share=self.load_share[:, s],
                       base_drift=self.base_drift[:, s], zmp_reference_x_m=zmp)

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
    return model.body.leg(side)


def _unit(theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """down(θ) = (sin θ, −cos θ), its θ-derivative (cos θ, sin θ) and second (−sin θ, cos θ)."""
    s, c = np.sin(theta), np.cos(theta)
    return np.array([s, -c]), np.array([c, s]), np.array([-s, c])


def _height(sole: SoleGeometry, pivot: bool, theta: float) -> tuple[float, float, float, float]:
    """h, h′, h″, H at θ; with ``pivot``, past a sole edge the foot pivots on that edge
    (:meth:`~sagittal.model.soles.SoleGeometry.support`), else leaving the sole raises."""
    if pivot:
        h, dh, ddh, _, H = sole.support(theta)
        return h, dh, ddh, H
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
    sole = sole_geometry(leg.foot)
    first = FullCoordinate.RIGHT_HIP if side == "right" else FullCoordinate.LEFT_HIP
    rows = slice(first, first + 3)
    # Absolute thigh, shank and foot angles: trunk plus the cumulative joint angles.
    th = q[FullCoordinate.TRUNK] + np.cumsum(q[rows], axis=0)
    thd = qd[FullCoordinate.TRUNK] + np.cumsum(qd[rows], axis=0)
    thdd = qdd[FullCoordinate.TRUNK] + np.cumsum(qdd[rows], axis=0)
    n = th.shape[1]
    h, dh, ddh, H = (np.empty(n) for _ in range(4))
    for i, theta in enumerate(th[2]):
        h[i], dh[i], ddh[i], H[i] = _height(sole, pivot, float(theta))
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
        xr = _base_from_foot(model, Side.RIGHT, q, qd, qdd, np.zeros(2))[0][0]
        xl = _base_from_foot(model, Side.LEFT, q, qd, qdd, np.zeros(2))[0][0]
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

    def blend(self, t: FloatArray, leading_right: npt.NDArray[np.bool_]
              ) -> tuple[FloatArray, FloatArray]:
        """(τ, duration) of the double support the leading foot (the base) opened: τ = 0 at its
        heel strike, 1 at the trailing foot's toe off; τ > 1 in single support."""
        lead = np.where(leading_right, self.hs["right"], self.hs["left"])
        trail_to = np.where(leading_right, self.to["left"], self.to["right"])
        duration = np.mod(trail_to - lead, self.T)
        return np.mod(t - lead, self.T) / duration, duration

    def in_stance(self, side: Side, t: FloatArray) -> npt.NDArray[np.bool_]:
        since = np.mod(t - self.hs[side] + EVENT_TOLERANCE_S, self.T) - EVENT_TOLERANCE_S
        return np.asarray(since < np.mod(self.to[side] - self.hs[side], self.T) - EVENT_TOLERANCE_S)


def _strike_jump(model: FullModel, gait: LegReference, plan: _Plan, side: Side, trunk: TrunkMotion,
                 arms: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Trailing (old base) minus leading (new base, ``side``) chain at ``side``'s heel strike:
    position, velocity, acceleration of the hip, each (2,)."""
    t = np.array([plan.hs[side]])
    _, x0, x0_trailing = plan.base(t + 1e-12 * plan.T)
    q, qd, qdd = _full_state(model, gait, t, trunk, arms)
    new = _base_from_foot(model, side, q, qd, qdd, x0)
    old = _base_from_foot(model, Side(side).other, q, qd, qdd, x0_trailing, pivot=True)
    return old[0][:, 0] - new[0][:, 0], old[1][:, 0] - new[1][:, 0], old[2][:, 0] - new[2][:, 0]


def _fade(jump: tuple[FloatArray, FloatArray, FloatArray], tau: FloatArray,
          duration: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The quintic c(t) on τ ∈ [0, 1] (t = τ·D after the strike) with c, ċ, c̈ = the jump at
    τ = 0 and 0 at τ = 1: c, ċ, c̈, each (2, n). Beyond τ = 1 it is 0."""
    x = np.clip(tau, 0.0, 1.0)
    D = duration
    basis = (
        (1 - 10 * x**3 + 15 * x**4 - 6 * x**5, -30 * x**2 + 60 * x**3 - 30 * x**4,
         -60 * x + 180 * x**2 - 120 * x**3),
        (x - 6 * x**3 + 8 * x**4 - 3 * x**5, 1 - 18 * x**2 + 32 * x**3 - 15 * x**4,
         -36 * x + 96 * x**2 - 60 * x**3),
        (0.5 * (x**2 - 3 * x**3 + 3 * x**4 - x**5), 0.5 * (2 * x - 9 * x**2 + 12 * x**3 - 5 * x**4),
         0.5 * (2 - 18 * x + 36 * x**2 - 20 * x**3)),
    )
    scale = (np.ones_like(D), D, D**2)
    out = []
    for k in range(3):  # derivative order
        total = sum(jump[j][:, None] * (scale[j] * basis[j][k])[None, :] for j in range(3))
        out.append(np.asarray(total) / D**k)
    return out[0], out[1], out[2]


def _rolling_base(model: FullModel, gait: LegReference, plan: _Plan, times: FloatArray, q: FloatArray,
                  qd: FloatArray, qdd: FloatArray, trunk_rad: TrunkMotion, arms: FloatArray
                  ) -> tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_],
                             dict[Side, npt.NDArray[np.bool_]], FloatArray, npt.NDArray[np.bool_],
                             FloatArray]:
    """Fill q[:2], q̇[:2], q̈[:2] (in place) with the rolling-foot base (module docstring).

    Returns (leading_violation, trailing_violation, trailing_slip, right_base, stance, x0, double
    support, load weight w); see :class:`NominalMotion`.
    """
    right_base, x0, x0_trailing = plan.base(times)
    stance = {s: plan.in_stance(s, times) for s in SIDES}
    ds = stance[Side.RIGHT] & stance[Side.LEFT]
    tau, duration = plan.blend(times, right_base)
    w = smoothstep5(np.where(ds, tau, 1.0))[0]
    n = times.size
    leading, trailing = np.full((2, n), np.nan), np.full((2, n), np.nan)
    slip = np.full((2, n), np.nan)
    halves = ((Side.RIGHT, right_base), (Side.LEFT, ~right_base))
    for side, mask in halves:
        if np.any(mask):
            pos, vel, acc = _base_from_foot(model, side, q[:, mask], qd[:, mask], qdd[:, mask],
                                            x0[mask])
            q[:2, mask], qd[:2, mask], qdd[:2, mask] = pos, vel, acc
        both = mask & ds
        if np.any(both):
            # Double support opened by ``side``: the leading foot's solution plus the quintic that
            # takes the heel-strike jump (trailing − leading: position, rate, acceleration) to 0.
            jump = _strike_jump(model, gait, plan, side, trunk_rad, arms)
            c = _fade(jump, tau[both], duration[both])
            lead = (q[:2, both] + c[0], qd[:2, both] + c[1], qdd[:2, both] + c[2])
            trail = _base_from_foot(model, Side(side).other, q[:, both], qd[:, both], qdd[:, both],
                                    x0_trailing[both], pivot=True)
            leading[:, both] = c[0]
            trailing[:, both] = lead[0] - trail[0]
            slip[:, both] = lead[1] - trail[1]
            q[:2, both], qd[:2, both], qdd[:2, both] = lead
    return leading, trailing, slip, right_base, stance, x0, ds, w


def _up(theta: FloatArray, rate: FloatArray, acc: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """up(θ) = (−sin θ, cos θ) and its time derivatives, each (2, n)."""
    s, c = np.sin(theta), np.cos(theta)
    return (np.array([-s, c]), np.array([-c, -s]) * rate,
            np.array([-c, -s]) * acc + np.array([s, -c]) * rate**2)


def _com_offset(model: FullModel, q: FloatArray, qd: FloatArray, qdd: FloatArray
                ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Whole-body COM minus hip: position, velocity, acceleration (2, n) (exact, from the
    model's kinematics with the base at rest at the origin)."""
    out = np.zeros((3, 2, q.shape[1]))
    for i in range(q.shape[1]):
        qi, vi, ai = q[:, i].copy(), qd[:, i].copy(), qdd[:, i].copy()
        qi[:2] = vi[:2] = ai[:2] = 0.0
        k = model.kinematics(qi, vi, ai)["com"]
        for j in range(3):
            out[j, :, i] = k[j]
    return out[0], out[1], out[2]


@dataclass(frozen=True)
class _RollingCycle:
    """One cycle of the rolling-foot motion on :data:`_OFFSET_SAMPLES` samples: where the
    COM-designed bases are placed (their stance feet match it on average over single support)."""

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    single: npt.NDArray[np.bool_]


def _rolling_cycle(model: FullModel, gait: LegReference, plan: _Plan, trunk_rad: TrunkMotion,
                   arms: FloatArray) -> _RollingCycle:
    grid = plan.hs["right"] + np.arange(_OFFSET_SAMPLES) * (plan.T / _OFFSET_SAMPLES)
    gq, gqd, gqdd = _full_state(model, gait, grid, trunk_rad, arms)
    ds = _rolling_base(model, gait, plan, grid, gq, gqd, gqdd, trunk_rad, arms)[6]
    return _RollingCycle(grid, gq, gqd, gqdd, ~ds)


def _com_path_base(model: FullModel, gait: SegmentReference, plan: _Plan, times: FloatArray,
                   q: FloatArray, qd: FloatArray, qdd: FloatArray, cycle: _RollingCycle,
                   base: BaseModel) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Hip (x, y) position, velocity, acceleration (2, n) with the trunk COM on Winter's ½HAT COM
    path (``"winter_hat_com"``) or the whole-body COM on Winter's (``"winter_body_com"``): the
    path's fluctuation (x − v·t, y) about a straight line at the model's mean speed
    v = stride / T, placed so the rolling-foot base's single-support samples (``cycle``) are
    matched on average (least squares: the stance foot drifts about its rolling reference with
    zero mean)."""
    path = gait.hat_com if base == "winter_hat_com" else gait.body_com
    assert path is not None and model.body is not None
    c = model.body.trunk.com_from_proximal_m
    speed = plan.stride / plan.T

    def raw(t: FloatArray, qt: FloatArray, qdt: FloatArray, qddt: FloatArray
            ) -> tuple[FloatArray, FloatArray, FloatArray]:
        assert path is not None
        p, v, a = (np.array(x) for x in path.evaluate(t))
        p[0] = p[0] + speed * t
        v[0] = v[0] + speed
        if base == "winter_hat_com":
            u, du, ddu = _up(qt[FullCoordinate.TRUNK], qdt[FullCoordinate.TRUNK],
                             qddt[FullCoordinate.TRUNK])
            return p - c * u, v - c * du, a - c * ddu
        r, dr, ddr = _com_offset(model, qt, qdt, qddt)
        return p - r, v - dr, a - ddr

    single = cycle.single
    offset = np.mean(cycle.q[:2, single] - raw(cycle.t, cycle.q, cycle.qd, cycle.qdd)[0][:, single], axis=1)
    p, v, a = raw(times, q, qd, qdd)
    return p + offset[:, None], v, a


def zmp_transfer_weight(tau: FloatArray) -> FloatArray:
    """The leading foot's share of the load in double support for ``base="winter_zmp"``: linear in
    τ ∈ [0, 1] (heel strike → the other foot's toe off), clipped. Winter's plate shows a nearly
    linear transfer (0.14 + 0.87 τ by half-cycle symmetry); the ZMP reference needs only C⁰
    (it sets accelerations, not their rates)."""
    return np.clip(tau, 0.0, 1.0)


def _zmp_reference(model: FullModel, gait: SegmentReference, plan: _Plan, t: FloatArray, q: FloatArray,
                   shift_m: float) -> FloatArray:
    """The designed ZMP x (n,) [m] at poses q (13, n): each stance foot's ankle x plus Winter's
    centre of pressure ahead of the ankle at that foot's stance fraction plus ``shift_m``, kept
    within :data:`ZMP_SOLE_MARGIN_M` of the foot's heel and toe (as they lie at q); in double
    support the trailing foot's point blended into the leading foot's with
    :func:`zmp_transfer_weight`."""
    right_base = plan.base(t)[0]
    tau, _ = plan.blend(t, right_base)
    ds = plan.in_stance(Side.RIGHT, t) & plan.in_stance(Side.LEFT, t)
    w = zmp_transfer_weight(np.where(ds, tau, 1.0))
    names = model.point_names
    P = np.array([model.point_positions(np.ascontiguousarray(q[:, i])) for i in range(t.size)])
    point: dict[Side, FloatArray] = {}
    for side in SIDES:
        ankle, heel, toe = (P[:, names.index(f"{side[0]}_{p}"), 0] for p in ("ankle", "heel", "toe"))
        duration = float(np.mod(plan.to[side] - plan.hs[side], plan.T))
        ahead = gait.cop_ahead_of_ankle(np.mod(t - plan.hs[side], plan.T) / duration)
        point[side] = np.clip(ankle + ahead + shift_m, heel + ZMP_SOLE_MARGIN_M, toe - ZMP_SOLE_MARGIN_M)
    lead = np.where(right_base, point[Side.RIGHT], point[Side.LEFT])
    trail = np.where(right_base, point[Side.LEFT], point[Side.RIGHT])
    return np.where(ds, (1.0 - w) * trail + w * lead, lead)


def _zmp_base(model: FullModel, gait: SegmentReference, plan: _Plan, times: FloatArray, q: FloatArray,
              qd: FloatArray, qdd: FloatArray, cycle: _RollingCycle
              ) -> tuple[tuple[FloatArray, FloatArray, FloatArray], float]:
    """Hip (x, y) position, velocity, acceleration (2, n) of ``base="winter_zmp"`` and the shift δ
    [m] (module docstring).

    Vertical: the ``"winter_body_com"`` hip. Horizontal: on the rolling cycle's samples the ZMP
    (eq. 19) is affine in the hip's horizontal acceleration a (every other acceleration and the
    angles fixed; translations leave it relative to the body unchanged), z = z₀ + a·z′, so
    a = (z_ref + δ − z₀)/z′ puts it on the reference; δ makes the mean of a zero (periodic
    motion). a is fitted with :data:`ZMP_BASE_HARMONICS` harmonics and integrated twice exactly,
    about the model's mean speed stride / T, placed like the COM-path bases."""
    grid = cycle.t
    gq, gqd, gqdd = cycle.q.copy(), cycle.qd.copy(), cycle.qdd.copy()
    gq[:2], gqd[:2], gqdd[:2] = _com_path_base(model, gait, plan, grid, gq, gqd, gqdd, cycle,
                                               "winter_body_com")
    z0, slope = np.empty(grid.size), np.empty(grid.size)
    for i in range(grid.size):
        qi, vi, ai = (np.ascontiguousarray(x[:, i]) for x in (gq, gqd, gqdd))
        ai[0] = 0.0
        z0[i] = zero_moment_point(model, qi, vi, ai).x
        ai[0] = 1.0
        slope[i] = zero_moment_point(model, qi, vi, ai).x - z0[i]
    # δ with zero mean acceleration; the sole limits make it a fixed point (converges in a few).
    delta = 0.0
    for _ in range(_ZMP_SHIFT_ITERATIONS):
        z_ref = _zmp_reference(model, gait, plan, grid, gq, delta)
        step = -float(np.mean((z_ref - z0) / slope) / np.mean(1.0 / slope))
        delta += step
        if abs(step) < 1e-9:
            break
    accel = (_zmp_reference(model, gait, plan, grid, gq, delta) - z0) / slope
    fit = FourierSeries.fit(grid - plan.hs["right"], accel[None, :], plan.T, ZMP_BASE_HARMONICS)
    w2 = (fit.fundamental_rad_s * np.arange(1, ZMP_BASE_HARMONICS + 1)) ** 2
    path = FourierSeries(plan.T, np.zeros(1), -fit.cosine / w2[:, None], -fit.sine / w2[:, None], ("x",))
    speed = plan.stride / plan.T
    x_grid = speed * grid + path.evaluate(grid - plan.hs["right"]).q[0]
    offset = float(np.mean(cycle.q[0, cycle.single] - x_grid[cycle.single]))
    x = path.evaluate(times - plan.hs["right"])
    y = _com_path_base(model, gait, plan, times, q, qd, qdd, cycle, "winter_body_com")
    pos = np.array([speed * times + x.q[0] + offset, y[0][1]])
    vel = np.array([speed + x.qd[0], y[1][1]])
    acc = np.array([x.qdd[0], y[2][1]])
    return (pos, vel, acc), delta


def nominal_motion(model: FullModel, gait: LegReference, t: npt.ArrayLike, trunk_rad: TrunkMotion = 0.0,
                   arm_rad: npt.ArrayLike = (0.0, 0.0, 0.0, 0.0), base: BaseModel = "rolling_foot"
                   ) -> NominalMotion:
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
    base : {"rolling_foot", "winter_hat_com", "winter_body_com", "winter_zmp"}
        ``"rolling_foot"`` (default): the base from the stance foot rolling on its sole (module
        docstring). ``"winter_hat_com"``: the trunk COM follows Winter's ½HAT COM path
        (:meth:`SegmentReference.hat_com_path`'s fluctuation about the model's mean speed, placed
        to match the rolling base on average over single support); the feet then no longer
        satisfy their rolling references (:attr:`NominalMotion.base_drift`) and every stance foot
        is held where it is (``FootContact.at``), for wrench feet. Needs a SegmentReference with
        :attr:`~SegmentReference.hat_com`. ``"winter_body_com"``: the same with the model's
        whole-body COM on Winter's whole-body COM path (:attr:`~SegmentReference.body_com`).
        ``"winter_zmp"``: the COM height as that, its forward motion such that the ZMP follows
        Winter's centre-of-pressure progression under the stance feet (module docstring; needs
        :attr:`~SegmentReference.cop_from_ankle`).

    Returns
    -------
    NominalMotion

    Raises
    ------
    ContactError
        If the base foot's contact point leaves its sole (not for the built-in gait).
    """
    times = np.atleast_1d(np.asarray(t, dtype=float))
    arms = _checked_inputs(gait, t, times, trunk_rad, arm_rad, base)
    plan = _Plan(model, gait, trunk_rad, arms)
    q, qd, qdd = _full_state(model, gait, times, trunk_rad, arms)
    leading, trailing, slip, right_base, stance, x0, ds, w = _rolling_base(
        model, gait, plan, times, q, qd, qdd, trunk_rad, arms)
    drift: FloatArray = np.zeros((2, times.size))
    zmp_x: FloatArray | None = None
    delta = 0.0
    if base != "rolling_foot":
        drift, zmp_x, delta, (leading, trailing, slip) = _winter_base(
            model, gait, plan, times, (q, qd, qdd), (leading, trailing, slip), trunk_rad, arms, base)
    share = _load_share(plan, times, right_base, stance, ds, w, base)
    phases, bases, contacts = _supports(model, q, right_base, ds, x0, base)
    fraction = np.mod(times - plan.hs["right"], plan.T) / plan.T
    return NominalMotion(times, fraction, q, qd, qdd, tuple(phases), tuple(bases), tuple(contacts),
                         trailing, slip, plan.stride, plan.T, leading, share, drift, zmp_x, delta)


def _load_share(plan: _Plan, times: FloatArray, right_base: npt.NDArray[np.bool_],
                stance: dict[Side, npt.NDArray[np.bool_]], ds: npt.NDArray[np.bool_], w: FloatArray,
                base: BaseModel) -> FloatArray:
    """Each foot's share (right, left) of the load, (2, n): the base foot's weight w in double
    support (the ZMP transfer's for ``winter_zmp``), the stance foot's whole load in single."""
    if base == "winter_zmp":
        w = zmp_transfer_weight(np.where(ds, plan.blend(times, right_base)[0], 1.0))
    return np.array([np.where(ds, np.where(right_base, w, 1.0 - w), stance[Side.RIGHT]),
                     np.where(ds, np.where(right_base, 1.0 - w, w), stance[Side.LEFT])], dtype=float)


def _winter_base(model: FullModel, gait: LegReference, plan: _Plan, times: FloatArray,
                 state: tuple[FloatArray, FloatArray, FloatArray],
                 feet: tuple[FloatArray, FloatArray, FloatArray], trunk_rad: TrunkMotion,
                 arms: FloatArray, base: BaseModel
                 ) -> tuple[FloatArray, FloatArray | None, float, tuple[FloatArray, FloatArray, FloatArray]]:
    """Put the hip of the state (q, q̇, q̈, changed in place) on a ``winter_*`` base; returns the
    hip's drift from the rolling base (2, n), the designed ZMP x (``winter_zmp``; else None), the
    ZMP base's Δ (else 0) and the feet's (leading violation, trailing violation, trailing slip)
    moved by the drift."""
    assert isinstance(gait, SegmentReference)
    q, qd, qdd = state
    leading, trailing, slip = feet
    delta = 0.0
    cycle = _rolling_cycle(model, gait, plan, trunk_rad, arms)
    if base == "winter_zmp":
        (hip, hip_d, hip_dd), delta = _zmp_base(model, gait, plan, times, q, qd, qdd, cycle)
    else:
        hip, hip_d, hip_dd = _com_path_base(model, gait, plan, times, q, qd, qdd, cycle, base)
    drift, drift_rate = hip - q[:2], hip_d - qd[:2]
    moved = (leading + drift, trailing + drift, slip + drift_rate)
    q[:2], qd[:2], qdd[:2] = hip, hip_d, hip_dd
    zmp_x = _zmp_reference(model, gait, plan, times, q, delta) if base == "winter_zmp" else None
    return drift, zmp_x, delta, moved


def _checked_inputs(gait: LegReference, t: npt.ArrayLike, times: FloatArray, trunk_rad: TrunkMotion,
                    arm_rad: npt.ArrayLike, base: BaseModel) -> FloatArray:
    """The arm angles (4,) [rad]; what :func:`nominal_motion` cannot make refused (its parameters,
    named as it names them)."""
    if times.ndim != 1 or not np.all(np.isfinite(times)):
        raise ParameterError("t", t, "finite times [s], a scalar or a 1-D array")
    if not callable(trunk_rad) and not math.isfinite(trunk_rad):
        raise ParameterError("trunk_rad", trunk_rad, "a finite angle [rad]")
    arms = np.asarray(arm_rad, dtype=float)
    if arms.shape != (4,) or not np.all(np.isfinite(arms)):
        raise ParameterError("arm_rad", arm_rad, "4 finite angles [rad]")
    if base not in _BASES:
        raise ParameterError("base", base, ", ".join(f"{b!r}" for b in _BASES))
    if base != "rolling_foot" and not (isinstance(gait, SegmentReference) and (
            gait.hat_com if base == "winter_hat_com" else gait.body_com) is not None):
        raise ParameterError("gait", gait, f"a SegmentReference with the COM path for base={base!r}")
    if base == "winter_zmp" and not (isinstance(gait, SegmentReference) and gait.cop_from_ankle is not None):
        raise ParameterError("gait", gait, "a SegmentReference with Winter's centre of pressure for "
                             "base='winter_zmp'")
    return arms


def _supports(model: FullModel, q: FloatArray, right_base: np.ndarray, ds: np.ndarray, x0: FloatArray,
              base: BaseModel) -> tuple[list[Phase], list[Side], list[tuple[FootContact, ...]]]:
    """At each sample: the phase, the base foot and the stance contacts (module docstring): with
    the rolling base the single-support foot rolling at x₀; else each stance foot held where the
    motion has it (``FootContact.at``, rolling, or flat past its sole)."""
    phases: list[Phase] = []
    bases: list[Side] = []
    contacts: list[tuple[FootContact, ...]] = []
    for i in range(q.shape[1]):
        side_i = Side.RIGHT if right_base[i] else Side.LEFT
        bases.append(side_i)
        if not ds[i]:
            phases.append(RIGHT_SUPPORT if side_i == "right" else LEFT_SUPPORT)
            if base == "rolling_foot":
                contacts.append((FootContact(side_i, "rolling", (float(x0[i]), 0.0)),))
                continue
        else:
            phases.append(DOUBLE_SUPPORT)
        qi = np.ascontiguousarray(q[:, i])
        feet = []
        for side in SIDES if ds[i] else (side_i,):
            try:
                feet.append(FootContact.at(model, qi, side, "rolling"))
            except ContactError:
                feet.append(FootContact.at(model, qi, side, "flat"))
        contacts.append(tuple(feet))
    return phases, bases, contacts


def switch_jumps(model: FullModel, gait: LegReference, trunk_rad: TrunkMotion = 0.0,
                 arm_rad: npt.ArrayLike = (0.0, 0.0, 0.0, 0.0)) -> tuple[SwitchJump, ...]:
    """The two feet's base solutions' differences at the two heel strikes of one cycle (left,
    then right): the jumps the double-support blend takes away (module docstring).

    Each is the new foot's chain minus the old foot's chain at the heel strike, both evaluated
    exactly at that instant (no finite differences). The nominal motion itself is C² there.
    """
    arms = np.asarray(arm_rad, dtype=float)
    plan = _Plan(model, gait, trunk_rad, arms)
    out = []
    for side, t in (("left", plan.hs["left"]), ("right", plan.hs["right"] + plan.T)):
        times = np.array([t])
        q, qd, qdd = _full_state(model, gait, times, trunk_rad, arms)
        new_side = Side.LEFT if side == "left" else Side.RIGHT
        old_side = Side(new_side).other
        if new_side == "left":
            x_new, x_old = plan.d_left, 0.0
        else:
            x_new, x_old = plan.stride, plan.d_left
        new = _base_from_foot(model, new_side, q, qd, qdd, np.array([x_new]))
        old = _base_from_foot(model, old_side, q, qd, qdd, np.array([x_old]))
        out.append(SwitchJump(float(t), new_side, new[0][:, 0] - old[0][:, 0],
                              new[1][:, 0] - old[1][:, 0], new[2][:, 0] - old[2][:, 0]))
    return tuple(out)
