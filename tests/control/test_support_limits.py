"""Double support: the projection of a command onto admissible ground forces."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import LinearConstraint, minimize

import sagittal as sg
from sagittal.control.support_limits import CARRIED, REGULARISATION, SupportLimits, least_distance
from sagittal.errors import ParameterError
from sagittal.model.contact import (
    FootContact,
    admissibility,
    constrained_forward_dynamics,
    constrained_inverse_dynamics,
    constrained_torque_maps,
)
from tests.support import double_stance_pose

MODEL = sg.FullModel(sg.presets.winter_subject())
WEIGHT = MODEL.total_mass_kg * MODEL.gravity_m_s2


def test_least_distance_is_the_shortest_feasible_point() -> None:
    rng = np.random.default_rng(4)
    for _ in range(20):
        n, k = 6, int(rng.integers(1, 5))
        G, h = rng.normal(size=(k, n)), rng.normal(size=k)
        y = least_distance(G, h)
        assert y is not None
        assert np.all(G @ y >= h - 1e-9)
        ref = minimize(lambda x: 0.5 * x @ x, np.zeros(n), jac=lambda x: x, method="SLSQP",
                       constraints=[{"type": "ineq", "fun": lambda x: G @ x - h, "jac": lambda x: G}],
                       options={"ftol": 1e-14, "maxiter": 500})
        assert ref.success
        np.testing.assert_allclose(y, ref.x, atol=1e-6)


def test_least_distance_feasible_at_zero_and_infeasible() -> None:
    G = np.array([[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_array_equal(least_distance(G, np.array([-1.0, 0.0])), np.zeros(2))
    assert least_distance(np.array([[1.0], [-1.0]]), np.array([1.0, 0.0])) is None  # y ≥ 1 and y ≤ 0


@pytest.fixture(scope="module")
def stance():  # type: ignore[no-untyped-def]
    """Double support, right foot ahead (leading, flat), left rolling; the static torques of the
    least-torque split and a command that pulls on the leading foot."""
    q = double_stance_pose(MODEL)
    v = np.zeros(13)
    contacts = [FootContact.at(MODEL, q, "right", "flat"), FootContact.at(MODEL, q, "left", "rolling")]
    static = constrained_inverse_dynamics(MODEL, q, v, np.zeros(13), contacts).tau
    return q, v, contacts, static


def _forces(q, v, tau, contacts):  # type: ignore[no-untyped-def]
    return constrained_forward_dynamics(MODEL, q, v, tau, contacts).multipliers


def _lifting(q, v, contacts, static):  # type: ignore[no-untyped-def]
    """A command (static + a push of the right knee) whose right foot pulls on the ground."""
    maps = constrained_torque_maps(MODEL, q, v, contacts)
    push = np.zeros(10)
    push[1] = 1.0
    lam0 = _forces(q, v, static, contacts)
    # The knee torque that takes the right foot's normal force to -100 N.
    k = (-100.0 - lam0[1]) / (maps.multiplier_map @ push)[1]
    return static + k * push


def test_an_admissible_command_is_left_alone(stance) -> None:  # type: ignore[no-untyped-def]
    q, v, _, static = stance
    pads = np.array([[0.0, 300.0], [0.0, 300.0]])
    result = SupportLimits(MODEL).project(q, v, static, "right", pads)
    assert not result.moved
    assert result.tau is static


def _narrowed(contacts, limits: SupportLimits):  # type: ignore[no-untyped-def]
    """The contacts with the limits' friction cone, μ (1 − friction_margin)."""
    scale = 1.0 - limits.friction_margin
    return [dataclasses.replace(c, friction_coefficient=c.friction_coefficient * scale) for c in contacts]


def test_a_pulling_foot_is_relieved_by_redistribution_alone(stance) -> None:  # type: ignore[no-untyped-def]
    """The right foot pulls, the left carries the body: the closed chain's internal forces move
    the load without moving a joint (the accelerations are the command's), onto admissible
    forces, by the shortest such change."""
    q, v, contacts, static = stance
    command = _lifting(q, v, contacts, static)
    assert _forces(q, v, command, contacts)[1] < -99.0
    limits = SupportLimits(MODEL, min_load=0.02)  # (at the default 0.05 no split suffices here)
    result = limits.project(q, v, command, "right", np.array([[0.0, 300.0], [0.0, 300.0]]))
    assert result.moved
    before = constrained_forward_dynamics(MODEL, q, v, command, contacts)
    after = constrained_forward_dynamics(MODEL, q, v, result.tau, contacts)
    np.testing.assert_allclose(after.acceleration, before.acceleration, atol=1e-9)
    lam = after.multipliers
    np.testing.assert_allclose(result.predicted, [lam[[0, 1]], lam[[3, 4]]], atol=1e-8)
    G, labels = admissibility(MODEL, q, _narrowed(contacts, limits), limits.cop_margin_m)
    floor = np.array([limits.min_load * WEIGHT if "pulls" in s else 0.0 for s in labels])
    assert np.all(G @ lam <= -floor + 1e-6)
    # The shortest internal change (SLSQP on the same programme, from the SVD's null space).
    maps = constrained_torque_maps(MODEL, q, v, contacts)
    _, sv, vt = np.linalg.svd(maps.acceleration_map)
    N = vt[int(np.sum(sv > 1e-9 * sv[0])):].T
    assert N.shape[1] == 2  # flat + rolling: 5 constraint rows, 8 degrees of freedom, 10 torques
    # Rows in body weights, so SLSQP's line search sees a well-scaled programme.
    A = G @ maps.multiplier_map @ N / WEIGHT
    b = (-(G @ (maps.multipliers + maps.multiplier_map @ command)) - floor) / WEIGHT
    ref = minimize(lambda z: 0.5 * z @ z, np.zeros(2), jac=lambda z: z, method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda z: b - A @ z, "jac": lambda z: -A}],
                   options={"ftol": 1e-14, "maxiter": 500})
    assert ref.success, ref.message
    np.testing.assert_allclose(result.tau - command, N @ ref.x, atol=1e-6)


def test_a_command_that_pulls_the_body_down_keeps_it_carried(stance) -> None:  # type: ignore[no-untyped-def]
    """Both feet pulling: no split helps; the nearest admissible torques in the kinetic-energy
    metric of the accelerations with the body carried (not dropped to the load floor)."""
    q, v, contacts, static = stance
    limits = SupportLimits(MODEL)
    maps = constrained_torque_maps(MODEL, q, v, contacts)
    # The torques whose forces are 30 % of the static ones, pulling: λ = −0.3 λ_static.
    lam_static = _forces(q, v, static, contacts)
    target = -0.3 * lam_static
    command = static + np.linalg.lstsq(maps.multiplier_map, target - lam_static, rcond=None)[0]
    assert np.all(_forces(q, v, command, contacts)[[1, 4]] < 0.0)
    result = limits.project(q, v, command, "right", np.array([[0.0, 300.0], [0.0, 300.0]]))
    assert result.moved
    lam = _forces(q, v, result.tau, contacts)
    G, labels = admissibility(MODEL, q, _narrowed(contacts, limits), limits.cop_margin_m)
    floor = np.array([limits.min_load * WEIGHT if "pulls" in s else 0.0 for s in labels])
    assert np.all(G @ lam <= -floor + 1e-6)
    assert lam[1] + lam[4] >= CARRIED * WEIGHT - 1e-6
    B = maps.acceleration_map
    W = B.T @ MODEL.mass_matrix(q) @ B
    W += REGULARISATION * np.trace(W) * np.eye(10)
    carried = np.zeros(5)
    carried[[1, 4]] = -1.0
    A = np.vstack([G, carried]) @ maps.multiplier_map / WEIGHT
    b = (-(np.vstack([G, carried]) @ maps.multipliers) - np.append(floor, CARRIED * WEIGHT)) / WEIGHT
    # In y = R (τ − τ_c) (W = RᵀR) the objective is ½‖y‖²: well scaled for SLSQP.
    R = np.linalg.cholesky(W).T
    Ay, by = A @ np.linalg.inv(R), b - A @ command
    ref = minimize(lambda y: 0.5 * y @ y, np.zeros(10), jac=lambda y: y, hess=lambda y: np.eye(10),
                   method="trust-constr", constraints=[LinearConstraint(Ay, -np.inf, by)],
                   options={"gtol": 1e-12, "xtol": 1e-14, "maxiter": 5000})
    assert ref.success, ref.message
    np.testing.assert_allclose(R @ (result.tau - command), ref.x, atol=1e-5 * max(1.0, np.abs(ref.x).max()))


def test_the_trailing_foot_may_unload_towards_its_toe_off(stance) -> None:  # type: ignore[no-untyped-def]
    q, v, contacts, static = stance
    maps = constrained_torque_maps(MODEL, q, v, contacts)
    # The load moved onto the leading foot by internal forces: the trailing foot pulls with 5 N
    # straight up (Fx = 0), the leading foot's forces stay admissible.
    _, sv, vt = np.linalg.svd(maps.acceleration_map)
    internal = vt[int(np.sum(sv > 1e-9 * sv[0])):].T
    lam0 = _forces(q, v, static, contacts)
    shift = np.linalg.solve((maps.multiplier_map @ internal)[[4, 3]], [-5.0 - lam0[4], -lam0[3]])
    command = static + internal @ shift
    assert _forces(q, v, command, contacts)[4] == pytest.approx(-5.0)
    limits = SupportLimits(MODEL)
    light = np.array([[0.0, 500.0], [0.0, 0.05 * WEIGHT]])  # the trailing pad under `release`
    released = limits.project(q, v, command, "right", light, since_strike_s=0.2)
    held = limits.project(q, v, command, "right", light, since_strike_s=0.01)  # just after a strike
    floor = limits.min_load * WEIGHT
    assert _forces(q, v, held.tau, contacts)[4] >= floor - 1e-6
    # Released, it is unloading for its toe off: its pull is let be.
    assert not released.moved
    assert _forces(q, v, released.tau, contacts)[4] == pytest.approx(-5.0)


def test_the_bias_shifts_the_predicted_forces(stance) -> None:  # type: ignore[no-untyped-def]
    """The pads read the leading foot carrying 5 N where the model predicts its static load: its
    floor is met in the plant's terms (model + bias), not the model's."""
    q, v, contacts, static = stance
    limits = SupportLimits(MODEL)
    lam0 = _forces(q, v, static, contacts)
    bias = np.array([[0.0, -(lam0[1] - 5.0)], [0.0, 0.0]])  # the plant's right foot carries 5 N
    pads = np.array([[0.0, 5.0], [0.0, 300.0]])
    result = limits.project(q, v, static, "right", pads, bias=bias)
    assert result.moved
    assert _forces(q, v, result.tau, contacts)[1] + bias[0, 1] >= limits.min_load * WEIGHT - 1e-6


@pytest.mark.parametrize(("field", "value"), [("cop_margin_m", -0.01), ("release", 1.5), ("hold_s", -1.0),
                                              ("min_load", 0.6), ("friction_margin", 1.0)])
def test_bad_settings_are_refused(field: str, value: float) -> None:
    with pytest.raises(ParameterError, match=field):
        SupportLimits(MODEL, **{field: value})


def test_a_pulling_rolling_foot_is_relieved_and_its_rows_are_its_own() -> None:
    """Both feet rolling (``leading_kind="rolling"``, two point contacts: 4 rows, one internal
    force): a command whose leading foot pulls is moved onto forces both feet can take, and the
    prediction reads each foot's (Fx, Fy) from its own rows."""
    q = double_stance_pose(MODEL)
    v = np.zeros(13)
    contacts = [FootContact.at(MODEL, q, "right", "rolling"), FootContact.at(MODEL, q, "left", "rolling")]
    static = constrained_inverse_dynamics(MODEL, q, v, np.zeros(13), contacts).tau
    command = _lifting(q, v, contacts, static)
    assert _forces(q, v, command, contacts)[1] < -99.0
    limits = SupportLimits(MODEL, leading_kind="rolling")
    result = limits.project(q, v, command, "right", np.array([[0.0, 300.0], [0.0, 300.0]]))
    assert result.moved
    lam = constrained_forward_dynamics(MODEL, q, v, result.tau, contacts).multipliers
    np.testing.assert_allclose(result.predicted, [lam[[0, 1]], lam[[2, 3]]], atol=1e-8)
    G, _ = admissibility(MODEL, q, _narrowed(contacts, limits))
    assert np.all(G @ lam <= 1e-6) and min(lam[1], lam[3]) >= limits.min_load * WEIGHT - 1e-6
    with pytest.raises(ParameterError, match="leading_kind"):
        SupportLimits(MODEL, leading_kind="pointy")
