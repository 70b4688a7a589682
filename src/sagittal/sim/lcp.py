"""Lemke's complementary pivoting for the small linear complementarity problems of contact.

Find z such that ::

    w = A z + b ≥ 0,   z ≥ 0,   zᵀ w = 0.

The contact step (:mod:`sagittal.sim.contact_plant`) poses one LCP per time step with at most
4 contact points × 4 unknowns = 16 unknowns. Lemke's algorithm (Cottle, Pang & Stone, *The
Linear Complementarity Problem*, 1992, §4.4) with the covering vector e = 1 solves the
Stewart–Trinkle contact LCP whenever it is solvable (Anitescu & Potra 1997 show the class is
processable by it). It is written here because neither scipy nor any numba-callable library
provides an LCP solver; Drake (``MobyLcpSolver``) and Siconos carry their own for the same
reason. Pivots use a dense tableau (n × (2n + 2)) and the lexicographic ratio test, which keeps
the algorithm finite on the degenerate problems contact gives (two feet side by side; a flat
foot's heel and toe rows, parallel in the tangential direction).

The answer is refined when the tableau's is not accurate to rounding: with the complementary
basis Lemke ends on, the basic unknowns are re-solved from the original A and b (one dense
least-squares solve), so that the result's accuracy does not depend on the number of pivots.

:func:`lemke_into` works in caller-owned scratch arrays (the tableau, the basis, the ratio test's
ties), so that a contact step's LCP allocates nothing unless its answer needs that refinement;
:func:`lemke` makes them per call.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["LCP_MAX_PIVOTS", "LCP_RAY", "LCP_SOLVED", "LCP_TOO_MANY_PIVOTS", "lcp_work_sizes", "lemke",
           "lemke_into", "residual"]

#: Outcomes of :func:`lemke`.
LCP_SOLVED, LCP_RAY, LCP_TOO_MANY_PIVOTS = 0, 1, 2
#: Pivot limit: far above the handful a contact LCP takes (Lemke visits each basis at most once).
LCP_MAX_PIVOTS = 500
#: Relative size below which a tableau entry is treated as zero in the ratio test.
_PIVOT_TOLERANCE = 1e-13
#: Relative difference below which two ratios are tied.
_TIE = 1e-9
#: The tableau's answer is kept without refinement when its residual is below this (relative to
#: the largest |b|): rounding.
_REFINE_BELOW = 1e-13


@nb.njit(cache=True)
def _pivot(T, row, col):
    """Gauss–Jordan pivot of the tableau T on (row, col)."""
    n, m = T.shape
    inv = 1.0 / T[row, col]
    for j in range(m):
        T[row, j] *= inv
    for i in range(n):
        if i != row:
            a = T[i, col]
            if a != 0.0:
                for j in range(m):
                    T[i, j] -= a * T[row, j]
            T[i, col] = 0.0
    T[row, col] = 1.0


def lcp_work_sizes(n: int) -> tuple[int, int]:
    """The sizes of :func:`lemke_into`'s float and int64 scratch arrays for n unknowns."""
    return n * (2 * n + 2), 2 * n


@nb.njit(cache=True)
def _ratio_row(T, col, basis, artificial, tied):
    """The leaving row for the entering column by the lexicographic minimum-ratio test, or −1
    for a ray; ``tied`` (n,) scratch (0/1 per row).

    Ties on the ratio (the symmetric, degenerate problems of two feet side by side) are broken
    by the rows of the basis inverse (the tableau's first n columns) divided by the pivot, which
    makes the pivoting sequence unique and Lemke's algorithm finite; z₀ leaves whenever it is
    among the tied rows (which ends the run).
    """
    n = T.shape[0]
    rhs = T.shape[1] - 1
    scale = 0.0
    for i in range(n):
        scale = max(scale, abs(T[i, col]))
    tied[:n] = 0
    best = np.inf
    for i in range(n):
        d = T[i, col]
        if d > _PIVOT_TOLERANCE * scale:
            best = min(best, T[i, rhs] / d)
    if best == np.inf:
        return -1
    count = 0
    for i in range(n):
        d = T[i, col]
        if d > _PIVOT_TOLERANCE * scale and T[i, rhs] / d <= best + _TIE * max(1.0, abs(best)):
            tied[i] = 1
            count += 1
            if basis[i] == artificial:
                return i
    for c in range(n):
        if count <= 1:
            break
        least = np.inf
        for i in range(n):
            if tied[i]:
                least = min(least, T[i, c] / T[i, col])
        count = 0
        for i in range(n):
            if tied[i]:
                if T[i, c] / T[i, col] <= least + _TIE * max(1.0, abs(least)):
                    count += 1
                else:
                    tied[i] = 0
    for i in range(n):
        if tied[i]:
            return i
    return -1  # pragma: no cover - at least one row stays tied


@nb.njit(cache=True)
def residual(A, b, z):
    """How far z is from solving the LCP: max of −z, −w and |z_i w_i| (w = A z + b)."""
    worst = 0.0
    for i in range(b.shape[0]):
        w = b[i]
        for j in range(b.shape[0]):
            w += A[i, j] * z[j]
        worst = max(worst, -z[i], -w, abs(z[i] * w))
    return worst


@nb.njit(cache=True, inline="always")
def _largest_magnitude(b):
    """np.max(np.abs(b)) of a non-empty vector without the temporary (NaN if any entry is NaN)."""
    largest = abs(b[0])
    for i in range(1, b.shape[0]):
        if math.isnan(largest):
            break
        a = abs(b[i])
        if a > largest or math.isnan(a):
            largest = a
    return largest


@nb.njit(cache=True)
def _solution(A, b, T, basis, z):
    """z from the final tableau; refined, when its residual is not at rounding, by re-solving the
    basic unknowns from A and b.

    Least squares: a degenerate basis (parallel contact rows) has a singular system, and the
    tableau's answer is kept whenever the refined one is no better.
    """
    n = b.shape[0]
    rhs = T.shape[1] - 1
    z[:] = 0.0
    for k in range(n):
        if n <= basis[k] < 2 * n:
            z[basis[k] - n] = max(T[k, rhs], 0.0)
    tableau = residual(A, b, z)
    if tableau <= _REFINE_BELOW * max(1.0, _largest_magnitude(b)):
        return
    # Unknowns: z_j for basic z, w_i for basic w; equations w − A z = b.
    K = np.zeros((n, n))
    for k in range(n):
        var = basis[k]
        for i in range(n):
            K[i, k] = -A[i, var - n] if var >= n else (1.0 if i == var else 0.0)
    x = np.linalg.lstsq(K, b)[0]
    refined = np.zeros(n)
    for k in range(n):
        if basis[k] >= n:
            refined[basis[k] - n] = max(x[k], 0.0)
    if residual(A, b, refined) < tableau:
        z[:] = refined


@nb.njit(cache=True)
def lemke(A, b, z):
    """Solve the LCP (A, b) into z by Lemke's algorithm.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    b : ndarray, shape (n,)
    z : ndarray, shape (n,)
        Receives the solution (zero where the problem is trivially solved, b ≥ 0).

    Returns
    -------
    int
        :data:`LCP_SOLVED`, :data:`LCP_RAY` (ray termination: no solution found, which for a
        contact LCP means the contact problem is not solvable as posed) or
        :data:`LCP_TOO_MANY_PIVOTS`.
    """
    n = b.shape[0]
    return lemke_into(A, b, z, np.empty(n * (2 * n + 2)), np.empty(2 * n, dtype=np.int64))


@nb.njit(cache=True)
def lemke_into(A, b, z, work, iwork):
    """:func:`lemke` in caller-owned scratch arrays (module notes).

    Parameters
    ----------
    A, b, z
        As :func:`lemke`.
    work : ndarray, shape (≥ n (2n + 2),)
        Float scratch: the tableau (n, 2n + 2).
    iwork : ndarray of int64, shape (≥ 2n,)
        Int scratch: the basis (n,) and the ratio test's ties (n,).

    Returns
    -------
    int
        As :func:`lemke`.
    """
    n = b.shape[0]
    z[:] = 0.0
    # The most negative b_i; of equal ones the last, which keeps the tableau lexicographically
    # positive after the first pivot (the premise of the lexicographic rule).
    row = 0
    for i in range(n):
        if b[i] <= b[row]:
            row = i
    if n == 0 or b[row] >= 0.0:
        return LCP_SOLVED
    # Columns: w (0 … n−1), z (n … 2n−1), z₀ (2n), right-hand side (2n + 1): w − A z − e z₀ = b.
    T = work[:n * (2 * n + 2)].reshape((n, 2 * n + 2))
    T[:, :] = 0.0
    for i in range(n):
        T[i, i] = 1.0
        for j in range(n):
            T[i, n + j] = -A[i, j]
        T[i, 2 * n] = -1.0
        T[i, 2 * n + 1] = b[i]
    basis, tied = iwork[:n], iwork[n:2 * n]
    for i in range(n):
        basis[i] = i
    artificial = 2 * n
    _pivot(T, row, artificial)
    leaving = basis[row]
    basis[row] = artificial
    for _ in range(LCP_MAX_PIVOTS):
        entering = leaving + n if leaving < n else leaving - n
        row = _ratio_row(T, entering, basis, artificial, tied)
        if row < 0:
            return LCP_RAY
        _pivot(T, row, entering)
        leaving = basis[row]
        basis[row] = entering
        if leaving == artificial:
            _solution(A, b, T, basis, z)
            return LCP_SOLVED
    return LCP_TOO_MANY_PIVOTS
