"""The CasADi sole geometry equals sagittal.model.soles on both Fig. 7 profiles, edges included."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

import sagittal as sg
from sagittal.model.soles import SoleGeometry
from sagittal.params.body import EllipseSole
from sagittal.synthesis.rolling import edges, sole_shape, support

FOOT = sg.presets.winter_subject().right_leg.foot
ELLIPSE_FOOT = dataclasses.replace(FOOT, sole=EllipseSole(
    semi_axis_forward_m=0.5 * (FOOT.heel_m + FOOT.toe_m) + 0.01, semi_axis_vertical_m=0.06,
    center_forward_m=0.5 * (FOOT.toe_m - FOOT.heel_m)))


@pytest.mark.parametrize("foot", [FOOT, ELLIPSE_FOOT], ids=["two_arcs", "ellipse"])
def test_support_equals_the_sole_geometry(foot) -> None:  # type: ignore[no-untyped-def]
    geometry, shape = SoleGeometry(foot), sole_shape(foot)
    theta = ca.SX.sym("theta")
    f = ca.Function("support", [theta], list(support(shape, theta)))
    toe, heel = geometry.edges
    assert np.isfinite(toe.theta) and np.isfinite(heel.theta)
    got_edges = [[float(x) for x in e] for e in edges(shape)]
    for got, want in zip(got_edges, (toe, heel), strict=True):
        np.testing.assert_allclose(got, [want.theta, *want.point, want.rolled], rtol=0, atol=1e-12)
    # Both rolling branches and both pivots (the edges are inside this range).
    for th in np.linspace(toe.theta - 0.6, heel.theta + 0.6, 301):
        h, dh, ddh, H = (float(x) for x in f(th))
        want = geometry.support(float(th))
        np.testing.assert_allclose([h, dh, ddh, H], [want[0], want[1], want[2], want[4]],
                                   rtol=0, atol=1e-12)


@pytest.mark.parametrize("foot", [FOOT, ELLIPSE_FOOT], ids=["two_arcs", "ellipse"])
def test_branch_boundaries_are_the_edges_and_the_arcs_junction(foot) -> None:  # type: ignore[no-untyped-def]
    from sagittal.synthesis.rolling import boundaries

    toe, heel = SoleGeometry(foot).edges
    want = [toe.theta, 0.0, heel.theta] if foot is FOOT else [toe.theta, heel.theta]
    np.testing.assert_allclose([float(b) for b in boundaries(sole_shape(foot))], want, atol=1e-12)
