"""One solve of the default gait problem, shared by the synthesis tests."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


@pytest.fixture(scope="session")
def default_gait():  # type: ignore[no-untyped-def]
    from sagittal.synthesis.problem import default_problem, solve_gait

    solution = solve_gait(default_problem())
    assert solution.success, solution.status
    return solution
