"""Rolling geometry of the sole profiles of Fig. 7 on flat ground.

For a convex sole rigidly attached to the foot, everything rolling contact needs is the
*support height* h(θ): the height of the ankle above the sole's lowest point when the foot is
at absolute angle θ (CCW). With a = ankle and c = contact point on flat ground:

* vertical (holonomic):          a_y − h(θ) = ground height,
* contact point:                  c_x − a_x = −h′(θ),
* no slip (the material point at the contact is at rest):  ȧ_x + h(θ) θ̇ = 0, which integrates
  to a_x + H(θ) = const with H′ = h.

h, h′, h″ and H are closed-form for both profiles (for the ellipse H needs the incomplete
elliptic integral of the second kind, from scipy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.special import ellipeinc

from sagittal.errors import ContactError
from sagittal.params.body import EllipseSole, Foot, TwoArcSole

__all__ = ["SoleGeometry", "sole_geometry"]


@dataclass(frozen=True)
class SoleGeometry:
    """h(θ) and its derivatives for one foot. Coordinates: foot frame, origin at the ankle."""

    foot: Foot

    def _arc(self, theta: float) -> tuple[float, float, float]:
        """(radius, centre x, centre y) of the arc in contact at foot angle θ."""
        sole = self.foot.sole
        assert isinstance(sole, TwoArcSole)
        radius = sole.heel_radius_m if theta >= 0.0 else sole.toe_radius_m
        return radius, sole.contact_forward_m, radius - self.foot.ankle_height_m

    def contact_forward(self, theta: float) -> float:
        """Foot-frame x of the contact point [m] at foot angle θ."""
        sole = self.foot.sole
        if isinstance(sole, TwoArcSole):
            r, cx, _ = self._arc(theta)
            return cx - r * math.sin(theta)
        a, b = sole.semi_axis_forward_m, sole.semi_axis_vertical_m
        s, c = math.sin(theta), math.cos(theta)
        return sole.center_forward_m - a * a * s / math.sqrt(a * a * s * s + b * b * c * c)

    def check_range(self, theta: float) -> None:
        """Raise :class:`ContactError` if the contact point has left the sole (past heel or toe)."""
        x = self.contact_forward(theta)
        if not -self.foot.heel_m <= x <= self.foot.toe_m:
            edge = "heel" if x < 0 else "toe"
            raise ContactError(
                f"rolling contact left the sole at the {edge}: foot angle {math.degrees(theta):.1f}°"
                f" puts the contact {x:+.4f} m from the ankle, outside "
                f"[{-self.foot.heel_m:.4f}, {self.foot.toe_m:.4f}] m")

    def height(self, theta: float) -> tuple[float, float, float]:
        """h(θ), h′(θ), h″(θ) [m, m/rad, m/rad²]."""
        sole = self.foot.sole
        s, c = math.sin(theta), math.cos(theta)
        if isinstance(sole, TwoArcSole):
            r, cx, cy = self._arc(theta)
            rot_y = s * cx + c * cy
            return r - rot_y, -(c * cx - s * cy), rot_y
        assert isinstance(sole, EllipseSole)
        a, b = sole.semi_axis_forward_m, sole.semi_axis_vertical_m
        ex, ey = sole.center_forward_m, b - self.foot.ankle_height_m
        k = a * a - b * b
        S = math.sqrt(a * a * s * s + b * b * c * c)
        h = -(s * ex + c * ey) + S
        dh = -(c * ex - s * ey) + k * s * c / S
        ddh = (s * ex + c * ey) + k * (c * c - s * s) / S - k * k * s * s * c * c / S**3
        return h, dh, ddh

    def rolled(self, theta: float) -> float:
        """H(θ) = ∫₀^θ h dθ′ + H(0), the horizontal no-slip integral [m]."""
        sole = self.foot.sole
        s, c = math.sin(theta), math.cos(theta)
        if isinstance(sole, TwoArcSole):
            r, cx, cy = self._arc(theta)
            return r * theta + c * cx - s * cy
        a, b = sole.semi_axis_forward_m, sole.semi_axis_vertical_m
        ex, ey = sole.center_forward_m, b - self.foot.ankle_height_m
        # ∫ sqrt(a² sin² + b² cos²) dθ as an elliptic integral with parameter m in [0, 1).
        if a >= b:
            m = 1.0 - (b / a) ** 2
            arc = a * (ellipeinc(theta + math.pi / 2, m) - ellipeinc(math.pi / 2, m))
        else:
            m = 1.0 - (a / b) ** 2
            arc = b * ellipeinc(theta, m)
        return float(arc) + c * ex - s * ey


def sole_geometry(foot: Foot) -> SoleGeometry:
    """The rolling geometry of a foot's sole."""
    return SoleGeometry(foot)
