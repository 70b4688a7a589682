"""The controller's model scaled to the body's weight as the pads read it."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.mass_calibration import REST_WEIGHING_S, SCALE_RANGE, MassCalibrated, PadWeighing
from sagittal.control.tracking import leg_joint_errors
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, run_walk, walk_parts


def _pads(right_N: float, left_N: float) -> np.ndarray:
    return np.array([[5.0, right_N], [-5.0, left_N]])


def test_the_weighing_is_the_mean_load_over_a_cycle_once_a_cycle_is_read() -> None:
    weighing = PadWeighing(model_weight_N=600.0, window_steps=4)
    loads = [(700.0, 0.0), (300.0, 300.0), (0.0, 520.0), (100.0, 400.0), (500.0, 0.0)]
    scales = [weighing.update(_pads(*x)) for x in loads]
    assert scales[:3] == [1.0, 1.0, 1.0]  # the model as given until a whole cycle is read
    assert scales[3] == pytest.approx((700 + 600 + 520 + 500) / 4 / 600.0)
    assert scales[4] == pytest.approx((600 + 520 + 500 + 500) / 4 / 600.0)  # the last cycle only
    for _ in range(4):
        weighing.update(_pads(0.0, 0.0))  # a body on the floor puts nothing on its pads
    assert weighing.scale == SCALE_RANGE[0]
    weighing.reset()
    assert weighing.update(_pads(900.0, 0.0)) == 1.0
    for bad in ({"model_weight_N": 0.0, "window_steps": 3}, {"model_weight_N": 600.0, "window_steps": 0}):
        with pytest.raises(sg.errors.ParameterError):
            PadWeighing(**bad)  # type: ignore[arg-type]


def test_a_walk_from_rest_is_weighed_on_its_first_steps_then_over_each_cycle() -> None:
    weighing = PadWeighing(model_weight_N=600.0, window_steps=4, rest_steps=2)
    loads = [(300.0, 250.0), (280.0, 270.0), (900.0, 0.0), (0.0, 500.0), (500.0, 0.0)]
    scales = [weighing.update(_pads(*x)) for x in loads]
    assert scales[0] == 1.0
    assert scales[1] == scales[2] == pytest.approx(550.0 / 600.0)  # at rest; held until a cycle is read
    assert scales[3] == pytest.approx((550 + 550 + 900 + 500) / 4 / 600.0)
    assert scales[4] == pytest.approx((550 + 900 + 500 + 500) / 4 / 600.0)
    weighing.reset()
    assert weighing.update(_pads(900.0, 0.0)) == 1.0
    assert weighing.update(_pads(900.0, 0.0)) == pytest.approx(1.5)  # weighed at rest again
    for bad in (-1, 5, 1.5):
        with pytest.raises(sg.errors.ParameterError, match="rest_steps"):
            PadWeighing(model_weight_N=600.0, window_steps=4, rest_steps=bad)  # type: ignore[arg-type]


def test_the_momentum_correction_weighs_a_body_that_moves() -> None:
    """A body of 50 kg on a 60 kg model whose centre of mass bobs, v_y = A sin ωt: over a window
    the pads' mean is m g + m Δv_y / T; with v_y given the estimate is m / M (to a step's change
    of v_y over the window), without it not."""
    dt, g, mass, model = 1e-3, 9.81, 50.0, 60.0
    t = np.arange(1, 1001) * dt
    vy = 0.2 * np.sin(9.0 * t)
    load = mass * (g + 0.2 * 9.0 * np.cos(9.0 * t))
    corrected = PadWeighing(model * g, window_steps=700, rest_steps=300, step_s=dt, gravity_m_s2=g)
    plain = PadWeighing(model * g, window_steps=700, rest_steps=300, step_s=dt, gravity_m_s2=g)
    got = [(corrected.update(_pads(f, 0.0), v), plain.update(_pads(f, 0.0)))
           for f, v in zip(load, vy, strict=True)]
    for k in (299, 699, 999):  # at rest's end, a whole window, later
        assert got[k][0] == pytest.approx(mass / model, rel=2e-3)
    assert abs(got[299][1] - mass / model) > 0.02  # the mean load alone, over a bob
    with pytest.raises(sg.errors.ParameterError, match="step_s"):
        PadWeighing(600.0, 4, step_s=0.0)


def test_the_wrapped_controller_reads_pads_and_answers_in_its_models_units() -> None:
    seen = []

    def controller(t, q, v, configuration, pads):  # type: ignore[no-untyped-def]
        seen.append(pads)
        return np.full(10, 2.0), np.full(10, 1.0)

    wrapped = MassCalibrated(controller, PadWeighing(model_weight_N=800.0, window_steps=2))
    q = v = np.zeros(13)
    wrapped(0.0, q, v, "right_support", _pads(400.0, 0.0))
    tau, nominal = wrapped(0.001, q, v, "right_support", _pads(400.0, 0.0))
    assert wrapped.scale == pytest.approx(0.5) and wrapped.phase_offset_s == 0.0
    np.testing.assert_allclose(seen[-1], _pads(400.0, 0.0) / 0.5)
    np.testing.assert_allclose(tau, 1.0)
    np.testing.assert_allclose(nominal, 0.5)


def _from_cycle_3(record: WalkRecord) -> tuple[float, float]:
    """(the ankles' RMS error, the trunk's largest error) from the third cycle on [deg]."""
    later = record.time_s >= record.time_s[0] + 2 * record.period_s
    ankles = np.degrees(leg_joint_errors(record.q, record.q_desired))[[0, 3]][:, later]
    trunk = np.degrees(record.q[2, later] - record.q_desired[2, later])
    return float(np.sqrt(np.mean(ankles**2))), float(np.abs(trunk).max())


def test_calibrated_the_paper_scenario_tracks_closer_and_keeps_the_trunk_in_its_band() -> None:
    """The paper's scenario (the defaults), 4 cycles: the ankle closer, and the trunk within its
    ±0.5° band and closer than the paper's controller keeps it. Measured over 10 cycles, noise
    seeds 0–9, from cycle 3: right ankle 0.40–0.47°, left 0.37–0.43°, knees 0.17–0.20°, trunk
    error within −0.39 … +0.10°; the paper's controller alone 1.34–1.39°, 1.38–1.41°,
    0.42–0.44° and −0.53 … +0.47°."""
    calibrated = run_walk(WalkConfig(cycles=4, calibrate_mass=True))
    paper = run_walk(WalkConfig(cycles=4))
    assert calibrated.status == paper.status == "COMPLETED", (calibrated.reason, paper.reason)
    estimate = calibrated.metrics["mass_calibration"]
    assert estimate["model_mass_kg"] == pytest.approx(1.1 * estimate["body_mass_kg"])
    assert estimate["estimated_mass_kg"] == pytest.approx(estimate["body_mass_kg"], rel=0.01)
    assert calibrated.metrics["disturbances"]["name"] == "paper" and "mass_calibration" not in paper.metrics
    (ankle, trunk), (ankle_paper, trunk_paper) = _from_cycle_3(calibrated), _from_cycle_3(paper)
    assert ankle < 0.75 * ankle_paper, (ankle, ankle_paper)
    assert trunk <= 0.5 and trunk < trunk_paper, (trunk, trunk_paper)
    with pytest.raises(sg.errors.ParameterError, match="calibrate_mass"):
        WalkConfig(calibrate_mass=True, controller="pid")


def test_a_walk_from_standing_weighs_the_body_at_rest_and_a_walk_from_single_support_over_a_cycle() -> None:
    for start, rest_s in (("standing", REST_WEIGHING_S), ("single_support", 0.0)):
        config = WalkConfig(start=start, calibrate_mass=True, cycles=1)
        controller = walk_parts(config).controller
        assert isinstance(controller, MassCalibrated)
        assert controller.weighing.rest_steps == round(rest_s / config.dt_s)
