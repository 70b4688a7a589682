"""The shipped start from standing on rolling feet: at rest, consistent with the project's dynamics
and contacts, its heel strike the project's plastic impact, ending on the gait's state."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

import sagittal as sg
from sagittal.model.contact import FootContact
from sagittal.model.impact import plastic_impact_impulses
from sagittal.synthesis.checks import consistency
from sagittal.synthesis.gait_folder import heel_strike_gait
from sagittal.synthesis.start import StartProblem, default_start_problem, joined_state, shipped_solution
from sagittal.synthesis.start_folder import ROLLING_START_GAIT, rolling_start


@pytest.fixture(scope="module")
def start():  # type: ignore[no-untyped-def]
    """The shipped start, its solution form and its model."""
    gait = rolling_start()
    model = sg.FullModel(heel_strike_gait().body_for(sg.presets.winter_subject()))
    return gait, shipped_solution(gait), model


def test_loads_without_casadi() -> None:
    code = ("import sys; sys.modules['casadi'] = None\n"
            "from sagittal.synthesis.start_folder import ROLLING_START_GAIT, rolling_start\n"
            "s = rolling_start()\n"
            "print(s.q.shape[0], s.joined_gait, sys.modules['casadi'] is not None)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["13", "heel_strike", "False"]


def test_starts_standing_at_rest_in_the_anatomical_position(start) -> None:  # type: ignore[no-untyped-def]
    gait, _, model = start
    q = gait.q[:, 0]
    assert np.abs(gait.v[:, 0]).max() < 1e-9 and np.abs(gait.a[:, 0]).max() < 1e-9
    assert abs(q[2]) < 1e-9 and np.abs(q[9:]).max() < 1e-9  # trunk upright, arms hanging
    np.testing.assert_allclose(q[3:6], q[6:9], atol=1e-9)  # the legs alike
    bend = default_start_problem().knee_bend_rad
    assert q[4] == pytest.approx(-bend, abs=1e-9)
    angles = model.segment_angles(q)
    assert abs(angles[sg.conventions.FullSegment.RIGHT_FOOT]) < 1e-9  # the feet flat
    assert abs(q[3]) < bend and abs(q[5]) < bend  # hips and ankles share the knee's bend


def test_stands_near_flat_while_the_left_foot_unloads(start) -> None:  # type: ignore[no-untyped-def]
    """While standing: both feet within the problem's tilt of flat, and the left foot's load only
    falls, to nothing at its lift-off (what the walk from it needs: tests/sim/test_walk.py)."""
    gait, _, model = start
    problem = default_start_problem()
    standing = np.array([p == "standing" for p in gait.phase])
    angles = np.array([model.segment_angles(gait.q[:, j]) for j in np.flatnonzero(standing)])
    feet = angles[:, [sg.conventions.FullSegment.RIGHT_FOOT, sg.conventions.FullSegment.LEFT_FOOT]]
    assert np.abs(feet).max() <= problem.standing_tilt_rad + 1e-9
    assert np.abs(feet).max() > 0.5 * problem.standing_tilt_rad  # the feet do rock: it is a bound
    left = gait.forces[1, 1, standing]
    assert np.all(np.diff(left) <= 1e-6) and left[-1] < 1e-3 * left[0]
    assert gait.metadata["phases"][0]["end_s"] == pytest.approx(problem.standing_s)


def test_joins_the_gait_walk_config_names() -> None:
    assert rolling_start().joined_gait == ROLLING_START_GAIT


def test_is_consistent_with_the_projects_dynamics_and_contacts(start) -> None:  # type: ignore[no-untyped-def]
    _, solution, model = start
    c = consistency(solution)
    weight = model.total_mass_kg * 9.81
    assert c.defect_position < 1e-8 and c.defect_velocity < 1e-6
    assert c.equation_of_motion_N < 1e-6 * weight
    assert c.id_torque_Nm < 1e-5 and c.id_force_N < 1e-5  # the constrained inverse dynamics: its torques
    assert c.contact_position_m < 1e-8 and c.contact_velocity_m_s < 1e-7
    assert c.normal_force_min_N >= -1e-6 and c.friction_excess_N <= 1e-6
    assert c.contact_off_sole_m == 0.0 and c.swing_clearance_min_m >= -1e-8


def test_within_the_actuators_and_ranges_of_the_periodic_problem(start) -> None:  # type: ignore[no-untyped-def]
    gait, _, model = start
    limits = default_start_problem().limits
    top = limits.torque_n_m_per_kg * model.total_mass_kg
    assert np.abs(gait.tau[:6]).max() <= top * (1 + 1e-6)
    assert np.abs(gait.tau[6:]).max() <= 0.5 * top * (1 + 1e-6)
    for base in (3, 6):
        for i, (lo, hi) in enumerate((limits.hip_rad, limits.knee_rad, limits.ankle_rad)):
            assert lo - 1e-9 <= gait.q[base + i].min() and gait.q[base + i].max() <= hi + 1e-9
    lo, hi = limits.trunk_rad
    assert lo - 1e-9 <= gait.q[2].min() and gait.q[2].max() <= hi + 1e-9


def test_the_first_heel_strike_is_the_projects_plastic_impact(start) -> None:  # type: ignore[no-untyped-def]
    _, solution, model = start
    first, double = solution.phases[1], solution.phases[2]
    q, v = first.q[:, -1], first.v[:, -1]
    feet = [FootContact(s, "rolling", (double.references[s], 0.0)) for s in ("right", "left")]  # type: ignore[arg-type,index]
    after, impulses = plastic_impact_impulses(model, q, v, feet)
    np.testing.assert_allclose(after, double.v[:, 0], atol=1e-6)
    assert impulses[1] >= -1e-6 and impulses[3] > 0.0
    assert solution.first_step_m == pytest.approx(double.references["left"])  # type: ignore[index]


def test_ends_on_the_gaits_state_before_its_right_heel_strike(start) -> None:  # type: ignore[no-untyped-def]
    gait, _, _ = start
    q, v = joined_state(heel_strike_gait(), gait.footprint_m)
    np.testing.assert_allclose(gait.q[:, -1], q, atol=1e-9)
    np.testing.assert_allclose(gait.v[:, -1], v, atol=1e-9)
    assert gait.time_s[-1] == pytest.approx(gait.duration_s)


def test_bad_settings_are_refused() -> None:
    problem = default_start_problem()
    for name, bad in (("standing_s", 0.0), ("knee_bend_rad", 0.0), ("first_step_s", math.nan),
                      ("standing_tilt_rad", 0.0), ("standing_tilt_rad", math.inf),
                      ("intervals", (4, 4, 4)), ("first_step_m", (0.5, 0.4)), ("standing_spread_m", -0.01),
                      ("standing_margin_m", math.nan), ("spread_s", 1.0), ("stance_tilt_rad", 1.0)):
        with pytest.raises(sg.errors.ParameterError, match=name):
            dataclasses.replace(problem, **{name: bad})
    with pytest.raises(sg.errors.ParameterError, match="heel_strike_m_s"):
        StartProblem(dataclasses.replace(problem.gait_problem, heel_strike_m_s=0.0), problem.gait)


def test_the_standing_support_rows_measure_the_contacts_distance_and_the_centre_of_pressure(start) -> None:  # type: ignore[no-untyped-def]
    """The spread and margin rows (StartProblem's notes), built on the shipped start's points:
    each spread row is x_L − x_R (bounded below by the ramp), the contact points' x by the numpy
    model's lowest sole point; the shipped plan's contacts, at most 13 mm apart, break them."""
    pytest.importorskip("casadi")
    import casadi as ca

    from sagittal.conventions import Side
    from sagittal.model.contact import lowest_sole_point
    from sagittal.synthesis.start import _StartTranscription

    gait, _, model = start
    spread, margin = 0.08, 0.015
    problem = dataclasses.replace(default_start_problem(), standing_spread_m=spread, standing_margin_m=margin)
    tr = _StartTranscription(problem)
    default = _StartTranscription(default_start_problem()).support_rows
    assert default.stop == default.start  # none by default
    g = np.asarray(ca.Function("g", [ca.vertcat(*tr.x)], [ca.vertcat(*tr.g)])(tr.guess_from(gait))).ravel()
    rows, bounds = g[tr.support_rows], np.concatenate(tr.lbg)[tr.support_rows]
    standing = np.flatnonzero(np.array([p == "standing" for p in gait.phase]))
    k = 0
    for j in standing[1:]:
        t = gait.time_s[j]
        x_r, x_l = (lowest_sole_point(model, gait.q[:, j], side)[0][0] for side in (Side.RIGHT, Side.LEFT))
        assert rows[k] == pytest.approx(x_l - x_r, abs=1e-9)
        assert bounds[k] == pytest.approx(spread * min(1.0, t / problem.spread_s))
        k += 1
        if problem.spread_s <= t <= problem.standing_s - problem.unload_s:
            fy = gait.forces[:, 1, j] / tr.weight
            for f in fy[::-1]:  # the left's row first
                assert rows[k] == pytest.approx(f * (x_l - x_r) - margin * fy.sum(), abs=1e-9)
                assert bounds[k] == 0.0
                k += 1
    assert k == rows.size
    assert (rows - bounds).min() < -0.07  # the shipped plan's contacts meet while standing
