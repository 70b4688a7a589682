"""The exported URDF, loaded by Pinocchio, is the same body as sagittal's machine-derived model.

Pinocchio works in the exported coordinates q_exp = T q (``exported_jacobian``); generalized
forces come back by Tᵀ. Every quantity is compared on 1000 random states for the Winter subject
and three random bodies, for both models, to 1e-9 relative to the reference's largest entry.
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
    urdf_string,
    write_urdf,
)
from tests.support import oracle_body, random_state

pin = pytest.importorskip("pinocchio")

RTOL = 1e-9
FLOOR = 1e-12  # absolute floor of the relative-error denominator
N_STATES = 1000
BODIES = ("winter", "random0", "random1", "random2")
KINDS = ("reduced", "full")
CASES = [(kind, body) for kind in KINDS for body in BODIES]


def _body(kind: str, name: str) -> sg.BodyParameters:
    return oracle_body(kind, name, seed_offset=100)


@cache
def _case(kind: str, body: str) -> tuple[sg.ReducedModel | sg.FullModel, object, list]:
    """(sagittal model, Pinocchio model, random states) for one case, built once."""
    cls = sg.ReducedModel if kind == "reduced" else sg.FullModel
    model = cls(_body(kind, body))
    pmodel = pin.buildModelFromXML(urdf_string(model))
    pmodel.gravity.linear = np.array([0.0, 0.0, -model.gravity_m_s2])
    rng = np.random.default_rng(1000 + 10 * KINDS.index(kind) + BODIES.index(body))
    states = [random_state(rng, model.nq) for _ in range(N_STATES)]
    return model, pmodel, states


def _rel(value: np.ndarray, reference: np.ndarray) -> float:
    return float(np.max(np.abs(value - reference)) / max(np.max(np.abs(reference)), FLOOR))


def _worst(kind: str, body: str, quantity: Callable[..., tuple[np.ndarray, np.ndarray]]) -> float:
    model, pmodel, states = _case(kind, body)
    data = pmodel.createData()
    T = exported_jacobian(model)
    worst = 0.0
    for q, v, a in states:
        qe, ve = exported_coordinates(model, q, v)
        got, ref = quantity(model, pmodel, data, T, q, v, a, qe, ve, T @ a)
        worst = max(worst, _rel(got, ref))
    return worst


def _mass(model, pmodel, data, T, q, v, a, qe, ve, ae):
    M = pin.crba(pmodel, data, qe)
    M = np.triu(M) + np.triu(M, 1).T
    return T.T @ M @ T, model.mass_matrix(q)


def _bias(model, pmodel, data, T, q, v, a, qe, ve, ae):
    return T.T @ pin.nonLinearEffects(pmodel, data, qe, ve), model.bias_forces(q, v)


def _gravity(model, pmodel, data, T, q, v, a, qe, ve, ae):
    return T.T @ pin.computeGeneralizedGravity(pmodel, data, qe), model.gravity(q)


def _rnea(model, pmodel, data, T, q, v, a, qe, ve, ae):
    # Pinocchio's rnea does not apply model.damping: compare without sagittal's friction.
    ref = model.generalized_inverse_dynamics(q, v, a) - model.friction(v)
    return T.T @ pin.rnea(pmodel, data, qe, ve, ae), ref


def _com(model, pmodel, data, T, q, v, a, qe, ve, ae):
    com = pin.centerOfMass(pmodel, data, qe, ve)
    got = np.concatenate([com[[0, 2]], data.vcom[0][[0, 2]], [com[1], data.vcom[0][1]]])
    ref = np.concatenate([model.center_of_mass(q), model.center_of_mass_velocity(q, v), [0, 0]])
    return got, ref


QUANTITIES = {"mass_matrix": _mass, "bias": _bias, "gravity": _gravity, "rnea": _rnea,
              "com": _com}


@pytest.mark.parametrize(("kind", "body"), CASES)
@pytest.mark.parametrize("quantity", list(QUANTITIES))
def test_pinocchio_agrees(kind: str, body: str, quantity: str) -> None:
    assert _worst(kind, body, QUANTITIES[quantity]) < RTOL


@pytest.mark.parametrize(("kind", "body"), CASES)
def test_total_mass_and_damping(kind: str, body: str) -> None:
    model, pmodel, _ = _case(kind, body)
    assert pin.computeTotalMass(pmodel) == pytest.approx(model.total_mass_kg, rel=1e-14)
    T = exported_jacobian(model)
    np.testing.assert_allclose(np.asarray(pmodel.damping), exported_joint_damping(model),
                               rtol=0, atol=0)
    np.testing.assert_allclose(T.T @ np.diag(pmodel.damping) @ T, model.friction_matrix(),
                               rtol=0, atol=1e-15)


@pytest.mark.parametrize("kind", KINDS)
def test_joint_order_and_coordinate_map(kind: str) -> None:
    model, pmodel, states = _case(kind, "winter")
    names = exported_joint_names(model)
    assert tuple(pmodel.names)[1:] == names
    assert pmodel.nq == pmodel.nv == model.nq
    assert [pmodel.idx_qs[pmodel.getJointId(n)] for n in names] == list(range(model.nq))
    q, v, _ = states[0]
    qe, ve = exported_coordinates(model, q, v)
    T = exported_jacobian(model)
    np.testing.assert_array_equal(qe, T @ q)
    assert ve is not None
    np.testing.assert_array_equal(ve, T @ v)
    assert exported_coordinates(model, q)[1] is None
    qs = np.array([s[0] for s in states[:5]])
    np.testing.assert_allclose(exported_coordinates(model, qs)[0], qs @ T.T, rtol=0, atol=0)
    if kind == "full":
        np.testing.assert_array_equal(T, np.eye(13))
    assert abs(np.linalg.det(T)) == pytest.approx(1.0)


#: Link origins (joint positions) that must coincide with sagittal's named points.
LINK_POINTS = {
    "reduced": {"stance_shank": "stance_ankle", "stance_thigh": "stance_knee", "trunk": "hip",
                "swing_thigh": "hip", "swing_shank": "swing_knee"},
    "full": {"trunk": "hip", "r_shank": "r_knee", "r_foot": "r_ankle", "l_shank": "l_knee",
             "l_foot": "l_ankle", "r_upper_arm": "shoulder", "r_forearm": "r_elbow",
             "l_forearm": "l_elbow"},
}


@pytest.mark.parametrize(("kind", "body"), CASES)
def test_link_origins_are_the_joints(kind: str, body: str) -> None:
    model, pmodel, states = _case(kind, body)
    data = pmodel.createData()
    frames = {link: pmodel.getFrameId(link) for link in LINK_POINTS[kind]}
    index = {p: model.point_names.index(p) for p in LINK_POINTS[kind].values()}
    worst = 0.0
    for q, _, _ in states[:200]:
        qe, _ = exported_coordinates(model, q)
        pin.framesForwardKinematics(pmodel, data, qe)
        points = model.point_positions(q)
        for link, point in LINK_POINTS[kind].items():
            xyz = data.oMf[frames[link]].translation
            worst = max(worst, float(np.max(np.abs(xyz[[0, 2]] - points[index[point]]))),
                        abs(float(xyz[1])))
    assert worst < 1e-12


@pytest.mark.parametrize("kind", KINDS)
def test_a_wrong_mass_is_detected(kind: str) -> None:
    """The comparison can fail: a 1e-6 relative error in one link mass breaks M and G."""
    model, _, states = _case(kind, "random0")
    xml = urdf_string(model)
    mass = re.search(r'<link name="trunk">\s*<inertial>.*?<mass value="([^"]+)"/>', xml, re.S)
    assert mass is not None
    wrong = float(mass.group(1)) * (1 + 1e-6)
    xml = xml[: mass.start(1)] + repr(wrong) + xml[mass.end(1):]
    pmodel = pin.buildModelFromXML(xml)
    pmodel.gravity.linear = np.array([0.0, 0.0, -model.gravity_m_s2])
    data = pmodel.createData()
    T = exported_jacobian(model)
    worst_m = worst_g = 0.0
    for q, v, a in states[:50]:
        qe, ve = exported_coordinates(model, q, v)
        worst_m = max(worst_m, _rel(*_mass(model, pmodel, data, T, q, v, a, qe, ve, T @ a)))
        worst_g = max(worst_g, _rel(*_gravity(model, pmodel, data, T, q, v, a, qe, ve, T @ a)))
    assert worst_m > 10 * RTOL
    assert worst_g > 10 * RTOL


def test_write_urdf_is_atomic_and_loads(tmp_path) -> None:
    model, _, _ = _case("full", "winter")
    target = tmp_path / "full.urdf"
    target.write_text("old")
    out = write_urdf(model, target)
    assert out == target
    assert target.read_text() == urdf_string(model)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full.urdf"]
    assert pin.buildModelFromUrdf(str(target)).nq == 13


def test_rejects_other_objects() -> None:
    with pytest.raises(TypeError):
        urdf_string(object())  # type: ignore[arg-type]
