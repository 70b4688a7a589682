"""Equations of motion of planar rigid-body systems, derived by machine (sympy).

A :class:`PlanarSystem` describes a model by its generalized coordinates, the world position of
every body's centre of mass, every body's absolute orientation, the relative joint angles that
the actuators drive, and named points of interest. :func:`derive` then applies Lagrange's
equations (paper, eq. 3) to

* the kinetic energy  T = Σ ½ mᵢ |ċᵢ|² + ½ Iᵢ ωᵢ²            (eq. 4),
* the potential energy V = Σ mᵢ g yᵢ                           (eq. 7 for the reduced model),
* the Rayleigh function R = ½ Σ bⱼ θ̇ⱼ²                         (eq. 8),

giving M(q) q̈ + C(q, q̇) q̇ + G(q) + B q̇ = D τ                  (eq. 5, friction kept apart).

M = Σ mᵢ Jᵢᵀ Jᵢ + Iᵢ Jωᵢᵀ Jωᵢ is the Hessian of T in q̇. C = Σ mᵢ Jᵢᵀ J̇ᵢ is the body-wise
factorisation of the Coriolis/centrifugal terms (planar angular Jacobians are constant); with it
Ṁ − 2C = Σ mᵢ (J̇ᵢᵀ Jᵢ − Jᵢᵀ J̇ᵢ) is skew-symmetric by construction. For the paper's absolute
angles it reduces to C_ij = a_ij sin(φᵢ − φⱼ) φ̇ⱼ, the form of eq. (10). G = ∂V/∂q, B = ∂²R/∂q̇²
and D = (∂θ/∂q)ᵀ (eq. 12). No matrix is typed by hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

__all__ = ["Derivation", "PlanarBody", "PlanarSystem", "derive", "down", "rot", "up"]


def up(angle: sp.Expr) -> sp.Matrix:
    """Unit vector of the upward vertical rotated CCW by ``angle``: (−sin a, cos a)."""
    return sp.Matrix([-sp.sin(angle), sp.cos(angle)])


def down(angle: sp.Expr) -> sp.Matrix:
    """Unit vector of the downward vertical rotated CCW by ``angle``: (sin a, −cos a)."""
    return sp.Matrix([sp.sin(angle), -sp.cos(angle)])


def rot(angle: sp.Expr, local: sp.Matrix) -> sp.Matrix:
    """A body-fixed vector ``local`` (x forward, y up at angle 0) rotated CCW by ``angle``."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([c * local[0] - s * local[1], s * local[0] + c * local[1]])


@dataclass
class PlanarBody:
    """One rigid body: orientation (linear in q), COM position, mass and centroidal inertia."""

    name: str
    angle: sp.Expr
    com: sp.Matrix
    mass: sp.Symbol
    inertia: sp.Symbol


@dataclass
class PlanarSystem:
    """A planar multibody model, described symbolically.

    Attributes
    ----------
    name : str
        Module name of the generated kernels.
    q : list of sympy.Symbol
        Generalized coordinates, in order.
    params : list of sympy.Symbol
        Parameters, in the order of the numeric parameter vector ``p``.
    bodies : list of PlanarBody
    joint_angles : list of sympy.Expr
        Relative joint angles θⱼ(q), linear in q, one per actuator, in torque order.
    joint_friction : list of sympy.Symbol
        Viscous coefficient bⱼ of each joint angle.
    points : dict of str to sympy.Matrix
        Named points (joints, contact references) whose kinematics are generated.
    gravity : sympy.Symbol
    contact_points : tuple of str
        The points of ``points`` that contacts constrain (the full model's ankles): a compiled
        contact step needs their Jacobians and drifts at every step, so the generated
        ``step_terms`` kernel fuses them with M, C q̇ + G and the point positions
        (:mod:`sagittal.model.codegen`). Empty: no such kernel.
    """

    name: str
    q: list[sp.Symbol]
    params: list[sp.Symbol]
    bodies: list[PlanarBody]
    joint_angles: list[sp.Expr]
    joint_friction: list[sp.Symbol]
    points: dict[str, sp.Matrix]
    gravity: sp.Symbol
    contact_points: tuple[str, ...] = ()
    v: list[sp.Symbol] = field(init=False)
    a: list[sp.Symbol] = field(init=False)

    def __post_init__(self) -> None:
        unknown = [name for name in self.contact_points if name not in self.points]
        if unknown:
            raise ValueError(f"contact points {unknown} are not among the named points")
        self.v = [sp.Symbol(f"v{i}") for i in range(len(self.q))]
        self.a = [sp.Symbol(f"a{i}") for i in range(len(self.q))]


@dataclass
class Derivation:
    """Symbolic results of :func:`derive` (sympy expressions in q, v, a and the parameters)."""

    mass_matrix: sp.Matrix  # (n, n)
    coriolis_matrix: sp.Matrix  # (n, n), friction excluded
    gravity: sp.Matrix  # (n,)
    bias: sp.Matrix  # (n,) C q̇ + G
    friction_matrix: sp.Matrix  # (n, n) B = ∂²R/∂q̇², in the parameters only
    torque_distribution: sp.Matrix  # (n, m) D = (∂θ/∂q)ᵀ, constant
    segment_angle_map: sp.Matrix  # (nbodies, n) absolute angles = map @ q (linear)
    kinetic_energy: sp.Expr
    potential_energy: sp.Expr
    point_names: list[str]
    point_positions: sp.Matrix  # (npts, 2)
    point_jacobians: list[sp.Matrix]  # npts × (2, n)
    point_drifts: sp.Matrix  # (npts, 2) J̇ q̇
    mass_matrix_derivative: list[sp.Matrix]  # n × (n, n): ∂M/∂q_k
    bias_jacobian_q: sp.Matrix  # (n, n) ∂(C q̇ + G)/∂q
    bias_jacobian_v: sp.Matrix  # (n, n) ∂(C q̇)/∂q̇
    inertia_jacobian_q: sp.Matrix  # (n, n) ∂(M(q) a)/∂q
    body_com: sp.Matrix  # (nbodies, 2)
    body_com_jacobians: list[sp.Matrix]  # nbodies × (2, n)
    body_com_drifts: sp.Matrix  # (nbodies, 2)


def _linear_map(exprs: list[sp.Expr], q: list[sp.Symbol]) -> sp.Matrix:
    jac = sp.Matrix(exprs).jacobian(q)
    if any(sp.diff(e, x) != 0 for e in jac for x in q):
        raise ValueError("joint and segment angles must be linear in the coordinates")
    return jac


def _drift(position: sp.Matrix, jac: sp.Matrix, q: list[sp.Symbol], v: list[sp.Symbol]) -> sp.Matrix:
    """J̇ q̇ of a point: the acceleration it has when q̈ = 0."""
    jv = jac * sp.Matrix(v)
    return jv.jacobian(q) * sp.Matrix(v)


def derive(system: PlanarSystem) -> Derivation:
    """Apply Lagrange's equations (3) to a planar system; see the module docstring."""
    q, v, a = system.q, system.v, system.a
    vq = sp.Matrix(v)
    angle_map = _linear_map([b.angle for b in system.bodies], q)

    mass, coriolis, potential, com_rows, com_jacs, com_drifts = _body_terms(system, angle_map)
    gravity = sp.Matrix([sp.diff(potential, x) for x in q])
    bias = coriolis * vq + gravity
    theta_map, friction = _joint_friction(system)
    kinetic = (vq.T * mass * vq)[0] / 2
    names, positions, jacs, drifts = _point_terms(system)

    dmass = [mass.diff(x) for x in q]
    av = sp.Matrix(a)
    return Derivation(
        mass_matrix=mass,
        coriolis_matrix=coriolis,
        gravity=gravity,
        bias=bias,
        friction_matrix=friction,
        torque_distribution=theta_map.T,
        segment_angle_map=angle_map,
        kinetic_energy=kinetic,
        potential_energy=potential,
        point_names=names,
        point_positions=sp.Matrix(positions),
        point_jacobians=jacs,
        point_drifts=sp.Matrix(drifts),
        mass_matrix_derivative=dmass,
        bias_jacobian_q=bias.jacobian(q),
        bias_jacobian_v=(coriolis * vq).jacobian(v),
        inertia_jacobian_q=sp.Matrix.hstack(*[dm * av for dm in dmass]),
        body_com=sp.Matrix(com_rows),
        body_com_jacobians=com_jacs,
        body_com_drifts=sp.Matrix(com_drifts),
    )


def _body_terms(system: PlanarSystem, angle_map: sp.Matrix) -> tuple[
        sp.Matrix, sp.Matrix, sp.Expr, list[list[sp.Expr]], list[sp.Matrix], list[list[sp.Expr]]]:
    """Sums over the bodies: M(q), the Coriolis matrix (from the COM velocity Jacobians and their
    rates) and V(q); and each body's COM position, Jacobian and drift J̇ q̇."""
    q, v = system.q, system.v
    n = len(q)
    vq = sp.Matrix(v)
    mass = sp.zeros(n, n)
    coriolis = sp.zeros(n, n)
    potential = sp.Integer(0)
    com_rows, com_jacs, com_drifts = [], [], []
    for k, body in enumerate(system.bodies):
        jac = body.com.jacobian(q)
        jdot = sp.Matrix(2, n, lambda r, c, jac=jac: sum(
            sp.diff(jac[r, c], q[i]) * v[i] for i in range(n)))
        jw = angle_map[k, :]
        mass += body.mass * jac.T * jac + body.inertia * jw.T * jw
        coriolis += body.mass * jac.T * jdot
        potential += body.mass * system.gravity * body.com[1]
        com_rows.append(list(body.com))
        com_jacs.append(jac)
        com_drifts.append(list(jdot * vq))
    return mass, coriolis, potential, com_rows, com_jacs, com_drifts


def _joint_friction(system: PlanarSystem) -> tuple[sp.Matrix, sp.Matrix]:
    """The joint angles' map θ = Θ q and the viscous friction matrix Σ_j b_j Θ_jᵀ Θ_j."""
    q = system.q
    n = len(q)
    theta_map = _linear_map(system.joint_angles, q)
    friction = sp.zeros(n, n)
    for j, b in enumerate(system.joint_friction):
        friction += b * theta_map[j, :].T * theta_map[j, :]
    return theta_map, friction


def _point_terms(system: PlanarSystem
                 ) -> tuple[list[str], list[list[sp.Expr]], list[sp.Matrix], list[list[sp.Expr]]]:
    """The named points: their names, positions, Jacobians and drifts J̇ q̇."""
    q, v = system.q, system.v
    names = list(system.points)
    positions, jacs, drifts = [], [], []
    for name in names:
        pos = system.points[name]
        jac = pos.jacobian(q)
        positions.append(list(pos))
        jacs.append(jac)
        drifts.append(list(_drift(pos, jac, q, v)))
    return names, positions, jacs, drifts
