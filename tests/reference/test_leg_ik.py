"""Stance-leg IK (eqs. 14–15), nominal torques (16–17) and the upright-trunk hip policy.

Oracles: the reduced model's machine-derived forward kinematics and point Jacobians (virtual
work), its inverse dynamics with a concentrated mass at the hip, and its trunk row of the
equation of motion. Run with ``-s`` to see the measured residuals.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import sagittal as sg
from sagittal.conventions import ReducedCoordinate, ReducedJoint
from sagittal.reference import leg_ik as L

ADULT = sg.ReducedModel(sg.presets.adult(70.0, 1.75)).paper_parameters()
HIP = sg.ReducedModel(sg.presets.adult(70.0, 1.75)).point_names.index("hip")


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def _model(l_shank: float, l_thigh: float, **changes: float) -> sg.ReducedModel:
    values = dict(ADULT, l1=l_shank, l2=l_thigh)
    values.update(changes)
    return sg.ReducedModel.from_paper_parameters(values)


def _random_reachable(rng: np.random.Generator, a: float, b: float, n: int, l_P: np.ndarray):
    """(r, θ) about P of hips spread over the whole reachable annulus around the ankle."""
    lo, hi = abs(a - b), a + b
    rho = rng.uniform(lo, hi, n)
    rho[:4] = [hi, hi * (1 - 1e-15), max(lo, 1e-3), 0.5 * (lo + hi)]  # boundaries included
    psi = rng.uniform(-np.pi, np.pi, n)
    dx, dy = -rho * np.sin(psi), rho * np.cos(psi)  # hip from the ankle, CCW angle psi
    return L.polar_from_cartesian(dx - l_P, dy)


def _printed_15(r, theta, l2, l3, root_sign=1.0):
    """cos φ1, cos φ2 of eq. (15) as printed (l_P = 0; §2.2.2 notation l2 shank, l3 thigh)."""
    disc = -l2**4 + 2 * l2**2 * l3**2 - l3**4 + 2 * (l2**2 + l3**2) * r**2 - r**4
    inner = root_sign * np.sin(theta) * np.sqrt(np.maximum(disc, 0)) + (l2**2 - l3**2) * np.cos(theta)
    return (r * np.cos(theta) + inner / r) / (2 * l2), (r * np.cos(theta) - inner / r) / (2 * l3)


# --------------------------------------------------------------------------------------------
# kinematics
# --------------------------------------------------------------------------------------------
def test_fk_of_ik_reproduces_r_theta_over_the_reachable_set() -> None:
    rng = np.random.default_rng(3)
    worst_r = worst_th = worst_14 = 0.0
    n_total = 0
    for _ in range(40):
        a, b = rng.uniform(0.2, 0.6, 2)
        if _ == 0:
            a = b = 0.43  # equal lengths: the annulus reaches down to the ankle
        l_P = rng.uniform(-0.1, 0.2, 500)
        l_P[:50] = 0.0
        r, theta = _random_reachable(rng, a, b, 500, l_P)
        keep = r > 1e-3  # θ is ill-conditioned only at P itself
        angles = L.stance_leg_ik(r, theta, a, b, l_P)
        back = L.stance_leg_fk(angles.phi1, angles.phi2, a, b, l_P)
        worst_r = max(worst_r, float(np.max(np.abs(back.r - r))))
        worst_th = max(worst_th, float(np.max(np.abs(_wrap(back.theta - theta))[keep])))
        # eq. (14) itself, in the paper's symbols (l2 shank, l3 thigh)
        p1, p2 = angles
        res = np.hypot(r * np.cos(theta) - (a * np.cos(p1) + b * np.cos(p2)),
                       r * np.sin(theta) - (-l_P - a * np.sin(p1) - b * np.sin(p2)))
        worst_14 = max(worst_14, float(np.max(res)))
        n_total += int(np.sum(keep))
    print(f"\nFK(IK(r, θ)) over {n_total} samples: max |Δr| = {worst_r:.2e} m, "
          f"max |Δθ| = {worst_th:.2e} rad, max residual of (14) = {worst_14:.2e} m")
    assert worst_r < 1e-12 and worst_th < 1e-12 and worst_14 < 1e-12


def test_ik_of_fk_returns_anatomical_angles() -> None:
    rng = np.random.default_rng(4)
    a, b = ADULT["l1"], ADULT["l2"]
    phi1 = rng.uniform(-1.5, 1.5, 5000)
    flexion = rng.uniform(1e-3, np.pi - 1e-3, 5000)  # knee flexion = phi2 - phi1 > 0
    phi2 = phi1 + flexion
    l_P = rng.uniform(-0.1, 0.2, 5000)
    x, y = L.stance_leg_fk_xy(phi1, phi2, a, b, l_P)
    angles = L.stance_leg_ik_xy(x, y, a, b, l_P)
    err = max(float(np.max(np.abs(_wrap(angles.phi1 - phi1)))),
              float(np.max(np.abs(_wrap(angles.phi2 - phi2)))))
    print(f"\nIK(FK(φ)) on the anatomical branch: max |Δφ| = {err:.2e} rad")
    assert err < 1e-9  # the inverse is ill-conditioned near the straight and folded knee
    # a straight leg (on the boundary r_ankle = l_shank + l_thigh up to rounding) is reachable
    straight = L.stance_leg_ik_xy(*L.stance_leg_fk_xy(-0.2, -0.2, a, b), a, b)
    assert abs(straight.phi1 + 0.2) < 1e-6 and abs(straight.phi2 + 0.2) < 1e-6


def test_fk_agrees_with_reduced_model_point_positions() -> None:
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(20):
        a, b = rng.uniform(0.2, 0.6, 2)
        model = _model(a, b)
        for q in rng.uniform(-np.pi, np.pi, (50, 5)):
            pts = dict(zip(model.point_names, model.point_positions(q), strict=True))
            hip = pts["hip"] - pts["stance_ankle"]
            l_P = rng.uniform(-0.1, 0.2)
            x, y = L.stance_leg_fk_xy(q[0], q[1], a, b, l_P)  # P→hip
            worst = max(worst, float(np.max(np.abs([x + l_P - hip[0], y - hip[1]]))))
            x0, y0 = L.stance_leg_fk_xy(q[0], q[1], a, b)  # l_P = 0: ankle→hip
            worst = max(worst, float(np.max(np.abs([x0 - hip[0], y0 - hip[1]]))))
    print(f"\nFK vs ReducedModel.point_positions (hip − stance ankle): max error {worst:.2e} m")
    assert worst < 1e-12


def test_knee_is_on_the_anatomical_branch() -> None:
    """The knee lies ahead (+x) of the ankle–hip line, and φ1 − φ2 < 0 is flexion."""
    rng = np.random.default_rng(6)
    a, b = ADULT["l1"], ADULT["l2"]
    model = _model(a, b)
    _lo, hi = L.reachable_interval(a, b)
    l_P = rng.uniform(-0.05, 0.15, 300)
    rho, psi = rng.uniform(0.3, 0.99 * hi, 300), rng.uniform(-0.7, 0.7, 300)  # hip from the ankle
    r, theta = L.polar_from_cartesian(-rho * np.sin(psi) - l_P, rho * np.cos(psi))
    angles = L.stance_leg_ik(r, theta, a, b, l_P)
    for p1, p2 in zip(*angles, strict=True):
        pts = dict(zip(model.point_names, model.point_positions(np.array([p1, p2, 0, 0, 0])),
                       strict=True))
        line, knee = pts["hip"] - pts["stance_ankle"], pts["stance_knee"] - pts["stance_ankle"]
        cross = line[0] * knee[1] - line[1] * knee[0]
        assert cross < 0  # knee clockwise of ankle→hip, i.e. on its forward (+x) side
    assert np.all(angles.phi1 - angles.phi2 < 0)  # project convention: − = knee flexion
    # standing upright (hip above the ankle): shank tilts forward, thigh back, knee ahead
    up = L.stance_leg_ik_xy(0.0, 0.8, a, b)
    q = np.array([up.phi1, up.phi2, 0.0, 0.0, 0.0])
    knee_x = model.point_positions(q)[model.point_names.index("stance_knee"), 0]
    assert up.phi1 < 0 < up.phi2 and knee_x > 0
    # The same leg in the full model (same body, so the same lengths): its thigh and shank angles
    # from the downward vertical equal φ2 and φ1 (the segments' directions are reversed), so
    # q_hip = φ2 (trunk upright) and q_knee = φ1 − φ2 < 0, which the project calls knee flexion.
    full = sg.FullModel(sg.presets.adult(70.0, 1.75))
    FC = sg.conventions.FullCoordinate
    for p1, p2 in zip(*angles, strict=True):
        qf = np.zeros(13)
        qf[FC.RIGHT_HIP], qf[FC.RIGHT_KNEE] = p2, p1 - p2
        pf = dict(zip(full.point_names, full.point_positions(qf), strict=True))
        pr = dict(zip(model.point_names, model.point_positions(np.array([p1, p2, 0, 0, 0])),
                      strict=True))
        np.testing.assert_allclose(pf["r_knee"] - pf["hip"], pr["stance_knee"] - pr["hip"],
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(pf["r_ankle"] - pf["hip"], pr["stance_ankle"] - pr["hip"],
                                   rtol=0, atol=1e-12)


def test_printed_15_is_the_mirrored_knee() -> None:
    """For l_P = 0, the cosines of (15) as printed are those of the mirrored (backward) knee."""
    rng = np.random.default_rng(7)
    a, b = ADULT["l1"], ADULT["l2"]
    r = rng.uniform(0.05, 0.85, 2000)
    theta = rng.uniform(-0.7, 0.7, 2000)
    ana = L.stance_leg_ik(r, theta, a, b)
    psi = -theta  # CCW angle of ankle→hip (l_P = 0)
    mirrored = (2 * psi - ana.phi1, 2 * psi - ana.phi2)  # reflect the knee across ankle–hip
    c1, c2 = _printed_15(r, theta, a, b)
    assert np.max(np.abs(np.cos(mirrored[0]) - c1)) < 1e-12
    assert np.max(np.abs(np.cos(mirrored[1]) - c2)) < 1e-12
    c1a, c2a = _printed_15(r, theta, a, b, root_sign=-1.0)
    assert np.max(np.abs(np.cos(ana.phi1) - c1a)) < 1e-12
    assert np.max(np.abs(np.cos(ana.phi2) - c2a)) < 1e-12
    # with l_P ≠ 0 the printed (15) no longer solves (14) (ERRATA §5.3)
    near = r < 0.75
    ana_p = L.stance_leg_ik(r[near], theta[near], a, b, 0.05)
    c1p = _printed_15(r[near], theta[near], a, b, -1.0)[0]
    assert np.max(np.abs(np.cos(ana_p.phi1) - c1p)) > 1e-2


def test_vectorised_shapes() -> None:
    a, b = ADULT["l1"], ADULT["l2"]
    r = np.full((3, 4), 0.8)
    theta = np.linspace(-0.3, 0.3, 4)
    angles = L.stance_leg_ik(r, theta, a, b, l_P=np.array([[0.0], [0.05], [0.1]]))
    assert angles.phi1.shape == angles.phi2.shape == (3, 4)
    scalar = L.stance_leg_ik(0.8, 0.1, a, b)
    assert np.ndim(scalar.phi1) == 0
    tq = L.nominal_stance_torques(np.full(4, 1200.0), 0.8, theta, a, b, 0.05)
    assert tq.ankle.shape == tq.knee.shape == (4,)


def test_unreachable_point_names_the_interval() -> None:
    a, b = ADULT["l1"], ADULT["l2"]
    lo, hi = L.reachable_interval(a, b)
    interval = f"[{lo:.6g}, {hi:.6g}] m"
    with pytest.raises(sg.ParameterError) as err:
        L.stance_leg_ik([0.5, 0.9], 0.1, a, b, 0.05)
    assert err.value.field == "r" and err.value.value == 0.9
    assert interval in str(err.value) and "|l_shank - l_thigh| <= r_ankle <= l_shank + l_thigh" \
        in str(err.value)
    # reachable from P but not from the ankle: the l_P correction decides
    r_ok_from_p = hi - 0.01
    with pytest.raises(sg.ParameterError, match=r"r_ankle = "):
        L.stance_leg_ik(r_ok_from_p, math.pi / 2, a, b, l_P=0.05)
    L.stance_leg_ik(r_ok_from_p, math.pi / 2, a, b, l_P=-0.005)  # ankle closer: fine
    with pytest.raises(sg.ParameterError) as err:
        L.stance_leg_ik_xy(0.0, 0.5 * lo, a, b)  # inside the inner circle
    assert err.value.field == "(x, y)" and interval in str(err.value)
    with pytest.raises(sg.ParameterError, match="r_ankle > 0"):
        L.stance_leg_ik_xy(-0.1, 0.0, 0.4, 0.4, l_P=0.1)  # equal lengths, hip at the ankle
    with pytest.raises(sg.ParameterError, match="l_thigh"):
        L.stance_leg_ik(0.8, 0.0, a, -b)
    with pytest.raises(sg.ParameterError, match="theta"):
        L.stance_leg_ik(0.8, np.nan, a, b)


# --------------------------------------------------------------------------------------------
# radial force and nominal torques
# --------------------------------------------------------------------------------------------
def test_radial_force_eq16() -> None:
    f = L.radial_force([0.9, 1.0, 1.1], [0.0, -0.5, 0.5], k=20000.0, l0=1.0, b=100.0)
    np.testing.assert_allclose(f, [2000.0, 50.0, -2050.0], rtol=0, atol=1e-9)
    with pytest.raises(sg.ParameterError, match="k"):
        L.radial_force(1.0, 0.0, k=-1.0, l0=1.0, b=0.0)


def test_nominal_torques_by_virtual_work() -> None:
    """J_hipᵀ F = D τ with F = F_r û along P→hip and τ = [τ1, τ2, 0, 0, 0] (massless leg)."""
    rng = np.random.default_rng(8)
    worst = worst_tau = worst_alt = 0.0
    for _ in range(20):
        a, b = rng.uniform(0.3, 0.5, 2)
        model = _model(a, b)
        D = model.torque_distribution()
        _lo, hi = L.reachable_interval(a, b)
        for _ in range(50):
            l_P = rng.uniform(-0.1, 0.2)
            theta = rng.uniform(-0.8, 0.8)
            r = rng.uniform(0.3, 0.98 * hi)
            try:
                angles = L.stance_leg_ik(r, theta, a, b, l_P)
            except sg.ParameterError:
                continue
            F_r = rng.uniform(-1500.0, 1500.0)
            tq = L.nominal_stance_torques(F_r, r, theta, a, b, l_P)
            q = np.concatenate([[angles.phi1, angles.phi2], rng.uniform(-1, 1, 3)])
            J = model.point_jacobians(q)[HIP]  # (2, 5)
            force = F_r * np.array([math.sin(theta), math.cos(theta)])  # leg on body, along P→hip
            tau = np.array([tq.ankle, tq.knee, 0.0, 0.0, 0.0])
            worst = max(worst, float(np.max(np.abs(J.T @ force - D @ tau))))
            # the same, solved for τ: the stance hip (and swing) torques vanish
            tau_vw = np.linalg.solve(D, J.T @ force)
            worst_tau = max(worst_tau, float(np.max(np.abs(tau_vw - tau))))
            # the shank form of the knee torque (ERRATA 20) is the same number
            alt = -F_r * (l_P * math.cos(theta) + a * math.sin(theta + angles.phi1))
            worst_alt = max(worst_alt, abs(alt - float(tq.knee)))
    print(f"\nvirtual work: max |J_hipᵀF − Dτ| = {worst:.2e} N·m, max |D⁻¹J_hipᵀF − τ| = "
          f"{worst_tau:.2e} N·m, knee thigh vs shank form {worst_alt:.2e} N·m")
    assert worst < 1e-10 and worst_tau < 1e-10 and worst_alt < 1e-10


def test_nominal_torques_hold_a_mass_at_the_hip() -> None:
    """Static gravity: a point mass m at the hip above P, legs (almost) massless: τ = D⁻¹ G."""
    rng = np.random.default_rng(9)
    tiny = 1e-9
    mass = 70.0
    model = sg.ReducedModel.from_paper_parameters(dict(
        ADULT, m2=tiny, m2p=tiny, m3=tiny, m4=mass, l3d=tiny, I2=tiny, I2p=tiny, I3=tiny, I4=tiny,
        b1=0.0, b2=0.0, b3=0.0))
    a, b = ADULT["l1"], ADULT["l2"]
    worst = 0.0
    for _ in range(50):
        l_P, r = rng.uniform(-0.05, 0.15), rng.uniform(0.5, 0.85)
        angles = L.stance_leg_ik(r, 0.0, a, b, l_P)  # the weight is along P→hip only at θ = 0
        q = np.concatenate([[angles.phi1, angles.phi2], rng.uniform(-1, 1, 3)])
        tau = model.inverse_dynamics(q, np.zeros(5), np.zeros(5))
        tq = L.nominal_stance_torques(mass * ADULT["g"], r, 0.0, a, b, l_P)
        expected = np.array([tq.ankle, tq.knee, 0.0, 0.0, 0.0])
        worst = max(worst, float(np.max(np.abs(tau - expected))))
    print(f"\nmass at the hip, inverse dynamics vs nominal torques: max error {worst:.2e} N·m")
    assert worst < 1e-6  # the legs' 1e-9 kg


def test_printed_17_knee_with_absolute_angles_is_wrong() -> None:
    """ERRATA 20: F_r l3 sin(θ + φ1 + φ2) is right only with φ2 relative (= φ2_abs − φ1)."""
    a, b = ADULT["l1"], ADULT["l2"]
    F_r = 1200.0
    r, theta = np.meshgrid(np.linspace(0.6, 0.85, 26), np.linspace(-0.7, 0.7, 29))
    angles = L.stance_leg_ik(r, theta, a, b)
    tq = L.nominal_stance_torques(F_r, r, theta, a, b)
    printed_abs = F_r * b * np.sin(theta + angles.phi1 + angles.phi2)
    printed_rel = F_r * b * np.sin(theta + angles.phi1 + (angles.phi2 - angles.phi1))
    err = float(np.max(np.abs(printed_abs - tq.knee)))
    print(f"\nprinted (17) knee with absolute angles: max error {err:.0f} N·m at {F_r:.0f} N")
    assert err > 100.0
    assert np.max(np.abs(printed_rel - tq.knee)) < 1e-9
    np.testing.assert_allclose(tq.ankle, 0.0)  # l_P = 0: no ankle torque


# --------------------------------------------------------------------------------------------
# hip policy
# --------------------------------------------------------------------------------------------
def _trunk_locked(model: sg.ReducedModel, q_locked: np.ndarray, gains: tuple[float, float],
                  phi0: float, ref: float, g_comp: float, t_end: float):
    """The reduced model's trunk row with every other coordinate locked (exact for locked joints:
    the constraint forces act only on the locked rows)."""
    p = model.paper_parameters()
    i6, i4 = ReducedCoordinate.PHI6, ReducedJoint.STANCE_HIP
    D = model.torque_distribution()

    def rhs(t: float, s: np.ndarray) -> list[float]:
        q = q_locked.copy()
        q[i6] = s[0]
        v = np.zeros(5)
        v[i6] = s[1]
        tau = np.zeros(5)
        tau[i4] = L.upright_trunk_hip_torque(s[0], s[1], p["m4"], p["l3d"], g_comp, *gains,
                                             phi6_ref=ref)
        Q = D @ tau - model.bias_forces(q, v) - model.friction(v)
        return [s[1], Q[i6] / model.mass_matrix(q)[i6, i6]]

    return solve_ivp(rhs, (0.0, t_end), [phi0, 0.0], method="DOP853", rtol=1e-10, atol=1e-12,
                     dense_output=True)


def test_hip_policy_brings_a_tilted_trunk_upright() -> None:
    model = _model(ADULT["l1"], ADULT["l2"], b1=0.0, b2=0.0, b3=0.0)
    p = model.paper_parameters()
    omega = 5.0
    gains = L.upright_trunk_gains(p["m4"], p["l3d"], p["I4"], omega)
    q_locked = np.array([-0.15, 0.2, 0.1, 0.25, 0.0])  # bent stance knee, swing leg forward
    phi0 = 0.4
    sol = _trunk_locked(model, q_locked, gains, phi0, 0.0, p["g"], 3.0)
    assert sol.success
    t = np.linspace(0.0, 3.0, 61)
    analytic = phi0 * (1 + omega * t) * np.exp(-omega * t)  # J ë + k_d ė + k_p e = 0, ζ = 1
    dev = float(np.max(np.abs(sol.sol(t)[0] - analytic)))
    print(f"\ntrunk with the hip policy: φ6(3 s) = {sol.y[0, -1]:.1e} rad, "
          f"max deviation from the critically damped response {dev:.1e} rad")
    assert dev < 1e-7 and abs(sol.y[0, -1]) < 1e-4 and abs(sol.y[1, -1]) < 1e-3


def test_hip_policy_gravity_compensation_removes_the_offset() -> None:
    model = _model(ADULT["l1"], ADULT["l2"])  # with the adult's joint friction
    p = model.paper_parameters()
    gains = L.upright_trunk_gains(p["m4"], p["l3d"], p["I4"], 5.0)
    q_locked = np.array([-0.1, 0.1, 0.0, 0.0, 0.0])
    ref = -0.1  # lean forward
    with_comp = _trunk_locked(model, q_locked, gains, 0.3, ref, p["g"], 4.0).y[0, -1]
    pd_only = _trunk_locked(model, q_locked, gains, 0.3, ref, 0.0, 4.0).y[0, -1]
    print(f"\nφ6 → {with_comp:.5f} rad with compensation, {pd_only:.3f} rad PD only (ref {ref})")
    assert abs(with_comp - ref) < 1e-4
    assert abs(pd_only - ref) > 0.05


def test_hip_policy_sign_and_swing_hip() -> None:
    p = ADULT
    # leaning back (φ6 > 0): gravity pulls further back, the hip must push the trunk CW (τ4 < 0)
    assert L.upright_trunk_hip_torque(0.2, 0.0, p["m4"], p["l3d"], p["g"], 0.0, 0.0) < 0
    t4 = L.upright_trunk_hip_torque(0.2, 0.1, p["m4"], p["l3d"], p["g"], 100.0, 10.0,
                                    tau_swing_hip=5.0)
    expected = -p["m4"] * p["g"] * p["l3d"] * math.sin(0.2) - 100.0 * 0.2 - 10.0 * 0.1 - 5.0
    assert abs(t4 - expected) < 1e-12
    with pytest.raises(sg.ParameterError, match="k_p"):
        L.upright_trunk_hip_torque(0.0, 0.0, 1.0, 1.0, 9.81, -1.0, 0.0)
