"""The honest contact plant: feet that lift, tip, roll and slide, by one complementarity problem per step.

Each foot touches a flat floor (height ``floor_height_m``) through a convex sole:

* a **rolling** sole (the two designs of Fig. 7, :mod:`sagittal.model.soles`) at its lowest
  point, which moves along the sole as the foot rolls and stops at the heel or toe edge, where
  the foot pivots (the edge is then the lowest point);
* a **flat** sole along its heel–toe segment, i.e. at its heel and toe corners: the normal
  impulses of the two corners are each ≥ 0, so the centre of pressure stays on the sole and the
  foot tips about an edge when the moment asks for more.

Formulation
-----------
A time-stepping complementarity scheme (Stewart & Trinkle 1996, Anitescu & Potra 1997): over a
step dt the joint torques are held, and the contact impulses p (normal pₙ, tangential pₜ per
contact point) enter the velocity update of semi-implicit Euler ::

    M (v⁺ − v) = dt (D τ + Q_ext − C q̇ − G − B q̇) + Jₙᵀ pₙ + Jₜᵀ pₜ,    q⁺ = q + dt v⁺,

with, per contact point, the conditions of a rigid unilateral Coulomb contact at the velocity
level (the planar friction cone is exactly two directions, so nothing is linearised):

    0 ≤ pₙ ⟂ Jₙ v⁺ + φ/dt ≥ 0                     (no pull; the gap φ closes, never inverts)
    0 ≤ β± ⟂ σ ± Jₜ v⁺ ≥ 0,  pₜ = β⁺ − β⁻         (friction opposes sliding)
    0 ≤ σ ⟂ μ pₙ − β⁺ − β⁻ ≥ 0                    (inside the cone; on its edge while sliding)

σ is the sliding speed. For a point already in penetration (φ < 0, the first-order drift of
the scheme) the gap term is κ φ instead of φ/dt, a drift correction with the time constant 1/κ
(:data:`DEFAULT_DRIFT_RATE`, as the Baumgarte rate of :mod:`sagittal.sim.integrator`).
Eliminating v⁺ with W = J M⁻¹ Jᵀ gives one LCP of 4 unknowns per contact point, solved exactly by
:func:`sagittal.sim.lcp.lemke_into`.

Why this and not an active-set scheme with event location: the LCP decides everything a walk's
contacts do — touchdown (a plastic impact: the landing point's approach speed is removed in the
step it lands, and the contact set after it is the LCP's own answer), lift-off, stick, slide,
rolling to an edge and tipping about it — in one uniform rule, with no guard, no mode table and
no re-stepping, and each step's contact forces satisfy the contact laws by construction (the
unknowns are ≥ 0 and inside the cone). The price is first order in dt (as the semi-implicit
Euler plant already is) and a penetration drift of order dt² per step, corrected by κ.

A small regularisation ε (:data:`REGULARISATION`, relative to W's largest diagonal entry) is
added to W's diagonal. Two flat feet flat on the floor have 8 contact rows for 6 independent
constraints, so W is singular and the split of the impulses between the corners is not unique;
ε makes it unique (Lemke's pivots fail on the exactly singular W). It is a compliance: a
velocity error of ε max diag(W) per unit impulse, about 1e-6 m/s under a standing body's weight at
dt = 1 ms, which the drift correction holds at ~1e-7 m.

Should Lemke's pivoting fail on a numerically degenerate problem (two feet side by side give
exactly tied ratios), or end with a residual above :data:`LCP_TOLERANCE` (pivots on nearly
singular entries), the same LCP is solved exactly by trying each point's contact mode
(:func:`_contact_modes`); only if no mode satisfies the conditions does the step end
:data:`STEP_CONTACT_UNSOLVED`.

Only points within :data:`CONTACT_MARGIN_M` of the floor enter the problem (a point higher up
cannot reach the floor in one step at any walking speed).

Everything is in SI units and world axes (x forward, y up); forces are the floor's on the foot.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numba as nb
import numpy as np

from sagittal.conventions import FloatArray, FullSegment
from sagittal.errors import ParameterError
from sagittal.model.kernels import full as _k
from sagittal.model.planar import FullModel
from sagittal.sim.compiled_contact import (
    _FRICTION_INDEX,
    FLAT,
    HEEL_POINT,
    ROLLING,
    TOE_POINT,
    TREE_PARENT,
    sole_arrays,
    sole_height,
    tree_ltdl,
    tree_solve,
    tree_solve_transposed,
    work_block,
)
from sagittal.sim.lcp import LCP_SOLVED, lcp_work_sizes, lemke_into, residual

__all__ = [
    "CONTACT_MARGIN_M",
    "DEFAULT_DRIFT_RATE",
    "LCP_TOLERANCE",
    "REGULARISATION",
    "STEP_CONTACT_UNSOLVED",
    "STEP_NOT_FINITE",
    "STEP_OK",
    "STEP_STATUS",
    "WORK_FLOATS",
    "WORK_INTS",
    "ContactPlant",
    "ContactStep",
    "ContactTrajectory",
    "ContactWork",
    "FloorContact",
    "contact_step",
    "contact_step_into",
    "new_contact_work",
    "simulate_contact",
]

#: Height above the floor below which a sole point enters the step's contact problem [m].
CONTACT_MARGIN_M = 0.02
#: Drift correction κ of a point found below the floor [1/s] (50 ms time constant).
DEFAULT_DRIFT_RATE = 20.0
#: Diagonal regularisation of W, relative to its largest diagonal entry.
REGULARISATION = 1e-7
#: Largest LCP residual accepted from Lemke's pivoting (max of −z, −w, |zᵢ wᵢ|; impulses in
#: N·s, velocities in m/s); past it the exact mode search is used instead.
LCP_TOLERANCE = 1e-10
#: Outcomes of :func:`contact_step_into` (and :func:`contact_step`).
STEP_OK, STEP_CONTACT_UNSOLVED, STEP_NOT_FINITE = 0, 1, 2
#: Their names (the statuses of :class:`ContactTrajectory`).
STEP_STATUS = {STEP_OK: "completed", STEP_CONTACT_UNSOLVED: "contact_unsolved", STEP_NOT_FINITE: "not_finite"}
#: Most contact points: two flat feet, heel and toe each.
MAX_POINTS = 4

_NQ = int(_k.NQ)
_NPTS = len(_k.POINT_NAMES)
_POINTS = tuple(_k.POINT_NAMES)
_ANKLE = np.array([_POINTS.index("r_ankle"), _POINTS.index("l_ankle")], dtype=np.int64)
# Rows of SEGMENT_ANGLE_MAP giving each foot's absolute angle θ = row · q, (2, 13).
_FOOT_ANGLE = np.ascontiguousarray(
    np.asarray(_k.SEGMENT_ANGLE_MAP)[[FullSegment.RIGHT_FOOT, FullSegment.LEFT_FOOT]], dtype=np.float64)
_SHAPE_CODES = {"flat": FLAT, "rolling": ROLLING}
if tuple(_k.CONTACT_POINTS) != ("r_ankle", "l_ankle"):  # pragma: no cover - generated code changed
    raise RuntimeError("the generated step_terms no longer gives the ankles' terms, right then left")
#: The unactuated base coordinates: D = [0; I] puts τ on the last NQ − NFREE coordinates.
_NFREE = _NQ - int(_k.NU)
_D_IS_SELECTION = np.array_equal(np.asarray(_k.TORQUE_DISTRIBUTION), np.eye(_NQ, int(_k.NU), -_NFREE))
if not _D_IS_SELECTION:  # pragma: no cover - generated code changed
    raise RuntimeError("the generated torque distribution is no longer [0; I]")


# --- contact candidates --------------------------------------------------------------------------
@nb.njit(cache=True)
def _corner(P, Jank, f, point, rows, k, foot, gap, x, floor):
    """A flat sole's corner (heel or toe point) as candidate k: gap, x and its velocity rows."""
    a = P[_ANKLE[f]]
    dx, dy = P[point, 0] - a[0], P[point, 1] - a[1]
    for j in range(_NQ):
        # ṗ = ȧ + θ̇ ẑ × (p − a)
        rows[k, j] = Jank[2 * f + 1, j] + dx * _FOOT_ANGLE[f, j]
        rows[MAX_POINTS + k, j] = Jank[2 * f, j] - dy * _FOOT_ANGLE[f, j]
    foot[k], gap[k], x[k] = f, P[point, 1] - floor, P[point, 0]


@nb.njit(cache=True)
def _lowest_point(q, P, Jank, sole, f, rows, k, foot, gap, x, floor):
    """A rolling sole's lowest point (on the sole, or the edge it pivots on) as candidate k."""
    theta = 0.0
    for j in range(_NQ):
        theta += _FOOT_ANGLE[f, j] * q[j]
    h, dh, _ = sole_height(sole, theta)
    a = P[_ANKLE[f]]
    for j in range(_NQ):
        # Velocity of the sole's material point at the contact: vertical, then horizontal.
        rows[k, j] = Jank[2 * f + 1, j] - dh * _FOOT_ANGLE[f, j]
        rows[MAX_POINTS + k, j] = Jank[2 * f, j] + h * _FOOT_ANGLE[f, j]
    foot[k], gap[k], x[k] = f, a[1] - h - floor, a[0] - dh


@nb.njit(cache=True)
def candidates(q, P, Jank, shapes, soles, floor, rows, foot, gap, x):
    """The sole points near the floor, into caller-owned arrays.

    Parameters
    ----------
    q : ndarray, shape (13,)
    P : ndarray, shape (n_points, 2)
        Point positions at q [m].
    Jank : ndarray, shape (4, 13)
        The ankles' Jacobians (rows 2f, 2f + 1: x and y of foot f).
    shapes : ndarray of int64, shape (2,)
        FLAT or ROLLING per foot (right, left).
    soles : ndarray, shape (2, SOLE_COLUMNS)
        :func:`~sagittal.sim.compiled_contact.sole_arrays`.
    floor : float
        Floor height [m].
    rows : ndarray, shape (2 MAX_POINTS, 13)
        Receives the normal rows Jₙ (first MAX_POINTS rows) and tangential rows Jₜ (the others).
    foot : ndarray of int64, shape (MAX_POINTS,)
    gap, x : ndarray, shape (MAX_POINTS,)
        Receive each point's foot, gap φ [m] and horizontal position [m].

    Returns
    -------
    int
        The number k of candidates (the first k entries are filled).
    """
    k = 0
    for f in range(2):
        if shapes[f] == FLAT:
            for point in (HEEL_POINT[f], TOE_POINT[f]):
                if P[point, 1] - floor < CONTACT_MARGIN_M:
                    _corner(P, Jank, f, point, rows, k, foot, gap, x, floor)
                    k += 1
        else:
            _lowest_point(q, P, Jank, soles[f], f, rows, k, foot, gap, x, floor)
            if gap[k] < CONTACT_MARGIN_M:
                k += 1
    return k


# --- the step's workspace ----------------------------------------------------------------------
# Offsets of the blocks of a step's float workspace (ContactWork.floats); each block is used as a
# C-contiguous view of its exact shape (a reshaped slice).
_F_M = 0  # M, then its factor M = Lᵀ D L (13, 13)
_F_INV_D = _F_M + _NQ * _NQ  # D⁻¹ (13,)
_F_BIAS = _F_INV_D + _NQ  # C q̇ + G (13,)
_F_P = _F_BIAS + _NQ  # point positions (n_points, 2)
_F_JANK = _F_P + 2 * _NPTS  # the ankles' Jacobians (4, 13)
_F_JDV = _F_JANK + 4 * _NQ  # their drifts (2, 2)
_F_VFREE = _F_JDV + 4  # v_free (13,)
_F_ROWS = _F_VFREE + _NQ  # the candidates' rows (2 MAX_POINTS, 13)
_F_GAP = _F_ROWS + 2 * MAX_POINTS * _NQ  # gaps (MAX_POINTS,)
_F_X = _F_GAP + MAX_POINTS  # horizontal positions (MAX_POINTS,)
_F_Y = _F_X + MAX_POINTS  # J's rows, then Y = L⁻ᵀ Jᵀ as rows (2k, 13)
_F_W = _F_Y + 2 * MAX_POINTS * _NQ  # W = J M⁻¹ Jᵀ (2k, 2k)
_F_JV = _F_W + 4 * MAX_POINTS * MAX_POINTS  # J v_free (2k,)
_F_A = _F_JV + 2 * MAX_POINTS  # the LCP's A (4k, 4k)
_F_B = _F_A + 16 * MAX_POINTS * MAX_POINTS  # its b (4k,)
_F_Z = _F_B + 4 * MAX_POINTS  # its solution z (4k,)
_F_IMPULSE = _F_Z + 4 * MAX_POINTS  # (pₙ, pₜ) (2k,)
_F_DV = _F_IMPULSE + 2 * MAX_POINTS  # M⁻¹ Jᵀ p (13,)
_F_FEET = _F_DV + _NQ  # per foot: moment (2,), least sliding speed (2,)
_F_LCP = _F_FEET + 4  # lemke_into's scratch
_LCP_FLOATS, _LCP_INTS = lcp_work_sizes(4 * MAX_POINTS)
#: Sizes of a step's float and int64 workspaces (:class:`ContactWork`).
WORK_FLOATS, WORK_INTS = _F_LCP + _LCP_FLOATS, MAX_POINTS + _LCP_INTS


class ContactWork(NamedTuple):
    """A contact step's scratch space (:func:`contact_step_into`), made once by its caller: every
    entry is written before it is read, so it carries nothing from one step to the next.

    Attributes
    ----------
    floats : ndarray, shape (WORK_FLOATS,)
        The step's matrices and vectors (the ``_F_*`` blocks) and the LCP's tableau.
    ints : ndarray of int64, shape (WORK_INTS,)
        The candidates' feet (MAX_POINTS,), then the LCP's basis and ties.
    """

    floats: FloatArray
    ints: np.ndarray


@nb.njit(cache=True)
def new_contact_work():
    """A fresh :class:`ContactWork` (its entries unset), from Python or compiled code."""
    return ContactWork(np.empty(WORK_FLOATS), np.empty(WORK_INTS, dtype=np.int64))


# --- the step ------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _contact_lcp_into(W, k, drift, gap, foot, friction, dt, kappa, A, b):
    """The Stewart–Trinkle LCP of k points into A (4k, 4k) and b (4k,), from W = J M⁻¹ Jᵀ (2k × 2k,
    normal rows first) and the free contact velocities ``drift`` = J v_free (2k,). Unknowns
    [pₙ, β⁺, β⁻, σ]."""
    A[:, :] = 0.0
    for i in range(k):
        mu = friction[foot[i]]
        for j in range(k):
            wnn, wnt, wtn, wtt = W[i, j], W[i, k + j], W[k + i, j], W[k + i, k + j]
            A[i, j], A[i, k + j], A[i, 2 * k + j] = wnn, wnt, -wnt
            A[k + i, j], A[k + i, k + j], A[k + i, 2 * k + j] = wtn, wtt, -wtt
            A[2 * k + i, j], A[2 * k + i, k + j], A[2 * k + i, 2 * k + j] = -wtn, -wtt, wtt
        A[k + i, 3 * k + i] = 1.0
        A[2 * k + i, 3 * k + i] = 1.0
        A[3 * k + i, i] = mu
        A[3 * k + i, k + i] = -1.0
        A[3 * k + i, 2 * k + i] = -1.0
        phi = gap[i]
        b[i] = drift[i] + (phi / dt if phi >= 0.0 else kappa * phi)
        b[k + i] = drift[k + i]
        b[2 * k + i] = -drift[k + i]
        b[3 * k + i] = 0.0


#: Contact modes of :func:`_contact_modes`, in the order they are tried.
_STICK, _SEPARATE, _SLIDE_FORWARD, _SLIDE_BACK = 0, 1, 2, 3


@nb.njit(cache=True, inline="always")
def _mode_basis(modes, k, friction, foot):
    """For one mode per point: the impulses x = G y in the free unknowns y (pₙ of each touching
    point, pₜ of each sticking one), and the rows of the conditions that fix y (the vanishing
    velocities); (G (2k, m), rows (m,), m)."""
    n = 2 * k
    G = np.zeros((n, n))
    rows = np.zeros(n, dtype=np.int64)
    m = 0
    for i in range(k):
        if modes[i] == _SEPARATE:
            continue
        G[i, m] = 1.0
        if modes[i] != _STICK:
            G[k + i, m] = -friction[foot[i]] if modes[i] == _SLIDE_FORWARD else friction[foot[i]]
        rows[m] = i
        m += 1
        if modes[i] == _STICK:
            G[k + i, m] = 1.0
            rows[m] = k + i
            m += 1
    return np.ascontiguousarray(G[:, :m]), rows, m


@nb.njit(cache=True, inline="always")
def _modes_hold(x, v, modes, k, friction, foot, tol):
    """Whether impulses x and velocities v (2k,) satisfy every point's conditions in its mode."""
    for i in range(k):
        mu = friction[foot[i]]
        pn, pt, vn, vt = x[i], x[k + i], v[i], v[k + i]
        if pn < -tol or vn < -tol or abs(pn * vn) > tol:
            return False
        if modes[i] == _STICK and (abs(pt) > mu * pn + tol or abs(vt) > tol):
            return False
        if modes[i] == _SLIDE_FORWARD and vt < -tol:
            return False
        if modes[i] == _SLIDE_BACK and vt > tol:
            return False
    return True


@nb.njit(cache=True)
def _contact_modes(W, k, b, friction, foot, z):
    """The LCP of :func:`_contact_lcp_into` solved by trying each point's mode (stick, separate, slide
    forward, slide back: 4^k ≤ 256 combinations), into z; True if one satisfies every condition.

    The exact fallback for the rare degenerate problem on which Lemke's pivoting fails: each
    combination fixes which impulses are free and which velocities vanish, so it is one linear
    solve and a check of the signs. The first combination that passes is taken (stick before
    separate before slide, point by point).
    """
    n = 2 * k
    tol = 1e-12 * max(1.0, np.max(np.abs(b)))
    for code in range(4**k):
        modes = np.empty(k, dtype=np.int64)
        c = code
        for i in range(k):
            modes[i] = c % 4
            c //= 4
        Gm, rows, m = _mode_basis(modes, k, friction, foot)
        WG = W @ Gm
        K = np.empty((m, m))
        rhs = np.empty(m)
        for r in range(m):
            K[r] = WG[rows[r]]
            rhs[r] = -b[rows[r]]
        y = np.linalg.lstsq(K, rhs)[0] if m > 0 else np.zeros(0)
        x = Gm @ y
        v = W @ x
        for i in range(n):
            v[i] += b[i]
        if not _modes_hold(x, v, modes, k, friction, foot, tol):
            continue
        for i in range(k):
            pt, vt = x[k + i], v[k + i]
            z[i] = x[i]
            z[k + i] = max(pt, 0.0)
            z[2 * k + i] = max(-pt, 0.0)
            # The sliding speed: |vₜ| while sliding or apart, 0 while sticking.
            z[3 * k + i] = 0.0 if modes[i] == _STICK else abs(vt)
        return True
    return False


@nb.njit(cache=True, inline="always")
def _all_finite(x):
    """np.all(np.isfinite(x)) of a vector, without the temporary."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


@nb.njit(cache=True, inline="always")
def _finite(q, v, tau, q_ext):
    """Whether every input of a step is finite (a diverged run's are not)."""
    return _all_finite(q) and _all_finite(v) and _all_finite(tau) and _all_finite(q_ext)


@nb.njit(cache=True, inline="always")
def _free_step(q, v, tau, q_ext, p, dt, floats):
    """The step without contact, in ``floats``' blocks: M's factor M = Lᵀ D L (L in its lower
    triangle) and D⁻¹ (13,), the point positions P (n_points, 2), the ankles' Jacobians (4, 13)
    and the free velocity at the step's end (13,).

    The right-hand side D τ − (C q̇ + G) − B q̇ + Q_ext by one loop: D = [0; I] and B is diagonal
    (both checked at import), so that the products the generated ``generalized_forces`` and
    ``friction_forces`` form are their one nonzero term each (the same numbers, no temporaries).
    M⁻¹ by the tree factorisation (Featherstone's LTDL,
    :func:`~sagittal.sim.compiled_contact.tree_ltdl`): M's branch sparsity makes it ~100
    multiply-adds, with no square root and no allocation."""
    M, bias = work_block(floats, _F_M, _NQ, _NQ), floats[_F_BIAS:_F_BIAS + _NQ]
    P, Jank = work_block(floats, _F_P, _NPTS, 2), work_block(floats, _F_JANK, 4, _NQ)
    _k.step_terms(q, v, p, M, bias, P, Jank, work_block(floats, _F_JDV, 2, 2))
    rhs, inv_d = work_block(floats, _F_VFREE, 1, _NQ), floats[_F_INV_D:_F_INV_D + _NQ]
    for i in range(_NQ):
        fi = _FRICTION_INDEX[i]
        rhs[0, i] = (((tau[i - _NFREE] if i >= _NFREE else 0.0) - bias[i])
                     - (p[fi] * v[i] if fi >= 0 else 0.0)) + q_ext[i]
    if not tree_ltdl(M, _NQ, TREE_PARENT, inv_d):
        raise np.linalg.LinAlgError("the mass matrix is not positive definite")
    tree_solve_transposed(M, _NQ, TREE_PARENT, rhs, 0, 1)  # M⁻¹ rhs = L⁻¹ D⁻¹ L⁻ᵀ rhs
    v_free = rhs[0]
    for i in range(_NQ):
        v_free[i] *= inv_d[i]
    tree_solve(M, _NQ, TREE_PARENT, v_free)
    for i in range(_NQ):
        v_free[i] = v[i] + dt * v_free[i]
    return M, inv_d, P, Jank, v_free


@nb.njit(cache=True, inline="always")
def _delassus(rows, k, M, inv_d, v_free, floats):
    """(Y (2k, 13), W = J M⁻¹ Jᵀ (2k, 2k), J v_free (2k,)) of the candidates' rows (normal rows,
    then tangential ones), in ``floats``' blocks, from M's factor: Y = L⁻ᵀ Jᵀ as rows and
    W = Yᵀ D⁻¹ Y."""
    m = 2 * k
    Y, W, Jv = work_block(floats, _F_Y, m, _NQ), work_block(floats, _F_W, m, m), floats[_F_JV:_F_JV + m]
    for r in range(m):
        src = r if r < k else MAX_POINTS + r - k
        s = 0.0
        for j in range(_NQ):
            Y[r, j] = rows[src, j]
            s += rows[src, j] * v_free[j]
        Jv[r] = s
    tree_solve_transposed(M, _NQ, TREE_PARENT, Y, 0, m)
    for r in range(m):
        for c in range(r, m):
            s = 0.0
            for j in range(_NQ):
                s += Y[r, j] * inv_d[j] * Y[c, j]
            W[r, c] = s
            W[c, r] = s
    return Y, W, Jv


@nb.njit(cache=True, inline="always")
def _solve_contacts(W, k, Jv, gap, foot, friction, dt, kappa, work):
    """The contact LCP of k points (W = J M⁻¹ Jᵀ (2k, 2k), regularised here; Jv = J v_free):
    its solution z (4k,; a block of ``work``) and residual [m/s], by Lemke or else the mode
    search; residual inf when neither solves it."""
    for i in range(2 * k):
        largest = W[0, 0]  # np.max(np.diag(W)), the entries already regularised among them
        for j in range(1, 2 * k):
            largest = max(largest, W[j, j])
        W[i, i] += REGULARISATION * largest
    floats, n = work.floats, 4 * k
    A, b, z = work_block(floats, _F_A, n, n), floats[_F_B:_F_B + n], floats[_F_Z:_F_Z + n]
    _contact_lcp_into(W, k, Jv, gap, foot, friction, dt, kappa, A, b)
    z[:] = 0.0
    solved = (lemke_into(A, b, z, floats[_F_LCP:], work.ints[MAX_POINTS:]) == LCP_SOLVED
              and residual(A, b, z) <= LCP_TOLERANCE)
    if not solved and not _contact_modes(W, k, b[:2 * k], friction, foot, z):
        return z, np.inf
    return z, residual(A, b, z)


@nb.njit(cache=True, inline="always")
def _feet_forces_into(impulse, z, x, foot, k, dt, forces, floats):
    """Into ``forces`` (2, 4), per foot: mean floor force (Fx, Fy) [N], centre of pressure x [m]
    (NaN unloaded) and sliding speed [m/s] (:func:`contact_step_into`'s ``forces``) from the
    points' impulses (2k,)."""
    moment, slip = floats[_F_FEET:_F_FEET + 2], floats[_F_FEET + 2:_F_FEET + 4]
    _no_forces(forces)
    moment[:] = 0.0
    slip[:] = np.inf
    for i in range(k):
        f = foot[i]
        forces[f, 0] += impulse[k + i] / dt
        forces[f, 1] += impulse[i] / dt
        moment[f] += x[i] * impulse[i] / dt
        if impulse[i] > 0.0:
            # σ is the sliding speed of a loaded point (free for an unloaded one). A rigid foot
            # slides when all its loaded points do: the least σ (a corner whose own cone binds
            # while the other sticks creeps at ε's ~1e-6 m/s only).
            slip[f] = min(slip[f], z[3 * k + i])
    for f in range(2):
        if forces[f, 1] > 0.0:
            forces[f, 2] = moment[f] / forces[f, 1]
        forces[f, 3] = slip[f] if np.isfinite(slip[f]) else 0.0


@nb.njit(cache=True, inline="always")
def _no_forces(forces):
    """``forces`` (2, 4) of feet that carry nothing (NaN centres of pressure)."""
    forces[:, :] = 0.0
    forces[:, 2] = np.nan


@nb.njit(cache=True, inline="always")
def _unchanged(q, v, q_next, v_next, forces):
    """A step not taken: the state copied over, no floor force."""
    q_next[:] = q
    v_next[:] = v
    _no_forces(forces)


@nb.njit(cache=True)
def contact_step(q, v, tau, q_ext, shapes, soles, friction, floor, p, dt, kappa):
    """One step of the plant with unilateral Coulomb contact (module notes): :func:`contact_step_into`
    with a fresh workspace and fresh results (arguments as there).

    Returns
    -------
    q_next, v_next : ndarray, shape (13,)
    forces : ndarray, shape (2, 4)
        As :func:`contact_step_into`'s.
    status : int
    lcp_residual : float
        As :func:`contact_step_into` returns them.
    """
    q_next, v_next, forces = np.empty(_NQ), np.empty(_NQ), np.empty((2, 4))
    work = new_contact_work()
    status, error = contact_step_into(q, v, tau, q_ext, shapes, soles, friction, floor, p, dt, kappa, work,
                                      q_next, v_next, forces)
    return q_next, v_next, forces, status, error


@nb.njit(cache=True)
def contact_step_into(q, v, tau, q_ext, shapes, soles, friction, floor, p, dt, kappa, work, q_next, v_next,
                      forces):
    """One step of the plant with unilateral Coulomb contact (module notes), into caller-owned
    arrays: it allocates nothing (but, on a rare step, Lemke's refinement or the mode search's
    solves).

    Parameters
    ----------
    q, v : ndarray, shape (13,)
        Coordinates [m, rad] and rates [m/s, rad/s] at the step's start.
    tau : ndarray, shape (10,)
        Joint torques over the step [N·m].
    q_ext : ndarray, shape (13,)
        Other generalized forces over the step (e.g. a push: Jᵀ F) [N, N·m].
    shapes : ndarray of int64, shape (2,)
        FLAT or ROLLING per foot (right, left).
    soles : ndarray, shape (2, SOLE_COLUMNS)
    friction : ndarray, shape (2,)
        Coulomb coefficient μ per foot.
    floor : float
        Floor height [m].
    p : ndarray
        ``model.parameter_vector``.
    dt : float
        Step [s].
    kappa : float
        Drift correction rate [1/s].
    work : ContactWork
        Scratch space (:func:`new_contact_work`).
    q_next, v_next : ndarray, shape (13,)
        Receive the state at the step's end (q, v unchanged when the step is not taken); neither
        may be q or v.
    forces : ndarray, shape (2, 4)
        Receives per foot (right, left): mean floor force over the step (Fx, Fy) [N], the centre
        of pressure x [m] (NaN when the foot carries nothing) and its sliding speed at the step's
        end [m/s]: the least of its loaded points' (0 while it sticks or carries nothing).

    Returns
    -------
    status : int
        :data:`STEP_OK`; :data:`STEP_CONTACT_UNSOLVED` when the LCP has no solution found, or
        :data:`STEP_NOT_FINITE` when an input is not finite (a diverged run).
    lcp_residual : float
        The LCP's complementarity residual, scaled to velocity [m/s] (0 without contact).
    """
    if not _finite(q, v, tau, q_ext):
        _unchanged(q, v, q_next, v_next, forces)
        return STEP_NOT_FINITE, np.inf
    floats = work.floats
    M, inv_d, P, Jank, v_free = _free_step(q, v, tau, q_ext, p, dt, floats)
    rows = work_block(floats, _F_ROWS, 2 * MAX_POINTS, _NQ)
    foot, gap, x = work.ints[:MAX_POINTS], floats[_F_GAP:_F_GAP + MAX_POINTS], floats[_F_X:_F_X + MAX_POINTS]
    k = candidates(q, P, Jank, shapes, soles, floor, rows, foot, gap, x)
    if k == 0:
        _no_forces(forces)
        for i in range(_NQ):
            q_next[i], v_next[i] = q[i] + dt * v_free[i], v_free[i]
        return STEP_OK, 0.0
    return _contact_update(q, v, k, M, inv_d, rows, v_free, gap, x, foot, friction, dt, kappa, work, q_next,
                           v_next, forces)


@nb.njit(cache=True, inline="always")
def _contact_update(q, v, k, M, inv_d, rows, v_free, gap, x, foot, friction, dt, kappa, work, q_next, v_next,
                    forces):
    """:func:`contact_step_into` past its k candidates: the LCP, the velocity update by their
    impulses and the floor forces; (status, residual). M and inv_d: :func:`_free_step`'s factor."""
    floats = work.floats
    Y, W, Jv = _delassus(rows, k, M, inv_d, v_free, floats)
    z, error = _solve_contacts(W, k, Jv, gap, foot, friction, dt, kappa, work)
    if not np.isfinite(error):
        _unchanged(q, v, q_next, v_next, forces)
        return STEP_CONTACT_UNSOLVED, np.inf
    impulse, dv = floats[_F_IMPULSE:_F_IMPULSE + 2 * k], floats[_F_DV:_F_DV + _NQ]
    for i in range(k):  # (pₙ, pₜ = β⁺ − β⁻)
        impulse[i], impulse[k + i] = z[i], z[k + i] - z[2 * k + i]
    for j in range(_NQ):  # M⁻¹ Jᵀ p = L⁻¹ D⁻¹ (Yᵀ p)
        s = 0.0
        for r in range(2 * k):
            s += Y[r, j] * impulse[r]
        dv[j] = s * inv_d[j]
    tree_solve(M, _NQ, TREE_PARENT, dv)
    for i in range(_NQ):
        v_next[i] = v_free[i] + dv[i]
        q_next[i] = q[i] + dt * v_next[i]
    _feet_forces_into(impulse, z, x, foot, k, dt, forces, floats)
    return STEP_OK, error


# --- Python side ---------------------------------------------------------------------------------
SoleContact = Literal["flat", "rolling"]


@dataclass(frozen=True)
class FloorContact:
    """How the feet meet the floor.

    Parameters
    ----------
    sole : "flat" or "rolling", or a pair (right, left)
        The contact of each foot: its flat heel–toe segment, or its rolling sole (the body's
        :class:`~sagittal.params.body.Foot` profile).
    friction_coefficient : float
        Coulomb μ, ≥ 0 (both feet).
    floor_height_m : float
        Height of the floor [m].
    drift_rate_1_s : float
        κ of the module notes [1/s], ≥ 0.
    """

    sole: SoleContact | tuple[SoleContact, SoleContact] = "rolling"
    friction_coefficient: float = 0.8
    floor_height_m: float = 0.0
    drift_rate_1_s: float = DEFAULT_DRIFT_RATE

    def __post_init__(self) -> None:
        for s in self.soles:
            if s not in _SHAPE_CODES:
                raise ParameterError("sole", s, "'flat' or 'rolling'")
        if not (np.isfinite(self.friction_coefficient) and self.friction_coefficient >= 0.0):
            raise ParameterError("friction_coefficient", self.friction_coefficient, "a number ≥ 0")
        if not np.isfinite(self.floor_height_m):
            raise ParameterError("floor_height_m", self.floor_height_m, "a finite height [m]")
        if not (np.isfinite(self.drift_rate_1_s) and self.drift_rate_1_s >= 0.0):
            raise ParameterError("drift_rate_1_s", self.drift_rate_1_s, "a rate ≥ 0 [1/s]")

    @property
    def soles(self) -> tuple[SoleContact, SoleContact]:
        """The contact of each foot (right, left)."""
        return (self.sole, self.sole) if isinstance(self.sole, str) else self.sole


@dataclass(frozen=True)
class ContactStep:
    """One step's result.

    Attributes
    ----------
    q, v : ndarray, shape (13,)
        The state at the step's end.
    forces : ndarray, shape (2, 2)
        Per foot (right, left): the floor's mean force (Fx, Fy) over the step [N].
    cop : ndarray, shape (2,)
        Centre of pressure x per foot [m], NaN when it carries nothing.
    slip : ndarray, shape (2,)
        Sliding speed of each foot's loaded contact [m/s]: 0 while it sticks (or is in the air).
    status : int
        :data:`STEP_OK`, :data:`STEP_CONTACT_UNSOLVED` or :data:`STEP_NOT_FINITE` (q, v then
        unchanged).
    lcp_residual : float
        Complementarity residual [m/s].
    """

    q: FloatArray
    v: FloatArray
    forces: FloatArray
    cop: FloatArray
    slip: FloatArray
    status: int
    lcp_residual: float

    @property
    def solved(self) -> bool:
        """Whether the step was taken."""
        return self.status == STEP_OK


class ContactPlant:
    """The full model on a floor: :func:`contact_step_into` with a model's parameters and a
    workspace bound.

    Parameters
    ----------
    model : FullModel
    floor : FloorContact
    dt : float
        Step [s], > 0.
    """

    def __init__(self, model: FullModel, floor: FloorContact | None = None, dt: float = 1e-3):
        if not (np.isfinite(dt) and dt > 0.0):
            raise ParameterError("dt", dt, "a step > 0 [s]")
        self.model = model
        self.floor = floor or FloorContact()
        self.dt = float(dt)
        self._shapes = np.array([_SHAPE_CODES[s] for s in self.floor.soles], dtype=np.int64)
        self._soles = sole_arrays(model)
        self._friction = np.full(2, float(self.floor.friction_coefficient))
        self._work = new_contact_work()  # the steps' scratch space, made once

    def step(self, q: FloatArray, v: FloatArray, tau: FloatArray,
             generalized_force: FloatArray | None = None) -> ContactStep:
        """Advance (q, v) by one step under joint torques τ (10,) [N·m] and other generalized
        forces (13,) [N, N·m]."""
        q_ext = np.zeros(_NQ) if generalized_force is None else np.asarray(generalized_force, dtype=float)
        q1, v1, out = np.empty(_NQ), np.empty(_NQ), np.empty((2, 4))
        status, res = contact_step_into(
            np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(v, dtype=float),
            np.ascontiguousarray(tau, dtype=float), np.ascontiguousarray(q_ext), self._shapes,
            self._soles, self._friction, float(self.floor.floor_height_m),
            self.model.parameter_vector, self.dt, float(self.floor.drift_rate_1_s), self._work, q1, v1, out)
        return ContactStep(q1, v1, out[:, :2].copy(), out[:, 2].copy(), out[:, 3].copy(), int(status),
                           float(res))


@dataclass(frozen=True)
class ContactTrajectory:
    """A simulated run: samples at the steps' ends (and the start).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time [s].
    q, v : ndarray, shape (N, 13)
    forces : ndarray, shape (N, 2, 2)
        Per foot (right, left): (Fx, Fy) [N] over the step ending at the sample (zero at t = 0).
    cop : ndarray, shape (N, 2)
        Centre of pressure x per foot [m] (NaN off the floor).
    slip : ndarray, shape (N, 2)
        Sliding speed of each foot's loaded contact [m/s] (0 while it sticks or is in the air).
    status : str
        ``"completed"``, or why the run stopped early (:data:`STEP_STATUS`): ``"contact_unsolved"``
        (a step's contact problem had no solution found) or ``"not_finite"`` (the state diverged).
    """

    t: FloatArray
    q: FloatArray
    v: FloatArray
    forces: FloatArray
    cop: FloatArray
    slip: FloatArray
    status: str

    @property
    def solved(self) -> bool:
        """Whether every step was taken."""
        return self.status == STEP_STATUS[STEP_OK]


def simulate_contact(plant: ContactPlant, q0: FloatArray, v0: FloatArray, duration: float,
                     torques: Callable[[float, FloatArray, FloatArray], FloatArray],
                     generalized_force: Callable[[float, FloatArray, FloatArray], FloatArray] | None = None,
                     ) -> ContactTrajectory:
    """Run the plant from (q0, v0) for ``duration`` [s] with τ = torques(t, q, v) (10,) [N·m] and
    optional other generalized forces (13,) held over each step."""
    n = round(duration / plant.dt)
    t = np.arange(n + 1) * plant.dt
    q = np.zeros((n + 1, _NQ))
    v = np.zeros((n + 1, _NQ))
    forces = np.zeros((n + 1, 2, 2))
    cop = np.full((n + 1, 2), np.nan)
    slip = np.zeros((n + 1, 2))
    q[0], v[0] = q0, v0
    for i in range(n):
        extra = None if generalized_force is None else generalized_force(t[i], q[i], v[i])
        s = plant.step(q[i], v[i], torques(t[i], q[i], v[i]), extra)
        if not s.solved:
            end = i + 1
            return ContactTrajectory(t[:end], q[:end], v[:end], forces[:end], cop[:end], slip[:end],
                                     STEP_STATUS[s.status])
        q[i + 1], v[i + 1], forces[i + 1], cop[i + 1], slip[i + 1] = s.q, s.v, s.forces, s.cop, s.slip
    return ContactTrajectory(t, q, v, forces, cop, slip, STEP_STATUS[STEP_OK])

