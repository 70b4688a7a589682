"""Fixed-step compiled integration of the contact-constrained full model, and contact checks.

The plant of the closed-loop simulation advances the state (q, q̇) by a fixed step dt (default
1 ms, the controller's period) with the joint torques held over the step (zero-order hold, as a
1 kHz digital controller outputs them). Every step solves the KKT system of
:mod:`sagittal.sim.compiled_contact` with Baumgarte stabilisation
(J q̈ = −J̇ q̇ − 2α J q̇ − β² c).

Two schemes (``method``):

* :data:`SEMI_IMPLICIT_EULER` (default): q̇ₖ₊₁ = q̇ₖ + dt q̈(qₖ, q̇ₖ), qₖ₊₁ = qₖ + dt q̇ₖ₊₁. One
  KKT solve per step, which is what makes the plant cheaper per step than MuJoCo's own
  (semi-implicit Euler) ``mj_step`` on the same body (2.7× its bare step, 4.9× its step with
  the stance foot welded, in ``benchmarks/bench_plant.py``); the velocity update uses the forces of
  the step's start, the position update the new velocity, so that, unlike explicit Euler, it
  does not pump energy into oscillations (the energy error stays bounded, ~1e-5 relative over
  2 s of a frictionless passive stance, instead of growing). First order: over 0.2 s of a
  moving stance its error against a tight ``solve_ivp`` is 1.7e-3 rad (≈ 1 % of the motion)
  and halves with dt (tests). The simulation's accuracy figures (tracking errors of 0.5°, and
  1e-6 rad with impacts off) are then a property of the feedback loop, for which this error
  is a small smooth disturbance; where a reference answer is needed, use RK4.
* :data:`RK4`: the classical fourth-order Runge–Kutta on (q, q̇), four KKT solves per step;
  error O(dt⁴): 2.4e-8 rad against ``solve_ivp`` over the same 0.2 s at dt = 1 ms, energy
  error 2.5e-11 relative over 2 s.

No velocity-level projection (MuJoCo-like) is made: it needs the Jacobian at the new
configuration and a second M-weighted solve per step, about the cost of a second KKT solve,
for no gain in order over semi-implicit Euler with Baumgarte, whose constraint drift stays
bounded at a few 1e-6 m over 2 s of stance (flat 1.5e-6, rolling 2.9e-6; without Baumgarte
8.7e-6 and 2.9e-4; RK4 6e-13 and 6e-10; tests).

Unilateral contact is *checked*, not enforced (the stance feet are chosen by the scenario's
contact logic): :func:`contact_flags` flags a foot that pulls on the ground (Fy < 0), slips
(|Fx| > μ Fy) or, for a flat foot, has its centre of pressure outside heel..toe (a rolling
foot's contact point is on its sole, or on the toe or heel edge it pivots on past it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numba as nb
import numpy as np

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact
from sagittal.model.kernels import full as _k
from sagittal.model.planar import FullModel
from sagittal.sim.compiled_contact import (
    FLAT,
    HEEL_POINT,
    KKT_WORK_SHAPE,
    MAX_ROWS,
    NONE,
    TOE_POINT,
    WORK_SHAPE,
    contact_arrays,
    foot_forces_into,
    kkt_into,
)

__all__ = [
    "COP_OFF_SOLE",
    "COP_ROUNDING_M",
    "DEFAULT_STABILISATION",
    "FORCE_ROUNDING_N",
    "METHODS",
    "PULLS",
    "RK4",
    "SEMI_IMPLICIT_EULER",
    "SLIPS",
    "SOLE_IN_FLOOR",
    "Trajectory",
    "contact_flags",
    "describe_flags",
    "simulate",
    "simulate_plant",
    "step",
]

#: Integration schemes.
SEMI_IMPLICIT_EULER, RK4 = 0, 1
#: Their codes by name (the ``method`` of the scenarios).
METHODS = {"semi_implicit_euler": SEMI_IMPLICIT_EULER, "rk4": RK4}
#: Baumgarte (α, β) [1/s] of the simulation: critically damped constraint error, 50 ms time
#: constant; α dt, β dt ≪ 1 at 1 ms, so both schemes integrate the error dynamics stably.
DEFAULT_STABILISATION = (20.0, 20.0)
#: Contact-check flags (bits). SOLE_IN_FLOOR is the walk's (:class:`~sagittal.sim.walk_events.SoleInFloor`).
PULLS, SLIPS, COP_OFF_SOLE, SOLE_IN_FLOOR = 1, 2, 4, 8
#: What the contact checks forgive as rounding: a force within this of the condition's boundary
#: [N] (the KKT solve's forces are exact to ~1e-9 N at walking loads) and a centre of pressure
#: within this of the sole's edge [m]. Anything past these is a force a real foot cannot carry.
FORCE_ROUNDING_N = 1e-6
COP_ROUNDING_M = 1e-6
_FLAG_TEXT = {PULLS: "pulls on the ground (Fy < 0)", SLIPS: "slips (|Fx| > μ Fy)",
              COP_OFF_SOLE: "centre of pressure off the sole", SOLE_IN_FLOOR: "sole in the floor"}
_NQ = int(_k.NQ)
_NU = int(_k.NU)
_KKT_ROWS = KKT_WORK_SHAPE[0]


# --- contact checks ------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def flags_into(P, kinds, friction, forces, cop, flags):
    """:func:`contact_flags` from the point positions P, into flags (2,) (in a compiled loop, a
    row of its record)."""
    for f in range(2):
        flags[f] = 0
        kind = kinds[f]
        if kind == NONE:
            continue
        fx, fy = forces[f, 0], forces[f, 1]
        if fy < -FORCE_ROUNDING_N:
            flags[f] |= PULLS
        if abs(fx) > friction[f] * fy + FORCE_ROUNDING_N:
            flags[f] |= SLIPS
        if kind == FLAT:
            # NaN (Fy = 0) is not on the sole either.
            if not (P[HEEL_POINT[f], 0] - COP_ROUNDING_M <= cop[f] <= P[TOE_POINT[f], 0] + COP_ROUNDING_M):
                flags[f] |= COP_OFF_SOLE
        # A rolling foot's contact point is on its sole, or on the toe or heel edge it pivots on.


@nb.njit(cache=True)
def _flags_from(P, q, kinds, friction, soles, forces, cop):
    flags = np.zeros(2, dtype=np.int64)
    flags_into(P, kinds, friction, forces, cop, flags)
    return flags


@nb.njit(cache=True)
def contact_flags(q, kinds, friction, soles, forces, cop, p):
    """Unilateral-contact checks of each stance foot.

    Parameters
    ----------
    q : ndarray, shape (13,)
    kinds : ndarray of int64, shape (2,)
    friction : ndarray, shape (2,)
        Coulomb μ per foot.
    soles : ndarray, shape (2, SOLE_COLUMNS)
    forces : ndarray, shape (2, 3)
        (Fx, Fy, M) per foot [N, N, N·m], as :func:`~sagittal.sim.compiled_contact.foot_forces`.
    cop : ndarray, shape (2,)
        Centre of pressure x per foot [m].
    p : ndarray
        ``model.parameter_vector``.

    Returns
    -------
    flags : ndarray of int64, shape (2,)
        Per foot, an OR of :data:`PULLS` (Fy < 0), :data:`SLIPS` (|Fx| > μ Fy) and
        :data:`COP_OFF_SOLE` (flat: CoP outside [heel x, toe x]), each past rounding
        (:data:`FORCE_ROUNDING_N`, :data:`COP_ROUNDING_M`); 0 when admissible or in the air.
    """
    return _flags_from(_k.point_positions(q, p), q, kinds, friction, soles, forces, cop)


def describe_flags(flags: int) -> list[str]:
    """The conditions a flag word of :func:`contact_flags` reports, in words."""
    return [text for bit, text in _FLAG_TEXT.items() if int(flags) & bit]


# --- one step ---------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _stage_torque(q, tau, stiffness, rest, u):
    nfree = _NQ - _NU
    for j in range(_NU):
        u[j] = tau[j] - stiffness[j] * (q[nfree + j] - rest[j])


@nb.njit(cache=True, inline="always")
def step(q, v, tau, stiffness, rest, kinds, references, soles, p, dt, alpha, beta, method, work, lam,
         stage):
    """Advance (q, v) by one fixed step dt, in place.

    Inlined into compiled callers (the loop of :func:`simulate`, and the single-phase compiled
    loops of the tests and benchmarks), so that its array arguments cost no reference counting
    per step; called from Python (the walk) it is an ordinary compiled function.

    The joint torque is ``tau`` held over the step (zero-order hold, a controller's output) plus
    a passive joint spring −stiffness ⊙ (q[3:] − rest), which is part of the mechanics and so is
    evaluated at every stage (zero stiffness: none).

    Parameters
    ----------
    q, v : ndarray, shape (13,)
        State [m, rad; m/s, rad/s]; overwritten with the state at t + dt.
    tau : ndarray, shape (10,)
        Joint torques [N·m], constant over the step.
    stiffness, rest : ndarray, shape (10,)
        Joint spring [N·m/rad] and rest angles [rad].
    kinds, references, soles, p
        As :func:`~sagittal.sim.compiled_contact.constrained_forward_dynamics`.
    dt : float
        Step [s].
    alpha, beta : float
        Baumgarte gains [1/s].
    method : int
        :data:`SEMI_IMPLICIT_EULER` or :data:`RK4`.
    work : ndarray, shape WORK_SHAPE
        Scratch for the KKT solves (:data:`~sagittal.sim.compiled_contact.WORK_SHAPE`); the
        returned P is a view of it, valid until the next step with it.
    lam : ndarray, shape (MAX_ROWS,)
        Receives λ at the start of the step (right foot rows first).
    stage : ndarray, shape (7, 13)
        Scratch (stage states and rates).

    Returns
    -------
    m : int
        Constraint rows.
    P : ndarray, shape (npts, 2)
        Point positions at the start of the step [m].
    """
    acc, u = stage[0], stage[6, :_NU]
    _stage_torque(q, tau, stiffness, rest, u)
    m, P = kkt_into(q, v, u, kinds, references, soles, p, alpha, beta, work[:_KKT_ROWS], acc, lam)
    if method == SEMI_IMPLICIT_EULER:
        for i in range(_NQ):
            v[i] += dt * acc[i]
            q[i] += dt * v[i]
        return m, P
    _rk4_stages(q, v, acc, u, tau, stiffness, rest, kinds, references, soles, p, dt, alpha, beta, work,
                stage)
    return m, P


@nb.njit(cache=True, inline="always")
def _rk4_stages(q, v, acc, u, tau, stiffness, rest, kinds, references, soles, p, dt, alpha, beta, work,
                stage):
    """The rest of a classical RK4 step on x = (q, v), in place, from the first stage's q̈ ``acc``
    (u: the stage torques' scratch): rates (v_s, a(q_s, v_s)) at the other three stages, each its
    own KKT solve in the stages' own scratch (so that P, in the first block of ``work``, stays the
    step's start)."""
    qs, vs, sq, sv, ac = stage[1], stage[2], stage[3], stage[4], stage[5]
    stage_work = work[_KKT_ROWS:2 * _KKT_ROWS]
    scratch = work[2 * _KKT_ROWS, :MAX_ROWS]
    for i in range(_NQ):
        sq[i] = v[i]
        sv[i] = acc[i]
        qs[i] = q[i] + 0.5 * dt * v[i]
        vs[i] = v[i] + 0.5 * dt * acc[i]
    for s in range(3):
        _stage_torque(qs, tau, stiffness, rest, u)
        kkt_into(qs, vs, u, kinds, references, soles, p, alpha, beta, stage_work, ac, scratch)
        w = 2.0 if s < 2 else 1.0
        h = 0.5 * dt if s == 0 else dt
        for i in range(_NQ):
            sq[i] += w * vs[i]
            sv[i] += w * ac[i]
        if s < 2:
            for i in range(_NQ):
                vi = vs[i]
                qs[i] = q[i] + h * vi
                vs[i] = v[i] + h * ac[i]
    for i in range(_NQ):
        q[i] += dt / 6.0 * sq[i]
        v[i] += dt / 6.0 * sv[i]


@nb.njit(cache=True)
def simulate(q0, v0, tau, kinds, references, friction, soles, p, dt, n_steps, alpha, beta, method,
             stiffness, rest):
    """Integrate the constrained plant for n_steps fixed steps (compiled loop).

    The held torque of step k is ``tau[k]`` (or ``tau[0]`` for every step when tau has one row);
    an optional passive joint spring ``−stiffness ⊙ (q[3:] − rest)`` (zero stiffness: none) acts
    besides, as in :func:`step` (tests and benchmarks use it to hold a posture).

    Parameters
    ----------
    q0, v0 : ndarray, shape (13,)
    tau : ndarray, shape (1 or ≥ n_steps, 10)
        Joint torques [N·m].
    kinds, references, friction, soles : ndarray
        The contact arrays (:class:`~sagittal.sim.compiled_contact.ContactArrays`).
    p : ndarray
        ``model.parameter_vector``.
    dt : float
        Step [s].
    n_steps : int
    alpha, beta : float
        Baumgarte gains [1/s].
    method : int
        :data:`SEMI_IMPLICIT_EULER` or :data:`RK4`.
    stiffness, rest : ndarray, shape (10,)
        Joint spring [N·m/rad] and its rest angles [rad].

    Returns
    -------
    Q, V : ndarray, shape (n_steps + 1, 13)
        States at t = k dt.
    F : ndarray, shape (n_steps, 2, 3)
        Foot forces (Fx, Fy, M) at the start of each step [N, N, N·m].
    COP : ndarray, shape (n_steps, 2)
        Centres of pressure x [m].
    FLAGS : ndarray of int64, shape (n_steps, 2)
        :func:`contact_flags` at the start of each step.
    """
    Q = np.empty((n_steps + 1, _NQ))
    V = np.empty((n_steps + 1, _NQ))
    F = np.zeros((n_steps, 2, 3))
    COP = np.empty((n_steps, 2))
    FLAGS = np.zeros((n_steps, 2), dtype=np.int64)
    q = q0.copy()
    v = v0.copy()
    Q[0] = q
    V[0] = v
    work = np.empty(WORK_SHAPE)
    lam = np.zeros(MAX_ROWS)
    stage = np.empty((7, _NQ))
    for k in range(n_steps):
        row = tau[0] if tau.shape[0] == 1 else tau[k]
        q_start = Q[k]
        m, P = step(q, v, row, stiffness, rest, kinds, references, soles, p, dt, alpha, beta, method,
                    work, lam, stage)
        foot_forces_into(P, q_start, lam[:m], kinds, soles, F[k], COP[k])
        flags_into(P, kinds, friction, F[k], COP[k], FLAGS[k])
        Q[k + 1] = q
        V[k + 1] = v
    return Q, V, F, COP, FLAGS


# --- Python side ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Trajectory:
    """Result of :func:`simulate_plant`.

    Attributes
    ----------
    time : ndarray, shape (n + 1,)
        [s].
    q, v : ndarray, shape (n + 1, 13)
    forces : ndarray, shape (n, 2, 3)
        Per step and foot (right, left): (Fx, Fy, M) [N, N, N·m] at the step's start.
    cop : ndarray, shape (n, 2)
        Centres of pressure x [m] (NaN in the air).
    flags : ndarray of int64, shape (n, 2)
        :func:`contact_flags` per step and foot.
    """

    time: FloatArray
    q: FloatArray
    v: FloatArray
    forces: FloatArray
    cop: FloatArray
    flags: np.ndarray


def simulate_plant(model: FullModel, q0: FloatArray, v0: FloatArray, tau: FloatArray,
                   contacts: list[FootContact] | tuple[FootContact, ...], n_steps: int,
                   dt: float = 1e-3,
                   stabilisation: tuple[float, float] = DEFAULT_STABILISATION,
                   method: Literal["semi_implicit_euler", "rk4"] = "semi_implicit_euler",
                   stiffness: FloatArray | float = 0.0, rest: FloatArray | None = None) -> Trajectory:
    """Run :func:`simulate` with FootContact objects and checked arguments.

    Parameters
    ----------
    model : FullModel
    q0, v0 : ndarray, shape (13,)
    tau : ndarray, shape (10,) or (n_steps, 10)
        Constant or per-step joint torques [N·m].
    contacts : list of FootContact
        Stance feet, fixed for the run (empty: flight).
    n_steps : int
    dt : float
        Step [s], default 1 ms.
    stabilisation : (float, float)
        Baumgarte (α, β) [1/s].
    method : {"semi_implicit_euler", "rk4"}
    stiffness : float or ndarray, shape (10,)
        Joint spring [N·m/rad]; 0 for none.
    rest : ndarray, shape (10,), optional
        Spring rest angles [rad]; default q0[3:].
    """
    if method not in METHODS:
        raise ParameterError("method", method, "'semi_implicit_euler' or 'rk4'")
    if not (isinstance(n_steps, int | np.integer) and n_steps >= 0):
        raise ParameterError("n_steps", n_steps, "an integer >= 0")
    if not (np.isfinite(dt) and dt > 0):
        raise ParameterError("dt", dt, "a finite number > 0 (s)")
    q0 = np.ascontiguousarray(q0, dtype=float)
    v0 = np.ascontiguousarray(v0, dtype=float)
    torque = np.ascontiguousarray(np.atleast_2d(np.asarray(tau, dtype=float)))
    if torque.ndim != 2 or torque.shape[1] != _NU or not (torque.shape[0] == 1 or torque.shape[0] >= n_steps):
        raise ParameterError("tau", torque.shape, f"shape ({_NU},) or (n_steps, {_NU})")
    k = np.ascontiguousarray(np.broadcast_to(np.asarray(stiffness, dtype=float), (_NU,)))
    r = q0[_NQ - _NU:].copy() if rest is None else np.ascontiguousarray(rest, dtype=float)
    a = contact_arrays(model, contacts)
    Q, V, F, COP, FLAGS = simulate(q0, v0, torque, a.kinds, a.references, a.friction, a.soles,
                                   model.parameter_vector, float(dt), int(n_steps),
                                   float(stabilisation[0]), float(stabilisation[1]),
                                   METHODS[method], k, r)
    return Trajectory(np.arange(n_steps + 1) * float(dt), Q, V, F, COP, FLAGS)
