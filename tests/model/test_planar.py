"""Identities every dynamics model must satisfy, for both models and random bodies."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.model.planar import PlanarModel
from tests.support import random_body, random_state

N_STATES = 200


def _models() -> list[tuple[str, PlanarModel]]:
    out: list[tuple[str, PlanarModel]] = []
    for seed in (1, 2, 3):
        rng = np.random.default_rng(seed)
        out.append((f"reduced-{seed}", sg.ReducedModel(random_body(rng, symmetric=True))))
        out.append((f"full-{seed}", sg.FullModel(random_body(rng))))
    body = sg.presets.winter_subject()
    out += [("reduced-winter", sg.ReducedModel(body)), ("full-winter", sg.FullModel(body))]
    return out


MODELS = _models()


@pytest.fixture(params=MODELS, ids=[name for name, _ in MODELS])
def model(request: pytest.FixtureRequest) -> PlanarModel:
    return request.param[1]  # type: ignore[no-any-return]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def test_mass_matrix_is_symmetric_positive_definite(model: PlanarModel) -> None:
    rng = np.random.default_rng(10)
    for _ in range(N_STATES):
        q, _, _ = random_state(rng, model.nq)
        M = model.mass_matrix(q)
        assert np.array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0.0


def test_mdot_minus_2c_is_skew_symmetric(model: PlanarModel) -> None:
    rng = np.random.default_rng(11)
    h = 1e-6
    for _ in range(50):
        q, v, _ = random_state(rng, model.nq)
        # Ṁ exactly from the generated ∂M/∂q tensor, checked against a central difference.
        dM = np.asarray(model.kernels.mass_matrix_derivative(q, model.parameter_vector))
        mdot = np.einsum("kij,k->ij", dM, v)
        mdot_fd = (model.mass_matrix(q + h * v) - model.mass_matrix(q - h * v)) / (2 * h)
        assert _rel(mdot_fd, mdot) < 1e-6
        N = mdot - 2 * model.coriolis_matrix(q, v)
        assert np.max(np.abs(N + N.T)) <= 1e-10 * max(1.0, np.max(np.abs(N)))


def test_coriolis_matrix_times_v_plus_gravity_is_bias(model: PlanarModel) -> None:
    rng = np.random.default_rng(12)
    for _ in range(N_STATES):
        q, v, _ = random_state(rng, model.nq)
        b = model.bias_forces(q, v)
        assert _rel(model.coriolis_matrix(q, v) @ v + model.gravity(q), b) < 1e-12


def test_gravity_is_inverse_dynamics_at_rest(model: PlanarModel) -> None:
    rng = np.random.default_rng(13)
    zero = np.zeros(model.nq)
    for _ in range(N_STATES):
        q, _, _ = random_state(rng, model.nq)
        assert _rel(model.generalized_inverse_dynamics(q, zero, zero), model.gravity(q)) < 1e-13


def test_gravity_is_gradient_of_potential_energy(model: PlanarModel) -> None:
    rng = np.random.default_rng(14)
    h = 1e-6
    for _ in range(20):
        q, _, _ = random_state(rng, model.nq)
        grad = np.array([(model.potential_energy(q + h * e) - model.potential_energy(q - h * e))
                         / (2 * h) for e in np.eye(model.nq)])
        assert _rel(grad, model.gravity(q)) < 1e-6


def test_forward_of_inverse_dynamics_is_identity(model: PlanarModel) -> None:
    rng = np.random.default_rng(15)
    for _ in range(N_STATES):
        q, v, a = random_state(rng, model.nq)
        tau = model.inverse_dynamics(q, v, a)
        assert np.max(np.abs(model.forward_dynamics(q, v, tau) - a)) <= 1e-10 * max(1, np.abs(a).max())


def test_friction_matrix_is_positive_semidefinite_and_constant(model: PlanarModel) -> None:
    B = model.friction_matrix()
    assert np.array_equal(B, B.T)
    assert np.linalg.eigvalsh(B).min() >= -1e-14
    v = np.random.default_rng(16).normal(size=model.nq)
    assert np.allclose(model.friction(v), B @ v, rtol=1e-14, atol=0)


def test_kinetic_energy_matches_segment_sum(model: PlanarModel) -> None:
    """½ vᵀ M v equals Σ ½ m |ċ|² + ½ I ω² from the kinematics (eq. 4)."""
    rng = np.random.default_rng(17)
    names = model.parameter_names
    p = model.parameter_vector
    inertia_names = (["I2", "I3", "I4", "I3", "I2p"] if model.nq == 5 else
                     [n.replace("m_", "I_", 1) for n in model.mass_parameter_names()])
    inertias = np.array([p[names.index(n)] for n in inertia_names])
    for _ in range(50):
        q, v, _ = random_state(rng, model.nq)
        kin = model.kinematics(q, v)
        com_v = np.array([kin[f"com_{s}"][1] for s in model.segment_names])
        omega = model.kernels.SEGMENT_ANGLE_MAP @ v
        t = 0.5 * np.sum(model.segment_masses * np.sum(com_v**2, axis=1)) + 0.5 * np.sum(
            inertias * omega**2)
        assert abs(t - model.kinetic_energy(q, v)) <= 1e-12 * max(1.0, t)


def test_kinematics_derivatives_match_finite_differences(model: PlanarModel) -> None:
    rng = np.random.default_rng(18)
    h = 1e-6
    for _ in range(20):
        q, v, a = random_state(rng, model.nq)
        k0 = model.kinematics(q, v, a)
        # Along the trajectory q(t) = q + v t + a t²/2: velocity and acceleration by differences.
        kp = model.kinematics(q + h * v + 0.5 * h * h * a, v + h * a)
        km = model.kinematics(q - h * v + 0.5 * h * h * a, v - h * a)
        vel = (kp.position - km.position) / (2 * h)
        acc = (kp.velocity - km.velocity) / (2 * h)
        assert _rel(vel, k0.velocity) < 1e-6
        assert _rel(acc, k0.acceleration) < 1e-6


def test_center_of_mass_is_mass_weighted_mean(model: PlanarModel) -> None:
    q, v, a = random_state(np.random.default_rng(19), model.nq)
    kin = model.kinematics(q, v, a)
    com, vcom, acom = kin["com"]
    np.testing.assert_allclose(model.center_of_mass(q), com, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(model.center_of_mass_velocity(q, v), vcom, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(model.center_of_mass_acceleration(q, v, a), acom, rtol=1e-13,
                               atol=1e-13)


def test_wrong_length_input_is_refused(model: PlanarModel) -> None:
    with pytest.raises(ValueError, match="entries"):
        model.mass_matrix(np.zeros(model.nq + 1))
