"""Map body parameters to the numeric parameter vectors of the generated kernels.

The parameter order is read from the generated modules, so that using a model never imports
sympy (the derivation runs only when the kernels are regenerated).
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError
from sagittal.model._generated.full import PARAMETER_NAMES as FULL_PARAMETERS
from sagittal.model._generated.reduced import PARAMETER_NAMES as REDUCED_PARAMETERS
from sagittal.params.body import Arm, BodyParameters, Leg, Segment

__all__ = ["full_parameter_vector", "reduced_parameter_dict", "reduced_parameter_vector"]

_SIDES = ("right", "left")


def _legs(body: BodyParameters, stance: str) -> tuple[Leg, Leg]:
    if stance not in _SIDES:
        raise ParameterError("stance", stance, "'right' or 'left'")
    return (body.right_leg, body.left_leg) if stance == "right" else (body.left_leg, body.right_leg)


def _check_equal_legs(stance: Leg, swing: Leg) -> None:
    """The reduced model (paper, eq. 6) uses one set of thigh and shank-length symbols."""
    pairs = [(f"thigh.{f.name}", getattr(stance.thigh, f.name), getattr(swing.thigh, f.name))
             for f in fields(Segment)]
    pairs.append(("shank.length_m", stance.shank.length_m, swing.shank.length_m))
    for name, a, b in pairs:
        if not math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0):
            raise ParameterError(f"swing_leg.{name}", b,
                                 f"{a!r}, the stance leg's value: the reduced model has one "
                                 "thigh and one shank length for both legs (use FullModel)")


def _lumped(parts: list[tuple[float, float, float, float]]) -> tuple[float, float, float]:
    """Mass, COM distance from the origin and centroidal inertia of rigidly joined parts.

    Each part is (mass, x, y, centroidal inertia) with (x, y) its COM relative to the origin.
    """
    mass = sum(m for m, *_ in parts)
    cx = sum(m * x for m, x, _, _ in parts) / mass
    cy = sum(m * y for m, _, y, _ in parts) / mass
    inertia = sum(i + m * ((x - cx) ** 2 + (y - cy) ** 2) for m, x, y, i in parts)
    return mass, math.hypot(cx, cy), inertia


def _hat_parts(body: BodyParameters) -> list[tuple[float, float, float, float]]:
    """Trunk and both hanging arms, relative to the hip, in the neutral pose."""
    t = body.trunk
    parts = [(t.mass_kg, 0.0, t.com_from_proximal_m, t.inertia_com_kg_m2)]
    for arm in (body.right_arm, body.left_arm):
        u, f = arm.upper_arm, arm.forearm_hand
        parts.append((u.mass_kg, 0.0, t.length_m - u.com_from_proximal_m, u.inertia_com_kg_m2))
        parts.append((f.mass_kg, 0.0, t.length_m - u.length_m - f.com_from_proximal_m,
                      f.inertia_com_kg_m2))
    return parts


def reduced_parameter_dict(body: BodyParameters, gravity_m_s2: float,
                           stance: str = "right") -> dict[str, float]:
    """The paper's symbols (eq. 6) for a body standing on its ``stance`` leg.

    The swing shank and foot are one rigid body (m2'); its COM distance from the knee l1u and
    its centroidal inertia I2p are those of the combined body in the neutral pose, so that
    its mass, static moment magnitude and inertia about the knee are exact (the paper lumps the
    foot at the ankle and reuses I2; see ERRATA §6). The trunk body (m4, l3d, I4) holds head,
    trunk and both arms hanging. m3, I3, l2 and l1 must be the same for both legs.
    """
    stance_leg, swing_leg = _legs(body, stance)
    _check_equal_legs(stance_leg, swing_leg)
    shank, thigh = stance_leg.shank, stance_leg.thigh
    s, f = swing_leg.shank, swing_leg.foot
    m2p, l1u, i2p = _lumped([
        (s.mass_kg, 0.0, s.com_from_proximal_m, s.inertia_com_kg_m2),
        (f.mass_kg, f.com_forward_m, s.length_m + f.com_below_ankle_m, f.inertia_com_kg_m2),
    ])
    m4, l3d, i4 = _lumped(_hat_parts(body))
    values = {
        "m2": shank.mass_kg, "m2p": m2p, "m3": thigh.mass_kg, "m4": m4,
        "l1": shank.length_m, "l2": thigh.length_m,
        "l1u": l1u, "l1d": shank.com_from_distal_m,
        "l2u": thigh.com_from_proximal_m, "l2d": thigh.com_from_distal_m, "l3d": l3d,
        "I2": shank.inertia_com_kg_m2, "I2p": i2p, "I3": thigh.inertia_com_kg_m2, "I4": i4,
        "b1": body.friction.ankle, "b2": body.friction.knee, "b3": body.friction.hip,
        "g": float(gravity_m_s2),
    }
    return {name: values[name] for name in REDUCED_PARAMETERS}


def reduced_parameter_vector(body: BodyParameters, gravity_m_s2: float,
                             stance: str = "right") -> FloatArray:
    """:func:`reduced_parameter_dict` as the kernels' parameter vector."""
    return np.array(list(reduced_parameter_dict(body, gravity_m_s2, stance).values()))


def _segment_values(prefix: str, suffix: str, seg: Segment) -> dict[str, float]:
    return {f"m_{prefix}{suffix}": seg.mass_kg, f"I_{prefix}{suffix}": seg.inertia_com_kg_m2,
            f"c_{prefix}{suffix}": seg.com_from_proximal_m, f"L_{prefix}{suffix}": seg.length_m}


def _side_values(suffix: str, leg: Leg, arm: Arm) -> dict[str, float]:
    foot = leg.foot
    return (_segment_values("thigh", suffix, leg.thigh) | _segment_values("shank", suffix, leg.shank)
            | {f"m_foot{suffix}": foot.mass_kg, f"I_foot{suffix}": foot.inertia_com_kg_m2,
               f"foot_com_x{suffix}": foot.com_forward_m,
               f"foot_com_y{suffix}": foot.com_below_ankle_m,
               f"heel{suffix}": foot.heel_m, f"toe{suffix}": foot.toe_m,
               f"ankle_h{suffix}": foot.ankle_height_m}
            | _segment_values("upper_arm", suffix, arm.upper_arm)
            | _segment_values("forearm", suffix, arm.forearm_hand))


def full_parameter_vector(body: BodyParameters, gravity_m_s2: float) -> FloatArray:
    """Parameter vector of the full model, in :data:`~sagittal.model.systems.FULL_PARAMETERS` order."""
    fr = body.friction
    values = (_segment_values("trunk", "", body.trunk)
              | _side_values("_r", body.right_leg, body.right_arm)
              | _side_values("_l", body.left_leg, body.left_arm)
              | {"b_ankle": fr.ankle, "b_knee": fr.knee, "b_hip": fr.hip,
                 "b_shoulder": fr.shoulder, "b_elbow": fr.elbow, "g": float(gravity_m_s2)})
    return np.array([values[name] for name in FULL_PARAMETERS])
