"""The synthesized start from standing as the walk controller's PlannedStart: it joins the cycle
where the start ends, and its torques are the constrained inverse dynamics along it."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.synthesized_table import synthesized_cycle_table, with_synthesized_start
from sagittal.model.contact import FootContact, constrained_forward_dynamics
from sagittal.synthesis.gait_folder import heel_strike_gait
from sagittal.synthesis.start_folder import rolling_start


@pytest.fixture(scope="module")
def tabled():  # type: ignore[no-untyped-def]
    gait = heel_strike_gait()
    model = sg.FullModel(gait.body_for(sg.presets.winter_subject()))
    table, q0 = with_synthesized_start(model, synthesized_cycle_table(model, gait, 1e-3), rolling_start())
    return model, table, q0


def test_starts_at_rest_and_joins_the_cycle_a_step_before_its_right_heel_strike(tabled) -> None:  # type: ignore[no-untyped-def]
    _, table, q0 = tabled
    assert table.start is not None
    start = table.start.motion
    q, v, _ = table.desired_motion.start_states
    np.testing.assert_allclose(q[:, 0], q0, atol=1e-12)  # (the cycle plus the start's offsets)
    assert np.abs(v[:, 0]).max() < 1e-12
    # The join: the cycle's right heel strike k T, within a step after the start's last sample, where
    # the start (moved onto the cycle's footprints) ends on the cycle's state before the strike.
    T, plan = table.motion.period_s, rolling_start()
    join = start.time_s + plan.duration_s
    assert join / T == pytest.approx(round(join / T), abs=1e-9)
    assert 0.0 < join - (start.time_s + start.duration_s) <= start.spacing_s + 1e-12
    moved = plan.q[:, -1] + (q0 - plan.q[:, 0])  # the start's own last point, moved as its first
    # (The table's rates across the strike interpolate its jump; the start's end rates are the
    # gait's before it: tests/synthesis/test_rolling_start.py.)
    np.testing.assert_allclose(moved, table.motion.desired(join - 1e-9)[0], atol=1e-6)
    assert table.start.phase[0] == "double_support" and table.start.phase[-1] == "left_support"


def test_its_torques_drive_its_motion_on_its_contacts(tabled) -> None:  # type: ignore[no-untyped-def]
    """The tabled (q, q̇, q̈) is the constrained forward dynamics of the tabled torques on the start's
    planned feet, and standing they are the plan's few N·m (not the 10⁵ N·m a least-squares answer
    to the coincident feet's unreachable direction gives)."""
    model, table, _ = tabled
    q, v, a = table.desired_motion.start_states
    sides = {"right": sg.conventions.Side.RIGHT, "left": sg.conventions.Side.LEFT}
    for j in range(0, q.shape[1], 97):
        feet = [sides[table.start.leading[j]]]
        if table.start.phase[j] == "double_support":
            feet.append(feet[0].other)
        contacts = [FootContact.at(model, q[:, j], s, "rolling") for s in feet]
        got = constrained_forward_dynamics(model, q[:, j], v[:, j], table.start.tau[:, j], contacts)
        np.testing.assert_allclose(got.acceleration, a[:, j], atol=1e-6 * max(1.0, np.abs(a[:, j]).max()))
    standing = np.array([p == "double_support" for p in table.start.phase]) & (np.arange(q.shape[1]) < 600)
    assert np.abs(table.start.tau[:, standing]).max() < 100.0


def test_a_foot_alone_reads_its_own_torques(tabled) -> None:  # type: ignore[no-untyped-def]
    _, table, _ = tabled
    start = table.start.motion
    t = start.time_s + 100 * start.spacing_s  # standing on both feet
    own = table.nominal_torque(t)
    alone = table.nominal_torque(t, "right_support")
    np.testing.assert_allclose(alone, table.start.single["right_support"][:, 100], atol=1e-9)
    assert np.abs(alone - own).max() > 1.0  # the left leg's share of the weight moves to the right's


def test_a_hold_before_the_start_stands_still_on_the_starts_first_state(tabled) -> None:  # type: ignore[no-untyped-def]
    """``hold_s``: the standing state held, at rest, with the start's first torques, for at least
    ``hold_s`` (whole samples), then the start as without the hold, on the same join."""
    model, table, q0 = tabled
    held, q0_held = with_synthesized_start(model, synthesized_cycle_table(model, heel_strike_gait(), 1e-3),
                                           rolling_start(), hold_s=0.3)
    assert held.start is not None and table.start is not None
    step = table.start.motion.spacing_s
    q, v, a = held.desired_motion.start_states
    q_plain = table.desired_motion.start_states[0]
    n = q.shape[1] - q_plain.shape[1]
    assert 0.3 <= n * step < 0.3 + step
    np.testing.assert_allclose(q0_held, q0, atol=1e-12)
    assert np.abs(q[:, :n + 1] - q0[:, None]).max() < 1e-12  # still until the start's t = 0
    assert np.abs(v[:, :n + 1]).max() < 1e-9 and np.abs(a[:, :n + 1]).max() < 1e-6  # (made consistent)
    assert np.abs(held.start.tau[:, :n + 1] - table.start.tau[:, :1]).max() < 1e-12
    np.testing.assert_allclose(q[:, n:], q_plain, atol=1e-12)  # then the start itself
    np.testing.assert_allclose(held.start.tau[:, n:], table.start.tau, atol=1e-12)
    assert held.start.phase[:n] == (table.start.phase[0],) * n
    end, end_plain = (t.start.motion.time_s + t.start.motion.duration_s for t in (held, table))
    assert end == pytest.approx(end_plain)  # the same join
    assert held.start.motion.time_s == pytest.approx(table.start.motion.time_s - n * step)
