"""Stance contact of the full model: flat (pinned) and rolling feet, single and double support."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import sagittal as sg
from sagittal.model.contact import (
    FootContact,
    admissibility,
    constrained_forward_dynamics,
    constrained_inverse_dynamics,
    constrained_torque_maps,
    constraint_drift,
    constraint_jacobian,
    constraint_residual,
)
from sagittal.params import EllipseSole, JointFriction, TwoArcSole
from tests.support import consistent_velocity, double_stance_pose, standing_on_right_foot

FRICTIONLESS = JointFriction(0.0, 0.0, 0.0, 0.0, 0.0)
BODY = sg.presets.winter_subject()
MODEL = sg.FullModel(BODY)
H = 1e-6


def _rocker(sole: TwoArcSole | EllipseSole) -> sg.FullModel:
    """Winter's subject, frictionless, on a long sole so round that standing on it is stable."""
    legs = {side: replace(leg, foot=replace(leg.foot, heel_m=0.25, toe_m=0.3, sole=sole))
            for side, leg in (("right_leg", BODY.right_leg), ("left_leg", BODY.left_leg))}
    return sg.FullModel(replace(BODY, friction=FRICTIONLESS, **legs))


ROCKERS = {
    "two_arcs": _rocker(TwoArcSole(heel_radius_m=1.3, toe_radius_m=1.6, contact_forward_m=0.0)),
    "ellipse": _rocker(EllipseSole(semi_axis_forward_m=1.3, semi_axis_vertical_m=1.0,
                                   center_forward_m=0.0)),
}


SPRING = 2000.0  # N·m/rad: stiffer than m g l, so the posture holds and the rocker stays on its sole


def _simulate(model: sg.FullModel, q0: np.ndarray, v0: np.ndarray, contacts: list[FootContact],
              spring: float, stabilisation: tuple[float, float], duration: float = 5.0):  # type: ignore[no-untyped-def]
    theta0 = q0[3:].copy()

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        q, v = x[:13], x[13:]
        tau = -spring * (q[3:] - theta0)
        r = constrained_forward_dynamics(model, q, v, tau, contacts, stabilisation)
        return np.concatenate([v, r.acceleration])

    sol = solve_ivp(rhs, (0.0, duration), np.concatenate([q0, v0]), method="DOP853",
                    rtol=1e-11, atol=1e-11, t_eval=np.linspace(0.0, duration, 251))
    assert sol.success, sol.message
    energy = np.array([model.total_energy(x[:13], x[13:])
                       + 0.5 * spring * np.sum((x[3:13] - theta0) ** 2) for x in sol.y.T])
    return sol, energy


def test_pinned_stance_passive_motion_conserves_energy() -> None:
    model = sg.FullModel(replace(BODY, friction=FRICTIONLESS))
    q0, contacts = standing_on_right_foot(model, "flat")
    q0[2] = 0.05  # trunk leaning: the chain falls about the pinned foot
    v0 = consistent_velocity(model, q0, contacts, np.r_[0, 0, 0.3, np.full(10, 0.5)])
    _, energy = _simulate(model, q0, v0, contacts, spring=0.0, stabilisation=(0.0, 0.0))
    drift = np.max(np.abs(energy - energy[0])) / abs(energy[0])
    print(f"pinned stance, passive 5 s: relative energy drift {drift:.2e}")
    assert drift <= 1e-8


@pytest.mark.parametrize("sole", list(ROCKERS))
def test_rolling_stance_conserves_energy(sole: str) -> None:
    """Joint springs (conservative) keep the posture; the body rocks on the rolling sole."""
    model = ROCKERS[sole]
    q0, contacts = standing_on_right_foot(model, "rolling")
    v0 = consistent_velocity(model, q0, contacts, np.r_[0.0, 0.0, 0.05, np.full(10, 0.2)])
    sol, energy = _simulate(model, q0, v0, contacts, spring=SPRING, stabilisation=(0.0, 0.0))
    drift = np.max(np.abs(energy - energy[0])) / abs(energy[0])
    print(f"rolling stance ({sole}), 5 s: relative energy drift {drift:.2e}")
    assert drift <= 1e-8
    foot_angles = [model.segment_angles(x[:13])[3] for x in sol.y.T]
    assert np.ptp(foot_angles) > 1e-3  # it really rolled


@pytest.mark.parametrize("kind", ["flat", "rolling"])
def test_stabilised_stance_drift_and_ground_force(kind: str) -> None:
    model = ROCKERS["two_arcs"] if kind == "rolling" else MODEL
    q0, contacts = standing_on_right_foot(model, kind)
    v0 = consistent_velocity(model, q0, contacts, np.r_[0.0, 0.0, 0.05, np.full(10, 0.2)])
    sol, _ = _simulate(model, q0, v0, contacts, spring=SPRING, stabilisation=(10.0, 10.0))
    drift = max(np.max(np.abs(constraint_residual(model, x[:13], contacts))) for x in sol.y.T)
    print(f"{kind} stance, 5 s, Baumgarte (10, 10): constraint drift {drift:.2e}")
    assert drift <= 1e-9
    mass = model.total_mass_kg
    gravity = np.array([0.0, -model.gravity_m_s2])
    worst = 0.0
    for x in sol.y.T[::10]:
        q, v = x[:13], x[13:]
        r = constrained_forward_dynamics(model, q, v, -SPRING * (q[3:] - q0[3:]), contacts,
                                         (10.0, 10.0))
        a_com = model.center_of_mass_acceleration(q, v, r.acceleration)
        worst = max(worst, float(np.max(np.abs(r.ground_force - mass * (a_com - gravity)))))
    print(f"{kind} stance: |GRF − m (a_com − g)| ≤ {worst:.1e} N")
    assert worst <= 1e-8


@pytest.mark.parametrize("kind", ["flat", "rolling"])
@pytest.mark.parametrize("feet", [("right",), ("right", "left")])
def test_constraint_jacobian_and_drift_match_finite_differences(kind: str, feet: tuple[str, ...]) -> None:
    q = double_stance_pose(MODEL)
    contacts = [FootContact.at(MODEL, q, s, kind) for s in feet]  # type: ignore[arg-type]
    rng = np.random.default_rng(1)
    for _ in range(5):
        qs = q + rng.uniform(-0.05, 0.05, 13)
        v = rng.uniform(-2.0, 2.0, 13)
        J = constraint_jacobian(MODEL, qs, contacts)
        fd = np.stack([(constraint_residual(MODEL, qs + H * e, contacts)
                        - constraint_residual(MODEL, qs - H * e, contacts)) / (2 * H)
                       for e in np.eye(13)], axis=1)
        assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))
        jdot_v = (constraint_jacobian(MODEL, qs + H * v, contacts)
                  - constraint_jacobian(MODEL, qs - H * v, contacts)) @ v / (2 * H)
        drift = constraint_drift(MODEL, qs, v, contacts)
        assert np.max(np.abs(drift - jdot_v)) < 1e-6 * max(1.0, np.max(np.abs(drift)))


def _admissible(model: sg.FullModel, q: np.ndarray, feet: tuple, contacts: list) -> bool:  # type: ignore[type-arg]
    """Every foot pushes, inside the cone, with its centre of pressure on the sole."""
    names = model.point_names
    p = model.point_positions(q)
    for f, c in zip(feet, contacts, strict=True):
        fx, fy = f.force
        heel, toe = p[names.index(f"{c.side[0]}_heel"), 0], p[names.index(f"{c.side[0]}_toe"), 0]
        if fy < 0 or abs(fx) > c.friction_coefficient * fy or not heel <= f.cop_x <= toe:
            return False
    return True


@pytest.mark.parametrize("kind", ["flat", "rolling"])
def test_double_support_inverse_then_forward_dynamics(kind: str) -> None:
    q = double_stance_pose(MODEL)
    contacts = [FootContact.at(MODEL, q, s, kind) for s in ("right", "left")]  # type: ignore[arg-type]
    zero = np.zeros(13)
    static = constrained_inverse_dynamics(MODEL, q, zero, zero, contacts).tau
    rng = np.random.default_rng(2)
    compared = 0
    for _ in range(8):
        v = consistent_velocity(MODEL, q, contacts, rng.uniform(-0.5, 0.5, 13))
        tau0 = static + rng.uniform(-5, 5, 10)
        fwd0 = constrained_forward_dynamics(MODEL, q, v, tau0, contacts)
        a = fwd0.acceleration
        inv = constrained_inverse_dynamics(MODEL, q, v, a, contacts)
        assert inv.residual < 1e-8
        # The chosen torques reproduce the motion and its ground forces ...
        fwd = constrained_forward_dynamics(MODEL, q, v, inv.tau, contacts)
        assert np.max(np.abs(fwd.acceleration - a)) < 1e-8
        assert np.allclose(fwd.multipliers, inv.multipliers, rtol=1e-7, atol=1e-7)
        # ... and, where tau0 was admissible, are admissible and no larger than tau0.
        if _admissible(MODEL, q, fwd0.feet, contacts):
            compared += 1
            assert inv.admissible, inv.message
            assert np.linalg.norm(inv.tau) <= np.linalg.norm(tau0) + 1e-9
    assert compared >= 4


def test_single_flat_support_inverse_dynamics_is_unique() -> None:
    q = double_stance_pose(MODEL)
    contacts = [FootContact.at(MODEL, q, "right", "flat")]
    v = consistent_velocity(MODEL, q, contacts, np.full(13, 0.3))
    tau0 = np.linspace(-10, 10, 10)
    fwd = constrained_forward_dynamics(MODEL, q, v, tau0, contacts)
    inv = constrained_inverse_dynamics(MODEL, q, v, fwd.acceleration, contacts)
    np.testing.assert_allclose(inv.tau, tau0, atol=1e-8)
    np.testing.assert_allclose(inv.multipliers, fwd.multipliers, atol=1e-8)


def test_static_pose_ground_force_and_centre_of_pressure() -> None:
    q = double_stance_pose(MODEL)
    zero = np.zeros(13)
    inv = constrained_inverse_dynamics(MODEL, q, zero, zero, [FootContact.at(MODEL, q, "right", "flat")])
    weight = MODEL.total_mass_kg * MODEL.gravity_m_s2
    assert inv.feet[0].force == pytest.approx([0.0, weight], abs=1e-9)
    assert inv.feet[0].cop_x == pytest.approx(MODEL.center_of_mass(q)[0], abs=1e-12)


def test_no_admissible_forces_is_reported() -> None:
    q = double_stance_pose(MODEL)
    contacts = [FootContact.at(MODEL, q, s, "flat") for s in ("right", "left")]  # type: ignore[arg-type]
    v = np.zeros(13)
    a = np.zeros(13)
    a[[4, 7]] = -300.0  # both knees folding so fast that the body drops faster than gravity
    J = constraint_jacobian(MODEL, q, contacts)
    a = a - np.linalg.pinv(J) @ (J @ a + constraint_drift(MODEL, q, v, contacts))
    assert MODEL.center_of_mass_acceleration(q, v, a)[1] < -MODEL.gravity_m_s2
    inv = constrained_inverse_dynamics(MODEL, q, v, a, contacts)
    assert not inv.admissible
    assert "pulls on the ground" in inv.message
    with pytest.raises(sg.ContactError, match="no admissible ground forces"):
        constrained_inverse_dynamics(MODEL, q, v, a, contacts, strict=True)


def test_rolling_past_the_toe_pivots_on_the_toe_edge() -> None:
    """Past the sole's toe the rolling contact becomes a pivot on the toe edge: the contact
    point is the edge's material point, fixed on the ground, and the constraint is continuous
    (value and rate) through the edge angle."""
    from sagittal.model.soles import sole_geometry

    q, _ = standing_on_right_foot(MODEL, "rolling")
    q[5] = -1.2  # foot rotated heel-up far beyond the toe arc
    contact = FootContact.at(MODEL, q, "right", "rolling")
    sole = sole_geometry(MODEL.body.right_leg.foot)
    toe = sole.edges[0]
    theta = float(MODEL.segment_angles(q)[MODEL.segment_names.index("r_foot")])
    assert theta < toe.theta and sole.pivoting(theta) == 1
    ankle = MODEL.point_positions(q)[MODEL.point_names.index("r_ankle")]
    c, s = np.cos(theta), np.sin(theta)
    edge_world = ankle + np.array([c * toe.point[0] - s * toe.point[1], s * toe.point[0] + c * toe.point[1]])
    h, dh, *_ = sole.support(theta)
    np.testing.assert_allclose(ankle - [dh, h], edge_world, atol=1e-15)
    np.testing.assert_allclose(edge_world[1], contact.reference[1], atol=1e-15)
    # The edge point does not move while the foot turns about it (q̇ of the foot angle only, the
    # base compensating): the contact's Jacobian gives the edge's velocity.
    J = constraint_jacobian(MODEL, q, [contact])
    v = np.zeros(13)
    v[5] = 1.0
    v[:2] = -np.linalg.lstsq(J[:, :2], J[:, 5], rcond=None)[0]
    moved = q + 1e-7 * v
    P = MODEL.point_positions(moved)[MODEL.point_names.index("r_ankle")]
    th = theta + 1e-7
    c, s = np.cos(th), np.sin(th)
    edge_after = P + np.array([c * toe.point[0] - s * toe.point[1], s * toe.point[0] + c * toe.point[1]])
    np.testing.assert_allclose(edge_after, edge_world, atol=1e-12)
    # Continuity through the edge angle: h, h′ and H meet, h″ jumps (rolling arc → pivot).
    below, above = sole.support(toe.theta - 1e-10), sole.support(toe.theta + 1e-10)
    np.testing.assert_allclose([below[0], below[1], below[4]], [above[0], above[1], above[4]], atol=1e-9)


def _double_support_motion(kinds: tuple[str, str]
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[FootContact]]:
    """The crouched double stance moving: q, a consistent q̇, and the q̈ of some torques."""
    q = double_stance_pose(MODEL)
    contacts = [FootContact.at(MODEL, q, s, k) for s, k in zip(("right", "left"), kinds, strict=True)]  # type: ignore[arg-type]
    rng = np.random.default_rng(3)
    v = consistent_velocity(MODEL, q, contacts, rng.uniform(-0.5, 0.5, 13))
    zero = np.zeros(13)
    static = constrained_inverse_dynamics(MODEL, q, zero, zero, contacts).tau
    a = constrained_forward_dynamics(MODEL, q, v, static + rng.uniform(-5, 5, 10), contacts).acceleration
    return q, v, a, contacts


@pytest.mark.parametrize("kinds", [("flat", "flat"), ("rolling", "flat"), ("flat", "rolling")])
def test_double_support_normal_share_is_realised(kinds: tuple[str, str]) -> None:
    """An imposed split (0.3, 0.7) of the normal force is realised exactly, with the base equations
    holding and torques that reproduce the motion, unlike the least-torque split."""
    q, v, a, contacts = _double_support_motion(kinds)
    free = constrained_inverse_dynamics(MODEL, q, v, a, contacts)
    shared = constrained_inverse_dynamics(MODEL, q, v, a, contacts, normal_share=(0.3, 0.7))
    fy = np.array([f.force[1] for f in shared.feet])
    fy_free = np.array([f.force[1] for f in free.feet])
    print(f"{kinds}: right share {fy[0] / fy.sum():.15f} (least torque {fy_free[0] / fy_free.sum():.3f}), "
          f"residual {shared.residual:.1e}, |Δτ| {np.linalg.norm(shared.tau - free.tau):.1f} N·m")
    assert fy.min() > 0.0
    np.testing.assert_allclose(fy / fy.sum(), [0.3, 0.7], rtol=0, atol=1e-12)  # measured 1e-16
    # The multipliers' layout: Fy is the second entry of each contact's block.
    assert [shared.multipliers[0 + 1], shared.multipliers[contacts[0].rows + 1]] == list(fy)
    assert shared.residual < 1e-8  # measured ≤ 1.3e-12
    # Least torque splits otherwise (measured right shares 0.60, 0.66, 0.73) with other torques
    # (measured |Δτ| 30 to 48 N·m).
    assert abs(fy_free[0] / fy_free.sum() - 0.3) > 0.05
    assert np.linalg.norm(shared.tau - free.tau) > 1.0
    if shared.admissible and free.admissible:
        assert np.linalg.norm(shared.tau) >= np.linalg.norm(free.tau) - 1e-9
    # The closed chain driven by these torques moves as asked, with these ground forces.
    fwd = constrained_forward_dynamics(MODEL, q, v, shared.tau, contacts)
    np.testing.assert_allclose(fwd.acceleration, a, rtol=0, atol=1e-8)
    np.testing.assert_allclose(fwd.multipliers, shared.multipliers, rtol=1e-7, atol=1e-7)


@pytest.mark.parametrize("share", [(1.0,), (0.2, 0.3, 0.5)])
def test_normal_share_of_the_wrong_length_is_refused(share: tuple[float, ...]) -> None:
    """A share that is not one number per contact raises ParameterError naming normal_share."""
    q, v, a, contacts = _double_support_motion(("flat", "flat"))
    with pytest.raises(sg.ParameterError) as err:
        constrained_inverse_dynamics(MODEL, q, v, a, contacts, normal_share=share)
    assert err.value.field == "normal_share"


def test_a_normal_share_must_be_a_split_with_a_flat_foot() -> None:
    """normal_share: shares outside [0, 1], not summing to 1, or on two rolling contacts (whose
    split the moment balance alone fixes) raise ParameterError."""
    model = sg.FullModel(sg.presets.winter_subject())
    q = double_stance_pose(model)
    flat = [FootContact.at(model, q, s, "flat") for s in ("right", "left")]
    rolling = [FootContact.at(model, q, s, "rolling") for s in ("right", "left")]
    zero = np.zeros(13)
    for share, feet in (((0.3, 0.5), flat), ((1.2, -0.2), flat), ((0.5, 0.5), rolling)):
        with pytest.raises(sg.errors.ParameterError, match="normal_share"):
            constrained_inverse_dynamics(model, q, zero, zero, feet, normal_share=share)


@pytest.mark.parametrize("feet", [("right",), ("right", "left")])
def test_torque_maps_are_the_forward_dynamics_affine_in_tau(feet: tuple[str, ...]) -> None:
    q = double_stance_pose(MODEL)
    kinds = ("flat", "rolling")
    contacts = [FootContact.at(MODEL, q, s, kinds[i]) for i, s in enumerate(feet)]  # type: ignore[arg-type]
    rng = np.random.default_rng(7)
    v = consistent_velocity(MODEL, q, contacts, rng.uniform(-0.5, 0.5, 13))
    for stabilisation in ((0.0, 0.0), (10.0, 20.0)):
        maps = constrained_torque_maps(MODEL, q, v, contacts, stabilisation)
        for _ in range(3):
            tau = rng.uniform(-40.0, 40.0, 10)
            ref = constrained_forward_dynamics(MODEL, q, v, tau, contacts, stabilisation)
            np.testing.assert_allclose(maps.acceleration + maps.acceleration_map @ tau, ref.acceleration,
                                       atol=1e-9)
            np.testing.assert_allclose(maps.multipliers + maps.multiplier_map @ tau, ref.multipliers,
                                       atol=1e-8)


def test_admissibility_margin_moves_the_sole_edges_inward() -> None:
    """A flat foot with its centre of pressure 5 mm inside the toe: admissible without a margin,
    not with a 10 mm one (and the rows' labels say so)."""
    q = double_stance_pose(MODEL)
    contact = FootContact.at(MODEL, q, "right", "flat")
    P = MODEL.point_positions(q)
    ankle, heel, toe = (P[MODEL.point_names.index(f"r_{n}")] for n in ("ankle", "heel", "toe"))
    fx, fy = 30.0, 400.0
    x_cop = toe[0] - 0.005
    # (M − depth Fx)/Fy = x_cop − a_x (the flat contact's moment about the ankle).
    lam = np.array([fx, fy, (x_cop - ankle[0]) * fy + (ankle[1] - heel[1]) * fx])
    G0, labels = admissibility(MODEL, q, [contact])
    G1, _ = admissibility(MODEL, q, [contact], cop_margin_m=0.01)
    assert np.all(G0 @ lam <= 1e-9)
    violated = [label for label, g in zip(labels, G1 @ lam, strict=True) if g > 1e-9]
    assert violated == ["right centre of pressure ahead of the toe"]
