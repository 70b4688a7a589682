"""The closed-loop walk's hybrid mechanics: impacts, landings, lift-offs, falls, the record."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import sagittal as sg
from sagittal.inverse.gait_initiation import GaitInitiation, StartTimes
from sagittal.model.contact import FootContact, constraint_jacobian, lowest_sole_point
from sagittal.model.impact import plastic_impact
from sagittal.model.planar import FullModel
from sagittal.sim.walk import DIVERGED_RATE, WalkScenario, simulate_walk
from sagittal.sim.walk_record import CONTACT_NAMES, PHASE_NAMES
from sagittal.sim.walk_setup import WalkConfig, run_walk, walk_gait
from sagittal.synthesis.start_folder import rolling_start
from tests.support import double_stance_pose, random_state


@pytest.fixture(scope="module")
def plant() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


def test_plastic_impact_stops_the_contacts_and_loses_energy(plant) -> None:
    rng = np.random.default_rng(4)
    q = double_stance_pose(plant)
    contacts = [FootContact.at(plant, q, "right", "rolling"), FootContact.at(plant, q, "left", "rolling")]
    for _ in range(5):
        v = random_state(rng, 13)[1]
        after = plastic_impact(plant, q, v, contacts)
        J = constraint_jacobian(plant, q, contacts)
        assert np.abs(J @ after).max() < 1e-10
        M = plant.mass_matrix(q)
        assert 0.5 * after @ M @ after <= 0.5 * v @ M @ v + 1e-12
        # The velocity change is an impulse through the contacts: M Δq̇ ∈ range(Jᵀ).
        impulse = M @ (after - v)
        residual = impulse - J.T @ np.linalg.lstsq(J.T, impulse, rcond=None)[0]
        assert np.abs(residual).max() < 1e-9 * max(1.0, np.abs(impulse).max())


def test_the_lowest_point_is_the_rolling_contact_or_the_edge(plant) -> None:
    q = double_stance_pose(plant)
    for side in ("right", "left"):
        contact = FootContact.at(plant, q, side, "rolling")
        point, H = lowest_sole_point(plant, q, side)
        assert point[1] == pytest.approx(contact.reference[1], abs=1e-15)
        ankle = plant.point_positions(q)[plant.point_names.index(f"{side[0]}_ankle")]
        assert ankle[0] + H == pytest.approx(contact.reference[0], abs=1e-15)


def test_a_diverging_integration_fails_and_says_so(plant) -> None:
    """Torques no body can follow (1e7 N·m) give rates no body reaches: FAILED, not a fall."""
    q = double_stance_pose(plant)
    contacts = [FootContact.at(plant, q, "right", "rolling")]

    def wild(t, q, v, c, pads):  # type: ignore[no-untyped-def]
        return np.full(10, 1e7), np.zeros(10)

    # The wild torques make the foot pull at once: walked on past that, to the divergence.
    scenario = WalkScenario(duration_s=0.1, stop_on_contact_violation=False)
    record = simulate_walk(plant, wild, q, np.zeros(13), contacts, scenario,
                           lambda t: (q, np.zeros(13), np.zeros(13)), lambda t: 0.0, 6.0, 1.0, "none")
    assert record.status == "FAILED" and "diverged" in record.reason, record.reason
    assert record.events[-1].kind == "fail"
    assert np.abs(record.v).max() <= DIVERGED_RATE  # the diverged state is not recorded


@pytest.mark.parametrize("which", ["welded", "contact"])
def test_an_unheld_body_falls_and_says_so(plant, which: str) -> None:
    """No torques: the body falls on either plant (on the welded one its stance foot goes through
    the floor first, so that run is walked on past it)."""
    q = double_stance_pose(plant)
    contacts = [FootContact.at(plant, q, "right", "rolling")]

    def limp(t, q, v, c, pads):  # type: ignore[no-untyped-def]
        return np.zeros(10), np.zeros(10)

    scenario = WalkScenario(duration_s=3.0, plant=which, stop_on_contact_violation=False)
    record = simulate_walk(plant, limp, q, np.zeros(13), contacts, scenario,
                           lambda t: (q, np.zeros(13), np.zeros(13)), lambda t: 0.0, 6.0, 1.0, "none")
    assert record.status == "FALLEN" and "fell at t" in record.reason
    assert record.events[-1].kind == "fall"
    n = len(record)
    assert n < 3001 and record.q.shape == (13, n) and record.foot_forces_N.shape == (2, 3, n)


@pytest.fixture(scope="module")
def walked():  # type: ignore[no-untyped-def]
    return run_walk(WalkConfig(disturbances="none", cycles=1, controller="computed_torque",
                               on_contact_violation="continue", foot="flat"))


def test_a_computed_torque_walk_steps_with_alternating_heel_strikes(walked) -> None:
    """The computed-torque baseline walks a cycle (measured: 5 heel strikes over 2 cycles) — on
    welded feet, walked on past what no real foot does: the landing foot's centre of pressure
    leaves its sole at its first strike (0.494 s); the run ends CONTACT_VIOLATED."""
    assert walked.status == "CONTACT_VIOLATED" and "a force a real foot cannot carry" in walked.reason, \
        walked.reason
    strikes = [e for e in walked.events if e.kind == "heel_strike"]
    print(f"\ncomputed torque, 1 cycle: {len(strikes)} heel strikes, RMS from the start "
          f"{walked.metrics['rms_error_deg_from_cycle_2']}")
    assert len(strikes) >= 1
    sides = [e.side for e in strikes]
    assert all(a != b for a, b in itertools.pairwise(sides))
    times = [e.time_s for e in walked.events]
    assert times == sorted(times)
    assert set(walked.phase.tolist()) <= set(range(len(PHASE_NAMES)))
    assert set(walked.contact.ravel().tolist()) <= set(range(len(CONTACT_NAMES)))
    # The feet carry the body's weight on average, and the hip moves forward.
    weight = sg.FullModel(walked.body).total_mass_kg * 9.81
    assert 0.8 < walked.foot_forces_N[:, 1].sum(axis=0).mean() / weight < 1.2
    assert walked.q[0, -1] > walked.q[0, 0] + 0.3


def test_same_configuration_same_numbers() -> None:
    config = WalkConfig(disturbances="none", cycles=1, controller="pid", noise_deg=0.1, seed=5, foot="flat")
    a, b = run_walk(config), run_walk(config)
    np.testing.assert_array_equal(a.q, b.q)
    c = run_walk(WalkConfig(disturbances="none", cycles=1, controller="pid", noise_deg=0.1, seed=6,
                            foot="flat"))
    n = min(len(a), len(c))
    assert np.abs(a.q[:, :n] - c.q[:, :n]).max() > 0.0


@pytest.mark.parametrize("field, value", [("duration_s", -1.0), ("dt_s", 0.5), ("method", "euler"),
                                          ("contact_on", 0.0)])
def test_bad_scenario_is_named(field, value) -> None:
    with pytest.raises(sg.errors.ParameterError, match=field):
        WalkScenario(**{field: value})


@pytest.mark.parametrize("disturbed", [False, True])
def test_the_walk_starts_from_standing_and_takes_its_planned_steps(disturbed: bool) -> None:
    """The standing start: both soles on the ground at rest, the weight on the right foot (held
    flat); the planned first steps strike on time and the walk goes on into the cycle — also with
    the paper's disturbances (10 % mass mismatch, 5 ms delay, 0.1° noise), whose delay line once
    compared the standing body with the cycle's motion 5 ms earlier."""
    extra = {"mass_mismatch": 0.1, "sensor_delay_ms": 5.0, "noise_deg": 0.1} if disturbed else {}
    record = run_walk(WalkConfig(disturbances="none", cycles=2, start="standing",  # type: ignore[arg-type]
                                 on_contact_violation="continue", foot="flat", **extra))
    # The first thing no real foot does: the trailing toe goes through the floor in the first
    # pre-swing of the cycle (measured: 1.501 s undisturbed, as in the default walk; 1.497 s
    # disturbed).
    assert record.status == "CONTACT_VIOLATED", record.reason
    assert "toe is" in record.reason and "below the floor" in record.reason, record.reason
    assert record.contact[:, 0].tolist() == [CONTACT_NAMES.index("flat"), 0]
    assert record.body is not None
    model = FullModel(record.body)
    P = model.point_positions(np.ascontiguousarray(record.q[:, 0]))
    for side in "rl":
        for point in ("heel", "toe"):
            assert abs(P[model.point_names.index(f"{side}_{point}"), 1]) < 1e-9
    np.testing.assert_allclose(record.v[:, 0], 0.0, atol=1e-4)  # within a step of rest
    planned = StartTimes.of(walk_gait(record.dt_s), GaitInitiation())
    assert 0.0 <= record.time_s[0] - planned.start < record.dt_s
    strikes = [e for e in record.events if e.kind == "heel_strike"]
    assert [e.side for e in strikes[:3]] == ["left", "right", "left"]
    for strike, when in zip(strikes, (planned.left_strike, planned.right_strike, planned.join), strict=False):
        assert abs(strike.time_s - when) < (0.03 if disturbed else 0.005)  # measured: 22 ms, 1 ms
    errors = np.degrees(np.abs(record.q[3:9] - record.q_desired[3:9]))
    assert errors.max() < (5.0 if disturbed else 1.0)  # measured: 3.5° (at a strike), 0.6°
    assert np.degrees(np.abs(record.q[2])).max() < 1.0


def test_a_step_that_cannot_be_taken_ends_failed_with_aligned_samples(plant) -> None:
    q = double_stance_pose(plant)
    contacts = [FootContact.at(plant, q, "right", "rolling")]

    def controller(t, q, v, c, pads):  # type: ignore[no-untyped-def]
        if t > 0.01:
            raise sg.ContactError("no admissible ground forces for this motion (test)")
        return np.zeros(10), np.zeros(10)

    record = simulate_walk(plant, controller, q, np.zeros(13), contacts, WalkScenario(duration_s=1.0),
                           lambda t: (q, np.zeros(13), np.zeros(13)), lambda t: 0.0, 6.0, 1.0, "test")
    assert record.status == "FAILED" and "no admissible ground forces" in record.reason
    assert record.events[-1].kind == "fail"
    n = len(record)
    assert 5 < n < 20
    assert record.q.shape == (13, n) and record.tau_Nm.shape == (10, n) and record.phase.shape == (n,)


def test_a_foot_leaves_the_ground_in_the_step_its_force_would_pull() -> None:
    """Toe off is an active-set step: the trailing foot whose force would pull at a step's start
    is off the ground in that very step (the step taken again without it), so the record never
    holds a pulling trailing foot (the landing foot's first MIN_STANCE_S excepted)."""
    record = run_walk(WalkConfig(disturbances="none", cycles=1, on_contact_violation="continue", foot="flat"))
    offs = [e for e in record.events if e.kind == "toe_off"]
    assert offs
    for e in offs:
        i = int(np.argmin(np.abs(record.time_s - e.time_s)))
        row = 0 if e.side == "right" else 1
        assert record.contact[row, i] == 0 and record.foot_forces_N[row, 1, i] == 0.0
        assert record.contact[row, i - 1] != 0 and record.foot_forces_N[row, 1, i - 1] >= 0.0


def test_the_walk_starts_from_standing_on_rolling_feet_and_joins_the_gait() -> None:
    """The synthesized start on the two-arc soles (sagittal.synthesis.start), undisturbed: both
    soles on the ground at rest; the left foot lifts, and the two planned steps strike, when the
    plan has them; then the heel-strike gait. (Under the paper's disturbances it does not yet
    walk: the feet lift in turn while standing; the README says why.)"""
    record = run_walk(WalkConfig(disturbances="none", cycles=3, start="standing"))
    assert record.status == "COMPLETED", record.reason
    rolling = CONTACT_NAMES.index("rolling")
    assert record.contact[:, 0].tolist() == [rolling, rolling]
    np.testing.assert_allclose(record.v[:, 0], 0.0, atol=1e-4)  # within a step of rest
    plan, t0 = rolling_start(), record.time_s[0]
    lift = t0 + plan.metadata["phases"][0]["end_s"]
    first, join = t0 + plan.metadata["phases"][1]["end_s"], t0 + plan.duration_s
    lifts = [e for e in record.events if e.kind == "toe_off"]
    strikes = [e for e in record.events if e.kind == "heel_strike"]
    # The left foot leaves while the plan still has 50 N on it: measured 90 ms early.
    assert lifts[0].side == "left" and abs(lifts[0].time_s - lift) < 0.12
    assert [e.side for e in strikes[:2]] == ["left", "right"]
    for strike, when in zip(strikes, (first, join), strict=False):
        assert abs(strike.time_s - when) < 0.02  # measured: 5 and 11 ms early
    errors = np.degrees(np.abs(record.q[3:9] - record.q_desired[3:9]))
    assert errors[:, record.time_s < join - 0.03].max() < 2.0  # measured: 1.1°
    # The join's strike lands 11 ms early and bounces: measured 10.1° at the right ankle (the
    # next right strike, at 3.97 s past these 3 cycles, peaks at 17.2°: README).
    assert errors.max() < 15.0
    assert np.degrees(np.abs(record.q[2] - record.q_desired[2])).max() < 1.0  # measured: 0.50°


def test_a_start_that_cannot_be_planned_names_its_setting() -> None:
    with pytest.raises(sg.errors.ParameterError, match=r"first_step_m = 0\.9"):
        run_walk(WalkConfig(disturbances="none", cycles=1, start="standing", first_step_m=0.9, foot="flat"))
    with pytest.raises(sg.errors.ParameterError, match="start = 'standing'"):
        run_walk(WalkConfig(disturbances="none", cycles=1, start="standing", foot="rolling", gait="winter"))


def test_the_landing_foot_pad_reads_the_impact(monkeypatch: pytest.MonkeyPatch) -> None:
    """With impacts on, the controller's first step after a heel strike sees the landing foot's
    pad loaded (the impact's impulse over the step), not the 0 of the step before it landed."""
    import sagittal.control.walk_controller as wc

    seen: dict[float, np.ndarray] = {}
    call = wc.WalkController.__call__

    def spy(self, t, q, v, configuration, pads=None):  # type: ignore[no-untyped-def]
        seen[round(t, 9)] = np.array(pads, dtype=float)
        return call(self, t, q, v, configuration, pads)

    monkeypatch.setattr(wc.WalkController, "__call__", spy)
    record = run_walk(WalkConfig(disturbances="none", cycles=1, on_contact_violation="continue", foot="flat"))
    weight = record.body.total_mass_kg * 9.81 if record.body is not None else 0.0
    strikes = [e for e in record.events if e.kind == "heel_strike"]
    assert len(strikes) == 2
    for e in strikes:
        pads = seen[round(e.time_s, 9)]
        assert pads[0 if e.side == "right" else 1, 1] > 0.05 * weight, (e, pads)


def test_the_paper_scenario_from_standing_walks_on_a_spread_start_weighed_at_rest(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A start with the feet rolled apart while standing (scripts/data/spread_start, its provenance
    beside it) under the paper's scenario, calibrated: it stands still while the pads weigh it by
    momentum, then lifts, lands and joins the gait on the plan's times. Measured over 10 cycles
    (scripts/standing_start_study.py, noise seed 0): COMPLETED, ankle RMS 0.39/0.38°, knee
    0.17/0.17° from the join's third cycle; of the seeds 1–6 only seed 5 completes, the others
    diverge after the join (README); uncalibrated the right foot leaves while standing; without
    the hold the first strike lands 105 ms late."""
    from pathlib import Path
    from unittest import mock

    from sagittal.control.mass_calibration import REST_WEIGHING_S
    from sagittal.sim import walk_setup
    from sagittal.synthesis.start_folder import load_start

    monkeypatch.setenv("SAGITTAL_SETUP_CACHE", "off")  # not the shipped start's set-up
    plan = load_start(Path(__file__).resolve().parents[2] / "scripts" / "data" / "spread_start")
    with mock.patch.object(walk_setup, "rolling_start", lambda: plan):
        record = run_walk(WalkConfig(start="standing", calibrate_mass=True, cycles=3, engine="python"))
    assert record.status == "COMPLETED", record.reason
    estimate = record.metrics["mass_calibration"]
    assert estimate["estimated_mass_kg"] == pytest.approx(estimate["body_mass_kg"], rel=0.005)
    t0 = record.time_s[0] + REST_WEIGHING_S  # the plan's t = 0, after the hold (to a sample)
    phases = plan.metadata["phases"]
    lift, first, join = (t0 + phases[0]["end_s"], t0 + phases[1]["end_s"], t0 + plan.duration_s)
    events = [(e.kind, e.side, e.time_s) for e in record.events if e.kind in ("toe_off", "heel_strike")]
    assert events[0][:2] == ("toe_off", "left") and abs(events[0][2] - lift) < 0.01  # measured: 1 ms
    assert events[1][:2] == ("heel_strike", "left") and abs(events[1][2] - first) < 0.01  # 0 ms
    strike = next(e for e in events[2:] if e[:2] == ("heel_strike", "right"))
    assert abs(strike[2] - join) < 0.01  # measured: 1 ms early
    errors = np.degrees(np.abs(record.q[3:9] - record.q_desired[3:9]))
    assert errors[:, record.time_s < t0 + 0.1].max() < 1.5  # the hold on the heavy model: 1.12° at its end
    standing = (record.time_s > t0 + 0.1) & (record.time_s < lift)
    assert errors[:, standing].max() < 0.3  # weighed: measured 0.16°
