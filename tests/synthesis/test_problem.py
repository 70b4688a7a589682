"""The default gait: converged, consistent with the project's dynamics and contacts, and how human."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.errors import ParameterError
from sagittal.synthesis.checks import consistency
from sagittal.synthesis.evaluation import human_likeness, stride_series
from sagittal.synthesis.problem import GaitProblem, Limits, Weights
from sagittal.synthesis.symmetry import mirror


def test_mirror_is_an_involution_exchanging_the_sides() -> None:
    q = np.arange(13.0)
    assert list(mirror(q)[3:9]) == [6, 7, 8, 3, 4, 5] and np.array_equal(mirror(mirror(q)), q)


@pytest.mark.parametrize("field,value", [("angles", -1.0), ("forces", float("nan")), ("torque", "big")])
def test_bad_weights_are_named(field: str, value: object) -> None:
    with pytest.raises(ParameterError, match=rf"weights\.{field}"):
        Weights(**{field: value})  # type: ignore[arg-type]


def test_bad_limits_and_grids_are_named() -> None:
    with pytest.raises(ParameterError, match="friction_coefficient"):
        Limits(friction_coefficient=0.0)
    with pytest.raises(ParameterError, match=r"intervals\.single_support"):
        GaitProblem(sg.FullModel(sg.presets.winter_subject()), intervals=(6, 1))


def test_an_unknown_start_is_refused_before_the_solve() -> None:
    from sagittal.synthesis.problem import default_problem, solve_gait

    with pytest.raises(ParameterError, match="start"):
        solve_gait(default_problem(), start="cold")


def test_default_gait_is_consistent_with_the_projects_dynamics(default_gait) -> None:  # type: ignore[no-untyped-def]
    c = consistency(default_gait)
    assert c.defect_position <= 1e-8 and c.defect_velocity <= 1e-8
    assert c.equation_of_motion_N <= 1e-6
    # Every node, double support with the solution's split: the project's constrained inverse
    # dynamics gives back the solution's torques and forces.
    assert c.id_torque_Nm <= 1e-6 and c.id_force_N <= 1e-6
    assert c.contact_position_m <= 1e-9 and c.contact_velocity_m_s <= 1e-8
    assert c.normal_force_min_N >= -1e-8 and c.friction_excess_N <= 1e-6
    assert c.contact_off_sole_m == 0.0 and c.swing_clearance_min_m >= -1e-9


def test_default_gait_follows_winters_ground_forces(default_gait) -> None:  # type: ignore[no-untyped-def]
    h = human_likeness(default_gait)
    assert h.grf_rms_bw["vertical"] <= 0.06 and h.grf_correlation["vertical"] >= 0.98
    assert h.grf_rms_bw["horizontal"] <= 0.04 and h.grf_correlation["horizontal"] >= 0.95
    assert min(h.double_support_min_normal_bw.values()) > 0.0  # both feet push


def test_stride_is_periodic_by_the_mirror(default_gait) -> None:  # type: ignore[no-untyped-def]
    s = stride_series(default_gait)
    first, last = default_gait.phases[0], default_gait.phases[-1]
    end = mirror(last.q[:, -1])
    end[0] -= default_gait.problem.timing.stride_length_m / 2
    np.testing.assert_allclose(end, first.q[:, 0], atol=1e-9)
    assert s.q.shape == (13, s.time_s.size)


def test_sole_bounds_fit_the_foot_and_a_fitted_body_carries_the_shape() -> None:
    from sagittal.synthesis.problem import fitted_body, sole_bounds

    body = sg.presets.winter_subject()
    names, lo, hi = sole_bounds(body.right_leg.foot)
    assert names == ("heel_radius_m", "toe_radius_m", "contact_forward_m") and np.all(lo < hi)
    fitted = fitted_body(body, np.array([0.2, 0.5, 0.03]))
    assert fitted.left_leg.foot.sole == fitted.right_leg.foot.sole
    assert fitted.right_leg.foot.sole.toe_radius_m == 0.5  # type: ignore[union-attr]


def test_a_neighbouring_speed_converges_from_the_default_gait(default_gait) -> None:  # type: ignore[no-untyped-def]
    from sagittal.synthesis.problem import MAX_SCHEDULE_PASSES, default_problem, solve_gait

    faster = solve_gait(default_problem(default_gait.problem.timing.speed_m_s + 0.1), warm_start=default_gait)
    assert faster.success, faster.status
    assert consistency(faster).equation_of_motion_N <= 1e-6
    assert len(faster.passes) < MAX_SCHEDULE_PASSES  # the sole-branch schedule settled

def _acceleration_roughness(solution) -> tuple[float, int]:  # type: ignore[no-untyped-def]
    """(Σ over the phases' consecutive points of |Δq̈|²/Δt, the points × coordinates on the ±1000 bound)."""
    rough = sum(float(np.sum(np.diff(ph.a, axis=1) ** 2 / np.diff(ph.time_s)[None, :]))
                for ph in solution.phases)
    return rough, sum(int(np.sum(np.abs(ph.a) >= 999.0)) for ph in solution.phases)


def test_the_acceleration_rate_weight_smooths_the_gait_off_its_bound(default_gait) -> None:  # type: ignore[no-untyped-def]
    from dataclasses import replace

    from sagittal.synthesis.problem import solve_gait

    problem = default_gait.problem
    smooth = solve_gait(replace(problem, weights=replace(problem.weights, acceleration_rate=1e-2)),
                        warm_start=default_gait)
    assert smooth.success, smooth.status
    assert consistency(smooth).equation_of_motion_N <= 1e-6
    rough, on_bound = _acceleration_roughness(smooth)
    base_rough, base_on_bound = _acceleration_roughness(default_gait)
    assert rough < 0.25 * base_rough  # measured 12x smaller
    assert on_bound < 0.5 * base_on_bound  # measured 13 against 75
    angles, base_angles = (human_likeness(s).as_dict()["angle_rms_deg"] for s in (smooth, default_gait))
    for joint in ("hip", "knee", "ankle"):
        assert angles[joint] <= base_angles[joint] + 0.1  # measured within 0.05 deg


def test_a_point_held_from_both_sides_of_a_branch_boundary_stays() -> None:
    from sagittal.synthesis.problem import _Transcription

    tr = object.__new__(_Transcription)
    tr.branch_rows = [("double", "right", 0, 0, 3)]  # rows θ − boundaries, 3 boundaries
    tr._g_function = lambda x: np.array([0.2, 0.1, 0.0])  # on the third boundary
    push_up, push_down = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0])
    left: dict[tuple[str, str, int], set[int]] = {}
    key = ("double", "right", 0)
    assert tr.switched({key: 2}, np.zeros(1), push_up, left) == {key: 3} and left == {key: {2}}
    assert tr.switched({key: 3}, np.zeros(1), push_down, left) == {key: 3}  # a kink: it stays
    assert tr.switched({key: 3}, np.zeros(1), push_down) == {key: 2}  # without the history


def test_an_ellipse_too_short_for_its_foot_is_named() -> None:
    from dataclasses import replace

    from sagittal.params.body import EllipseSole
    from sagittal.synthesis.problem import check_sole_reaches_the_foot

    foot = sg.presets.winter_subject().right_leg.foot
    reaching = EllipseSole(foot.toe_m + 0.01, 0.05, 0.0)  # reaches the toe (and the nearer heel)
    check_sole_reaches_the_foot(replace(foot, sole=reaching), "foot.sole")
    short = replace(reaching, semi_axis_forward_m=foot.toe_m - 0.01)
    with pytest.raises(ParameterError, match=r"foot\.sole\.semi_axis_forward_m"):
        check_sole_reaches_the_foot(replace(foot, sole=short), "foot.sole")
