"""Built-in bodies: Winter's 56.7 kg subject and an adult scaled from anthropometric fractions.

Sources
-------
- Winter DA (2009). *Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley.
  Table 4.1 (segment mass, centre-of-mass and radius-of-gyration fractions, after Dempster),
  Fig. 4.1 (segment lengths as fractions of body height, after Drillis & Contini) and
  Appendix A (one subject, 56.7 kg, walking at 1.41 m/s).

The subject's figures below were computed from Appendix A by ``scripts/derive_winter_subject.py``
and are committed so that the preset works without the data; a test holds them to the script.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from sagittal.errors import ParameterError
from sagittal.params.body import (
    Arm,
    BodyParameters,
    Foot,
    JointFriction,
    Leg,
    Segment,
    TwoArcSole,
)

__all__ = ["ADULT_HEIGHT_M", "ADULT_MASS_KG", "DEFAULT_FRICTION", "PRESETS", "WINTER_SUBJECT_FIGURES",
           "adult", "winter_subject"]

#: Joint viscous friction used by the presets [N·m·s/rad]. The paper gives no values; these are
#: of the order of a geared robot joint's viscous loss and small against the gait torques
#: (≤ 1 N·m at 6 rad/s). Pass ``friction=`` to choose others.
DEFAULT_FRICTION = JointFriction(ankle=0.15, knee=0.15, hip=0.15, shoulder=0.05, elbow=0.05)

#: Winter (2009) Table 4.1: (mass fraction of body mass, COM fraction from the proximal end,
#: radius of gyration about the COM as a fraction of segment length).
_TABLE_4_1 = {
    "foot": (0.0145, 0.5, 0.475),
    "leg": (0.0465, 0.433, 0.302),
    "thigh": (0.100, 0.433, 0.323),
    "trunk_head_neck": (0.578, 0.66, 0.503),
    "upper_arm": (0.028, 0.436, 0.322),
    "forearm_hand": (0.022, 0.682, 0.468),  # fractions of the forearm length (elbow-wrist)
}

#: Winter (2009) Fig. 4.1: segment lengths as fractions of body height.
_LENGTH_FRACTIONS = {
    "thigh": 0.530 - 0.285,  # greater trochanter to knee
    "shank": 0.285 - 0.039,  # knee to ankle
    "ankle_height": 0.039,
    "foot_length": 0.152,
    "trunk": 0.818 - 0.530,  # greater trochanter to shoulder (glenohumeral) joint
    "upper_arm": 0.186,
    "forearm": 0.146,
    "hand": 0.108,
}

#: Winter (2009) App. A subject, from ``scripts/derive_winter_subject.py`` (SI units).
WINTER_SUBJECT_FIGURES = {
    "body_mass_kg": 56.7,
    "foot_ankle_height_m": 0.0969,
    "foot_heel_m": 0.0595,
    "foot_toe_m": 0.167465,
    "foot_com_forward_m": 0.048694,
    "foot_com_below_ankle_m": 0.030576,
    "trunk_length_m": 0.470152,
    "thigh_mass_kg": 5.67,
    "thigh_length_m": 0.3136,
    "thigh_inertia_com_kg_m2": 0.05816,
    "shank_mass_kg": 2.6366,
    "shank_length_m": 0.4168,
    "shank_inertia_com_kg_m2": 0.04177,
    "foot_mass_kg": 0.8222,
    "foot_inertia_com_kg_m2": 0.00273,
}

#: Sole arcs as fractions of foot length (project choice; the paper gives no radii). The toe arc
#: approximates the human roll-over shape, a radius of roughly a third of leg length.
_HEEL_RADIUS_PER_FOOT_LENGTH = 0.45
_TOE_RADIUS_PER_FOOT_LENGTH = 1.5


def _segment(fractions: tuple[float, float, float], mass_kg: float, length_m: float,
             fraction_length_m: float | None = None) -> Segment:
    mass_fraction, com_fraction, gyration_fraction = fractions
    ref = length_m if fraction_length_m is None else fraction_length_m
    mass = mass_fraction * mass_kg
    return Segment(mass_kg=mass, length_m=length_m, com_from_proximal_m=com_fraction * ref,
                   inertia_com_kg_m2=mass * (gyration_fraction * ref) ** 2)


def _arm(mass_kg: float, height_m: float) -> Arm:
    forearm = _LENGTH_FRACTIONS["forearm"] * height_m
    return Arm(
        upper_arm=_segment(_TABLE_4_1["upper_arm"], mass_kg, _LENGTH_FRACTIONS["upper_arm"] * height_m),
        forearm_hand=_segment(_TABLE_4_1["forearm_hand"], mass_kg,
                              forearm + _LENGTH_FRACTIONS["hand"] * height_m, forearm),
    )


def _two_arc_sole(foot_length_m: float) -> TwoArcSole:
    return TwoArcSole(heel_radius_m=_HEEL_RADIUS_PER_FOOT_LENGTH * foot_length_m,
                      toe_radius_m=_TOE_RADIUS_PER_FOOT_LENGTH * foot_length_m,
                      contact_forward_m=0.0)


def _body(name: str, trunk: Segment, leg: Leg, arm: Arm, friction: JointFriction) -> BodyParameters:
    return BodyParameters(name=name, trunk=trunk, right_leg=leg, left_leg=leg, right_arm=arm,
                          left_arm=arm, friction=friction)


def winter_subject(friction: JointFriction = DEFAULT_FRICTION) -> BodyParameters:
    """Winter's (2009, App. A) 56.7 kg subject, symmetric left and right.

    Legs from the subject's marker-based segment lengths with Table 4.1 mass, COM and inertia;
    foot geometry from the markers in foot-flat; trunk length from the tabulated ½HAT COM; the
    height the arms scale with is estimated as trunk length / 0.288 (Fig. 4.1), since the
    subject's height is not in the tables.
    """
    f = WINTER_SUBJECT_FIGURES
    mass = f["body_mass_kg"]
    height_estimate = f["trunk_length_m"] / _LENGTH_FRACTIONS["trunk"]
    foot_length = f["foot_heel_m"] + f["foot_toe_m"]
    leg = Leg(
        thigh=Segment(f["thigh_mass_kg"], f["thigh_length_m"],
                      _TABLE_4_1["thigh"][1] * f["thigh_length_m"], f["thigh_inertia_com_kg_m2"]),
        shank=Segment(f["shank_mass_kg"], f["shank_length_m"],
                      _TABLE_4_1["leg"][1] * f["shank_length_m"], f["shank_inertia_com_kg_m2"]),
        foot=Foot(mass_kg=f["foot_mass_kg"], inertia_com_kg_m2=f["foot_inertia_com_kg_m2"],
                  ankle_height_m=f["foot_ankle_height_m"], heel_m=f["foot_heel_m"],
                  toe_m=f["foot_toe_m"], com_forward_m=f["foot_com_forward_m"],
                  com_below_ankle_m=f["foot_com_below_ankle_m"], sole=_two_arc_sole(foot_length)),
    )
    trunk = _segment(_TABLE_4_1["trunk_head_neck"], mass, f["trunk_length_m"])
    return _body("winter_subject", trunk, leg, _arm(mass, height_estimate), friction)


def adult(mass_kg: float, height_m: float,
          friction: JointFriction = DEFAULT_FRICTION) -> BodyParameters:
    """An adult scaled from Winter's anthropometric fractions (Table 4.1, Fig. 4.1).

    Parameters
    ----------
    mass_kg : float
        Body mass [kg], in (0, 500].
    height_m : float
        Body height [m], in (0, 3].
    """
    for field, value, high, unit in (("mass_kg", mass_kg, 500.0, "kg"),
                                     ("height_m", height_m, 3.0, "m")):
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 < value <= high:
            raise ParameterError(field, value, f"a number in (0, {high:g}] {unit}")
    lf = _LENGTH_FRACTIONS
    foot_length = lf["foot_length"] * height_m
    heel_share = WINTER_SUBJECT_FIGURES["foot_heel_m"] / (
        WINTER_SUBJECT_FIGURES["foot_heel_m"] + WINTER_SUBJECT_FIGURES["foot_toe_m"])
    heel = heel_share * foot_length
    ankle_height = lf["ankle_height"] * height_m
    foot_mass, foot_com_fraction, foot_gyration = _TABLE_4_1["foot"]
    # Table 4.1 defines the foot between malleolus and 2nd metatarsal head: its COM is their
    # midpoint; the MT2 head is taken at 0.8 of the ankle-to-toe distance, on the sole.
    mt2_forward = 0.8 * (foot_length - heel)
    foot_segment_length = math.hypot(mt2_forward, ankle_height)  # LMAL-MT2, Table 4.1's length
    foot = Foot(
        mass_kg=foot_mass * mass_kg,
        inertia_com_kg_m2=foot_mass * mass_kg * (foot_gyration * foot_segment_length) ** 2,
        ankle_height_m=ankle_height, heel_m=heel, toe_m=foot_length - heel,
        com_forward_m=foot_com_fraction * mt2_forward,
        com_below_ankle_m=foot_com_fraction * ankle_height,
        sole=_two_arc_sole(foot_length),
    )
    leg = Leg(thigh=_segment(_TABLE_4_1["thigh"], mass_kg, lf["thigh"] * height_m),
              shank=_segment(_TABLE_4_1["leg"], mass_kg, lf["shank"] * height_m), foot=foot)
    trunk = _segment(_TABLE_4_1["trunk_head_neck"], mass_kg, lf["trunk"] * height_m)
    return _body(f"adult_{mass_kg:g}kg_{height_m:g}m", trunk, leg, _arm(mass_kg, height_m), friction)


#: The ``adult`` preset's size (a 70 kg, 1.75 m adult: Winter's Table 4.1 scaled).
ADULT_MASS_KG = 70.0
ADULT_HEIGHT_M = 1.75

#: The built-in bodies by name, as the command line and walk configurations name them.
PRESETS: dict[str, Callable[[], BodyParameters]] = {
    "winter_subject": winter_subject,
    "adult": lambda: adult(ADULT_MASS_KG, ADULT_HEIGHT_M),
}
