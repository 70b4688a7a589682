"""The landings that bounce, read from a walk record's events (:mod:`sagittal.sim.walk_record`)."""

from __future__ import annotations

import numpy as np
import pytest

from sagittal.sim.contact_walk import TOUCH_STEPS
from sagittal.sim.walk_record import BOUNCE_WINDOW_S, CONTACT_NAMES, WalkEvent, WalkRecord, landing_bounces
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
