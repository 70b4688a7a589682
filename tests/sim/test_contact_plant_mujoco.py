"""The honest contact plant against MuJoCo, on scenarios no welded foot survives.

Both simulators run the exported body (Winter's subject) with the same sole geometry
(``ExportedContact``: a box under the flat heel–toe segment, or the convex mesh of the two-arc
rolling profile) and the same joint torques, a stiff PD that holds the standing posture,
evaluated on each simulator's own state. MuJoCo's contact is soft, so it is made stiff (a
``solref`` time constant of 0.5 ms, 0.05 ms steps, elliptic cone, no-slip iterations); the plant
runs at 0.2 ms. Measured agreement (``pytest -s`` prints it), and the tolerances held:

* a push tips the body over its toes. Flat feet: the heel is 1 cm up at 0.1774 s in both, the
  foot angle at 0.6 s and 1 s agrees to 7e-4; rolling feet roll to the toe edge and over it, heel
  up at 0.4636 / 0.4637 s, foot angle to 7e-4. Held to 0.5 %.
* a slide on μ = 0.1 from 1 m/s: the feet slide 0.50451 m (MuJoCo 0.50452 m; a rigid body
  v²/(2 μ g) = 0.5097 m). Held to 0.1 % (and 3 % of the rigid body).
* an upward pull of 1.6 body weights at the hip: both feet leave the floor; the rise in 0.5 s
  agrees to 3e-4. Held to 0.2 % (and 1 % of the rigid body).
* an upward pull on one ankle of a compliant leg: that foot lifts and the other stays; the
  lifted ankle's rise agrees to 1.1 %. Held to 3 %.

With MuJoCo's default-like softer contact (2 ms) the last one differs by 15 %: the difference is
MuJoCo's soft unloading transient, which shrinks as its contact is made stiffer.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
import pytest

import sagittal as sg
from sagittal.inverse.gait_initiation import standing_pose
from sagittal.model.export import ExportedContact, mjcf_string
from sagittal.model.kernels import full as kernels
from sagittal.sim.contact_plant import ContactPlant, ContactTrajectory, FloorContact, simulate_contact

mujoco = pytest.importorskip("mujoco")

PLANT_DT = 2e-4
MUJOCO_DT = 5e-5
STIFF = (5e-4, 1.0)
KNEE_BEND_RAD = 0.1
_D = np.asarray(kernels.TORQUE_DISTRIBUTION)
_POINT = {name: i for i, name in enumerate(kernels.POINT_NAMES)}

Torques = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


@cache
def _model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


def _standing() -> np.ndarray:
    model = _model()
    assert model.body is not None
    return standing_pose(model.body, 0.0, KNEE_BEND_RAD)


def _posture_pd(kp: np.ndarray | float = 3000.0, kd: np.ndarray | float = 10.0) -> Torques:
    """τ = −Kp (q − q_standing) − Kd q̇ on the ten joints [N·m]."""
    ref = _standing()[3:]
    return lambda t, q, v: -kp * (q[3:] - ref) - kd * v[3:]


def _point_force(point: str, force: tuple[float, float], until: float = np.inf) -> Torques:
    """Generalized force Jᵀ F of a force (Fx, Fy) [N] on a named point, applied until ``until``."""
    model = _model()
    i = _POINT[point]
    f = np.asarray(force, dtype=float)
    return lambda t, q, v: (f @ model.point_jacobians(q)[i] if t < until else np.zeros(13))


def _mujoco(soles: str, q0: np.ndarray, v0: np.ndarray, duration: float, torques: Torques,
            push: Torques | None, friction: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    """(t, q) of MuJoCo on the exported body with the given soles (T = identity for the full
    model: MuJoCo's qpos is q)."""
    contact = ExportedContact(soles=(soles, soles), friction_coefficient=friction, solref=STIFF)
    m = mujoco.MjModel.from_xml_string(mjcf_string(_model(), contact))
    m.opt.timestep = MUJOCO_DT
    m.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    m.opt.noslip_iterations = 30
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = q0, v0
    n = round(duration / MUJOCO_DT)
    qs = np.empty((n + 1, 13))
    qs[0] = q0
    for i in range(n):
        t = i * MUJOCO_DT
        q, v = d.qpos.copy(), d.qvel.copy()
        d.qfrc_applied[:] = _D @ torques(t, q, v) + (push(t, q, v) if push else 0.0)
        mujoco.mj_step(m, d)
        qs[i + 1] = d.qpos
    return np.arange(n + 1) * MUJOCO_DT, qs


def _run(soles: str, q0: np.ndarray, v0: np.ndarray, duration: float, torques: Torques,
         push: Torques | None, friction: float = 0.8) -> ContactTrajectory:
    plant = ContactPlant(_model(), FloorContact(sole=soles, friction_coefficient=friction), dt=PLANT_DT)  # type: ignore[arg-type]
    run = simulate_contact(plant, q0, v0, duration, torques, push)
    assert run.solved
    return run


def _plant(soles: str, q0: np.ndarray, v0: np.ndarray, duration: float, torques: Torques,
           push: Torques | None, friction: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    run = _run(soles, q0, v0, duration, torques, push, friction)
    return run.t, run.q


def _at(t: np.ndarray, values: np.ndarray, when: float) -> np.ndarray:
    return values[int(np.argmin(np.abs(t - when)))]


def _right_foot_angle(q: np.ndarray) -> np.ndarray:
    return q[..., 2] + q[..., 3] + q[..., 4] + q[..., 5]


def _height(q: np.ndarray, point: str) -> np.ndarray:
    model = _model()
    return np.array([model.point_positions(x)[_POINT[point], 1] for x in np.atleast_2d(q)])


@pytest.mark.parametrize("soles, push_n", [("flat", 300.0), ("rolling", 100.0)])
def test_a_push_tips_the_body_over_its_toes(soles: str, push_n: float) -> None:
    q0, v0 = _standing(), np.zeros(13)
    push = _point_force("hip", (push_n, 0.0), until=0.2)
    runs = [f(soles, q0, v0, 1.0, _posture_pd(), push) for f in (_plant, _mujoco)]
    (t, q), (tm, qm) = runs
    for when in (0.6, 1.0):
        ours, theirs = _right_foot_angle(_at(t, q, when)), _right_foot_angle(_at(tm, qm, when))
        print(f"{soles} foot angle at {when} s: plant {ours:.5f}, MuJoCo {theirs:.5f} rad")
        assert ours < -0.15, "the body tips forward over the toes"
        assert ours == pytest.approx(theirs, rel=5e-3)
    lift = [tt[np.argmax(_height(qq, "r_heel") > 0.01)] for tt, qq in runs]
    print(f"{soles} heel 1 cm up at: plant {lift[0]:.4f} s, MuJoCo {lift[1]:.4f} s")
    assert lift[0] == pytest.approx(lift[1], rel=5e-3)
    # The toe it tips over stays where it was (the plant's stick is exact).
    toes = [_model().point_positions(x[-1])[_POINT["r_toe"], 0] for x in (q, qm)]
    assert toes[0] == pytest.approx(toes[1], abs=1e-3)


def test_a_slide_on_low_friction_stops_where_mujoco_does() -> None:
    mu = 0.1
    q0, v0 = _standing(), np.zeros(13)
    v0[0] = 1.0
    # It stops after v / (μ g) = 1.02 s.
    (_t, q), (_tm, qm) = (f("flat", q0, v0, 1.3, _posture_pd(), None, friction=mu)
                        for f in (_plant, _mujoco))
    model = _model()
    heel = [np.array([model.point_positions(x)[_POINT["r_heel"], 0] for x in (qq[0], qq[-1])])
            for qq in (q, qm)]
    slide, theirs = (float(np.diff(h)[0]) for h in heel)
    print(f"slide: plant {slide:.5f} m, MuJoCo {theirs:.5f} m")
    assert slide == pytest.approx(theirs, rel=1e-3)
    # The rigid body's v² / (2 μ g), to the few per cent the posture's give allows.
    assert slide == pytest.approx(1.0 / (2.0 * mu * model.gravity_m_s2), rel=0.03)
    last = np.array([model.point_positions(x)[_POINT["r_heel"], 0] for x in q[-500:]])
    assert np.ptp(last) < 1e-7, "the feet have stopped"
    # The plant's slip read-out: the distance it integrates is the heel's.
    run = _run("flat", q0, v0, 1.3, _posture_pd(), None, friction=mu)
    assert np.sum(run.slip[1:, 0]) * PLANT_DT == pytest.approx(slide, rel=1e-3)


def test_an_upward_pull_lifts_both_feet() -> None:
    model = _model()
    pull = _point_force("hip", (0.0, 1.6 * model.total_mass_kg * model.gravity_m_s2))
    q0, v0 = _standing(), np.zeros(13)
    (_t, q), (_tm, qm) = (f("rolling", q0, v0, 0.5, _posture_pd(), pull) for f in (_plant, _mujoco))
    rise = q[-1, 1] - q0[1]
    print(f"rise in 0.5 s: plant {rise:.5f} m, MuJoCo {qm[-1, 1] - q0[1]:.5f} m")
    assert rise == pytest.approx(qm[-1, 1] - q0[1], rel=2e-3)
    assert rise == pytest.approx(0.5 * 0.6 * model.gravity_m_s2 * 0.5**2, rel=0.01)
    assert _height(q[-1], "r_ankle")[0] > 0.5


def test_a_pull_on_one_ankle_lifts_that_foot_only() -> None:
    kp, kd = np.full(10, 3000.0), np.full(10, 10.0)
    kp[3:6], kd[3:6] = 60.0, 1.0  # the left leg compliant
    q0, v0 = _standing(), np.zeros(13)
    pull = _point_force("l_ankle", (0.0, 100.0))
    (_t, q), (_tm, qm) = (f("rolling", q0, v0, 0.5, _posture_pd(kp, kd), pull)
                        for f in (_plant, _mujoco))
    start = _height(q0, "l_ankle")[0]
    ours, theirs = _height(q[-1], "l_ankle")[0] - start, _height(qm[-1], "l_ankle")[0] - start
    print(f"left ankle rise in 0.5 s: plant {ours:.5f} m, MuJoCo {theirs:.5f} m")
    assert ours > 0.01
    assert ours == pytest.approx(theirs, rel=0.03)
    assert abs(_height(q[-1], "r_ankle")[0] - _height(q0, "r_ankle")[0]) < 1e-4
