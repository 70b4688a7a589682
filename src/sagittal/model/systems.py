"""Symbolic descriptions of the two models: the paper's reduced 5-DOF model and the full model.

Only geometry is written here (where each centre of mass is, how each body is oriented, which
relative angles the motors drive); :func:`sagittal.model.symbolic.derive` does the mechanics.
Conventions (``docs/conventions.md``): x forward, y up, angles CCW positive.
"""

from __future__ import annotations

import sympy as sp

from sagittal.model.symbolic import PlanarBody, PlanarSystem, down, rot, up

__all__ = [
    "FULL_PARAMETERS",
    "FULL_POINTS",
    "REDUCED_PARAMETERS",
    "REDUCED_POINTS",
    "full_system",
    "reduced_system",
]

#: Parameter order of the reduced model: the paper's symbols (m2p is m2', I2p the swing
#: shank+foot's own centroidal inertia, which the paper takes equal to I2).
REDUCED_PARAMETERS = ("m2", "m2p", "m3", "m4", "l1", "l2", "l1u", "l1d", "l2u", "l2d", "l3d",
                      "I2", "I2p", "I3", "I4", "b1", "b2", "b3", "g")
REDUCED_POINTS = ("stance_ankle", "stance_knee", "hip", "swing_knee", "swing_ankle")


def reduced_system() -> PlanarSystem:
    """The paper's single-support model in absolute angles φ = [φ1, φ2, φ4, φ5, φ6] (eqs. 5–12).

    The stance ankle is a fixed pivot at the origin; φ1 (stance shank), φ2 (stance thigh) and
    φ6 (trunk) are measured from the upward vertical, φ4 (swing shank+foot) and φ5 (swing thigh)
    from the downward vertical, all CCW. Both hips coincide.
    """
    p = dict(zip(REDUCED_PARAMETERS, sp.symbols(REDUCED_PARAMETERS, real=True), strict=True))
    phi1, phi2, phi4, phi5, phi6 = q = list(sp.symbols("q0:5", real=True))
    knee = p["l1"] * up(phi1)
    hip = knee + p["l2"] * up(phi2)
    swing_knee = hip - p["l2"] * up(phi5)
    bodies = [
        PlanarBody("stance_shank", phi1, p["l1d"] * up(phi1), p["m2"], p["I2"]),
        PlanarBody("stance_thigh", phi2, knee + p["l2d"] * up(phi2), p["m3"], p["I3"]),
        PlanarBody("trunk", phi6, hip + p["l3d"] * up(phi6), p["m4"], p["I4"]),
        PlanarBody("swing_thigh", phi5, hip - p["l2u"] * up(phi5), p["m3"], p["I3"]),
        PlanarBody("swing_shank", phi4, swing_knee - p["l1u"] * up(phi4), p["m2p"], p["I2p"]),
    ]
    # Relative joint angles θ = [ankle, knee, hip, knee', hip'] that the torques τ1..τ6 drive.
    joints = [phi1, phi1 - phi2, phi6 - phi2, phi4 - phi5, phi6 - phi5]
    friction = [p["b1"], p["b2"], p["b3"], p["b2"], p["b3"]]
    points = {
        "stance_ankle": sp.Matrix([0, 0]),
        "stance_knee": knee,
        "hip": hip,
        "swing_knee": swing_knee,
        "swing_ankle": swing_knee - p["l1"] * up(phi4),
    }
    return PlanarSystem("reduced", q, list(p.values()), bodies, joints, friction, points, p["g"])


def _side_parameters(side: str) -> tuple[str, ...]:
    return tuple(f"{name}_{side}" for name in (
        "m_thigh", "I_thigh", "c_thigh", "L_thigh",
        "m_shank", "I_shank", "c_shank", "L_shank",
        "m_foot", "I_foot", "foot_com_x", "foot_com_y", "heel", "toe", "ankle_h",
        "m_upper_arm", "I_upper_arm", "c_upper_arm", "L_upper_arm",
        "m_forearm", "I_forearm", "c_forearm", "L_forearm"))


#: Parameter order of the full model. c_* is the COM distance from the proximal joint, L_* the
#: segment length; foot_com_x/y the foot COM ahead of / below the ankle; heel/toe the distances
#: behind / ahead of the ankle; ankle_h the ankle height above the flat sole.
FULL_PARAMETERS = ("m_trunk", "I_trunk", "c_trunk", "L_trunk",
                   *_side_parameters("r"), *_side_parameters("l"),
                   "b_ankle", "b_knee", "b_hip", "b_shoulder", "b_elbow", "g")
FULL_POINTS = ("hip", "shoulder",
               "r_knee", "r_ankle", "r_heel", "r_toe", "l_knee", "l_ankle", "l_heel", "l_toe",
               "r_elbow", "r_hand", "l_elbow", "l_hand")


def full_system() -> PlanarSystem:
    """The full model: 11 segments, floating base at the hip, 10 relative joint angles.

    q = [x_hip, y_hip, θ_trunk, hipR, kneeR, ankleR, hipL, kneeL, ankleL, shoulderR, elbowR,
    shoulderL, elbowL] (:class:`~sagittal.conventions.FullCoordinate`). A joint angle is the
    child segment's absolute angle minus its parent's; at q = 0 the trunk is upright, limbs
    hang vertically and the feet are flat.
    """
    p = dict(zip(FULL_PARAMETERS, sp.symbols(FULL_PARAMETERS, real=True), strict=True))
    q = list(sp.symbols("q0:13", real=True))
    x, y, trunk = q[0], q[1], q[2]
    hip = sp.Matrix([x, y])
    shoulder = hip + p["L_trunk"] * up(trunk)
    bodies = [PlanarBody("trunk", trunk, hip + p["c_trunk"] * up(trunk), p["m_trunk"], p["I_trunk"])]
    points = {"hip": hip, "shoulder": shoulder}
    legs, arms = [], []
    for side, (hip_q, knee_q, ankle_q) in (("r", q[3:6]), ("l", q[6:9])):
        s = {k[: -len(side) - 1]: v for k, v in p.items() if k.endswith(f"_{side}")}
        thigh = trunk + hip_q
        shank = thigh + knee_q
        foot = shank + ankle_q
        knee = hip + s["L_thigh"] * down(thigh)
        ankle = knee + s["L_shank"] * down(shank)
        legs += [
            PlanarBody(f"{side}_thigh", thigh, hip + s["c_thigh"] * down(thigh),
                       s["m_thigh"], s["I_thigh"]),
            PlanarBody(f"{side}_shank", shank, knee + s["c_shank"] * down(shank),
                       s["m_shank"], s["I_shank"]),
            PlanarBody(f"{side}_foot", foot,
                       ankle + rot(foot, sp.Matrix([s["foot_com_x"], -s["foot_com_y"]])),
                       s["m_foot"], s["I_foot"]),
        ]
        points |= {
            f"{side}_knee": knee,
            f"{side}_ankle": ankle,
            f"{side}_heel": ankle + rot(foot, sp.Matrix([-s["heel"], -s["ankle_h"]])),
            f"{side}_toe": ankle + rot(foot, sp.Matrix([s["toe"], -s["ankle_h"]])),
        }
    for side, (shoulder_q, elbow_q) in (("r", q[9:11]), ("l", q[11:13])):
        s = {k[: -len(side) - 1]: v for k, v in p.items() if k.endswith(f"_{side}")}
        upper = trunk + shoulder_q
        fore = upper + elbow_q
        elbow = shoulder + s["L_upper_arm"] * down(upper)
        arms += [
            PlanarBody(f"{side}_upper_arm", upper, shoulder + s["c_upper_arm"] * down(upper),
                       s["m_upper_arm"], s["I_upper_arm"]),
            PlanarBody(f"{side}_forearm", fore, elbow + s["c_forearm"] * down(fore),
                       s["m_forearm"], s["I_forearm"]),
        ]
        points |= {f"{side}_elbow": elbow, f"{side}_hand": elbow + s["L_forearm"] * down(fore)}
    # FullSegment order: trunk, right leg, left leg, right arm, left arm.
    bodies += legs + arms
    joints = list(q[3:])
    b = [p["b_hip"], p["b_knee"], p["b_ankle"]] * 2 + [p["b_shoulder"], p["b_elbow"]] * 2
    ordered_points = {name: points[name] for name in FULL_POINTS}
    # The ankles are what flat and rolling foot contacts constrain (sagittal.sim.compiled_contact).
    return PlanarSystem("full", q, list(p.values()), bodies, joints, b, ordered_points, p["g"],
                        contact_points=("r_ankle", "l_ankle"))
