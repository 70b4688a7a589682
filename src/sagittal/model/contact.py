"""Ground contact of the full model: flat (pinned) or rolling stance feet, single or double support.

Each stance foot adds constraint rows to the equation of motion::

    M q̈ + C q̇ + G + B q̇ = D τ + Jᵀ λ,        J q̈ + J̇ q̇ = 0,

where λ holds the ground's force on the foot, world frame:

* ``flat`` — the foot is pinned to the ground: 3 rows, λ = (Fx, Fy, M) with M the moment about
  the ankle [N, N, N·m]; the centre of pressure follows from M.
* ``rolling`` — the sole (two arcs or an ellipse, :mod:`sagittal.model.soles`) rolls without
  slip: 2 rows, λ = (Fx, Fy) at the contact point, which is the centre of pressure. Past the
  sole's toe (heel) the foot pivots on that edge (the toe-off and heel-strike of a walk), the
  same two rows with the pivot's support height (:meth:`~sagittal.model.soles.SoleGeometry.
  support`).

Two stance feet give the closed chain of double support. Constrained forward dynamics solves the
KKT system (with optional Baumgarte stabilisation of the position-level constraints);
constrained inverse dynamics returns joint torques and ground forces, and in double support,
where they are not unique, chooses the least-squares torques subject to unilateral contact,
a linearised friction cone and the centre of pressure on the sole (see
:func:`constrained_inverse_dynamics`).

Constrained inverse dynamics
----------------------------
With M a + C q̇ + G + B q̇ = D τ + Jᵀ λ and D = [0; I], the three base rows fix λ up to the
redundancy of the contacts, and the joint rows then give τ:

* fewer multipliers than 3 (single rolling support, which is underactuated): λ by least
  squares; ``residual`` says how far a is from dynamically consistent;
* exactly 3 (single flat support): unique;
* more (double support, a closed chain): not unique. The resolution is the physically
  motivated one: least weighted joint torques ‖W τ‖² subject to the base equations, every
  foot pushing (Fy ≥ 0), a linearised friction cone |Fx| ≤ μ Fy and, for a flat foot, the
  centre of pressure between heel and toe. It is a convex QP (solved with scipy's SLSQP).
  If no admissible forces exist, the forces that violate the conditions least (a penalty
  on the violations, ``_least_violation``; the least-torque unconstrained solution if
  that fails too) are returned with ``admissible=False`` and the violated condition in
  ``message`` (``strict=True`` raises :class:`~sagittal.errors.ContactError` instead). The
  least violation joins the admissible solutions continuously where they cease to exist
  (a just-landed foot whose designed load starts from 0 cannot take the horizontal force
  the least-torque split gives it: the unconstrained fallback's torques jump by 40 N·m
  there for 0.8 ms).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.optimize import linprog, minimize

from sagittal.conventions import FloatArray, FullCoordinate, FullSegment, Side
from sagittal.errors import ContactError, ParameterError
from sagittal.model.planar import FullModel
from sagittal.model.soles import SoleGeometry, sole_geometry

__all__ = [
    "ConstrainedDynamics",
    "ContactInverseDynamics",
    "FootContact",
    "FootForce",
    "TorqueMaps",
    "admissibility",
    "constrained_forward_dynamics",
    "constrained_inverse_dynamics",
    "constrained_torque_maps",
    "constraint_drift",
    "constraint_jacobian",
    "constraint_residual",
    "ground_reaction",
    "lowest_sole_point",
    "lowest_sole_point_rate",
]

Kind = Literal["flat", "rolling"]
_FOOT_SEGMENT = {"right": FullSegment.RIGHT_FOOT, "left": FullSegment.LEFT_FOOT}


@dataclass(frozen=True)
class FootContact:
    """One stance foot and where it touches the ground.

    Use :meth:`at` to place the contact where the foot is in a configuration q.

    Parameters
    ----------
    side : {"right", "left"}
    kind : {"flat", "rolling"}
    reference : tuple of float
        ``flat``: (ankle x [m], ankle y [m], foot angle [rad]) that the foot is pinned to;
        ``rolling``: (x₀ [m], ground height [m]) with a_x + H(θ) = x₀ and a_y − h(θ) = ground.
    friction_coefficient : float
        Coulomb coefficient μ for the admissibility checks of inverse dynamics.
    """

    side: Side
    kind: Kind
    reference: tuple[float, ...]
    friction_coefficient: float = 0.8

    def __post_init__(self) -> None:
        if self.side not in _FOOT_SEGMENT:
            raise ParameterError("side", self.side, "'right' or 'left'")
        object.__setattr__(self, "side", Side(self.side))
        if self.kind not in ("flat", "rolling"):
            raise ParameterError("kind", self.kind, "'flat' or 'rolling'")
        size = 3 if self.kind == "flat" else 2
        if len(self.reference) != size or not all(math.isfinite(r) for r in self.reference):
            raise ParameterError("reference", self.reference, f"{size} finite numbers")
        if not (math.isfinite(self.friction_coefficient) and self.friction_coefficient > 0):
            raise ParameterError("friction_coefficient", self.friction_coefficient, "a number > 0")

    @property
    def rows(self) -> int:
        """Number of constraint rows (3 flat, 2 rolling)."""
        return 3 if self.kind == "flat" else 2

    @classmethod
    def at(cls, model: FullModel, q: FloatArray, side: Side, kind: Kind,
           friction_coefficient: float = 0.8) -> FootContact:
        """The contact that holds the foot where it is in configuration q."""
        probe = cls(side, kind, (0.0,) * (3 if kind == "flat" else 2), friction_coefficient)
        ankle, theta = _ankle_and_angle(model, np.asarray(q, dtype=float), probe)
        if kind == "flat":
            ref: tuple[float, ...] = (float(ankle[0]), float(ankle[1]), theta)
        else:
            h, _, _, _, H = _sole(model, probe).support(theta)
            ref = (float(ankle[0] + H), float(ankle[1] - h))
        return cls(side, kind, ref, friction_coefficient)


@dataclass(frozen=True)
class FootForce:
    """Ground reaction on one foot: force [N] (world x, y) and centre of pressure x [m]."""

    side: Side
    force: FloatArray
    cop_x: float


@dataclass(frozen=True)
class ConstrainedDynamics:
    """Result of :func:`constrained_forward_dynamics`.

    Attributes
    ----------
    acceleration : ndarray, shape (13,)
    multipliers : ndarray, shape (rows,)
        λ stacked over the contacts, in their order.
    feet : tuple of FootForce
    """

    acceleration: FloatArray
    multipliers: FloatArray
    feet: tuple[FootForce, ...]

    @property
    def ground_force(self) -> FloatArray:
        """Total ground reaction force (2,) [N]."""
        return np.sum([f.force for f in self.feet], axis=0)


@dataclass(frozen=True)
class ContactInverseDynamics:
    """Result of :func:`constrained_inverse_dynamics`.

    Attributes
    ----------
    tau : ndarray, shape (10,)
        Joint torques [N·m].
    multipliers : ndarray
        λ stacked over the contacts.
    feet : tuple of FootForce
    residual : float
        Largest equation-of-motion residual [N or N·m]; > 0 when the motion is not dynamically
        consistent with the contacts (e.g. single rolling support is underactuated).
    admissible : bool
        Whether every foot pushes (Fy ≥ 0), within the friction cone, with the centre of
        pressure on the sole.
    message : str
        Why not, when not admissible.
    """

    tau: FloatArray
    multipliers: FloatArray
    feet: tuple[FootForce, ...]
    residual: float
    admissible: bool
    message: str = field(default="")


# --- geometry of one contact ---------------------------------------------------------------
def _ankle_index(model: FullModel, side: Side) -> int:
    return model.point_names.index(f"{side[0]}_ankle")


def _ankle_and_angle(model: FullModel, q: FloatArray, c: FootContact) -> tuple[FloatArray, float]:
    ankle = model.point_positions(q)[_ankle_index(model, c.side)]
    return ankle, float(model.segment_angles(q)[_FOOT_SEGMENT[c.side]])


def _sole(model: FullModel, c: FootContact) -> SoleGeometry:
    if model.body is None:
        raise ParameterError("body", None, "a model built from BodyParameters")
    leg = model.body.leg(c.side)
    return sole_geometry(leg.foot)


def _angle_row(model: FullModel, c: FootContact) -> FloatArray:
    return np.asarray(model.kernels.SEGMENT_ANGLE_MAP[_FOOT_SEGMENT[c.side]], dtype=float)


def lowest_sole_point(model: FullModel, q: FloatArray, side: Side) -> tuple[FloatArray, float]:
    """The ``side`` sole's lowest point (x, y) [m] at q (on the sole, or its toe or heel edge
    past it) and H(θ) there [m] (:meth:`~sagittal.model.soles.SoleGeometry.support`): y is the
    foot's clearance above level ground at y = 0."""
    if model.body is None:
        raise ParameterError("body", None, "a model built from BodyParameters")
    ankle = model.point_positions(q)[_ankle_index(model, side)]
    theta = float(model.segment_angles(q)[_FOOT_SEGMENT[side]])
    h, dh, _, _, H = sole_geometry(model.body.leg(side).foot).support(theta)
    return np.array([ankle[0] - dh, ankle[1] - h]), H


def lowest_sole_point_rate(model: FullModel, q: FloatArray, v: FloatArray, side: Side) -> float:
    """d/dt of :func:`lowest_sole_point`'s height, a_y − h(θ): ȧ_y − h′(θ) θ̇ [m/s]."""
    if model.body is None:
        raise ParameterError("body", None, "a model built from BodyParameters")
    ankle_rate = model.point_jacobians(q)[_ankle_index(model, side), 1] @ v
    row = _FOOT_SEGMENT[side]
    theta, theta_rate = (float(model.segment_angles(x)[row]) for x in (q, v))  # angles linear in q
    return float(ankle_rate - sole_geometry(model.body.leg(side).foot).support(theta)[1] * theta_rate)


def _terms(model: FullModel, q: FloatArray, v: FloatArray,
           contacts: tuple[FootContact, ...] | list[FootContact]
           ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Residual c(q), Jacobian J, drift J̇ q̇ and constraint velocity J q̇, stacked."""
    k, p = model.kernels, model.parameter_vector
    P, Jp, Dp = k.point_positions(q, p), k.point_jacobians(q, p), k.point_drifts(q, v, p)
    angles = model.segment_angles(q)
    res, jac, drift = [], [], []
    for c in contacts:
        i = _ankle_index(model, c.side)
        e = _angle_row(model, c)
        theta = float(angles[_FOOT_SEGMENT[c.side]])
        omega = float(e @ v)
        if c.kind == "flat":
            res.append(np.array([P[i, 0] - c.reference[0], P[i, 1] - c.reference[1],
                                 theta - c.reference[2]]))
            jac.append(np.vstack([Jp[i], e]))
            drift.append(np.array([Dp[i, 0], Dp[i, 1], 0.0]))
        else:
            # Rolling on the sole, or pivoting on its toe or heel edge past it (soles.py).
            h, dh, ddh, _, H = _sole(model, c).support(theta)
            res.append(np.array([P[i, 0] + H - c.reference[0], P[i, 1] - h - c.reference[1]]))
            # Rows: velocity of the material point of the sole at the contact (x, then y).
            jac.append(np.vstack([Jp[i, 0] + h * e, Jp[i, 1] - dh * e]))
            drift.append(np.array([Dp[i, 0] + dh * omega**2, Dp[i, 1] - ddh * omega**2]))
    J = np.vstack(jac)
    return np.concatenate(res), J, np.concatenate(drift), J @ v


def constraint_residual(model: FullModel, q: FloatArray, contacts: list[FootContact]) -> FloatArray:
    """Position-level constraint error, stacked over the contacts [m, rad]."""
    q = np.ascontiguousarray(q, dtype=float)
    return _terms(model, q, np.zeros(model.nq), contacts)[0]


def constraint_jacobian(model: FullModel, q: FloatArray, contacts: list[FootContact]) -> FloatArray:
    """Constraint Jacobian J(q), (rows, 13); J q̇ is the contact velocity."""
    q = np.ascontiguousarray(q, dtype=float)
    return _terms(model, q, np.zeros(model.nq), contacts)[1]


def constraint_drift(model: FullModel, q: FloatArray, v: FloatArray,
                     contacts: list[FootContact]) -> FloatArray:
    """J̇ q̇, (rows,): the constraint acceleration at zero q̈."""
    q, v = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(v, dtype=float)
    return _terms(model, q, v, contacts)[2]


def ground_reaction(model: FullModel, q: FloatArray, contacts: list[FootContact],
                    multipliers: FloatArray) -> tuple[FootForce, ...]:
    """Force and centre of pressure of each foot from the multipliers λ."""
    q = np.ascontiguousarray(q, dtype=float)
    P = model.point_positions(q)
    angles = model.segment_angles(q)
    out, start = [], 0
    for c in contacts:
        lam = multipliers[start:start + c.rows]
        start += c.rows
        ankle = P[_ankle_index(model, c.side)]
        theta = float(angles[_FOOT_SEGMENT[c.side]])
        if c.kind == "flat":
            heel = P[model.point_names.index(f"{c.side[0]}_heel")]
            ground_y = heel[1]
            fx, fy, moment = lam
            # Moment about the centre of pressure (x_c, ground_y) vanishes.
            cop = ankle[0] + (moment - (ankle[1] - ground_y) * fx) / fy if fy != 0 else math.nan
        else:
            cop = ankle[0] - _sole(model, c).support(theta)[1]
        out.append(FootForce(c.side, np.array(lam[:2], dtype=float), float(cop)))
    return tuple(out)


# --- dynamics ------------------------------------------------------------------------------------
def constrained_forward_dynamics(model: FullModel, q: FloatArray, v: FloatArray, tau: FloatArray,
                                 contacts: list[FootContact],
                                 stabilisation: tuple[float, float] = (0.0, 0.0)
                                 ) -> ConstrainedDynamics:
    """Accelerations and ground forces with the given stance feet.

    Solves M q̈ − Jᵀ λ = D τ − C q̇ − G − B q̇ with J q̈ = −J̇ q̇ − 2α J q̇ − β² c(q)
    (Baumgarte; ``stabilisation = (α, β)`` in 1/s, zero for the exact constrained ODE).

    Parameters
    ----------
    q, v : ndarray, shape (13,)
    tau : ndarray, shape (10,)
        Joint torques [N·m].
    contacts : list of FootContact

    Notes
    -----
    The plant integrates the compiled solve of the same equations,
    :func:`sagittal.sim.compiled_contact.constrained_forward_dynamics` (numba: the mass matrix
    factorised along the body's tree, LᵀDL, into a preallocated workspace, callable from
    compiled loops). They stay two, held equal by ``tests/sim/test_compiled_contact.py`` (every
    stance, sole and body, to rounding): this one is the reference, dense and written as the
    equations read, in the model layer that the compiled plant (``sim``) builds on and that
    cannot call it; and its form is the one :func:`constrained_torque_maps` (the controller's
    B = ∂q̈/∂τ, which the compiled solve does not give) takes.
    """
    q, v = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(v, dtype=float)
    k, p = model.kernels, model.parameter_vector
    M, b = k.dynamics_terms(q, v, p)
    rhs = k.generalized_forces(np.ascontiguousarray(tau, dtype=float)) - b - model.friction(v)
    res, J, drift, jv = _terms(model, q, v, contacts)
    alpha, beta = stabilisation
    target = -drift - 2.0 * alpha * jv - beta * beta * res
    a_free = np.linalg.solve(M, np.column_stack([rhs, J.T]))
    schur, gap = J @ a_free[:, 1:], target - J @ a_free[:, 0]
    try:
        lam = np.linalg.solve(schur, gap)
    except np.linalg.LinAlgError:
        # Kinematically singular closed chain (e.g. both knees straight): the accelerations are
        # still unique, the multipliers are not; take the least-norm ones.
        lam = np.linalg.lstsq(schur, gap, rcond=None)[0]
    acc = a_free[:, 0] + a_free[:, 1:] @ lam
    return ConstrainedDynamics(acc, lam, ground_reaction(model, q, contacts, lam))


@dataclass(frozen=True)
class TorqueMaps:
    """The constrained dynamics at one state as affine maps of the joint torques τ (10,):
    q̈ = a₀ + B τ and λ = λ₀ + Λ τ (:func:`constrained_torque_maps`).

    Attributes
    ----------
    acceleration : ndarray, shape (13,)
        a₀, the accelerations at τ = 0 [m/s², rad/s²].
    acceleration_map : ndarray, shape (13, 10)
        B = ∂q̈/∂τ.
    multipliers : ndarray, shape (rows,)
        λ₀ [N, N·m].
    multiplier_map : ndarray, shape (rows, 10)
        Λ = ∂λ/∂τ.
    """

    acceleration: FloatArray
    acceleration_map: FloatArray
    multipliers: FloatArray
    multiplier_map: FloatArray


def constrained_torque_maps(model: FullModel, q: FloatArray, v: FloatArray, contacts: Sequence[FootContact],
                            stabilisation: tuple[float, float] = (0.0, 0.0)) -> TorqueMaps:
    """:func:`constrained_forward_dynamics` as affine maps of τ, from one factorisation of M.

    The KKT solution is affine in τ: with S = J M⁻¹ Jᵀ, Λ = −S⁻¹ J M⁻¹ D and B = M⁻¹ (D + Jᵀ Λ)
    (D the torques' generalised-force map); a₀, λ₀ are the solution at τ = 0.

    Parameters
    ----------
    q, v : ndarray, shape (13,)
    contacts : sequence of FootContact
    stabilisation : (float, float)
        Baumgarte (α, β) [1/s], as :func:`constrained_forward_dynamics`.

    Returns
    -------
    TorqueMaps
    """
    q, v = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(v, dtype=float)
    k, p = model.kernels, model.parameter_vector
    M, b = k.dynamics_terms(q, v, p)
    D = model.torque_distribution()
    res, J, drift, jv = _terms(model, q, v, list(contacts))
    alpha, beta = stabilisation
    target = -drift - 2.0 * alpha * jv - beta * beta * res
    factor = cho_factor(M)
    free = cho_solve(factor, np.column_stack([-b - model.friction(v), D, J.T]))  # M⁻¹ [rhs₀, D, Jᵀ]
    a_rhs, a_tau, a_lam = free[:, 0], free[:, 1:1 + model.nu], free[:, 1 + model.nu:]
    schur, gaps = J @ a_lam, np.column_stack([target - J @ a_rhs, -J @ a_tau])
    try:
        solved = np.linalg.solve(schur, gaps)
    except np.linalg.LinAlgError:  # a kinematically singular closed chain, as above
        solved = np.linalg.lstsq(schur, gaps, rcond=None)[0]
    lam0, lam_map = solved[:, 0], solved[:, 1:]
    return TorqueMaps(a_rhs + a_lam @ lam0, a_tau + a_lam @ lam_map, lam0, lam_map)


def admissibility(model: FullModel, q: FloatArray, contacts: Sequence[FootContact],
                  cop_margin_m: float = 0.0) -> tuple[FloatArray, list[str]]:
    """The linear inequalities G λ ≤ 0 of admissible ground forces at q.

    Per foot: unilateral contact (F_y ≥ 0), the friction cone |F_x| ≤ μ F_y and, for a flat
    foot, the centre of pressure on the sole at least ``cop_margin_m`` inside its heel and toe
    (a rolling contact point is on the sole by construction).

    Parameters
    ----------
    q : ndarray, shape (13,)
    contacts : sequence of FootContact
        The multipliers λ are stacked in this order (as :func:`constrained_forward_dynamics`).
    cop_margin_m : float
        [m]; 0 allows the centre of pressure on the edges.

    Returns
    -------
    G : ndarray, shape (k, rows)
    labels : list of str, length k
        What each row's violation means ("left foot pulls on the ground (Fy < 0)", ...).
    """
    P = model.point_positions(np.ascontiguousarray(q, dtype=float))
    rows, labels = [], []
    n = sum(c.rows for c in contacts)
    start = 0
    for c in contacts:
        mu = c.friction_coefficient
        ix, iy = start, start + 1

        def row(entries: dict[int, float]) -> FloatArray:
            r = np.zeros(n)
            for j, val in entries.items():
                r[j] = val
            return r

        rows += [row({iy: -1.0}), row({ix: 1.0, iy: -mu}), row({ix: -1.0, iy: -mu})]
        labels += [f"{c.side} foot pulls on the ground (Fy < 0)",
                   f"{c.side} foot slips forward (Fx > μ Fy)",
                   f"{c.side} foot slips backward (Fx < −μ Fy)"]
        if c.kind == "flat":
            im = start + 2
            ankle = P[_ankle_index(model, c.side)]
            heel = P[model.point_names.index(f"{c.side[0]}_heel")]
            toe = P[model.point_names.index(f"{c.side[0]}_toe")]
            depth = ankle[1] - heel[1]
            # x_cop − a_x = (M − depth Fx)/Fy within [heel − a_x, toe − a_x], times Fy ≥ 0.
            rows += [row({im: 1.0, ix: -depth, iy: -(toe[0] - cop_margin_m - ankle[0])}),
                     row({im: -1.0, ix: depth, iy: heel[0] + cop_margin_m - ankle[0]})]
            labels += [f"{c.side} centre of pressure ahead of the toe",
                       f"{c.side} centre of pressure behind the heel"]
        # Rolling: the contact point is the centre of pressure and lies on the sole (or on its
        # toe or heel edge, where the foot pivots) by construction (SoleGeometry.support).
        start += c.rows
    return np.array(rows), labels


def _least_violation(A_eq: FloatArray, b_eq: FloatArray, G: FloatArray, A_joint: FloatArray,
                     w: FloatArray, torques: Callable[[FloatArray], FloatArray], lam: FloatArray,
                     scale: float) -> FloatArray:
    """λ that violates the admissibility conditions G λ ≤ 0 least, then of least ‖W τ‖²: the
    least total violation s* = min Σ s, G λ ≤ s, s ≥ 0 on the equality constraints (a linear
    programme), then the least-torque QP with G λ ≤ s*; ``lam`` if either fails."""
    n, k = lam.size, G.shape[0]
    lp = linprog(np.concatenate([np.zeros(n), np.ones(k)]),
                 A_ub=np.hstack([G, -np.eye(k)]), b_ub=np.zeros(k),
                 A_eq=np.hstack([A_eq, np.zeros((A_eq.shape[0], k))]), b_eq=b_eq / scale,
                 bounds=[(None, None)] * n + [(0.0, None)] * k, method="highs")
    if not lp.success:
        return lam
    slack = lp.x[n:] + 1e-9
    sol = minimize(
        lambda x: 0.5 * float(np.sum((w * torques(x * scale)) ** 2)) / scale**2,
        lp.x[:n],
        jac=lambda x: -(A_joint.T @ (w * w * torques(x * scale))) / scale,
        constraints=[{"type": "eq", "fun": lambda x: (A_eq @ x * scale - b_eq) / scale,
                      "jac": lambda x: A_eq},
                     {"type": "ineq", "fun": lambda x: slack - G @ x, "jac": lambda x: -G}],
        method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    return sol.x * scale if sol.success else lp.x[:n] * scale


def _share_rows(contacts: list[FootContact], normal_share: Sequence[float], nlam: int) -> FloatArray:
    """Rows R with R λ = 0 imposing each contact's share of the total normal force (all but the
    last contact), shape (len(contacts) − 1, nlam); see :func:`constrained_inverse_dynamics`."""
    shares = np.asarray(normal_share, dtype=float)
    if shares.shape != (len(contacts),) or np.any(shares < 0.0) or np.any(shares > 1.0) \
            or abs(float(shares.sum()) - 1.0) > 1e-9:
        raise ParameterError("normal_share", normal_share,
                             f"{len(contacts)} shares in [0, 1], one per contact, summing to 1")
    if all(c.kind == "rolling" for c in contacts):
        raise ParameterError("normal_share", normal_share, "a flat contact among the feet (two rolling "
                             "contact points leave the split to the moment balance alone)")
    normal_rows = np.cumsum([0, *[c.rows for c in contacts[:-1]]]) + 1
    share_rows = np.zeros((len(contacts) - 1, nlam))
    for k, (row, share) in enumerate(zip(normal_rows[:-1], shares[:-1], strict=True)):
        share_rows[k, row] = 1.0
        share_rows[k, normal_rows] -= float(share)
    return share_rows


def _least_torque_split(A_eq: FloatArray, b_eq: FloatArray, G: FloatArray, A_joint: FloatArray,
                        b_joint: FloatArray, w: FloatArray) -> FloatArray:
    """λ of least ‖W τ‖² on A_eq λ = b_eq with G λ ≤ 0 (closed form, then the QP if the closed
    form is inadmissible, then :func:`_least_violation` if the QP fails)."""
    def torques(lam: FloatArray) -> FloatArray:
        return b_joint - A_joint @ lam

    nlam = A_eq.shape[1]
    WA, Wb = w[:, None] * A_joint, w * b_joint
    n_eq = A_eq.shape[0]
    kkt = np.block([[WA.T @ WA, A_eq.T], [A_eq, np.zeros((n_eq, n_eq))]])
    lam = np.linalg.lstsq(kkt, np.concatenate([WA.T @ Wb, b_eq]), rcond=None)[0][:nlam]
    if not np.any(G @ lam > 1e-9 * max(1.0, float(np.abs(lam).max()))):
        return np.asarray(lam)
    scale = max(1.0, float(np.abs(lam).max()))
    sol = minimize(
        lambda x: 0.5 * float(np.sum((w * torques(x * scale)) ** 2)) / scale**2,
        lam / scale,
        jac=lambda x: -(A_joint.T @ (w * w * torques(x * scale))) / scale,
        constraints=[{"type": "eq", "fun": lambda x: (A_eq @ x * scale - b_eq) / scale,
                      "jac": lambda x: A_eq},
                     {"type": "ineq", "fun": lambda x: -(G @ x), "jac": lambda x: -G}],
        method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    if sol.success:
        return np.asarray(sol.x * scale)
    return _least_violation(A_eq, b_eq, G, A_joint, w, torques, lam, scale)


def constrained_inverse_dynamics(model: FullModel, q: FloatArray, v: FloatArray, a: FloatArray,
                                 contacts: list[FootContact], strict: bool = False,
                                 torque_weights: FloatArray | None = None,
                                 normal_share: Sequence[float] | None = None,
                                 split: FloatArray | None = None,
                                 ) -> ContactInverseDynamics:
    """Joint torques and ground forces that realise the acceleration a with the given contacts.

    The three base rows of M a + C q̇ + G + B q̇ = D τ + Jᵀ λ fix λ up to the redundancy of the
    contacts, and the joint rows then give τ; in double support, least weighted torques subject
    to admissible forces (module docstring, "Constrained inverse dynamics").

    Parameters
    ----------
    q, v, a : ndarray, shape (13,)
    contacts : list of FootContact
    strict : bool
    torque_weights : ndarray, shape (10,), optional
        W in ‖W τ‖²; default 1 for every joint.
    normal_share : sequence of float, optional
        Double support: each contact's share of the total normal force (in [0, 1], summing to
        1), imposed as equality constraints of the split (a designed load transfer); needs a
        flat contact among the feet; ignored in single support. None leaves the split to the
        least-torque resolution.
    split : ndarray, shape (len(λ),), optional
        Double support: a given force split (λ in the contacts' order, e.g. a trajectory
        optimiser's). The forces returned are the nearest to it (least squares) that satisfy
        the base equations, λ = s − A⁺ (A s − b) with A λ = b the base rows: only the split's
        component the base equations leave free (with two rolling feet, how the total
        horizontal force is shared) is taken from it; the rest follows from the motion, so
        the returned λ differs from ``split`` exactly by what the base equations reject. The
        torques follow from the joint rows; admissibility is reported, not imposed. Not with
        ``normal_share``; ignored in single support.
    """
    q, v = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(v, dtype=float)
    a = np.ascontiguousarray(a, dtype=float)
    rhs = model.generalized_inverse_dynamics(q, v, a)
    J = constraint_jacobian(model, q, contacts)
    base = slice(0, FullCoordinate.RIGHT_HIP)
    A_base, b_base = J.T[base], rhs[base]
    A_joint, b_joint = J.T[base.stop:], rhs[base.stop:]
    w = np.ones(model.nu) if torque_weights is None else np.asarray(torque_weights, dtype=float)
    G, labels = admissibility(model, q, contacts)
    nlam = J.shape[0]
    if split is not None and normal_share is not None:
        raise ParameterError("split", "<given with normal_share>", "either split or normal_share, not both")
    lam = _multipliers((A_base, b_base), (A_joint, b_joint), G, w, contacts, split, normal_share)
    tau = b_joint - A_joint @ lam
    residual = float(np.max(np.abs(A_base @ lam - b_base))) if nlam else float(np.abs(b_base).max())
    violated = [label for label, g in zip(labels, G @ lam, strict=True)
                if g > 1e-6 * max(1.0, float(np.abs(lam).max()))]
    message = "; ".join(violated)
    if violated and strict:
        raise ContactError(f"no admissible ground forces for this motion: {message}")
    return ContactInverseDynamics(tau, lam, ground_reaction(model, q, contacts, lam), residual,
                                  not violated, message)


def _multipliers(base_rows: tuple[FloatArray, FloatArray], joint_rows: tuple[FloatArray, FloatArray],
                 G: FloatArray, w: FloatArray, contacts: list[FootContact], split: FloatArray | None,
                 normal_share: Sequence[float] | None) -> FloatArray:
    """λ from the base rows A λ = b (module docstring): least squares for 3 multipliers or fewer;
    in double support the given split's nearest, or the least-torque split (with the normal
    shares as equality rows if given)."""
    A_base, b_base = base_rows
    A_joint, b_joint = joint_rows
    nlam = A_base.shape[1]
    if nlam <= 3:
        return np.linalg.lstsq(A_base, b_base, rcond=None)[0]
    if split is not None:
        given = np.asarray(split, dtype=float)
        if given.shape != (nlam,) or not np.all(np.isfinite(given)):
            raise ParameterError("split", f"<array of shape {given.shape}>", f"{nlam} finite multipliers")
        return given - np.linalg.lstsq(A_base, A_base @ given - b_base, rcond=None)[0]
    if normal_share is not None:
        A_eq = np.vstack([A_base, _share_rows(contacts, normal_share, nlam)])
        b_eq = np.concatenate([b_base, np.zeros(len(contacts) - 1)])
        return _least_torque_split(A_eq, b_eq, G, A_joint, b_joint, w)
    return _least_torque_split(A_base, b_base, G, A_joint, b_joint, w)
