"""Integral augmentation (eq. 25) and LQR gains: Riccati, stability, weights, failure modes."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.error_dynamics import leg_joints, linearise, linearise_joints
from sagittal.control.gain_design import GainDesignError, LqrWeights, augment, design_lqr
from sagittal.errors import ParameterError
from sagittal.inverse.inverse_plant import full_inverse_plant, reduced_inverse_plant, reduced_phi
from sagittal.inverse.nominal_motion import nominal_motion
from sagittal.reference.segment_reference import builtin_segment_reference


@pytest.fixture(scope="module")
def nominal():  # type: ignore[no-untyped-def]
    """Winter subject, built-in segment gait: (full, reduced, full point, reduced point) at 30 %."""
    body = sg.presets.winter_subject()
    full, reduced = sg.FullModel(body), sg.ReducedModel(body)
    gait = builtin_segment_reference()
    motion = nominal_motion(full, gait, [0.3 * gait.period_s])
    assert motion.phase[0] == "right_support"
    q, v, _ = motion.state(0)
    tau = full_inverse_plant(full, motion).tau_Nm[:, 0]
    phi, phid, _, _ = reduced_phi(full, motion)
    tau_r = reduced_inverse_plant(full, motion).tau_Nm[:, 0]
    return full, reduced, (q, v, tau), (phi[:, 0], phid[:, 0], tau_r)


def _dynamics(nominal, which: str):  # type: ignore[no-untyped-def]
    full, reduced, pf, pr = nominal
    if which == "reduced_stance":
        return linearise_joints(reduced, *pr, leg_joints(reduced, "stance"))
    if which == "reduced_whole":
        return linearise(reduced, *pr)
    if which == "full_right_leg":
        return linearise_joints(full, *pf, leg_joints(full, "right"))
    if which == "full_joints":
        return linearise_joints(full, *pf, range(full.nu))
    raise AssertionError(which)


FORMS = ["reduced_stance", "reduced_whole", "full_right_leg", "full_joints"]


@pytest.mark.parametrize("which", FORMS)
def test_lqr_solves_riccati_and_stabilises(nominal, which: str) -> None:  # type: ignore[no-untyped-def]
    ed = _dynamics(nominal, which)
    weights = LqrWeights(angle=np.linspace(2e3, 5e3, ed.n_state // 2), torque=0.02)
    d = design_lqr(ed, weights)
    A, B, Q, R, P, K = d.A_aug, d.B_aug, d.Q, d.R, d.P, d.K
    n_aug = ed.n_state + ed.angle_output.shape[0]
    assert A.shape == (n_aug, n_aug) and K.shape == (ed.n_input, n_aug)
    # the Riccati equation, recomputed here
    terms = [A.T @ P, P @ A, P @ B @ np.linalg.solve(R, B.T @ P), Q]
    residual = terms[0] + terms[1] - terms[2] + terms[3]
    assert np.max(np.abs(residual)) < 1e-9 * max(np.abs(t).max() for t in terms)
    assert np.allclose(P, P.T, rtol=1e-10, atol=1e-10 * np.abs(P).max())
    assert np.min(np.linalg.eigvalsh(0.5 * (P + P.T))) > 0.0
    assert np.allclose(K, np.linalg.solve(R, B.T @ P), rtol=1e-10, atol=1e-10 * np.abs(K).max())
    eig = np.linalg.eigvals(A - B @ K)
    assert np.all(eig.real < 0.0)
    assert np.allclose(np.sort_complex(eig), np.sort_complex(d.eigenvalues), rtol=1e-8)
    assert np.allclose(d.closed_loop, A - B @ K)
    # eq. (25): the integrators integrate the joint-angle errors
    assert all(np.array_equal(x, y) for x, y in zip(augment(ed), (A, B), strict=True))
    x = np.random.default_rng(0).normal(size=n_aug)
    assert np.allclose((A @ x)[ed.n_state:], ed.angle_output @ x[:ed.n_state])
    assert np.allclose((A @ x)[:ed.n_state], ed.A_total @ x[:ed.n_state])


def test_lqr_gain_is_optimal_against_perturbations(nominal) -> None:  # type: ignore[no-untyped-def]
    """The cost x0ᵀ P x0 of the LQR gain is no larger than that of nearby stabilising gains."""
    from scipy.linalg import solve_continuous_lyapunov

    d = design_lqr(_dynamics(nominal, "reduced_stance"))
    x0 = np.random.default_rng(4).normal(size=d.A_aug.shape[0])

    def cost(K: np.ndarray) -> float:
        Acl = d.A_aug - d.B_aug @ K
        X = solve_continuous_lyapunov(Acl.T, -(d.Q + K.T @ d.R @ K))
        return float(x0 @ X @ x0)

    best = cost(d.K)
    assert np.isclose(best, float(x0 @ d.P @ x0), rtol=1e-6)
    rng = np.random.default_rng(5)
    for _ in range(5):
        assert cost(d.K + 1e-3 * np.abs(d.K).max() * rng.normal(size=d.K.shape)) > best


def test_weight_forms_are_equivalent(nominal) -> None:  # type: ignore[no-untyped-def]
    ed = _dynamics(nominal, "reduced_stance")
    a = design_lqr(ed, LqrWeights(angle=3000.0, rate=[30.0, 30.0, 30.0], integral=np.eye(3) * 2000.0,
                                  torque=0.01))
    b = design_lqr(ed, LqrWeights(angle=[3000.0] * 3, rate=30.0 * np.eye(3), integral=2000.0,
                                  torque=[0.01] * 3))
    assert np.allclose(a.K, b.K, rtol=1e-10)
    heavier = design_lqr(ed, LqrWeights(torque=1.0))
    assert np.abs(heavier.K).max() < np.abs(design_lqr(ed).K).max()


BAD = [
    (LqrWeights(angle=[[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), "weights.angle", "symmetric"),
    (LqrWeights(rate=[1.0, -1.0, 1.0]), "weights.rate", "eigenvalue"),
    (LqrWeights(integral=[1.0, 1.0]), "weights.integral", "shape"),
    (LqrWeights(angle=np.full((3, 3), np.nan)), "weights.angle", "NaN"),
    (LqrWeights(torque=0.0), "weights.torque", "positive definite"),
    (LqrWeights(torque=[[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), "weights.torque", "eigenvalue"),
    (LqrWeights(torque="heavy"), "weights.torque", "scalar"),
]


@pytest.mark.parametrize(("weights", "field", "word"), BAD)
def test_bad_weights_raise_parameter_error(nominal, weights, field: str, word: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError) as info:
        design_lqr(_dynamics(nominal, "reduced_stance"), weights)
    assert info.value.field == field
    assert field in str(info.value) and word in str(info.value)


def test_uncontrollable_and_undetectable_pairs_are_refused(nominal) -> None:  # type: ignore[no-untyped-def]
    full, _, pf, _ = nominal
    # the unconstrained full model: joint torques cannot move the free base's momentum
    with pytest.raises(GainDesignError, match="not stabilisable"):
        design_lqr(linearise(full, *pf))
    with pytest.raises(GainDesignError, match="not detectable"):
        design_lqr(_dynamics(nominal, "reduced_stance"), LqrWeights(integral=0.0))


@pytest.mark.parametrize("bandwidth_hz", [2.0, 8.0, 16.0])
def test_bandwidth_weights_put_one_joint_at_its_bandwidth_well_damped(bandwidth_hz: float) -> None:
    """One joint of inertia 0.01 kg·m² (a foot): its two poles at ω = 2π·bandwidth with damping
    √3/2 (module docstring of bandwidth_weights), the integrator, weighed near zero, near 0. A rate
    weight that ignored the bandwidth would leave the loop overdamped, one real pole pinned
    near 10 s⁻¹ (at 8 Hz: −10.0 and −252 s⁻¹; at 12 Hz: −10.0 and −568 s⁻¹)."""
    from sagittal.control.error_dynamics import ErrorDynamics
    from sagittal.control.gain_design import bandwidth_weights

    inertia = 0.01
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    joint = ErrorDynamics(A=A, A_total=A, b=np.array([[0.0], [1.0 / inertia]]), b_d=np.zeros((2, 1, 2)),
                          tau_nominal=np.zeros(1), angle_output=np.array([[1.0, 0.0]]),
                          scheduling=np.zeros(1), joints=(0,))
    w = bandwidth_weights(joint, bandwidth_hz, LqrWeights(integral=1e-9))
    poles = design_lqr(joint, w).eigenvalues
    loop = poles[np.argsort(np.abs(poles))][1:]  # the slowest is the integrator's
    omega = 2.0 * np.pi * bandwidth_hz
    np.testing.assert_allclose(np.abs(loop), omega, rtol=1e-3)
    np.testing.assert_allclose(-loop.real / np.abs(loop), np.sqrt(3.0) / 2.0, rtol=1e-3)


@pytest.mark.parametrize("fraction", [0.1, 0.25])
def test_integral_fraction_puts_the_integrators_pole_at_that_part_of_the_bandwidth(fraction: float) -> None:
    """The same joint at 12 Hz with integral_fraction f: the integrator's real pole near −f ω
    (integral_weight's docstring; measured −7.6 s⁻¹ at f = 0.1, −19.5 at 0.25 against f ω =
    7.5 and 18.8), the loop's pair still near ω; f = 0 keeps the base's integral weight."""
    from sagittal.control.error_dynamics import ErrorDynamics
    from sagittal.control.gain_design import bandwidth_weights, integral_weight

    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    joint = ErrorDynamics(A=A, A_total=A, b=np.array([[0.0], [1.0 / 0.01]]), b_d=np.zeros((2, 1, 2)),
                          tau_nominal=np.zeros(1), angle_output=np.array([[1.0, 0.0]]),
                          scheduling=np.zeros(1), joints=(0,))
    omega = 2.0 * np.pi * 12.0
    w = bandwidth_weights(joint, 12.0, integral_fraction=fraction)
    assert w.integral == pytest.approx(integral_weight(float(w.angle), 12.0, fraction))
    poles = design_lqr(joint, w).eigenvalues
    slowest = poles[np.argmin(np.abs(poles))]
    assert slowest.imag == 0.0
    assert -slowest.real == pytest.approx(fraction * omega, rel=0.1)
    assert np.abs(poles[np.abs(poles) > 2.0 * fraction * omega]) == pytest.approx(omega, rel=0.25)
    assert bandwidth_weights(joint, 12.0, LqrWeights(integral=3.0)).integral == 3.0
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ParameterError, match="integral_fraction"):
            bandwidth_weights(joint, 12.0, integral_fraction=bad)
