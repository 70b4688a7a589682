"""The ideal walk: no disturbance, controller model = plant, impacts off (soft landings).

The issue's criterion: the tracking error stays below 1e-6 rad. Measured (dt = 1 ms, RK4, the
default gait retimed onto the control grid): 2.7e-7 rad on the leg joints and 2.5e-8 rad on the
trunk over 10 cycles (2.7e-7 over the two held here); single support before the first contact
event 3.4e-8 rad. What it took, each step measured on two cycles (largest leg error):

* before: 2.2e-3 rad, events inside control steps and a foot welded where it first came within
  1 µm of the floor;
* the gait's period and contact events on the control grid (``walk_gait``): 1.5e-3 rad;
* a tangential landing decided by the contact force of the step it lands in
  (:mod:`sagittal.sim.walk`), the controller sensing the touch (``TouchSensing``): 1.0e-5 rad;
* at each contact event, the held torques' velocity offset moved to the new configuration's
  in one step (``NominalTorques.event_offsets``), the landing's residual speed stopped by its
  impulse: 2.7e-7 rad (without the offsets, 1.9e-5 rad by the first toe off: the last test).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import sagittal.sim.walk_setup as walk_setup
from sagittal.control.cycle_table import CycleTable
from sagittal.sim.integrator import COP_OFF_SOLE, PULLS, SLIPS, SOLE_IN_FLOOR
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, run_walk, walk_gait

# The sole and support limits off: they guard a plant that differs from the model, and the support
# limit's load floor presses a soft landing whose designed load grows from 0. The walk goes on past
# the samples where its feet leave the friction cone (test_the_ideal_walks_feet_...): this is a
# test of the numerics, the welded contacts carry them.
IDEAL = WalkConfig(disturbances="none", foot="flat", impacts=False, cycles=2, filter_hz=0.0,
                   ankle_limit=False, support_limit=False, on_contact_violation="continue")


@pytest.fixture(scope="module")
def record() -> WalkRecord:
    return run_walk(IDEAL)


def _errors(record: WalkRecord) -> tuple[np.ndarray, np.ndarray]:
    return (np.abs(record.q[3:9] - record.q_desired[3:9]).max(axis=0),
            np.abs(record.q[2] - record.q_desired[2]))


def test_soft_landing_settings() -> None:
    gait = IDEAL.flat_foot_gait
    assert gait.touchdown_speed_m_s == 0.0 and gait.strike_load_share == 0.0
    assert dataclasses.replace(IDEAL, impacts=True).flat_foot_gait.touchdown_speed_m_s > 0.0


def test_the_ideal_walks_feet_leave_the_friction_cone_where_load_transfer_ends(record: WalkRecord) -> None:
    """Tracked exactly, the walk's forces are its desired motion's: the soft landing's designed
    load transfer asks the landing foot for |Fx|/Fy up to 1.22 over its first 12 ms and the
    leaving foot for 0.81 over its last 10 ms, past μ = 0.8. A real foot slips there; the run says
    so (CONTACT_VIOLATED, never COMPLETED). The trailing foot's toe corner goes into the floor in
    pre-swing and early swing (:class:`~sagittal.sim.walk_events.SoleInFloor`: the flat sole
    rolling on its rolling profile's toe arc); nothing else breaks a contact law."""
    assert record.status == "CONTACT_VIOLATED" and "would slip" in record.reason
    flags = record.flags
    assert np.all(flags & PULLS == 0)
    slips = np.flatnonzero((flags & (SLIPS | COP_OFF_SOLE)).any(axis=0))
    assert slips.size > 0
    landings = [e.time_s for e in record.events if e.kind == "heel_strike"]
    lifts = [e.time_s for e in record.events if e.kind == "toe_off"]
    for i in slips:
        t = record.time_s[i]
        near = any(0.0 <= t - x < 0.015 for x in landings) or any(0.0 < x - t <= 0.015 for x in lifts)
        assert near, f"a slip or a CoP off the sole at t = {t:.3f} s, away from any landing or toe off"
    after = []
    for i in np.flatnonzero((flags & SOLE_IN_FLOOR).any(axis=0)):
        t = record.time_s[i]
        lift = min((y for y in lifts if y > min(landings, key=lambda x: abs(x - t)) - 1e-9), default=np.inf)
        after.append(t - lift)
        # From the first pre-swing to early swing (measured: until 57 ms after the toe off: the
        # desired swing clears the rolling profile, not the flat sole's toe corner).
        assert any(x <= t for x in landings) and t - lift < 0.08, f"a sole in the floor at t = {t:.3f} s"
    print(f"toe in the floor until {1e3 * max(after):.0f} ms after its toe off")


def test_the_ideal_walk_tracks_to_a_micro_radian(record: WalkRecord) -> None:
    leg, trunk = _errors(record)
    print(f"largest error: legs {leg.max():.2e} rad, trunk {trunk.max():.2e} rad")
    assert leg.max() < 1e-6
    assert trunk.max() < 1e-7


def test_every_contact_event_falls_on_its_nominal_sample(record: WalkRecord) -> None:
    gait = walk_gait(record.dt_s)
    T = gait.period_s
    strikes = [e for e in record.events if e.kind == "heel_strike"]
    toe_offs = [e for e in record.events if e.kind == "toe_off"]
    assert [e.side for e in strikes] == ["left", "right", "left", "right"]
    assert [e.side for e in toe_offs] == ["right", "left", "right", "left"]
    assert all(e.detail == "tangential" for e in strikes)  # decided by the contact force
    for events, nominal in ((strikes, gait.heel_strike_s), (toe_offs, gait.toe_off_s)):
        for e in events:
            phase = (e.time_s - nominal(e.side)) % T
            assert min(phase, T - phase) < 1e-9, (e, nominal(e.side))


def test_single_support_floor(record: WalkRecord) -> None:
    leg, trunk = _errors(record)
    first = min(e.time_s for e in record.events if e.kind in ("heel_strike", "toe_off", "phase"))
    before = record.time_s < first - 1e-9
    assert before.sum() > 200
    assert leg[before].max() < 1e-7
    assert trunk[before].max() < 1e-8


def _without_event_offsets(table: CycleTable) -> CycleTable:
    return dataclasses.replace(table, torques=dataclasses.replace(table.torques, event_offsets={}))


def test_without_the_event_offsets_a_landing_leaves_micro_radians(monkeypatch: pytest.MonkeyPatch) -> None:
    """The event offsets are what holds the error through the landings (to the first toe off)."""
    scenario, table = walk_setup.WalkScenario, walk_setup.cycle_table
    monkeypatch.setattr(walk_setup, "WalkScenario", lambda **k: scenario(**{**k, "duration_s": 0.36}))
    monkeypatch.setattr(walk_setup, "cycle_table", lambda *a, **k: _without_event_offsets(table(*a, **k)))
    leg, _ = _errors(run_walk(dataclasses.replace(IDEAL, cycles=1)))
    print(f"without the event offsets: {leg.max():.2e} rad")
    assert leg.max() > 2e-6
