"""Compiled (numba) contact-constrained forward dynamics of the full model: the plant's KKT solve.

The same equations as the numpy reference :func:`sagittal.model.contact.constrained_forward_dynamics`
(two solves held equal by ``tests/sim/test_compiled_contact.py``; why two: that function's notes)::

    M q̈ − Jᵀ λ = D τ − C q̇ − G − B q̇,      J q̈ = −J̇ q̇ − 2α J q̇ − β² c(q),

for no stance foot (flight), one or both feet, each ``flat`` (pinned: ankle x, y and foot angle;
3 rows, λ = (Fx, Fy, M_ankle)) or ``rolling`` (the sole rolls without slip; 2 rows,
λ = (Fx, Fy) at the contact point), on a two-arc or an elliptic sole (:mod:`sagittal.model.soles`).

Data layout
-----------
numba cannot take :class:`~sagittal.model.contact.FootContact` objects, so a set of stance feet is
four plain arrays, indexed by foot (0 = right, 1 = left), whatever the order of the contacts
(:class:`ContactArrays`, built by :func:`contact_arrays`):

``kinds`` : int64 (2,)
    :data:`NONE`, :data:`FLAT` or :data:`ROLLING` per foot.
``references`` : float64 (2, 3)
    ``flat``: (ankle x [m], ankle y [m], foot angle [rad]); ``rolling``: (x₀ [m], ground height
    [m], unused), with a_x + H(θ) = x₀ and a_y − h(θ) = ground, as ``FootContact.reference``.
``friction`` : float64 (2,)
    Coulomb coefficient μ per foot (only the unilateral-contact checks use it).
``soles`` : float64 (2, :data:`SOLE_COLUMNS`)
    Per foot: [sole kind (:data:`TWO_ARCS` or :data:`ELLIPSE`), heel radius | forward semi-axis,
    toe radius | vertical semi-axis, contact_forward | center_forward, ankle height, heel, toe,
    then the toe edge's (θ, p_x, p_y, H) and the heel edge's (θ, p_x, p_y, H)] [-, m, m, m, m, m, m,
    rad, m, m, m, rad, m, m, m] (:attr:`~sagittal.model.soles.SoleGeometry.edges`: past an edge
    the foot pivots on it). Built from the body's feet; it does not depend on the stance.

Rows of J and of λ are stacked right foot first, then left. Results are per foot: ``forces``
(2, 3) holds (Fx [N], Fy [N], M [N·m]) for a flat foot, (Fx, Fy, 0) for a rolling one and zeros
for a foot in the air, the ground's force **on** the foot in world axes; ``cop`` (2,) the
centre of pressure x [m] (NaN in the air or when a flat foot carries Fy = 0).

KKT solution
------------
M is factorised as M = Lᵀ D L (L unit lower triangular, D diagonal) from the last coordinate up,
along the branch structure of the mass matrix: M_kj ≠ 0 only when j is an ancestor or a
descendant of k in the kinematic tree (base, then each limb's chain), so L has no entry outside
each row's ancestors (Featherstone's LTDL: ~100 multiply-adds and no square root for the
13-coordinate model, against ~360 and 13 for a dense Cholesky). With the free acceleration
a₀ = M⁻¹ (D τ − C q̇ − G − B q̇) and Y = L⁻ᵀ Jᵀ, the multipliers solve the Schur complement system
S λ = target − J a₀ with S = J M⁻¹ Jᵀ = Yᵀ D⁻¹ Y (symmetric by construction, positive definite
when J has full row rank), by a Cholesky of S; q̈ = a₀ + M⁻¹ Jᵀ λ. One substitution serves all
1 + m right-hand sides [rhs | Jᵀ] and one more gives q̈ (:func:`kkt_into`). When S is
numerically singular (a pivot below 1e-12 of its largest diagonal: a kinematically singular
closed chain, e.g. both knees straight in double support) the accelerations are still unique
but λ is not: as the reference, the least-norm λ is taken (``np.linalg.lstsq``).

A step allocates nothing: the generated ``step_terms`` writes M, C q̇ + G, the point positions
and the ankles' Jacobians and drifts, in one pass, into a caller-owned workspace
(:data:`KKT_WORK_SHAPE`, :data:`WORK_SHAPE`), and the solve works in place there. The helpers of
a step are inlined into their callers (``inline="always"``), as are :func:`kkt_into` and
:func:`sagittal.sim.integrator.step` into the compiled loops: a numba call boundary takes and
drops a reference count per array argument (~10 ns each), which over the ~10 arrays of each
of the half-dozen calls of a step cost as much as the arithmetic.

The ellipse's rolled integral
-----------------------------
H(θ) = ∫₀^θ √(a² sin²θ′ + b² cos²θ′) dθ′ + ex cos θ − ey sin θ needs an incomplete elliptic
integral (scipy's ``ellipeinc``, which numba cannot call). Only the Baumgarte position term
β² c(q) uses it (J and J̇ q̇ need h, h′ and h″, which are closed-form). Here it is a composite
16-point Gauss–Legendre quadrature on equal panels no wider than the distance d of the
integrand's nearest complex singularity from the real axis, d = asinh(min(a, b)/√|a² − b²|),
and no wider than π/8. A panel's error then decays like (2 + √5)^(−32) < 1e-20 (Bernstein
ellipse of the panel), so H(θ) agrees with scipy to rounding for any ellipse; the tests compare.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np

from sagittal.conventions import FloatArray, FullSegment
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact
from sagittal.model.kernels import full as _k
from sagittal.model.planar import FullModel
from sagittal.model.soles import sole_geometry
from sagittal.params.body import EllipseSole, Foot, TwoArcSole

__all__ = [
    "ANKLE_POINT",
    "ELLIPSE",
    "FLAT",
    "FOOT_ANGLE",
    "KKT_WORK_SHAPE",
    "MAX_ROWS",
    "NONE",
    "ROLLING",
    "SOLE_COLUMNS",
    "TREE_PARENT",
    "TWO_ARCS",
    "WORK_COLUMNS",
    "WORK_SHAPE",
    "CompiledDynamics",
    "ContactArrays",
    "cholesky_columns",
    "constrained_dynamics",
    "constrained_forward_dynamics",
    "constraint_terms",
    "contact_arrays",
    "contact_terms",
    "contact_terms_into",
    "foot_forces",
    "foot_forces_from",
    "kkt_into",
    "sole_arrays",
    "sole_contact_forward",
    "sole_height",
    "sole_rolled",
    "solve",
    "tree_ltdl",
    "work_block",
]

#: Contact kinds per foot.
NONE, FLAT, ROLLING = 0, 1, 2
#: Sole kinds (column 0 of a sole row).
TWO_ARCS, ELLIPSE = 0, 1
#: Columns of a sole row.
SOLE_COLUMNS = 15
_KIND_CODES = {"flat": FLAT, "rolling": ROLLING}
_SIDES = ("right", "left")

_NQ = int(_k.NQ)
_POINTS = tuple(_k.POINT_NAMES)
#: Point indices of ankle, heel and toe per foot (0 right, 1 left).
_ANKLE = np.array([_POINTS.index("r_ankle"), _POINTS.index("l_ankle")], dtype=np.int64)
HEEL_POINT = np.array([_POINTS.index("r_heel"), _POINTS.index("l_heel")], dtype=np.int64)
TOE_POINT = np.array([_POINTS.index("r_toe"), _POINTS.index("l_toe")], dtype=np.int64)
#: Rows of SEGMENT_ANGLE_MAP giving each foot's absolute angle, (2, 13).
_FOOT_ANGLE = np.ascontiguousarray(
    np.asarray(_k.SEGMENT_ANGLE_MAP)[[FullSegment.RIGHT_FOOT, FullSegment.LEFT_FOOT]], dtype=np.float64)
#: The same, public: the ankles' point indices and the feet's angle rows (compiled controllers read them).
ANKLE_POINT, FOOT_ANGLE = _ANKLE, _FOOT_ANGLE

# 16-point Gauss–Legendre nodes and weights on [-1, 1].
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X = np.ascontiguousarray(_GL_X)
_GL_W = np.ascontiguousarray(_GL_W)
_MAX_PANEL_HALF_WIDTH = math.pi / 16.0


def _friction_index() -> np.ndarray:
    """Per coordinate, the parameter index of its viscous friction coefficient (−1: none).

    The generated B is constant and diagonal with one parameter per entry; checked here, so
    that the compiled dynamics can form B q̇ without building B.
    """
    probe = np.arange(1.0, len(_k.PARAMETER_NAMES) + 1.0)
    B = np.asarray(_k.friction_matrix(probe))
    if np.count_nonzero(B - np.diag(np.diag(B))):  # pragma: no cover - generated code changed
        raise RuntimeError("the generated friction matrix is no longer diagonal")
    return np.array([int(d) - 1 for d in np.diag(B)], dtype=np.int64)


_FRICTION_INDEX = _friction_index()


# --- sole geometry -------------------------------------------------------------------------------
@nb.njit(cache=True)
def _arc(sole, theta):
    """(radius, centre x, centre y) of the two-arc sole's arc in contact at foot angle θ."""
    r = sole[1] if theta >= 0.0 else sole[2]
    return r, sole[3], r - sole[4]


@nb.njit(cache=True)
def _edge(sole, theta):
    """Column of the edge the foot pivots on at θ (7 toe, 11 heel), or −1 while it rolls."""
    if theta < sole[7]:
        return 7
    if theta > sole[11]:
        return 11
    return -1


@nb.njit(cache=True)
def sole_height(sole, theta):
    """Support height h(θ) and its derivatives of one sole, rolling or pivoting on an edge.

    Parameters
    ----------
    sole : ndarray, shape (SOLE_COLUMNS,)
        One row of the ``soles`` array.
    theta : float
        Foot angle [rad].

    Returns
    -------
    h, dh, ddh : float
        h(θ), h′(θ), h″(θ) [m, m/rad, m/rad²], as :meth:`SoleGeometry.support`: on the sole its
        profile, past the toe (heel) the pivot on that edge.
    """
    s, c = math.sin(theta), math.cos(theta)
    e = _edge(sole, theta)
    if e >= 0:
        px, py = sole[e + 1], sole[e + 2]
        h = -(s * px + c * py)
        return h, -(c * px - s * py), -h
    if sole[0] == TWO_ARCS:
        r, cx, cy = _arc(sole, theta)
        rot_y = s * cx + c * cy
        return r - rot_y, -(c * cx - s * cy), rot_y
    a, b = sole[1], sole[2]
    ex, ey = sole[3], b - sole[4]
    k = a * a - b * b
    S = math.sqrt(a * a * s * s + b * b * c * c)
    h = -(s * ex + c * ey) + S
    dh = -(c * ex - s * ey) + k * s * c / S
    ddh = (s * ex + c * ey) + k * (c * c - s * s) / S - k * k * s * s * c * c / S**3
    return h, dh, ddh


@nb.njit(cache=True)
def _ellipse_arc_integral(a, b, theta):
    """∫₀^θ √(a² sin²t + b² cos²t) dt by composite 16-point Gauss–Legendre quadrature."""
    k = abs(a * a - b * b)
    half = _MAX_PANEL_HALF_WIDTH
    if k > 0.0:
        # Nearest complex singularity of the integrand: |Im t| = asinh(min(a, b) / sqrt|a² − b²|).
        half = min(half, 0.5 * math.asinh(min(a, b) / math.sqrt(k)))
    panels = max(1, math.ceil(abs(theta) / (2.0 * half)))
    width = theta / panels
    total = 0.0
    for j in range(panels):
        mid = (j + 0.5) * width
        part = 0.0
        for i in range(_GL_X.shape[0]):
            t = mid + 0.5 * width * _GL_X[i]
            st, ct = math.sin(t), math.cos(t)
            part += _GL_W[i] * math.sqrt(a * a * st * st + b * b * ct * ct)
        total += 0.5 * width * part
    return total


@nb.njit(cache=True)
def sole_rolled(sole, theta):
    """H(θ) = ∫₀^θ h dθ′ + H(0), the horizontal no-slip integral of one sole [m].

    Closed-form for two arcs; for the ellipse by the quadrature of the module notes (matches
    :meth:`SoleGeometry.rolled`, which uses scipy's ``ellipeinc``).
    """
    s, c = math.sin(theta), math.cos(theta)
    e = _edge(sole, theta)
    if e >= 0:
        px, py, th = sole[e + 1], sole[e + 2], sole[e]
        return sole[e + 3] + (c * px - s * py) - (math.cos(th) * px - math.sin(th) * py)
    if sole[0] == TWO_ARCS:
        r, cx, cy = _arc(sole, theta)
        return r * theta + c * cx - s * cy
    a, b = sole[1], sole[2]
    ex, ey = sole[3], b - sole[4]
    return _ellipse_arc_integral(a, b, theta) + c * ex - s * ey


@nb.njit(cache=True)
def sole_contact_forward(sole, theta):
    """Foot-frame x of the rolling contact point [m] at foot angle θ (on the sole if within
    [−heel, toe])."""
    if sole[0] == TWO_ARCS:
        r, cx, _ = _arc(sole, theta)
        return cx - r * math.sin(theta)
    a, b = sole[1], sole[2]
    s, c = math.sin(theta), math.cos(theta)
    return sole[3] - a * a * s / math.sqrt(a * a * s * s + b * b * c * c)


#: Most constraint rows (two flat feet).
MAX_ROWS = 6
_NPTS = len(_POINTS)
#: Columns of the workspace: a row holds a coordinate vector.
WORK_COLUMNS = _NQ
# Rows of kkt_into's workspace (see there): M; b = C q̇ + G; D⁻¹; the ankles' J (rows 2f, 2f + 1
# of foot f); their J̇ q̇ (2 rows, 2 columns); P (npts rows, 2 columns); the columns of
# [rhs | Jᵀ] (1 + MAX_ROWS rows); S and its copy (MAX_ROWS rows each); the constraint's
# right-hand side, error c(q) and drift J̇ q̇ (a row each).
_R_B = _NQ
_R_INV_D = _R_B + 1
_R_J = _R_INV_D + 1
_R_DRIFT = _R_J + 4
_R_P = _R_DRIFT + 2
_R_W = _R_P + _NPTS
_R_S = _R_W + 1 + MAX_ROWS
_R_S0 = _R_S + MAX_ROWS
_R_GAP = _R_S0 + MAX_ROWS
_R_RES = _R_GAP + 1
_R_CDRIFT = _R_RES + 1
#: Shape of the float workspace :func:`kkt_into` uses. Two-dimensional and NQ wide, so that M,
#: b and J are blocks of whole rows, C-contiguous views (the generated ``step_terms`` writes them
#: ~2× faster than strided ones), with no reshape (a reshaped view of a flat buffer costs ~30 ns).
KKT_WORK_SHAPE = (_R_CDRIFT + 1, WORK_COLUMNS)
#: Shape of the float workspace of a contact step: :func:`kkt_into` takes the first
#: KKT_WORK_SHAPE[0] rows; :func:`sagittal.sim.integrator.step` gives its RK4 stages a second
#: block (so that the positions it returns, those of the step's start, survive them) and a last
#: row for their λ.
WORK_SHAPE = (2 * KKT_WORK_SHAPE[0] + 1, WORK_COLUMNS)


# --- constraint terms ----------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _rows(kinds):
    m = 0
    for f in range(2):
        if kinds[f] == FLAT:
            m += 3
        elif kinds[f] == ROLLING:
            m += 2
    return m


@nb.njit(cache=True, inline="always")
def _fill_terms(work, P, q, v, kinds, references, soles):
    """From the point positions P (npts, 2) and the ankles' J and J̇ q̇ in ``work``, write the
    rows of J (m, 13), c(q) and J̇ q̇ (m,) into ``work`` (layout of :func:`kkt_into`)."""
    r = 0
    for f in range(2):
        kind = kinds[f]
        if kind == NONE:
            continue
        i = _ANKLE[f]
        jx, jy = _R_J + 2 * f, _R_J + 2 * f + 1
        theta = 0.0
        omega = 0.0
        for j in range(_NQ):
            theta += _FOOT_ANGLE[f, j] * q[j]
            omega += _FOOT_ANGLE[f, j] * v[j]
        ref = references[f]
        row = _R_W + 1 + r
        if kind == FLAT:
            work[_R_RES, r] = P[i, 0] - ref[0]
            work[_R_RES, r + 1] = P[i, 1] - ref[1]
            work[_R_RES, r + 2] = theta - ref[2]
            for j in range(_NQ):
                work[row, j] = work[jx, j]
                work[row + 1, j] = work[jy, j]
                work[row + 2, j] = _FOOT_ANGLE[f, j]
            work[_R_CDRIFT, r] = work[_R_DRIFT + f, 0]
            work[_R_CDRIFT, r + 1] = work[_R_DRIFT + f, 1]
            work[_R_CDRIFT, r + 2] = 0.0
            r += 3
        else:
            sole = soles[f]
            h, dh, ddh = sole_height(sole, theta)
            work[_R_RES, r] = P[i, 0] + sole_rolled(sole, theta) - ref[0]
            work[_R_RES, r + 1] = P[i, 1] - h - ref[1]
            # Rows: velocity of the sole's material point at the contact (x, then y).
            for j in range(_NQ):
                work[row, j] = work[jx, j] + h * _FOOT_ANGLE[f, j]
                work[row + 1, j] = work[jy, j] - dh * _FOOT_ANGLE[f, j]
            work[_R_CDRIFT, r] = work[_R_DRIFT + f, 0] + dh * omega * omega
            work[_R_CDRIFT, r + 1] = work[_R_DRIFT + f, 1] - ddh * omega * omega
            r += 2


@nb.njit(cache=True, inline="always")
def _step_terms_into(q, v, p, work):
    """The generated ``step_terms`` into ``work`` (M, b, P, the ankles' J and J̇ q̇); returns P."""
    P = work[_R_P:_R_P + _NPTS, :2]
    _k.step_terms(q, v, p, work[:_NQ], work[_R_B], P, work[_R_J:_R_J + 4], work[_R_DRIFT:_R_DRIFT + 2, :2])
    return P


@nb.njit(cache=True)
def constraint_terms(q, v, kinds, references, soles, p):
    """Position error c(q), Jacobian J(q) and drift J̇ q̇ of the stance feet.

    Parameters
    ----------
    q, v : ndarray, shape (13,)
    kinds : ndarray of int64, shape (2,)
    references : ndarray, shape (2, 3)
    soles : ndarray, shape (2, SOLE_COLUMNS)
    p : ndarray
        ``model.parameter_vector``.

    Returns
    -------
    res : ndarray, shape (m,)
        c(q) [m, rad], rows right foot then left.
    J : ndarray, shape (m, 13)
    drift : ndarray, shape (m,)
        J̇ q̇ [m/s², rad/s²].
    """
    m = _rows(kinds)
    work = np.empty(KKT_WORK_SHAPE)
    _fill_terms(work, _step_terms_into(q, v, p, work), q, v, kinds, references, soles)
    return work[_R_RES, :m].copy(), work[_R_W + 1:_R_W + 1 + m].copy(), work[_R_CDRIFT, :m].copy()


@nb.njit(cache=True)
def contact_terms(q, v, kinds, references, soles, p):
    """M (13, 13), C q̇ + G (13,), J (m, 13) and J̇ q̇ (m,) of the stance feet, in one pass of the
    generated ``step_terms`` (arguments as :func:`constraint_terms`)."""
    M, b, J, drift = contact_terms_into(q, v, kinds, references, soles, p, np.empty(KKT_WORK_SHAPE))
    return M.copy(), b.copy(), J.copy(), drift.copy()


@nb.njit(cache=True, inline="always")
def contact_terms_into(q, v, kinds, references, soles, p, work):
    """:func:`contact_terms` in a caller-owned ``work`` (KKT_WORK_SHAPE): M (13, 13), C q̇ + G (13,),
    J (m, 13) and J̇ q̇ (m,) are returned as C-contiguous views of it (valid until its next use)."""
    m = _rows(kinds)
    _fill_terms(work, _step_terms_into(q, v, p, work), q, v, kinds, references, soles)
    return work[:_NQ], work[_R_B], work[_R_W + 1:_R_W + 1 + m], work[_R_CDRIFT, :m]


@nb.njit(cache=True, inline="always")
def work_block(flat, offset, rows, cols):
    """The C-contiguous (rows, cols) view of the 1-d ``flat`` at ``offset``: a block of a flat
    workspace with the layout of a fresh array (numba's BLAS calls copy any other)."""
    return flat[offset:offset + rows * cols].reshape((rows, cols))


# --- dynamics ----------------------------------------------------------------------------------
if tuple(_k.CONTACT_POINTS) != ("r_ankle", "l_ankle"):  # pragma: no cover - generated code changed
    raise RuntimeError("the generated step_terms no longer gives the ankles' terms, right then left")


def _tree_parents() -> np.ndarray:
    """Per coordinate k, its parent λ(k) < k in the branch structure of M (−1: the root).

    M_kj ≠ 0 only when j is an ancestor or a descendant of k in the kinematic tree (base x, y,
    trunk, then each limb's chain), so M = Lᵀ D L factorises from the last coordinate up with
    no fill-in outside that pattern (Featherstone's LTDL). λ(k) is the nearest j < k with
    M_kj ≠ 0 (or k − 1: the base's x and y are independent, chained anyway); checked on the
    generated M at random states, so a model without that structure fails at import.
    """
    rng = np.random.default_rng(0)
    pattern = np.zeros((_NQ, _NQ), dtype=bool)
    for _ in range(3):
        M = _k.mass_matrix(rng.uniform(-np.pi, np.pi, _NQ), rng.uniform(0.5, 1.5, len(_k.PARAMETER_NAMES)))
        pattern |= np.asarray(M) != 0.0
    parent = np.full(_NQ, -1, dtype=np.int64)
    for k in range(1, _NQ):
        below = np.flatnonzero(pattern[k, :k])
        parent[k] = below[-1] if below.size else k - 1
    for k in range(_NQ):
        ancestors = set()
        i = parent[k]
        while i >= 0:
            ancestors.add(int(i))
            i = parent[i]
        if not {int(j) for j in np.flatnonzero(pattern[k, :k])} <= ancestors:  # pragma: no cover
            raise RuntimeError("the generated mass matrix has lost the branch structure of a tree")
    return parent


#: λ(k) of :func:`_tree_parents`.
TREE_PARENT = _tree_parents()


@nb.njit(cache=True, inline="always")
def tree_ltdl(H, n, parent, inv_d):
    """M = Lᵀ D L in place on the lower triangle of H[:n, :n] (L unit lower triangular, only at
    the ancestors λ(k), λ(λ(k)), … of each row; D on the diagonal; the upper triangle left
    alone), and D⁻¹ into inv_d. Returns False when a pivot is ≤ 0 (not positive definite).

    Featherstone's algorithm: about 100 multiply-adds for the 13-coordinate model instead of the
    ~360 of a dense Cholesky, and no square roots.
    """
    for k in range(n - 1, -1, -1):
        d = H[k, k]
        if not d > 0.0:
            return False
        inv = 1.0 / d
        inv_d[k] = inv
        i = parent[k]
        while i >= 0:
            a = H[k, i] * inv
            j = i
            while j >= 0:
                H[i, j] -= a * H[k, j]
                j = parent[j]
            H[k, i] = a
            i = parent[i]
    return True


@nb.njit(cache=True, inline="always")
def tree_solve_transposed(L, n, parent, W, row, ncols):
    """Columns stored as the rows W[row:row + ncols, :n] ← L⁻ᵀ columns (Lᵀ unit upper
    triangular: from the last coordinate up)."""
    for k in range(n - 1, -1, -1):
        i = parent[k]
        while i >= 0:
            a = L[k, i]
            for c in range(row, row + ncols):
                W[c, i] -= a * W[c, k]
            i = parent[i]


@nb.njit(cache=True, inline="always")
def tree_solve(L, n, parent, x):
    """x ← L⁻¹ x (unit lower triangular: from the first row down)."""
    for k in range(n):
        s = x[k]
        i = parent[k]
        while i >= 0:
            s -= L[k, i] * x[i]
            i = parent[i]
        x[k] = s


@nb.njit(cache=True, inline="always")
def cholesky_columns(L, X, ncols):
    """X[:, :ncols] ← M⁻¹ X from the Cholesky factor L of M = L Lᵀ (n × n, lower), in place: the
    forward then the backward substitution of every column at once.

    Each entry takes the same operations in the same order as a column-by-column substitution
    (``s = X[i, c]; s −= L[i, k] X[k, c] for k < i; X[i, c] = s / L[i, i]``, then back), so the
    result is that substitution's to the bit; interleaving the columns turns one latency-bound
    chain per column into independent row updates (~5× faster for 15 columns, measured).
    """
    n = L.shape[0]
    for i in range(n):
        for k in range(i):
            a = L[i, k]
            for c in range(ncols):
                X[i, c] -= a * X[k, c]
        d = L[i, i]
        for c in range(ncols):
            X[i, c] = X[i, c] / d
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            a = L[k, i]
            for c in range(ncols):
                X[i, c] -= a * X[k, c]
        d = L[i, i]
        for c in range(ncols):
            X[i, c] = X[i, c] / d


@nb.njit(cache=True, inline="always")
def cholesky_upper(A, n, tol):
    """Cholesky A = Uᵀ U of the leading n × n block of symmetric A, U written over its upper
    triangle (row operations, contiguous in C order; the lower triangle is left alone).

    Outer-product order, so that the updates of one step are independent (they pipeline instead
    of waiting on a dot-product chain). Returns False, and stops, when a pivot is ≤ tol × the
    largest diagonal entry (tol = 0: not positive definite).
    """
    scale = 0.0
    for i in range(n):
        scale = max(scale, A[i, i])
    if not scale > 0.0:
        return False
    for j in range(n):
        s = A[j, j]
        if s <= tol * scale:
            return False
        d = math.sqrt(s)
        A[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, n):
            A[j, i] *= inv
        for k in range(j + 1, n):
            ujk = A[j, k]
            for i in range(k, n):
                A[k, i] -= ujk * A[j, i]
    return True


@nb.njit(cache=True, inline="always")
def forward_upper(U, W, n, ncols):
    """W[:n, :ncols] ← U⁻ᵀ W (= L⁻¹ W with L = Uᵀ)."""
    for i in range(n):
        inv = 1.0 / U[i, i]
        for c in range(ncols):
            W[i, c] *= inv
        for k in range(i + 1, n):
            uik = U[i, k]
            for c in range(ncols):
                W[k, c] -= uik * W[i, c]


@nb.njit(cache=True, inline="always")
def forward_upper_vector(U, x, n):
    """x[:n] ← U⁻ᵀ x: :func:`forward_upper` of one column, without reshaping x into one."""
    for i in range(n):
        x[i] *= 1.0 / U[i, i]
        for k in range(i + 1, n):
            x[k] -= U[i, k] * x[i]


@nb.njit(cache=True, inline="always")
def backward_upper(U, x, n):
    """x[:n] ← U⁻¹ x (= L⁻ᵀ x)."""
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= U[i, k] * x[k]
        x[i] = s / U[i, i]


@nb.njit(cache=True, inline="always")
def backward_upper_columns(U, W, n, ncols):
    """W[:n, :ncols] ← U⁻¹ W: :func:`backward_upper` of every column at once, the same operations
    in the same order per entry (the columns interleaved, as :func:`cholesky_columns`)."""
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            uik = U[i, k]
            for c in range(ncols):
                W[i, c] -= uik * W[k, c]
        inv = U[i, i]
        for c in range(ncols):
            W[i, c] = W[i, c] / inv


@nb.njit(cache=True, inline="always")
def kkt_into(q, v, tau, kinds, references, soles, p, alpha, beta, work, acc, lam):
    """The KKT solve, writing into caller-owned buffers (no allocation).

    The generated ``step_terms`` gives M, C q̇ + G, the point positions and the ankles' J and
    J̇ q̇ in one pass; M = Lᵀ D L (:func:`tree_ltdl`); one substitution of all 1 + m columns
    W = L⁻ᵀ [rhs | Jᵀ] = [z | Y], S = Yᵀ D⁻¹ Y and J a₀ = Yᵀ D⁻¹ z, λ from S (Cholesky, or
    least-norm when S is singular), and q̈ = L⁻¹ D⁻¹ (z + Y λ). Inlined into its callers (the
    compiled loops), so that its arguments cost no reference counting per step.

    Parameters
    ----------
    q, v, tau, kinds, references, soles, p, alpha, beta
        As :func:`constrained_forward_dynamics`.
    work : ndarray, shape KKT_WORK_SHAPE (or more rows)
        Scratch space, indexed in place (the ``_R_*`` rows); the returned P is a view of it
        (valid until the next call with it).
    acc : ndarray, shape (13,)
        Receives q̈.
    lam : ndarray, shape (MAX_ROWS,)
        Receives λ in its first m entries (right foot rows first).

    Returns
    -------
    m : int
        Number of constraint rows.
    P : ndarray, shape (npts, 2)
        Point positions at q [m] (for centres of pressure and checks).
    """
    m = _rows(kinds)
    P = _step_terms_into(q, v, p, work)
    _force_rhs_into(v, tau, p, work)
    if m > 0:
        _fill_terms(work, P, q, v, kinds, references, soles)
        _gap_into(v, alpha, beta, work, m)
    inv_d = work[_R_INV_D]
    if not tree_ltdl(work, _NQ, TREE_PARENT, inv_d):
        raise np.linalg.LinAlgError("mass matrix is not positive definite")
    tree_solve_transposed(work, _NQ, TREE_PARENT, work, _R_W, 1 + m)
    if m > 0:
        _schur_into(work, inv_d, m)
        _multipliers_into(work, lam, m)
    for i in range(_NQ):
        s = work[_R_W, i]
        for r in range(m):
            s += work[_R_W + 1 + r, i] * lam[r]
        acc[i] = s * inv_d[i]
    tree_solve(work, _NQ, TREE_PARENT, acc)
    return m, P


@nb.njit(cache=True, inline="always")
def _force_rhs_into(v, tau, p, work):
    """Row ``_R_W``: D τ − (C q̇ + G) − B q̇ (the friction diagonal, its parameters p[fi])."""
    nfree = _NQ - tau.shape[0]
    for i in range(_NQ):
        fi = _FRICTION_INDEX[i]
        work[_R_W, i] = -work[_R_B, i] - (p[fi] * v[i] if fi >= 0 else 0.0)
    for j in range(tau.shape[0]):
        work[_R_W, nfree + j] += tau[j]


@nb.njit(cache=True, inline="always")
def _gap_into(v, alpha, beta, work, m):
    """Row ``_R_GAP``: the constraint rows' target J q̈ = −J̇ q̇ − 2α J q̇ − β² c."""
    for r in range(m):
        jv = 0.0
        for j in range(_NQ):
            jv += work[_R_W + 1 + r, j] * v[j]
        work[_R_GAP, r] = -work[_R_CDRIFT, r] - 2.0 * alpha * jv - beta * beta * work[_R_RES, r]


@nb.njit(cache=True, inline="always")
def _schur_into(work, inv_d, m):
    """After the substitution W = [z | Y]: the gap less J a₀ = Yᵀ D⁻¹ z, and S = Yᵀ D⁻¹ Y into
    rows ``_R_S`` (factorised next) and ``_R_S0`` (kept for the least-norm fallback)."""
    for r in range(m):
        y = _R_W + 1 + r
        s = 0.0
        for j in range(_NQ):
            s += work[y, j] * inv_d[j] * work[_R_W, j]
        work[_R_GAP, r] -= s  # J a₀ = Yᵀ D⁻¹ z
        for c in range(r, m):
            s = 0.0
            for j in range(_NQ):
                s += work[y, j] * inv_d[j] * work[_R_W + 1 + c, j]
            work[_R_S + r, c] = s
            work[_R_S + c, r] = s
            work[_R_S0 + r, c] = s
            work[_R_S0 + c, r] = s


@nb.njit(cache=True, inline="always")
def _multipliers_into(work, lam, m):
    """λ (its first m entries) from S λ = gap: Cholesky, or least-norm when S is singular (a
    kinematically singular closed chain: q̈ is unique, λ is not)."""
    S = work[_R_S:_R_S + m, :m]
    if cholesky_upper(S, m, 1e-12):
        for i in range(m):
            lam[i] = work[_R_GAP, i]
        forward_upper_vector(S, lam, m)
        backward_upper(S, lam, m)
    else:
        lam[:m] = np.linalg.lstsq(work[_R_S0:_R_S0 + m, :m].copy(), work[_R_GAP, :m].copy())[0]


@nb.njit(cache=True)
def _kkt(q, v, tau, kinds, references, soles, p, alpha, beta):
    """(q̈ (13,), λ (m,), P (npts, 2)) with freshly allocated buffers."""
    acc = np.empty(_NQ)
    lam = np.zeros(MAX_ROWS)
    m, P = kkt_into(q, v, tau, kinds, references, soles, p, alpha, beta, np.empty(KKT_WORK_SHAPE),
                    acc, lam)
    return acc, lam[:m].copy(), P


@nb.njit(cache=True, inline="always")
def foot_forces_into(P, q, lam, kinds, soles, forces, cop):
    """:func:`foot_forces` from the point positions P, into forces (2, 3) and cop (2,) (in a
    compiled loop, the rows of its records)."""
    r = 0
    for f in range(2):
        forces[f, 0], forces[f, 1], forces[f, 2] = 0.0, 0.0, 0.0
        cop[f] = np.nan
        kind = kinds[f]
        if kind == NONE:
            continue
        ankle = _ANKLE[f]
        if kind == FLAT:
            fx, fy, moment = lam[r], lam[r + 1], lam[r + 2]
            forces[f, 0], forces[f, 1], forces[f, 2] = fx, fy, moment
            depth = P[ankle, 1] - P[HEEL_POINT[f], 1]
            if fy != 0.0:
                cop[f] = P[ankle, 0] + (moment - depth * fx) / fy
            r += 3
        else:
            theta = 0.0
            for j in range(_NQ):
                theta += _FOOT_ANGLE[f, j] * q[j]
            forces[f, 0], forces[f, 1] = lam[r], lam[r + 1]
            cop[f] = P[ankle, 0] - sole_height(soles[f], theta)[1]
            r += 2


@nb.njit(cache=True)
def foot_forces_from(P, q, lam, kinds, soles):
    """As :func:`foot_forces`, from the point positions P (n_points, 2) [m] already at hand."""
    forces = np.zeros((2, 3))
    cop = np.full(2, np.nan)
    foot_forces_into(P, q, lam, kinds, soles, forces, cop)
    return forces, cop


@nb.njit(cache=True)
def foot_forces(q, lam, kinds, soles, p):
    """Per-foot ground force and centre of pressure from the stacked multipliers λ.

    Returns
    -------
    forces : ndarray, shape (2, 3)
        (Fx [N], Fy [N], M_ankle [N·m]) per foot (right, left); M = 0 for a rolling foot, all
        zero for a foot in the air.
    cop : ndarray, shape (2,)
        Centre of pressure x [m]; NaN in the air or for a flat foot with Fy = 0.
    """
    return foot_forces_from(_k.point_positions(q, p), q, lam, kinds, soles)


@nb.njit(cache=True)
def constrained_forward_dynamics(q, v, tau, kinds, references, soles, p, alpha, beta):
    """Accelerations and stacked multipliers of the stance feet (compiled KKT solve).

    Parameters
    ----------
    q, v : ndarray, shape (13,)
        Coordinates [m, rad] and rates [m/s, rad/s].
    tau : ndarray, shape (10,)
        Joint torques [N·m].
    kinds, references, soles : ndarray
        The contact arrays (module notes).
    p : ndarray
        ``model.parameter_vector``.
    alpha, beta : float
        Baumgarte gains [1/s]; zero for the exact constrained ODE.

    Returns
    -------
    acc : ndarray, shape (13,)
    lam : ndarray, shape (m,)
        λ stacked right foot first.
    """
    acc, lam, _ = _kkt(q, v, tau, kinds, references, soles, p, alpha, beta)
    return acc, lam


@nb.njit(cache=True)
def constrained_dynamics(q, v, tau, kinds, references, soles, p, alpha, beta):
    """As :func:`constrained_forward_dynamics`, with per-foot forces and centres of pressure.

    Returns
    -------
    acc : ndarray, shape (13,)
    forces : ndarray, shape (2, 3)
    cop : ndarray, shape (2,)
    """
    acc, lam, P = _kkt(q, v, tau, kinds, references, soles, p, alpha, beta)
    forces, cop = foot_forces_from(P, q, lam, kinds, soles)
    return acc, forces, cop


# --- Python side: the arrays from FootContact objects ------------------------------------------
def _sole_row(foot: Foot) -> FloatArray:
    sole = foot.sole
    if isinstance(sole, TwoArcSole):
        head = [TWO_ARCS, sole.heel_radius_m, sole.toe_radius_m, sole.contact_forward_m]
    elif isinstance(sole, EllipseSole):
        head = [ELLIPSE, sole.semi_axis_forward_m, sole.semi_axis_vertical_m, sole.center_forward_m]
    else:  # pragma: no cover - BodyParameters validates the sole type
        raise ParameterError("sole", sole, "a TwoArcSole or an EllipseSole")
    toe, heel = sole_geometry(foot).edges
    edges = [toe.theta, *toe.point, toe.rolled, heel.theta, *heel.point, heel.rolled]
    return np.array([*head, foot.ankle_height_m, foot.heel_m, foot.toe_m, *edges], dtype=float)


def sole_arrays(model: FullModel) -> FloatArray:
    """The ``soles`` array (2, SOLE_COLUMNS) of a model's feet (right, left)."""
    if model.body is None:
        raise ParameterError("body", None, "a model built from BodyParameters")
    return np.ascontiguousarray(np.stack([_sole_row(model.body.right_leg.foot),
                                          _sole_row(model.body.left_leg.foot)]))


class ContactArrays(NamedTuple):
    """A set of stance feet as the compiled functions take it (module notes).

    Attributes
    ----------
    kinds : ndarray of int64, shape (2,)
    references : ndarray, shape (2, 3)
    friction : ndarray, shape (2,)
    soles : ndarray, shape (2, SOLE_COLUMNS)
    """

    kinds: np.ndarray
    references: FloatArray
    friction: FloatArray
    soles: FloatArray


def contact_arrays(model: FullModel, contacts: list[FootContact] | tuple[FootContact, ...]
                   ) -> ContactArrays:
    """The compiled layout of a list of :class:`FootContact` (at most one per side).

    Raises
    ------
    ParameterError
        If a side appears twice.
    """
    kinds = np.zeros(2, dtype=np.int64)
    refs = np.zeros((2, 3))
    mu = np.zeros(2)
    for c in contacts:
        f = _SIDES.index(c.side)
        if kinds[f] != NONE:
            raise ParameterError("contacts", [x.side for x in contacts], "at most one contact per side")
        kinds[f] = _KIND_CODES[c.kind]
        refs[f, :len(c.reference)] = c.reference
        mu[f] = c.friction_coefficient
    return ContactArrays(kinds, refs, mu, sole_arrays(model))


def _foot_order(contacts: list[FootContact] | tuple[FootContact, ...]) -> list[int]:
    return [_SIDES.index(c.side) for c in contacts]


@dataclass(frozen=True)
class CompiledDynamics:
    """Result of :func:`solve`: the compiled solution in the reference's terms.

    Attributes
    ----------
    acceleration : ndarray, shape (13,)
    multipliers : ndarray, shape (rows,)
        λ stacked in the order of the given contacts (as the numpy reference).
    forces : ndarray, shape (2, 3)
        Per foot (right, left): (Fx, Fy, M) [N, N, N·m].
    cop : ndarray, shape (2,)
        Centre of pressure x per foot [m] (NaN in the air).
    """

    acceleration: FloatArray
    multipliers: FloatArray
    forces: FloatArray
    cop: FloatArray


def solve(model: FullModel, q: FloatArray, v: FloatArray, tau: FloatArray,
          contacts: list[FootContact] | tuple[FootContact, ...],
          stabilisation: tuple[float, float] = (0.0, 0.0)) -> CompiledDynamics:
    """The compiled constrained forward dynamics with the reference's arguments.

    Parameters
    ----------
    model : FullModel
    q, v : ndarray, shape (13,)
    tau : ndarray, shape (10,)
        Joint torques [N·m].
    contacts : list of FootContact
    stabilisation : (float, float)
        Baumgarte (α, β) [1/s].
    """
    arrays = contact_arrays(model, contacts)
    c = np.ascontiguousarray
    acc, forces, cop = constrained_dynamics(c(q, dtype=float), c(v, dtype=float), c(tau, dtype=float),
                                            arrays.kinds, arrays.references, arrays.soles,
                                            model.parameter_vector, float(stabilisation[0]),
                                            float(stabilisation[1]))
    lam = [forces[f, :3 if arrays.kinds[f] == FLAT else 2] for f in _foot_order(contacts)]
    return CompiledDynamics(acc, np.concatenate(lam) if lam else np.zeros(0), forces, cop)
