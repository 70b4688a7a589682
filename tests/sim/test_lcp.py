"""Lemke's algorithm: solutions checked against the LCP's conditions and against enumeration."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sagittal.sim.lcp import LCP_RAY, LCP_SOLVED, lemke, residual


def _enumerated(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The LCP's solution by trying every complementary basis (small n only)."""
    n = len(b)
    for basic in itertools.product((False, True), repeat=n):
        z = np.zeros(n)
        idx = [i for i in range(n) if basic[i]]
        if idx:
            z[idx] = np.linalg.solve(A[np.ix_(idx, idx)], -b[idx])
        if residual(A, b, z) < 1e-10:
            return z
    raise AssertionError("no complementary basis solves it")


@pytest.mark.parametrize("n", [1, 2, 4, 8, 16])
def test_positive_definite_problems_are_solved(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(100):
        B = rng.normal(size=(n, n))
        A, b = B @ B.T + 1e-3 * np.eye(n), rng.normal(size=n)
        z = np.zeros(n)
        assert lemke(A, b, z) == LCP_SOLVED
        assert residual(A, b, z) < 1e-9


def test_the_unique_solution_of_a_p_matrix_problem_is_found() -> None:
    rng = np.random.default_rng(7)
    for _ in range(50):
        B = rng.normal(size=(4, 4))
        A = B @ B.T + 0.1 * np.eye(4) + 0.3 * (B - B.T)  # positive definite, not symmetric
        b = rng.normal(size=4)
        z = np.zeros(4)
        assert lemke(A, b, z) == LCP_SOLVED
        np.testing.assert_allclose(z, _enumerated(A, b), atol=1e-10)


def test_degenerate_symmetric_problems_do_not_cycle() -> None:
    """Two identical contacts (repeated rows and equal data), as two feet side by side give."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        row = rng.normal(size=(2, 5))
        J = np.vstack([row, row])  # every row twice
        A = J @ J.T + 1e-7 * np.eye(4)
        b = np.repeat(rng.normal(size=2), 2)
        z = np.zeros(4)
        assert lemke(A, b, z) == LCP_SOLVED
        assert residual(A, b, z) < 1e-9


def test_a_problem_without_solution_ends_on_a_ray() -> None:
    z = np.zeros(1)
    assert lemke(np.array([[-1.0]]), np.array([-1.0]), z) == LCP_RAY


def test_a_problem_solved_by_zero_returns_zero() -> None:
    z = np.ones(3)
    assert lemke(np.eye(3), np.array([0.0, 1.0, 2.0]), z) == LCP_SOLVED
    np.testing.assert_array_equal(z, 0.0)
