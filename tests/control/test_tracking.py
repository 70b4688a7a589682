"""The tracking controller (Fig. 13) and its baselines on one pinned single support of the gait."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.gain_design import LqrWeights
from sagittal.control.synthesized_table import synthesized_cycle_table
from sagittal.control.tracking import (
    computed_torques,
    double_support_channels,
    leg_joint_errors,
    single_support_channels,
    single_support_weights,
)
from sagittal.model.contact import FootContact, constrained_forward_dynamics, constraint_jacobian
from sagittal.reference.segment_reference import builtin_segment_reference
from sagittal.sim.walk_events import Push
from sagittal.synthesis.gait_folder import heel_strike_gait
from tests.support import double_stance_pose
from tests.support.pinned_stance import pinned_stance_run
from tests.support.single_phase import (
    ComputedTorqueController,
    PhaseScenario,
    PidController,
    ScheduledController,
    run_phase,
)


def _desired(model: sg.FullModel, dt: float):  # type: ignore[no-untyped-def]
    """The pinned-stance desired motion and its torques held over the steps."""
    return pinned_stance_run(model, dt)


@pytest.fixture(scope="module")
def plant() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


@pytest.mark.parametrize("dt", [1e-3, 2.5e-4])
def test_exact_model_tracks_to_the_hold_error(plant, dt) -> None:
    """Controller model = plant, no disturbance: the error is what holding the torques over a
    step leaves (second order in dt), below 1e-6 rad at 4 kHz."""
    desired, tau = _desired(plant, dt)
    ctrl = ScheduledController(tau, single_support_channels(plant, desired.q, desired.qd, desired.qdd, tau,
                                                            sample_time_s=dt), dt)
    run = run_phase(plant, ctrl, desired.q[:, 0], desired.qd[:, 0], [desired.contact], len(desired) - 1,
                    PhaseScenario(dt_s=dt, method="rk4"))
    err = np.abs(leg_joint_errors(run.q, desired.q)).max()
    trunk = np.abs(run.q[2]).max()
    print(f"\nexact model, dt {1e3 * dt:.2f} ms: max leg error {err:.2e} rad, trunk {trunk:.2e} rad")
    assert run.status == "COMPLETED"
    # Measured: 9.1e-6 rad at 1 ms, 7.5e-7 rad at 0.25 ms (the dt² of the zero-order hold).
    assert err < (2e-5 if dt == 1e-3 else 1e-6)


def test_sampled_gains_give_their_eigenvalues_and_predictor_removes_the_delay(plant) -> None:
    dt = 1e-3
    desired, tau = _desired(plant, dt)
    channels = single_support_channels(plant, desired.q, desired.qd, desired.qdd, tau)
    for c in channels:
        # The sampled model of each step, closed with its gains, is stable (|z| < 1).
        worst = max(np.abs(np.linalg.eigvals(c.transition[k] - c.input_matrix[k] @ c.gains[k])).max()
                    for k in range(0, len(desired), 25))
        assert worst < 1.0
        assert not c.outside.any()
    errors = {}
    for d in (0, 5):
        ctrl = ScheduledController(tau, channels, dt, delay_steps=d)
        run = run_phase(plant, ctrl, desired.q[:, 0], desired.qd[:, 0], [desired.contact], len(desired) - 1,
                        PhaseScenario(method="semi_implicit_euler", sensor_delay_s=5e-3))
        assert run.status == "COMPLETED"
        errors[d] = float(np.sqrt(np.mean(leg_joint_errors(run.q, desired.q) ** 2)))
    print(f"\n5 ms sensor delay: leg RMS error {math.degrees(errors[0]):.3f}° uncompensated, "
          f"{math.degrees(errors[5]):.3f}° with the predictor")
    assert errors[5] < 0.2 * errors[0]


def test_paper_disturbances_scheduled_against_baselines(plant) -> None:
    """10 % heavier controller model, 5 ms delay, 0.1° noise on one single support."""
    dt = 1e-3
    design = sg.FullModel(plant.body.with_masses_scaled(1.1))
    desired, tau = _desired(design, dt)
    scenario = PhaseScenario(method="semi_implicit_euler", sensor_delay_s=5e-3,
                             angle_noise_rad=math.radians(0.1), seed=3)
    controllers = {
        "scheduled": ScheduledController(tau, single_support_channels(design, desired.q, desired.qd,
                                                                      desired.qdd, tau), dt, delay_steps=5),
        "pid": PidController(desired.q, desired.qd, np.diag(design.mass_matrix(desired.q[:, 0]))[3:], dt),
        "computed_torque": ComputedTorqueController(design, desired.contact, desired.q, desired.qd,
                                                    desired.qdd),
    }
    rms = {}
    for name, ctrl in controllers.items():
        run = run_phase(plant, ctrl, desired.q[:, 0], desired.qd[:, 0], [desired.contact], len(desired) - 1,
                        scenario)
        e = np.degrees(leg_joint_errors(run.q, desired.q[:, :run.q.shape[1]]))
        rms[name] = np.sqrt(np.mean(e**2, axis=1))
        trunk = np.degrees(run.q[2])
        print(f"\n{name}: {run.status} {run.reason} RMS [deg] right ankle, knee, hip, left ankle, knee, "
              f"hip {np.round(rms[name], 3)}; trunk {trunk.min():.2f} … {trunk.max():.2f}°")
        if name != "pid":
            assert run.status == "COMPLETED"
    # Measured: scheduled 0.13 … 0.67°; computed torque 0.5 … 1.1°; PID falls within 0.1 s.
    assert rms["scheduled"][:2].max() < 0.5  # the stance ankle and knee
    assert rms["pid"].max() > 5 * rms["scheduled"].max()


def test_push_at_the_hip_changes_the_velocity_with_the_stance_held(plant) -> None:
    dt = 1e-3
    desired, tau = _desired(plant, dt)
    channels = single_support_channels(plant, desired.q, desired.qd, desired.qdd, tau)
    ctrl = ScheduledController(tau, channels, dt)
    push = Push(0.05, (20.0, 0.0))
    run = run_phase(plant, ctrl, desired.q[:, 0], desired.qd[:, 0], [desired.contact], 150,
                    PhaseScenario(method="rk4", push=push))
    k = 50
    J = constraint_jacobian(plant, np.ascontiguousarray(run.q[:, k]), [desired.contact])
    assert np.abs(J @ run.v[:, k]).max() < 1e-6  # the stance holds through the impulse
    assert run.v[0, k] > desired.qd[0, k] + 0.05  # the hip is kicked forward
    assert run.status == "COMPLETED"


def test_constrained_stance_design_is_stable_at_its_grid_points() -> None:
    """The stance leg designed on the full model standing on its rolling foot: every sampled
    closed loop of the schedule has its eigenvalues inside the unit circle."""
    from sagittal.inverse.inverse_plant import full_inverse_plant
    from sagittal.inverse.nominal_motion import nominal_motion as motion_at

    model = sg.FullModel(sg.presets.winter_subject())
    gait = builtin_segment_reference()
    t = np.arange(0.13, 0.47, 2e-3)
    m = motion_at(model, gait, t, base="winter_zmp")
    tau = full_inverse_plant(model, m).tau_Nm
    stance, _ = single_support_channels(model, m.q, m.qd, m.qdd, tau, "right", grid_points=8,
                                        sample_time_s=2e-3, stance_design="constrained")
    assert "rolling foot" in stance.name
    closed = [stance.transition[k] - stance.input_matrix[k] @ stance.gains[k] for k in range(0, len(t), 10)]
    worst = max(np.abs(np.linalg.eigvals(c)).max() for c in closed)
    assert worst < 1.0
    with pytest.raises(sg.errors.ParameterError, match="stance_design"):
        single_support_channels(model, m.q, m.qd, m.qdd, tau, "right", grid_points=8, stance_design="magic")


def test_default_weights_are_single_support_weights_and_a_pair_sets_each_design(plant) -> None:
    """Without weights the channels use single_support_weights (each design's torque scale at its
    first scheduling point); a (stance, swing) pair sets each design's alone."""
    desired, tau = _desired(plant, 2e-3)
    args = (plant, desired.q, desired.qd, desired.qdd, tau, "right")
    stance_w, swing_w = single_support_weights(*args, bandwidth_hz=5.0)
    default = single_support_channels(*args, grid_points=4, sample_time_s=2e-3)
    given = single_support_channels(*args, (stance_w, swing_w), grid_points=4, sample_time_s=2e-3)
    for a, b in zip(default, given, strict=True):
        np.testing.assert_array_equal(a.gains, b.gains)
    # A heavier torque weight on the swing design only: softer swing gains, the stance's unchanged.
    softer = LqrWeights(swing_w.angle, swing_w.rate, swing_w.integral, 4.0 * np.asarray(swing_w.torque))
    stance, swing = single_support_channels(*args, (stance_w, softer), grid_points=4, sample_time_s=2e-3)
    np.testing.assert_array_equal(stance.gains, default[0].gains)
    assert np.abs(swing.gains).max() < np.abs(default[1].gains).max()
    with pytest.raises(sg.errors.ParameterError, match="weights"):
        single_support_channels(*args, (stance_w,), grid_points=4)  # type: ignore[arg-type]


def test_computed_torque_commands_the_legs_through_the_constrained_dynamics_arms_passive(plant) -> None:
    """On one flat foot the leg accelerations are the commanded ones exactly, the arms at zero torque;
    on a flat and a rolling foot (a closed chain) the nearest the chain allows: no other torque
    brings the legs closer."""
    rng = np.random.default_rng(11)
    q = double_stance_pose(plant)
    v = np.zeros(13)
    q_d, v_d, a_d = q + rng.normal(0.0, 0.01, 13), rng.normal(0.0, 0.1, 13), rng.normal(0.0, 1.0, 13)
    w = 2.0 * math.pi * 5.0
    rows = list(range(3, 9))
    commanded = a_d[rows] + 2.0 * w * (v_d[rows] - v[rows]) + w * w * (q_d[rows] - q[rows])
    flat = [FootContact.at(plant, q, "right", "flat")]
    tau = computed_torques(plant, q, v, q_d, v_d, a_d, flat, 5.0, 1.0)
    np.testing.assert_array_equal(tau[6:], 0.0)
    a = constrained_forward_dynamics(plant, q, v, tau, flat).acceleration
    np.testing.assert_allclose(a[rows], commanded, rtol=1e-8, atol=1e-8)
    chain = [*flat, FootContact.at(plant, q, "left", "rolling")]
    tau = computed_torques(plant, q, v, q_d, v_d, a_d, chain, 5.0, 1.0)

    def miss(t: np.ndarray) -> float:
        return float(np.sum((constrained_forward_dynamics(plant, q, v, t, chain).acceleration[rows]
                             - commanded) ** 2))

    best = miss(tau)
    assert best > 1.0  # the commanded accelerations are not the chain's
    for _ in range(20):
        change = np.zeros(10)
        change[:6] = rng.normal(0.0, 1.0, 6)
        assert miss(tau + change) >= best - 1e-9 * best


def _right_leading_double_support() -> tuple:
    """double_support_channels' arguments in the shipped heel-strike gait's right-leading double
    support (8 grid points), and its mask."""
    gait = heel_strike_gait()
    model = sg.FullModel(gait.body_for(sg.presets.winter_subject()))
    table = synthesized_cycle_table(model, gait, 1e-3)
    motion = table.motion
    mask = np.array([motion.configuration(j).value == "double_right_leading" for j in range(motion.samples)])
    args = (model, motion.q, motion.qd, motion.qdd, table.torques.tau, "right", None, 8, 1e-3, 12.0, mask)
    return args, mask


def test_the_trailing_leg_stands_on_its_toe_at_the_strike_and_is_released_to_its_swing_design() -> None:
    """In the shipped gait's right-leading double support the left (trailing) leg's release is two
    channels of its joints: the stance design on its toe, its ankle's gain on its own angle ten
    times the swing design's at the strike (measured 415 against 37 N·m/rad) and zero from the
    release fraction on and outside the phase, where the swing design's share has the swing
    design's gains exactly; each share keeps its own design's sampled model. The leading leg's
    channel is the same either way."""
    args, mask = _right_leading_double_support()
    lead, stance, swing_share = double_support_channels(*args, trailing_release=0.4)
    lead_0, swing = double_support_channels(*args, trailing_release=0.0)
    np.testing.assert_array_equal(lead.gains, lead_0.gains)
    assert all("left" in c.name for c in (stance, swing_share, swing))
    for c in (stance, swing_share):
        np.testing.assert_array_equal(c.output, swing.output)
        np.testing.assert_array_equal(c.torque_map, swing.torque_map)
    steps = np.flatnonzero(mask)
    strike = steps[0]
    assert abs(stance.gains[strike, 0, 0]) > 10.0 * abs(swing.gains[strike, 0, 0])  # ankle on its angle
    np.testing.assert_array_equal(swing_share.gains[strike], 0.0)
    released = steps[steps - steps[0] >= 0.4 * (steps[-1] - steps[0])]
    for outside in (released, ~mask):
        np.testing.assert_array_equal(swing_share.gains[outside], swing.gains[outside])
        np.testing.assert_array_equal(stance.gains[outside], 0.0)
    np.testing.assert_array_equal(swing_share.transition, swing.transition)
    np.testing.assert_array_equal(swing_share.input_matrix, swing.input_matrix)
    assert np.abs(stance.input_matrix[strike] - swing.input_matrix[strike]).max() > 0.0  # its own model
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(sg.errors.ParameterError, match="trailing_release"):
            double_support_channels(*args, trailing_release=bad)


@pytest.mark.parametrize("release", [0.4, 1.0])
def test_the_delay_predictors_last_step_loop_gain_stays_below_one_through_the_release(release: float) -> None:
    """The delay predictor feeds the last sent correction u back as −Σ E K B Eᵀ u (each channel's
    gain on its own sampled model's input matrix). Through the trailing leg's release that loop's
    spectral radius stays below one at every step of the double support (measured 0.47 at any
    release on the shipped gait; a single channel of blended gains and models reached 2.5 at a
    release of 1, and the walk diverged)."""
    args, mask = _right_leading_double_support()
    channels = double_support_channels(*args, trailing_release=release)
    assert len(channels) == 3
    radius = [max(abs(np.linalg.eigvals(sum(c.torque_map @ c.gains[k] @ c.input_matrix[k] @ c.torque_map.T
                                            for c in channels)))) for k in np.flatnonzero(mask)]
    assert max(radius) < 0.6
