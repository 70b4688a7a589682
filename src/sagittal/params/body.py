"""Body parameters: frozen, validated dataclasses in SI units.

A body has 11 rigid segments: head/neck/trunk, and per side thigh, shank, foot, upper arm and
forearm+hand. Long segments hang from (or, for the trunk, stand on) their proximal joint along
their own axis; the foot is a rigid body with a 2-D centre of mass and a sole profile (paper,
Fig. 7). Every value is checked on construction; an invalid one raises
:class:`~sagittal.errors.ParameterError` naming the field, the value and the allowed range.
Variants come from :func:`dataclasses.replace`, which validates again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import ClassVar

from sagittal.errors import ParameterError

__all__ = [
    "Arm",
    "BodyParameters",
    "EllipseSole",
    "Foot",
    "JointFriction",
    "Leg",
    "Segment",
    "Sole",
    "TwoArcSole",
]


#: The largest magnitude a body parameter may have, by unit: a segment of a walking robot or
#: person, with room to spare. A value past it (e.g. 1e300) is a typo, not a body.
_PLAUSIBLE = {"kg": 1e3, "m": 10.0, "kg m^2": 1e3, "N m s/rad": 1e4}


def _finite(field: str, value: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(field, value, f"a number ({unit})")
    if not math.isfinite(value):
        raise ParameterError(field, value, f"a finite number ({unit})")
    limit = _PLAUSIBLE.get(unit, 1e6)
    if abs(value) > limit:
        raise ParameterError(field, value, f"a number of a body's size, within ±{limit:g} ({unit})")
    return float(value)


def _positive(field: str, value: float, unit: str) -> None:
    if _finite(field, value, unit) <= 0.0:
        raise ParameterError(field, value, f"a finite number > 0 ({unit})")


def _non_negative(field: str, value: float, unit: str) -> None:
    if _finite(field, value, unit) < 0.0:
        raise ParameterError(field, value, f"a finite number >= 0 ({unit})")


def _within(field: str, value: float, low: float, high: float, unit: str, why: str) -> None:
    v = _finite(field, value, unit)
    if not low <= v <= high:
        raise ParameterError(field, value, f"a value in [{low:.6g}, {high:.6g}] {unit} ({why})")


@dataclass(frozen=True)
class Segment:
    """A long segment (trunk, thigh, shank, upper arm, forearm+hand).

    Parameters
    ----------
    mass_kg : float
        Mass [kg], > 0.
    length_m : float
        Distance from the proximal joint to the distal joint (or the segment's end) [m], > 0.
    com_from_proximal_m : float
        Centre of mass on the segment axis, measured from the proximal joint [m], in
        ``[0, length_m]``. The trunk's proximal joint is the hip; the limbs' is the upper joint.
    inertia_com_kg_m2 : float
        Moment of inertia about the centre of mass, normal to the sagittal plane [kg·m²], > 0.
    """

    mass_kg: float
    length_m: float
    com_from_proximal_m: float
    inertia_com_kg_m2: float

    def __post_init__(self) -> None:
        _positive("mass_kg", self.mass_kg, "kg")
        _positive("length_m", self.length_m, "m")
        _positive("inertia_com_kg_m2", self.inertia_com_kg_m2, "kg m^2")
        _within("com_from_proximal_m", self.com_from_proximal_m, 0.0, self.length_m, "m",
                "the centre of mass must lie on the segment, between its joints")

    @property
    def com_from_distal_m(self) -> float:
        """Centre of mass measured from the distal end [m]."""
        return self.length_m - self.com_from_proximal_m


@dataclass(frozen=True)
class TwoArcSole:
    """Sole of two circular arcs of different radii (paper, Fig. 7a).

    In the neutral pose (foot angle 0) the sole touches flat ground at one point, ``contact_forward_m``
    ahead of the ankle, where both arcs have their common horizontal tangent. The heel arc carries
    the contact while the foot is rotated toe-up (CCW), the toe arc while it is heel-up.

    Parameters
    ----------
    heel_radius_m, toe_radius_m : float
        Radii of the heel-side and toe-side arcs [m], > 0.
    contact_forward_m : float
        Forward position of the arcs' common lowest point relative to the ankle [m].
    """

    kind: ClassVar[str] = "two_arcs"
    heel_radius_m: float
    toe_radius_m: float
    contact_forward_m: float

    def __post_init__(self) -> None:
        _positive("heel_radius_m", self.heel_radius_m, "m")
        _positive("toe_radius_m", self.toe_radius_m, "m")
        _finite("contact_forward_m", self.contact_forward_m, "m")


@dataclass(frozen=True)
class EllipseSole:
    """Sole shaped as an elliptic cylinder (paper, Fig. 7b).

    The ellipse's axes are aligned with the foot; its lowest point in the neutral pose is at the
    sole level, ``center_forward_m`` ahead of the ankle.

    Parameters
    ----------
    semi_axis_forward_m : float
        Semi-axis along the foot [m], > 0.
    semi_axis_vertical_m : float
        Semi-axis normal to the foot [m], > 0.
    center_forward_m : float
        Forward position of the ellipse's centre relative to the ankle [m].
    """

    kind: ClassVar[str] = "ellipse"
    semi_axis_forward_m: float
    semi_axis_vertical_m: float
    center_forward_m: float

    def __post_init__(self) -> None:
        _positive("semi_axis_forward_m", self.semi_axis_forward_m, "m")
        _positive("semi_axis_vertical_m", self.semi_axis_vertical_m, "m")
        _finite("center_forward_m", self.center_forward_m, "m")


Sole = TwoArcSole | EllipseSole


@dataclass(frozen=True)
class Foot:
    """The foot: a rigid body below the ankle, with a sole profile.

    Foot-frame coordinates have their origin at the ankle joint, x forward along the sole and y
    up, and coincide with the world axes in the neutral pose (foot angle 0, sole flat).

    Parameters
    ----------
    mass_kg : float
        Mass [kg], > 0.
    inertia_com_kg_m2 : float
        Centroidal moment of inertia normal to the plane [kg·m²], > 0.
    ankle_height_m : float
        Height of the ankle joint above the flat sole [m], > 0.
    heel_m : float
        Distance of the heel behind the ankle [m], > 0.
    toe_m : float
        Distance of the toe ahead of the ankle [m], > 0.
    com_forward_m : float
        Centre of mass ahead of the ankle [m], in ``[-heel_m, toe_m]``.
    com_below_ankle_m : float
        Centre of mass below the ankle [m], in ``[0, ankle_height_m]``.
    sole : TwoArcSole or EllipseSole
        Sole profile for rolling contact. A flat, pinned foot uses heel and toe only.
    """

    mass_kg: float
    inertia_com_kg_m2: float
    ankle_height_m: float
    heel_m: float
    toe_m: float
    com_forward_m: float
    com_below_ankle_m: float
    sole: Sole

    def __post_init__(self) -> None:
        _positive("mass_kg", self.mass_kg, "kg")
        _positive("inertia_com_kg_m2", self.inertia_com_kg_m2, "kg m^2")
        _positive("ankle_height_m", self.ankle_height_m, "m")
        _positive("heel_m", self.heel_m, "m")
        _positive("toe_m", self.toe_m, "m")
        _within("com_forward_m", self.com_forward_m, -self.heel_m, self.toe_m, "m",
                "the centre of mass must lie between heel and toe")
        _within("com_below_ankle_m", self.com_below_ankle_m, 0.0, self.ankle_height_m, "m",
                "the centre of mass must lie between the ankle and the sole")
        if not isinstance(self.sole, TwoArcSole | EllipseSole):
            raise ParameterError("sole", self.sole, "a TwoArcSole or an EllipseSole")
        forward = (self.sole.contact_forward_m if isinstance(self.sole, TwoArcSole)
                   else self.sole.center_forward_m)
        name = "contact_forward_m" if isinstance(self.sole, TwoArcSole) else "center_forward_m"
        try:
            _within(name, forward, -self.heel_m, self.toe_m, "m",
                    "the sole's lowest point must lie between heel and toe")
        except ParameterError as err:
            raise err.within("sole") from None

    @property
    def length_m(self) -> float:
        """Heel-to-toe length [m]."""
        return self.heel_m + self.toe_m


@dataclass(frozen=True)
class Leg:
    """One leg: thigh (hip to knee), shank (knee to ankle) and foot."""

    thigh: Segment
    shank: Segment
    foot: Foot


@dataclass(frozen=True)
class Arm:
    """One arm: upper arm (shoulder to elbow) and forearm with hand (elbow to fingertip)."""

    upper_arm: Segment
    forearm_hand: Segment


@dataclass(frozen=True)
class JointFriction:
    """Viscous joint friction coefficients [N·m·s/rad], each >= 0, the same on both sides.

    They enter through the Rayleigh dissipation function R = ½ Σ b θ̇² of the relative joint
    angular velocities (paper, eq. 8).
    """

    ankle: float
    knee: float
    hip: float
    shoulder: float
    elbow: float

    def __post_init__(self) -> None:
        for f in fields(self):
            _non_negative(f.name, getattr(self, f.name), "N m s/rad")


@dataclass(frozen=True)
class BodyParameters:
    """All parameters of a planar 11-segment biped.

    Parameters
    ----------
    name : str
        A label for reports.
    trunk : Segment
        Head, neck and trunk, from the hip joint (proximal) up to the shoulder joint (distal).
    right_leg, left_leg : Leg
    right_arm, left_arm : Arm
    friction : JointFriction
    """

    name: str
    trunk: Segment
    right_leg: Leg
    left_leg: Leg
    right_arm: Arm
    left_arm: Arm
    friction: JointFriction

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError("name", self.name, "a non-empty string")

    @property
    def total_mass_kg(self) -> float:
        """Sum of the 11 segment masses [kg]."""
        return sum(m for _, m in self.segment_masses())

    def segment_masses(self) -> list[tuple[str, float]]:
        """Name and mass [kg] of each segment, in :class:`~sagittal.conventions.FullSegment` order."""
        out = [("trunk", self.trunk.mass_kg)]
        for side, leg in (("right", self.right_leg), ("left", self.left_leg)):
            out += [(f"{side}_thigh", leg.thigh.mass_kg), (f"{side}_shank", leg.shank.mass_kg),
                    (f"{side}_foot", leg.foot.mass_kg)]
        for side, arm in (("right", self.right_arm), ("left", self.left_arm)):
            out += [(f"{side}_upper_arm", arm.upper_arm.mass_kg),
                    (f"{side}_forearm_hand", arm.forearm_hand.mass_kg)]
        return out

    @property
    def leg_length_m(self) -> float:
        """LL of the paper's Fig. 15: thigh + shank + ankle height of the right leg [m]."""
        leg = self.right_leg
        return leg.thigh.length_m + leg.shank.length_m + leg.foot.ankle_height_m

    def leg(self, side: str) -> Leg:
        """The ``"right"`` or ``"left"`` leg."""
        if side == "right":
            return self.right_leg
        if side == "left":
            return self.left_leg
        raise ParameterError("side", side, "'right' or 'left'")

    def with_masses_scaled(self, factor: float) -> BodyParameters:
        """The same body with every segment's mass and inertia times ``factor`` (a controller
        model's mass mismatch: lengths and centres of mass unchanged).

        Raises
        ------
        ParameterError
            ``factor`` not a finite number > 0.
        """
        if not (isinstance(factor, int | float) and math.isfinite(factor) and factor > 0.0):
            raise ParameterError("factor", factor, "a finite number > 0")

        def seg(x: Segment) -> Segment:
            return replace(x, mass_kg=x.mass_kg * factor, inertia_com_kg_m2=x.inertia_com_kg_m2 * factor)

        def leg(x: Leg) -> Leg:
            foot = replace(x.foot, mass_kg=x.foot.mass_kg * factor,
                           inertia_com_kg_m2=x.foot.inertia_com_kg_m2 * factor)
            return replace(x, thigh=seg(x.thigh), shank=seg(x.shank), foot=foot)

        def arm(x: Arm) -> Arm:
            return replace(x, upper_arm=seg(x.upper_arm), forearm_hand=seg(x.forearm_hand))

        return replace(self, trunk=seg(self.trunk), right_leg=leg(self.right_leg),
                       left_leg=leg(self.left_leg), right_arm=arm(self.right_arm),
                       left_arm=arm(self.left_arm))
