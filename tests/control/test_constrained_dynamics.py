"""Contact-constrained linearisation against central finite differences of the contact layer."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.constrained_dynamics import (
    constrained_dynamics_derivatives,
    constraint_derivatives,
    default_minimal_coordinates,
    linearise_constrained,
    linearise_minimal,
)
from sagittal.control.error_dynamics import leg_joints
from sagittal.control.gain_design import design_lqr
from sagittal.errors import ContactError, ParameterError
from sagittal.model.contact import (
    FootContact,
    constrained_forward_dynamics,
    constraint_drift,
    constraint_jacobian,
    constraint_residual,
)
from sagittal.params.body import EllipseSole
from tests.support import consistent_velocity, random_body

H = 1e-6  # central-difference step [rad, m, rad/s, N·m]
RTOL = 1e-6
ELLIPSE = EllipseSole(semi_axis_forward_m=0.14, semi_axis_vertical_m=0.06, center_forward_m=0.04)

#: (name, [(side, kind), ...]): the stance configurations the walk uses.
CONFIGS = {
    "flat_right": [("right", "flat")],
    "rolling_right": [("right", "rolling")],
    "rolling_left": [("left", "rolling")],
    "flat_flat": [("right", "flat"), ("left", "flat")],
    "rolling_rolling": [("right", "rolling"), ("left", "rolling")],
    "flat_rolling": [("right", "flat"), ("left", "rolling")],
}


def _model(seed: int, sole: str) -> sg.FullModel:
    body = random_body(np.random.default_rng(seed))
    if sole == "ellipse":
        right, left = (replace(leg, foot=replace(leg.foot, sole=ELLIPSE))
                       for leg in (body.right_leg, body.left_leg))
        body = replace(body, right_leg=right, left_leg=left)
    return sg.FullModel(body)


def _state(model: sg.FullModel, config: str, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:  # type: ignore[type-arg]
    """A random state consistent with the configuration's contacts (built at q)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, 13)
    q[:2] = rng.uniform(-0.5, 0.5, 2)
    E = model.kernels.SEGMENT_ANGLE_MAP
    for side, kind in CONFIGS[config]:
        if kind == "rolling":  # foot angle mid-sole and away from the two-arc switch at 0
            ankle, foot = (5, 3) if side == "right" else (8, 6)
            target = rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.2)
            q[ankle] += target - E[foot] @ q
    contacts = [FootContact.at(model, q, side, kind) for side, kind in CONFIGS[config]]  # type: ignore[arg-type]
    v = consistent_velocity(model, q, contacts, rng.uniform(-3.0, 3.0, 13))
    return q, v, rng.uniform(-50.0, 50.0, 10), contacts


def _jacobian(fun, x: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    cols = []
    for k in range(x.size):
        e = np.zeros_like(x)
        e[k] = H
        cols.append((fun(x + e) - fun(x - e)) / (2 * H))
    return np.array(cols).T


def _close(exact: np.ndarray, fd: np.ndarray) -> float:
    """max |exact − fd| relative to max |exact|."""
    return float(np.max(np.abs(exact - fd)) / np.max(np.abs(exact)))


def _acc(model, q, v, tau, contacts, stab=(0.0, 0.0)) -> np.ndarray:  # type: ignore[no-untyped-def]
    return constrained_forward_dynamics(model, np.ascontiguousarray(q), np.ascontiguousarray(v),
                                        np.ascontiguousarray(tau), contacts, stab).acceleration


def _input_matrix(model: sg.FullModel, q: np.ndarray, contacts: list) -> np.ndarray:  # type: ignore[type-arg]
    """∂q̈/∂τ = (M⁻¹ − M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹JM⁻¹) D from the contact layer's J, independently."""
    q = np.ascontiguousarray(q)
    M, J, D = model.mass_matrix(q), constraint_jacobian(model, q, contacts), model.torque_distribution()
    MiD, MiJt = np.linalg.solve(M, D), np.linalg.solve(M, J.T)
    return MiD - MiJt @ np.linalg.solve(J @ MiJt, J @ MiD)  # type: ignore[no-any-return]


CASES = [(config, sole, seed) for config in CONFIGS for sole, seed in (("two_arcs", 3), ("ellipse", 8))]


@pytest.mark.parametrize(("config", "sole", "seed"), CASES)
def test_constraint_derivatives_match_contact_layer(config: str, sole: str, seed: int) -> None:
    model = _model(seed, sole)
    q, v, _, contacts = _state(model, config, seed + 50)
    cd = constraint_derivatives(model, q, v, contacts)
    J = constraint_jacobian(model, q, contacts)
    assert np.allclose(cd.jacobian, J, rtol=0, atol=1e-12)
    assert np.allclose(cd.drift, constraint_drift(model, q, v, contacts), rtol=0, atol=1e-10)
    assert np.allclose(cd.residual, 0.0, atol=1e-12)
    fd_hess = _jacobian(lambda x: constraint_jacobian(model, np.ascontiguousarray(x), contacts).ravel(), q)
    assert _close(cd.hessian, fd_hess.reshape(cd.hessian.shape)) < RTOL
    assert np.allclose(cd.hessian, np.transpose(cd.hessian, (0, 2, 1)), atol=1e-12)
    drift = lambda x, y: constraint_drift(model, np.ascontiguousarray(x), np.ascontiguousarray(y), contacts)  # noqa: E731
    assert _close(cd.drift_q, _jacobian(lambda x: drift(x, v), q)) < RTOL
    assert _close(cd.drift_v, _jacobian(lambda y: drift(q, y), v)) < RTOL
    fd_res = _jacobian(lambda x: constraint_residual(model, np.ascontiguousarray(x), contacts), q)
    assert _close(J, fd_res) < RTOL


@pytest.mark.parametrize(("config", "sole", "seed"), CASES)
def test_full_coordinate_linearisation_matches_finite_differences(config: str, sole: str, seed: int) -> None:
    model = _model(seed, sole)
    q, v, tau, contacts = _state(model, config, seed + 100)
    d = constrained_dynamics_derivatives(model, q, v, tau, contacts)
    assert np.allclose(d.acceleration, _acc(model, q, v, tau, contacts), rtol=0, atol=1e-9)
    assert _close(d.acc_q, _jacobian(lambda x: _acc(model, x, v, tau, contacts), q)) < RTOL
    assert _close(d.acc_v, _jacobian(lambda y: _acc(model, q, y, tau, contacts), v)) < RTOL
    assert _close(d.acc_tau, _jacobian(lambda t: _acc(model, q, v, t, contacts), tau)) < RTOL
    lam = lambda x: constrained_forward_dynamics(model, np.ascontiguousarray(x), v, tau, contacts).multipliers  # noqa: E731
    assert _close(d.lam_q, _jacobian(lam, q)) < RTOL

    ed = linearise_constrained(model, q, v, tau, contacts)
    xi = np.concatenate([q, v])

    def f(x: np.ndarray, t: np.ndarray) -> np.ndarray:
        return np.concatenate([x[13:], _acc(model, x[:13], x[13:], t, contacts)])

    worst = {"A_total": _close(ed.A_total, _jacobian(lambda x: f(x, tau), xi)),
             "A": _close(ed.A, _jacobian(lambda x: f(x, np.zeros(10)), xi)),
             "b": _close(ed.b, _jacobian(lambda t: f(xi, t), tau))}
    # eq. (24): b_d[i, j, k] = ∂b_ij/∂ξ_k, b = [0; ∂q̈/∂τ], against the contact layer's J
    fd = _jacobian(lambda x: np.vstack([np.zeros((13, 10)),
                                        _input_matrix(model, x[:13], contacts)]).ravel(), xi)
    worst["b_d"] = _close(ed.b_d, fd.reshape(26, 10, 26))
    print(f"\nstance {config}, {sole} soles: relative difference to central differences "
          + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    assert max(worst.values()) < RTOL
    assert np.allclose(ed.b[13:], _input_matrix(model, q, contacts), atol=1e-10 * np.abs(ed.b).max())
    combined = ed.A + np.einsum("ijk,j->ik", ed.b_d, tau)
    assert np.max(np.abs(ed.A_total - combined)) < 1e-9 * np.abs(ed.A_total).max()


@pytest.mark.parametrize("config", ["flat_right", "rolling_left", "flat_rolling"])
def test_baumgarte_stabilised_linearisation_matches_finite_differences(config: str) -> None:
    model = _model(5, "two_arcs")
    q, v, tau, contacts = _state(model, config, 77)
    stab = (10.0, 20.0)
    q_off, v_off = q + 1e-3, v + 1e-2  # off the manifold, where the Baumgarte terms act
    d = constrained_dynamics_derivatives(model, q_off, v_off, tau, contacts, stab)
    assert _close(d.acc_q, _jacobian(lambda x: _acc(model, x, v_off, tau, contacts, stab), q_off)) < RTOL
    assert _close(d.acc_v, _jacobian(lambda y: _acc(model, q_off, y, tau, contacts, stab), v_off)) < RTOL


@pytest.mark.parametrize("config", list(CONFIGS))
def test_linearisation_keeps_the_constraints(config: str) -> None:
    """J δq̈ obeys the differentiated constraint J q̈ + J̇ q̇ = 0, and along the nominal motion
    the linearised constraint errors g = G δξ, G = [[J, 0], [(∂²c/∂q²)·q̇, J]], obey
    ġ = (g₂, 0) whatever δτ: G A_total + Ġ = [[G₂], [0]] and G b = 0 (the constraint directions
    are uncontrollable in the time-varying sense)."""
    model = _model(13, "two_arcs")
    q, v, tau, contacts = _state(model, config, 21)
    cd = constraint_derivatives(model, q, v, contacts)
    d = constrained_dynamics_derivatives(model, q, v, tau, contacts)
    J, Ha = cd.jacobian, np.einsum("rij,i->rj", cd.hessian, d.acceleration)
    scale = np.abs(d.acc_q).max()
    assert np.abs(J @ d.acc_q + Ha + cd.drift_q).max() < 1e-9 * scale
    assert np.abs(J @ d.acc_v + cd.drift_v).max() < 1e-9 * np.abs(d.acc_v).max()
    assert np.abs(J @ d.acc_tau).max() < 1e-12 * np.abs(d.acc_tau).max()
    ed = linearise_constrained(model, q, v, tau, contacts)
    Hv, zero = np.einsum("rij,i->rj", cd.hessian, v), np.zeros_like(J)
    G = np.block([[J, zero], [Hv, J]])
    G_dot = np.block([[Hv, zero], [cd.drift_q + Ha, Hv]])  # d/dt of G along (q̇, q̈)
    expected = np.block([[Hv, J], [zero, zero]])
    assert np.abs(G @ ed.A_total + G_dot - expected).max() < 1e-9 * np.abs(ed.A_total).max()
    assert np.abs(G @ ed.b).max() < 1e-12 * np.abs(ed.b).max()


# --- minimal coordinates ------------------------------------------------------------------------
def _on_manifold(model: sg.FullModel, s: np.ndarray, coords: list, contacts: list,  # type: ignore[type-arg]
                 guess: np.ndarray) -> np.ndarray:
    """q(s) by Newton on the contact layer's own c(q) and J (independent of the module)."""
    q = guess.copy()
    q[coords] = s
    P = np.eye(13)[coords]
    for _ in range(12):
        res = constraint_residual(model, q, contacts)
        J = constraint_jacobian(model, q, contacts)
        q = q - np.linalg.solve(np.vstack([J, P]), np.concatenate([res, np.zeros(len(coords))]))
    assert np.abs(constraint_residual(model, q, contacts)).max() < 1e-14
    return q


def _minimal_rhs(model, s, s_dot, tau, coords, contacts, guess):  # type: ignore[no-untyped-def]
    q = _on_manifold(model, s, coords, contacts, guess)
    J, P = constraint_jacobian(model, q, contacts), np.eye(13)[coords]
    v = np.linalg.solve(np.vstack([J, P]), np.concatenate([np.zeros(J.shape[0]), s_dot]))
    return _acc(model, q, v, tau, contacts)[coords]


#: Double support: the right leg's and the arms' joints (the base and left leg close the chain).
_DOUBLE = (3, 4, 5, 9, 10, 11, 12)


@pytest.mark.parametrize(("config", "sole", "coordinates"), [
    ("flat_right", "two_arcs", None), ("rolling_left", "two_arcs", None),
    ("rolling_right", "ellipse", None), ("flat_flat", "two_arcs", _DOUBLE),
    ("flat_rolling", "ellipse", (*_DOUBLE, 6))])
def test_minimal_linearisation_matches_finite_differences(config: str, sole: str,
                                                          coordinates: tuple[int, ...] | None) -> None:
    model = _model(4, sole)
    q, v, tau, contacts = _state(model, config, 31)
    coords = list(default_minimal_coordinates(contacts) if coordinates is None else coordinates)
    s, s_dot = q[coords], v[coords]
    ed = linearise_minimal(model, q, v, tau, contacts, coordinates)
    m = len(coords)
    assert ed.A.shape == (2 * m, 2 * m) and ed.b.shape == (2 * m, 10)

    def f(x: np.ndarray, t: np.ndarray) -> np.ndarray:
        return np.concatenate([x[m:], _minimal_rhs(model, x[:m], x[m:], t, coords, contacts, q)])

    x0 = np.concatenate([s, s_dot])
    assert _close(ed.A_total, _jacobian(lambda x: f(x, tau), x0)) < RTOL
    assert _close(ed.A, _jacobian(lambda x: f(x, np.zeros(10)), x0)) < RTOL
    assert _close(ed.b, _jacobian(lambda t: f(x0, t), tau)) < RTOL

    def b_of(x: np.ndarray) -> np.ndarray:
        qq = _on_manifold(model, x[:m], coords, contacts, q)
        return np.vstack([np.zeros((m, 10)), _input_matrix(model, qq, contacts)[coords]]).ravel()

    assert _close(ed.b_d, _jacobian(b_of, x0).reshape(2 * m, 10, 2 * m)) < RTOL
    assert np.array_equal(ed.scheduling, q[[c for c in coords if c >= 3]])


def test_single_flat_stance_leg_joints_controllable_and_designable() -> None:
    model = _model(6, "two_arcs")
    q, v, tau, contacts = _state(model, "flat_right", 41)
    ed = linearise_minimal(model, q, v, tau, contacts)
    ctrb = np.hstack([np.linalg.matrix_power(ed.A_total, i) @ ed.b for i in range(2)])
    assert np.linalg.matrix_rank(ctrb) == 20
    for leg in ("right", "left"):
        sub = linearise_minimal(model, q, v, tau, contacts, joints=leg_joints(model, leg))
        assert sub.A.shape == (6, 6) and sub.joints == leg_joints(model, leg)
        ctrb = np.hstack([np.linalg.matrix_power(sub.A_total, i) @ sub.b for i in range(6)])
        assert np.linalg.matrix_rank(ctrb) == 6
        combined = sub.A + np.einsum("ijk,j->ik", sub.b_d, sub.tau_nominal)
        assert np.max(np.abs(sub.A_total - combined)) < 1e-9 * np.abs(sub.A_total).max()
        # the subset is the exact projection of the whole minimal linearisation
        rows = [j for j in leg_joints(model, leg)]
        idx = rows + [10 + j for j in rows]
        assert np.allclose(sub.A_total, ed.A_total[np.ix_(idx, idx)], rtol=1e-12, atol=1e-9)
        design = design_lqr(sub)
        assert np.all(np.linalg.eigvals(design.closed_loop).real < 0)


def test_minimal_rejects_inconsistent_state_and_bad_coordinates() -> None:
    model = _model(2, "two_arcs")
    q, v, tau, contacts = _state(model, "flat_right", 3)
    with pytest.raises(ContactError):
        linearise_minimal(model, q, v + 1.0, tau, contacts)
    with pytest.raises(ParameterError):
        linearise_minimal(model, q, v, tau, contacts, coordinates=range(2, 13))
    with pytest.raises(ParameterError):
        default_minimal_coordinates([FootContact.at(model, q, "right", "flat"),
                                     FootContact.at(model, q, "left", "flat")])
