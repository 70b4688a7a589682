"""The rolling geometry of the Fig. 7 soles (:mod:`sagittal.model.soles`) as CasADi expressions.

The optimiser needs the support height h(θ), its derivatives and the no-slip integral H(θ) as
differentiable expressions of the foot angle θ, and (with ``--optimise-sole``) of the sole's
shape. :func:`support` gives, at foot angle θ [rad], ``(h, h′, h″, H)`` [m, m/rad, m/rad², m]:
rolling on the sole between its edges, pivoting on the toe (heel) edge past them, the same
branches as :meth:`sagittal.model.soles.SoleGeometry.support` (a test holds them equal):

* two arcs: h = r − (s c_x + c c_y), h′ = −(c c_x − s c_y), h″ = s c_x + c c_y,
  H = r θ + c c_x − s c_y, with the heel arc (radius r_heel) for θ ≥ 0 and the toe arc for
  θ < 0, c_y = r − ankle height; the edges where the contact point c_x − r sin θ reaches the toe
  (heel) are θ = asin((c_x − toe)/r_toe) (asin((c_x + heel)/r_heel));
* ellipse (semi-axes a along, b normal to the foot, centre e_x ahead of the ankle,
  e_y = b − ankle height): h = S − (s e_x + c e_y) with S = √(a² s² + b² c²); H = c e_x − s e_y +
  ∫₀^θ S, by :data:`QUADRATURE_POINTS`-point Gauss–Legendre quadrature (soles.py uses the
  incomplete elliptic integral, which CasADi does not have; S is analytic, and the test measures
  the difference); the edges where the contact point e_x − a² s / S reaches x_e solve in closed
  form: tan θ = d b / (a √(a² − d²)), d = e_x − x_e;
* an edge pivot at foot-frame point p: h = −(s p_x + c p_y), h′ = −(c p_x − s p_y), h″ = −h,
  H = H_edge + (c p_x − s p_y) − (its value at the edge).

Shape values may be floats or CasADi expressions (the sole as decision variables).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from sagittal.params.body import EllipseSole, Foot, TwoArcSole

__all__ = ["QUADRATURE_POINTS", "SoleShape", "boundaries", "edges", "sole_shape", "support"]

#: Gauss–Legendre points of the ellipse's no-slip integral ∫₀^θ S.
QUADRATURE_POINTS = 12

Scalar = Any  # float or casadi.SX/MX


@dataclass(frozen=True)
class SoleShape:
    """A foot's sole for the CasADi geometry: the profile and the foot's outline.

    Attributes
    ----------
    kind : {"two_arcs", "ellipse"}
    parameters : tuple
        two arcs: (heel radius, toe radius, contact forward) [m]; ellipse: (semi-axis forward,
        semi-axis vertical, centre forward) [m]. Floats or CasADi expressions.
    ankle_height, heel, toe : float
        The foot's ankle height above the flat sole and its heel and toe distances from the
        ankle [m] (:class:`~sagittal.params.body.Foot`).
    """

    kind: str
    parameters: tuple[Scalar, Scalar, Scalar]
    ankle_height: float
    heel: float
    toe: float


def sole_shape(foot: Foot) -> SoleShape:
    """The :class:`SoleShape` of a foot's sole, with its numeric parameters."""
    sole = foot.sole
    if isinstance(sole, TwoArcSole):
        params = (sole.heel_radius_m, sole.toe_radius_m, sole.contact_forward_m)
    else:
        assert isinstance(sole, EllipseSole)
        params = (sole.semi_axis_forward_m, sole.semi_axis_vertical_m, sole.center_forward_m)
    return SoleShape(sole.kind, params, foot.ankle_height_m, foot.heel_m, foot.toe_m)


def _two_arc_rolling(shape: SoleShape, theta: Scalar, heel_side: bool | Scalar
                     ) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    r_heel, r_toe, cx = shape.parameters
    r = ca.if_else(heel_side, r_heel, r_toe) if not isinstance(heel_side, bool) else (
        r_heel if heel_side else r_toe)
    cy = r - shape.ankle_height
    s, c = ca.sin(theta), ca.cos(theta)
    rot_y = s * cx + c * cy
    return r - rot_y, -(c * cx - s * cy), rot_y, r * theta + c * cx - s * cy


def _ellipse_rolling(shape: SoleShape, theta: Scalar) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    a, b, ex = shape.parameters
    ey = b - shape.ankle_height
    k = a * a - b * b
    s, c = ca.sin(theta), ca.cos(theta)
    S = ca.sqrt(a * a * s * s + b * b * c * c)
    h = -(s * ex + c * ey) + S
    dh = -(c * ex - s * ey) + k * s * c / S
    ddh = (s * ex + c * ey) + k * (c * c - s * s) / S - k * k * s * s * c * c / S**3
    nodes, weights = np.polynomial.legendre.leggauss(QUADRATURE_POINTS)
    integral = 0.0
    for x, w in zip(nodes, weights, strict=True):
        t = 0.5 * theta * (x + 1.0)
        integral = integral + 0.5 * w * ca.sqrt(a * a * ca.sin(t) ** 2 + b * b * ca.cos(t) ** 2)
    return h, dh, ddh, c * ex - s * ey + theta * integral


def _rolling(shape: SoleShape, theta: Scalar) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    if shape.kind == "two_arcs":
        return _two_arc_rolling(shape, theta, theta >= 0)
    return _ellipse_rolling(shape, theta)


def _edge_angle(shape: SoleShape, x_edge: float) -> Scalar:
    """Foot angle at which the rolling contact point reaches foot-frame x = x_edge [rad]."""
    p0, p1, p2 = shape.parameters
    if shape.kind == "two_arcs":
        radius = p1 if x_edge > 0 else p0  # the toe arc carries heel-up angles, θ < 0
        return ca.asin((p2 - x_edge) / radius)
    a, b, ex = p0, p1, p2
    d = ex - x_edge
    return ca.atan(d * b / (a * ca.sqrt(a * a - d * d)))


def edges(shape: SoleShape) -> tuple[tuple[Scalar, Scalar, Scalar, Scalar], ...]:
    """(θ_edge, p_x, p_y, H_edge) of the toe edge, then the heel edge [rad, m, m, m]."""
    out = []
    for x_edge, heel_side in ((shape.toe, False), (-shape.heel, True)):
        theta = _edge_angle(shape, x_edge)
        if shape.kind == "two_arcs":
            h, dh, _, H = _two_arc_rolling(shape, theta, heel_side)
        else:
            h, dh, _, H = _ellipse_rolling(shape, theta)
        s, c = ca.sin(theta), ca.cos(theta)
        # World contact − ankle = (−h′, −h) = R(θ) p  ⇒  p = R(θ)ᵀ (−h′, −h).
        out.append((theta, c * -dh + s * -h, -s * -dh + c * -h, H))
    return tuple(out)


def _pivot(edge: tuple[Scalar, Scalar, Scalar, Scalar], theta: Scalar
           ) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    theta_e, px, py, H_e = edge
    s, c = ca.sin(theta), ca.cos(theta)
    se, ce = ca.sin(theta_e), ca.cos(theta_e)
    h = -(s * px + c * py)
    return h, -(c * px - s * py), -h, H_e + (c * px - s * py) - (ce * px - se * py)


def support(shape: SoleShape, theta: Scalar) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    """(h, h′, h″, H) at foot angle θ: rolling between the edges, pivoting past them.

    Parameters
    ----------
    shape : SoleShape
    theta : float or casadi expression
        The foot's absolute angle [rad].

    Returns
    -------
    tuple of 4 casadi expressions
        h [m], h′ [m/rad], h″ [m/rad²], H [m].
    """
    toe, heel = edges(shape)
    rolling = _rolling(shape, theta)
    on_toe, on_heel = _pivot(toe, theta), _pivot(heel, theta)
    return tuple(ca.if_else(theta < toe[0], t, ca.if_else(theta > heel[0], hh, r))
                 for t, hh, r in zip(on_toe, on_heel, rolling, strict=True))


def boundaries(shape: SoleShape) -> tuple[Scalar, ...]:
    """The foot angles where :func:`support` changes branch, increasing [rad]: the toe edge,
    the arcs' junction (0, two arcs only) and the heel edge. Between consecutive ones (and
    beyond the ends) h, h′ are one smooth formula; at them h″ jumps."""
    toe, heel = edges(shape)
    return (toe[0], 0.0, heel[0]) if shape.kind == "two_arcs" else (toe[0], heel[0])
