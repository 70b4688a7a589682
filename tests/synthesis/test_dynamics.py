"""The CasADi model equals the numba/C kernels and the project's rolling contacts."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import sagittal as sg
from sagittal.model.contact import (
    FootContact,
    constraint_drift,
    constraint_jacobian,
    constraint_residual,
    lowest_sole_point,
)
from sagittal.synthesis import casadi_codegen
from sagittal.synthesis._generated import full_casadi
from sagittal.synthesis.dynamics import casadi_model

RNG = np.random.default_rng(15)


@pytest.fixture(scope="module")
def cmodel():  # type: ignore[no-untyped-def]
    return casadi_model(sg.FullModel(sg.presets.winter_subject()))


def _random_state() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = RNG.uniform(-1.0, 1.0, 13)
    q[:2] = RNG.uniform(-0.5, 1.0, 2)
    return q, RNG.uniform(-3.0, 3.0, 13), RNG.uniform(-20.0, 20.0, 13)


def _numeric(cm, q, v):  # type: ignore[no-untyped-def]
    qs, vs = ca.SX.sym("q", 13), ca.SX.sym("v", 13)
    f = ca.Function("terms", [qs, vs], list(cm.terms(qs, vs)))
    return [np.array(x) for x in f(q, v)]


def test_generated_module_records_the_current_source_hash() -> None:
    assert full_casadi.SOURCE_HASH == casadi_codegen.casadi_source_hash(), (
        "the CasADi model is stale: run `python scripts/regenerate_casadi_model.py` and commit it")


def test_terms_equal_the_compiled_kernels_on_random_states(cmodel) -> None:  # type: ignore[no-untyped-def]
    m = cmodel.model
    k, p = m._kernels, m.parameter_vector
    for _ in range(20):
        q, v, _ = _random_state()
        M, b, B, x, J, Jdv = _numeric(cmodel, q, v)
        np.testing.assert_allclose(M, m.mass_matrix(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(b[:, 0], m.bias_forces(q, v), rtol=0, atol=1e-12)
        np.testing.assert_allclose(B, m.friction_matrix(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(x, m.point_positions(q), rtol=0, atol=1e-12)
        ankles = [m.point_names.index(n) for n in ("r_ankle", "l_ankle")]
        np.testing.assert_allclose(J, np.vstack([k.point_jacobians(q, p)[i] for i in ankles]),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(Jdv[:, 0], np.concatenate([k.point_drifts(q, v, p)[i] for i in ankles]),
                                   rtol=0, atol=1e-12)


def _contact_functions(cm):  # type: ignore[no-untyped-def]
    qs, vs, a, tau = (ca.SX.sym(n, k) for n, k in (("q", 13), ("v", 13), ("a", 13), ("tau", 10)))
    lam = {s: ca.SX.sym(f"lam_{s}", 2) for s in ("right", "left")}
    out = {}
    for side in ("right", "left"):
        out[side] = ca.Function(side, [qs, vs], list(cm.contact(qs, vs, side)))
    res = ca.Function("res", [qs, vs, a, tau, lam["right"], lam["left"]],
                      [cm.dynamics_residual(qs, vs, a, tau, lam)])
    return out, res


def test_rolling_contacts_and_residual_equal_the_project_contacts(cmodel) -> None:  # type: ignore[no-untyped-def]
    m = cmodel.model
    funcs, res = _contact_functions(cmodel)
    # Foot angles over the rolling range and past both edges (pivots).
    for foot_angle in np.linspace(-1.2, 0.9, 29):
        q, v, a = _random_state()
        q[5] = foot_angle - q[2] - q[3] - q[4]
        q[8] = -foot_angle * 0.7 - q[2] - q[6] - q[7]
        contacts = [FootContact("right", "rolling", (0.0, 0.0)), FootContact("left", "rolling", (0.0, 0.0))]
        for side, c in zip(("right", "left"), contacts, strict=True):
            pos, jac, drift, cx = (np.array(x) for x in funcs[side](q, v))
            np.testing.assert_allclose(pos[:, 0], constraint_residual(m, q, [c]), rtol=0, atol=1e-12)
            np.testing.assert_allclose(jac, constraint_jacobian(m, q, [c]), rtol=0, atol=1e-12)
            np.testing.assert_allclose(drift[:, 0], constraint_drift(m, q, v, [c]), rtol=0, atol=1e-11)
            assert abs(cx.item() - lowest_sole_point(m, q, side)[0][0]) < 1e-12
        tau, lam = RNG.uniform(-100, 100, 10), RNG.uniform(-500, 500, 4)
        expected = (m.generalized_inverse_dynamics(q, v, a) - m.torque_distribution() @ tau
                    - constraint_jacobian(m, q, contacts).T @ lam)
        got = np.array(res(q, v, a, tau, lam[:2], lam[2:]))[:, 0]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * max(1.0, np.abs(expected).max()))
