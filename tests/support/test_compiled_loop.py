"""The compiled closed loops against the Python closed loop of the same equations."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.tracking import reduced_angle_map, single_support_channels
from sagittal.sim.walk_events import Push
from tests.support.compiled_loop import (
    phase_noise,
    reduced_single_support_channels,
    run_phase_compiled,
    run_reduced_compiled,
    stack_controller,
)
from tests.support.pinned_stance import pinned_stance_run
from tests.support.single_phase import PhaseScenario, ScheduledController, run_phase

DT = 1e-3
#: Agreement: max |compiled − Python| ≤ TOL × max |Python| per recorded quantity (rounding: the
#: two sum the small matrix products in different orders).
TOL = 1e-12


def _desired(model: sg.FullModel, dt: float):  # type: ignore[no-untyped-def]
    """The pinned-stance desired motion and its torques held over the steps."""
    return pinned_stance_run(model, dt)


@pytest.fixture(scope="module")
def plant() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


@pytest.fixture(scope="module")
def scenario(plant):  # type: ignore[no-untyped-def]
    desired, tau = _desired(plant, DT)
    channels = single_support_channels(plant, desired.q, desired.qd, desired.qdd, tau)
    return desired, tau, channels


def _close(got: np.ndarray, ref: np.ndarray) -> float:
    """max |got − ref| / max |ref| (NaN-aware: both NaN at the same places)."""
    np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
    scale = max(float(np.nanmax(np.abs(ref))), 1e-300)
    return float(np.nanmax(np.abs(got - ref))) / scale


CASES = {
    "no delay, RK4": (PhaseScenario(method="rk4"), 0),
    "5 ms delay, predictor, semi-implicit Euler": (
        PhaseScenario(method="semi_implicit_euler", sensor_delay_s=5e-3), 5),
    "5 ms delay uncompensated": (PhaseScenario(method="semi_implicit_euler", sensor_delay_s=5e-3), 0),
    "5 ms delay, predictor, seeded noise": (
        PhaseScenario(method="semi_implicit_euler", sensor_delay_s=5e-3, angle_noise_rad=math.radians(0.1),
                      rate_noise_rad_s=0.01, seed=3), 5),
}


@pytest.mark.parametrize("case", list(CASES))
def test_full_model_loop_reproduces_run_phase(plant, scenario, case) -> None:
    desired, tau, channels = scenario
    sc, d = CASES[case]
    n = len(desired) - 1
    args = (desired.q[:, 0], desired.qd[:, 0], [desired.contact], n, sc)
    ref = run_phase(plant, ScheduledController(tau, channels, DT, delay_steps=d), *args)
    ctrl = ScheduledController(tau, channels, DT, delay_steps=d)
    got = run_phase_compiled(plant, ctrl, *args)
    assert got.status == ref.status == "COMPLETED"
    np.testing.assert_array_equal(got.time_s, ref.time_s)
    np.testing.assert_array_equal(got.flags, ref.flags)
    worst = {name: _close(getattr(got, name), getattr(ref, name))
             for name in ("q", "v", "tau_Nm", "foot_forces")}
    # The CoP x = (moment)/Fy is ill-conditioned where Fy is small against its range (the
    # uncompensated delay swings Fy over ±3e4 N: a 1e-14 relative force error moves a CoP at
    # Fy = −37 N by 1e-11 m); compared as the normal force's moment about x = 0, Fy · x.
    worst["Fy cop"] = _close(got.cop_x_m * got.foot_forces[:, 1], ref.cop_x_m * ref.foot_forces[:, 1])
    print(f"\n{case}: relative differences " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    assert max(worst.values()) <= TOL
    # The compiled run leaves the controller it was given as it was (reset).
    assert all(not z.any() for z in ctrl._zeta)


def test_full_model_loop_reports_a_fall_as_run_phase_does(plant, scenario) -> None:
    desired, tau, channels = scenario
    # An envelope the motion leaves part way: the hip comes down by ~5 cm at the end of single support.
    sc = PhaseScenario(method="semi_implicit_euler", fall_hip_height_m=float(desired.q[1].min()) + 0.02)
    args = (desired.q[:, 0], desired.qd[:, 0], [desired.contact], len(desired) - 1, sc)
    ref = run_phase(plant, ScheduledController(tau, channels, DT), *args)
    got = run_phase_compiled(plant, ScheduledController(tau, channels, DT), *args)
    assert ref.status == got.status == "FALLEN"
    assert 1 < got.q.shape[1] < len(desired)
    assert got.reason == ref.reason
    assert got.q.shape == ref.q.shape
    assert _close(got.q, ref.q) <= TOL


def test_noise_arrays_are_run_phase_draws() -> None:
    sc = PhaseScenario(angle_noise_rad=1e-3, rate_noise_rad_s=2e-3, seed=11)
    nq, nv = phase_noise(sc, 4, 13)
    rng = np.random.default_rng(11)
    for k in range(5):
        np.testing.assert_array_equal(nq[k], 1e-3 * rng.standard_normal(13))
        np.testing.assert_array_equal(nv[k], 2e-3 * rng.standard_normal(13))
    assert phase_noise(PhaseScenario(), 4, 13)[0].shape == (0, 13)


def test_bad_arguments_are_refused(plant, scenario) -> None:
    desired, tau, channels = scenario
    ctrl = ScheduledController(tau, channels, DT)
    q0, v0, contacts = desired.q[:, 0], desired.qd[:, 0], [desired.contact]
    with pytest.raises(sg.errors.ParameterError, match="push"):
        run_phase_compiled(plant, ctrl, q0, v0, contacts, 10, PhaseScenario(push=Push(0.0, (1.0, 0.0))))
    with pytest.raises(sg.errors.ParameterError, match="n_steps"):
        run_phase_compiled(plant, ctrl, q0, v0, contacts, len(desired) + 5)
    with pytest.raises(sg.errors.ParameterError, match="controller"):
        run_reduced_compiled(sg.ReducedModel(plant.body), ctrl, q0[:5], v0[:5], 10)


# --- reduced model ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def reduced_scenario(plant, scenario):  # type: ignore[no-untyped-def]
    desired = scenario[0]
    reduced = sg.ReducedModel(plant.body, stance="right")
    Phi = reduced_angle_map(plant, "right")
    phi, phid, phidd = (np.ascontiguousarray(Phi @ x) for x in (desired.q, desired.qd, desired.qdd))
    tau = np.column_stack([reduced.inverse_dynamics(phi[:, i].copy(), phid[:, i].copy(), phidd[:, i].copy())
                           for i in range(phi.shape[1])])
    return reduced, phi, phid, tau, reduced_single_support_channels(reduced, phi, phid, tau)


def _python_reduced_loop(reduced: sg.ReducedModel, ctrl: ScheduledController, q0: np.ndarray,
                         v0: np.ndarray, n: int, sc: PhaseScenario) -> tuple[np.ndarray, ...]:
    """The same closed loop written plainly: delayed measurement, controller call, one RK4 or
    semi-implicit Euler step of the generated forward dynamics."""
    f = reduced.kernels.forward_dynamics
    p = reduced.parameter_vector
    dt, delay = sc.dt_s, round(sc.sensor_delay_s / sc.dt_s)
    q, v = q0.copy(), v0.copy()
    history = [(q.copy(), v.copy())] * (delay + 1)
    Q, V, U = [], [], []
    for k in range(n + 1):
        history = [*history[1:], (q.copy(), v.copy())]
        u = ctrl(min(k, n - 1), *history[0])
        Q.append(q.copy())
        V.append(v.copy())
        U.append(u)
        if k == n:
            break
        if sc.method == "rk4":
            k1q, k1v = v, f(q, v, u, p)
            k2q, k2v = v + dt / 2 * k1v, f(q + dt / 2 * k1q, v + dt / 2 * k1v, u, p)
            k3q, k3v = v + dt / 2 * k2v, f(q + dt / 2 * k2q, v + dt / 2 * k2v, u, p)
            k4q, k4v = v + dt * k3v, f(q + dt * k3q, v + dt * k3v, u, p)
            q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        else:
            v = v + dt * f(q, v, u, p)
            q = q + dt * v
    return np.array(Q).T, np.array(V).T, np.array(U).T


@pytest.mark.parametrize(("method", "delay"), [("rk4", 0), ("semi_implicit_euler", 0),
                                               ("semi_implicit_euler", 5)])
def test_reduced_model_loop_matches_a_python_loop(reduced_scenario, method, delay) -> None:
    reduced, phi, phid, tau, channels = reduced_scenario
    n = phi.shape[1] - 1
    sc = PhaseScenario(method=method, sensor_delay_s=delay * DT)
    Q, V, U = _python_reduced_loop(reduced, ScheduledController(tau, channels, DT, delay_steps=delay),
                                   phi[:, 0], phid[:, 0], n, sc)
    run = run_reduced_compiled(reduced, ScheduledController(tau, channels, DT, delay_steps=delay),
                               phi[:, 0], phid[:, 0], n, sc)
    assert run.status == "COMPLETED"
    worst = {"q": _close(run.q, Q), "v": _close(run.v, V), "tau": _close(run.tau_Nm, U)}
    track = float(np.abs(run.q - phi).max())
    print(f"\nreduced {method}, delay {delay}: relative differences "
          + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()) + f"; tracking error {track:.1e} rad")
    assert max(worst.values()) <= TOL
    assert track < 5e-3  # it tracks (nominal torques at the steps, not the midpoints: ~1e-3 rad)


def test_stacked_arrays_pad_channels_of_different_widths(reduced_scenario) -> None:
    _, phi, _, tau, channels = reduced_scenario
    arrays = stack_controller(ScheduledController(tau, channels, DT, delay_steps=3))
    assert list(arrays.sizes) == [3, 2]
    assert arrays.output.shape == (2, 3, 5)
    assert arrays.prediction_inputs.shape == (2, phi.shape[1], 9, 9)
    assert not arrays.gains[1, :, 2:].any() and not arrays.gains[1, :, :, 6:].any()
    # The composed predictor of step k is the product of the d one-step models.
    swing, k = channels[1], 100
    A, B = swing.transition, swing.input_matrix
    np.testing.assert_allclose(arrays.prediction[1, k, :6, :6], A[99] @ A[98] @ A[97], rtol=0, atol=1e-14)
    np.testing.assert_allclose(arrays.prediction_inputs[1, k, :6, 3:5], A[99] @ B[98], rtol=0, atol=1e-14)
