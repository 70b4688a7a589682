"""A desired motion on flat stance feet: the paper's pinned stance ankle, walkable by a plant.

The paper's controller stands the robot on a *pinned* stance ankle with the foot flat (the
reduced model, §2.1). A plant whose stance foot lies flat on the ground (a welded contact whose
centre of pressure is checked to stay between heel and toe) is then fully actuated in single
support, and the scheme can track every joint — but only along a motion that keeps that foot
flat and still. Winter's joint angles do not: his feet roll from heel to toe, and a rolling
foot is underactuated (its angle is set by where the centre of pressure must be, not by the
ankle's tracking). This module builds, from the same gait (its timing, stride and COM height),
a motion that a flat-footed plant can follow exactly:

* **feet** — each foot lands flat (sole level) on its footprint, stays flat and still through
  its loading double support and single support, and at the other foot's heel strike starts to
  roll on its sole's toe arc (:mod:`sagittal.model.soles`, rolling without slip: ankle
  ``(x₀ − H(θ), h(θ))``), the foot angle θ_TO (2τ³ − τ⁴) reaching ``toe_off_foot_angle_rad``
  at its toe off with the rate that carries the ankle along. Footprints are half a stride
  apart, the stride ``stride_scale`` × the rolling gait's (Winter's kinematics on the model's
  legs) at Winter's cadence: a foot that stays flat must carry the body over the whole of its
  single support, and at Winter's full stride that needs a crouch (hip 18 cm lower, measured
  with the foot flat until its toe off; with the pre-swing roll the ZMP plan fails instead).
  Swing: the ankle and the foot angle by quintic Hermite curves from the toe-off state (the
  ankle's acceleration raised by ``lift_acceleration_m_s2``, so the foot leaves the ground) to the
  next footprint, arriving level with a downward ``touchdown_speed_m_s`` (a small designed
  impact: a foot aimed tangentially at the ground can hover and never land), the ankle lifted
  by a ``clearance_m`` bump (64 τ³(1 − τ)³);
* **hip height** — the ``winter_zmp`` base's (Winter's COM height,
  :func:`~sagittal.inverse.nominal_motion.nominal_motion`) lowered by the least drop D(t) (a
  four-harmonic series, |D̈| ≤ :data:`DROP_ACCELERATION_M_S2`, a linear programme) with which
  both legs reach their ankles with the knee bent at least ``min_knee_flexion_rad``. Measured,
  Winter subject, defaults: stride 0.776 m at 0.786 m/s, D from 0 to 23 mm
  (``base_drift[1]``), stance knee 10.6° at mid-stance;
* **hip forward motion** — solved so that the ZMP (eq. 19) follows a reference, as ZMP pattern
  generators do: under the flat stance foot from ``zmp_start_m`` ahead of the ankle at the
  other foot's toe off linearly to the ankle at its heel strike (where this foot starts to
  roll, its contact point under the ankle), in double support from the trailing foot's rolling
  contact point to the leading foot's point, the leading foot's share jumping to
  ``strike_load_share`` at its strike and growing linearly to 1
  (:func:`~sagittal.inverse.nominal_motion.zmp_transfer_weight`); the same share is the
  designed load transfer (``load_share``). On the plan's samples the ZMP follows the
  reference to 1.5 mm, except in the last ~2 ms before a strike, where the reference steps
  (up to 4 cm between samples: 80 harmonics cannot follow a step). The ZMP is affine in the
  hip's horizontal acceleration with everything else fixed; the acceleration is solved on
  :data:`PLAN_SAMPLES` samples of a cycle, fitted with harmonics, integrated exactly about the
  mean speed (stride / T), placed so its mean is zero (periodic), and the legs re-solved at the
  new hip, to a fixed point (:data:`PLAN_ITERATIONS`);
* **legs** — exact two-link inverse kinematics from hip to ankle, knee ahead of the hip–ankle
  line (anatomical), rates and accelerations by the chain rule (θ̇ = J⁻¹ ḋ,
  θ̈ = J⁻¹ (d̈ + Σ l e(θ) θ̇²)); trunk upright and arms hanging, as ``nominal_motion``.

Phases (Winter's events) and base foot (the foot that struck last) are those of
``nominal_motion``. The contacts are exact (:class:`~sagittal.model.contact.FootContact`):
flat from a foot's strike to the other's, then rolling until its toe off. The motion is C²
except at each heel strike (the swing foot's designed touchdown velocity, and the ZMP
reference's step) and C¹ at each toe off (the lift's acceleration step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import linprog

from sagittal.balance.zmp import zero_moment_point
from sagittal.conventions import SIDES, FloatArray, FullCoordinate, Side
from sagittal.errors import ParameterError
from sagittal.interpolation import QUINTIC_HERMITE
from sagittal.inverse.nominal_motion import (
    DOUBLE_SUPPORT,
    EVENT_TOLERANCE_S,
    LEFT_SUPPORT,
    RIGHT_SUPPORT,
    NominalMotion,
    Phase,
    nominal_motion,
    zmp_transfer_weight,
)
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel
from sagittal.model.soles import SoleGeometry, sole_geometry
from sagittal.reference.periodic import FourierSeries
from sagittal.reference.segment_reference import SegmentReference

__all__ = [
    "DROP_ACCELERATION_M_S2",
    "PLAN_ITERATIONS",
    "PLAN_SAMPLES",
    "PLAN_ZMP_TOLERANCE_M",
    "FlatFootGait",
    "clearance_bump",
    "flat_foot_motion",
    "place_leg",
    "transfer_share",
    "two_link_ik",
    "zmp_affine_in_hip_acceleration",
]

_HIP = {"right": FullCoordinate.RIGHT_HIP, "left": FullCoordinate.LEFT_HIP}
#: Samples of one cycle on which the hip's forward motion and drop are solved.
PLAN_SAMPLES = 400
#: Fixed-point iterations of the hip's forward motion (legs re-solved each time).
PLAN_ITERATIONS = 12
#: The planned ZMP may miss its reference by this much on the plan's samples [m]. Measured, the
#: largest misses are on a strike's sample and the one before, where the reference steps:
#: defaults 16 mm (10 mm elsewhere); the gait retimed onto a 5 ms control grid (period 0.99 s,
#: :meth:`~sagittal.reference.segment_reference.SegmentReference.on_grid`) 32 mm; Winter's full
#: stride (``stride_scale`` 1) 37 mm, refused.
PLAN_ZMP_TOLERANCE_M = 0.035
#: Harmonics of the hip's horizontal acceleration (the plan grid resolves up to 199).
_HARMONICS = 80
#: Harmonics of the hip's drop D(t), and the bound on its acceleration [m/s²].
_DROP_HARMONICS = 4
DROP_ACCELERATION_M_S2 = 2.0
#: Weight of the drop's harmonic amplitudes against its mean in the drop's programme (a tie-break
#: among the least-mean drops; measured: the same plan at 1e-3 and 1e-2).
_DROP_TIE_BREAK = 1e-3


@dataclass(frozen=True)
class FlatFootGait:
    """Settings of the flat-footed motion (module docstring); SI units.

    Attributes
    ----------
    min_knee_flexion_rad : float
        The least knee bend of either leg [rad] (sets the hip's drop).
    toe_off_foot_angle_rad : float
        Foot angle at toe off, toe down (< 0) [rad]; the foot rolls on its toe arc in
        pre-swing and must stay on it (above the toe edge's angle).
    clearance_m : float
        Peak lift of the swing foot above its Hermite path [m].
    touchdown_speed_m_s : float
        Downward speed of the swing foot at heel strike [m/s].
    zmp_start_m : float
        The designed ZMP ahead of the stance ankle at the start of single support [m]; it moves
        linearly to the ankle (0) by the other foot's strike, where the foot starts to roll.
    strike_load_share : float
        The leading foot's share of the load (and of the ZMP's transfer) right after its heel
        strike; it then grows linearly to 1 at the trailing foot's toe off. A share starting at
        0 leaves a just-landed foot unloaded, below any contact sensor's threshold.
    stride_scale : float
        The stride as a fraction of the rolling-foot gait's (Winter's kinematics on the model's
        legs), at Winter's cadence.
    lift_acceleration_m_s2 : float
        Upward acceleration the swing adds to the ankle's at toe off [m/s²]. With the swing's
        acceleration continuous (C²) the trailing foot's force only creeps back from 0 after its
        designed toe off, and the ground holds it (ideal walk: 9 ms late, the error growing to
        2e-2 rad); with the step, its force turns negative at the toe off and it
        leaves then (ideal walk over 2 cycles: 2.2e-3 rad).
    """

    min_knee_flexion_rad: float = math.radians(10.0)
    toe_off_foot_angle_rad: float = -0.45
    clearance_m: float = 0.04
    touchdown_speed_m_s: float = 0.1
    zmp_start_m: float = 0.0
    strike_load_share: float = 0.2
    stride_scale: float = 0.6
    lift_acceleration_m_s2: float = 2.0

    def __post_init__(self) -> None:
        for name, lo, hi, unit in (
            ("min_knee_flexion_rad", 0.0, 1.2, "rad"),
            ("toe_off_foot_angle_rad", -1.2, 0.0, "rad"),
            ("clearance_m", 0.0, 0.3, "m"),
            ("touchdown_speed_m_s", 0.0, 1.0, "m/s"),
            ("zmp_start_m", -0.2, 0.3, "m"),
            ("stride_scale", 0.1, 1.5, ""),
            ("strike_load_share", 0.0, 0.9, ""),
            ("lift_acceleration_m_s2", 0.0, 20.0, "m/s²"),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not (
                isinstance(value, int | float) and math.isfinite(value) and lo <= value <= hi
            ):
                raise ParameterError(name, value, f"a number in [{lo:g}, {hi:g}] {unit}")


def _e(theta: FloatArray) -> FloatArray:
    """The unit vector of a segment hanging at angle θ (CCW from the downward vertical), (2, ...)."""
    return np.array([np.sin(theta), -np.cos(theta)])


def two_link_ik(
    d: FloatArray, dd: FloatArray, ddd: FloatArray, thigh: float, shank: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Thigh and shank angles (2, n), rates and accelerations with ``thigh e(θ_t) + shank e(θ_s) = d``
    (hip → ankle), the knee ahead of the line."""
    rho = np.hypot(d[0], d[1])
    psi = np.arctan2(d[0], -d[1])
    beta = np.arccos(np.clip((rho**2 + thigh**2 - shank**2) / (2.0 * rho * thigh), -1.0, 1.0))
    alpha = np.arccos(np.clip((rho**2 + shank**2 - thigh**2) / (2.0 * rho * shank), -1.0, 1.0))
    th = np.array([psi + beta, psi - alpha])
    # J = ∂d/∂θ = [thigh e'(θ_t), shank e'(θ_s)], e' = (cos, sin); solved in closed form (2 × 2).
    a11, a21 = thigh * np.cos(th[0]), thigh * np.sin(th[0])
    a12, a22 = shank * np.cos(th[1]), shank * np.sin(th[1])
    det = a11 * a22 - a12 * a21

    def solve(b: FloatArray) -> FloatArray:
        return np.array([(a22 * b[0] - a12 * b[1]) / det, (a11 * b[1] - a21 * b[0]) / det])

    rate = solve(dd)
    centripetal = thigh * _e(th[0]) * rate[0] ** 2 + shank * _e(th[1]) * rate[1] ** 2
    return th, rate, solve(ddd + centripetal)


def clearance_bump(clearance: float, tau: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The swing's lift c · 64 τ³ (1 − τ)³ (``clearance`` at τ = ½, zero with its rate and
    acceleration at both ends) and its first two τ-derivatives."""
    tau = np.asarray(tau, dtype=float)
    return (
        clearance * 64.0 * tau**3 * (1.0 - tau) ** 3,
        clearance * 192.0 * tau**2 * (1.0 - tau) ** 2 * (1.0 - 2.0 * tau),
        clearance * 384.0 * tau * (1.0 - tau) * (1.0 - 5.0 * tau + 5.0 * tau**2),
    )


def _polynomial(c: FloatArray, tau: float) -> tuple[float, float, float]:
    """Σ c_k τᵏ and its first two τ-derivatives."""
    k = np.arange(c.size)
    return (
        float(c @ tau**k),
        float(c[1:] @ (k[1:] * tau ** (k[1:] - 1))),
        float(c[2:] @ (k[2:] * (k[2:] - 1) * tau ** (k[2:] - 2))),
    )


@dataclass(frozen=True)
class _Foot:
    """One foot's cycle, in time after its heel strike: flat until the other foot's strike
    (``roll_s``), rolling on its toe arc until its toe off (``stance_s``), then swing; footprints
    ``footprint_x + k · stride``; the swing's Hermite coefficients (x relative to the footprint)."""

    side: Side
    T: float
    strike_s: float
    roll_s: float
    stance_s: float
    footprint_x: float
    stride: float
    sole: SoleGeometry
    ankle_height: float
    swing: FloatArray  # (3, 6): x, y, θ

    def double_support_s(self, trailing: _Foot) -> float:
        """From this foot's heel strike to the ``trailing`` foot's toe off [s]."""
        return math.fmod(trailing.strike_s + trailing.stance_s - self.strike_s + 2 * self.T, self.T)

    def since(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(time since this foot's last heel strike, that stance's index k)."""
        rel = t - self.strike_s
        k = np.floor((rel + EVENT_TOLERANCE_S) / self.T)
        return rel - k * self.T, k

    def rolling(self, theta: float, rate: float, acc: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Ankle (x − footprint, y), rate and acceleration (2,) rolling at foot angle θ (x₀ = the
        footprint): a = (x₀ − H(θ), h(θ)), ȧ = (−h, h′) θ̇, ä = (−h, h′) θ̈ + (−h′, h″) θ̇²."""
        h, dh, ddh, _, H = self.sole.support(theta)
        return (
            np.array([-H, h]),
            np.array([-h, dh]) * rate,
            np.array([-h, dh]) * acc + np.array([-dh, ddh]) * rate**2,
        )


def _roll_angle(foot: _Foot, since: float, settings: FlatFootGait) -> tuple[float, float, float]:
    """Pre-swing foot angle θ_TO (2τ³ − τ⁴): from flat at rest, leaving at rate 2 θ_TO / D."""
    d = foot.stance_s - foot.roll_s
    tau = (since - foot.roll_s) / d
    th = settings.toe_off_foot_angle_rad
    return (
        th * (2 * tau**3 - tau**4),
        th * (6 * tau**2 - 4 * tau**3) / d,
        th * (12 * tau - 12 * tau**2) / d**2,
    )


def _feet(
    model: FullModel, gait: SegmentReference, stride: float, settings: FlatFootGait
) -> dict[Side, _Foot]:
    assert model.body is not None
    T = gait.period_s
    out = {}
    for side in SIDES:
        hs, to, other_hs = gait.heel_strike_s(side), gait.toe_off_s(side), gait.heel_strike_s(side.other)
        roll = math.fmod(other_hs - hs + 2.0 * T, T)
        stance = math.fmod(to - hs + 2.0 * T, T)
        if not 0.0 < roll < stance < T:
            raise ParameterError("gait", gait, "each toe off after the other foot's heel strike")
        leg = model.body.leg(side)
        sole = sole_geometry(leg.foot)
        if settings.toe_off_foot_angle_rad <= sole.edges[0].theta:
            raise ParameterError(
                "toe_off_foot_angle_rad",
                settings.toe_off_foot_angle_rad,
                f"an angle on the toe arc (above the toe edge's {sole.edges[0].theta:.3f} rad)",
            )
        probe = _Foot(side, T, hs, roll, stance, 0.0, stride, sole, leg.foot.ankle_height_m, np.zeros((3, 6)))
        theta = _roll_angle(probe, stance, settings)
        a, ad, add = probe.rolling(*theta)
        d = T - stance
        start = np.array(
            [
                [a[0], ad[0] * d, add[0] * d * d],
                [a[1], ad[1] * d, (add[1] + settings.lift_acceleration_m_s2) * d * d],
                [theta[0], theta[1] * d, theta[2] * d * d],
            ]
        )
        end = np.array(
            [
                [stride, 0.0, 0.0],
                [leg.foot.ankle_height_m, -settings.touchdown_speed_m_s * d, 0.0],
                [0.0, 0.0, 0.0],
            ]
        )
        swing = np.array([QUINTIC_HERMITE @ np.concatenate([start[i], end[i]]) for i in range(3)])
        # Footprints: right at 0 + k·stride, left at the phase of its strike.
        out[side] = _Foot(
            side,
            T,
            hs,
            roll,
            stance,
            stride * (math.fmod(hs + T, T) / T),
            stride,
            sole,
            leg.foot.ankle_height_m,
            swing,
        )
    return out


def _ankle(
    foot: _Foot, t: FloatArray, settings: FlatFootGait
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Ankle (x, y) (2, n) and foot angle (n,), each with rate and acceleration: (a, ȧ, ä, θ, θ̇, θ̈)."""
    since, k = foot.since(t)
    n = since.size
    a, ad, add = np.zeros((2, n)), np.zeros((2, n)), np.zeros((2, n))
    th, thd, thdd = np.zeros(n), np.zeros(n), np.zeros(n)
    x_fp = foot.footprint_x + k * foot.stride
    d = foot.T - foot.stance_s
    for i in range(n):
        s_i = float(since[i])
        if s_i < foot.roll_s - EVENT_TOLERANCE_S:  # flat and still on the footprint
            a[:, i] = (0.0, foot.ankle_height)
        elif s_i < foot.stance_s - EVENT_TOLERANCE_S:  # rolling on the toe arc about x₀ = the footprint
            th[i], thd[i], thdd[i] = _roll_angle(foot, s_i, settings)
            a[:, i], ad[:, i], add[:, i] = foot.rolling(th[i], thd[i], thdd[i])
        else:  # swing to the next footprint: Hermite, plus the clearance bump on y
            tau = (s_i - foot.stance_s) / d
            (x, xd, xdd), (y, yd, ydd), (f, fd, fdd) = (_polynomial(c, tau) for c in foot.swing)
            b, bd, bdd = clearance_bump(settings.clearance_m, tau)
            y, yd, ydd = y + float(b), yd + float(bd), ydd + float(bdd)
            a[:, i], ad[:, i], add[:, i] = (x, y), np.array([xd, yd]) / d, np.array([xdd, ydd]) / d**2
            th[i], thd[i], thdd[i] = f, fd / d, fdd / d**2
        a[0, i] += x_fp[i]
    return a, ad, add, th, thd, thdd


def _legs(
    model: FullModel,
    feet: dict[Side, _Foot],
    t: FloatArray,
    hip: tuple[FloatArray, FloatArray, FloatArray],
    settings: FlatFootGait,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """q, q̇, q̈ (13, n) with the base at ``hip`` and the legs reaching their ankles (trunk, arms 0)."""
    assert model.body is not None
    n = t.size
    q, qd, qdd = np.zeros((13, n)), np.zeros((13, n)), np.zeros((13, n))
    q[:2], qd[:2], qdd[:2] = hip
    for side in SIDES:
        leg = model.body.leg(side)
        a, ad, add, f, fd, fdd = _ankle(feet[side], t, settings)
        d = a - q[:2]
        rho = np.hypot(d[0], d[1])
        if np.any(rho >= leg.thigh.length_m + leg.shank.length_m):
            i = int(np.argmax(rho))
            raise ParameterError(
                "stride_scale",
                settings.stride_scale,
                f"a gait the {side} leg reaches on flat feet (at t = {t[i]:.3f} s the hip is "
                f"{rho[i]:.3f} m from the ankle, the leg {leg.thigh.length_m + leg.shank.length_m:.3f} m)",
            )
        if np.any(rho <= abs(leg.thigh.length_m - leg.shank.length_m)):
            i = int(np.argmin(rho))
            raise ParameterError(
                "stride_scale",
                settings.stride_scale,
                f"a gait the {side} leg can fold to (at t = {t[i]:.3f} s the hip is {rho[i]:.3f} m "
                "from the ankle)",
            )
        place_leg(model, side, (q, qd, qdd), d, (ad, add), (f, fd, fdd))
    return q, qd, qdd


def place_leg(
    model: FullModel,
    side: str,
    state: tuple[FloatArray, FloatArray, FloatArray],
    reach: FloatArray,
    ankle_rates: tuple[FloatArray, FloatArray],
    foot: tuple[FloatArray, FloatArray, FloatArray],
) -> None:
    """Fill the ``side`` leg's joints of ``state`` (q, q̇, q̈, each (13, n), base set, trunk 0)
    in place: two-link IK to the ankle at ``reach`` (hip → ankle, (2, n)) moving at
    ``ankle_rates`` (ȧ, ä (2, n)), the foot at angles ``foot`` (θ, θ̇, θ̈ (n,))."""
    assert model.body is not None
    leg = model.body.leg(side)
    q, qd, qdd = state
    th, th_d, th_dd = two_link_ik(
        reach, ankle_rates[0] - qd[:2], ankle_rates[1] - qdd[:2], leg.thigh.length_m, leg.shank.length_m
    )
    j = _HIP[side]
    # hip = θ_thigh − θ_trunk (trunk 0), knee = θ_shank − θ_thigh, ankle = θ_foot − θ_shank.
    for x, (thigh, shank), f in ((q, th, foot[0]), (qd, th_d, foot[1]), (qdd, th_dd, foot[2])):
        x[j], x[j + 1], x[j + 2] = thigh, shank - thigh, f - shank


def _hip_drop(
    model: FullModel,
    feet: dict[Side, _Foot],
    t: FloatArray,
    hip_x: FloatArray,
    hip_y: FloatArray,
    settings: FlatFootGait,
) -> FourierSeries:
    """D(t), the drop of ``hip_y`` with which both legs — on the ground and in swing — reach their
    ankles with the knee bent at least ``min_knee_flexion_rad`` (the least on average with a
    bounded vertical acceleration)."""
    need = _drop_needed(model, feet, t, hip_x, hip_y, settings)
    # The least mean drop D(t) = c₀ + Σ_k (a_k cos kωt + b_k sin kωt) that covers the need with its
    # acceleration |D̈| ≤ DROP_ACCELERATION_M_S2 (a linear programme): a drop that follows the need
    # closely (a 10-harmonic fit) swings the hip's vertical acceleration by ±25 m/s², beyond g.
    # The least mean alone leaves the harmonics a face of optima, and the solver's vertex on it
    # jumps between the plan's iterations, which then cycle (toe off moved by 0.2 ms, the ZMP
    # missed by 10 mm in mid single support against 1 mm): Σ |a_k| + |b_k| (slacks s_k),
    # weighted _DROP_TIE_BREAK, picks one.
    T = feet[Side.RIGHT].T
    w = 2.0 * math.pi / T
    k = np.arange(1, _DROP_HARMONICS + 1)
    cos, sin = np.cos(np.outer(t, k) * w), np.sin(np.outer(t, k) * w)
    basis = np.hstack([np.ones((t.size, 1)), cos, sin])
    accel = np.hstack([np.zeros((t.size, 1)), -((k * w) ** 2) * cos, -((k * w) ** 2) * sin])
    nc = basis.shape[1]
    cost = np.zeros(2 * nc - 1)
    cost[0] = 1.0
    cost[nc:] = _DROP_TIE_BREAK
    limit = np.full(t.size, DROP_ACCELERATION_M_S2)
    pad = np.zeros((t.size, nc - 1))
    eye = np.eye(nc - 1)
    split = np.hstack([np.zeros((nc - 1, 1)), eye])
    lp = linprog(
        cost,
        A_ub=np.vstack([np.hstack([-basis, pad]), np.hstack([accel, pad]), np.hstack([-accel, pad]),
                        np.hstack([split, -eye]), np.hstack([-split, -eye])]),
        b_ub=np.concatenate([-need, limit, limit, np.zeros(2 * (nc - 1))]),
        bounds=[(None, None)] * nc + [(0, None)] * (nc - 1),
        method="highs",
    )
    if not lp.success:
        raise ParameterError(
            "min_knee_flexion_rad",
            settings.min_knee_flexion_rad,
            f"a hip drop the stride allows with |D̈| <= {DROP_ACCELERATION_M_S2} m/s² ({lp.message})",
        )
    c = lp.x[:nc]
    n = _DROP_HARMONICS
    return FourierSeries(T, c[:1], c[1 : 1 + n, None], c[1 + n :, None], ("drop",))


def _drop_needed(
    model: FullModel,
    feet: dict[Side, _Foot],
    t: FloatArray,
    hip_x: FloatArray,
    hip_y: FloatArray,
    settings: FlatFootGait,
) -> FloatArray:
    """The least drop (n,) [m] of ``hip_y`` at which both legs reach their ankles with the knee
    bent by ``min_knee_flexion_rad``."""
    assert model.body is not None
    leg = model.body.right_leg
    a, b = leg.thigh.length_m, leg.shank.length_m
    reach = math.sqrt(a * a + b * b + 2.0 * a * b * math.cos(settings.min_knee_flexion_rad))
    need = np.zeros(t.size)
    for side in SIDES:
        ankle = _ankle(feet[side], t, settings)[0]
        dx = np.abs(hip_x - ankle[0])
        if np.any(dx >= reach):
            raise ParameterError(
                "min_knee_flexion_rad",
                settings.min_knee_flexion_rad,
                f"a knee bend the stride can be walked with on flat feet (the hip passes "
                f"{float(dx.max()):.3f} m from the ankle, the bent leg reaches {reach:.3f} m)",
            )
        need = np.maximum(need, hip_y - ankle[1] - np.sqrt(reach**2 - dx**2))
    return need


def transfer_share(tau: float, settings: FlatFootGait) -> float:
    """The leading foot's share in double support at τ ∈ [0, 1] (strike → trailing toe off)."""
    w0 = settings.strike_load_share
    return w0 + (1.0 - w0) * float(zmp_transfer_weight(np.array(tau)))


def _zmp_reference(
    feet: dict[Side, _Foot], t: FloatArray, leading: list[Side], settings: FlatFootGait
) -> FloatArray:
    """The designed ZMP x (n,) [m] (module docstring)."""
    z = np.empty(t.size)
    ankles = {s: _ankle(feet[s], t, settings) for s in SIDES}
    for i in range(t.size):
        lead, trail = leading[i], Side(leading[i]).other
        f, g = feet[lead], feet[trail]
        since = float(f.since(t[i : i + 1])[0][0])
        double = f.double_support_s(g)
        a_lead = float(ankles[lead][0][0, i])
        if since < double - EVENT_TOLERANCE_S:
            theta = float(ankles[trail][3][i])
            contact = float(ankles[trail][0][0, i]) - g.sole.support(theta)[1]  # a_x − h′(θ)
            w = transfer_share(since / double, settings)
            z[i] = (1.0 - w) * contact + w * (a_lead + settings.zmp_start_m)
        else:
            r = (since - double) / (f.roll_s - double)
            z[i] = a_lead + (1.0 - r) * settings.zmp_start_m
    return z


def _hip(
    t: FloatArray,
    speed: float,
    place: float,
    x_path: FourierSeries,
    height: NominalMotion,
    drop: FourierSeries,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Hip (x, y) (2, n), rates and accelerations at ``t``: x = speed t + the path + the placement,
    y = the ``height`` motion's hip (sampled at ``t``) minus the drop."""
    xs, dr = x_path.evaluate(t), drop.evaluate(t)
    y = FullCoordinate.HIP_Y
    return (
        np.array([speed * t + xs.q[0] + place, height.q[y] - dr.q[0]]),
        np.array([speed + xs.qd[0], height.qd[y] - dr.qd[0]]),
        np.array([xs.qdd[0], height.qdd[y] - dr.qdd[0]]),
    )


def zmp_affine_in_hip_acceleration(
    model: FullModel, q: FloatArray, qd: FloatArray, qdd: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """ZMP x (eq. 19) of states (13, n) with the hip's horizontal acceleration 0, and its slope
    in that acceleration (n,): everything else fixed, the ZMP is affine in it."""
    n = q.shape[1]
    z0, slope = np.empty(n), np.empty(n)
    for i in range(n):
        qi, vi, ai = (np.ascontiguousarray(x[:, i]) for x in (q, qd, qdd))
        ai[0] = 0.0
        z0[i] = zero_moment_point(model, qi, vi, ai).x
        ai[0] = 1.0
        slope[i] = zero_moment_point(model, qi, vi, ai).x - z0[i]
    return z0, slope


def flat_foot_motion(
    model: FullModel, gait: SegmentReference, t: npt.ArrayLike, settings: FlatFootGait | None = None
) -> NominalMotion:
    """The flat-footed desired motion at times t (module docstring).

    Parameters
    ----------
    model : FullModel
        Built from BodyParameters (leg lengths, ankle height, soles).
    gait : SegmentReference
        E.g. :func:`~sagittal.reference.segment_reference.builtin_segment_reference`: its events,
        stride (through the ``winter_zmp`` base) and COM height.
    t : float or array, shape (n,)
        Times from a right heel strike [s]; any values (the motion repeats every period,
        translated by a stride).
    settings : FlatFootGait, optional

    Returns
    -------
    NominalMotion
        ``base_drift`` holds (hip x − the ``winter_zmp`` hip x, −Δ); ``zmp_reference_x_m`` the
        designed ZMP; the violations and slip are 0 in double support (NaN in single support).

    Raises
    ------
    ParameterError
        For times that are not finite, a model without a body, or a stride the legs cannot walk
        on flat feet with these settings.
    """
    settings = FlatFootGait() if settings is None else settings
    times = np.atleast_1d(np.asarray(t, dtype=float))
    if times.ndim != 1 or not np.all(np.isfinite(times)):
        raise ParameterError("t", t, "finite times [s], a scalar or a 1-D array")
    if model.body is None:
        raise ParameterError("model", model, "a FullModel built from BodyParameters")
    T = gait.period_s
    grid = np.arange(PLAN_SAMPLES) * (T / PLAN_SAMPLES)
    # One call for the plan's samples and the asked times (each call re-solves the ZMP base).
    both = nominal_motion(model, gait, np.concatenate([grid, times]), base="winter_zmp")
    ref, base = both.samples(slice(0, PLAN_SAMPLES)), both.samples(slice(PLAN_SAMPLES, None))
    stride = ref.stride_m * settings.stride_scale
    feet = _feet(model, gait, stride, settings)
    speed = stride / T
    place, x_path, drop_path = _planned_hip(model, feet, grid, T, ref, speed, settings)
    q, qd, qdd = _legs(model, feet, times, _hip(times, speed, place, x_path, base, drop_path), settings)
    q[FullCoordinate.RIGHT_SHOULDER :] = base.q[FullCoordinate.RIGHT_SHOULDER :]
    return _flat_foot_record(times, base, (q, qd, qdd), feet, stride, T, settings)


def _flat_foot_record(
    times: FloatArray,
    base: NominalMotion,
    motion: tuple[FloatArray, FloatArray, FloatArray],
    feet: dict[Side, _Foot],
    stride: float,
    T: float,
    settings: FlatFootGait,
) -> NominalMotion:
    """The motion (q, q̇, q̈) with its supports, designed ZMP and drift from the ``winter_zmp``
    base; the violations and slip 0 in double support, NaN in single support."""
    q, qd, qdd = motion
    phases, contacts, share = _supports(feet, times, base.base_side, settings)
    zmp = _zmp_reference(feet, times, list(base.base_side), settings)
    ds = np.array([p == DOUBLE_SUPPORT for p in phases])
    zero_ds = np.where(ds, 0.0, np.nan) * np.ones((2, 1))
    drift = q[:2] - base.q[:2]
    return NominalMotion(
        times,
        base.cycle_fraction,
        q,
        qd,
        qdd,
        tuple(phases),
        base.base_side,
        tuple(contacts),
        zero_ds,
        zero_ds.copy(),
        stride,
        T,
        zero_ds.copy(),
        share,
        drift,
        zmp,
        0.0,
    )


def _planned_hip(
    model: FullModel,
    feet: dict[Side, _Foot],
    grid: FloatArray,
    T: float,
    ref: NominalMotion,
    speed: float,
    settings: FlatFootGait,
) -> tuple[float, FourierSeries, FourierSeries]:
    """The hip's plan on the plan's samples ``grid`` (module docstring): its placement [m], its
    x path about the mean speed and its drop path, by the fixed point hip x (a Fourier series
    about the mean speed, plus a placement) → legs → ZMP; checked to have converged. ``T``: the
    gait's period [s]; ``ref``: the ``winter_zmp`` motion on the grid."""
    leading = list(ref.base_side)
    z_ref = _zmp_reference(feet, grid, leading, settings)
    x_path = FourierSeries(T, np.zeros(1), np.zeros((_HARMONICS, 1)), np.zeros((_HARMONICS, 1)), ("x",))
    place = float(np.mean(ref.q[FullCoordinate.HIP_X] - speed * grid))
    for _ in range(PLAN_ITERATIONS):
        xs = x_path.evaluate(grid)
        drop = _hip_drop(
            model, feet, grid, speed * grid + xs.q[0] + place, ref.q[FullCoordinate.HIP_Y], settings
        )
        hip = _hip(grid, speed, place, x_path, ref, drop)
        q, qd, qdd = _legs(model, feet, grid, hip, settings)
        z0, slope = zmp_affine_in_hip_acceleration(model, q, qd, qdd)
        # A placement shift s moves the ZMP by s (a translation); it makes the mean acceleration 0.
        shift = float(np.mean((z_ref - z0) / slope) / np.mean(1.0 / slope))
        accel = (z_ref - z0 - shift) / slope
        fit = FourierSeries.fit(grid, accel[None, :], T, _HARMONICS)
        w2 = (fit.fundamental_rad_s * np.arange(1, _HARMONICS + 1)) ** 2
        x_path = FourierSeries(T, np.zeros(1), -fit.cosine / w2[:, None], -fit.sine / w2[:, None], ("x",))
        place += shift
    xs = x_path.evaluate(grid)
    drop_path = _hip_drop(
        model, feet, grid, speed * grid + xs.q[0] + place, ref.q[FullCoordinate.HIP_Y], settings
    )
    # The plan must have converged: the ZMP of the final motion on the plan's samples.
    q, qd, qdd = _legs(model, feet, grid, _hip(grid, speed, place, x_path, ref, drop_path), settings)
    z0, slope = zmp_affine_in_hip_acceleration(model, q, qd, qdd)
    miss = float(np.abs(z0 + slope * qdd[FullCoordinate.HIP_X] - z_ref).max())
    if miss > PLAN_ZMP_TOLERANCE_M:
        raise ParameterError(
            "stride_scale",
            settings.stride_scale,
            f"a gait whose ZMP plan converges (its ZMP misses the reference by {miss:.3f} m)",
        )
    return place, x_path, drop_path


def _supports(
    feet: dict[Side, _Foot], times: FloatArray, leading: tuple[Side, ...], settings: FlatFootGait
) -> tuple[list[Phase], list[tuple[FootContact, ...]], FloatArray]:
    """At each of the times: the phase, the stance contacts (flat, then rolling in pre-swing) and
    the feet's designed load shares (2, n) (right, left)."""
    phases: list[Phase] = []
    contacts: list[tuple[FootContact, ...]] = []
    share = np.zeros((2, times.size))
    for i in range(times.size):
        on: list[FootContact] = []
        for side in SIDES:
            f = feet[side]
            since, k = f.since(times[i : i + 1])
            if since[0] >= f.stance_s - EVENT_TOLERANCE_S:
                continue
            x_fp = float(f.footprint_x + k[0] * f.stride)
            if since[0] < f.roll_s - EVENT_TOLERANCE_S:
                on.append(FootContact(side, "flat", (x_fp, f.ankle_height, 0.0)))
            else:
                on.append(FootContact(side, "rolling", (x_fp, 0.0)))
        contacts.append(tuple(on))
        if len(on) == 2:
            phases.append(DOUBLE_SUPPORT)
            lead = leading[i]
            f = feet[lead]
            trail = feet[Side(lead).other]
            w = transfer_share(float(f.since(times[i : i + 1])[0][0]) / f.double_support_s(trail), settings)
            share[SIDES.index(lead), i], share[SIDES.index(Side(lead).other), i] = w, 1.0 - w
        else:
            phases.append(RIGHT_SUPPORT if on[0].side == "right" else LEFT_SUPPORT)
            share[SIDES.index(on[0].side), i] = 1.0
    return phases, contacts, share
