"""The landings that bounce, read from a walk record's events (:mod:`sagittal.sim.walk_record`)."""

from __future__ import annotations

import numpy as np
import pytest

from sagittal.sim.contact_walk import TOUCH_STEPS
from sagittal.sim.walk_record import (
    BOUNCE_WINDOW_S,
    CONTACT_NAMES,
    LEG_JOINT_NAMES,
    PHASE_NAMES,
    WalkEvent,
    WalkRecord,
    landing_bounces,
    tracking_by_phase,
)
from sagittal.sim.walk_setup import WalkConfig, run_walk


def test_a_foot_that_lifts_soon_after_its_strike_bounced_and_a_stance_did_not() -> None:
    events = [WalkEvent(0.50, "heel_strike", "left"), WalkEvent(0.505, "phase"),
              WalkEvent(0.58, "toe_off", "right"),  # the other foot: its planned toe off
              WalkEvent(0.98, "heel_strike", "right"), WalkEvent(0.986, "toe_off", "right"),  # a bounce
              WalkEvent(1.04, "heel_strike", "right"),  # it lands again and stays
              WalkEvent(1.08, "toe_off", "left"), WalkEvent(1.60, "toe_off", "right"),
              WalkEvent(2.00, "heel_strike", "left"),
              WalkEvent(2.00 + BOUNCE_WINDOW_S + 1e-3, "toe_off", "left")]  # just past the window
    bounce = {"time_s": 0.98, "side": "right", "lifted_after_s": pytest.approx(0.006)}
    assert landing_bounces(events) == [bounce]
    assert [b["time_s"] for b in landing_bounces(events, window_s=0.06)] == [0.98, 2.00]
    assert landing_bounces([WalkEvent(1.0, "heel_strike", "left")]) == []  # the walk ended on it


def _lifted_soon_after_strikes(record: WalkRecord) -> list[float]:
    """The strikes after which the striking foot was out of contact for TOUCH_STEPS samples in a
    row within the bounce window, from the recorded contact states (not the events, which are
    debounced as long: a push's step shows the leading foot off the floor for one sample)."""
    out = []
    for e in record.events:
        if e.kind != "heel_strike":
            continue
        row = 0 if e.side == "right" else 1
        after = (record.time_s > e.time_s + 1e-9) & (record.time_s <= e.time_s + BOUNCE_WINDOW_S)
        off = (record.contact[row, after] == CONTACT_NAMES.index("none")).astype(int)
        if np.any(np.convolve(off, np.ones(TOUCH_STEPS, dtype=int), mode="valid") == TOUCH_STEPS):
            out.append(float(e.time_s))
    return out


def test_a_pushed_walk_bounces_its_landing_before_it_fails_and_the_default_walk_does_not() -> None:
    """The paper's scenario pushed 3 N·s backward at mid single support fails; its metrics name
    the landings whose foot left the floor again, as its pads read them (measured: the right
    heel's at 1.982 s lifted after 6 ms, and 2 in all). The unpushed walk bounces none."""
    pushed = run_walk(WalkConfig(cycles=3, push_N_s=-3.0, push_time_s=1.25))
    assert pushed.status != "COMPLETED"
    bounced = pushed.metrics["bounced_landings"]
    assert bounced and bounced[0]["time_s"] < pushed.time_s[-1]
    assert [b["time_s"] for b in bounced] == _lifted_soon_after_strikes(pushed)
    walked = run_walk(WalkConfig(cycles=3))
    assert walked.status == "COMPLETED"
    assert walked.metrics["bounced_landings"] == [] == _lifted_soon_after_strikes(walked)


def test_tracking_by_phase_splits_the_squared_error_among_the_phases() -> None:
    """Two phases, constant errors in each: each joint's RMS there is its constant, its share
    its part of the sum; the samples outside the window count nowhere."""
    right, double, left = (PHASE_NAMES.index(n) for n in ("right_support", "double_support", "left_support"))
    phase = np.array([right, right, right, double, double, left])  # the last outside the window
    window = np.array([True, True, True, True, True, False])
    errors = np.zeros((6, 6))
    errors[0] = [1.0, -1.0, 1.0, 3.0, -3.0, 50.0]  # right ankle: 3 × 1 + 2 × 9 = 21
    errors[3, 3:5] = 2.0  # left ankle only in the double support
    by_phase = tracking_by_phase(errors, phase, window)
    assert list(by_phase) == ["right_support", "double_support"]
    right_, double_ = by_phase["right_support"], by_phase["double_support"]
    assert right_["time_share"] == pytest.approx(0.6) and double_["time_share"] == pytest.approx(0.4)
    assert right_["rms_error_deg"]["right_ankle"] == pytest.approx(1.0)
    assert double_["rms_error_deg"]["right_ankle"] == pytest.approx(3.0)
    assert right_["squared_error_share"]["right_ankle"] == pytest.approx(3.0 / 21.0)
    assert double_["squared_error_share"]["right_ankle"] == pytest.approx(18.0 / 21.0)
    assert double_["squared_error_share"]["left_ankle"] == pytest.approx(1.0)
    assert right_["squared_error_share"]["left_knee"] == 0.0  # no error at all: no share


def test_a_walks_phases_partition_its_tracking_error() -> None:
    """On the paper's walk the phases' time shares and each joint's shares sum to 1 and their
    mean squares make up the summary's RMS; the double supports hold more than twice their share
    of the time of the ankles' squared error (measured: 19 % of the time, 47/48 % of it over
    these 3 cycles, 57/56 % over 10)."""
    walked = run_walk(WalkConfig(cycles=3))
    by_phase = walked.metrics["tracking_by_phase_from_cycle_2"]
    rms = walked.metrics["rms_error_deg_from_cycle_2"]
    assert sum(p["time_share"] for p in by_phase.values()) == pytest.approx(1.0)
    for joint in LEG_JOINT_NAMES:
        assert sum(p["squared_error_share"][joint] for p in by_phase.values()) == pytest.approx(1.0)
        mean_square = sum(p["time_share"] * p["rms_error_deg"][joint] ** 2 for p in by_phase.values())
        assert mean_square == pytest.approx(rms[joint] ** 2)
    double = by_phase["double_support"]
    ankles = [double["squared_error_share"][f"{side}_ankle"] for side in ("right", "left")]
    assert min(ankles) > 2 * double["time_share"]
