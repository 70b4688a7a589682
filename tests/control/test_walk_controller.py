"""The gait-long controller: the cycle table and the four configurations' channels."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.walk_controller import (
    CONFIGURATIONS,
    CycleTable,
    SoleLimits,
    StartMotion,
    TouchSensing,
    WalkController,
    torque_rates,
    walk_channels,
    walk_weights,
)
from sagittal.control.walk_table import cycle_table
from sagittal.inverse.flat_foot_motion import flat_foot_motion
from sagittal.model.contact import constrained_inverse_dynamics
from sagittal.reference.segment_reference import builtin_segment_reference


@pytest.fixture(scope="module")
def setup():  # type: ignore[no-untyped-def]
    model = sg.FullModel(sg.presets.winter_subject())
    table = cycle_table(model, 2e-3)
    return model, table, walk_channels(model, table, sample_time_s=2e-3)


def test_cycle_table_repeats_with_the_stride(setup) -> None:
    _, table, _ = setup
    T = table.period_s
    for t in (0.0, 0.1234, T - 1e-4, 0.77):
        q, v, _ = table.desired(t)
        q2, v2, _ = table.desired(t + 3 * T)
        np.testing.assert_allclose(q2[1:], q[1:], atol=1e-12)
        np.testing.assert_allclose(q2[0], q[0] + 3 * table.stride_m, atol=1e-9)
        np.testing.assert_allclose(v2, v, atol=1e-12)
    # Continuous through the cycle's end (the base x included).
    before, after = table.desired(T - 1e-7)[0], table.desired(T + 1e-7)[0]
    assert np.abs(after - before).max() < 1e-4


def test_every_configuration_has_defined_gains_inside_its_own_phase(setup) -> None:
    _, table, channels = setup
    assert set(channels) == set(CONFIGURATIONS)
    configs = np.array([table.configuration(j) for j in range(table.samples)])
    for name, pair in channels.items():
        inside = configs == name
        for c in pair:
            assert c.gains.shape[0] == table.samples
            assert not c.outside[inside][2:-2].any()  # interior of its own phase: on the schedule
            assert np.all(np.isfinite(c.gains))


def test_zero_error_gives_the_nominal_torque(setup) -> None:
    _, table, channels = setup
    ctrl = WalkController(table, channels, 2e-3)
    for t in (0.05, 0.3, 0.55, 0.8):
        q, v, _ = table.desired(t)
        v = v + table.velocity_offset(t, 2e-3)  # on the ZOH-consistent reference
        tau, tau_nom = ctrl(t, q, v, table.configuration(table.position(t)[0]))
        np.testing.assert_allclose(tau, tau_nom, atol=1e-6 * max(1.0, np.abs(tau_nom).max()))
    with pytest.raises(sg.errors.ParameterError):
        WalkController(table, {"right_support": channels["right_support"]}, 2e-3)


def _start(table, t0: float, samples: int = 200):  # type: ignore[no-untyped-def]
    """A start motion on the table's spacing: the cycle plus smooth offsets that vanish at its end."""
    step = table.period_s / table.samples
    times = t0 + np.arange(samples) * step
    fade = np.cos(0.5 * np.pi * (times - t0) / (times[-1] - t0)) ** 2
    rows = [np.array(x).T for x in zip(*(table.desired(float(t)) for t in times), strict=True)]
    offset = np.random.default_rng(3).normal(0.0, 0.05, (13, 1)) * fade
    return times, rows[0] + offset, rows[1], rows[2], StartMotion.of(times, rows[0] + offset, rows[1],
                                                                     rows[2], table.desired)


def test_start_motion_is_the_start_on_its_samples_and_the_cycle_after(setup) -> None:
    """StartMotion: the desired motion is the start's at its samples, interpolated between, the
    cycle's after its last sample; a delayed measurement's time before it holds the first."""
    _, table, _ = setup
    t0 = 0.25
    times, q, qd, qdd, start = _start(table, t0)
    started = dataclasses.replace(table, start=start)
    for k in (0, 7, 123, times.size - 1):
        got = started.desired(float(times[k]))
        for a, b in zip(got, (q[:, k], qd[:, k], qdd[:, k]), strict=True):
            np.testing.assert_allclose(a, b, atol=1e-12)
    # Between its samples the start's own (q, q̇, q̈) by quintic Hermite: with these smooth
    # offsets, the cycle plus the mean offset to O(Δ² Δq″) (~4e-7 rad here).
    middle = 0.5 * (times[10] + times[11])
    np.testing.assert_allclose(started.desired(middle)[0] - table.desired(middle)[0],
                               0.5 * (start.dq[:, 10] + start.dq[:, 11]), atol=1e-6)
    after = times[-1] + 0.01
    for a, b in zip(started.desired(after), table.desired(after), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-12)
    for a, b in zip(started.desired(t0 - 0.01), (q[:, 0], qd[:, 0], qdd[:, 0]), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-12)
    assert start.duration_s == pytest.approx((times.size - 1) * (times[1] - times[0]))
    with pytest.raises(sg.errors.ParameterError):
        StartMotion(t0, 0.0, start.dq, start.dv, start.da)
    with pytest.raises(sg.errors.ParameterError):
        StartMotion(t0, 1e-3, start.dq, start.dv[:, :5], start.da)


def test_zero_error_along_a_start_gives_the_start_torques(setup) -> None:
    """With a start, zero error against its motion gives its own nominal torques, with the cycle's
    channels and with channels designed along the start (``start_channels``)."""
    model, table, channels = setup
    t0 = 125 * table.period_s / table.samples  # on the cycle's samples: both interpolate alike
    times, *_, start = _start(table, t0, table.samples + 20)  # a whole cycle: every configuration
    torques = np.random.default_rng(0).normal(0.0, 10.0, (10, times.size))
    at = [table.position(float(t))[0] for t in times]
    started = dataclasses.replace(table, start=start, start_torques=torques,
                                  start_phase=tuple(table.phase[i] for i in at),
                                  start_leading=tuple(table.leading[i] for i in at))
    own = walk_channels(model, started.start_table(), sample_time_s=2e-3, grid_points=4)
    for ctrl in (WalkController(started, channels, 2e-3), WalkController(started, channels, 2e-3,
                                                                         start_channels=own)):
        # The nominal torque is read at the hold's midpoint t + dt/2: halfway between samples 10 and 11.
        t = float(times[10] + 0.5 * (times[11] - times[10])) - 0.5 * ctrl.dt_s
        q, v, _ = started.desired(t)
        tau, tau_nom = ctrl(t, q, v, table.configuration(table.position(t)[0]))
        np.testing.assert_allclose(tau_nom, 0.5 * (torques[:, 10] + torques[:, 11]), atol=1e-9)
        np.testing.assert_allclose(tau, tau_nom, atol=1e-6 * max(1.0, np.abs(tau_nom).max()))


def test_sole_limits_bound_the_centre_of_pressure_of_a_flat_foot() -> None:
    """SoleLimits: on a still flat foot, x_c − x_a = (w − τ − h Fx)/Fy against the constrained
    inverse dynamics (2 mm: the foot's inertia is neglected), and its torque range puts the
    centre of pressure at heel + margin and toe − margin."""
    model = sg.FullModel(sg.presets.winter_subject())
    gait = builtin_segment_reference()
    motion = flat_foot_motion(model, gait, np.array([0.2, 0.3, 0.4]))
    limits = SoleLimits.of(model, "right")
    for i in range(3):
        q, v, a = motion.state(i)
        out = constrained_inverse_dynamics(model, q, v, a, list(motion.contacts[i]))
        (fx, fy), cop = out.feet[0].force, out.feet[0].cop_x
        ankle = model.point_positions(q)[model.point_names.index("r_ankle")][0]
        tau = out.tau[2]
        predicted = (limits.weight_moment_Nm - tau - limits.ankle_height_m * fx) / fy
        assert abs(predicted - (cop - ankle)) < 2e-3
        lo, hi = limits.ankle_torque_range(fx, fy, 0.01)
        for torque, edge in ((lo, limits.toe_m - 0.01), (hi, limits.heel_m + 0.01)):
            x = (limits.weight_moment_Nm - torque - limits.ankle_height_m * fx) / fy
            assert abs(x - edge) < 1e-12
    assert limits.ankle_torque_range(10.0, 0.0, 0.01) == (np.inf, -np.inf)


def test_the_shared_integral_carries_across_configuration_switches(setup) -> None:
    """With a constant joint error, the shared integral grows as n h δ, and after a switch the
    new configuration's channels act on it at once (per-configuration integrators start at 0)."""
    _, table, channels = setup
    h = table.period_s / table.samples
    delta = np.zeros(13)
    delta[3:9] = np.radians(0.2)
    shared, separate = (WalkController(table, channels, h, shared_integral=flag) for flag in (True, False))
    t = 0.25
    for k in range(50):
        q, v, _ = table.desired(t + k * h)
        for ctrl in (shared, separate):
            ctrl(t + k * h, q + delta, v, "right_support")
    np.testing.assert_allclose(shared._integral[3:9], 50 * h * delta[3:9], rtol=1e-9)
    t_switch = t + 50 * h
    q, v, _ = table.desired(t_switch)
    fresh = WalkController(table, channels, h)
    tau_fresh = fresh(t_switch, q + delta, v, "double_left_leading")[0]
    tau_separate = separate(t_switch, q + delta, v, "double_left_leading")[0]
    tau_shared = shared(t_switch, q + delta, v, "double_left_leading")[0]
    np.testing.assert_allclose(tau_separate, tau_fresh, atol=1e-9)  # its own integrators: still 0
    assert np.abs(tau_shared - tau_fresh).max() > 1e-3


def test_a_start_designed_with_the_cycles_weights_gets_the_cycles_gains(setup) -> None:
    """A start that is the cycle itself, begun in mid right single support: with the cycle's
    weights (walk_weights) its channels have the cycle's gains where it is in the cycle's
    posture; with its own default weights, whose torque scale is read at its first sample of each
    configuration (mid stance for right support), the stance gains there are not the cycle's."""
    model, table, channels = setup
    step = table.period_s / table.samples
    j0 = 125  # mid right single support
    t0 = j0 * step
    n = table.samples + 100  # every configuration, and the right support again from its start
    times = t0 + np.arange(n) * step
    rows = [np.array(x).T for x in zip(*(table.desired(float(t)) for t in times), strict=True)]
    at = [table.position(float(t))[0] for t in times]
    started = dataclasses.replace(table, start=StartMotion.of(times, *rows, table.desired),
                                  start_torques=table.tau_nominal[:, at],
                                  start_phase=tuple(table.phase[i] for i in at),
                                  start_leading=tuple(table.leading[i] for i in at))
    start = started.start_table()
    weights = walk_weights(model, table, 5.0)
    own, shared = (walk_channels(model, start, w, sample_time_s=2e-3) for w in (None, weights))
    # The start's second right support, on the cycle's samples 60 … 120 (the cycle's own right
    # support, from shortly after its start).
    k = np.array([i for i in range(n) if table.samples <= i + j0 < table.samples + j0 and
                  table.configuration(at[i]) == "right_support"])
    assert k.size > 40

    def stance_gains(chs, ks):  # type: ignore[no-untyped-def]
        return chs["right_support"][0].gains[ks][:, :, :3]  # on the angle errors

    cycle = stance_gains(channels, np.array(at)[k])
    scale = np.abs(cycle).max()
    assert np.abs(stance_gains(shared, k) - cycle).max() < 0.03 * scale  # measured 1 %
    assert np.abs(stance_gains(own, k) - cycle).max() > 0.3 * scale  # measured 84 %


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
    table = CycleTable(n * h, 0.0, zeros, zeros, zeros, tau, phase, leading)
    return table, t, poly_a, poly_b


def test_torque_rates_are_one_sided_and_give_the_left_limits_at_a_configuration_change() -> None:
    table, t, poly_a, poly_b = _two_run_table()
    n, half, h = table.samples, table.samples // 2, t[1]
    rate, acc, limits = torque_rates(table.tau_nominal, [table.configuration(j) for j in range(n)], h)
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
    np.testing.assert_array_equal(limits[0, :, 5], table.tau_nominal[:, 5])
    np.testing.assert_array_equal(limits[1, :, 25], rate[:, 25])


def test_a_step_ending_on_a_contact_event_holds_the_configuration_before_it() -> None:
    table, t, poly_a, poly_b = _two_run_table()
    n, half, h = table.samples, table.samples // 2, t[1]
    configurations = [table.configuration(j) for j in range(n)]
    rates = torque_rates(table.tau_nominal, configurations, h)
    table = dataclasses.replace(table, torque_rates={"nominal": rates})
    for j, p in ((half - 1, poly_a), (half, poly_b), (half - 5, poly_a)):
        mid = t[j] + h / 2  # the ZOH-consistent torque of a cubic: τ(t + h/2) − h²/24 τ̈
        expected = p(mid) - h**2 / 24 * p.deriv(2)(mid)
        np.testing.assert_allclose(table.nominal_torque(float(t[j]), hold_s=h)[0], expected, rtol=1e-9)


def test_a_contact_events_first_step_moves_the_velocity_offset() -> None:
    table, t, _, _ = _two_run_table()
    n, half, h = table.samples, table.samples // 2, t[1]
    rng = np.random.default_rng(5)
    jerk, arriving, moved = rng.normal(size=(13, n)), rng.normal(size=13), rng.normal(size=10)
    table = dataclasses.replace(table, driven_jerk=jerk, event_offsets={half: (arriving, moved)})
    # On the event's sample: the offset the held torques bring in, and the one-step torque −h/12 D.
    np.testing.assert_allclose(table.velocity_offset(float(t[half]), h), -h**2 / 12 * arriving)
    np.testing.assert_allclose(table.velocity_offset(float(t[half + 1]), h), -h**2 / 12 * jerk[:, half + 1])
    without = dataclasses.replace(table, event_offsets=None)
    np.testing.assert_allclose(table.nominal_torque(float(t[half]), hold_s=h)
                               - without.nominal_torque(float(t[half]), hold_s=h), -h / 12 * moved)
    for other in (float(t[half + 1]), float(t[half]) + 0.3 * h):
        np.testing.assert_array_equal(table.nominal_torque(other, hold_s=h),
                                      without.nominal_torque(other, hold_s=h))
    # Not while the single-support torques are fed (the event has not happened for the plant).
    single = dataclasses.replace(table, tau_single={"right_support": table.tau_nominal})
    np.testing.assert_array_equal(single.nominal_torque(float(t[half]), "right_support", h),
                                  dataclasses.replace(single, event_offsets=None).nominal_torque(
                                      float(t[half]), "right_support", h))


def test_touch_sensing_reads_a_sole_on_the_floor(setup) -> None:
    model, table, _ = setup
    touch = TouchSensing(model)
    j = next(j for j in range(table.samples) if table.phase[j] == "double_support")
    q = np.ascontiguousarray(table.q[:, j])
    assert touch.touching(q, "right") and touch.touching(q, "left")
    lifted = q.copy()
    lifted[1] += 2.0 * touch.tolerance_m
    assert not touch.touching(lifted, "right") and not touch.touching(lifted, "left")
