"""Exact linearisation derivatives against central finite differences (Crocoddyl's habit)."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.model.planar import PlanarModel
from tests.support import random_body, random_state

MODELS = {
    "reduced": sg.ReducedModel(random_body(np.random.default_rng(4), symmetric=True)),
    "full": sg.FullModel(random_body(np.random.default_rng(5))),
}
H = 1e-6


@pytest.fixture(params=list(MODELS))
def model(request: pytest.FixtureRequest) -> PlanarModel:
    return MODELS[request.param]


def _central(f, x: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    cols = [(f(x + H * e) - f(x - H * e)) / (2 * H) for e in np.eye(len(x))]
    return np.stack(cols, axis=-1)


def _assert_close(exact: np.ndarray, fd: np.ndarray) -> None:
    scale = max(np.max(np.abs(fd)), 1e-12)
    assert np.max(np.abs(exact - fd)) / scale < 1e-6


def test_forward_dynamics_derivatives(model: PlanarModel) -> None:
    rng = np.random.default_rng(6)
    for _ in range(10):
        q, v, _ = random_state(rng, model.nq)
        tau = rng.uniform(-50, 50, model.nu)
        da_dq, da_dv, da_dtau = model.forward_dynamics_derivatives(q, v, tau)
        _assert_close(da_dq, _central(lambda x: model.forward_dynamics(x, v, tau), q))
        _assert_close(da_dv, _central(lambda x: model.forward_dynamics(q, x, tau), v))
        _assert_close(da_dtau, _central(lambda x: model.forward_dynamics(q, v, x), tau))


def test_input_matrix_derivative_is_b_d_of_eq_24(model: PlanarModel) -> None:
    rng = np.random.default_rng(7)
    D = model.torque_distribution()
    for _ in range(10):
        q, _, _ = random_state(rng, model.nq)
        bd = model.input_matrix_derivative(q)
        fd = _central(lambda x: np.linalg.solve(model.mass_matrix(x), D), q)  # (n, m, k)
        _assert_close(bd, np.moveaxis(fd, -1, 0))


def test_bias_and_inertia_jacobians(model: PlanarModel) -> None:
    rng = np.random.default_rng(8)
    k, p = model.kernels, model.parameter_vector
    for _ in range(10):
        q, v, a = random_state(rng, model.nq)
        db_dq, db_dv = k.bias_jacobians(q, v, p)
        _assert_close(db_dq, _central(lambda x: model.bias_forces(x, v), q))
        _assert_close(db_dv, _central(lambda x: model.bias_forces(q, x), v))
        _assert_close(k.inertia_jacobian(q, a, p), _central(lambda x: model.mass_matrix(x) @ a, q))
