"""The gait-long controller: the cycle table and the four configurations' channels."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.cycle_table import (
    CycleTable,
    DesiredMotion,
    PlannedStart,
    StartMotion,
)
from sagittal.control.walk_controller import (
    CONFIGURATIONS,
    SoleLimits,
    TouchSensing,
    WalkController,
    walk_channels,
    walk_weights,
)
from sagittal.control.walk_table import cycle_table
from sagittal.inverse.flat_foot_motion import flat_foot_motion
from sagittal.model.contact import FootContact, constrained_inverse_dynamics
from sagittal.reference.segment_reference import builtin_segment_reference


@pytest.fixture(scope="module")
def setup():  # type: ignore[no-untyped-def]
    model = sg.FullModel(sg.presets.winter_subject())
    table = cycle_table(model, 2e-3)
    return model, table, walk_channels(model, table.motion, table.torques.tau, sample_time_s=2e-3)


def test_every_configuration_has_defined_gains_inside_its_own_phase(setup) -> None:
    _, table, channels = setup
    assert set(channels) == set(CONFIGURATIONS)
    cycle = table.motion
    configs = np.array([cycle.configuration(j) for j in range(cycle.samples)])
    for name, pair in channels.items():
        inside = configs == name
        for c in pair:
            assert c.gains.shape[0] == cycle.samples
            assert not c.outside[inside][2:-2].any()  # interior of its own phase: on the schedule
            assert np.all(np.isfinite(c.gains))


def test_zero_error_gives_the_nominal_torque(setup) -> None:
    _, table, channels = setup
    ctrl = WalkController(table, channels, 2e-3)
    for t in (0.05, 0.3, 0.55, 0.8):
        q, v, _ = table.desired(t)
        v = v + table.velocity_offset(t, 2e-3)  # on the ZOH-consistent reference
        tau, tau_nom = ctrl(t, q, v, _configuration(table, t))
        np.testing.assert_allclose(tau, tau_nom, atol=1e-6 * max(1.0, np.abs(tau_nom).max()))
    with pytest.raises(sg.errors.ParameterError):
        WalkController(table, {"right_support": channels["right_support"]}, 2e-3)


def _configuration(table: CycleTable, t: float) -> str:
    return table.motion.configuration(table.motion.position(t)[0])


def _with_start(table: CycleTable, start: StartMotion, tau: np.ndarray, at: list[int]) -> CycleTable:
    """The table with a planned start whose phases and leading feet are the cycle's at samples ``at``."""
    cycle = table.motion
    planned = PlannedStart(start, tau, tuple(cycle.phase[i] for i in at), tuple(cycle.leading[i] for i in at))
    return CycleTable(cycle, table.torques, planned)


def _start(table, t0: float, samples: int = 200):  # type: ignore[no-untyped-def]
    """A start motion on the table's spacing: the cycle plus smooth offsets that vanish at its end."""
    step = table.motion.period_s / table.motion.samples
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
    started = DesiredMotion(table.motion, start)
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
    cycle = table.motion
    t0 = 125 * cycle.period_s / cycle.samples  # on the cycle's samples: both interpolate alike
    times, *_, start = _start(table, t0, cycle.samples + 20)  # a whole cycle: every configuration
    torques = np.random.default_rng(0).normal(0.0, 10.0, (10, times.size))
    started = _with_start(table, start, torques, [cycle.position(float(t))[0] for t in times])
    own = walk_channels(model, started.start_motion(), torques, sample_time_s=2e-3, grid_points=4)
    for ctrl in (WalkController(started, channels, 2e-3), WalkController(started, channels, 2e-3,
                                                                         start_channels=own)):
        # The nominal torque is read at the hold's midpoint t + dt/2: halfway between samples 10 and 11.
        t = float(times[10] + 0.5 * (times[11] - times[10])) - 0.5 * ctrl.dt_s
        q, v, _ = started.desired(t)
        tau, tau_nom = ctrl(t, q, v, _configuration(table, t))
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
    h = table.motion.period_s / table.motion.samples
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
    cycle = table.motion
    step = cycle.period_s / cycle.samples
    j0 = 125  # mid right single support
    t0 = j0 * step
    n = cycle.samples + 100  # every configuration, and the right support again from its start
    times = t0 + np.arange(n) * step
    rows = [np.array(x).T for x in zip(*(table.desired(float(t)) for t in times), strict=True)]
    at = [cycle.position(float(t))[0] for t in times]
    tau = table.torques.tau[:, at]
    started = _with_start(table, StartMotion.of(times, *rows, table.desired), tau, at)
    start = started.start_motion()
    weights = walk_weights(model, cycle, table.torques.tau, 5.0)
    own, shared = (walk_channels(model, start, tau, w, sample_time_s=2e-3) for w in (None, weights))
    # The start's second right support, on the cycle's samples 60 … 120 (the cycle's own right
    # support, from shortly after its start).
    k = np.array([i for i in range(n) if cycle.samples <= i + j0 < cycle.samples + j0 and
                  cycle.configuration(at[i]) == "right_support"])
    assert k.size > 40

    def stance_gains(chs, ks):  # type: ignore[no-untyped-def]
        return chs["right_support"][0].gains[ks][:, :, :3]  # on the angle errors

    cycle = stance_gains(channels, np.array(at)[k])
    scale = np.abs(cycle).max()
    assert np.abs(stance_gains(shared, k) - cycle).max() < 0.03 * scale  # measured 1 %
    assert np.abs(stance_gains(own, k) - cycle).max() > 0.3 * scale  # measured 84 %


def test_touch_sensing_reads_a_sole_on_the_floor(setup) -> None:
    model, table, _ = setup
    touch = TouchSensing(model)
    j = next(j for j in range(table.motion.samples) if table.motion.phase[j] == "double_support")
    q = np.ascontiguousarray(table.motion.q[:, j])
    assert touch.touching(q, "right") and touch.touching(q, "left")
    lifted = q.copy()
    lifted[1] += 2.0 * touch.tolerance_m
    assert not touch.touching(lifted, "right") and not touch.touching(lifted, "left")


def _next_double_support(table: CycleTable, t: float) -> tuple[float, str]:
    """The time the motion's next double support begins after t, and its configuration."""
    cycle = table.motion
    step = cycle.period_s / cycle.samples
    i = cycle.position(t)[0]
    n = next(n for n in range(1, cycle.samples) if cycle.configuration((i + n) % cycle.samples).is_double)
    return (i + n) * step, cycle.configuration((i + n) % cycle.samples).value


def test_an_early_landing_sets_the_reference_clock_on_to_the_planned_double_support(setup) -> None:
    _, table, channels = setup
    strike, double = _next_double_support(table, 0.3)
    single = _configuration(table, strike - 0.05)
    ctrl = WalkController(table, channels, 2e-3, phase_reset_s=0.05)
    for t in (strike - 0.05, strike - 0.03):
        q, v, _ = table.desired(t)
        ctrl(t, q, v, single)
    assert ctrl.phase_offset_s == 0.0
    t = strike - 0.028  # the foot lands 28 ms early
    q, v, _ = table.desired(t)
    _, tau_nom = ctrl(t, q, v, double)
    assert ctrl.phase_offset_s == pytest.approx(0.028, abs=1e-9)
    # From then on the table is read at the walk's clock plus the offset: the double support's
    # nominal torques at its first sample.
    np.testing.assert_allclose(tau_nom, table.nominal_torque(strike, double, hold_s=2e-3))
    ctrl.reset()
    assert ctrl.phase_offset_s == 0.0


def test_a_landing_on_time_late_or_beyond_the_window_keeps_the_clock(setup) -> None:
    _, table, channels = setup
    strike, double = _next_double_support(table, 0.3)
    single = _configuration(table, strike - 0.05)
    for landed_at, window in ((strike + 0.004, 0.05), (strike - 0.03, 0.02), (strike - 0.03, 0.0)):
        ctrl = WalkController(table, channels, 2e-3, phase_reset_s=window)
        q, v, _ = table.desired(landed_at - 0.002)
        ctrl(landed_at - 0.002, q, v, single)
        q, v, _ = table.desired(landed_at)
        ctrl(landed_at, q, v, double)
        assert ctrl.phase_offset_s == 0.0
    with pytest.raises(sg.errors.ParameterError, match="phase_reset_s"):
        WalkController(table, channels, 2e-3, phase_reset_s=-0.01)


def test_an_overdue_landing_keeps_the_single_support_extended(setup) -> None:
    """A swing foot not down 20 ms after its planned strike: the single support's last held step's
    nominal torques and gains, and its desired motion extended at that step's rates (zero error
    on the extension gives the nominal torque; the same state read on the clock does not)."""
    _, table, channels = setup
    dt = 2e-3
    strike, _ = _next_double_support(table, 0.3)
    single = _configuration(table, strike - 0.05)
    last = strike - dt  # the single support's last held step
    t = strike + 0.02
    q_e, v_e, _ = table.desired(last)
    v_e = v_e + table.velocity_offset(last, dt)
    q = q_e + (t - last) * v_e
    ctrl = WalkController(table, channels, dt, landing_extension_s=0.05)
    tau, tau_nom = ctrl(t, q, v_e, single)
    np.testing.assert_allclose(tau_nom, table.nominal_torque(last, single, hold_s=dt))
    np.testing.assert_allclose(tau, tau_nom, atol=1e-6 * np.abs(tau_nom).max())
    off = WalkController(table, channels, dt)
    tau_off, tau_nom_off = off(t, q, v_e, single)
    assert np.abs(tau_nom_off - tau_nom).max() > 1.0 and np.abs(tau_off - tau_nom_off).max() > 1.0
    # Beyond the window, or with the foot down, the table is read on the clock.
    for window, configuration in ((0.01, single), (0.05, _configuration(table, t))):
        ctrl = WalkController(table, channels, dt, landing_extension_s=window)
        np.testing.assert_allclose(ctrl(t, q, v_e, configuration)[1],
                                   table.nominal_torque(t, configuration, hold_s=dt))
    with pytest.raises(sg.errors.ParameterError, match="landing_extension_s"):
        WalkController(table, channels, dt, landing_extension_s=float("nan"))


def test_rate_errors_after_a_strike_are_fed_back_impact_invariantly(setup) -> None:
    """Within the window after a planned strike (or a sensed one) a rate change any impulse on
    the feet could make (q̇ + M⁻¹Jᵀ Λ, the plastic impact's own kind) changes no torque; before
    the strike (the landing foot's approach) and after the window, it is answered."""
    from sagittal.conventions import SIDES
    from sagittal.model.contact import constraint_jacobian

    model, table, channels = setup
    dt = 2e-3
    strike, _ = _next_double_support(table, 0.3)
    for t, invariant in ((strike + 0.006, True), (strike - 0.006, False), (strike + 0.1, False)):
        configuration = _configuration(table, t)
        q, v, _ = table.desired(t)
        v = v + table.velocity_offset(t, dt)
        feet = [FootContact.at(model, q, side, "rolling") for side in SIDES]
        J = constraint_jacobian(model, q, feet)
        kick = np.linalg.solve(model.mass_matrix(q), J.T @ np.array([5.0, 40.0, -3.0, 20.0]))
        ctrl = WalkController(table, channels, dt, impact_window_s=0.01, impact_model=model)
        tau = ctrl(t, q, v, configuration)[0]
        ctrl.reset()
        kicked = ctrl(t, q, v + kick, configuration)[0]
        change = float(np.abs(kicked - tau).max())
        assert (change < 1e-6) if invariant else (change > 1.0), (t, change)
    with pytest.raises(sg.errors.ParameterError, match="impact_model"):
        WalkController(table, channels, dt, impact_window_s=0.03)


def test_just_after_a_sensed_strike_dropped_rate_errors_change_no_torque(setup) -> None:
    """impact_rate_errors = "dropped": for the impact window after the switch reads a strike, any
    rate change (not only an impulse's kind) changes no torque, while an angle change does; after
    the window, and with "projected", a rate change is answered."""
    model, table, channels = setup
    dt = 2e-3
    strike, _ = _next_double_support(table, 0.3)
    before, after = _configuration(table, strike - dt), _configuration(table, strike)
    q, v, _ = table.desired(strike + dt)
    nudge = np.zeros_like(v)
    nudge[3:9] = 0.5  # every leg joint's rate, 0.5 rad/s
    bend = np.zeros_like(q)
    bend[3:9] = 0.01

    def answer(mode: str, t: float, dq: np.ndarray, dv: np.ndarray) -> float:
        """How far the torque at t moves when the measurement moves by (dq, dv), the switch having
        read single then double support (a sensed strike) at the planned strike."""
        out = []
        for x, y in ((q, v), (q + dq, v + dv)):
            ctrl = WalkController(table, channels, dt, impact_window_s=0.01, impact_model=model,
                                  impact_rate_errors=mode)
            ctrl(strike - dt, q, v, before)
            ctrl(strike, q, v, after)
            out.append(ctrl(t, x, y, after)[0])
        return float(np.abs(out[1] - out[0]).max())

    assert answer("dropped", strike + dt, 0 * bend, nudge) < 1e-9
    assert answer("dropped", strike + dt, bend, 0 * nudge) > 1.0
    assert answer("dropped", strike + 0.1, 0 * bend, nudge) > 1.0
    assert answer("projected", strike + dt, 0 * bend, nudge) > 1.0
    with pytest.raises(sg.errors.ParameterError, match="impact_rate_errors"):
        WalkController(table, channels, dt, impact_rate_errors="ignored")


def test_a_time_a_rounding_short_of_a_whole_cycle_is_read_at_the_cycles_start() -> None:
    """t = n T lands a rounding below a whole cycle for some n (n = 9, 11, 13, …, 30 of the
    shipped gait's period, 0.9867 s: 29.601 mod T = T − 1.6e-15). The impact window reads it as
    the strike at the cycle's start, not a cycle after it (so did the landing extension, whose
    extension at the wrap read a whole cycle long: an 11 kN·m hip torque, the paper's walk FAILED
    at 29.65 s; it walks 30 cycles now: tests/sim/test_contact_walk.py)."""
    from sagittal.control.walk_controller import _after

    period, step = 0.9867, 1e-3
    wrapped = [n for n in range(1, 200) if (n * period) % period > 0.5 * period]
    assert 30 in wrapped
    for n in range(1, 200):
        assert _after(n * period, 0.0, period, step) < 1e-12
        assert _after(n * period + 0.004, 0.0, period, step) == pytest.approx(0.004, abs=1e-9)
    assert _after(0.5, 0.6, period, step) == pytest.approx(period - 0.1)
