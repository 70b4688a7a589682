"""Validation of body parameters: each kind of invalid value names field, value and range."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

import sagittal as sg
from sagittal.params import EllipseSole, Foot, JointFriction, Segment, TwoArcSole

BODY = sg.presets.winter_subject()
THIGH = BODY.right_leg.thigh
FOOT = BODY.right_leg.foot


@pytest.mark.parametrize(("change", "pattern"), [
    ({"mass_kg": 0.0}, r"mass_kg = 0\.0: expected a finite number > 0 \(kg\)"),
    ({"mass_kg": -5.0}, r"mass_kg = -5\.0: expected a finite number > 0 \(kg\)"),
    ({"length_m": -0.1}, r"length_m = -0\.1: expected a finite number > 0 \(m\)"),
    ({"inertia_com_kg_m2": 0.0}, r"inertia_com_kg_m2 = 0\.0: expected a finite number > 0"),
    ({"mass_kg": math.nan}, r"mass_kg = nan: expected a finite number \(kg\)"),
    ({"length_m": math.inf}, r"length_m = inf: expected a finite number \(m\)"),
    ({"com_from_proximal_m": 0.5},
     r"com_from_proximal_m = 0\.5: expected a value in \[0, 0\.3136\] m \(the centre of mass must lie"),
    ({"com_from_proximal_m": -0.01}, r"com_from_proximal_m = -0\.01: expected a value in \[0, 0\.3136\]"),
    ({"mass_kg": "heavy"}, r"mass_kg = 'heavy': expected a number \(kg\)"),
])
def test_invalid_segment_values_are_named(change: dict[str, object], pattern: str) -> None:
    with pytest.raises(sg.ParameterError, match=pattern):
        replace(THIGH, **change)


def test_foot_centre_of_mass_must_lie_between_heel_and_toe() -> None:
    expected = r"com_forward_m = 0\.5: expected a value in \[-0\.0595, 0\.16"
    with pytest.raises(sg.ParameterError, match=expected):
        replace(FOOT, com_forward_m=0.5)
    expected = r"com_below_ankle_m = 0\.2: .*between the ankle and the sole"
    with pytest.raises(sg.ParameterError, match=expected):
        replace(FOOT, com_below_ankle_m=0.2)


def test_sole_parameters_are_checked() -> None:
    with pytest.raises(sg.ParameterError, match=r"heel_radius_m = -0\.1: expected a finite number > 0"):
        TwoArcSole(heel_radius_m=-0.1, toe_radius_m=0.3, contact_forward_m=0.0)
    with pytest.raises(sg.ParameterError, match=r"semi_axis_vertical_m = 0\.0"):
        EllipseSole(semi_axis_forward_m=0.1, semi_axis_vertical_m=0.0, center_forward_m=0.0)
    with pytest.raises(sg.ParameterError, match=r"sole\.contact_forward_m = 0\.5: .*between heel and toe"):
        replace(FOOT, sole=TwoArcSole(0.1, 0.3, 0.5))


def test_friction_may_be_zero_but_not_negative() -> None:
    JointFriction(0.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(sg.ParameterError, match=r"knee = -1\.0: expected a finite number >= 0"):
        JointFriction(ankle=0.1, knee=-1.0, hip=0.1, shoulder=0.1, elbow=0.1)


def test_parameters_are_frozen() -> None:
    with pytest.raises(AttributeError):
        THIGH.mass_kg = 1.0  # type: ignore[misc]


def test_total_mass_of_winter_subject_is_56_7_kg() -> None:
    assert BODY.total_mass_kg == pytest.approx(56.7, abs=1e-3)
    assert sg.presets.adult(70.0, 1.75).total_mass_kg == pytest.approx(70.0, rel=1e-12)


@pytest.mark.parametrize(("mass", "height", "field"), [(0.0, 1.7, "mass_kg"), (70.0, -1.0, "height_m"),
                                                       (math.nan, 1.7, "mass_kg")])
def test_adult_rejects_impossible_sizes(mass: float, height: float, field: str) -> None:
    with pytest.raises(sg.ParameterError, match=field):
        sg.presets.adult(mass, height)


def test_segment_and_foot_types_are_exported() -> None:
    assert isinstance(THIGH, Segment) and isinstance(FOOT, Foot)


def test_masses_scale_and_lengths_stay() -> None:
    body = sg.presets.winter_subject()
    heavier = body.with_masses_scaled(1.1)
    assert heavier.total_mass_kg == pytest.approx(1.1 * body.total_mass_kg, rel=1e-12)
    foot, heavier_foot = body.right_leg.foot, heavier.right_leg.foot
    assert heavier_foot.inertia_com_kg_m2 == pytest.approx(1.1 * foot.inertia_com_kg_m2)
    assert heavier.leg_length_m == body.leg_length_m
    assert heavier.trunk.length_m == body.trunk.length_m
    with pytest.raises(sg.errors.ParameterError, match="factor"):
        body.with_masses_scaled(0.0)


def test_leg_by_side() -> None:
    body = sg.presets.adult(70.0, 1.75)
    assert body.leg("right") is body.right_leg and body.leg("left") is body.left_leg
    with pytest.raises(sg.errors.ParameterError, match="side"):
        body.leg("middle")
