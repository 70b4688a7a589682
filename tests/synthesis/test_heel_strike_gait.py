"""The shipped heel-strike gaits (two arcs, ellipse): the landing is the project's plastic impact at
the set speed, and each is what its problem solves to."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable

import numpy as np
import pytest

import sagittal as sg
from sagittal.model.contact import FootContact, constraint_jacobian
from sagittal.model.impact import plastic_impact_impulses
from sagittal.synthesis.checks import consistency
from sagittal.synthesis.evaluation import human_likeness
from sagittal.synthesis.gait_folder import (
    ELLIPSE_HEEL_APPROACH_M_S,
    HEEL_STRIKE_GAIT_DIR,
    HEEL_STRIKE_M_S,
    SynthesizedGait,
    ellipse_heel_strike_gait,
    heel_strike_gait,
)
from sagittal.synthesis.problem import default_problem, heel_strike_problem
from sagittal.synthesis.symmetry import MIRROR

#: Sole → the shipped gait's loader and its name in scripts/regenerate_default_gait.py.
SHIPPED: dict[str, tuple[Callable[[], SynthesizedGait], str]] = {
    "two_arc": (heel_strike_gait, "heel_strike"),
    "ellipse": (ellipse_heel_strike_gait, "ellipse_heel_strike")}


def _heel_rates(model: sg.FullModel, gait: SynthesizedGait, points: range) -> np.ndarray:
    """The left (landing) foot's lowest sole point's material velocity (x, y) [m/s] at the points, (n, 2)."""
    return np.array([constraint_jacobian(model, gait.q[:, j], [FootContact.at(model, gait.q[:, j], "left",
                                                                              "rolling")]) @ gait.v[:, j]
                     for j in points])


@pytest.fixture(scope="module", params=list(SHIPPED))
def landing(request):  # type: ignore[no-untyped-def]
    """The gait, its model, the pre-impact state at the left heel strike and both feet's contacts."""
    gait = SHIPPED[request.param][0]()
    model = sg.FullModel(gait.body_for(sg.presets.winter_subject()))
    assert model.body is not None and model.body.left_leg.foot.sole.kind == {
        "two_arc": "two_arcs", "ellipse": "ellipse"}[request.param]
    end = gait.q.shape[1] - 1  # the half stride's last point: single support, before the strike
    q, v = gait.q[:, end], gait.v[:, end]
    feet = [FootContact.at(model, q, s, "rolling") for s in ("right", "left")]  # type: ignore[arg-type]
    return gait, model, q, v, feet


def test_the_heel_comes_down_at_the_set_speed_and_slides_no_more_than_allowed(landing) -> None:  # type: ignore[no-untyped-def]
    gait, model, q, v, feet = landing
    assert gait.phase[-1] == "single"
    heel = constraint_jacobian(model, q, feet[1:]) @ v
    assert heel[1] == pytest.approx(-HEEL_STRIKE_M_S, abs=1e-6)
    assert abs(heel[0]) <= default_problem().heel_slide_m_s + 1e-6


def test_the_ellipse_heel_approaches_at_the_bounded_speed() -> None:
    """Over the last 15 % of the swing (the single support's last 8 of 48 half intervals) the
    ellipse gait's heel moves forward or back at most ELLIPSE_HEEL_APPROACH_M_S; the bound is
    held (reached) there, and before the window the foot swings faster."""
    gait = ellipse_heel_strike_gait()
    model = sg.FullModel(gait.body_for(sg.presets.winter_subject()))
    single = [j for j, name in enumerate(gait.phase) if name == "single"]
    window = range(single[0] + int(0.85 * (len(single) - 1)), single[-1])
    speeds = np.abs(_heel_rates(model, gait, window)[:, 0])
    assert speeds.max() <= ELLIPSE_HEEL_APPROACH_M_S + 1e-6
    assert speeds.max() >= ELLIPSE_HEEL_APPROACH_M_S - 1e-6
    before = np.abs(_heel_rates(model, gait, range(window.start - 3, window.start))[:, 0])
    assert before.max() > 2.0 * ELLIPSE_HEEL_APPROACH_M_S


def test_the_double_support_starts_from_the_projects_plastic_impact(landing) -> None:  # type: ignore[no-untyped-def]
    gait, model, q, v, feet = landing
    after, impulses = plastic_impact_impulses(model, q, v, feet)
    # The start of the half stride is the end's mirror image, after the strike.
    start = gait.v[:, 0]
    np.testing.assert_allclose(after[list(MIRROR)], start, atol=1e-6)
    assert impulses[1] >= -1e-6 and impulses[3] > 0.0  # both feet pushed; the landing one hard
    assert np.abs(after - v).max() > 0.01  # an impact, not a tangential touchdown


def test_a_bad_heel_strike_speed_is_refused() -> None:
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(sg.errors.ParameterError, match="heel_strike_m_s"):
            dataclasses.replace(default_problem(), heel_strike_m_s=bad)
    with pytest.raises(sg.errors.ParameterError, match="heel_slide_m_s"):
        dataclasses.replace(default_problem(), heel_slide_m_s=-1.0)
    for bad in (-0.5, float("nan")):
        with pytest.raises(sg.errors.ParameterError, match="heel_approach_m_s"):
            dataclasses.replace(default_problem(), heel_approach_m_s=bad)


@pytest.mark.parametrize("sole", [
    "two_arc", pytest.param("ellipse", marks=pytest.mark.slow)])  # the ellipse: ~700 iterations, ~45 s
def test_is_what_its_problem_solves_to(sole: str) -> None:
    from sagittal.synthesis.problem import solve_gait

    load, name = SHIPPED[sole]
    solution = solve_gait(heel_strike_problem(sole))
    assert solution.success, solution.status
    fresh = np.hstack([p.q for p in solution.phases])
    shipped = load().q
    regenerate = f"python scripts/regenerate_default_gait.py {name}"
    assert shipped.shape == fresh.shape, f"regenerate: {regenerate}"
    np.testing.assert_allclose(shipped, fresh, atol=1e-5, err_msg=f"the shipped gait is stale: {regenerate}")


@pytest.mark.slow  # three solves, ~490 iterations, ~45 s
def test_the_touchdown_start_finds_a_lower_two_arc_minimum_than_the_guess() -> None:
    """From Winter's angles the two-arc heel strike converges to the shipped gait (the test above
    holds it there); from the same problem's soft-touchdown gait to a lower minimum of the same
    problem: its heel lands at the set speed, the dynamics hold, and every leg angle is closer to
    Winter's."""
    from sagittal.synthesis.problem import solve_gait

    problem = heel_strike_problem("two_arc")
    solution = solve_gait(problem, start="touchdown")
    assert solution.success, solution.status
    assert solution.problem == problem and len(solution.passes) >= 3  # the touchdown's solve, then two
    summary = json.loads((HEEL_STRIKE_GAIT_DIR / "summary.json").read_text(encoding="utf-8"))
    assert solution.objective < 0.5 * summary["objective"]
    c = consistency(solution)
    assert max(c.defect_position, c.defect_velocity) <= 1e-8 and c.equation_of_motion_N <= 1e-6
    angles, shipped = human_likeness(solution).angle_rms_deg, summary["human_likeness"]["angle_rms_deg"]
    assert all(angles[j] < shipped[j] for j in ("hip", "knee", "ankle"))
    model, single = problem.model, solution.phases[-1]
    q, v = single.q[:, -1], single.v[:, -1]
    heel = constraint_jacobian(model, q, [FootContact.at(model, q, "left", "rolling")]) @ v
    assert heel[1] == pytest.approx(-HEEL_STRIKE_M_S, abs=1e-6)
