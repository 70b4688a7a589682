"""Gait initiation: a desired motion from standing still into the flat-footed walking cycle.

The paper starts its walk from standing at zero angles. A body at rest over its feet cannot be
blended into a cycle that moves at 0.8 m/s: the ground must push the centre of mass forward, so
the centre of pressure must lie *behind* it (an inverted pendulum of height z has
ẍ = g (x − p) / z), and one foot length allows little of that. Measured on the linear inverted
pendulum of the default cycle (COM 0.8 m high): joining the cycle at its first left heel strike
after a half step, the centre of pressure would have to lie 28 cm behind the ankle; after two
steps the plan keeps it 2–3 cm inside the soles. People start a walk the same way (Brenière &
Do 1986): the centre of pressure moves back towards the heels, the body falls forward, and the
first steps catch it. This module plans two steps from standing to the cycle of
:func:`~sagittal.inverse.flat_foot_motion.flat_foot_motion`, on the gait clock of that cycle:

* **start** (``t₀ = t_L1 − first_stance_s``) — standing on both flat feet side by side at R0, at
  rest, the knees bent by the cycle's least knee flexion (:func:`standing_pose`), the weight on
  the right foot (a sagittal model shifts weight by the load split alone), the left foot resting
  on the ground unloaded;
* **first step** — the left foot lifts ``first_swing_s`` before ``t_L1``, the cycle's left heel
  strike one cycle before the join, and lands on the cycle's footprint L1 there, ``step_m`` ahead
  of R0, with the cycle's touchdown speed (quintic Hermite curves and the clearance bump);
* **second step** — the right foot rolls on its toe arc through the double support as in the
  cycle (the cycle's own roll, moved to R0), then swings to the cycle's footprint R2, landing at
  the cycle's right heel strike ``t_R2``;
* **join** — from then on every foot moves as the cycle's; the left foot already from its
  landing at L1 (its footprint and timing are the cycle's). The plan ends at the cycle's next left
  heel strike ``t_J`` (the state there: the cycle's);
* **hip height, arms** — the cycle's from ``t_L1`` on; before, quintic Hermite curves from the
  standing pose at rest to the cycle's state at ``t_L1``; trunk upright;
* **hip forward motion** — the ZMP (eq. 19) is affine in the hip's horizontal acceleration with
  everything else fixed (as in :mod:`~sagittal.inverse.flat_foot_motion`), and a translation of
  the body moves it by as much: z ≈ z₀ + (x − x_old) + s ẍ. The acceleration is piecewise linear
  on nodes :data:`PLAN_SPACING_S` apart, integrated exactly, starts at 0 (the standing body's ZMP
  is its centre of mass) and ends at the cycle's acceleration, with the cycle's hip position and
  speed at ``t_J``: a quadratic programme (scipy's SLSQP) keeps the ZMP inside the support —
  the stance sole less ``margin_m``; in double support the trailing foot's rolling contact point
  and the leading sole, weighted by the designed load transfer (the cycle's, from
  ``strike_load_share``) — as near the support's middle as ``smoothing`` × the hip's jerk allows;
  the legs are re-solved at the new hip, to a fixed point (:data:`PLAN_ITERATIONS`);
* **legs** — exact two-link inverse kinematics to the ankles
  (:func:`~sagittal.inverse.flat_foot_motion.place_leg`).

A start that cannot be planned (the ZMP cannot stay on the soles, a leg cannot reach) is
refused with a :class:`~sagittal.errors.ParameterError` naming the setting.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, linprog, minimize

from sagittal.balance.zmp import zero_moment_point
from sagittal.conventions import FloatArray, FullCoordinate, Side
from sagittal.errors import ParameterError
from sagittal.interpolation import quintic_hermite
from sagittal.inverse.flat_foot_motion import (
    DROP_ACCELERATION_M_S2,
    FlatFootGait,
    clearance_bump,
    place_leg,
    transfer_share,
    zmp_affine_in_hip_acceleration,
)
from sagittal.inverse.nominal_motion import (
    DOUBLE_SUPPORT,
    EVENT_TOLERANCE_S,
    LEFT_SUPPORT,
    RIGHT_SUPPORT,
    NominalMotion,
    Phase,
)
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel
from sagittal.model.soles import sole_geometry
from sagittal.params.body import BodyParameters
from sagittal.reference.segment_reference import SegmentReference

__all__ = ["PLAN_ITERATIONS", "PLAN_SPACING_S", "GaitInitiation", "StartTimes", "initiation_motion",
           "standing_pose"]

#: Spacing of the nodes of the hip's piecewise-linear forward acceleration [s].
PLAN_SPACING_S = 0.01
#: Fixed-point iterations of the plan (legs re-solved at the new hip).
PLAN_ITERATIONS = 6
#: Terms of the hip's drop.
_DROP_TERMS = 8
_HIP = {"right": FullCoordinate.RIGHT_HIP, "left": FullCoordinate.LEFT_HIP}
_ARMS = slice(FullCoordinate.RIGHT_SHOULDER, 13)
Triple = tuple[FloatArray, FloatArray, FloatArray]
#: A desired state of the cycle at a gait-clock time: (q, q̇, q̈), (13,) each.
Cycle = Callable[[float], Triple]


@dataclass(frozen=True)
class GaitInitiation:
    """How a walk starts from standing (module docstring).

    Attributes
    ----------
    first_stance_s : float
        From standing still to the first (left) heel strike [s].
    first_swing_s : float
        The first step's swing: the left foot lifts this long before its heel strike [s].
    step_m : float
        The first step's length, R0 → L1 [m].
    smoothing : float
        Weight of the hip's jerk [m/s³] against the ZMP's distance from the support's middle [m]
        [s⁶].
    margin_m : float
        The planned ZMP stays this far inside the soles [m].
    """

    first_stance_s: float = 0.8
    first_swing_s: float = 0.45
    step_m: float = 0.3
    smoothing: float = 1e-7
    margin_m: float = 0.02

    def __post_init__(self) -> None:
        for name, lo, hi in (("first_stance_s", 0.2, 5.0), ("first_swing_s", 0.1, 5.0), ("step_m", 0.0, 1.0),
                             ("smoothing", 0.0, 1.0), ("margin_m", 0.0, 0.05)):
            value = getattr(self, name)
            if isinstance(value, bool) or not (isinstance(value, int | float) and math.isfinite(value)
                                               and lo <= value <= hi):
                raise ParameterError(name, value, f"a number in [{lo:g}, {hi:g}]")
        if self.first_swing_s > self.first_stance_s:
            raise ParameterError("first_swing_s", self.first_swing_s,
                                 f"at most first_stance_s = {self.first_stance_s:g} s")


@dataclass(frozen=True)
class StartTimes:
    """The start's events on the cycle's gait clock [s]: standing (``start``), the left foot's lift
    and strike (``left_lift``, ``left_strike`` = t_L1), the right foot's toe off and strike
    (``right_toe_off``, ``right_strike`` = t_R2), the left's toe off and the join (``left_toe_off``,
    ``join`` = t_J)."""

    start: float
    left_lift: float
    left_strike: float
    right_toe_off: float
    right_strike: float
    left_toe_off: float
    join: float

    @classmethod
    def of(cls, gait: SegmentReference, settings: GaitInitiation) -> StartTimes:
        """The events of the first start on the gait clock at or after 0 (the cycle's left heel strike
        a whole number of periods later than the start needs)."""
        T = gait.period_s
        hs_l, to_r, to_l = gait.heel_strike_s("left"), gait.toe_off_s("right"), gait.toe_off_s("left")
        n = max(0, math.ceil((settings.first_stance_s - hs_l) / T))
        t_l1 = hs_l + n * T
        t_r2 = math.ceil(t_l1 / T) * T  # the right heel strike after it (right strikes at k T)
        return cls(t_l1 - settings.first_stance_s, t_l1 - settings.first_swing_s, t_l1,
                   to_r + math.floor(t_l1 / T) * T, t_r2, to_l + t_r2, hs_l + t_r2)


def standing_pose(body: BodyParameters, x_m: float, knee_rad: float) -> FloatArray:
    """q (13,): standing on both flat feet with the ankles at ``x_m`` under the hip, the soles on
    the ground (y = 0), trunk upright, arms hanging, the knees bent by ``knee_rad`` (thigh and
    shank tilted so the ankle stays under the hip). Straight knees would make the two-footed
    stance a singular closed chain: the vertical load split between two straight legs is then
    set by nothing but round-off."""
    leg = body.right_leg
    a, b = leg.thigh.length_m, leg.shank.length_m
    # thigh at +α, shank at −β from the vertical, α + β = κ, the ankle under the hip: a sin α = b sin β.
    alpha = float(brentq(lambda x: a * math.sin(x) - b * math.sin(knee_rad - x), 0.0, knee_rad))
    beta = knee_rad - alpha
    q = np.zeros(13)
    q[0] = x_m
    q[1] = a * math.cos(alpha) + b * math.cos(beta) + leg.foot.ankle_height_m
    for hip in (FullCoordinate.RIGHT_HIP, FullCoordinate.LEFT_HIP):
        q[hip], q[hip + 1], q[hip + 2] = alpha, -knee_rad, beta
    return q


def _ankles(model: FullModel, side: str, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> Triple:
    """The ``side`` ankle's (x, y, foot angle), rates and accelerations (3, n) of states (13, n)."""
    assert model.body is not None
    leg = model.body.leg(side)
    j = _HIP[side]
    trunk = FullCoordinate.TRUNK
    # thigh = trunk + hip, shank = thigh + knee, foot = shank + ankle (absolute, CCW from down).
    (th, sh, ft), (th_d, sh_d, ft_d), (th_dd, sh_dd, ft_dd) = (
        np.cumsum(np.array([x[trunk] + x[j], x[j + 1], x[j + 2]]), axis=0) for x in (q, qd, qdd))
    r, rd, rdd = q[:2].copy(), qd[:2].copy(), qdd[:2].copy()
    for length, theta, rate, acc in ((leg.thigh.length_m, th, th_d, th_dd),
                                     (leg.shank.length_m, sh, sh_d, sh_dd)):
        e = np.array([np.sin(theta), -np.cos(theta)])
        de = np.array([np.cos(theta), np.sin(theta)])
        r += length * e
        rd += length * de * rate
        rdd += length * (de * acc - e * rate**2)
    return np.vstack([r, ft]), np.vstack([rd, ft_d]), np.vstack([rdd, ft_dd])


def _hermite(start: Triple, end: Triple, s: FloatArray, duration: float) -> Triple:
    """Quintic Hermite curves (m, n) from (p, ṗ, p̈) (m,) at s = 0 to those at s = ``duration``,
    held (at rest) outside."""
    tau = np.clip(s / duration, 0.0, 1.0)
    rows = [quintic_hermite(np.array([start[0][i], start[1][i] * duration, start[2][i] * duration**2,
                                      end[0][i], end[1][i] * duration, end[2][i] * duration**2]), tau)
            for i in range(len(start[0]))]
    # From the curve's first instant on: its start state at s = 0 (zeroed there, the right
    # swing's first sample — the toe off, on the control grid — would have its rates at rest).
    inside = (s >= 0.0) & (s < duration)
    return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]) / duration * inside,
            np.array([r[2] for r in rows]) / duration**2 * inside)


def _swing(start: Triple, end: Triple, s: FloatArray, duration: float, clearance: float) -> Triple:
    """A swing (3, n): Hermite curves of (x, y, foot angle), y lifted by the cycle's clearance
    bump c · 64 τ³ (1 − τ)³."""
    x, xd, xdd = _hermite(start, end, s, duration)
    b, bd, bdd = clearance_bump(clearance, np.clip(s / duration, 0.0, 1.0))
    x[1] += b
    xd[1] += bd / duration
    xdd[1] += bdd / duration**2
    return x, xd, xdd


def _drop_basis(t: FloatArray, start: float, end: float) -> Triple:
    """The hip drop's basis (n, K) and its first two time derivatives: (τ (1 − τ))³ P_k(2τ − 1),
    Legendre P_k, k < :data:`_DROP_TERMS`, τ = (t − start)/(end − start): zero with its rate and
    acceleration at both ends (the start at rest, the join on the cycle)."""
    d = end - start
    tau = np.clip((np.asarray(t, dtype=float) - start) / d, 0.0, 1.0)
    w = tau * (1.0 - tau)
    # w³ and its τ-derivatives (w′ = 1 − 2τ, w″ = −2).
    bump = (w**3, 3 * w**2 * (1 - 2 * tau), 6 * w * (1 - 2 * tau) ** 2 - 6 * w**2)
    out = []
    for order in range(3):
        cols = []
        for k in range(_DROP_TERMS):
            p = np.polynomial.legendre.Legendre.basis(k)
            # Leibniz: (b P(2τ − 1))^(order) = Σ_j C(order, j) b^(order − j) 2^j P^(j).
            cols.append(sum(math.comb(order, j) * bump[order - j] * 2.0**j * p.deriv(j)(2 * tau - 1)
                            for j in range(order + 1)) / d**order)
        out.append(np.array(cols).T)
    return out[0], out[1], out[2]


def _integration_matrices(h: float, n: int) -> tuple[FloatArray, FloatArray]:
    """(Gv, Gx) (n, n): speed and position at the nodes of a piecewise-linear acceleration a on n
    nodes h apart, from rest at the origin: v = Gv a, x = Gx a (exact)."""
    gv, gx = np.zeros((n, n)), np.zeros((n, n))
    for k in range(n - 1):
        gv[k + 1] = gv[k]
        gv[k + 1, k : k + 2] += h / 2.0
        gx[k + 1] = gx[k] + h * gv[k]
        gx[k + 1, k] += h * h / 3.0
        gx[k + 1, k + 1] += h * h / 6.0
    return gv, gx


def _between(a: FloatArray, h: float, s: FloatArray, gv: FloatArray, gx: FloatArray) -> Triple:
    """Position, speed and acceleration at times ``s`` of the piecewise-linear acceleration ``a`` on
    nodes h apart, from rest at the origin (exact: a cubic on each interval)."""
    k = np.clip(np.floor(s / h).astype(int), 0, a.size - 2)
    u = s - k * h
    slope = (a[k + 1] - a[k]) / h
    v_k, x_k = gv[k] @ a, gx[k] @ a
    return (x_k + v_k * u + a[k] * u**2 / 2.0 + slope * u**3 / 6.0, v_k + a[k] * u + slope * u**2 / 2.0,
            a[k] + slope * u)


@dataclass(frozen=True)
class _Frame:
    """Everything of the start at n times but the hip's forward motion and drop.

    ``ankles``: side → (x, y, foot angle) (3, n) with rates and accelerations; ``rows``: hip
    height and arms (5, n) (before the drop); ``lo``/``hi``: the ZMP's bounds (n,) [m] with the
    margin; ``share``: the designed load (2, n) [right, left]; ``drop``: the drop's basis."""

    times: FloatArray
    ankles: dict[str, Triple]
    rows: Triple
    lo: FloatArray
    hi: FloatArray
    contacts: tuple[tuple[FootContact, ...], ...]
    share: FloatArray
    leading: tuple[str, ...]
    drop: Triple


_ROWS = [FullCoordinate.HIP_Y, *range(FullCoordinate.RIGHT_SHOULDER, 13)]


def _frame(model: FullModel, cycle: Cycle, e: StartTimes, standing: FloatArray, fp: dict[str, float],
           stride: float, flat: FlatFootGait, settings: GaitInitiation, times: FloatArray,
           end: float) -> _Frame:
    """The start's feet, hip height, arms and support at ``times`` (module docstring)."""
    states = [np.array(x).T for x in zip(*(cycle(float(t)) for t in times), strict=True)]  # 3 × (13, n)
    ankles = _start_ankles(model, cycle, e, fp, stride, flat, times, states)
    # Hip height and arms: a Hermite curve from standing at rest to the cycle's at t_L1.
    early = times < e.left_strike - EVENT_TOLERANCE_S
    rows = [x[_ROWS] for x in states]
    at_strike = tuple(x[_ROWS] for x in cycle(e.left_strike))
    blend = _hermite((standing[_ROWS], np.zeros(5), np.zeros(5)), at_strike,  # type: ignore[arg-type]
                     times - e.start, e.left_strike - e.start)
    for x, y in zip(rows, blend, strict=True):
        x[:, early] = y[:, early]
    lo, hi, contacts, share, leading = _start_support(model, e, fp, flat, settings, times, ankles)
    return _Frame(times, ankles, (rows[0], rows[1], rows[2]), lo, hi, contacts, share, leading,
                  _drop_basis(times, e.start, end))


def _start_ankles(model: FullModel, cycle: Cycle, e: StartTimes, fp: dict[str, float], stride: float,
                  flat: FlatFootGait, times: FloatArray, states: list[FloatArray]) -> dict[str, Triple]:
    """Each ankle's (x, y, foot angle) (3, n), rates and accelerations at ``times``: the cycle's
    (``states``, (q, q̇, q̈) (13, n) each) from the foot's strike into it, the start's own before."""
    assert model.body is not None
    h = model.body.right_leg.foot.ankle_height_m
    rest = (np.array([fp["R0"], h, 0.0]), np.zeros(3), np.zeros(3))
    landing = np.array([0.0, -flat.touchdown_speed_m_s, 0.0])
    # Left: the first swing, from rest beside the right foot to L1; the cycle's from its strike.
    left = [np.array(x) for x in _ankles(model, "left", *states)]
    swing = _swing(rest, (np.array([fp["L1"], h, 0.0]), landing, np.zeros(3)), times - e.left_lift,
                   e.left_strike - e.left_lift, flat.clearance_m)
    # An event's own sample opens the phase after it, whichever way the event time rounded.
    tol = EVENT_TOLERANCE_S
    early = times < e.left_strike - tol
    for x, y in zip(left, swing, strict=True):
        x[:, early] = y[:, early]
    # Right: still at R0; the cycle's roll moved to R0; a swing to R2; the cycle's from its strike.
    right = [np.array(x) for x in _ankles(model, "right", *states)]
    shift = np.array([[fp["R0"] - (fp["R2"] - stride)], [0.0], [0.0]])
    off = _ankles(model, "right", *(x[:, None] for x in cycle(e.right_toe_off)))
    lift = np.array([0.0, flat.lift_acceleration_m_s2, 0.0])  # as the cycle's swings leave
    swing = _swing((off[0][:, 0] + shift[:, 0], off[1][:, 0], off[2][:, 0] + lift),
                   (np.array([fp["R2"], h, 0.0]), landing, np.zeros(3)), times - e.right_toe_off,
                   e.right_strike - e.right_toe_off, flat.clearance_m)
    still = times < e.left_strike - tol
    rolling = (times >= e.left_strike - tol) & (times < e.right_toe_off - tol)
    swinging = (times >= e.right_toe_off - tol) & (times < e.right_strike - tol)
    right[0][:, rolling] += shift
    for x, y, r in zip(right, swing, rest, strict=True):
        x[:, still] = r[:, None]
        x[:, swinging] = y[:, swinging]
    return {"right": (right[0], right[1], right[2]), "left": (left[0], left[1], left[2])}


def _start_support(model: FullModel, e: StartTimes, fp: dict[str, float], flat: FlatFootGait,
                   settings: GaitInitiation, times: FloatArray, ankles: dict[str, Triple]
                   ) -> tuple[FloatArray, FloatArray, tuple[tuple[FootContact, ...], ...], FloatArray,
                              tuple[str, ...]]:
    """The support at ``times`` (module docstring): the ZMP's bounds lo, hi (n,) [m] with the
    margin, the contacts, the designed load (2, n) [right, left] and the leading feet."""
    assert model.body is not None
    n = times.size
    h = model.body.right_leg.foot.ankle_height_m
    tol = EVENT_TOLERANCE_S
    foot = model.body.right_leg.foot
    m = settings.margin_m
    lo, hi, share = np.empty(n), np.empty(n), np.zeros((2, n))
    contacts, leading = [], []
    soles = {s: sole_geometry(model.body.leg(s).foot) for s in ("right", "left")}
    for i, t in enumerate(times):
        if t < e.left_strike - tol:
            stance, trail, tau, on = "R0", None, 0.0, [FootContact(Side.RIGHT, "flat", (fp["R0"], h, 0.0))]
        elif t < e.right_toe_off - tol:
            tau = (t - e.left_strike) / (e.right_toe_off - e.left_strike)
            stance, trail = "L1", "right"
            on = [FootContact(Side.RIGHT, "rolling", (fp["R0"], 0.0)),
                  FootContact(Side.LEFT, "flat", (fp["L1"], h, 0.0))]
        elif t < e.right_strike - tol:
            stance, trail, tau, on = "L1", None, 0.0, [FootContact(Side.LEFT, "flat", (fp["L1"], h, 0.0))]
        elif t < e.left_toe_off - tol:
            tau = (t - e.right_strike) / (e.left_toe_off - e.right_strike)
            stance, trail = "R2", "left"
            on = [FootContact(Side.RIGHT, "flat", (fp["R2"], h, 0.0)),
                  FootContact(Side.LEFT, "rolling", (fp["L1"], 0.0))]
        else:
            stance, trail, tau, on = "R2", None, 0.0, [FootContact(Side.RIGHT, "flat", (fp["R2"], h, 0.0))]
        lead = "left" if stance == "L1" else "right"
        w, contact = 1.0, 0.0
        if trail is not None:
            # The rolling trailing foot presses at its contact point, the ankle less h′(θ).
            w = transfer_share(tau, flat)
            a = ankles[trail][0][:, i]
            contact = float(a[0]) - soles[trail].support(float(a[2]))[1]
            share[0 if trail == "right" else 1, i] = 1.0 - w
        share[0 if lead == "right" else 1, i] = w
        lo[i] = (1.0 - w) * contact + w * (fp[stance] - foot.heel_m + m)
        hi[i] = (1.0 - w) * contact + w * (fp[stance] + foot.toe_m - m)
        contacts.append(tuple(sorted(on, key=lambda c: c.side != "right")))
        leading.append(lead)
    return lo, hi, tuple(contacts), share, tuple(leading)


def _state(model: FullModel, frame: _Frame, hip_x: Triple, drop: FloatArray, strict: bool, field: str,
           value: float) -> Triple:
    """q, q̇, q̈ (13, n): the hip at ``hip_x`` (3 × (n,)), lowered by the drop, the legs reaching
    their ankles by two-link inverse kinematics, trunk upright. ``strict=False`` (the plan's
    iterates) stretches a leg that cannot reach to 0.999 of its length instead of refusing."""
    assert model.body is not None
    n = frame.times.size
    q, qd, qdd = np.zeros((13, n)), np.zeros((13, n)), np.zeros((13, n))
    for x, hx, r, b in zip((q, qd, qdd), hip_x, frame.rows, frame.drop, strict=True):
        x[0] = hx
        x[_ROWS] = r
        x[FullCoordinate.HIP_Y] -= b @ drop
    for side, (a, ad, add) in frame.ankles.items():
        leg = model.body.leg(side)
        reach = leg.thigh.length_m + leg.shank.length_m
        d = a[:2] - q[:2]
        rho = np.hypot(d[0], d[1])
        if not strict:
            d = d * np.minimum(1.0, 0.999 * reach / rho)
        elif np.any(rho >= reach):
            i = int(np.argmax(rho))
            raise ParameterError(field, value, f"a start the {side} leg reaches (at t = "
                                 f"{frame.times[i]:.3f} s the hip is {rho[i]:.3f} m from the ankle, the "
                                 f"leg {reach:.3f} m)")
        place_leg(model, side, (q, qd, qdd), d, (ad[:2], add[:2]), (a[2], ad[2], add[2]))
    return q, qd, qdd


def _hip_drop(model: FullModel, frame: _Frame, hip_x: FloatArray, flat: FlatFootGait,
              settings: GaitInitiation) -> FloatArray:
    """Coefficients of the least mean drop of the hip's height with which both legs reach their
    ankles with the knees bent at least the cycle's least flexion, |D̈| ≤
    :data:`~sagittal.inverse.flat_foot_motion.DROP_ACCELERATION_M_S2` (a linear programme, as the
    cycle's hip drop)."""
    assert model.body is not None
    leg = model.body.right_leg
    a, b = leg.thigh.length_m, leg.shank.length_m
    reach = math.sqrt(a * a + b * b + 2.0 * a * b * math.cos(flat.min_knee_flexion_rad))
    need = np.zeros(frame.times.size)
    for ankle, _, _ in frame.ankles.values():
        dx = np.minimum(np.abs(hip_x - ankle[0]), 0.999 * reach)
        need = np.maximum(need, frame.rows[0][0] - ankle[1] - np.sqrt(reach**2 - dx**2))
    B, _, B2 = frame.drop
    limit = np.full(frame.times.size, DROP_ACCELERATION_M_S2)
    lp = linprog(B.sum(axis=0), A_ub=np.vstack([-B, B2, -B2]), b_ub=np.concatenate([-need, limit, limit]),
                 bounds=[(None, None)] * B.shape[1], method="highs")
    if not lp.success:
        raise ParameterError("step_m", settings.step_m,
                             f"a first step the legs reach with the knees bent at least "
                             f"{math.degrees(flat.min_knee_flexion_rad):.0f}° (no hip drop does it: "
                             f"{lp.message})")
    return np.asarray(lp.x)


def _quadratic_programme(H: FloatArray, f: FloatArray, C: FloatArray, d: FloatArray, A: FloatArray,
                         b: FloatArray, start: FloatArray) -> FloatArray:
    """argmin ½ yᵀ H y + fᵀ y subject to C y = d and A y + b ≥ 0, from ``start`` (scipy's SLSQP:
    scipy has no dedicated QP solver, and the plan's is small, ~170 unknowns)."""
    result = minimize(lambda y: 0.5 * y @ H @ y + f @ y, start, jac=lambda y: H @ y + f, method="SLSQP",
                      constraints=[{"type": "eq", "fun": lambda y: C @ y - d, "jac": lambda y: C},
                                   {"type": "ineq", "fun": lambda y: A @ y + b, "jac": lambda y: A}],
                      options={"maxiter": 300, "ftol": 1e-12})
    return np.asarray(result.x)


def _footprint(model: FullModel, cycle: Cycle, side: str, t: float) -> float:
    """The ankle x of the ``side`` foot of the cycle at a time t it stands flat [m]."""
    return float(_ankles(model, side, *(x[:, None] for x in cycle(t)))[0][0, 0])


def initiation_motion(model: FullModel, gait: SegmentReference, cycle: Cycle, stride_m: float,
                      times: FloatArray, flat: FlatFootGait | None = None,
                      settings: GaitInitiation | None = None, join_s: float | None = None) -> NominalMotion:
    """The planned start from standing into the cycle (module docstring).

    Parameters
    ----------
    model : FullModel
        Built from BodyParameters; the model the cycle was made for.
    gait : SegmentReference
        The cycle's gait (its events and period).
    cycle : callable
        t ↦ (q, q̇, q̈) (13,) of the cycle's desired motion on the gait clock (the cycle table's
        :meth:`~sagittal.control.cycle_table.CycleMotion.desired`, the base advanced by the
        strides).
    stride_m : float
        The cycle's stride [m].
    times : ndarray, shape (n,)
        Gait-clock times in [``StartTimes.start``, ``join_s``] [s].
    flat : FlatFootGait, optional
        The cycle's settings (the standing pose's knee flexion, touchdown speed, clearance, load
        transfer).
    settings : GaitInitiation, optional
    join_s : float, optional
        Where the plan ends on the cycle's state, after the left toe off and at or before
        ``StartTimes.join`` (the default) [s]. A cycle read from a table should end at its last
        sample before the join: the table interpolates across the strike's jump.

    Returns
    -------
    NominalMotion
        ``zmp_reference_x_m`` holds the planned ZMP; ``base_drift`` the hip minus the cycle's;
        ``load_share`` the designed transfer; the first sample at ``StartTimes.start`` is the
        standing pose at rest.

    Raises
    ------
    ParameterError
        Times outside the start, a plan whose ZMP cannot stay on the soles, legs that cannot
        reach their ankles.
    """
    flat = FlatFootGait() if flat is None else flat
    settings = GaitInitiation() if settings is None else settings
    assert model.body is not None
    e = StartTimes.of(gait, settings)
    times = np.asarray(times, dtype=float)
    end = _plan_end(e, times, join_s)
    fp = _footprints(model, cycle, e, settings)
    standing = standing_pose(model.body, fp["R0"], flat.min_knee_flexion_rad)
    n, h, nodes = _plan_nodes(e, end)
    plan = _frame(model, cycle, e, standing, fp, stride_m, flat, settings, nodes, end)
    gv, gx = _integration_matrices(h, n)
    x0 = float(standing[0])
    accel = _hip_acceleration(model, cycle, e, plan, h, end, x0, flat, settings)
    drop = _hip_drop(model, plan, x0 + gx @ accel, flat, settings)
    frame = _frame(model, cycle, e, standing, fp, stride_m, flat, settings, times, end)
    q, qd, qdd = _state(model, frame, tuple(x0 + y if k == 0 else y for k, y in  # type: ignore[arg-type]
                                            enumerate(_between(accel, h, times - e.start, gv, gx))),
                        drop, True, "step_m", settings.step_m)
    return _initiation_record(model, gait, cycle, frame, (q, qd, qdd), times, stride_m, e, h, settings)


def _plan_nodes(e: StartTimes, end: float) -> tuple[int, float, FloatArray]:
    """The plan's n nodes from the start to ``end``, evenly spaced h apart (at most
    PLAN_SPACING_S, at least 8 nodes)."""
    n = max(math.ceil((end - e.start) / PLAN_SPACING_S) + 1, 8)
    h = (end - e.start) / (n - 1)
    return n, h, e.start + np.arange(n) * h


def _plan_end(e: StartTimes, times: FloatArray, join_s: float | None) -> float:
    """The plan's last time [s] (``join_s`` or the join), the times checked to lie in the start."""
    end = e.join if join_s is None else float(join_s)
    if not e.left_toe_off < end <= e.join + 1e-12:
        raise ParameterError("join_s", join_s, f"a time in ({e.left_toe_off:.4f}, {e.join:.4f}] s")
    if times.ndim != 1 or np.any(times < e.start - 1e-9) or np.any(times > end + 1e-9):
        raise ParameterError("times", times, f"times in [{e.start:.4f}, {end:.4f}] s (the start)")
    return end


def _footprints(model: FullModel, cycle: Cycle, e: StartTimes, settings: GaitInitiation) -> dict[str, float]:
    """The start's footprints R0, L1, R2 (ankle x [m]), read where each foot of the cycle stands
    flat and still; R0 a step behind L1."""
    l1 = _footprint(model, cycle, "left", 0.5 * (e.left_strike + e.right_toe_off))
    r2 = _footprint(model, cycle, "right", 0.5 * (e.right_strike + e.left_toe_off))
    return {"R0": l1 - settings.step_m, "L1": l1, "R2": r2}


def _initiation_record(model: FullModel, gait: SegmentReference, cycle: Cycle, frame: _Frame,
                       motion: Triple, times: FloatArray, stride_m: float, e: StartTimes, h: float,
                       settings: GaitInitiation) -> NominalMotion:
    """The start's motion with its ZMP (checked on the soles), phases and the hip minus the
    cycle's; the violations and slip 0 in double support, NaN in single support."""
    q, qd, qdd = motion
    zmp = np.array([zero_moment_point(model, np.ascontiguousarray(q[:, i]), np.ascontiguousarray(qd[:, i]),
                                      np.ascontiguousarray(qdd[:, i])).x for i in range(times.size)])
    _check_zmp_on_soles(frame, zmp, e, h, settings)
    phases: list[Phase] = [DOUBLE_SUPPORT if len(on) == 2 else (RIGHT_SUPPORT if on[0].side == "right"
                                                               else LEFT_SUPPORT) for on in frame.contacts]
    ds = np.array([p == DOUBLE_SUPPORT for p in phases])
    zero_ds = np.where(ds, 0.0, np.nan) * np.ones((2, 1))
    cycle_hip = np.array([cycle(float(t))[0][:2] for t in times]).T
    T = gait.period_s
    return NominalMotion(times, np.mod(times, T) / T, q, qd, qdd, tuple(phases), frame.leading,  # type: ignore[arg-type]
                         frame.contacts, zero_ds, zero_ds.copy(), stride_m, T, zero_ds.copy(), frame.share,
                         q[:2] - cycle_hip, zmp, 0.0)


def _hip_acceleration(model: FullModel, cycle: Cycle, e: StartTimes, plan: _Frame, h: float, end: float,
                      x0: float, flat: FlatFootGait, settings: GaitInitiation) -> FloatArray:
    """The hip's forward acceleration (n,) [m/s²] at the plan's nodes (``h`` apart from the start
    to ``end``), from rest at x0 [m] to the cycle's hip state at ``end``: the smooth one whose ZMP
    keeps to the plan's bounds nearest its target (a quadratic programme, iterated with the hip's
    drop and the legs; module docstring)."""
    nodes = plan.times
    n, S = nodes.size, end - e.start
    gv, gx = _integration_matrices(h, n)
    q_j, qd_j, qdd_j = cycle(end)
    # First guess: a quintic from rest to the join's hip state.
    hip_end = (np.array([q_j[0] - x0]), np.array([qd_j[0]]), np.array([qdd_j[0]]))
    accel = _hermite((np.zeros(1), np.zeros(1), np.zeros(1)), hip_end, nodes - e.start, S)[2][0]
    accel[0], accel[-1] = 0.0, qdd_j[0]
    # Equalities: a(start) = 0 (at rest), a(join), and the join's hip speed and position.
    C = np.vstack([np.eye(n)[0], np.eye(n)[-1], gv[-1], gx[-1]])
    d = np.array([0.0, qdd_j[0], qd_j[0], q_j[0] - x0])
    jerk = (np.eye(n, k=1) - np.eye(n))[:-1] / h
    smooth = settings.smoothing * jerk.T @ jerk
    # The ZMP's target: the cycle's own ZMP from the first strike on (the plan joins the cycle), the
    # support's middle before.
    cycle_zmp = np.array([zero_moment_point(model, *cycle(float(t))).x for t in nodes])
    target = np.where(nodes >= e.left_strike, np.clip(cycle_zmp, plan.lo, plan.hi), 0.5 * (plan.lo + plan.hi))
    for _ in range(PLAN_ITERATIONS):
        x = gx @ accel
        drop = _hip_drop(model, plan, x0 + x, flat, settings)
        q, qd, qdd = _state(model, plan, (x0 + x, gv @ accel, accel), drop, False, "step_m", settings.step_m)
        z0, slope = zmp_affine_in_hip_acceleration(model, q, qd, qdd)
        # z(a′) = z₀ − x + Gx a′ + s a′: a translation of the body moves the ZMP by as much.
        c = z0 - x
        Z = gx + np.diag(slope)
        H = 2.0 * (Z.T @ Z + smooth)
        f = 2.0 * Z.T @ (c - target)
        bounds = np.concatenate([c - plan.lo, plan.hi - c])
        accel = _quadratic_programme(H, f, C, d, np.vstack([Z, -Z]), bounds, accel)
    return accel


def _check_zmp_on_soles(frame: _Frame, zmp: FloatArray, e: StartTimes, h: float,
                        settings: GaitInitiation) -> None:
    """Refuse a start whose ZMP (n,) [m] at the frame's times leaves its bounds by more than half
    the margin (a node of ``h`` [s] after each heel strike excepted)."""
    times = frame.times
    # The bounds carry the margin. At a heel strike the support steps to the new foot's designed
    # share, which the ZMP of a C¹ hip motion reaches within a node: not checked there.
    miss = np.maximum(frame.lo - zmp, zmp - frame.hi)
    for strike in (e.left_strike, e.right_strike):
        miss[(times >= strike) & (times < strike + h)] = 0.0
    if np.any(miss > 0.5 * settings.margin_m):
        i = int(np.argmax(miss))
        raise ParameterError("first_stance_s", settings.first_stance_s,
                             f"a start whose ZMP stays on the soles (planned, at t = {times[i]:.3f} s it is "
                             f"{miss[i] * 1000:.0f} mm past the support less its "
                             f"{settings.margin_m * 1000:.0f} mm margin, more than half of it; try a longer "
                             "first stance or another step_m)")
