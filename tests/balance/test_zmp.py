"""The ZMP (eqs. 18-19), the support polygon and margin, and the foot-rotation indicator.

Oracles: the static ZMP is the ground projection of the centre of mass; the three forms of the ZMP
agree; along simulated stances the ZMP equals the centre of pressure of the contact forces that
the constrained forward dynamics computes independently (KKT multipliers); the FRI equals the CoP
while the foot is pinned and matches a free-body balance of the foot when it pivots.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import sagittal as sg
from sagittal.balance import (
    SupportPolygon,
    foot_rotation_indicator,
    segment_inertial_wrenches,
    support_polygon,
    zero_moment_point,
    zmp_margin,
)
from sagittal.model.contact import (
    FootContact,
    constrained_forward_dynamics,
    constrained_inverse_dynamics,
)
from sagittal.params import JointFriction, TwoArcSole
from tests.support import (
    consistent_velocity,
    double_stance_pose,
    random_body,
    random_state,
    standing_on_right_foot,
)

BODY = sg.presets.winter_subject()
MODEL = sg.FullModel(BODY)
FRICTIONLESS = JointFriction(0.0, 0.0, 0.0, 0.0, 0.0)
SPRING = 2000.0  # N·m/rad: joint springs that hold a posture
CROSS = np.array([[0.0, 1.0], [-1.0, 0.0]])  # r × f = r @ CROSS @ f in the plane


def _rocker() -> sg.FullModel:
    """Winter's subject on long two-arc soles round enough to stand on (as in test_contact)."""
    sole = TwoArcSole(heel_radius_m=1.3, toe_radius_m=1.6, contact_forward_m=0.0)
    right, left = (replace(leg, foot=replace(leg.foot, heel_m=0.25, toe_m=0.3, sole=sole))
                   for leg in (BODY.right_leg, BODY.left_leg))
    return sg.FullModel(replace(BODY, friction=FRICTIONLESS, right_leg=right, left_leg=left))


def _simulate(model: sg.FullModel, q0: np.ndarray, v0: np.ndarray, contacts: list[FootContact],
              spring: float, duration: float, samples: int = 61) -> np.ndarray:
    """States (samples, 26) of the exact constrained ODE (no Baumgarte), DOP853, tight tolerances."""
    theta0 = q0[3:].copy()

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        q, v = x[:13], x[13:]
        r = constrained_forward_dynamics(model, q, v, -spring * (q[3:] - theta0), contacts)
        return np.concatenate([v, r.acceleration])

    sol = solve_ivp(rhs, (0.0, duration), np.concatenate([q0, v0]), method="DOP853", rtol=1e-11,
                    atol=1e-11, t_eval=np.linspace(0.0, duration, samples))
    assert sol.success, sol.message
    return sol.y.T


def _heel_y(model: sg.FullModel, q: np.ndarray, side: str = "right") -> float:
    return float(model.point_positions(q)[model.point_names.index(f"{side[0]}_heel"), 1])


# --- the ZMP itself ----------------------------------------------------------------------------------
def test_static_zmp_is_the_ground_projection_of_the_centre_of_mass() -> None:
    rng = np.random.default_rng(10)
    worst = 0.0
    for k in range(40):
        body = random_body(rng, symmetric=k % 2 == 1)
        model: sg.FullModel | sg.ReducedModel = sg.FullModel(body) if k % 2 == 0 else sg.ReducedModel(body)
        q, _, _ = random_state(rng, model.nq)
        zero = np.zeros(model.nq)
        z = zero_moment_point(model, q, zero, zero, ground_y=float(rng.uniform(-1.0, 1.0)))
        com_x = model.center_of_mass(q)[0]
        assert z.normal_force == pytest.approx(model.total_mass_kg * model.gravity_m_s2, rel=1e-14)
        worst = max(worst, abs(z.x - com_x), abs(z.x_moment_balance - com_x), abs(z.x_lumped - com_x))
    print(f"static ZMP vs COM projection: max |Δx| = {worst:.1e} m")
    assert worst <= 1e-12


def test_inertial_wrenches_are_minus_mass_times_acceleration() -> None:
    rng = np.random.default_rng(11)
    q, v, a = random_state(rng, 13)
    w = segment_inertial_wrenches(MODEL, q, v, a)
    kin = MODEL.kinematics(q, v, a)
    assert w.names == MODEL.segment_names
    np.testing.assert_array_equal(w.masses, MODEL.segment_masses)
    assert w.inertias[0] == BODY.trunk.inertia_com_kg_m2
    assert w.inertias[3] == BODY.right_leg.foot.inertia_com_kg_m2
    for i, name in enumerate(w.names):
        pos, _, acc = kin[f"com_{name}"]
        np.testing.assert_array_equal(w.com_position[i], pos)
        np.testing.assert_allclose(w.force[i], -w.masses[i] * acc, rtol=1e-15)
    # α is the second derivative of the absolute angles: check against finite differences.
    h = 1e-4
    angle = [MODEL.segment_angles(q + s * h * v + 0.5 * (s * h) ** 2 * a) for s in (-1, 0, 1)]
    np.testing.assert_allclose(w.angular_acceleration, (angle[0] - 2 * angle[1] + angle[2]) / h**2,
                               atol=1e-6)
    np.testing.assert_allclose(w.moment, -w.inertias * w.angular_acceleration, rtol=1e-15)


def test_spin_term_has_the_ccw_sign() -> None:
    """Adding trunk inertia ΔI while the trunk spins up CCW (α > 0) moves the ZMP forward by
    ΔI α / N: the ground must push ahead of the centre of mass to give the CCW moment."""
    q = double_stance_pose(MODEL)
    v, a = np.zeros(13), np.zeros(13)
    a[2] = 10.0  # trunk angular acceleration, CCW [rad/s²]
    trunk = replace(BODY.trunk, inertia_com_kg_m2=BODY.trunk.inertia_com_kg_m2 + 0.5)
    heavier = sg.FullModel(replace(BODY, trunk=trunk))
    z, z_heavy = zero_moment_point(MODEL, q, v, a), zero_moment_point(heavier, q, v, a)
    assert z_heavy.normal_force == z.normal_force
    assert z_heavy.x - z.x == pytest.approx(0.5 * 10.0 / z.normal_force, rel=1e-12)


def test_eq18_and_eq19_forms_agree_on_random_states() -> None:
    rng = np.random.default_rng(12)
    worst, spin_only = 0.0, []
    for k in range(100):
        body = random_body(rng, symmetric=k % 4 == 3)
        model: sg.FullModel | sg.ReducedModel = sg.ReducedModel(body) if k % 4 == 3 else sg.FullModel(body)
        q, v, a = random_state(rng, model.nq)
        ground_y = float(rng.uniform(-1.0, 1.0))
        z = zero_moment_point(model, q, v, a, ground_y)
        scale = max(1.0, abs(z.x))  # the ZMP runs off to infinity as the normal force goes to 0
        worst = max(worst, abs(z.x_ratio - z.x_moment_balance) / scale,
                    abs(z.x_ratio - z.x_lumped) / scale)
        # Eq. (18) with M_C^in read as −Σ I_i α_i only (no motion of the segments about C).
        w = segment_inertial_wrenches(model, q, v, a)
        mass = w.masses.sum()
        com = w.masses @ w.com_position / mass
        a_com = w.masses @ w.com_acceleration / mass
        r = np.array([0.0, -mass * model.gravity_m_s2]) - mass * a_com
        x_spin = com[0] - ((com[1] - ground_y) * r[0] + np.sum(w.inertias * w.angular_acceleration)) / r[1]
        spin_only.append(abs(x_spin - z.x))
    print(f"eq. (18) vs (19) vs ratio: max |Δx|/max(1 m, |x|) = {worst:.1e}; eq. (18) with spin-only "
          f"M_C^in is off by median {np.median(spin_only):.2e} m")
    assert worst <= 1e-10
    assert np.median(spin_only) > 1e-2


# --- ZMP = centre of pressure along simulated stances -----------------------------------------------
def test_zmp_equals_cop_along_a_pinned_single_support_fall() -> None:
    model = sg.FullModel(replace(BODY, friction=FRICTIONLESS))
    q0, contacts = standing_on_right_foot(model, "flat")
    q0[2] = 0.05  # trunk leaning: the chain falls about the pinned foot
    v0 = consistent_velocity(model, q0, contacts, np.r_[0, 0, 0.3, np.full(10, 0.5)])
    worst, fri_worst, dynamic = 0.0, 0.0, 0.0
    for x in _simulate(model, q0, v0, contacts, spring=0.0, duration=0.8):
        q, v = x[:13], x[13:]
        r = constrained_forward_dynamics(model, q, v, np.zeros(10), contacts)
        ground_y = _heel_y(model, q)
        z = zero_moment_point(model, q, v, r.acceleration, ground_y)
        worst = max(worst, abs(z.x - r.feet[0].cop_x))
        dynamic = max(dynamic, abs(z.x - model.center_of_mass(q)[0]))
        fri = foot_rotation_indicator(model, q, v, r.acceleration, "right", ground_y)
        fri_worst = max(fri_worst, abs(fri - r.feet[0].cop_x))
    print(f"pinned single-support fall, 0.8 s: max |ZMP − CoP| = {worst:.1e} m, "
          f"|FRI − CoP| = {fri_worst:.1e} m; max |ZMP − COM x| = {dynamic:.3f} m")
    assert worst <= 1e-9
    assert fri_worst <= 1e-9
    assert dynamic > 0.05  # the inertial terms matter


def test_zmp_equals_combined_cop_along_double_support() -> None:
    q0 = double_stance_pose(MODEL)
    contacts = [FootContact.at(MODEL, q0, s, "flat") for s in ("right", "left")]
    v0 = consistent_velocity(MODEL, q0, contacts, np.r_[0.0, 0.0, 0.3, np.full(10, 0.4)])
    worst, inside, dynamic = 0.0, 0, 0.0
    for x in _simulate(MODEL, q0, v0, contacts, spring=SPRING, duration=0.8):
        q, v = x[:13], x[13:]
        r = constrained_forward_dynamics(MODEL, q, v, -SPRING * (q[3:] - q0[3:]), contacts)
        fy = np.array([f.force[1] for f in r.feet])
        cop = float(fy @ [f.cop_x for f in r.feet] / fy.sum())
        polygon = support_polygon(MODEL, q, contacts)
        z = zero_moment_point(MODEL, q, v, r.acceleration, polygon.ground_y)
        worst = max(worst, abs(z.x - cop))
        dynamic = max(dynamic, abs(z.x - MODEL.center_of_mass(q)[0]))
        inside += zmp_margin(z.x, polygon) > 0
    print(f"double support (flat, springs), 0.8 s: max |ZMP − combined CoP| = {worst:.1e} m; "
          f"max |ZMP − COM x| = {dynamic:.3f} m")
    assert worst <= 1e-9
    assert dynamic > 0.01
    assert inside > 0


def test_zmp_equals_cop_on_a_rolling_sole() -> None:
    model = _rocker()
    q0, contacts = standing_on_right_foot(model, "rolling")
    v0 = consistent_velocity(model, q0, contacts, np.r_[0.0, 0.0, 0.05, np.full(10, 0.2)])
    worst, margins, dynamic = 0.0, [], 0.0
    for x in _simulate(model, q0, v0, contacts, spring=SPRING, duration=0.5, samples=26):
        q, v = x[:13], x[13:]
        r = constrained_forward_dynamics(model, q, v, -SPRING * (q[3:] - q0[3:]), contacts)
        polygon = support_polygon(model, q, contacts)
        z = zero_moment_point(model, q, v, r.acceleration, contacts[0].reference[1])
        worst = max(worst, abs(z.x - r.feet[0].cop_x))
        margins.append(zmp_margin(z.x, polygon))
        dynamic = max(dynamic, abs(z.x - model.center_of_mass(q)[0]))
    print(f"rolling single support, 0.5 s: max |ZMP − CoP| = {worst:.1e} m; "
          f"max |ZMP − COM x| = {dynamic:.3f} m")
    assert worst <= 1e-9
    # A point support: the ZMP is on it, never strictly inside.
    assert max(abs(m) for m in margins) <= 1e-9


# --- support polygon and margin -----------------------------------------------------------------
def test_support_polygon_of_flat_rolling_and_double_support() -> None:
    q = double_stance_pose(MODEL)
    P, names = MODEL.point_positions(q), MODEL.point_names

    def x(point: str) -> float:
        return float(P[names.index(point), 0])

    right_flat = support_polygon(MODEL, q, [FootContact.at(MODEL, q, "right", "flat")])
    assert (right_flat.x_min, right_flat.x_max) == (x("r_heel"), x("r_toe"))
    assert right_flat.width == pytest.approx(BODY.right_leg.foot.heel_m + BODY.right_leg.foot.toe_m)
    assert right_flat.ground_y == pytest.approx(0.0, abs=1e-12)

    # Rolling at foot angle 0 on a two-arc sole with the arcs meeting below the ankle: the
    # contact point is under the ankle, an interval of zero width.
    rolling = support_polygon(MODEL, q, [FootContact.at(MODEL, q, "right", "rolling")])
    assert rolling.width == 0.0
    assert rolling.x_min == pytest.approx(x("r_ankle"), abs=1e-12)

    both = [FootContact.at(MODEL, q, s, "flat") for s in ("right", "left")]
    double = support_polygon(MODEL, q, both)
    assert x("l_heel") < x("r_heel") and x("l_toe") < x("r_toe")  # right foot ahead
    assert (double.x_min, double.x_max) == (x("l_heel"), x("r_toe"))  # the hull of both soles
    assert [f[0] for f in double.feet] == ["right", "left"]
    # Standing still the ZMP is the COM projection, between the feet here.
    zero = np.zeros(13)
    z = zero_moment_point(MODEL, q, zero, zero, double.ground_y)
    assert zmp_margin(z.x, double) > 0
    assert double.contains(z.x)

    mixed = [FootContact.at(MODEL, q, "right", "flat"), FootContact.at(MODEL, q, "left", "rolling")]
    assert support_polygon(MODEL, q, mixed).x_max == x("r_toe")

    raised = q.copy()
    raised[7] -= 0.2  # left knee flexed: the left foot leaves the ground line of the right one
    with pytest.raises(sg.ContactError, match="different ground heights"):
        support_polygon(MODEL, raised, [FootContact.at(MODEL, raised, s, "flat")
                                        for s in ("right", "left")])
    with pytest.raises(sg.ContactError, match="empty"):
        support_polygon(MODEL, q, [])


def test_zmp_margin_sign() -> None:
    polygon = SupportPolygon(-0.05, 0.15, 0.0, (("right", -0.05, 0.15),))
    assert zmp_margin(0.05, polygon) == pytest.approx(0.1)  # centre: half the width
    assert zmp_margin(0.12, polygon) == pytest.approx(0.03)  # nearest edge is the toe
    assert zmp_margin(0.15, polygon) == 0.0
    assert zmp_margin(0.20, polygon) == pytest.approx(-0.05)  # outside: minus the distance
    assert zmp_margin(-0.08, (-0.05, 0.15)) == pytest.approx(-0.03)
    assert zmp_margin(0.3, (0.2, 0.2)) == pytest.approx(-0.1)  # a point support
    assert zmp_margin(0.2, (0.2, 0.2)) == 0.0
    with pytest.raises(sg.ParameterError):
        zmp_margin(0.0, (0.1, -0.1))


# --- foot-rotation indicator ----------------------------------------------------------------------
def test_fri_equals_cop_while_the_pinned_foot_holds_with_the_cop_inside() -> None:
    q0, contacts = standing_on_right_foot(MODEL, "flat")
    v0 = consistent_velocity(MODEL, q0, contacts, np.r_[0.0, 0.0, 0.2, np.full(10, 0.3)])
    worst, margins = 0.0, []
    for x in _simulate(MODEL, q0, v0, contacts, spring=SPRING, duration=0.6, samples=31):
        q, v = x[:13], x[13:]
        r = constrained_forward_dynamics(MODEL, q, v, -SPRING * (q[3:] - q0[3:]), contacts)
        polygon = support_polygon(MODEL, q, contacts)
        fri = foot_rotation_indicator(MODEL, q, v, r.acceleration, "right", polygon.ground_y)
        worst = max(worst, abs(fri - r.feet[0].cop_x))
        margins.append(zmp_margin(r.feet[0].cop_x, polygon))
    print(f"pinned foot, CoP inside (min margin {min(margins) * 1e3:.1f} mm): "
          f"max |FRI − CoP| = {worst:.1e} m")
    assert min(margins) > 0
    assert worst <= 1e-9


def _toe_pivot_dynamics(model: sg.FullModel, q: np.ndarray, v: np.ndarray,
                        tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Accelerations and the ground force on the right foot with its toe point pinned (a hinge):
    the foot free to rotate about the toe edge."""
    i = model.point_names.index("r_toe")
    J = model.point_jacobians(q)[i]
    drift = model.kernels.point_drifts(q, v, model.parameter_vector)[i]
    M = model.mass_matrix(q)
    rhs = model.torque_distribution() @ tau - model.bias_forces(q, v) - model.friction(v)
    kkt = np.block([[M, -J.T], [J, np.zeros((2, 2))]])
    sol = np.linalg.solve(kkt, np.concatenate([rhs, -drift]))
    return sol[:13], sol[13:]


def test_fri_leaves_the_polygon_when_the_foot_rotates_about_its_toe() -> None:
    q, contacts = standing_on_right_foot(MODEL, "flat")
    zero = np.zeros(13)
    tau = constrained_inverse_dynamics(MODEL, q, zero, zero, contacts).tau  # holds the pose
    tau[sg.conventions.FullJoint.RIGHT_ANKLE] -= 150.0  # plus a strong plantarflexion push
    polygon = support_polygon(MODEL, q, contacts)
    toe_x = polygon.x_max

    # With the foot pinned flat, the contact would need its CoP beyond the toe (inadmissible):
    # the FRI is that fictitious CoP.
    pinned = constrained_forward_dynamics(MODEL, q, zero, tau, contacts)
    fri_pinned = foot_rotation_indicator(MODEL, q, zero, pinned.acceleration, "right")
    assert pinned.feet[0].cop_x > toe_x
    assert fri_pinned == pytest.approx(pinned.feet[0].cop_x, abs=1e-9)

    # What happens instead: the heel lifts and the foot rotates about the toe. The ground force
    # acts at the toe, so the ZMP (= CoP) is clipped to the edge; the FRI lies beyond it.
    a, force = _toe_pivot_dynamics(MODEL, q, zero, tau)
    foot_alpha = MODEL.segment_angles(a)[sg.conventions.FullSegment.RIGHT_FOOT]
    assert foot_alpha < 0  # CW: toe down, heel up
    assert force[1] > 0  # the toe pushes: a physical contact
    z = zero_moment_point(MODEL, q, zero, a, polygon.ground_y)
    fri = foot_rotation_indicator(MODEL, q, zero, a, "right", polygon.ground_y)
    print(f"toe pivot: ZMP − toe = {z.x - toe_x:.1e} m, FRI − toe = {fri - toe_x:+.5f} m, "
          f"pinned CoP − toe = {pinned.feet[0].cop_x - toe_x:+.3f} m")
    assert abs(z.x - toe_x) <= 1e-9
    assert abs(zmp_margin(z.x, polygon)) <= 1e-9
    # Once the foot pivots, the moment that would stop it is only the light foot's own inertial
    # and weight moment, so the FRI is beyond the toe by millimetres, not by the pinned CoP's
    # decimetres; the sign is what tells that the foot rotates.
    assert zmp_margin(fri, polygon) < -1e-4

    # Definition check, independently: hold the foot at rest against the wrench the rest of the
    # body applies at the ankle; where must the ground reaction act?
    w = segment_inertial_wrenches(MODEL, q, zero, a)
    f = int(sg.conventions.FullSegment.RIGHT_FOOT)
    gravity = np.array([0.0, -MODEL.gravity_m_s2])
    toe = MODEL.point_positions(q)[MODEL.point_names.index("r_toe")]
    c_f = w.com_position[f]
    ankle_force = w.masses[f] * (w.com_acceleration[f] - gravity) - force  # on the foot
    # Its moment about c_f plus the ankle moment: I_f α_f − (toe − c_f) × R.
    ankle_moment = w.inertias[f] * w.angular_acceleration[f] - (toe - c_f) @ CROSS @ force
    held = -ankle_force - w.masses[f] * gravity  # ground reaction that keeps the foot at rest
    x_held = c_f[0] + ((polygon.ground_y - c_f[1]) * held[0] - ankle_moment) / held[1]
    assert fri == pytest.approx(x_held, abs=1e-9)
