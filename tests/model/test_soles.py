"""Sole geometry: the support function's derivatives, rolling on the profile and pivoting past it."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import sagittal as sg
from sagittal.model.soles import SoleGeometry, sole_geometry
from tests.support import random_body

H = 1e-5
SOLES = {
    "two_arcs": sg.presets.winter_subject().right_leg.foot,
    "ellipse": replace(random_body(np.random.default_rng(1)).right_leg.foot,
                       sole=sg.params.body.EllipseSole(semi_axis_forward_m=0.12, semi_axis_vertical_m=0.06,
                                                       center_forward_m=0.04)),
}


@pytest.mark.parametrize("name", sorted(SOLES))
def test_support_derivatives_agree_with_differences_on_and_past_the_sole(name) -> None:
    sole = SoleGeometry(SOLES[name])
    toe, heel = sole.edges
    assert toe.theta < 0.0 < heel.theta
    for theta in np.linspace(-1.3, 1.3, 53):
        if min(abs(theta - toe.theta), abs(theta - heel.theta), abs(theta)) < 3 * H:
            continue  # h″ jumps at the edges (and between the two arcs at 0)
        h, dh, ddh, dddh, _ = sole.support(theta)
        up, down = sole.support(theta + H), sole.support(theta - H)
        assert (up[4] - down[4]) / (2 * H) == pytest.approx(h, abs=1e-9)  # H′ = h
        assert (up[0] - down[0]) / (2 * H) == pytest.approx(dh, abs=1e-9)
        assert (up[1] - down[1]) / (2 * H) == pytest.approx(ddh, abs=1e-8)
        assert (up[2] - down[2]) / (2 * H) == pytest.approx(dddh, abs=1e-7)
        expected = 1 if theta < toe.theta else -1 if theta > heel.theta else 0
        assert sole.pivoting(theta) == expected
        if expected == 0:  # on the sole the support is the profile itself
            assert (h, dh, ddh) == pytest.approx(sole.height(theta), abs=1e-15)


@pytest.mark.parametrize("name", sorted(SOLES))
def test_support_is_continuous_through_the_edges_and_the_pivot_is_a_material_point(name) -> None:
    sole = SoleGeometry(SOLES[name])
    for edge in sole.edges:
        if not math.isfinite(edge.theta):
            continue  # this end is never reached (e.g. a deep ellipse's heel)
        below, above = sole.support(edge.theta - 1e-10), sole.support(edge.theta + 1e-10)
        np.testing.assert_allclose([below[0], below[1], below[4]], [above[0], above[1], above[4]], atol=1e-9)
        # Past the edge the contact point is the edge: (−h′, −h) = R(θ) p.
        theta = edge.theta + (-0.4 if edge is sole.edges[0] else 0.4)
        h, dh, *_ = sole.support(theta)
        c, s = math.cos(theta), math.sin(theta)
        px, py = edge.point
        np.testing.assert_allclose([-dh, -h], [c * px - s * py, s * px + c * py], atol=1e-15)


def test_a_sole_that_never_reaches_an_end_never_pivots_on_it() -> None:
    foot = replace(SOLES["two_arcs"], toe_m=1.0)  # the toe arc ends long before a 1 m toe
    sole = SoleGeometry(foot)
    assert sole.edges[0].theta == -math.inf and sole.pivoting(-1.4) == 0


def test_sole_geometry_is_shared_per_foot() -> None:
    foot = SOLES["two_arcs"]
    assert sole_geometry(foot) is sole_geometry(replace(foot))


@pytest.mark.parametrize("name", sorted(SOLES))
def test_the_contact_point_moves_by_the_soles_radius_of_curvature_per_radian_of_pitch(name) -> None:
    """Rolling without slip the ankle is at x = const − H(θ), the contact point at x − h′(θ): it
    moves by −(h + h″) per radian, and h + h″ is the profile's radius of curvature there (the arc's
    radius; a²b²/S³ on the ellipse, S² = a² sin²θ + b² cos²θ): what a centre of pressure shift
    costs in foot pitch (scripts/sole_bias_sensitivity.py)."""
    foot = SOLES[name]
    sole = SoleGeometry(foot)
    toe, heel = sole.edges

    def contact_x(th: float) -> float:
        support = sole.support(th)
        return -support[4] - support[1]

    for theta in np.linspace(0.95 * max(toe.theta, -1.3), 0.95 * min(heel.theta, 1.3), 41):  # on the sole
        if abs(theta) < 3 * H:
            continue  # the two arcs meet at 0
        h, _, ddh, _, _ = sole.support(theta)
        assert (contact_x(theta + H) - contact_x(theta - H)) / (2 * H) == pytest.approx(-(h + ddh), abs=1e-8)
        profile = foot.sole
        if isinstance(profile, sg.params.body.TwoArcSole):
            expected = profile.heel_radius_m if theta > 0.0 else profile.toe_radius_m
        else:
            a, b = profile.semi_axis_forward_m, profile.semi_axis_vertical_m
            expected = a * a * b * b / math.hypot(a * math.sin(theta), b * math.cos(theta)) ** 3
        assert h + ddh == pytest.approx(expected, rel=1e-12)
