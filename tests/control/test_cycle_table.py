"""The controller's table: the cycle's motion, its nominal torques and their ZOH-consistent reading."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.cycle_table import (
    CycleMotion,
    CycleTable,
    NominalTorques,
    PlannedStart,
    StartMotion,
    torque_rates,
)
from sagittal.control.walk_table import cycle_table


@pytest.fixture(scope="module")
def table() -> CycleTable:
    return cycle_table(sg.FullModel(sg.presets.winter_subject()), 2e-3)


def test_cycle_table_repeats_with_the_stride(table: CycleTable) -> None:
    T, stride = table.motion.period_s, table.motion.stride_m
    for t in (0.0, 0.1234, T - 1e-4, 0.77):
        q, v, _ = table.desired(t)
        q2, v2, _ = table.desired(t + 3 * T)
        np.testing.assert_allclose(q2[1:], q[1:], atol=1e-12)
        np.testing.assert_allclose(q2[0], q[0] + 3 * stride, atol=1e-9)
        np.testing.assert_allclose(v2, v, atol=1e-12)
    # Continuous through the cycle's end (the base x included).
    before, after = table.desired(T - 1e-7)[0], table.desired(T + 1e-7)[0]
    assert np.abs(after - before).max() < 1e-4


def _two_run_table(n: int = 40, h: float = 1e-3):  # type: ignore[no-untyped-def]
    """A synthetic periodic table: single support on samples 0 … n/2 − 1, double support after,
    the torques a different cubic in each (jumping at both run boundaries)."""
    t = np.arange(n) * h
    poly_a = np.polynomial.Polynomial([1.0, 40.0, -300.0, 2e4])
    poly_b = np.polynomial.Polynomial([-2.0, 5.0, 800.0, -1e4])
    half = n // 2
    tau = np.where(t < half * h - 1e-12, poly_a(t), poly_b(t))[None, :] * np.ones((10, 1))
    phase = tuple(["right_support"] * half + ["double_support"] * (n - half))
    zeros = np.zeros((13, n))
    leading = tuple(["right"] * half + ["left"] * (n - half))
    motion = CycleMotion(zeros, zeros, zeros, phase, leading, period_s=n * h, stride_m=0.0)
    rates = torque_rates(tau, [motion.configuration(j) for j in range(n)], h)
    torques = NominalTorques(tau, {}, {"nominal": rates}, np.zeros((13, n)), {})
    return CycleTable(motion, torques), t, poly_a, poly_b


def test_torque_rates_are_one_sided_and_give_the_left_limits_at_a_configuration_change() -> None:
    table, t, poly_a, poly_b = _two_run_table()
    n, half, h = table.motion.samples, table.motion.samples // 2, t[1]
    rate, acc, limits = table.torques.rates["nominal"]
    inside_a, inside_b = np.arange(half), np.arange(half, n)
    for idx, p in ((inside_a, poly_a), (inside_b, poly_b)):  # a cubic: exact from 5 samples of its run
        np.testing.assert_allclose(rate[0, idx], p.deriv()(t[idx]), rtol=1e-8, atol=1e-6)
        np.testing.assert_allclose(acc[0, idx], p.deriv(2)(t[idx]), rtol=1e-7, atol=1e-3)
    # At the double support's first sample: the single support's cubic there, not the sample's own.
    np.testing.assert_allclose(limits[:, 0, half], [poly_a(t[half]), poly_a.deriv()(t[half]),
                                                    poly_a.deriv(2)(t[half])], rtol=1e-7)
    # At the cycle's first sample (the wrap): the double support's cubic one step past its end.
    end = n * h
    np.testing.assert_allclose(limits[:, 0, 0], [poly_b(end), poly_b.deriv()(end), poly_b.deriv(2)(end)],
                               rtol=1e-7)
    # Elsewhere the sample's own.
    np.testing.assert_array_equal(limits[0, :, 5], table.torques.tau[:, 5])
    np.testing.assert_array_equal(limits[1, :, 25], rate[:, 25])


def test_a_step_ending_on_a_contact_event_holds_the_configuration_before_it() -> None:
    table, t, poly_a, poly_b = _two_run_table()
    half, h = table.motion.samples // 2, t[1]
    for j, p in ((half - 1, poly_a), (half, poly_b), (half - 5, poly_a)):
        mid = t[j] + h / 2  # the ZOH-consistent torque of a cubic: τ(t + h/2) − h²/24 τ̈
        expected = p(mid) - h**2 / 24 * p.deriv(2)(mid)
        np.testing.assert_allclose(table.nominal_torque(float(t[j]), hold_s=h)[0], expected, rtol=1e-9)


def test_a_contact_events_first_step_moves_the_velocity_offset() -> None:
    without, t, _, _ = _two_run_table()
    n, half, h = without.motion.samples, without.motion.samples // 2, t[1]
    rng = np.random.default_rng(5)
    jerk, arriving, moved = rng.normal(size=(13, n)), rng.normal(size=13), rng.normal(size=10)
    without = _torques(without, driven_jerk=jerk)
    table = _torques(without, event_offsets={half: (arriving, moved)})
    # On the event's sample: the offset the held torques bring in, and the one-step torque −h/12 D.
    np.testing.assert_allclose(table.velocity_offset(float(t[half]), h), -h**2 / 12 * arriving)
    np.testing.assert_allclose(table.velocity_offset(float(t[half + 1]), h), -h**2 / 12 * jerk[:, half + 1])
    np.testing.assert_allclose(table.nominal_torque(float(t[half]), hold_s=h)
                               - without.nominal_torque(float(t[half]), hold_s=h), -h / 12 * moved)
    for other in (float(t[half + 1]), float(t[half]) + 0.3 * h):
        np.testing.assert_array_equal(table.nominal_torque(other, hold_s=h),
                                      without.nominal_torque(other, hold_s=h))
    # Not while the single-support torques are fed (the event has not happened for the plant).
    rates = {**table.torques.rates, "right_support": table.torques.rates["nominal"]}
    single = _torques(table, single={"right_support": table.torques.tau}, rates=rates)
    np.testing.assert_array_equal(single.nominal_torque(float(t[half]), "right_support", h),
                                  _torques(single, event_offsets={}).nominal_torque(float(t[half]),
                                                                                    "right_support", h))


def _torques(table: CycleTable, **changes: object) -> CycleTable:
    return dataclasses.replace(table, torques=dataclasses.replace(table.torques, **changes))


def test_each_part_is_complete_or_refused() -> None:
    """A table's parts are whole: torques without the rates of each of their tables, a planned
    start whose torques or phases are not on its samples, a cycle without a period are refused."""
    table, _, _, _ = _two_run_table()
    tau = table.torques.tau
    with pytest.raises(sg.errors.ParameterError, match="rates"):
        NominalTorques(tau, {"right_support": tau}, dict(table.torques.rates), table.torques.driven_jerk, {})
    start = StartMotion(0.0, 1e-3, *(np.zeros((13, 5)) for _ in range(3)))
    with pytest.raises(sg.errors.ParameterError, match="tau"):
        PlannedStart(start, np.zeros((10, 4)), ("right_support",) * 5, ("right",) * 5)
    with pytest.raises(sg.errors.ParameterError, match="period_s"):
        CycleMotion(*(np.zeros((13, 4)) for _ in range(3)), ("right_support",) * 4, ("right",) * 4,
                    period_s=0.0, stride_m=0.0)
    with pytest.raises(sg.errors.ParameterError, match="start"):
        table.start_motion()
