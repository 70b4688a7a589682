"""Exact linearisation of the contact-constrained full model (paper §2.2.4, eqs. 20–24 in stance).

The stance dynamics of :mod:`sagittal.model.contact` are the index-1 KKT system::

    M(q) q̈ + C(q, q̇) q̇ + G(q) + B q̇ = D τ + Jᵀ(q) λ,
    J(q) q̈ = −J̇ q̇ − 2α J q̇ − β² c(q)          (Baumgarte (α, β); (0, 0) is the exact ODE),

for any set of stance feet (one or two, each ``flat`` = pinned or ``rolling``). This module
gives the exact first derivatives of q̈ (and of λ) with respect to q, q̇ and τ, the state form
A_c = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]], b_c = [0; ∂q̈/∂τ] and the tensor b_d of eq. (24), in full
coordinates (:func:`linearise_constrained`) and in minimal coordinates
(:func:`linearise_minimal`: the joint angles, with the base fixed by the contacts).

Which dynamics are linearised
-----------------------------
By default the **unstabilised** dynamics (α = β = 0): that is the physical constrained ODE and
the controller's design model. Baumgarte terms are a numerical device of an integrator; they are
supported (``stabilisation=(α, β)``, differentiated exactly too) for linearising a simulated
plant. On the constraint manifold (c = 0, J q̇ = 0) the minimal-coordinate linearisation does
not depend on them at all.

How the constraint derivatives are obtained (and why not from generated kernels)
--------------------------------------------------------------------------------
Differentiating the KKT system needs, besides the model's exact ∂(M a)/∂q, ∂(Cq̇ + G)/∂(q, q̇)
and ∂M/∂q (generated kernels), the second derivatives of the constraints: the Hessians
∂²c_r/∂q² (which give ∂J/∂q, ∂(Jᵀλ)/∂q and ∂(J̇q̇)/∂q̇ = 2 (∂²c/∂q²) q̇) and ∂(J̇q̇)/∂q. They are
derived here **by hand**, not generated: every contact constraint of this planar chain is
holonomic and built from the ankle point and the foot angle only, and

* the ankle is a = (q₀, q₁) + r_thigh + r_shank, where each segment vector r_k = R(φ_k) r_k⁰
  rotates with an absolute angle φ_k = e_kᵀ q that is *linear* in q (the rows e_k of
  ``SEGMENT_ANGLE_MAP``). With Ω the 90° rotation, ∂r_k/∂q = Ω r_k e_kᵀ, so
  ∂a/∂q = [I₂ 0] + Σ_k Ω r_k e_kᵀ, ∂²a/∂q² = −Σ_k r_k ⊗ e_k ⊗ e_k, J̇q̇ = −Σ_k r_k ω_k² and
  ∂(J̇q̇)/∂q = −Σ_k Ω r_k ω_k² e_kᵀ (ω_k = e_kᵀ q̇). The segment vectors are read from the
  model's own point positions (knee − hip, ankle − knee), so no parameter is duplicated;
* the foot angle θ = e_fᵀ q is linear (Hessian zero);
* a rolling sole adds H(θ) to the horizontal and −h(θ) to the vertical row
  (:mod:`sagittal.model.soles`), whose Hessians are h′ e_f e_fᵀ and −h″ e_f e_fᵀ; its drift terms
  h′ω², −h″ω² need h″′ (closed form below for both profiles).

That is a dozen lines of trigonometry, checked against the generated point Jacobians and drifts
and against finite differences (tests), whereas extending the sympy derivation would have meant
regenerating the committed kernels. The two-arc sole's h″ jumps at θ = 0 (the arcs change);
there the linearisation is the one-sided one of the arc in contact.

Linearising the KKT system
--------------------------
With K = [[M, −Jᵀ], [J, 0]] and (q̈, λ) the solution, for each variable x ∈ {q, q̇, τ}::

    K [∂q̈/∂x; ∂λ/∂x] = [∂(Dτ − Cq̇ − G − Bq̇)/∂x − ∂(M a)/∂x|_{a=q̈} + ∂(Jᵀ λ)/∂x|_λ ;
                         −∂(J a)/∂x|_{a=q̈} − ∂(J̇q̇ + 2αJq̇ + β²c)/∂x].

b_c depends on q only (b_c = [0; S D], S = M⁻¹ − M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹JM⁻¹); its derivative, eq. (24),
follows from differentiating K [X; Λ] = [D; 0]: K ∂[X; Λ]/∂q_k = −(∂K/∂q_k) [X; Λ]. As in
:mod:`~sagittal.control.error_dynamics`, q̈ is affine in τ, so A_total = A + b_d·τ̄ exactly.
A closed chain at a kinematic singularity (both knees straight) makes K singular; the
derivatives of q̈ are then taken by least squares (those of λ are not unique).

Minimal coordinates
-------------------
In the full-coordinate pair (A_c, b_c) the constraint directions (J δq ≠ 0, J δq̇ ≠ 0) are
not steerable by the torques (along the motion their linearised errors obey ġ₁ = g₂, ġ₂ = 0
whatever τ), so an LQR design needs the dynamics on the constraint manifold. Choose
m = 13 − rows coordinates s = P q (default: the ten joint angles for one flat foot, where the
base is an explicit function of the stance leg's joints; the trunk angle and the joints for
one rolling foot) with [J; P] invertible. Then q = q(s) on c(q) = 0 and, with
W = [J; P]⁻¹ = [W_c, Φ]: ∂q/∂s = Φ (J Φ = 0), q̇ = Φ ṡ, ∂q̇/∂s = −W_c (∂²c/∂q² · q̇) Φ, and the
minimal dynamics s̈ = P q̈(q(s), q̇(s, ṡ), τ) linearise to::

    ∂s̈/∂s = P (∂q̈/∂q Φ + ∂q̈/∂q̇ ∂q̇/∂s),   ∂s̈/∂ṡ = P ∂q̈/∂q̇ Φ,   ∂s̈/∂τ = P ∂q̈/∂τ,
    b_d[k] = P ∂(∂q̈/∂τ)/∂q Φ[:, k].

A joint subset (the paper's per-leg form) is then taken exactly as
:func:`~sagittal.control.error_dynamics.linearise_joints` does, with the other minimal
coordinates held and the other torques at τ̄. Double support (5 or 6 rows with a flat foot, 4
with two rolling ones) has fewer degrees of freedom than joints; give the coordinates explicitly
there, e.g. the front leg's and the arms' joints (plus one joint of a rolling rear leg), chosen
so that [J; P] is invertible (otherwise :class:`~sagittal.errors.ContactError`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sagittal.control.error_dynamics import ErrorDynamics, state_form_input_derivative
from sagittal.conventions import FloatArray, FullCoordinate, FullSegment
from sagittal.errors import ContactError, ParameterError
from sagittal.model.contact import FootContact, constraint_residual
from sagittal.model.planar import FullModel
from sagittal.model.soles import SoleGeometry, sole_geometry

__all__ = [
    "ConstrainedDerivatives",
    "ConstraintDerivatives",
    "constrained_dynamics_derivatives",
    "constrained_input_derivative",
    "constraint_derivatives",
    "default_minimal_coordinates",
    "linearise_constrained",
    "linearise_minimal",
    "manifold_basis",
    "minimal_configuration",
    "minimal_velocity",
]

_SEGMENTS = {
    "right": (FullSegment.RIGHT_THIGH, FullSegment.RIGHT_SHANK, FullSegment.RIGHT_FOOT),
    "left": (FullSegment.LEFT_THIGH, FullSegment.LEFT_SHANK, FullSegment.LEFT_FOOT),
}
_OMEGA = np.array([[0.0, -1.0], [1.0, 0.0]])  # rotation by +90°: d/dφ (R(φ) r) = Ω R(φ) r
_NBASE = int(FullCoordinate.RIGHT_HIP)  # 3 unactuated base coordinates


@dataclass(frozen=True)
class ConstraintDerivatives:
    """The stacked contact constraints and their derivatives at (q, q̇).

    r is the number of constraint rows (3 per flat foot, 2 per rolling foot).

    Attributes
    ----------
    residual : ndarray, shape (r,)
        c(q) [m, rad].
    jacobian : ndarray, shape (r, 13)
        J = ∂c/∂q.
    hessian : ndarray, shape (r, 13, 13)
        ``hessian[r, i, j] = ∂²c_r/∂q_i∂q_j`` (symmetric in i, j; ∂J_ri/∂q_j).
    drift : ndarray, shape (r,)
        J̇ q̇ = q̇ᵀ (∂²c/∂q²) q̇ [m/s², rad/s²].
    drift_q : ndarray, shape (r, 13)
        ∂(J̇ q̇)/∂q.
    drift_v : ndarray, shape (r, 13)
        ∂(J̇ q̇)/∂q̇ = 2 (∂²c/∂q²) q̇.
    """

    residual: FloatArray
    jacobian: FloatArray
    hessian: FloatArray
    drift: FloatArray
    drift_q: FloatArray
    drift_v: FloatArray


@dataclass(frozen=True)
class ConstrainedDerivatives:
    """Exact first derivatives of constrained forward dynamics at (q, q̇, τ).

    Attributes
    ----------
    acceleration : ndarray, shape (13,)
        q̈ [m/s², rad/s²].
    multipliers : ndarray, shape (r,)
        λ, the ground's force on the feet (as :func:`~sagittal.model.contact.
        constrained_forward_dynamics`) [N, N·m].
    acc_q, acc_v : ndarray, shape (13, 13)
        ∂q̈/∂q [1/s²], ∂q̈/∂q̇ [1/s].
    acc_tau : ndarray, shape (13, 10)
        ∂q̈/∂τ [1/(kg·m²) or 1/(kg·m)].
    lam_q, lam_v : ndarray, shape (r, 13)
        ∂λ/∂q, ∂λ/∂q̇.
    lam_tau : ndarray, shape (r, 10)
        ∂λ/∂τ.
    """

    acceleration: FloatArray
    multipliers: FloatArray
    acc_q: FloatArray
    acc_v: FloatArray
    acc_tau: FloatArray
    lam_q: FloatArray
    lam_v: FloatArray
    lam_tau: FloatArray


# --- checks ------------------------------------------------------------------------------------
def _check_model(model: object) -> FullModel:
    if not isinstance(model, FullModel):
        raise ParameterError("model", model, "a sagittal FullModel")
    if model.body is None:
        raise ParameterError("model", model, "a FullModel built from BodyParameters (soles)")
    return model


def _vector(name: str, x: object, n: int) -> FloatArray:
    arr = np.ascontiguousarray(x, dtype=float)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ParameterError(name, x, f"{n} finite numbers")
    return arr


def _check_contacts(contacts: Sequence[FootContact]) -> list[FootContact]:
    out = list(contacts)
    if not out or not all(isinstance(c, FootContact) for c in out):
        raise ParameterError("contacts", contacts, "one or two FootContact")
    if len({c.side for c in out}) != len(out):
        raise ParameterError("contacts", contacts, "at most one contact per foot")
    return out


def _check_stabilisation(stabilisation: tuple[float, float]) -> tuple[float, float]:
    try:
        alpha, beta = (float(x) for x in stabilisation)
    except (TypeError, ValueError):
        raise ParameterError("stabilisation", stabilisation, "(α, β) in 1/s") from None
    if not (math.isfinite(alpha) and math.isfinite(beta)):
        raise ParameterError("stabilisation", stabilisation, "finite (α, β) in 1/s")
    return alpha, beta


# --- constraint geometry ---------------------------------------------------------------------
def _sole(model: FullModel, side: str) -> SoleGeometry:
    assert model.body is not None
    leg = model.body.leg(side)
    return sole_geometry(leg.foot)


def constraint_derivatives(model: FullModel, q: FloatArray, v: FloatArray,
                           contacts: Sequence[FootContact]) -> ConstraintDerivatives:
    """c(q), J, ∂²c/∂q², J̇q̇ and its derivatives for the stance feet (module docstring).

    Parameters
    ----------
    model : FullModel
    q, v : ndarray, shape (13,)
        Coordinates [m, rad] and rates [m/s, rad/s].
    contacts : sequence of FootContact
        In the order of the stacked rows (as :mod:`sagittal.model.contact`).

    Returns
    -------
    ConstraintDerivatives
    """
    model = _check_model(model)
    q, v = _vector("q", q, model.nq), _vector("v", v, model.nq)
    contacts = _check_contacts(contacts)
    names = model.point_names
    P = model.point_positions(q)
    E = np.asarray(model.kernels.SEGMENT_ANGLE_MAP, dtype=float)
    hip = P[names.index("hip")]
    n = model.nq
    rows: list[_AnkleTerms] = []
    for c in contacts:
        s = c.side[0]
        thigh, shank, foot = _SEGMENTS[c.side]
        knee, ankle = P[names.index(f"{s}_knee")], P[names.index(f"{s}_ankle")]
        links = ((knee - hip, E[thigh]), (ankle - knee, E[shank]))
        rows.append(_foot_rows(model, c, E[foot], q, v, _ankle_derivatives(links, v, n)))
    jac, hess, drift, dq, dv = (list(parts) for parts in zip(*rows, strict=True))
    return ConstraintDerivatives(constraint_residual(model, q, contacts), np.vstack(jac),
                                 np.concatenate(hess), np.concatenate(drift), np.vstack(dq),
                                 np.vstack(dv))


_AnkleTerms = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


def _ankle_derivatives(links: tuple[tuple[FloatArray, FloatArray], ...], v: FloatArray,
                       n: int) -> _AnkleTerms:
    """The ankle point a(q) = hip + Σ r_k over the leg's links (r_k, its row e_k of the segment
    angle map): J_a (2, n), its Hessian (2, n, n), the drift J̇_a q̇ (2,) and the drift's
    derivatives in q and q̇ (2, n) each."""
    Ja = np.zeros((2, n))
    Ja[:, :2] = np.eye(2)
    Ha = np.zeros((2, n, n))
    da, da_q, da_v = np.zeros(2), np.zeros((2, n)), np.zeros((2, n))
    for r, e in links:
        w = float(e @ v)
        Ja += np.outer(_OMEGA @ r, e)
        Ha -= np.einsum("a,i,j->aij", r, e, e)
        da -= r * w * w
        da_q -= np.outer(_OMEGA @ r, e) * w * w
        da_v -= 2.0 * np.outer(r, e) * w
    return Ja, Ha, da, da_q, da_v


def _foot_rows(model: FullModel, c: FootContact, e: FloatArray, q: FloatArray, v: FloatArray,
               ankle: _AnkleTerms) -> _AnkleTerms:
    """One contact's rows of J, ∂²c/∂q², J̇q̇ and its q, q̇ derivatives from the ankle's terms and
    the foot's row e of the segment angle map: a flat foot adds its angle's row; a rolling one
    moves the ankle's rows by the sole's support function."""
    Ja, Ha, da, da_q, da_v = ankle
    n = model.nq
    omega = float(e @ v)
    ee = np.outer(e, e)
    if c.kind == "flat":
        return (np.vstack([Ja, e]), np.concatenate([Ha, np.zeros((1, n, n))]), np.append(da, 0.0),
                np.vstack([da_q, np.zeros(n)]), np.vstack([da_v, np.zeros(n)]))
    theta = float(e @ q)
    h, dh, ddh, dddh, _ = _sole(model, c.side).support(theta)
    # c_x = a_x + H(θ), c_y = a_y − h(θ); H′ = h.
    return (np.vstack([Ja[0] + h * e, Ja[1] - dh * e]),
            np.stack([Ha[0] + dh * ee, Ha[1] - ddh * ee]),
            np.array([da[0] + dh * omega**2, da[1] - ddh * omega**2]),
            np.vstack([da_q[0] + ddh * omega**2 * e, da_q[1] - dddh * omega**2 * e]),
            np.vstack([da_v[0] + 2.0 * dh * omega * e, da_v[1] - 2.0 * ddh * omega * e]))


# --- the KKT system and its derivatives ------------------------------------------------------
def _kkt_solve(M: FloatArray, J: FloatArray, rhs: FloatArray) -> FloatArray:
    """Solve [[M, −Jᵀ], [J, 0]] x = rhs; least squares at a kinematic singularity."""
    r = J.shape[0]
    K = np.block([[M, -J.T], [J, np.zeros((r, r))]])
    try:
        return np.linalg.solve(K, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(K, rhs, rcond=None)[0]


def constrained_dynamics_derivatives(model: FullModel, q: FloatArray, v: FloatArray, tau: FloatArray,
                                     contacts: Sequence[FootContact],
                                     stabilisation: tuple[float, float] = (0.0, 0.0),
                                     ) -> ConstrainedDerivatives:
    """Exact ∂q̈/∂(q, q̇, τ) and ∂λ/∂(q, q̇, τ) of contact-constrained forward dynamics.

    The function differentiated is :func:`sagittal.model.contact.constrained_forward_dynamics`
    with the same contacts and stabilisation (module docstring).

    Parameters
    ----------
    model : FullModel
    q, v : ndarray, shape (13,)
        Coordinates [m, rad] and rates [m/s, rad/s].
    tau : ndarray, shape (10,)
        Joint torques [N·m].
    contacts : sequence of FootContact
    stabilisation : (float, float)
        Baumgarte (α, β) [1/s]; default (0, 0), the unstabilised constrained ODE.

    Returns
    -------
    ConstrainedDerivatives
    """
    model = _check_model(model)
    nq, nu = model.nq, model.nu
    q, v, tau = _vector("q", q, nq), _vector("v", v, nq), _vector("tau", tau, nu)
    alpha, beta = _check_stabilisation(stabilisation)
    cd = constraint_derivatives(model, q, v, contacts)
    k, p = model.kernels, model.parameter_vector
    M, bias = k.dynamics_terms(q, v, p)
    D, B, J = model.torque_distribution(), model.friction_matrix(), cd.jacobian
    r = J.shape[0]
    target = -cd.drift - 2.0 * alpha * (J @ v) - beta * beta * cd.residual
    sol = _kkt_solve(M, J, np.concatenate([D @ tau - bias - B @ v, target]))
    acc, lam = sol[:nq], sol[nq:]
    db_dq, db_dv = k.bias_jacobians(q, v, p)
    # ∂(Jᵀλ)/∂q at fixed λ: Σ_r λ_r ∂²c_r/∂q²; ∂(J a)/∂q at fixed a: (∂²c/∂q²)·a.
    top_q = -(k.inertia_jacobian(q, acc, p) + db_dq) + np.einsum("r,rij->ij", lam, cd.hessian)
    bottom_q = (-np.einsum("rij,i->rj", cd.hessian, acc) - cd.drift_q
                - 2.0 * alpha * np.einsum("rij,i->rj", cd.hessian, v) - beta * beta * J)
    top_v, bottom_v = -(db_dv + B), -cd.drift_v - 2.0 * alpha * J
    rhs = np.block([[top_q, top_v, D], [bottom_q, bottom_v, np.zeros((r, nu))]])
    d = _kkt_solve(M, J, rhs)
    return ConstrainedDerivatives(acc, lam, d[:nq, :nq], d[:nq, nq:2 * nq], d[:nq, 2 * nq:],
                                  d[nq:, :nq], d[nq:, nq:2 * nq], d[nq:, 2 * nq:])


def constrained_input_derivative(model: FullModel, q: FloatArray,
                                 contacts: Sequence[FootContact]) -> FloatArray:
    """∂(∂q̈/∂τ)/∂q_k of the constrained model, (13, 13, 10), index [k, i, j].

    The constrained counterpart of :meth:`~sagittal.model.planar.PlanarModel.
    input_matrix_derivative` (eq. 24 before the state form). ∂q̈/∂τ depends on q only, not on
    q̇ nor on the stabilisation.

    Parameters
    ----------
    model : FullModel
    q : ndarray, shape (13,)
    contacts : sequence of FootContact

    Returns
    -------
    ndarray, shape (13, 13, 10)
        [1/(kg·m²·rad) or per metre].
    """
    model = _check_model(model)
    nq, nu = model.nq, model.nu
    q = _vector("q", q, nq)
    cd = constraint_derivatives(model, q, np.zeros(nq), contacts)
    k, p = model.kernels, model.parameter_vector
    M, J, D = k.mass_matrix(q, p), cd.jacobian, model.torque_distribution()
    r = J.shape[0]
    base = _kkt_solve(M, J, np.vstack([D, np.zeros((r, nu))]))
    X, Lam = base[:nq], base[nq:]  # ∂q̈/∂τ, ∂λ/∂τ
    dM = k.mass_matrix_derivative(q, p)  # [k, i, j] = ∂M_ij/∂q_k
    H = cd.hessian  # ∂J_ri/∂q_k = H[r, i, k]
    top = -np.einsum("kil,lj->ikj", dM, X) + np.einsum("rik,rj->ikj", H, Lam)
    bottom = -np.einsum("rik,ij->rkj", H, X)
    rhs = np.concatenate([top, bottom]).reshape(nq + r, nq * nu)
    sol = _kkt_solve(M, J, rhs).reshape(nq + r, nq, nu)[:nq]  # [i, k, j]
    return np.ascontiguousarray(np.transpose(sol, (1, 0, 2)))


def linearise_constrained(model: FullModel, q: FloatArray, v: FloatArray, tau: FloatArray,
                          contacts: Sequence[FootContact],
                          stabilisation: tuple[float, float] = (0.0, 0.0)) -> ErrorDynamics:
    """Eqs. (20)–(24) of the contact-constrained full model in full coordinates.

    ``A_total = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]]`` at τ̄, A the same at τ = 0, ``b = [0; ∂q̈/∂τ]``,
    ``b_d[i, j, k] = ∂b_ij/∂ξ_k``. The inputs cannot move the state off the stance manifold:
    along the nominal motion the linearised constraint errors g = (J δq, J δq̇ + (∂²c/∂q²·q̇) δq)
    obey ġ₁ = g₂, ġ₂ = 0 whatever δτ (G b = 0). These 2 r directions are uncontrollable in the
    time-varying sense (in the frozen pair they couple weakly through the motion), so for a gain
    design use :func:`linearise_minimal`.

    Parameters
    ----------
    model : FullModel
    q, v : ndarray, shape (13,)
        Nominal coordinates and rates, normally consistent with the contacts.
    tau : ndarray, shape (10,)
        Nominal torques τ̄ [N·m].
    contacts : sequence of FootContact
    stabilisation : (float, float)
        Baumgarte (α, β) [1/s]; default (0, 0): the unstabilised design model.

    Returns
    -------
    ErrorDynamics
        n = 26, m_u = 10, ``angle_output = [Dᵀ, 0]``, ``joints = None``.
    """
    model = _check_model(model)
    nq, nu = model.nq, model.nu
    q, v, tau = _vector("q", q, nq), _vector("v", v, nq), _vector("tau", tau, nu)
    full = constrained_dynamics_derivatives(model, q, v, tau, contacts, stabilisation)
    free = constrained_dynamics_derivatives(model, q, v, np.zeros(nu), contacts, stabilisation)
    eye, zero = np.eye(nq), np.zeros((nq, nq))
    A_total = np.block([[zero, eye], [full.acc_q, full.acc_v]])
    A = np.block([[zero, eye], [free.acc_q, free.acc_v]])
    b = np.vstack([np.zeros((nq, nu)), full.acc_tau])
    b_d = state_form_input_derivative(constrained_input_derivative(model, q, contacts), 2 * nq)
    D = model.torque_distribution()
    output = np.hstack([D.T, np.zeros((nu, nq))])
    return ErrorDynamics(A, A_total, b, b_d, tau, output, D.T @ q, None)


# --- minimal coordinates -------------------------------------------------------------------------
def default_minimal_coordinates(contacts: Sequence[FootContact]) -> tuple[int, ...]:
    """The natural minimal coordinates for these contacts (:class:`FullCoordinate` indices).

    One flat foot: the ten joint angles (the base follows from the stance leg). One rolling foot:
    the trunk angle and the ten joints (the hip position follows from the foot angle). Double
    support has no default (7 or 9 degrees of freedom < 10 joints): pass coordinates explicitly.

    Parameters
    ----------
    contacts : sequence of FootContact

    Returns
    -------
    tuple of int
    """
    contacts = _check_contacts(contacts)
    if len(contacts) == 1:
        first = _NBASE if contacts[0].kind == "flat" else int(FullCoordinate.TRUNK)
        return tuple(range(first, 13))
    raise ParameterError("coordinates", None,
                         "explicit minimal coordinates in double support (13 − rows indices)")


def _selection(model: FullModel, coordinates: Sequence[int] | None,
               contacts: list[FootContact]) -> tuple[list[int], FloatArray]:
    coords = list(default_minimal_coordinates(contacts) if coordinates is None else coordinates)
    rows = sum(c.rows for c in contacts)
    if (len(coords) != model.nq - rows or len(set(coords)) != len(coords)
            or any(not 0 <= int(i) < model.nq for i in coords)):
        raise ParameterError("coordinates", coordinates,
                             f"{model.nq - rows} distinct coordinate indices in 0..{model.nq - 1}")
    coords = [int(i) for i in coords]
    return coords, np.eye(model.nq)[coords]


def _null_basis(J: FloatArray, P: FloatArray) -> FloatArray:
    """W = [J; P]⁻¹ (13, 13); raise if the coordinates do not parametrise the manifold."""
    square = np.vstack([J, P])
    if np.linalg.cond(square) > 1e10:
        raise ContactError("these minimal coordinates do not parametrise the stance manifold "
                           "here ([J; P] is singular)")
    return np.linalg.inv(square)


def minimal_configuration(model: FullModel, s: FloatArray, contacts: Sequence[FootContact],
                          guess: FloatArray, coordinates: Sequence[int] | None = None,
                          tol: float = 1e-13) -> FloatArray:
    """q(s): the configuration on the stance manifold c(q) = 0 with P q = s (Newton from guess).

    Parameters
    ----------
    model : FullModel
    s : ndarray, shape (m,)
        Minimal coordinates [rad, m].
    contacts : sequence of FootContact
    guess : ndarray, shape (13,)
        A nearby configuration; its other coordinates start the iteration.
    coordinates : sequence of int, optional
        Default :func:`default_minimal_coordinates`.
    tol : float
        On the constraint residual [m, rad].

    Returns
    -------
    ndarray, shape (13,)
    """
    model = _check_model(model)
    contacts = _check_contacts(contacts)
    coords, P = _selection(model, coordinates, contacts)
    q = _vector("guess", guess, model.nq).copy()
    q[coords] = _vector("s", s, len(coords))
    for _ in range(50):
        cd = constraint_derivatives(model, q, np.zeros(model.nq), contacts)
        if np.max(np.abs(cd.residual)) <= tol:
            return q
        W = _null_basis(cd.jacobian, P)
        q = q - W[:, :cd.residual.size] @ cd.residual
    raise ContactError("the stance configuration for these minimal coordinates did not converge")


def manifold_basis(model: FullModel, q: FloatArray, contacts: Sequence[FootContact],
                   coordinates: Sequence[int] | None = None) -> FloatArray:
    """Φ(q) = ∂q/∂s, shape (13, m): the stance manifold's tangent in the minimal coordinates s
    (J Φ = 0, P Φ = I; ``coordinates`` as :func:`minimal_configuration`'s)."""
    model = _check_model(model)
    contacts = _check_contacts(contacts)
    _, P = _selection(model, coordinates, contacts)
    J = constraint_derivatives(model, _vector("q", q, model.nq), np.zeros(model.nq), contacts).jacobian
    return _null_basis(J, P)[:, J.shape[0]:]


def minimal_velocity(model: FullModel, q: FloatArray, s_dot: FloatArray,
                     contacts: Sequence[FootContact],
                     coordinates: Sequence[int] | None = None) -> FloatArray:
    """q̇ = Φ(q) ṡ (:func:`manifold_basis`): the rates with J q̇ = 0 and P q̇ = ṡ, shape (13,)
    [m/s, rad/s]."""
    basis = manifold_basis(model, q, contacts, coordinates)
    return basis @ _vector("s_dot", s_dot, basis.shape[1])


def linearise_minimal(model: FullModel, q: FloatArray, v: FloatArray, tau: FloatArray,
                      contacts: Sequence[FootContact], coordinates: Sequence[int] | None = None,
                      joints: Sequence[int] | None = None,
                      state: Sequence[int] | None = None) -> ErrorDynamics:
    """Eqs. (20)–(24) on the stance manifold, in minimal coordinates s = P q (module docstring).

    Parameters
    ----------
    model : FullModel
    q, v : ndarray, shape (13,)
        Nominal state, consistent with the contacts (c(q) = 0, J q̇ = 0).
    tau : ndarray, shape (10,)
        Nominal torques τ̄ of all joints [N·m].
    contacts : sequence of FootContact
    coordinates : sequence of int, optional
        The minimal coordinates (:class:`FullCoordinate` indices, 13 − rows of them); default
        :func:`default_minimal_coordinates` (the ten joints for one flat foot).
    joints : sequence of int, optional
        A torque subset (:class:`~sagittal.conventions.FullJoint`, e.g.
        :func:`~sagittal.control.error_dynamics.leg_joints`): the state is then the selected
        joint angles and rates (coordinates 3 + j, which must be minimal coordinates), the other
        minimal coordinates held at their nominal values and the other torques at τ̄.
    state : sequence of int, optional
        The state's minimal coordinates (:class:`FullCoordinate`), the others held; the inputs
        ``joints`` (default all). E.g. a rolling single support's trunk and joints.

    Returns
    -------
    ErrorDynamics
        All minimal coordinates: n = 2 m, m_u = 10, ``angle_output`` selects the joint angles
        among s, ``joints = None``. With ``joints``: n = 2 len(joints), m_u = len(joints),
        ``angle_output = [I, 0]``. With ``state``: n = 2 len(state), ``angle_output`` its joints.

    Raises
    ------
    ContactError
        If the state is not on the constraint manifold (tolerance 1e-8) or the coordinates do
        not parametrise it.
    """
    model, contacts = _check_model(model), _check_contacts(contacts)
    nq, nu = model.nq, model.nu
    q, v, tau = _vector("q", q, nq), _vector("v", v, nq), _vector("tau", tau, nu)
    coords, P = _selection(model, coordinates, contacts)
    cd = constraint_derivatives(model, q, v, contacts)
    _check_on_manifold(cd, v)
    Phi, dv_ds = _manifold_lift(cd, P, v)
    sel = (_state_rows(coords, state) if state is not None
           else list(range(len(coords))) if joints is None else _joint_rows(coords, joints, nu))
    tsel, tau_free = _torque_split(tau, joints)
    full, free = (constrained_dynamics_derivatives(model, q, v, t, contacts) for t in (tau, tau_free))
    m, Ps, Ls = len(sel), P[sel], Phi[:, sel]  # the selected rows; their lift, the others held
    A_total, A = (_state_matrix(d, Ps, Ls, dv_ds[:, sel]) for d in (full, free))
    b, b_d = _input_terms(model, q, contacts, full, Ps, Ls, tsel)
    # The integrators' outputs (eq. 25): the joint angles among the state (all of a joint subset).
    rows = (list(range(m)) if state is None and joints is not None
            else [i for i, c in enumerate(coords[k] for k in sel) if c >= _NBASE])
    output = np.hstack([np.eye(m)[rows], np.zeros((len(rows), m))])
    return ErrorDynamics(A, A_total, b, b_d, tau[tsel], output, Ps[rows] @ q,
                         None if state is None and joints is None else tuple(tsel))


def _torque_split(tau: FloatArray, joints: Sequence[int] | None) -> tuple[list[int], FloatArray]:
    """The selected torques' indices (all without ``joints``) and τ with them zeroed: the other
    torques held at τ̄ (none without ``joints``)."""
    nu = tau.shape[0]
    tsel = list(range(nu)) if joints is None else [int(j) for j in joints]
    tau_free = np.zeros(nu) if joints is None else tau.copy()
    tau_free[tsel] = 0.0
    return tsel, tau_free


def _input_terms(model: FullModel, q: FloatArray, contacts: Sequence[FootContact],
                 full: ConstrainedDerivatives, Ps: FloatArray, Ls: FloatArray,
                 tsel: list[int]) -> tuple[FloatArray, FloatArray]:
    """The input matrix b = [0; ∂s̈/∂τ] of the selected torques and its state derivative (eq. 24)."""
    m = Ps.shape[0]
    b = np.vstack([np.zeros((m, len(tsel))), Ps @ full.acc_tau[:, tsel]])
    bd_q = constrained_input_derivative(model, q, contacts)[:, :, tsel]  # [l, i, j]
    bd_s = np.einsum("ai,lij,lk->kaj", Ps, bd_q, Ls)
    return b, state_form_input_derivative(bd_s, 2 * m)


def _check_on_manifold(cd: ConstraintDerivatives, v: FloatArray) -> None:
    """Raise ContactError unless c(q) = 0 and J q̇ = 0 (tolerance 1e-8, q̇'s scale above 1)."""
    J = cd.jacobian
    scale_v = max(1.0, float(np.abs(v).max()))
    if np.max(np.abs(cd.residual)) > 1e-8 or np.max(np.abs(J @ v)) > 1e-8 * scale_v:
        raise ContactError("linearise_minimal needs a state on the stance manifold: "
                           f"|c| = {np.max(np.abs(cd.residual)):.2e}, |J q̇| = {np.max(np.abs(J @ v)):.2e}")


def _manifold_lift(cd: ConstraintDerivatives, P: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
    """∂q/∂s (13, m) of the minimal coordinates s = P q, and ∂q̇/∂s at fixed ṡ (13, m)."""
    r = cd.jacobian.shape[0]
    W = _null_basis(cd.jacobian, P)
    Phi = W[:, r:]  # ∂q/∂s
    dv_ds = -W[:, :r] @ np.einsum("rij,i->rj", cd.hessian, v) @ Phi  # ∂q̇/∂s at fixed ṡ
    return Phi, dv_ds


def _state_matrix(d: ConstrainedDerivatives, Ps: FloatArray, Ls: FloatArray,
                  dv_ds: FloatArray) -> FloatArray:
    """The state matrix [[0, I], [∂s̈/∂s, ∂s̈/∂ṡ]] of the selected coordinates (rows Ps, lift Ls,
    ∂q̇/∂s of them dv_ds) from the full model's derivatives d."""
    m = Ps.shape[0]
    aq, av = Ps @ (d.acc_q @ Ls + d.acc_v @ dv_ds), Ps @ d.acc_v @ Ls
    return np.block([[np.zeros((m, m)), np.eye(m)], [aq, av]])


def _state_rows(coords: list[int], state: Sequence[int]) -> list[int]:
    """The rows of the minimal coordinates ``coords`` that the state ``state`` keeps."""
    try:
        chosen = [int(k) for k in state]
    except (TypeError, ValueError):
        raise ParameterError("state", state, "a sequence of coordinate indices") from None
    if not chosen or len(set(chosen)) != len(chosen) or any(k not in coords for k in chosen):
        raise ParameterError("state", state, f"distinct minimal coordinates among {coords}")
    return [coords.index(k) for k in chosen]


def _joint_rows(coords: list[int], joints: Sequence[int], nu: int) -> list[int]:
    try:
        sel = [int(j) for j in joints]
    except (TypeError, ValueError):
        raise ParameterError("joints", joints, "a sequence of torque indices") from None
    if not sel or len(set(sel)) != len(sel) or any(not 0 <= j < nu for j in sel):
        raise ParameterError("joints", joints, f"distinct torque indices in 0..{nu - 1}")
    missing = [j for j in sel if _NBASE + j not in coords]
    if missing:
        raise ParameterError("joints", joints, "joints whose angles are minimal coordinates")
    return [coords.index(_NBASE + j) for j in sel]
