"""The planned start from standing: it starts at rest, keeps its ZMP on the soles, joins the cycle."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.walk_table import cycle_motion, walk_gait
from sagittal.inverse.flat_foot_motion import FlatFootGait
from sagittal.inverse.gait_initiation import GaitInitiation, StartTimes, initiation_motion, standing_pose
from sagittal.inverse.inverse_plant import full_inverse_plant

GAIT = walk_gait(2e-3)  # the gait of the 2 ms tables below: the walks' retimed onto their grid
MODEL = sg.FullModel(sg.presets.winter_subject())


@pytest.fixture(scope="module")
def planned():  # type: ignore[no-untyped-def]
    table = cycle_motion(MODEL, 2e-3)
    events = StartTimes.of(GAIT, GaitInitiation())
    # On the table's samples to its last before the join (as the walk plans it), from the start.
    step = table.period_s / table.samples
    grid = np.arange(math.ceil(events.start / step), math.floor(events.join / step - 1e-9) + 1) * step
    times = np.concatenate([[events.start], grid])
    motion = initiation_motion(MODEL, GAIT, table.desired, table.stride_m, times, join_s=grid[-1])
    return table, events, motion


def _ankle_x(q: np.ndarray, side: str) -> np.ndarray:
    names = MODEL.point_names
    return np.array([MODEL.point_positions(np.ascontiguousarray(q[:, i]))[names.index(f"{side[0]}_ankle")]
                     for i in range(q.shape[1])])


def test_the_events_are_in_order_and_on_the_cycle_clock() -> None:
    e = StartTimes.of(GAIT, GaitInitiation())
    times = [e.start, e.left_lift, e.left_strike, e.right_toe_off, e.right_strike, e.left_toe_off, e.join]
    assert all(a < b for a, b in itertools.pairwise(times))
    assert e.start >= 0.0
    T = GAIT.period_s
    assert math.fmod(e.left_strike, T) == pytest.approx(GAIT.heel_strike_s("left"))
    assert math.fmod(e.right_strike + 1e-9, T) == pytest.approx(0.0, abs=1e-8)
    assert e.join - e.left_strike == pytest.approx(T)


def test_it_starts_standing_at_rest(planned) -> None:  # type: ignore[no-untyped-def]
    _, events, motion = planned
    knee = FlatFootGait().min_knee_flexion_rad
    x0 = float(motion.q[0, 0])
    np.testing.assert_allclose(motion.q[:, 0], standing_pose(MODEL.body, x0, knee), atol=1e-12)
    np.testing.assert_allclose(motion.qd[:, 0], 0.0, atol=1e-9)
    np.testing.assert_allclose(motion.qdd[:2, 0], 0.0, atol=1e-9)
    assert motion.time_s[0] == pytest.approx(events.start)
    # Both soles on the ground side by side, the ankle under the hip.
    for side in ("right", "left"):
        ankle = _ankle_x(motion.q[:, :1], side)[0]
        np.testing.assert_allclose(ankle, [x0, MODEL.body.leg(side).foot.ankle_height_m], atol=1e-12)


def test_it_joins_the_cycle(planned) -> None:  # type: ignore[no-untyped-def]
    """At its last samples the start is the cycle's motion; from their strikes the feet stand on
    the cycle's footprints."""
    table, events, motion = planned
    for k in (-1, -2):
        q, v, _ = table.desired(float(motion.time_s[k]))
        np.testing.assert_allclose(motion.q[:, k], q, atol=2e-5)
        np.testing.assert_allclose(motion.qd[:, k], v, atol=5e-3)  # the table interpolates across the strike
    t = motion.time_s
    after = (t > events.right_strike + 0.01) & (t < events.left_toe_off)
    cycle_q = np.array([table.desired(float(x))[0] for x in t[after]]).T
    for side in ("right", "left"):
        np.testing.assert_allclose(_ankle_x(motion.q[:, after], side), _ankle_x(cycle_q, side), atol=1e-6)


def test_the_right_foot_stands_still_until_the_first_strike(planned) -> None:  # type: ignore[no-untyped-def]
    _, events, motion = planned
    first = motion.time_s < events.left_strike
    ankle = _ankle_x(motion.q[:, first], "right")
    np.testing.assert_allclose(ankle - ankle[0], 0.0, atol=1e-9)
    # The right foot flat: its angle (trunk + hip + knee + ankle) zero.
    np.testing.assert_allclose(motion.q[2:6, first].sum(axis=0), 0.0, atol=1e-9)


def test_rates_and_accelerations_are_the_derivatives(planned) -> None:  # type: ignore[no-untyped-def]
    """Central differences at a few times of the first stance, where every curve is the plan's own
    (the plan is deterministic: a second call gives the same motion at other times)."""
    table, events, motion = planned
    delta = 1e-5
    centres = np.linspace(events.start + 0.05, events.left_strike - 0.02, 5)
    times = np.sort(np.concatenate([centres - delta, centres, centres + delta]))
    m = initiation_motion(MODEL, GAIT, table.desired, table.stride_m, times, join_s=float(motion.time_s[-1]))
    for k in range(1, times.size, 3):
        np.testing.assert_allclose((m.q[:, k + 1] - m.q[:, k - 1]) / (2 * delta), m.qd[:, k], atol=1e-6)
        np.testing.assert_allclose((m.qd[:, k + 1] - m.qd[:, k - 1]) / (2 * delta), m.qdd[:, k], atol=1e-4)


def test_the_inverse_plant_puts_the_centre_of_pressure_on_the_soles(planned) -> None:  # type: ignore[no-untyped-def]
    """Independently of the plan's ZMP: the constrained inverse dynamics with the start's contacts
    and designed load share press each foot on its sole and never pull, and the force-weighted
    centre of pressure is the planned ZMP."""
    _, events, motion = planned
    plant = full_inverse_plant(MODEL, motion, foot_model="rolling", load_share=True)
    t = motion.time_s
    settled = np.ones(t.size, dtype=bool)
    for s in (events.left_strike, events.right_strike):  # the support steps at a strike
        settled &= ~((t >= s) & (t < s + 0.011))
    fy = plant.foot_force_N[:, 1]
    assert fy[:, settled].min() > -1e-6
    total = fy.sum(axis=0)
    cop = np.nansum(np.where(fy > 0, fy * np.nan_to_num(plant.cop_x_m), 0.0), axis=0) / total
    np.testing.assert_allclose(cop[settled], motion.zmp_reference_x_m[settled], atol=1e-6)
    foot = MODEL.body.right_leg.foot
    for i in np.flatnonzero(settled):
        for c in motion.contacts[i]:
            if c.kind == "flat":
                x = plant.cop_x_m[0 if c.side == "right" else 1, i]
                assert c.reference[0] - foot.heel_m <= x <= c.reference[0] + foot.toe_m


def test_an_unplannable_start_is_refused_naming_its_setting() -> None:
    table, gait = cycle_motion(MODEL, 5e-3), walk_gait(5e-3)
    settings = GaitInitiation(first_stance_s=0.3, first_swing_s=0.25, step_m=0.6)
    events = StartTimes.of(gait, settings)
    times = np.linspace(events.start, events.join, 50)
    with pytest.raises(sg.errors.ParameterError, match=r"first_stance_s|step_m"):
        initiation_motion(MODEL, gait, table.desired, table.stride_m, times, settings=settings)
    with pytest.raises(sg.errors.ParameterError, match="times"):
        initiation_motion(MODEL, gait, table.desired, table.stride_m, times + 1.0)


@pytest.mark.parametrize(("field", "value"), [("first_stance_s", 0.0), ("step_m", -0.1),
                                              ("margin_m", math.nan), ("first_swing_s", 2.0)])
def test_settings_are_checked(field: str, value: float) -> None:
    with pytest.raises(sg.errors.ParameterError, match=field):
        GaitInitiation(**{field: value})
