"""Export a model to URDF (Pinocchio, ROS) and MJCF (MuJoCo) describing the same rigid bodies.

The planar models live in the sagittal plane (x forward, y up, angles CCW about z). The exported
3-D models put that plane on the world x–z plane, with gravity along −z:

* a planar point (x, y) is the 3-D point (x, 0, y);
* a planar CCW rotation by θ is a 3-D rotation by θ about the **−Y** axis (it maps x̂ to
  (cos θ, 0, sin θ) and ẑ to (−sin θ, 0, cos θ)); every hinge therefore has axis (0, −1, 0);
* a planar centroidal inertia I (normal to the plane) is Iyy; Ixx and Izz are also set to I so
  that the inertia is isotropic (MuJoCo needs the triangle inequality; motion in the plane never
  sees Ixx or Izz).

Every link carries an explicit inertial (mass, COM, inertia) taken from the model's parameter
vector; visual geometry is massless and never collides. Contacts are exported to MJCF only on
request (:class:`ExportedContact`): a floor plane, and on each foot of the full model a collision
geom with the sole sagittal simulates — a thin box under the flat heel–toe segment, or the convex
mesh of the rolling profile (Fig. 7) between its heel and toe edges, sampled every
:data:`_SOLE_SAMPLES`-th of its angle range (a chord error below 1e-5 m), extruded
±:data:`_SOLE_HALF_WIDTH_M` across the plane. The soles collide with the floor only, not with
each other (both feet move in the same plane). Joint damping
is the joint's viscous friction coefficient, so that MuJoCo's passive force ``qfrc_passive``
reproduces −B q̇ (URDF carries it as ``<dynamics damping=…/>``, which Pinocchio parses into
``model.damping`` but does not apply in ``rnea``/``nonLinearEffects``). Armature is zero.

Exported coordinates
--------------------
The exported coordinates are ``q_exp = T @ q`` with the constant matrix
``T = exported_jacobian(model)`` and **no offset** (the swing thigh's π turn is put in the joint
origin instead). Because the map is linear and constant, ``v_exp = T v``, ``a_exp = T a`` and
generalized forces map by the transpose::

    M_sagittal = Tᵀ M_exp T,   bias_sagittal = Tᵀ bias_exp,   B_sagittal = Tᵀ diag(d) T,

with d the exported joint damping. :func:`exported_joint_names` lists the joints in order.

:class:`~sagittal.model.planar.FullModel` (13 coordinates, T = identity): the joints are those of
:class:`~sagittal.conventions.FullCoordinate`, in that order. The floating base is a prismatic
joint along X (hip x), a prismatic joint along Z (hip y) and a revolute joint about −Y (trunk
angle); the URDF holds them between two massless virtual links, the MJCF puts all three in the
trunk body. The ten limb joints follow, relative (child − parent) as in sagittal.

:class:`~sagittal.model.planar.ReducedModel` (5 coordinates): a fixed base at the stance ankle
(the origin) and the chain stance shank → stance thigh → trunk → swing thigh → swing shank, with
relative joint angles in chain order::

    q_exp = [φ1, φ2 − φ1, φ6 − φ2, φ5 − φ6, φ4 − φ5]
            (stance ankle, stance knee, stance hip, swing hip, swing knee).

The swing thigh's frame is turned by π about Y in its joint origin, so that at q_exp = 0 the
swing leg hangs straight down while trunk and stance leg stand straight up (φ measured from the
downward vertical, as in the paper). This order is forced by the kinematic tree, so it cannot
equal :class:`~sagittal.conventions.ReducedCoordinate` (absolute angles).

Joint names are prefixed with their exported index (``q03_right_hip``): URDF parsers built on
urdfdom (Pinocchio among them) visit sibling joints in name order, and the prefix makes that the
documented order. Revolute and prismatic URDF joints need limits; they are set to ±1e6 (rad or
m) and are not meant to bind. MuJoCo joints are unlimited.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn
from xml.sax.saxutils import quoteattr

import numpy as np

from sagittal.conventions import FloatArray, FullCoordinate
from sagittal.errors import ParameterError
from sagittal.files import write_atomic
from sagittal.model.planar import FullModel, PlanarModel, ReducedModel
from sagittal.model.soles import sole_geometry
from sagittal.params.body import Foot

__all__ = [
    "ExportedContact",
    "exported_coordinates",
    "exported_jacobian",
    "exported_joint_damping",
    "exported_joint_names",
    "mjcf_string",
    "urdf_string",
    "write_mjcf",
    "write_urdf",
]

_AXIS = {"hinge": (0.0, -1.0, 0.0), "slide_x": (1.0, 0.0, 0.0), "slide_z": (0.0, 0.0, 1.0)}
_LIMIT = 1e6  # URDF limits: required by the format for revolute/prismatic joints; never binding
_RADIUS = 0.03  # visual capsule radius [m]
_REDUCED_JOINTS = ("stance_ankle", "stance_knee", "stance_hip", "swing_hip", "swing_knee")
_SOLE_SAMPLES = 400  # points along a rolling sole's profile in its collision mesh
_SOLE_HALF_WIDTH_M = 0.05  # lateral half width of the collision soles [m]
_FLAT_SOLE_THICKNESS_M = 0.01  # thickness of the flat sole's collision box [m]


@dataclass(frozen=True)
class ExportedContact:
    """Floor contact for the MJCF export of the full model.

    Parameters
    ----------
    soles : pair of "flat" or "rolling"
        Each foot's collision sole (right, left): its flat heel–toe segment or its rolling profile.
    friction_coefficient : float
        Coulomb μ of the sole–floor contact (MuJoCo's sliding friction), ≥ 0.
    floor_height_m : float
        Height of the floor plane [m].
    solref : (float, float)
        MuJoCo's contact ``solref`` (time constant [s], damping ratio): stiff by default; the
        time constant must be at least twice the simulation's time step.
    """

    soles: tuple[str, str] = ("rolling", "rolling")
    friction_coefficient: float = 0.8
    floor_height_m: float = 0.0
    solref: tuple[float, float] = (0.002, 1.0)

    def __post_init__(self) -> None:
        for sole in self.soles:
            if sole not in ("flat", "rolling"):
                raise ParameterError("soles", self.soles, "a pair of 'flat' or 'rolling'")
        if not (math.isfinite(self.friction_coefficient) and self.friction_coefficient >= 0.0):
            raise ParameterError("friction_coefficient", self.friction_coefficient, "a number ≥ 0")


# --- an intermediate description shared by both writers -------------------------------------
@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str  # "hinge", "slide_x" or "slide_z"
    damping: float


@dataclass(frozen=True)
class _Visual:
    kind: str  # "capsule" (along local z from a to b) or "box" (centre a, half sizes b)
    a: tuple[float, float, float]
    b: tuple[float, float, float]


@dataclass
class _Body:
    """A rigid body, its joints to the parent (applied in order) and its parent-frame pose."""

    name: str
    parent: str | None  # None: attached to the world
    pos: tuple[float, float, float]  # joint origin in the parent frame [m]
    flip: bool  # frame turned by π about Y relative to the parent
    joints: list[_Joint]
    mass: float
    com: tuple[float, float, float]  # in the body frame [m]
    inertia: float  # about the COM, normal to the sagittal plane (Iyy) [kg m²]
    visuals: list[_Visual] = field(default_factory=list)


def _up(length: float) -> tuple[float, float, float]:
    return (0.0, 0.0, float(length))


def _segment(length: float) -> _Visual:
    """A capsule along the body's local z axis from 0 to ``length`` (negative: downwards)."""
    return _Visual("capsule", (0.0, 0.0, 0.0), (0.0, 0.0, float(length)))


def _values(model: PlanarModel) -> dict[str, float]:
    return {n: float(x) for n, x in zip(model.parameter_names, model.parameter_vector,
                                          strict=True)}


def _unsupported(model: object) -> NoReturn:
    raise TypeError(f"expected a sagittal FullModel or ReducedModel, got {type(model).__name__}")


def _kind(model: PlanarModel) -> str:
    if isinstance(model, FullModel):
        return "full"
    if isinstance(model, ReducedModel):
        return "reduced"
    _unsupported(model)


def _full_bodies(model: FullModel) -> list[_Body]:
    p = _values(model)
    names = exported_joint_names(model)
    damping = exported_joint_damping(model)
    joint = {n[4:]: _Joint(n, "hinge", float(d)) for n, d in zip(names, damping, strict=True)}
    base = [_Joint(names[0], "slide_x", 0.0), _Joint(names[1], "slide_z", 0.0),
            _Joint(names[2], "hinge", 0.0)]
    bodies = [_Body("trunk", None, (0.0, 0.0, 0.0), False, base, p["m_trunk"],
                    _up(p["c_trunk"]), p["I_trunk"], [_segment(p["L_trunk"])])]
    for s, side in (("r", "right"), ("l", "left")):
        thigh, shank, foot = f"{s}_thigh", f"{s}_shank", f"{s}_foot"
        heel, toe, h = p[f"heel_{s}"], p[f"toe_{s}"], p[f"ankle_h_{s}"]
        bodies += [
            _Body(thigh, "trunk", (0.0, 0.0, 0.0), False, [joint[f"{side}_hip"]],
                  p[f"m_thigh_{s}"], _up(-p[f"c_thigh_{s}"]), p[f"I_thigh_{s}"],
                  [_segment(-p[f"L_thigh_{s}"])]),
            _Body(shank, thigh, _up(-p[f"L_thigh_{s}"]), False, [joint[f"{side}_knee"]],
                  p[f"m_shank_{s}"], _up(-p[f"c_shank_{s}"]), p[f"I_shank_{s}"],
                  [_segment(-p[f"L_shank_{s}"])]),
            _Body(foot, shank, _up(-p[f"L_shank_{s}"]), False, [joint[f"{side}_ankle"]],
                  p[f"m_foot_{s}"], (p[f"foot_com_x_{s}"], 0.0, -p[f"foot_com_y_{s}"]),
                  p[f"I_foot_{s}"],
                  [_Visual("box", ((toe - heel) / 2, 0.0, -h / 2),
                           ((toe + heel) / 2, 0.04, h / 2))]),
        ]
    for s, side in (("r", "right"), ("l", "left")):
        upper, fore = f"{s}_upper_arm", f"{s}_forearm"
        bodies += [
            _Body(upper, "trunk", _up(p["L_trunk"]), False, [joint[f"{side}_shoulder"]],
                  p[f"m_upper_arm_{s}"], _up(-p[f"c_upper_arm_{s}"]), p[f"I_upper_arm_{s}"],
                  [_segment(-p[f"L_upper_arm_{s}"])]),
            _Body(fore, upper, _up(-p[f"L_upper_arm_{s}"]), False, [joint[f"{side}_elbow"]],
                  p[f"m_forearm_{s}"], _up(-p[f"c_forearm_{s}"]), p[f"I_forearm_{s}"],
                  [_segment(-p[f"L_forearm_{s}"])]),
        ]
    return bodies


def _reduced_bodies(model: ReducedModel) -> list[_Body]:
    p = _values(model)
    j = [_Joint(n, "hinge", float(d)) for n, d in
         zip(exported_joint_names(model), exported_joint_damping(model), strict=True)]
    return [
        _Body("stance_shank", None, (0.0, 0.0, 0.0), False, [j[0]], p["m2"], _up(p["l1d"]),
              p["I2"], [_segment(p["l1"])]),
        _Body("stance_thigh", "stance_shank", _up(p["l1"]), False, [j[1]], p["m3"],
              _up(p["l2d"]), p["I3"], [_segment(p["l2"])]),
        _Body("trunk", "stance_thigh", _up(p["l2"]), False, [j[2]], p["m4"], _up(p["l3d"]),
              p["I4"], [_segment(2 * p["l3d"])]),
        # Frame turned by π: its +z points down the swing thigh at q_exp = 0.
        _Body("swing_thigh", "trunk", (0.0, 0.0, 0.0), True, [j[3]], p["m3"], _up(p["l2u"]),
              p["I3"], [_segment(p["l2"])]),
        _Body("swing_shank", "swing_thigh", _up(p["l2"]), False, [j[4]], p["m2p"],
              _up(p["l1u"]), p["I2p"], [_segment(p["l1"])]),
    ]


def _bodies(model: PlanarModel) -> list[_Body]:
    if isinstance(model, FullModel):
        return _full_bodies(model)
    if isinstance(model, ReducedModel):
        return _reduced_bodies(model)
    _unsupported(model)


# --- public coordinate maps ------------------------------------------------------------------
def exported_joint_names(model: PlanarModel) -> tuple[str, ...]:
    """Names of the exported joints, in exported-coordinate order (URDF and MJCF alike).

    Parameters
    ----------
    model : FullModel or ReducedModel

    Returns
    -------
    tuple of str, length nq
        ``qNN_<name>``, NN the exported coordinate index: FullCoordinate names for the full
        model; stance ankle, stance knee, stance hip, swing hip, swing knee for the reduced.
    """
    if _kind(model) == "full":
        return tuple(f"q{c.value:02d}_{c.name.lower()}" for c in FullCoordinate)
    return tuple(f"q{i:02d}_{n}" for i, n in enumerate(_REDUCED_JOINTS))


def exported_joint_damping(model: PlanarModel) -> FloatArray:
    """Viscous damping d of each exported joint [N·m·s/rad, or N·s/m for the base slides].

    Parameters
    ----------
    model : FullModel or ReducedModel

    Returns
    -------
    ndarray, shape (nq,)
        In exported order; ``Tᵀ diag(d) T`` equals :meth:`~PlanarModel.friction_matrix`.
    """
    p = _values(model)
    if _kind(model) == "full":
        leg = [p["b_hip"], p["b_knee"], p["b_ankle"]]
        arm = [p["b_shoulder"], p["b_elbow"]]
        return np.array([0.0, 0.0, 0.0, *leg, *leg, *arm, *arm])
    return np.array([p["b1"], p["b2"], p["b3"], p["b3"], p["b2"]])


def exported_jacobian(model: PlanarModel) -> FloatArray:
    """The constant matrix T with q_exp = T @ q (no offset), also v_exp = T @ v.

    Parameters
    ----------
    model : FullModel or ReducedModel

    Returns
    -------
    ndarray, shape (nq, nq)
        Identity for the full model. For the reduced model, rows give
        [φ1, φ2 − φ1, φ6 − φ2, φ5 − φ6, φ4 − φ5] from q = [φ1, φ2, φ4, φ5, φ6]. Generalized
        forces map back by Tᵀ: M = Tᵀ M_exp T, C q̇ + G = Tᵀ (C q̇ + G)_exp.
    """
    if _kind(model) == "full":
        return np.eye(model.nq)
    return np.array([
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [-1.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, -1.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0, 1.0, -1.0],
        [0.0, 0.0, 1.0, -1.0, 0.0],
    ])


def exported_coordinates(model: PlanarModel, q: FloatArray,
                         v: FloatArray | None = None) -> tuple[FloatArray, FloatArray | None]:
    """Sagittal coordinates (and rates) to exported ones: q_exp = T q, v_exp = T v.

    Parameters
    ----------
    model : FullModel or ReducedModel
    q : array_like, shape (nq,) or (n, nq)
        Generalized coordinates in sagittal order [m, rad].
    v : array_like, shape like q, optional
        Generalized velocities [m/s, rad/s].

    Returns
    -------
    q_exp : ndarray, shape like q
        Exported joint positions (Pinocchio ``q``, MuJoCo ``qpos``).
    v_exp : ndarray, shape like v, or None
        Exported joint velocities (Pinocchio ``v``, MuJoCo ``qvel``); None when v is None.
    """
    T = exported_jacobian(model)
    q_exp = np.asarray(q, dtype=float) @ T.T
    v_exp = None if v is None else np.asarray(v, dtype=float) @ T.T
    return q_exp, v_exp


# --- writers ---------------------------------------------------------------------------------
def _f(x: float) -> str:
    """A float that reads back exactly (shortest round-trip repr)."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"cannot export a non-finite value: {x!r}")
    return repr(x + 0.0)  # + 0.0 turns -0.0 into 0.0


def _v(xs: tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in xs)


def _urdf_visual(vis: _Visual) -> str:
    if vis.kind == "capsule":
        (x0, y0, z0), (x1, y1, z1) = vis.a, vis.b
        centre = ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2)
        length = max(abs(z1 - z0), 1e-6)
        geometry = f'<cylinder radius="{_f(_RADIUS)}" length="{_f(length)}"/>'
    else:
        centre = vis.a
        geometry = f'<box size="{_v(tuple(2 * h for h in vis.b))}"/>'
    return (f'    <visual>\n      <origin xyz="{_v(centre)}" rpy="0 0 0"/>\n'
            f'      <geometry>{geometry}</geometry>\n'
            '      <material name="segment"/>\n'
            '    </visual>\n')


def _urdf_link(name: str, body: _Body | None) -> str:
    if body is None:
        return f"  <link name={quoteattr(name)}/>\n"
    i = _f(body.inertia)
    return (f"  <link name={quoteattr(name)}>\n"
            "    <inertial>\n"
            f'      <origin xyz="{_v(body.com)}" rpy="0 0 0"/>\n'
            f'      <mass value="{_f(body.mass)}"/>\n'
            f'      <inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>\n'
            "    </inertial>\n"
            + "".join(_urdf_visual(v) for v in body.visuals)
            + "  </link>\n")


def _urdf_joint(joint: _Joint, parent: str, child: str, pos: tuple[float, float, float],
                flip: bool) -> str:
    kind = "revolute" if joint.kind == "hinge" else "prismatic"
    rpy = f"0 {_f(math.pi)} 0" if flip else "0 0 0"
    return (f"  <joint name={quoteattr(joint.name)} type=\"{kind}\">\n"
            f"    <parent link={quoteattr(parent)}/>\n"
            f"    <child link={quoteattr(child)}/>\n"
            f'    <origin xyz="{_v(pos)}" rpy="{rpy}"/>\n'
            f'    <axis xyz="{_v(_AXIS[joint.kind])}"/>\n'
            f'    <limit lower="{_f(-_LIMIT)}" upper="{_f(_LIMIT)}" effort="{_f(_LIMIT)}"'
            f' velocity="{_f(_LIMIT)}"/>\n'
            f'    <dynamics damping="{_f(joint.damping)}" friction="0"/>\n'
            "  </joint>\n")


def urdf_string(model: PlanarModel) -> str:
    """The model as a URDF document (loadable by ``pinocchio.buildModelFromXML``).

    Parameters
    ----------
    model : FullModel or ReducedModel

    Returns
    -------
    str
        A URDF with a massless root link ``ground`` fixed to the world; links are named after
        :attr:`~PlanarModel.segment_names` (the full model's floating base adds two massless
        links ``trunk_x`` and ``trunk_z``). Gravity is not part of URDF: use −z, g =
        ``model.gravity_m_s2`` (Pinocchio's default is 9.81).
    """
    kind = _kind(model)
    parts = [f'<?xml version="1.0"?>\n<robot name="sagittal_{kind}">\n',
             '  <material name="segment"><color rgba="0.6 0.6 0.7 1"/></material>\n',
             _urdf_link("ground", None)]
    for body in _bodies(model):
        parent = body.parent or "ground"
        for k, joint in enumerate(body.joints):
            last = k == len(body.joints) - 1
            child = body.name if last else f"{body.name}_{joint.kind[-1]}"
            pos, flip = (body.pos, body.flip) if k == 0 else ((0.0, 0.0, 0.0), False)
            parts.append(_urdf_joint(joint, parent, child, pos, flip))
            parts.append(_urdf_link(child, body if last else None))
            parent = child
    parts.append("</robot>\n")
    return "".join(parts)


def _mjcf_body(body: _Body, children: dict[str | None, list[_Body]], depth: int,
               collision: dict[str, str]) -> str:
    pad = "  " * depth
    quat = ' quat="0 0 1 0"' if body.flip else ""
    i = _f(body.inertia)
    out = [f'{pad}<body name={quoteattr(body.name)} pos="{_v(body.pos)}"{quat}>\n']
    for joint in body.joints:
        kind = "hinge" if joint.kind == "hinge" else "slide"
        out.append(f'{pad}  <joint name={quoteattr(joint.name)} type="{kind}" pos="0 0 0"'
                   f' axis="{_v(_AXIS[joint.kind])}" damping="{_f(joint.damping)}"'
                   ' armature="0" limited="false"/>\n')
    out.append(f'{pad}  <inertial pos="{_v(body.com)}" mass="{_f(body.mass)}"'
               f' diaginertia="{i} {i} {i}"/>\n')
    for vis in body.visuals:
        if vis.kind == "capsule":
            out.append(f'{pad}  <geom type="capsule" size="{_f(_RADIUS)}"'
                       f' fromto="{_v(vis.a)} {_v(vis.b)}" class="visual"/>\n')
        else:
            out.append(f'{pad}  <geom type="box" pos="{_v(vis.a)}" size="{_v(vis.b)}"'
                       ' class="visual"/>\n')
    if body.name in collision:
        out.append(f"{pad}  {collision[body.name]}\n")
    for child in children.get(body.name, []):
        out.append(_mjcf_body(child, children, depth + 1, collision))
    out.append(f"{pad}</body>\n")
    return "".join(out)


def rolling_sole_profile(foot: Foot, samples: int = _SOLE_SAMPLES) -> FloatArray:
    """Points of a rolling sole's profile, toe edge to heel edge, in the foot frame.

    Parameters
    ----------
    foot : Foot
    samples : int
        Number of points.

    Returns
    -------
    ndarray, shape (samples, 2)
        (x forward, y up) from the ankle [m]: the contact point of each foot angle between the
        toe edge and the heel edge (±1.5 rad where the contact never reaches an edge), so the
        profile the rolling contact uses, edges included.
    """
    geometry = sole_geometry(foot)
    toe, heel = geometry.edges
    lo = toe.theta if math.isfinite(toe.theta) else -1.5
    hi = heel.theta if math.isfinite(heel.theta) else 1.5
    points = np.empty((samples, 2))
    for i, theta in enumerate(np.linspace(lo, hi, samples)):
        h, dh, _ = geometry.height(float(theta))
        s, c = math.sin(theta), math.cos(theta)
        # World contact − ankle = (−h′, −h) = R(θ) p  ⇒  p = R(θ)ᵀ (−h′, −h).
        points[i] = (c * -dh + s * -h, -s * -dh + c * -h)
    return points


def _collision(model: FullModel, contact: ExportedContact) -> tuple[str, str, dict[str, str]]:
    """(asset XML, floor geom XML, collision geom per foot body) of the soles."""
    assert model.body is not None
    assets, geoms = [], {}
    mu = _f(contact.friction_coefficient)
    common = f'contype="1" conaffinity="2" condim="3" friction="{mu} 0 0" solref="{_v(contact.solref)}"'
    for s, side, sole in (("r", "right", contact.soles[0]), ("l", "left", contact.soles[1])):
        foot = model.body.leg(side).foot
        if sole == "flat":
            half = _FLAT_SOLE_THICKNESS_M / 2
            centre = ((foot.toe_m - foot.heel_m) / 2, 0.0, -foot.ankle_height_m + half)
            size = ((foot.toe_m + foot.heel_m) / 2, _SOLE_HALF_WIDTH_M, half)
            geoms[f"{s}_foot"] = f'<geom type="box" pos="{_v(centre)}" size="{_v(size)}" {common}/>'
        else:
            profile = rolling_sole_profile(foot)
            vertices = " ".join(f"{_f(x)} {_f(w)} {_f(y)}" for x, y in profile
                                for w in (-_SOLE_HALF_WIDTH_M, _SOLE_HALF_WIDTH_M))
            assets.append(f'    <mesh name="{s}_sole" vertex="{vertices}"/>\n')
            geoms[f"{s}_foot"] = f'<geom type="mesh" mesh="{s}_sole" {common}/>'
    floor = (f'    <geom name="floor" type="plane" size="0 0 1" pos="0 0 {_f(contact.floor_height_m)}"'
             f' contype="2" conaffinity="1" condim="3" friction="{mu} 0 0"'
             f' solref="{_v(contact.solref)}"/>\n')
    return ("  <asset>\n" + "".join(assets) + "  </asset>\n" if assets else ""), floor, geoms


def mjcf_string(model: PlanarModel, contact: ExportedContact | None = None) -> str:
    """The model as an MJCF document (loadable by ``mujoco.MjModel.from_xml_string``).

    Parameters
    ----------
    model : FullModel or ReducedModel
    contact : ExportedContact, optional
        Floor and sole collision geometry (full model only); none by default.

    Returns
    -------
    str
        An MJCF with ``angle="radian"``, ``inertiafromgeom="false"``, gravity (0, 0, −g) with
        g = ``model.gravity_m_s2``, explicit inertials, joint damping = joint friction,
        armature 0 and massless visual geoms with ``contype = conaffinity = 0``. Degrees of
        freedom are in exported order (``qpos``, ``qvel``: :func:`exported_coordinates`).

    Raises
    ------
    ParameterError
        If contact is asked of a model other than the full one.
    """
    kind = _kind(model)
    bodies = _bodies(model)
    children: dict[str | None, list[_Body]] = {}
    for body in bodies:
        children.setdefault(body.parent, []).append(body)
    asset, floor = "", ""
    collision: dict[str, str] = {}
    if contact is not None:
        if not isinstance(model, FullModel):
            raise ParameterError("contact", contact, "contact geometry on the full model only")
        asset, floor, collision = _collision(model, contact)
    tree = "".join(_mjcf_body(b, children, 2, collision) for b in children[None])
    return (f'<mujoco model="sagittal_{kind}">\n'
            '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>\n'
            f'  <option gravity="0 0 {_f(-model.gravity_m_s2)}"/>\n'
            "  <default>\n"
            '    <default class="visual">\n'
            '      <geom contype="0" conaffinity="0" group="1" mass="0"'
            ' rgba="0.6 0.6 0.7 1"/>\n'
            "    </default>\n"
            "  </default>\n"
            f"{asset}"
            "  <worldbody>\n"
            f"{floor}"
            f"{tree}"
            "  </worldbody>\n"
            "</mujoco>\n")


def write_urdf(model: PlanarModel, path: str | os.PathLike[str]) -> Path:
    """Write :func:`urdf_string` to ``path`` atomically (temporary file, then ``os.replace``).

    Parameters
    ----------
    model : FullModel or ReducedModel
    path : str or path-like
        Target file (its folder is created if needed).

    Returns
    -------
    pathlib.Path
        The written file.
    """
    return write_atomic(path, urdf_string(model))


def write_mjcf(model: PlanarModel, path: str | os.PathLike[str]) -> Path:
    """Write :func:`mjcf_string` to ``path`` atomically (temporary file, then ``os.replace``).

    Parameters
    ----------
    model : FullModel or ReducedModel
    path : str or path-like
        Target file (its folder is created if needed).

    Returns
    -------
    pathlib.Path
        The written file.
    """
    return write_atomic(path, mjcf_string(model))
