"""The compiled constrained forward dynamics against the numpy reference (sagittal.model.contact).

Random states and torques, contact references perturbed off the state (so that the Baumgarte
position term is active) and random Baumgarte gains, for every contact configuration, on the
Winter subject (two-arc soles), an elliptic-sole body, a body with one sole of each kind and a
random body: accelerations, multipliers and centres of pressure to 1e-10 relative.
"""

from __future__ import annotations

import zlib
from dataclasses import replace

import numpy as np
import pytest

import sagittal as sg
from sagittal.errors import ContactError
from sagittal.model.contact import (
    FootContact,
    constrained_forward_dynamics,
    constraint_drift,
    constraint_jacobian,
    constraint_residual,
)
from sagittal.model.soles import SoleGeometry
from sagittal.params import EllipseSole, TwoArcSole
from sagittal.params.body import Sole
from sagittal.sim.compiled_contact import (
    ELLIPSE,
    FLAT,
    NONE,
    ROLLING,
    constraint_terms,
    contact_arrays,
    sole_arrays,
    sole_contact_forward,
    sole_height,
    sole_rolled,
    solve,
)
from tests.support import random_body, random_state

RTOL = 1e-10
N_STATES = 40
WINTER = sg.presets.winter_subject()
ELLIPTIC = EllipseSole(semi_axis_forward_m=0.14, semi_axis_vertical_m=0.06, center_forward_m=0.04)


def _with_soles(body: sg.BodyParameters, right: Sole, left: Sole) -> sg.BodyParameters:
    return replace(body, right_leg=replace(body.right_leg, foot=replace(body.right_leg.foot, sole=right)),
                   left_leg=replace(body.left_leg, foot=replace(body.left_leg.foot, sole=left)))


BODIES = {
    "winter": WINTER,
    "ellipse": _with_soles(WINTER, ELLIPTIC, ELLIPTIC),
    "mixed_soles": _with_soles(WINTER, WINTER.right_leg.foot.sole, ELLIPTIC),
    "random": random_body(np.random.default_rng(5)),
}
MODELS = {name: sg.FullModel(body) for name, body in BODIES.items()}
CONFIGURATIONS = {
    "flat_single": (("right", "flat"),),
    "flat_single_left": (("left", "flat"),),
    "rolling_single": (("right", "rolling"),),
    "flat_double": (("right", "flat"), ("left", "flat")),
    "rolling_double": (("right", "rolling"), ("left", "rolling")),
    "mixed": (("right", "flat"), ("left", "rolling")),
    "mixed_reversed": (("left", "rolling"), ("right", "flat")),
}


def _rel(value: np.ndarray, reference: np.ndarray) -> float:
    scale = max(float(np.max(np.abs(reference), initial=0.0)), 1e-12)
    return float(np.max(np.abs(value - reference), initial=0.0)) / scale


def _random_case(model: sg.FullModel, spec: tuple[tuple[str, str], ...], rng: np.random.Generator
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[FootContact], tuple[float, float]]:
    """A random state with contacts near it: rolling feet get a foot angle on their sole."""
    while True:
        q, v, _ = random_state(rng, 13)
        for side, kind in spec:
            if kind == "rolling":  # foot angle in [-0.2, 0.2] rad via the ankle
                ankle, first = (5, 3) if side == "right" else (8, 6)
                q[ankle] = rng.uniform(-0.2, 0.2) - q[2] - q[first] - q[first + 1]
        try:
            contacts = [FootContact.at(model, q, side, kind) for side, kind in spec]  # type: ignore[arg-type]
        except ContactError:
            continue
        # References off the state: the Baumgarte position term is exercised.
        contacts = [replace(c, reference=tuple(np.add(c.reference, rng.uniform(-0.01, 0.01, c.rows))))
                    for c in contacts]
        tau = rng.uniform(-50.0, 50.0, 10)
        return q, v, tau, contacts, (float(rng.uniform(0, 30)), float(rng.uniform(0, 30)))


@pytest.mark.parametrize("body", list(BODIES))
@pytest.mark.parametrize("configuration", list(CONFIGURATIONS))
def test_compiled_matches_numpy_reference(body: str, configuration: str) -> None:
    model = MODELS[body]
    spec = CONFIGURATIONS[configuration]
    rng = np.random.default_rng(zlib.crc32(f"{body}/{configuration}".encode()))
    worst = {"acceleration": 0.0, "multipliers": 0.0, "forces": 0.0, "cop": 0.0}
    for _ in range(N_STATES):
        q, v, tau, contacts, stab = _random_case(model, spec, rng)
        ref = constrained_forward_dynamics(model, q, v, tau, contacts, stab)
        got = solve(model, q, v, tau, contacts, stab)
        worst["acceleration"] = max(worst["acceleration"], _rel(got.acceleration, ref.acceleration))
        worst["multipliers"] = max(worst["multipliers"], _rel(got.multipliers, ref.multipliers))
        cop_ref = np.array([f.cop_x for f in ref.feet])
        cop_got = np.array([got.cop[0 if c.side == "right" else 1] for c in contacts])
        worst["cop"] = max(worst["cop"], _rel(cop_got, cop_ref))
        forces_ref = np.array([f.force for f in ref.feet])
        forces_got = np.array([got.forces[0 if c.side == "right" else 1, :2] for c in contacts])
        worst["forces"] = max(worst["forces"], _rel(forces_got, forces_ref))
    print(f"{body}/{configuration}: max relative difference " +
          ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    assert max(worst.values()) < RTOL


@pytest.mark.parametrize("body", ["winter", "random"])
def test_flight_matches_free_forward_dynamics(body: str) -> None:
    model = MODELS[body]
    rng = np.random.default_rng(3)
    for _ in range(N_STATES):
        q, v, _ = random_state(rng, 13)
        tau = rng.uniform(-50.0, 50.0, 10)
        got = solve(model, q, v, tau, [])
        assert _rel(got.acceleration, model.kernels.forward_dynamics(q, v, tau, model.parameter_vector)) \
            < RTOL
        assert got.multipliers.size == 0 and not np.any(got.forces) and np.all(np.isnan(got.cop))


@pytest.mark.parametrize("configuration", ["flat_double", "mixed", "rolling_single"])
def test_constraint_terms_match_reference(configuration: str) -> None:
    model = MODELS["mixed_soles"]
    rng = np.random.default_rng(11)
    for _ in range(10):
        q, v, _, contacts, _ = _random_case(model, CONFIGURATIONS[configuration], rng)
        order = sorted(contacts, key=lambda c: c.side != "right")  # compiled rows: right foot first
        res, J, drift = (constraint_residual(model, q, order), constraint_jacobian(model, q, order),
                         constraint_drift(model, q, v, order))
        a = contact_arrays(model, contacts)
        cres, cJ, cdrift = constraint_terms(q, v, a.kinds, a.references, a.soles, model.parameter_vector)
        assert np.max(np.abs(cres - res)) < 1e-13
        assert _rel(cJ, J) < 1e-14
        assert _rel(cdrift, drift) < 1e-13


SOLES = {
    "winter_two_arcs": WINTER.right_leg.foot,
    "offset_two_arcs": replace(WINTER.right_leg.foot, sole=TwoArcSole(0.08, 0.4, 0.03)),
    "ellipse": replace(WINTER.right_leg.foot, sole=ELLIPTIC),
    "thin_ellipse": replace(WINTER.right_leg.foot, sole=EllipseSole(0.2, 0.01, 0.05)),
    "tall_ellipse": replace(WINTER.right_leg.foot, sole=EllipseSole(0.05, 0.3, -0.01)),
    "circle": replace(WINTER.right_leg.foot, sole=EllipseSole(0.1, 0.1, 0.0)),
}


@pytest.mark.parametrize("foot", list(SOLES))
def test_sole_geometry_matches_soles_module(foot: str) -> None:
    """h, h′, h″, the contact point and H(θ) (quadrature for the ellipse, scipy's ellipeinc in
    the reference) over −1.2..1.2 rad, rolling on the sole and pivoting on its edges past it."""
    geometry = SoleGeometry(SOLES[foot])
    row = np.ascontiguousarray(sole_arrays(sg.FullModel(replace(WINTER, right_leg=replace(
        WINTER.right_leg, foot=SOLES[foot]))))[0])
    worst_rolled = 0.0
    for theta in np.linspace(-1.2, 1.2, 241):
        support = geometry.support(theta)
        np.testing.assert_allclose(sole_height(row, theta), support[:3], rtol=1e-14,
                                   atol=1e-15)  # h″ of a thin ellipse: cancellation
        assert sole_contact_forward(row, theta) == pytest.approx(geometry.contact_forward(theta),
                                                                 abs=1e-16)
        worst_rolled = max(worst_rolled, abs(sole_rolled(row, theta) - support[4]))
    print(f"{foot}: |H_compiled − H_scipy| ≤ {worst_rolled:.1e} m")
    assert worst_rolled < 1e-15


def test_contact_arrays_layout_and_errors() -> None:
    model = MODELS["mixed_soles"]
    q = np.zeros(13)
    q[1] = 1.0
    contacts = [FootContact.at(model, q, "left", "rolling", 0.6), FootContact.at(model, q, "right", "flat")]
    a = contact_arrays(model, contacts)
    np.testing.assert_array_equal(a.kinds, [FLAT, ROLLING])
    np.testing.assert_array_equal(a.references[1, :2], contacts[0].reference)
    np.testing.assert_array_equal(a.references[0], contacts[1].reference)
    np.testing.assert_array_equal(a.friction, [0.8, 0.6])
    assert a.soles[1, 0] == ELLIPSE and a.soles[1, 1] == ELLIPTIC.semi_axis_forward_m
    assert np.array_equal(contact_arrays(model, []).kinds, [NONE, NONE])
    with pytest.raises(sg.ParameterError, match="at most one contact per side"):
        contact_arrays(model, [contacts[1], contacts[1]])


def test_singular_closed_chain_keeps_unique_accelerations() -> None:
    """Both legs straight and both feet pinned where they are: the Schur complement is singular
    (the multipliers are not unique), the accelerations still are and match the reference."""
    model = MODELS["winter"]
    q = np.zeros(13)
    q[1] = 1.0
    contacts = [FootContact.at(model, q, "right", "flat"), FootContact.at(model, q, "left", "flat")]
    rng = np.random.default_rng(8)
    for _ in range(5):
        tau = rng.uniform(-20.0, 20.0, 10)
        got = solve(model, q, np.zeros(13), tau, contacts)
        ref = constrained_forward_dynamics(model, q, np.zeros(13), tau, contacts)
        assert np.all(np.isfinite(got.acceleration))
        assert _rel(got.acceleration, ref.acceleration) < 1e-8
        J = constraint_jacobian(model, q, contacts)
        assert np.max(np.abs(J @ got.acceleration)) < 1e-9


def test_tree_factorisation_reproduces_the_mass_matrix() -> None:
    """M = Lᵀ D L by the branch-structured factorisation (L unit lower triangular at each row's
    ancestors only), on random states of every body; and a non-positive pivot is reported."""
    from sagittal.sim.compiled_contact import TREE_PARENT, tree_ltdl

    np.testing.assert_array_equal(TREE_PARENT, [-1, 0, 1, 2, 3, 4, 2, 6, 7, 2, 9, 2, 11])
    ancestors = np.zeros((13, 13), dtype=bool)
    for k in range(13):
        i = TREE_PARENT[k]
        while i >= 0:
            ancestors[k, i] = True
            i = TREE_PARENT[i]
    rng = np.random.default_rng(9)
    for model in MODELS.values():
        for _ in range(5):
            M = model.mass_matrix(random_state(rng, 13)[0])
            assert not np.any(M[~(ancestors | ancestors.T | np.eye(13, dtype=bool))])
            H, inv_d = M.copy(), np.empty(13)
            assert tree_ltdl(H, 13, TREE_PARENT, inv_d)
            L = np.where(ancestors, H, 0.0) + np.eye(13)
            LDL = L.T @ np.diag(1.0 / inv_d) @ L
            np.testing.assert_allclose(LDL, M, rtol=0, atol=1e-13 * np.abs(M).max())
    assert not tree_ltdl(-np.eye(13), 13, TREE_PARENT, np.empty(13))
