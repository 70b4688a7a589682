"""The whole body's finite-horizon LQR over a rolling single support."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import sagittal as sg
from sagittal.control.synthesized_table import synthesized_cycle_table
from sagittal.control.time_varying import finite_horizon_gains, phase_samples, time_varying_stance_channel
from sagittal.synthesis.gait_folder import heel_strike_gait

_DEG = np.pi / 180.0


def test_the_recursion_from_the_stationary_cost_keeps_the_stationary_gains() -> None:
    rng = np.random.default_rng(3)
    A = np.eye(4) + 0.01 * rng.standard_normal((4, 4))
    A[0, 1] = 0.01  # an unstable, reachable pair
    B = 0.01 * rng.standard_normal((4, 2))
    Q, R = np.eye(4), 0.1 * np.eye(2)
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    K_inf = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    K = finite_horizon_gains(np.broadcast_to(A, (50, 4, 4)), np.broadcast_to(B, (50, 4, 2)), Q, R, P)
    np.testing.assert_allclose(K, np.broadcast_to(K_inf, K.shape), rtol=1e-8, atol=1e-10)
    # From no terminal cost, the gains far from the end approach the stationary ones.
    K0 = finite_horizon_gains(np.broadcast_to(A, (3000, 4, 4)), np.broadcast_to(B, (3000, 4, 2)), Q, R,
                              np.zeros((4, 4)))
    np.testing.assert_allclose(K0[0], K_inf, rtol=1e-6, atol=1e-8)
    assert np.abs(K0[-1]).max() == 0.0  # the last step has nothing left to pay for


def test_phase_samples_are_in_time_order_across_the_cycle_end() -> None:
    mask = np.zeros(10, dtype=bool)
    mask[[8, 9, 0, 1, 2]] = True
    np.testing.assert_array_equal(phase_samples(mask), [8, 9, 0, 1, 2])
    mask[5] = True
    with pytest.raises(sg.errors.ParameterError, match="one run"):
        phase_samples(mask)


@pytest.fixture(scope="module")
def single_support():  # type: ignore[no-untyped-def]
    gait = heel_strike_gait()
    model = sg.FullModel(gait.body_for(sg.presets.winter_subject()))
    table = synthesized_cycle_table(model, gait, 1e-3)
    motion = table.motion
    mask = np.array([motion.configuration(j).value == "right_support" for j in range(motion.samples)])
    return model, table, mask, time_varying_stance_channel(model, motion, table.torques.tau, "right", mask)


def test_the_channel_drives_the_trunk_and_every_joint_by_their_torques(single_support) -> None:  # type: ignore[no-untyped-def]
    _, _, mask, channel = single_support
    m = channel.output.shape[0]
    assert m == 11 and channel.torque_map.shape == (10, 10)  # trunk + 10 joints; all torques
    assert channel.output[0, 2] == 1.0  # the trunk first
    inside = np.flatnonzero(mask)
    assert np.all(np.abs(channel.gains[inside, :, :2 * m]).max(axis=(1, 2)) > 0.0)
    assert np.all(channel.gains[:, :, 2 * m] == 0.0)  # no trunk integrator


def test_a_trunk_error_dies_out_over_the_single_support_in_the_design_model(single_support) -> None:  # type: ignore[no-untyped-def]
    _, _, mask, channel = single_support
    m = channel.output.shape[0]
    samples = phase_samples(mask)
    x = np.zeros(2 * m)
    x[0] = 0.5 * _DEG
    for k in samples:
        A, B = channel.transition[k][:2 * m, :2 * m], channel.input_matrix[k][:2 * m]
        x = (A - B @ channel.gains[k][:, :2 * m]) @ x
    # Measured: 0.14° of the 0.5° left at the landing (a design holding the trunk keeps it all;
    # on the plant it grows: the module docstring).
    # The joints take it up (measured: the right hip 1.06°, the others less), and stay bounded.
    assert abs(x[0]) < 0.5 * 0.5 * _DEG
    assert np.abs(x[1:m]).max() < 1.5 * _DEG


def test_bad_settings_are_refused(single_support) -> None:  # type: ignore[no-untyped-def]
    model, table, mask, _ = single_support
    for kwargs, field in (({"stance": "middle"}, "stance"), ({"trunk_weight": 0.0}, "trunk_weight"),
                          ({"every": 0}, "every"), ({"landing_height_m": -0.001}, "landing_height_m"),
                          ({"landing_window_s": float("nan")}, "landing_window_s")):
        args = {"design": model, "motion": table.motion, "tau": table.torques.tau, "stance": "right",
                "mask": mask, **kwargs}
        with pytest.raises(sg.errors.ParameterError, match=field):
            time_varying_stance_channel(**args)


def test_the_landing_cost_weighs_the_swing_soles_height_over_the_last_of_the_phase(single_support) -> None:  # type: ignore[no-untyped-def]
    """Q_k − Q is zero before the window and, in it, the swing sole's squared height change per
    (scale)² of any move along the stance manifold (checked against the height of the moved
    configuration)."""
    from sagittal.control.constrained_dynamics import minimal_configuration
    from sagittal.control.time_varying import _landing_costs
    from sagittal.conventions import FullCoordinate, Side
    from sagittal.model.contact import FootContact, lowest_sole_point

    model, table, mask, _ = single_support
    motion, h, scale, window = table.motion, 1e-3, 0.003, 0.08
    samples = phase_samples(mask)
    state = [int(FullCoordinate.TRUNK), *range(3, 13)]
    m = len(state)
    Q = np.eye(2 * m)
    costs = _landing_costs(model, motion, "right", samples, state, Q, h, scale, window)
    start = samples.size - round(window / h)
    np.testing.assert_array_equal(costs[:start], np.broadcast_to(Q, costs[:start].shape))
    rng = np.random.default_rng(0)
    for k in (start, samples.size - 1):
        q0 = np.ascontiguousarray(motion.q[:, samples[k]])
        held = [FootContact.at(model, q0, "right", "rolling")]
        step = 1e-5 * rng.normal(size=m)
        q1 = minimal_configuration(model, q0[state] + step, held, q0, coordinates=state)
        rise = lowest_sole_point(model, q1, Side.LEFT)[0][1] - lowest_sole_point(model, q0, Side.LEFT)[0][1]
        added = step @ (costs[k] - Q)[:m, :m] @ step * scale**2 / h
        assert added == pytest.approx(rise**2, rel=1e-3), k


def test_the_landing_cost_of_a_state_that_holds_the_arms_is_the_whole_states_block(single_support) -> None:  # type: ignore[no-untyped-def]
    """With the arms held (``arms=False``), the swing sole's height cost over the trunk and the legs
    is the block of the whole state's: holding the arms moves no column of the others."""
    from sagittal.control.time_varying import _landing_costs
    from sagittal.conventions import FullCoordinate

    model, table, mask, _ = single_support
    samples = phase_samples(mask)
    whole = [int(FullCoordinate.TRUNK), *range(3, 13)]
    legs = whole[:7]
    full = _landing_costs(model, table.motion, "right", samples, whole, np.zeros((22, 22)), 1e-3, 0.003, 0.08)
    held = _landing_costs(model, table.motion, "right", samples, legs, np.zeros((14, 14)), 1e-3, 0.003, 0.08)
    assert np.abs(held).max() > 0.0
    np.testing.assert_allclose(held[:, :7, :7], full[:, :7, :7], rtol=1e-12, atol=1e-12 * np.abs(full).max())


def _joint_errors_under_a_torque_bias(channel, samples: np.ndarray, bias: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The joint-angle errors (K, m − 1) over the phase of the channel's sampled design model, from
    rest, with a constant torque ``bias`` (m_u,) added to its corrections; its integrals advanced
    as the walk advances them (ζ += h θ̃, the transition's rows)."""
    m = channel.output.shape[0]
    x = np.zeros(3 * m)
    out = []
    for k in samples:
        u = -channel.gains[k] @ x + bias
        x = channel.transition[k] @ x + channel.input_matrix[k] @ u
        out.append(x[1:m])
    return np.array(out)


def test_integral_action_cuts_a_torque_bias_and_leaves_the_trunk_without_integrator(single_support) -> None:  # type: ignore[no-untyped-def]
    """With ``integral_fraction`` the leg joints' integral columns carry gains, the trunk's and the
    arms' none (module docstring); under a constant 5 N·m
    bias on every leg joint, as a 10 % heavier model's torques put one, the design model's joint
    errors over the phase are smaller than without integrators (measured RMS at f = 0.15: 1.76°
    against 5.21°)."""
    model, table, mask, _ = single_support
    held_arms = time_varying_stance_channel(model, table.motion, table.torques.tau, "right", mask, arms=False)
    integral = time_varying_stance_channel(model, table.motion, table.torques.tau, "right", mask, arms=False,
                                           integral_fraction=0.15)
    m = integral.output.shape[0]
    inside = np.flatnonzero(mask)
    assert np.all(integral.gains[:, :, 2 * m] == 0.0)
    assert np.all(np.abs(integral.gains[inside, :, 2 * m + 1:]).max(axis=(1, 2)) > 0.0)
    assert np.all(held_arms.gains[:, :, 2 * m:] == 0.0)
    with_arms = time_varying_stance_channel(model, table.motion, table.torques.tau, "right", mask,
                                            integral_fraction=0.15)
    n = with_arms.output.shape[0]  # trunk, six leg joints, four arm joints: only the legs integrate
    assert np.abs(with_arms.gains[inside, :, 2 * n + 1:2 * n + 7]).max() > 0.0
    assert np.all(with_arms.gains[:, :, 2 * n] == 0.0) and np.all(with_arms.gains[:, :, 2 * n + 7:] == 0.0)
    samples = phase_samples(mask)
    bias = np.full(m - 1, 5.0)
    rms = [float(np.sqrt(np.mean(_joint_errors_under_a_torque_bias(c, samples, bias) ** 2))) / _DEG
           for c in (held_arms, integral)]
    assert rms[1] < 0.6 * rms[0]
    with pytest.raises(sg.errors.ParameterError, match="integral_fraction"):
        time_varying_stance_channel(model, table.motion, table.torques.tau, "right", mask,
                                    integral_fraction=2.0)
