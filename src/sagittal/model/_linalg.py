"""Small dense linear algebra for compiled kernels.

Hand-written on purpose: for the 5×5 and 13×13 symmetric positive-definite mass matrices a
plain Cholesky solve in numba runs in well under a microsecond, where a LAPACK call from numba
pays more in call overhead and workspace set-up than the arithmetic costs.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["cholesky_solve", "cholesky_solve_matrix"]


@nb.njit(cache=True)
def _cholesky(A):
    n = A.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if s <= 0.0:
            raise np.linalg.LinAlgError("matrix is not positive definite")
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / d
    return L


@nb.njit(cache=True)
def _solve_factored(L, b):
    n = L.shape[0]
    y = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return x


@nb.njit(cache=True)
def cholesky_solve(A, b):
    """Solve A x = b for symmetric positive-definite A (n, n) and b (n,)."""
    return _solve_factored(_cholesky(A), b)


@nb.njit(cache=True)
def cholesky_solve_matrix(A, B):
    """Solve A X = B for symmetric positive-definite A (n, n) and B (n, m)."""
    L = _cholesky(A)
    X = np.empty_like(B)
    for j in range(B.shape[1]):
        X[:, j] = _solve_factored(L, np.ascontiguousarray(B[:, j]))
    return X
