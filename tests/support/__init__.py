"""Shared test helpers: random valid bodies and random states."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

import sagittal as sg
import sagittal.params
from sagittal.params.body import BodyParameters, Foot, Segment
from sagittal.reference.gait import PACKAGED_WINTER_DIR

#: Winter's tables: the copy shipped with the package (every test can read them).
WINTER_DIR = PACKAGED_WINTER_DIR


def _scaled_segment(seg: Segment, rng: np.random.Generator) -> Segment:
    length = seg.length_m * rng.uniform(0.7, 1.3)
    return Segment(mass_kg=seg.mass_kg * rng.uniform(0.6, 1.4), length_m=length,
                   com_from_proximal_m=length * rng.uniform(0.2, 0.8),
                   inertia_com_kg_m2=seg.inertia_com_kg_m2 * rng.uniform(0.5, 1.5))


def _scaled_foot(foot: Foot, rng: np.random.Generator) -> Foot:
    return replace(foot, mass_kg=foot.mass_kg * rng.uniform(0.6, 1.4),
                   inertia_com_kg_m2=foot.inertia_com_kg_m2 * rng.uniform(0.5, 1.5),
                   com_forward_m=rng.uniform(-0.5, 0.9) * foot.heel_m,
                   com_below_ankle_m=foot.ankle_height_m * rng.uniform(0.1, 0.9))


def random_body(rng: np.random.Generator, symmetric: bool = False) -> BodyParameters:
    """A valid body around the 70 kg, 1.75 m adult, every segment perturbed independently.

    With ``symmetric`` both legs (and arms) are equal, as the reduced model requires.
    """
    base = sg.presets.adult(70.0, 1.75)
    legs = []
    for _ in range(2):
        leg = base.right_leg
        legs.append(replace(leg, thigh=_scaled_segment(leg.thigh, rng),
                            shank=_scaled_segment(leg.shank, rng), foot=_scaled_foot(leg.foot, rng)))
    arms = [replace(base.right_arm, upper_arm=_scaled_segment(base.right_arm.upper_arm, rng),
                    forearm_hand=_scaled_segment(base.right_arm.forearm_hand, rng))
            for _ in range(2)]
    if symmetric:
        legs[1], arms[1] = legs[0], arms[0]
    friction = sg.params.JointFriction(*rng.uniform(0.0, 1.0, 5))
    return replace(base, name="random", trunk=_scaled_segment(base.trunk, rng), right_leg=legs[0],
                   left_leg=legs[1], right_arm=arms[0], left_arm=arms[1], friction=friction)


def random_state(rng: np.random.Generator, nq: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, v, a): angles in [-π, π], base positions in [-1, 1] m, rates in [-5, 5]."""
    q = rng.uniform(-np.pi, np.pi, nq)
    if nq == 13:
        q[:2] = rng.uniform(-1.0, 1.0, 2)
    return q, rng.uniform(-5.0, 5.0, nq), rng.uniform(-20.0, 20.0, nq)


def double_stance_pose(model: sg.FullModel) -> np.ndarray:
    """A crouched double-support configuration: both feet flat on the ground y = 0, right foot
    ahead, knees bent (away from the straight-knee singularity of the closed chain)."""
    from scipy.optimize import brentq

    q = np.zeros(13)
    q[3:6] = [0.3, -0.5, 0.2]
    names = model.point_names

    def height_gap(knee: float) -> float:
        trial = q.copy()
        trial[6:9] = [-0.15, knee, 0.15 - knee]
        p = model.point_positions(trial)
        return float(p[names.index("l_ankle"), 1] - p[names.index("r_ankle"), 1])

    knee = brentq(height_gap, -1.0, 0.0, xtol=1e-15)
    q[6:9] = [-0.15, knee, 0.15 - knee]
    q[1] -= model.point_positions(q)[names.index("r_heel"), 1]
    return q


def oracle_body(kind: str, name: str, seed_offset: int) -> BodyParameters:
    """The bodies the oracle tests sweep: ``"winter"`` or ``"random<k>"`` (seeded; symmetric for
    the reduced model, which needs equal legs)."""
    if name == "winter":
        return sg.presets.winter_subject()
    return random_body(np.random.default_rng(int(name[-1]) + seed_offset), symmetric=kind == "reduced")


def standing_on_right_foot(model: sg.FullModel, kind: str) -> tuple[np.ndarray, list]:  # type: ignore[type-arg]
    """Right-leg single support with the left leg lifted and the arms a little apart; the right
    sole touches y = 0 (straight stance leg), held by a ``kind`` ("flat" or "rolling") contact."""
    from sagittal.model.contact import FootContact

    body = model.body
    assert body is not None
    q = np.zeros(13)
    q[6:9] = [0.15, -0.3, 0.15]
    q[9:13] = [0.1, 0.2, -0.1, 0.2]
    leg = body.right_leg
    q[1] = leg.thigh.length_m + leg.shank.length_m + leg.foot.ankle_height_m
    return q, [FootContact.at(model, q, "right", kind)]  # type: ignore[arg-type]


def consistent_velocity(model: sg.FullModel, q: np.ndarray, contacts: list,  # type: ignore[type-arg]
                        v: np.ndarray) -> np.ndarray:
    """v projected onto the contacts' null space (J v = 0)."""
    from sagittal.model.contact import constraint_jacobian

    J = constraint_jacobian(model, q, contacts)
    return v - np.linalg.pinv(J) @ (J @ v)  # type: ignore[no-any-return]
