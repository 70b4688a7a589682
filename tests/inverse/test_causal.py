"""The causal inverse plant (issue 4, item 2): Hurwitz estimator, exponential torque convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sagittal as sg
from sagittal.errors import ParameterError
from sagittal.inverse.causal import (
    DEFAULT_RATE_PER_S,
    DEFAULT_SAMPLE_TIME_S,
    GAIT_TRANSIENT_S,
    CausalInversePlant,
    SignalModel,
    design_estimator,
    inverse_plant_torques,
    is_hurwitz,
    run_causal_inverse,
)
from sagittal.reference.builtin import builtin_gait

DT = DEFAULT_SAMPLE_TIME_S
LAM = DEFAULT_RATE_PER_S
DURATION_S = 6.0
TRUNK_LEAN_RAD = 0.05
NOISE_RAD = math.radians(0.1)


def gait_phi(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The built-in gait as reduced-model φ (5, N) with exact derivatives.

    Absolute limb angles are sums of the joint angles with the trunk held at a constant lean:
    φ1 = right shank, φ2 = right thigh (both as the stance leg, from the upward vertical, CCW),
    φ4 = left shank, φ5 = left thigh (swing, from the downward vertical), φ6 = trunk. Kinematically
    a smooth periodic motion of the reduced model (not a dynamically consistent walk).
    """
    right, left = builtin_gait().joints(t, "right"), builtin_gait().joints(t, "left")
    out = []
    for i in range(3):
        trunk = np.full_like(t, TRUNK_LEAN_RAD if i == 0 else 0.0)
        hip_r, knee_r = right[i][0], right[i][1]
        hip_l, knee_l = left[i][0], left[i][1]
        out.append(np.stack([trunk + hip_r + knee_r, trunk + hip_r, trunk + hip_l + knee_l,
                             trunk + hip_l, trunk]))
    return out[0], out[1], out[2]


@pytest.fixture(scope="module")
def model() -> sg.ReducedModel:
    return sg.ReducedModel(sg.presets.winter_subject())


@pytest.fixture(scope="module")
def gait_case(model: sg.ReducedModel) -> dict[str, np.ndarray]:
    t = np.arange(0.0, DURATION_S, DT)
    q, qd, qdd = gait_phi(t)
    tau = inverse_plant_torques(model, q, qd, qdd)
    run = run_causal_inverse(model, q)
    return {"t": t, "q": q, "qd": qd, "qdd": qdd, "tau": tau, "tau_hat": run.tau,
            "q_hat": run.estimate.q, "qd_hat": run.estimate.qd, "qdd_hat": run.estimate.qdd}


# --- the estimator's polynomial ---------------------------------------------------------------------
@pytest.mark.parametrize("signal, rate", [(None, LAM), (SignalModel.builtin_gait(1), LAM),
                                          (SignalModel.generic(3), 300.0),
                                          (SignalModel.periodic(0.8, 3, 2), 4.0)])
def test_estimator_polynomial_is_hurwitz_with_every_root_at_minus_lambda(signal: SignalModel | None,
                                                                         rate: float) -> None:
    design = design_estimator(signal, rate)
    coefficients = design.characteristic_polynomial()
    assert coefficients.size == design.n_states + 1
    assert is_hurwitz(coefficients)
    assert np.allclose([p.real for p in design.poles_s], -rate)
    # The sampled error matrix has exactly the mapped poles: |z| = e^{−λΔt}, arg z = Im(ν) Δt.
    z = np.linalg.eigvals(design.error_matrix)
    rate_from_z = -np.log(np.abs(z)) / DT
    repeated = math.isinf(design.peaking_bound)  # (s + λ)³: computed triple roots scatter ~ε^(1/3)
    assert np.allclose(rate_from_z, rate, rtol=1e-4 if repeated else 1e-6)
    wanted = np.sort_complex(np.exp(np.array(design.poles_s) * DT))
    assert np.allclose(np.sort_complex(z), wanted, atol=1e-4 if repeated else 1e-7)


def test_is_hurwitz_rejects_unstable_and_marginal_polynomials() -> None:
    assert is_hurwitz([1.0, 3.0, 3.0, 1.0])  # (s + 1)³
    assert not is_hurwitz([1.0, -1.0, 1.0])
    assert not is_hurwitz([1.0, 0.0, 1.0])  # ±j: marginal
    assert not is_hurwitz([1.0, 1.0, 0.0])  # a root at 0


def test_gait_design_is_exact_at_the_gait_harmonics_and_bounded() -> None:
    design = design_estimator()
    w = 2.0 * math.pi / builtin_gait().period_s
    assert design.signal.harmonics == 9 and design.signal.polynomial_order == 3
    assert np.max(design.relative_error(w * np.arange(1, 10))) < 1e-9
    assert 1.0 < design.peaking_bound < 1e4


def test_generic_estimator_acceleration_lag_is_three_omega_over_lambda() -> None:
    lam, omega = 100.0, np.array([1.0, 2.0])  # ω ≪ λ, λΔt = 0.1 (close to continuous time)
    design = design_estimator(SignalModel.generic(3), lam)
    err = design.relative_error(omega)
    assert err[2] == pytest.approx(3.0 * omega / lam, rel=0.05)
    assert err[0] == pytest.approx((omega / lam) ** 3, rel=0.2)
    assert math.isinf(design.peaking_bound)  # (s + λ)³: a Jordan block


# --- convergence on signals of the model -------------------------------------------------------------
def test_estimates_converge_to_the_exact_derivatives_of_a_multisine(model: sg.ReducedModel) -> None:
    """A random smooth multi-sine (period 0.8 s, 3 harmonics) plus a parabola, every joint."""
    rng = np.random.default_rng(7)
    period, harmonics = 0.8, 3
    w = 2.0 * math.pi / period
    t = np.arange(0.0, 4.0, DT)
    a, b = rng.normal(0.0, 0.2, (2, harmonics, 5))
    p = rng.normal(0.0, [[0.2], [0.05], [0.01]], (3, 5))
    q = p[0][:, None] + p[1][:, None] * t + p[2][:, None] * t**2
    qd = p[1][:, None] + 2 * p[2][:, None] * t
    qdd = np.repeat(2 * p[2][:, None], t.size, axis=1)
    for k in range(1, harmonics + 1):
        c, s = np.cos(k * w * t), np.sin(k * w * t)
        q = q + a[k - 1][:, None] * c + b[k - 1][:, None] * s
        qd = qd + k * w * (-a[k - 1][:, None] * s + b[k - 1][:, None] * c)
        qdd = qdd - (k * w) ** 2 * (a[k - 1][:, None] * c + b[k - 1][:, None] * s)
    run = run_causal_inverse(model, q, SignalModel.periodic(period, harmonics, 3), 4.0)
    late = t > 3.5
    for est, exact in zip(run.estimate, (q, qd, qdd), strict=True):
        assert np.max(np.abs(est - exact)[:, late]) < 1e-3 * np.max(np.abs(exact))
    tau = inverse_plant_torques(model, q, qd, qdd)
    assert np.max(np.abs(run.tau - tau)[:, late]) < 1e-3 * np.max(np.abs(tau))


def test_torque_error_decays_at_the_design_rate(gait_case: dict[str, np.ndarray]) -> None:
    """Fit log‖τ̂ − τ‖ (its envelope: maxima over half periods) against t after the first period."""
    t, err = gait_case["t"], np.linalg.norm(gait_case["tau_hat"] - gait_case["tau"], axis=0)
    peak = np.max(np.abs(gait_case["tau"]))
    window = round(0.5 * builtin_gait().period_s / DT)
    n = t.size // window
    envelope = err[: n * window].reshape(n, window).max(axis=1)
    centre = t[: n * window].reshape(n, window).mean(axis=1)
    fit = (centre > 1.0) & (envelope > 1e-6 * peak)  # after the harmonics separate, above round-off
    assert fit.sum() >= 4
    slope = np.polyfit(centre[fit], np.log(envelope[fit]), 1)[0]
    print(f"\nmeasured decay rate {-slope:.2f} 1/s, design {LAM:.2f} 1/s")
    assert -slope == pytest.approx(LAM, rel=0.2)


def test_torque_error_below_one_percent_of_peak_after_the_transient(
        gait_case: dict[str, np.ndarray]) -> None:
    t, tau, tau_hat = gait_case["t"], gait_case["tau"], gait_case["tau_hat"]
    peak = np.max(np.abs(tau))
    err = np.max(np.abs(tau_hat - tau), axis=0)
    after = t >= GAIT_TRANSIENT_S
    late = t >= DURATION_S - 1.0
    above = np.nonzero(err > 0.01 * peak)[0]
    print(f"\npeak nominal torque {peak:.1f} N·m; error < 1 % of it from t = {t[above[-1] + 1]:.3f} s; "
          f"max after {GAIT_TRANSIENT_S} s {100 * err[after].max() / peak:.2e} %, "
          f"last second {err[late].max():.2e} N·m")
    assert err[after].max() < 0.01 * peak
    assert err[late].max() < 1e-5 * peak  # exponential: far below 1 % by the end
    assert err[: round(0.1 / DT)].max() > 0.01 * peak  # the transient is real (not trivially small)


def test_estimated_derivatives_converge_on_the_gait(gait_case: dict[str, np.ndarray]) -> None:
    late = gait_case["t"] > DURATION_S - 1.0
    for key in ("q", "qd", "qdd"):
        exact = gait_case[key]
        assert np.max(np.abs(gait_case[key + "_hat"] - exact)[:, late]) < 1e-8 * np.max(np.abs(exact))


# --- causality, the stepping class, the reset ---------------------------------------------------------
def test_step_is_causal_and_matches_the_run(model: sg.ReducedModel,
                                            gait_case: dict[str, np.ndarray]) -> None:
    q = gait_case["q"][:, :800]
    plant = CausalInversePlant(model)
    plant.reset(q[:, 0])
    stepped = np.stack([plant.step(q[:, k]) for k in range(q.shape[1])], axis=1)
    assert np.allclose(stepped, gait_case["tau_hat"][:, :800], rtol=0, atol=1e-9)
    assert plant.time_s == pytest.approx(799 * DT)
    changed = q.copy()
    changed[:, 500:] += 0.3  # the future changes: the past torques must not
    rerun = run_causal_inverse(model, changed)
    assert np.array_equal(rerun.tau[:, :500], gait_case["tau_hat"][:, :500])
    assert not np.allclose(rerun.tau[:, 500], gait_case["tau_hat"][:, 500])


def test_reset_starts_at_rest_at_q0(model: sg.ReducedModel) -> None:
    q0 = np.array([0.1, 0.2, -0.1, 0.05, 0.02])
    plant = CausalInversePlant(model)
    plant.reset(q0)
    tau = plant.step(q0)
    est = plant.estimate
    assert np.allclose(est.q, q0, atol=1e-12)
    assert np.allclose(est.qd, 0, atol=1e-12) and np.allclose(est.qdd, 0, atol=1e-12)
    assert np.allclose(tau, model.inverse_dynamics(q0, np.zeros(5), np.zeros(5)))  # statics
    first = CausalInversePlant(model)  # no reset: the first sample is the rest position
    assert np.allclose(first.step(q0), tau)


def test_invalid_inputs_are_rejected(model: sg.ReducedModel) -> None:
    with pytest.raises(ParameterError):
        design_estimator(rate_per_s=0.0)
    with pytest.raises(ParameterError):
        design_estimator(sample_time_s=0.06)  # 9th harmonic (57 rad/s) above Nyquist
    with pytest.raises(ParameterError):
        SignalModel(polynomial_order=4)
    with pytest.raises(ParameterError):
        SignalModel(harmonics=2)  # no period
    plant = CausalInversePlant(model)
    with pytest.raises(ParameterError):
        plant.reset(np.zeros(4))
    with pytest.raises(ParameterError):
        plant.step(np.full(5, np.nan))
    with pytest.raises(ParameterError):
        CausalInversePlant("not a model")  # type: ignore[arg-type]


# --- measurement noise: reported -----------------------------------------------------------------------
def test_noise_of_a_tenth_of_a_degree_is_reported(model: sg.ReducedModel,
                                                  gait_case: dict[str, np.ndarray]) -> None:
    rng = np.random.default_rng(2010)
    t, tau = gait_case["t"], gait_case["tau"]
    noisy = gait_case["q"] + NOISE_RAD * rng.standard_normal(gait_case["q"].shape)
    run = run_causal_inverse(model, noisy)
    after = t >= GAIT_TRANSIENT_S + 0.5
    peak = np.max(np.abs(tau))
    err = (run.tau - tau)[:, after]
    rms_joint = np.sqrt(np.mean(err**2, axis=1))
    predicted = run.design.noise_std(NOISE_RAD)
    measured = np.array([np.std((est - exact)[:, after]) for est, exact in
                         zip(run.estimate, (gait_case["q"], gait_case["qd"], gait_case["qdd"]), strict=True)])
    rms, worst = 100 * np.sqrt(np.mean(err**2)) / peak, 100 * np.abs(err).max() / peak
    print(f"\n0.1° noise: estimate std q, q̇, q̈ measured {measured} vs predicted {predicted}; torque error "
          f"RMS {rms:.2f} % of peak, max {worst:.2f} %"
          f"; per joint RMS [N·m] {np.round(rms_joint, 2)} = "
          f"{np.round(100 * rms_joint / np.max(np.abs(tau), axis=1), 2)} % of each joint's peak")
    assert measured == pytest.approx(predicted, rel=0.15)
    assert np.sqrt(np.mean(err**2)) < 0.02 * peak
