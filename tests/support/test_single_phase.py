"""One support phase of the closed loop: measurement delay and noise, pushes, falls, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.model.contact import constrained_inverse_dynamics
from sagittal.sim.walk_events import Push
from tests.support import standing_on_right_foot
from tests.support.single_phase import PhaseScenario, run_phase


@pytest.fixture(scope="module")
def plant() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


@pytest.fixture(scope="module")
def stance(plant):  # type: ignore[no-untyped-def]
    q, (contact,) = standing_on_right_foot(plant, "flat")
    hold = constrained_inverse_dynamics(plant, q, np.zeros(13), np.zeros(13), [contact]).tau
    return q, contact, hold


class Recorder:
    """Holds the static torques and records what it was shown."""

    def __init__(self, tau):  # type: ignore[no-untyped-def]
        self.tau, self.seen = tau, []

    def __call__(self, k, q, v):  # type: ignore[no-untyped-def]
        self.seen.append(q.copy())
        return self.tau


def test_measurement_is_the_state_delay_steps_ago(plant, stance) -> None:
    q, contact, hold = stance
    rec = Recorder(hold)
    push = Push(0.0, (5.0, 0.0))  # something to see move
    run = run_phase(plant, rec, q, np.zeros(13), [contact], 30,
                    PhaseScenario(sensor_delay_s=0.004, push=push))
    seen = np.array(rec.seen).T
    np.testing.assert_array_equal(seen[:, 4:], run.q[:, :-4])
    np.testing.assert_array_equal(seen[:, :4], np.repeat(q[:, None], 4, axis=1))


def test_noise_is_seeded(plant, stance) -> None:
    q, contact, hold = stance
    runs = []
    for seed in (7, 7, 8):
        rec = Recorder(hold)
        run_phase(plant, rec, q, np.zeros(13), [contact], 10, PhaseScenario(angle_noise_rad=1e-3, seed=seed))
        runs.append(np.array(rec.seen))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert np.abs(runs[0] - runs[2]).max() > 1e-5
    assert 5e-4 < np.std(runs[0] - runs[0].mean(axis=0)) < 2e-3


def test_an_unheld_body_falls_and_the_run_says_when(plant, stance) -> None:
    q, contact, _ = stance
    run = run_phase(plant, lambda k, q, v: np.zeros(10), q, np.zeros(13), [contact], 3000)
    assert run.status == "FALLEN" and "trunk" in run.reason
    assert run.time_s.size < 3001 and run.q.shape == (13, run.time_s.size)
    assert run.flags.shape == (2, run.time_s.size)


def test_held_body_stays_and_forces_carry_the_weight(plant, stance) -> None:
    q, contact, hold = stance
    run = run_phase(plant, Recorder(hold), q, np.zeros(13), [contact], 200)
    assert run.status == "COMPLETED"
    assert np.abs(run.q - q[:, None]).max() < 1e-6
    np.testing.assert_allclose(run.foot_forces[0, 1], plant.total_mass_kg * plant.gravity_m_s2, rtol=1e-6)
    assert np.all(run.foot_forces[1] == 0.0)


@pytest.mark.parametrize("field, value", [("dt_s", 0.0), ("method", "euler"), ("sensor_delay_s", -1.0),
                                          ("angle_noise_rad", float("nan"))])
def test_bad_scenario_is_named(field, value) -> None:
    with pytest.raises(sg.errors.ParameterError, match=field):
        PhaseScenario(**{field: value})
