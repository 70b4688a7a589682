"""The honest contact plant: the contact laws hold at every step, and the simple cases are exact.

MuJoCo cross-checks of the same plant are in ``test_contact_plant_mujoco.py``.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import sagittal as sg
from sagittal.errors import ParameterError
from sagittal.inverse.gait_initiation import standing_pose
from sagittal.model.kernels import full as kernels
from sagittal.model.soles import sole_geometry
from sagittal.sim.contact_plant import ContactPlant, FloorContact, simulate_contact
from sagittal.sim.integrator import FORCE_ROUNDING_N

_POINT = {name: i for i, name in enumerate(kernels.POINT_NAMES)}
DT = 5e-4


@cache
def _model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


def _standing() -> np.ndarray:
    body = _model().body
    assert body is not None
    return standing_pose(body, 0.0, 0.1)


def _pd(kp: float = 3000.0, kd: float = 10.0):  # type: ignore[no-untyped-def]
    ref = _standing()[3:]
    return lambda t, q, v: -kp * (q[3:] - ref) - kd * v[3:]


def _shove(seed: int):  # type: ignore[no-untyped-def]
    """Random horizontal and vertical shoves on the hip, changing every 50 ms."""
    model = _model()
    forces = np.random.default_rng(seed).uniform([-250.0, -300.0], [250.0, 300.0], size=(100, 2))
    return lambda t, q, v: forces[int(t / 0.05) % 100] @ model.point_jacobians(q)[_POINT["hip"]]


@pytest.mark.parametrize("sole, mu", [("flat", 0.8), ("flat", 0.2), ("rolling", 0.8), ("rolling", 0.2)])
def test_every_step_obeys_the_contact_laws(sole: str, mu: float) -> None:
    """Under random shoves (tipping, sliding, lifting): no pull, inside the cone, the centre of
    pressure on the sole."""
    model = _model()
    plant = ContactPlant(model, FloorContact(sole=sole, friction_coefficient=mu), dt=DT)  # type: ignore[arg-type]
    run = simulate_contact(plant, _standing(), np.zeros(13), 1.5, _pd(), _shove(int(mu * 10)))
    assert run.solved
    fx, fy = run.forces[..., 0], run.forces[..., 1]
    assert fy.min() >= 0.0
    # Within the project's rounding of forces (integrator.FORCE_ROUNDING_N).
    assert np.all(np.abs(fx) <= mu * fy + FORCE_ROUNDING_N)
    sliding = np.abs(fx) > 0.999 * mu * fy + 1e-6
    # A foot reported sliding is on the cone's edge; one inside it sticks.
    assert np.all(np.abs(fx[run.slip > 1e-9]) >= mu * fy[run.slip > 1e-9] * (1 - 1e-6) - 1e-6)
    assert np.all(run.slip[np.abs(fx) < 0.99 * mu * fy] == 0.0)
    print(f"{sole} μ = {mu}: {sliding.mean():.1%} of foot-steps slide, {(fy == 0).mean():.1%} in the air")
    if mu < 0.5:
        assert sliding.any(), "the shoves are strong enough to slide the feet"
    body = model.body
    assert body is not None
    # The forces of sample i act over the step from sample i − 1, whose points they are at.
    start = np.roll(run.q, 1, axis=0)
    for f, side in enumerate(("right", "left")):
        foot = body.leg(side).foot
        loaded = fy[:, f] > 0
        P = np.array([model.point_positions(q) for q in start[loaded]])
        ankle, cop = P[:, _POINT[f"{side[0]}_ankle"]], run.cop[loaded, f]
        if sole == "flat":
            heel, toe = P[:, _POINT[f"{side[0]}_heel"], 0], P[:, _POINT[f"{side[0]}_toe"], 0]
            lo, hi = np.minimum(heel, toe), np.maximum(heel, toe)
            assert np.all((cop >= lo - 1e-12) & (cop <= hi + 1e-12))
        else:
            # On the sole: the contact point, in the foot frame, between heel and toe.
            q = start[loaded]
            theta = q[:, 2] + q[:, 3 * f + 3] + q[:, 3 * f + 4] + q[:, 3 * f + 5]
            d = cop - ankle[:, 0]
            dy = -np.array([sole_geometry(foot).support(t)[0] for t in theta])
            forward = np.cos(theta) * d + np.sin(theta) * dy
            assert np.all((forward >= -foot.heel_m - 1e-9) & (forward <= foot.toe_m + 1e-9))


@pytest.mark.parametrize("sole", ["flat", "rolling"])
def test_the_steps_workspace_carries_nothing_from_one_step_to_the_next(sole: str) -> None:
    """Every entry of a :class:`ContactWork` is written before it is read: along a shoved run
    (tipping, sliding, lifting), each step from a workspace filled with NaN is the same bits as the
    run's own (one workspace, reused)."""
    model = _model()
    plant = ContactPlant(model, FloorContact(sole=sole, friction_coefficient=0.2), dt=DT)  # type: ignore[arg-type]
    torques, shove = _pd(), _shove(2)
    run = simulate_contact(plant, _standing(), np.zeros(13), 0.5, torques, shove)
    assert run.solved and (run.forces[:, :, 1] == 0.0).any() and (run.forces[:, :, 1] > 0.0).any()
    for i in range(len(run.t) - 1):
        plant._work.floats[:] = np.nan
        plant._work.ints[:] = -(2**62)
        t, q, v = run.t[i], run.q[i], run.v[i]
        step = plant.step(q, v, torques(t, q, v), shove(t, q, v))
        assert np.array_equal(step.q, run.q[i + 1]) and np.array_equal(step.v, run.v[i + 1]), t
        assert np.array_equal(step.forces, run.forces[i + 1]), t
        assert np.array_equal(step.cop, run.cop[i + 1], equal_nan=True), t
        assert np.array_equal(step.slip, run.slip[i + 1]), t


def test_without_contact_the_step_is_semi_implicit_euler_of_the_free_dynamics() -> None:
    model = _model()
    plant = ContactPlant(model, FloorContact(floor_height_m=-1.0), dt=1e-3)
    rng = np.random.default_rng(0)
    q, v, tau = _standing(), rng.normal(size=13) * 0.3, rng.normal(size=10) * 5.0
    step = plant.step(q, v, tau)
    v1 = v + 1e-3 * model.forward_dynamics(q, v, tau)
    np.testing.assert_allclose(step.v, v1, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(step.q, q + 1e-3 * v1, rtol=1e-12, atol=1e-14)
    assert np.all(step.forces == 0.0) and np.all(np.isnan(step.cop))


def test_a_held_body_stands_on_its_weight() -> None:
    model = _model()
    plant = ContactPlant(model, FloorContact(sole="flat"), dt=1e-3)
    run = simulate_contact(plant, _standing(), np.zeros(13), 2.0, _pd(kd=5.0))
    weight = model.total_mass_kg * model.gravity_m_s2
    assert run.forces[-1, :, 1].sum() == pytest.approx(weight, rel=1e-4)
    # The held segments keep a small oscillation (|q̇| ~ 5e-3 rad/s), whose forces are these.
    assert abs(run.forces[-1, :, 0].sum()) < 5e-3 * weight
    assert np.abs(run.v[-1]).max() < 0.02


@pytest.mark.parametrize("sole", ["flat", "rolling"])
def test_a_landing_is_plastic(sole: str) -> None:
    """Dropped from 5 cm: the soles stop on the floor in the step they reach it, and stay."""
    model = _model()
    q0 = _standing()
    q0[1] += 0.05
    plant = ContactPlant(model, FloorContact(sole=sole), dt=DT)  # type: ignore[arg-type]
    run = simulate_contact(plant, q0, np.zeros(13), 0.3, _pd())
    loaded = run.forces[:, :, 1].sum(axis=1) > 0
    first = int(np.argmax(loaded))
    assert run.t[first] == pytest.approx(np.sqrt(2 * 0.05 / model.gravity_m_s2), abs=2 * DT)
    # The step that closes the gap lands the sole on the floor; the next one starts at rest.
    q, v = run.q[first + 1], run.v[first + 1]
    J = model.point_jacobians(q)
    if sole == "flat":
        speeds = [J[_POINT[p], 1] @ v for p in ("r_heel", "r_toe")]
    else:
        body = model.body
        assert body is not None
        theta, omega = q[2:6].sum(), v[2:6].sum()
        dh = sole_geometry(body.right_leg.foot).support(theta)[1]
        speeds = [J[_POINT["r_ankle"], 1] @ v - dh * omega]  # the lowest point's
    assert np.all(np.abs(speeds) < 0.01), "the approach speed (≈ 1 m/s) is gone"
    assert np.all(loaded[first:]), "no bounce"
    assert run.q[first:, 1].min() > q0[1] - 0.05 - 0.01


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ParameterError, match="sole"):
        FloorContact(sole="round")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="friction_coefficient"):
        FloorContact(friction_coefficient=-0.1)
    with pytest.raises(ParameterError, match="dt"):
        ContactPlant(_model(), dt=0.0)


def test_a_diverged_state_stops_the_run_with_its_status() -> None:
    """A torque law that explodes (NaN) ends the run ``not_finite``, never completed."""
    model = _model()
    plant = ContactPlant(model, FloorContact(sole="flat"), dt=1e-3)

    def exploding(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.full(10, np.nan if t >= 0.01 else 0.0)

    run = simulate_contact(plant, _standing(), np.zeros(13), 0.1, exploding)
    assert run.status == "not_finite" and not run.solved
    assert run.t[-1] == pytest.approx(0.01)
    assert np.all(np.isfinite(run.q))
