"""The walk on the honest contact plant: its loop, read-outs, push and statuses."""

from __future__ import annotations

import itertools
from functools import cache

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.tracking import leg_joint_errors
from sagittal.inverse.gait_initiation import standing_pose
from sagittal.model.contact import FootContact
from sagittal.sim.contact_plant import LCP_TOLERANCE
from sagittal.sim.contact_walk import TOUCH_STEPS, FootTouch
from sagittal.sim.walk import WalkScenario, simulate_walk
from sagittal.sim.walk_events import Push
from sagittal.sim.walk_record import CONTACT_NAMES, PHASE_NAMES, WalkRecord
from sagittal.sim.walk_setup import WalkConfig, run_walk


@cache
def _model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


def _stand(duration_s: float, push: Push | None = None, foot: str = "flat") -> WalkRecord:
    """Standing on both feet, every joint held by PD at the standing pose."""
    model = _model()
    assert model.body is not None
    q0 = standing_pose(model.body, 0.0, 0.1)
    ref = q0[3:]
    contacts = [FootContact.at(model, q0, "right", "flat"), FootContact.at(model, q0, "left", "flat")]

    def hold(t, q, v, c, pads):  # type: ignore[no-untyped-def]
        tau = -3000.0 * (q[3:] - ref) - 3.0 * v[3:]  # kd small enough for a foot in the air at 1 ms
        return tau, np.zeros(10)

    scenario = WalkScenario(duration_s=duration_s, plant="contact", foot=foot, push=push)
    return simulate_walk(model, hold, q0, np.zeros(13), contacts, scenario,
                         lambda t: (q0, np.zeros(13), np.zeros(13)), lambda t: 0.0, 6.0, 1.0, "hold")


def _honest(record: WalkRecord, mu: float = 0.8) -> None:
    """Every recorded floor force pushes and lies in the friction cone, to the contact solve's
    tolerance (its LCP residual, LCP_TOLERANCE N·s over a step: a tangential impulse of ~1e-12 N·s
    on a point that carries nothing is Lemke's rounding, measured up to 1.9e-9 N); a foot is
    recorded in contact exactly when it carries a force."""
    F = record.foot_forces_N
    assert F[:, 1].min() >= 0.0
    assert (np.abs(F[:, 0]) <= mu * F[:, 1] * (1 + 1e-9) + LCP_TOLERANCE / record.dt_s).all()
    assert ((record.contact != CONTACT_NAMES.index("none")) == (F[:, 1] > 0.0)).all()
    assert (record.flags == 0).all()


def _tracks(record: WalkRecord, joints_deg: float, trunk_deg: float) -> None:
    """From the second cycle: every ankle's and knee's RMS error within ``joints_deg``, the trunk's
    error within ``trunk_deg`` on every sample [deg]."""
    rms = record.metrics["rms_error_deg_from_cycle_2"]
    for joint in ("ankle", "knee"):
        for side in ("right", "left"):
            assert rms[f"{side}_{joint}"] <= joints_deg, (side, joint, rms)
    later = record.time_s >= record.time_s[0] + record.period_s
    assert np.degrees(np.abs(record.q[2, later] - record.q_desired[2, later])).max() <= trunk_deg


def test_a_held_body_stands_on_the_contact_plant() -> None:
    record = _stand(1.0)
    assert record.status == "COMPLETED", record.reason
    weight = _model().total_mass_kg * _model().gravity_m_s2
    assert record.foot_forces_N[:, 1, -1].sum() == pytest.approx(weight, rel=1e-3)
    assert not [e for e in record.events if e.kind in ("heel_strike", "toe_off")]
    _honest(record)


def test_a_push_is_an_impulse_at_the_hip_and_a_big_one_fells_the_body() -> None:
    small, big = _stand(1.5, Push(0.2, (5.0, 0.0))), _stand(1.5, Push(0.2, (40.0, 0.0)))
    assert small.status == "COMPLETED", small.reason
    assert any(e.kind == "push" for e in small.events)
    # The push is an impulse on the body: over its step the horizontal momentum changes by it
    # plus the floor's friction impulse — exactly, in the step's own mass matrix (the momentum
    # is the row of the hip's x, a translation of the whole body).
    model = _model()
    i = int(np.argmin(np.abs(small.time_s - 0.2)))
    assert small.time_s[i] == pytest.approx(0.2)
    change = model.mass_matrix(small.q[:, i])[0] @ (small.v[:, i + 1] - small.v[:, i])
    floor = small.foot_forces_N[:, 0, i].sum() * small.dt_s
    assert change == pytest.approx(5.0 + floor, abs=1e-7)  # the solves' rounding: 5e-9
    assert big.status == "FALLEN", big.reason
    _honest(small)
    _honest(big)


def test_foot_touch_reads_landings_and_lift_offs_after_their_debounce() -> None:
    touch = FootTouch({s: True for s in sg.conventions.SIDES})
    dt, events = 1e-3, []
    loads = [(500.0, 500.0)] * 3 + [(500.0, 0.0)] * 2 + [(500.0, 400.0)] + [(500.0, 0.0)] * TOUCH_STEPS
    for k, (r, l_) in enumerate(loads):
        events += touch.update(k * dt, np.array([r, l_]), dt)
    assert [(e.kind, e.side) for e in events] == [("toe_off", "left")]  # the 2-step flicker is not one
    assert events[0].time_s == pytest.approx(6 * dt)
    assert not touch.on[sg.conventions.Side.LEFT]


@pytest.fixture(scope="module")
def default_on_contact() -> WalkRecord:
    """The default walk's controller and motion on the contact plant, flat soles, one cycle."""
    return run_walk(WalkConfig(cycles=1, plant="contact", foot="flat", disturbances="none"))


def test_the_default_walk_on_the_contact_plant_is_honest_and_says_how_it_ends(default_on_contact) -> None:
    """The flat-footed walk lands its first foot before it falls or diverges (measured: FAILED at
    0.545 s, its first landing bouncing: the foot off the floor at 0.520 s, down again at 0.528 s):
    whatever happens, no sample has a pulling or slipping-beyond-the-cone force, and the run is
    not COMPLETED."""
    r = default_on_contact
    assert r.status in ("FALLEN", "FAILED"), (r.status, r.reason)
    assert r.time_s[-1] > 0.5
    assert any(e.kind == "heel_strike" for e in r.events)
    _honest(r)
    assert (r.flags == 0).all()


def test_config_and_cli_name_a_bad_plant() -> None:
    with pytest.raises(sg.errors.ParameterError, match="plant"):
        WalkConfig(plant="magnetic")


def test_the_pad_switch_debounces_a_retouch_and_a_bounce() -> None:
    """A trailing toe touching again 5 steps after its lift-off is no landing with a 10-step minimum
    swing; a landed foot bouncing off 3 steps later is no lift-off with a 10-step minimum double
    support. Without them, both switch."""
    from sagittal.conventions import Configuration as C
    from sagittal.conventions import Side
    from sagittal.sim.support_switch import SupportSwitch

    R, L = Side.RIGHT, Side.LEFT

    def run(switch: SupportSwitch, loads: list[tuple[float, float]]) -> list[str]:
        seen = []
        for r, l_ in loads:
            switch.update({R: r, L: l_})
            seen.append(switch.configuration.value)
        return seen

    retouch = [(500.0, 100.0)] + [(500.0, 0.0)] * 5 + [(500.0, 100.0)] * 3
    plain = run(SupportSwitch(C.DOUBLE_RIGHT_LEADING, 50.0, 10.0, 10), retouch)
    held = run(SupportSwitch(C.DOUBLE_RIGHT_LEADING, 50.0, 10.0, 10, min_swing_steps=10), retouch)
    assert plain[-1] == C.DOUBLE_LEFT_LEADING.value  # the re-touch read as a landing
    assert held[1:] == [C.RIGHT_SUPPORT.value] * 8
    bounce = [(500.0, 0.0), (500.0, 300.0)] + [(500.0, 300.0)] * 2 + [(500.0, 0.0)] * 3
    plain = run(SupportSwitch(C.RIGHT_SUPPORT, 50.0, 10.0, 10), bounce)
    held = run(SupportSwitch(C.RIGHT_SUPPORT, 50.0, 10.0, 10, min_double_steps=10), bounce)
    assert plain[-1] == C.RIGHT_SUPPORT.value  # the bounce read as a lift-off
    assert held[1:] == [C.DOUBLE_LEFT_LEADING.value] * 6


@pytest.fixture(scope="module")
def rolling_walk() -> WalkRecord:
    """The rolling walk undisturbed: the heel-strike gait on the contact plant, two-arc soles,
    each single support the whole body's time-varying LQR, two cycles."""
    return run_walk(WalkConfig(cycles=2, plant="contact", foot="rolling", gait="heel_strike",
                               stance_design="time_varying", disturbances="none"))


def test_the_rolling_walk_on_the_contact_plant_completes_and_tracks(rolling_walk) -> None:
    """Measured: COMPLETED, 10 cycles too (``sagittal walk --disturbances none``), RMS ankle
    0.50/0.50°, knee 0.18/0.18° from the second cycle."""
    r = rolling_walk
    assert r.status == "COMPLETED", (r.status, r.reason)
    assert sum(e.kind == "heel_strike" for e in r.events) >= 3
    _honest(r)
    _tracks(r, joints_deg=0.5, trunk_deg=0.5)


def test_the_ellipse_soles_walk_their_heel_strike_gait() -> None:
    """The shipped ellipse gait (its heel's approach bounded, ``GaitProblem.heel_approach_m_s``)
    on the ellipse soles, the rolling walk's other defaults, no disturbance: the strikes
    alternate, the contact is honest and the joints track. Measured over 3 cycles: RMS ankle
    0.52/0.70°, knee 0.13/0.12° from the second cycle, trunk within 0.11°; over 10 cycles
    (``sagittal walk --gait ellipse_heel_strike --disturbances none``) COMPLETED, ankle
    0.51/0.57°. (The paper's scenario does not complete on it: 1.1 s.)"""
    config = WalkConfig(cycles=3, gait="ellipse_heel_strike", disturbances="none")
    assert config.body().right_leg.foot.sole.kind == "ellipse" and config.plant == "contact"
    r = run_walk(config)
    assert r.status == "COMPLETED", (r.status, r.reason)
    strikes = [e.side for e in r.events if e.kind == "heel_strike"]
    assert len(strikes) >= 5 and all(a != b for a, b in itertools.pairwise(strikes))
    _honest(r)
    _tracks(r, joints_deg=1.0, trunk_deg=0.5)


def test_a_late_landing_extended_walks_the_heavier_model_that_falls_without() -> None:
    """A 10 % heavier controller model holds the hip 4 mm high, and the swing foot lands 47 ms
    late. Read on the clock, the double support's reference holds the late foot up and the walk
    falls (measured 2.74 s with the other defaults of the rolling walk; 4.01 s before its impact
    window and unfiltered angles); the single support extended past the planned
    strike (``landing_extension_ms``, default 60) walks on (10 cycles measured: COMPLETED)."""
    settings = dict(cycles=4, disturbances="none", mass_mismatch=0.1)
    extended = run_walk(WalkConfig(**settings))  # type: ignore[arg-type]
    assert extended.status == "COMPLETED", (extended.status, extended.reason)
    _honest(extended)
    on_clock = run_walk(WalkConfig(landing_extension_ms=0.0, **settings))  # type: ignore[arg-type]
    assert on_clock.status == "FALLEN", (on_clock.status, on_clock.reason)


def test_the_support_limit_keeps_the_paper_scenario_on_its_feet() -> None:
    """The paper's scenario: unprojected, the double support's corrections pull a foot that has
    just struck off the floor and the walk is lost (measured: FAILED, diverging at 1.08 s; with
    the 5 ms delay alone and no impact window, FALLEN at 1.89 s); projected onto forces both
    rolling feet can take (``support_limit``, the default) it walks (10 cycles measured:
    COMPLETED)."""
    settings = dict(cycles=3)  # the defaults: the paper's scenario
    limited = run_walk(WalkConfig(**settings))  # type: ignore[arg-type]
    assert limited.status == "COMPLETED", (limited.status, limited.reason)
    _honest(limited)
    free = run_walk(WalkConfig(support_limit=False, **settings))  # type: ignore[arg-type]
    assert free.status in ("FALLEN", "FAILED"), (free.status, free.reason)


def _trailing_ankle_error_in_double_support(record) -> float:  # type: ignore[no-untyped-def]
    """RMS [rad] from the second cycle of each double support's trailing ankle (the leg whose
    single support the double support follows)."""
    errors = leg_joint_errors(record.q, record.q_desired)
    double = PHASE_NAMES.index("double_support")
    before, rows = "", []
    for k, phase in enumerate(record.phase):
        if phase != double:
            before = PHASE_NAMES[phase]
        elif record.time_s[k] >= record.time_s[0] + record.period_s:
            rows.append(errors[0 if before == "right_support" else 3, k])
    return float(np.sqrt(np.mean(np.square(rows))))


def test_the_trailing_leg_designed_as_a_stance_leg_on_its_toe_tracks_its_push_off() -> None:
    """The paper's scenario: a 10 % heavier model pushes off too hard with the trailing foot.
    Designed as a swing leg (``trailing_release = 0``, the default) its ankle's gains are the
    foot's and the error stays; as a stance leg on its toe released to the swing design over 40 %
    of the phase it is corrected. Measured over 3 cycles, the trailing ankle's RMS in double
    support 1.86° against 2.77° (10 cycles from the third: 1.52° against 2.63°)."""
    settings = dict(cycles=3)  # the defaults: the paper's scenario
    released = run_walk(WalkConfig(trailing_release=0.4, **settings))  # type: ignore[arg-type]
    swing = run_walk(WalkConfig(**settings))  # type: ignore[arg-type]
    for r in (released, swing):
        assert r.status == "COMPLETED", (r.status, r.reason)
    errors = [_trailing_ankle_error_in_double_support(r) for r in (released, swing)]
    assert errors[0] < 0.8 * errors[1], np.degrees(errors)


def test_the_paper_scenario_walks_thirty_cycles_through_the_cycles_wrap() -> None:
    """Under the heavier model the right foot lands late, so the landing extension is on when the
    cycle wraps (the right strike opens it). At t = 30 T the clock reads a rounding short of the
    whole cycle, and the extension was taken a cycle long: an 11 kN·m hip torque, FAILED at
    29.65 s (both engines, noise seeds 0 and 1). It walks its 30 cycles."""
    r = run_walk(WalkConfig(cycles=30))
    assert r.status == "COMPLETED", (r.status, r.reason)
    assert np.abs(r.tau_Nm).max() < 1e3
    _honest(r)


def test_the_default_walk_is_the_paper_scenario_on_rolling_feet_and_completes_its_ten_cycles() -> None:
    """The default walk (``sagittal walk``): the arms unmodelled, 10 % mass mismatch, 5 ms delay,
    0.1° noise, from mid single support: COMPLETED and honest on every sample. Measured: ankle
    1.37/1.40°, knee 0.43/0.43° RMS from cycle 2 (the paper's 0.5° is not reached: the error is
    the mismatch's torque bias, mostly in the double supports), COMPLETED for noise seeds 0–29."""
    r = run_walk(WalkConfig())
    assert r.metrics["disturbances"] == {**r.metrics["disturbances"], "name": "paper", "mass_mismatch": 0.1,
                                         "sensor_delay_ms": 5.0, "noise_deg": 0.1, "arms": "unmodelled"}
    assert r.status == "COMPLETED", (r.status, r.reason)
    _honest(r)
    rms = r.metrics["rms_error_deg_from_cycle_2"]
    assert max(rms.values()) <= 2.5, rms
