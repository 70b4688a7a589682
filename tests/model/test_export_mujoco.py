"""The exported MJCF, loaded by MuJoCo, is the same body as sagittal's machine-derived model.

MuJoCo's qpos/qvel are the exported coordinates q_exp = T q (``exported_jacobian``); its
generalized forces come back by Tᵀ. Mass matrix, bias forces C q̇ + G, passive (damping) forces
−B q̇, inverse dynamics (with friction) and the centre of mass are compared on random states for
the Winter subject and three random bodies, for both models, to 1e-9 relative.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import cache

import numpy as np
import pytest

import sagittal as sg
from sagittal.model.export import (
    exported_coordinates,
    exported_jacobian,
    exported_joint_damping,
    exported_joint_names,
    mjcf_string,
    write_mjcf,
)
from tests.support import oracle_body, random_state

mujoco = pytest.importorskip("mujoco")

RTOL = 1e-9
FLOOR = 1e-12
N_STATES = 1000
BODIES = ("winter", "random0", "random1", "random2")
KINDS = ("reduced", "full")
CASES = [(kind, body) for kind in KINDS for body in BODIES]


def _body(kind: str, name: str) -> sg.BodyParameters:
    return oracle_body(kind, name, seed_offset=200)


@cache
def _case(kind: str, body: str) -> tuple[sg.ReducedModel | sg.FullModel, object, list]:
    """(sagittal model, MuJoCo model, random states) for one case, built once."""
    cls = sg.ReducedModel if kind == "reduced" else sg.FullModel
    model = cls(_body(kind, body))
    mjmodel = mujoco.MjModel.from_xml_string(mjcf_string(model))
    rng = np.random.default_rng(2000 + 10 * KINDS.index(kind) + BODIES.index(body))
    states = [random_state(rng, model.nq) for _ in range(N_STATES)]
    return model, mjmodel, states


def _rel(value: np.ndarray, reference: np.ndarray) -> float:
    return float(np.max(np.abs(value - reference)) / max(np.max(np.abs(reference)), FLOOR))


def _forward(mjmodel, data, qe, ve) -> None:
    data.qpos[:] = qe
    data.qvel[:] = ve
    mujoco.mj_forward(mjmodel, data)


def _mass(model, mjmodel, data, T, q, v, a):
    M = np.zeros((mjmodel.nv, mjmodel.nv))
    mujoco.mj_fullM(mjmodel, data, M)
    return T.T @ M @ T, model.mass_matrix(q)


def _bias(model, mjmodel, data, T, q, v, a):
    return T.T @ data.qfrc_bias, model.bias_forces(q, v)


def _passive(model, mjmodel, data, T, q, v, a):
    return T.T @ data.qfrc_passive, -model.friction(v)


def _inverse(model, mjmodel, data, T, q, v, a):
    # qfrc_inverse = M q̈ + qfrc_bias − qfrc_passive: the forces that give q̈, friction included.
    data.qacc[:] = T @ a
    mujoco.mj_inverse(mjmodel, data)
    return T.T @ data.qfrc_inverse, model.generalized_inverse_dynamics(q, v, a)


def _com(model, mjmodel, data, T, q, v, a):
    mujoco.mj_subtreeVel(mjmodel, data)
    com, vcom = data.subtree_com[0], data.subtree_linvel[0]
    got = np.array([com[0], com[2], vcom[0], vcom[2], com[1], vcom[1]])
    ref = np.concatenate([model.center_of_mass(q), model.center_of_mass_velocity(q, v), [0, 0]])
    return got, ref


QUANTITIES = {"mass_matrix": _mass, "bias": _bias, "passive": _passive, "inverse": _inverse,
              "com": _com}


def _worst(kind: str, body: str, quantity: Callable[..., tuple[np.ndarray, np.ndarray]],
           n: int = N_STATES) -> float:
    model, mjmodel, states = _case(kind, body)
    data = mujoco.MjData(mjmodel)
    T = exported_jacobian(model)
    worst = 0.0
    for q, v, a in states[:n]:
        qe, ve = exported_coordinates(model, q, v)
        _forward(mjmodel, data, qe, ve)
        worst = max(worst, _rel(*quantity(model, mjmodel, data, T, q, v, a)))
    return worst


@pytest.mark.parametrize(("kind", "body"), CASES)
@pytest.mark.parametrize("quantity", list(QUANTITIES))
def test_mujoco_agrees(kind: str, body: str, quantity: str) -> None:
    assert _worst(kind, body, QUANTITIES[quantity]) < RTOL


@pytest.mark.parametrize(("kind", "body"), CASES)
def test_model_contents(kind: str, body: str) -> None:
    model, mjmodel, _ = _case(kind, body)
    assert mjmodel.body_mass.sum() == pytest.approx(model.total_mass_kg, rel=1e-14)
    np.testing.assert_array_equal(mjmodel.dof_damping, exported_joint_damping(model))
    np.testing.assert_array_equal(mjmodel.dof_armature, np.zeros(model.nq))
    np.testing.assert_array_equal(mjmodel.opt.gravity, [0.0, 0.0, -model.gravity_m_s2])
    assert mjmodel.nq == mjmodel.nv == model.nq
    names = [mjmodel.joint(i).name for i in range(mjmodel.njnt)]
    assert tuple(names) == exported_joint_names(model)
    assert list(mjmodel.jnt_qposadr) == list(range(model.nq))
    assert not mjmodel.geom_contype.any() and not mjmodel.geom_conaffinity.any()
    assert not mjmodel.jnt_limited.any()


@pytest.mark.parametrize("kind", KINDS)
def test_a_wrong_mass_is_detected(kind: str) -> None:
    """The comparison can fail: a 1e-6 relative error in the trunk mass breaks M and G."""
    model, _, states = _case(kind, "random0")
    xml = mjcf_string(model)
    mass = re.search(r'<body name="trunk".*?<inertial [^>]*mass="([^"]+)"', xml, re.S)
    assert mass is not None
    xml = xml[: mass.start(1)] + repr(float(mass.group(1)) * (1 + 1e-6)) + xml[mass.end(1):]
    mjmodel = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(mjmodel)
    T = exported_jacobian(model)
    worst_m = worst_b = 0.0
    for q, v, a in states[:50]:
        qe, ve = exported_coordinates(model, q, v)
        _forward(mjmodel, data, qe, ve)
        worst_m = max(worst_m, _rel(*_mass(model, mjmodel, data, T, q, v, a)))
        worst_b = max(worst_b, _rel(*_bias(model, mjmodel, data, T, q, v, a)))
    assert worst_m > 10 * RTOL
    assert worst_b > 10 * RTOL


def test_write_mjcf_is_atomic_and_loads(tmp_path) -> None:
    model, _, _ = _case("reduced", "winter")
    target = tmp_path / "reduced.xml"
    out = write_mjcf(model, target)
    assert out == target
    assert target.read_text() == mjcf_string(model)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["reduced.xml"]
    assert mujoco.MjModel.from_xml_path(str(target)).nq == 5


@pytest.mark.parametrize("soles", [("flat", "flat"), ("rolling", "rolling"), ("flat", "rolling")])
def test_contact_export_has_the_floor_and_the_simulated_soles(soles: tuple[str, str]) -> None:
    """The soles collide with the floor (not with each other) and have the geometry the plant
    uses: a box whose bottom face is the heel–toe segment, or a mesh on the rolling profile."""
    from sagittal.model.export import ExportedContact, rolling_sole_profile
    from sagittal.model.soles import sole_geometry

    model = sg.FullModel(sg.presets.winter_subject())
    assert model.body is not None
    m = mujoco.MjModel.from_xml_string(mjcf_string(model, ExportedContact(soles=soles)))
    d = mujoco.MjData(m)
    d.qpos[1] = 0.8  # hip height: the soles a little into the floor
    mujoco.mj_forward(m, d)
    assert d.ncon > 0
    colliding = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
    assert len(colliding) == 3  # floor + two soles
    for side, sole in zip(("right", "left"), soles, strict=True):
        foot = model.body.leg(side).foot
        geom = next(g for g in colliding if m.body(m.geom_bodyid[g]).name == f"{side[0]}_foot")
        if sole == "flat":
            assert m.geom_type[geom] == mujoco.mjtGeom.mjGEOM_BOX
            centre, half = m.geom_pos[geom], m.geom_size[geom]
            assert centre[0] - half[0] == pytest.approx(-foot.heel_m)
            assert centre[0] + half[0] == pytest.approx(foot.toe_m)
            assert centre[2] - half[2] == pytest.approx(-foot.ankle_height_m)
        else:
            assert m.geom_type[geom] == mujoco.mjtGeom.mjGEOM_MESH
            profile = rolling_sole_profile(foot)
            geometry = sole_geometry(foot)
            # Each profile point is the sole's lowest point at its own foot angle (convexity).
            angles = np.linspace(geometry.edges[0].theta, geometry.edges[1].theta, len(profile))
            for i in range(0, len(profile), 40):
                s, c = np.sin(angles[i]), np.cos(angles[i])
                heights = s * profile[:, 0] + c * profile[:, 1]
                assert heights[i] <= heights.min() + 1e-12
            assert np.all((profile[:, 0] >= -foot.heel_m - 1e-9) & (profile[:, 0] <= foot.toe_m + 1e-9))
            toe, heel = geometry.edges
            np.testing.assert_allclose(profile[0], toe.point, atol=1e-12)
            np.testing.assert_allclose(profile[-1], heel.point, atol=1e-12)
    # Contacts: the floor against the soles only (the feet side by side do not collide).
    for i in range(d.ncon):
        pair = {d.contact[i].geom1, d.contact[i].geom2}
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor") in pair
