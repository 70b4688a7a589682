"""The zero moment point (ZMP, eqs. 18-19 and Fig. 14), the support polygon and Goswami's FRI.

The ZMP (§1.1, §2.2.3) is the point P on the ground at which the moment of the gravity and
inertial (d'Alembert) forces of all segments has no component in the ground plane. In the
sagittal plane the ground plane's in-plane axis is z, so the condition is the scalar
"moment about z through P = 0", and P lies on the ground line y = y_g.

Signs (``docs/conventions.md``): x forward, y up, moments CCW-positive about z; the planar cross
product is ``r × f = r_x f_y − r_y f_x``. Per segment i, with centre of mass c_i = (x_i, y_i),
centre-of-mass acceleration (ẍ_i, ÿ_i), absolute angular acceleration α_i (CCW) and centroidal
inertia I_i, the inertial wrench is F_i^in = −m_i (ẍ_i, ÿ_i) and M_Ci^in = −I_i α_i, and gravity
is m_i g⃗ = (0, −m_i g).

How the printed equations map to this module
---------------------------------------------
* Printed eq. (18) reduces the inertial forces to the whole-body centre of mass C:
  PC × (F^in + m g⃗) + M_C^in = M^react. Here F^in = −m a_C and M_C^in must be the *resultant*
  inertial moment about C, −Ḣ_C = −Σ [I_i α_i + (c_i − C) × m_i a_i] (the segments' spin *and*
  their motion about C). Taking M_C^in = −Σ I_i α_i alone, as the symbol suggests, is wrong
  whenever the segments accelerate relative to C (``ZeroMomentPoint.x_lumped`` uses Ḣ_C; on
  random states the spin-only reading is off by 6 cm in the median, see the tests).
* Printed eq. (19) is the same balance segment by segment:
  Σ_i [PC_i × (F_i^in + m_i g⃗) + M_Ci^in] = M^react. ``x_moment_balance`` evaluates this moment
  literally (vector cross products about a trial P) and solves the affine equation for x_P.
* Neither equation is printed solved for P, although the text says "(19) is used for calculation
  of relative coordinates of the point P". Solving the z component of (19) for x_P gives the
  explicit ratio form (``x_ratio``), in our CCW convention::

      x_ZMP = Σ [m_i (ÿ_i + g) x_i − m_i ẍ_i (y_i − y_g) + I_i α_i] / Σ m_i (ÿ_i + g).

  The usual textbook form (Vukobratović; Kajita) prints −I_i α_i: it measures the pitch about
  the lateral axis pointing the other way (rotation from up towards forward is positive there,
  clockwise in our figure). With CCW α the sign is +. Check: a single body whose centre of mass
  does not move but that spins up CCW needs a CCW moment from the ground, i.e. a vertical
  reaction *ahead* of its centre of mass: x_ZMP − x_c = I α / (m g) > 0.

Printed inconsistencies (evidence in the tests and the report): the right-hand sides read
``= M^react``. By d'Alembert the gravity and inertial moments about P *balance* the reaction
moment, Σ[...] + M^react = 0, so the equality holds only if M^react is the moment the robot
exerts on the ground (static check: a body standing still has gravity moment −(x_c − x_P) m g
about P and a reaction moment +(x_c − x_P) m g). The ZMP condition is unaffected because only
the tangential component is required to vanish. In the plane, "[...] × n⃗ = 0⃗" with n⃗ = ŷ says
the moment, which is along ẑ (a tangential axis), is zero: M_n^react ≡ 0.

For a stance whose only external forces are gravity and the ground reaction, the ZMP equals the
centre of pressure (CoP) of the total ground reaction on the same ground line; in double support
that is the force-weighted combination Σ F_y,k x_cop,k / Σ F_y,k of the two feet's CoPs
(§1.1). The tests check this to 1e-9 m along simulated stances.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sagittal.conventions import FloatArray, FullSegment
from sagittal.errors import ContactError, ParameterError
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel, PlanarModel
from sagittal.model.soles import sole_geometry

__all__ = [
    "InertialWrenches",
    "SupportPolygon",
    "ZeroMomentPoint",
    "foot_rotation_indicator",
    "segment_inertial_wrenches",
    "support_polygon",
    "zero_moment_point",
    "zmp_margin",
]

_FOOT_SEGMENT = {"right": FullSegment.RIGHT_FOOT, "left": FullSegment.LEFT_FOOT}


def _cross(r: FloatArray, f: FloatArray) -> FloatArray:
    """Planar cross product r × f (z component) row by row, (..., 2) × (..., 2) → (...)."""
    return r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]


@dataclass(frozen=True)
class InertialWrenches:
    """Per-segment d'Alembert (inertial) wrenches: F_i^in and M_Ci^in of eqs. (18)-(19).

    Attributes
    ----------
    names : tuple of str
        Segment names (``model.segment_names``), n of them.
    masses : ndarray, shape (n,)
        m_i [kg].
    inertias : ndarray, shape (n,)
        Centroidal inertias I_i [kg·m²].
    com_position : ndarray, shape (n, 2)
        Segment centres of mass c_i, world (x, y) [m].
    com_acceleration : ndarray, shape (n, 2)
        c̈_i [m/s²].
    angular_acceleration : ndarray, shape (n,)
        Absolute angular accelerations α_i, CCW [rad/s²].
    force : ndarray, shape (n, 2)
        Inertial forces F_i^in = −m_i c̈_i [N].
    moment : ndarray, shape (n,)
        Inertial moments about each centre of mass M_Ci^in = −I_i α_i, CCW [N·m].
    gravity_m_s2 : float
        g [m/s²] of the model.
    """

    names: tuple[str, ...]
    masses: FloatArray
    inertias: FloatArray
    com_position: FloatArray
    com_acceleration: FloatArray
    angular_acceleration: FloatArray
    force: FloatArray
    moment: FloatArray
    gravity_m_s2: float

    @property
    def applied_force(self) -> FloatArray:
        """Gravity plus inertial force per segment, m_i g⃗ + F_i^in, (n, 2) [N]."""
        weight = np.zeros_like(self.force)
        weight[:, 1] = -self.masses * self.gravity_m_s2
        return weight + self.force

    def moment_about(self, point: FloatArray, exclude: Sequence[str] = ()) -> float:
        """Σ_i [(c_i − P) × (m_i g⃗ + F_i^in) + M_Ci^in] about ``point`` (2,) [N·m], CCW.

        The bracket of eq. (19). Segments named in ``exclude`` are left out.
        """
        keep = np.array([n not in exclude for n in self.names])
        r = self.com_position[keep] - np.asarray(point, dtype=float)
        return float(np.sum(_cross(r, self.applied_force[keep])) + np.sum(self.moment[keep]))


def _inertia_parameter_names(model: PlanarModel) -> tuple[str, ...]:
    # Inertias are named like the masses with I for m: m_thigh_r -> I_thigh_r, m2p -> I2p.
    return tuple("I" + name[1:] for name in model.mass_parameter_names())


def segment_inertial_wrenches(model: PlanarModel, q: FloatArray, v: FloatArray,
                              a: FloatArray) -> InertialWrenches:
    """Inertial force −m_i c̈_i and inertial moment −I_i α_i of every segment (eqs. 18-19).

    Parameters
    ----------
    model : FullModel or ReducedModel
    q, v, a : ndarray, shape (nq,)
        Configuration, velocity and acceleration [m, rad; /s; /s²].

    Returns
    -------
    InertialWrenches
    """
    q = np.ascontiguousarray(q, dtype=float)
    v = np.ascontiguousarray(v, dtype=float)
    a = np.ascontiguousarray(a, dtype=float)
    kin = model.kinematics(q, v, a)
    names = model.segment_names
    rows = [kin.names.index(f"com_{s}") for s in names]
    pos, acc = kin.position[rows], kin.acceleration[rows]
    masses = model.segment_masses
    pnames = model.parameter_names
    inertias = np.array([model.parameter_vector[pnames.index(n)]
                         for n in _inertia_parameter_names(model)])
    alpha = model.segment_angles(a)  # the angle map is linear, so α = map @ q̈ exactly
    return InertialWrenches(names, masses, inertias, pos, acc, alpha, -masses[:, None] * acc,
                            -inertias * alpha, model.gravity_m_s2)


@dataclass(frozen=True)
class ZeroMomentPoint:
    """The ZMP on the ground line y = ``ground_y``, from three equivalent forms.

    Attributes
    ----------
    x_ratio : float
        Explicit ratio form (eq. 19 solved for x_P) [m]. The value to use; also :attr:`x`.
    x_moment_balance : float
        Eq. (19) as printed: the segment-wise moment Σ[PC_i × (F_i^in + m_i g⃗) + M_Ci^in]
        evaluated with cross products about trial points and its affine root in x_P [m].
    x_lumped : float
        Eq. (18) as printed: the wrench reduced to the whole-body centre of mass C, with
        F^in = −m a_C (from ``center_of_mass_acceleration``) and M_C^in = −Ḣ_C [m].
    ground_y : float
        Height of the ground line [m].
    normal_force : float
        Σ m_i (ÿ_i + g): the vertical ground reaction the motion needs [N]. The ZMP is nan
        where it is zero (free fall) and meaningless where it is negative (feet would pull).
    """

    x_ratio: float
    x_moment_balance: float
    x_lumped: float
    ground_y: float
    normal_force: float

    @property
    def x(self) -> float:
        """x of the ZMP [m] (the ratio form)."""
        return self.x_ratio

    @property
    def point(self) -> FloatArray:
        """(x, y) of the ZMP [m], shape (2,)."""
        return np.array([self.x_ratio, self.ground_y])


def _ratio(w: InertialWrenches, ground_y: float, at_rest: Sequence[str] = ()) -> tuple[float, float]:
    """(x, normal force) of the explicit ratio form; segments in ``at_rest`` contribute gravity only."""
    g = w.gravity_m_s2
    moving = np.array([n not in at_rest for n in w.names], dtype=float)
    x, y = w.com_position[:, 0], w.com_position[:, 1]
    xdd, ydd = w.com_acceleration[:, 0] * moving, w.com_acceleration[:, 1] * moving
    alpha = w.angular_acceleration * moving
    vertical = w.masses * (ydd + g)
    normal = float(np.sum(vertical))
    num = float(np.sum(vertical * x - w.masses * xdd * (y - ground_y) + w.inertias * alpha))
    return (num / normal if normal != 0.0 else math.nan), normal


def zero_moment_point(model: PlanarModel, q: FloatArray, v: FloatArray, a: FloatArray,
                      ground_y: float = 0.0) -> ZeroMomentPoint:
    """The ZMP of a motion on the ground line y = ``ground_y`` (eqs. 18-19, Fig. 14).

    Parameters
    ----------
    model : FullModel or ReducedModel
    q, v, a : ndarray, shape (nq,)
        State and acceleration; for a stance use the constrained accelerations.
    ground_y : float
        Ground height [m] (the sole's: e.g. the heel's y for a flat foot).

    Returns
    -------
    ZeroMomentPoint
        The ratio, moment-balance (19) and centre-of-mass (18) forms; they agree to rounding.
    """
    w = segment_inertial_wrenches(model, q, v, a)
    x_ratio, normal = _ratio(w, ground_y)
    if normal == 0.0:
        return ZeroMomentPoint(math.nan, math.nan, math.nan, float(ground_y), normal)
    # Eq. (19) literally: the moment about P = (x, y_g) is affine in x; two trial points fix it.
    x0 = float(np.min(w.com_position[:, 0]))
    m0 = w.moment_about(np.array([x0, ground_y]))
    m1 = w.moment_about(np.array([x0 + 1.0, ground_y]))
    x_balance = x0 - m0 / (m1 - m0)
    # Eq. (18): everything reduced to the whole-body centre of mass C.
    mass = float(np.sum(w.masses))
    com = w.masses @ w.com_position / mass
    a_com = model.center_of_mass_acceleration(q, v, a)
    h_dot = float(np.sum(w.inertias * w.angular_acceleration)
                  + np.sum(_cross(w.com_position - com, w.masses[:, None] * w.com_acceleration)))
    resultant = np.array([0.0, -mass * w.gravity_m_s2]) - mass * a_com  # m g⃗ + F^in
    # (C − P) × resultant − Ḣ_C = 0 with P = (x, y_g), solved for x:
    #   (C_x − x) R_y − (C_y − y_g) R_x − Ḣ_C = 0.
    x_lumped = float(com[0] - ((com[1] - ground_y) * resultant[0] + h_dot) / resultant[1])
    return ZeroMomentPoint(x_ratio, float(x_balance), x_lumped, float(ground_y), normal)


# --- support polygon ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SupportPolygon:
    """The support "polygon" of a planar stance: an interval of the ground line.

    Attributes
    ----------
    x_min, x_max : float
        Ends of the interval [m]: the convex hull of the stance feet's ground contacts.
    ground_y : float
        Height of the ground line [m].
    feet : tuple of (side, x_min, x_max)
        Each foot's own interval [m]; a rolling sole's has zero width.
    """

    x_min: float
    x_max: float
    ground_y: float
    feet: tuple[tuple[str, float, float], ...]

    @property
    def width(self) -> float:
        """x_max − x_min [m]."""
        return self.x_max - self.x_min

    def contains(self, x: float, tolerance: float = 0.0) -> bool:
        """Whether x lies in [x_min − tolerance, x_max + tolerance]."""
        return self.x_min - tolerance <= x <= self.x_max + tolerance


def support_polygon(model: FullModel, q: FloatArray, contacts: Sequence[FootContact],
                    ground_tolerance_m: float = 1e-6) -> SupportPolygon:
    """The ground interval that supports the body (Fig. 14: single and double support).

    * ``flat`` foot: heel to toe, the x of the heel and toe points at q (the sole on the ground);
    * ``rolling`` foot: the single contact point x = a_x − h′(θ) (:mod:`sagittal.model.soles`),
      an interval of zero width. A ZMP can then only be *on* it (margin 0) or outside: a foot
      touching in a point gives no moment, so the body is balanced only with the ZMP exactly
      at the contact point;
    * double support: the convex hull of both feet's intervals (area A of Fig. 14(c)).

    Parameters
    ----------
    model : FullModel
    q : ndarray, shape (13,)
    contacts : sequence of FootContact
        The stance feet (one or two).
    ground_tolerance_m : float
        How far apart the feet's ground heights may be [m]; double support on uneven ground
        has no single ground line and raises.

    Raises
    ------
    ContactError
        No contacts, or feet on ground lines further apart than ``ground_tolerance_m``.
    """
    if not contacts:
        raise ContactError("no stance feet: the support polygon is empty (flight)")
    q = np.ascontiguousarray(q, dtype=float)
    P = model.point_positions(q)
    names = model.point_names
    angles = model.segment_angles(q)
    feet, heights = [], []
    for c in contacts:
        s = c.side[0]
        if c.kind == "flat":
            heel, toe = P[names.index(f"{s}_heel")], P[names.index(f"{s}_toe")]
            lo, hi = sorted((float(heel[0]), float(toe[0])))
            heights.append(float(heel[1]))
        else:
            if model.body is None:
                raise ParameterError("body", None, "a model built from BodyParameters")
            leg = model.body.leg(c.side)
            theta = float(angles[_FOOT_SEGMENT[c.side]])
            # The contact point: on the sole, or on its toe or heel edge while the foot pivots.
            lo = hi = float(P[names.index(f"{s}_ankle"), 0] - sole_geometry(leg.foot).support(theta)[1])
            heights.append(float(c.reference[1]))
        feet.append((c.side, lo, hi))
    if max(heights) - min(heights) > ground_tolerance_m:
        raise ContactError(f"stance feet on different ground heights {heights} m: no single "
                           "support line")
    return SupportPolygon(min(f[1] for f in feet), max(f[2] for f in feet), float(np.mean(heights)),
                          tuple(feet))


def zmp_margin(x_zmp: float, polygon: SupportPolygon | Sequence[float] | FloatArray) -> float:
    """Signed distance from the ZMP to the nearest edge of the support interval [m].

    Positive inside, zero on an edge, negative outside (minus the distance to the nearer edge):
    min(x − x_min, x_max − x). For a rolling sole (zero width) it is −|x − x_contact| ≤ 0.

    Parameters
    ----------
    x_zmp : float
        [m]
    polygon : SupportPolygon or (x_min, x_max)
    """
    if isinstance(polygon, SupportPolygon):
        lo, hi = polygon.x_min, polygon.x_max
    else:
        lo, hi = (float(e) for e in polygon)
    if not lo <= hi:
        raise ParameterError("polygon", (lo, hi), "an interval with x_min <= x_max")
    return float(min(x_zmp - lo, hi - x_zmp))


# --- foot-rotation indicator --------------------------------------------------------------------
def foot_rotation_indicator(model: FullModel, q: FloatArray, v: FloatArray, a: FloatArray,
                            side: str, ground_y: float = 0.0) -> float:
    """Goswami's (1999) foot-rotation indicator (FRI) of single support on a flat foot [m].

    The FRI is the point on the ground where the net ground reaction would have to act for the
    stance foot to stay at rest (§1.1), given the motion of the rest of the body. The rest of the
    body (every segment but the stance foot) moves with its actual accelerations; its inertial
    and gravity wrenches reach the foot through the ankle (ankle torque included), and the foot,
    held at rest, adds only its weight. The moment balance of that system about (x, y_g), i.e.
    the ratio form of eq. (19) with the foot's inertial terms set to zero, gives::

        x_FRI = [m_f g x_f + Σ_{i≠f} (m_i (ÿ_i + g) x_i − m_i ẍ_i (y_i − y_g) + I_i α_i)]
                / [m_f g + Σ_{i≠f} m_i (ÿ_i + g)].

    While the foot does not rotate (a flat, pinned foot: c̈_f = 0, α_f = 0) this is the ZMP and
    the centre of pressure. Unlike them it may leave the support polygon: the ZMP is the centre
    of pressure and so cannot pass the sole's edge. When the ankle torque (or the body's motion)
    demands more moment than the sole can give, the foot starts to rotate about its edge; the
    CoP/ZMP then sits *on* that edge (margin 0), while the FRI goes beyond it. Its distance past
    the edge times the normal force is the moment that would stop the foot, approximately
    −Ḣ_f,edge, the rate of the foot's own angular momentum about the edge: before the heel
    lifts (pinned foot) the FRI is the fictitious CoP that the pinned contact would need, far
    outside; once the light foot pivots it is only just outside. The tests show both with a
    strong plantarflexion torque: pinned CoP 0.18 m past the toe; pivoting about the toe, ZMP on
    the toe to 1e-15 m and FRI 1.0 mm past it (foot α = −65 rad/s²).

    Parameters
    ----------
    model : FullModel
    q, v, a : ndarray, shape (13,)
        State and the actual accelerations (e.g. of a pinned or a pivoting foot).
    side : {"right", "left"}
        The stance foot.
    ground_y : float
        Ground height [m].

    Returns
    -------
    float
        x of the FRI [m]; nan where the vertical reaction needed is zero.
    """
    if side not in _FOOT_SEGMENT:
        raise ParameterError("side", side, "'right' or 'left'")
    w = segment_inertial_wrenches(model, q, v, a)
    return _ratio(w, ground_y, at_rest=(model.segment_names[_FOOT_SEGMENT[side]],))[0]
