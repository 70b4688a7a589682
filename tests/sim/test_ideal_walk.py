"""The ideal walk: no disturbance, controller model = plant, impacts off (soft landings).

Measured floors (dt = 1 ms, RK4), which these tests hold:

* single support, before any contact event: 4.7e-8 rad with the ZOH-consistent torque and
  reference of :mod:`sagittal.control.walk_controller` (2.8e-5 rad holding the mean torque);
* through the first soft landing and its double support: 3.2e-4 rad (the landing's first step,
  the configuration switch's latency); the first toe off is then on time (the swing's lift
  acceleration, :class:`~sagittal.inverse.flat_foot_motion.FlatFootGait`), 8.4e-5 rad after
  it. Without the lift the trailing foot's force stayed ≥ 0 past its nominal toe off (it left
  at 0.609 s, nominally 0.6006 s) and the error grew to ~2e-2 rad. Over two cycles the largest
  error is 2.2e-3 rad, in the double support after the right heel strike (not asserted here).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import numpy as np
import pytest

import sagittal.sim.walk_setup as walk_setup
from sagittal.reference.segment_reference import builtin_segment_reference
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, run_walk

# The sole and support limits off: they guard a plant that differs from the model, and the support
# limit's load floor presses a soft landing whose designed load grows from 0 (measured over two
# cycles: largest error 3.2e-2 rad with it, 2.2e-3 without).
IDEAL = WalkConfig(impacts=False, cycles=1, filter_hz=0.0, ankle_limit=False, support_limit=False)


@pytest.fixture(scope="module")
def record(monkeypatch_module: pytest.MonkeyPatch) -> WalkRecord:
    # Up to just past the first toe off (0.60 s on the gait clock): a landing, double support, a toe off.
    scenario = walk_setup.WalkScenario
    monkeypatch_module.setattr(walk_setup, "WalkScenario",
                               lambda **k: scenario(**{**k, "duration_s": 0.40}))
    return run_walk(IDEAL)


@pytest.fixture(scope="module")
def monkeypatch_module() -> Iterator[pytest.MonkeyPatch]:
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def _errors(record: WalkRecord) -> tuple[np.ndarray, np.ndarray]:
    return (np.abs(record.q[3:9] - record.q_desired[3:9]).max(axis=0),
            np.abs(record.q[2] - record.q_desired[2]))


def test_soft_landing_settings() -> None:
    gait = IDEAL.flat_foot_gait
    assert gait.touchdown_speed_m_s == 0.0 and gait.strike_load_share == 0.0
    assert dataclasses.replace(IDEAL, impacts=True).flat_foot_gait.touchdown_speed_m_s > 0.0


def test_ideal_walk_crosses_every_contact_event(record: WalkRecord) -> None:
    assert record.status == "COMPLETED", record.reason
    kinds = {(e.kind, e.side) for e in record.events}
    assert {("heel_strike", "left"), ("toe_off", "right")} <= kinds


def test_single_support_floor(record: WalkRecord) -> None:
    leg, trunk = _errors(record)
    first = min(e.time_s for e in record.events if e.kind in ("heel_strike", "toe_off", "phase"))
    before = record.time_s < first - 1e-9
    assert before.sum() > 200
    assert leg[before].max() < 1e-7
    assert trunk[before].max() < 1e-8


def test_landing_and_double_support(record: WalkRecord) -> None:
    leg, trunk = _errors(record)
    toe_off = min(e.time_s for e in record.events if e.kind == "toe_off")
    window = record.time_s < toe_off - 0.005
    assert leg[window].max() < 5e-4
    assert trunk[window].max() < 5e-5
    assert leg.max() < 1e-3 and trunk.max() < 1e-4
    toe = next(e for e in record.events if e.kind == "toe_off")
    nominal = builtin_segment_reference().toe_off_s(toe.side)
    assert abs(toe.time_s - nominal) < 2e-3  # on time, not held down
