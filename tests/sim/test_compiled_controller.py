"""The compiled scheduled controller against the Python WalkController, call by call."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

from sagittal.control.estimation import ComplementaryFilter
from sagittal.control.support_limits import least_distance
from sagittal.control.walk_controller import WalkController
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact, constrained_torque_maps, constraint_jacobian
from sagittal.sim.compiled_controller import (
    CompiledWalkController,
    internal_forces,
    least_distance_1d,
    nnls,
)
from sagittal.sim.walk import simulate_walk
from sagittal.sim.walk_setup import WalkConfig, walk_parts

#: The undisturbed walk, the paper's scenario (the default: the arms unmodelled, a 10 % heavier model,
#: 5 ms delay, 0.1° noise), the same with integral action and with the double support's trailing
#: leg released from a stance design.
SCENARIOS = {"undisturbed": {"disturbances": "none"}, "paper": {}, "integral": {"integral_fraction": 0.1},
             "trailing": {"trailing_release": 0.4}}


@cache
def _calls(name: str) -> tuple[WalkController, list[tuple]]:
    """The Python controller of two cycles of the scenario's walk, and every call it answered there:
    (t, q, v, configuration, pads, τ, τ_nom)."""
    config = WalkConfig(cycles=2, **SCENARIOS[name])
    parts = walk_parts(config)
    controller = parts.controller
    assert isinstance(controller, WalkController)
    calls = []

    def recorded(t, q, v, configuration, pads):  # type: ignore[no-untyped-def]
        tau, tau_nom = controller(t, q, v, configuration, pads)
        calls.append((t, q.copy(), v.copy(), configuration, pads.copy(), tau.copy(), tau_nom.copy()))
        return tau, tau_nom

    record = simulate_walk(parts.plant, recorded, parts.start.q, parts.start.v, parts.start.contacts,
                           parts.scenario, parts.desired, parts.rate, config.mu_rad_s, parts.period_s,
                           config.controller, None, parts.start.time_s)
    assert record.status == "COMPLETED", record.reason
    controller.reset()
    return controller, calls


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_compiled_controller_answers_every_call_as_the_python_one(name: str) -> None:
    """Fed the recorded measurements in order, its state evolves with the Python controller's and
    every (τ, τ_nom) agrees to rounding: 1e-12 N·m, or 1e-13 of the torques' size (their sums of
    gains times errors and integrals run in another order; measured, the paper's scenario with
    integral action: 3e-14 of it at most, in single support). The one exception is the support
    limit's internal-force direction in double support (torques with B Δτ = 0, which move no
    joint): its share is set by the metric's 1e-9 regularisation, and the Python projection
    itself moves by ~4e-8 N·m there when q moves by one part in 1e15. There the commanded
    accelerations B τ agree to 1e-12 of their size, and τ to 1e-6 N·m."""
    controller, calls = _calls(name)
    compiled = CompiledWalkController(controller)
    design = controller.support_limits.model if controller.support_limits is not None else None
    internal = 0
    for t, q, v, configuration, pads, tau, tau_nom in calls:
        got, got_nom = compiled(t, q, v, configuration, pads)
        np.testing.assert_allclose(got_nom, tau_nom, rtol=0.0, atol=1e-12)
        if np.abs(got - tau).max() <= max(1e-12, 1e-13 * np.abs(tau).max()):
            continue
        assert design is not None and pads[0, 1] != 0.0 and pads[1, 1] != 0.0, (t, configuration)
        feet = [FootContact.at(design, q, side, "rolling") for side in ("right", "left")]
        B = constrained_torque_maps(design, q, v, feet).acceleration_map
        assert np.abs(B @ (got - tau)).max() <= 1e-12 * np.abs(B @ tau).max(), t
        assert np.abs(got - tau).max() <= 1e-6, t
        internal += 1
    assert internal <= 0.05 * len(calls)


@pytest.mark.slow
def test_the_controllers_scratch_carries_nothing_from_one_call_to_the_next() -> None:
    """The state's scratch (``work``, ``solve``) is written before it is read: filled with NaN before
    every call, the paper scenario's answers are the same bits (impact windows, support limit)."""
    controller, calls = _calls("paper")
    clean, dirty = CompiledWalkController(controller), CompiledWalkController(controller)
    for t, q, v, configuration, pads, *_ in calls:
        dirty.state.work[:] = np.nan
        dirty.state.solve[:] = np.nan
        for got, want in zip(dirty(t, q, v, configuration, pads), clean(t, q, v, configuration, pads),
                             strict=True):
            assert np.array_equal(got, want), t


def test_the_compiled_controller_refuses_what_it_does_not_implement() -> None:
    controller, _ = _calls("undisturbed")
    filtered = dataclasses.replace(controller, estimator=ComplementaryFilter(controller.dt_s, 5.0))
    with pytest.raises(ParameterError, match="estimator"):
        CompiledWalkController(filtered)
    with pytest.raises(ParameterError, match="phase_reset_s"):
        CompiledWalkController(dataclasses.replace(controller, phase_reset_s=0.01))
    with pytest.raises(ParameterError, match="shared_integral"):
        CompiledWalkController(dataclasses.replace(controller, shared_integral=False))


def test_nnls_finds_the_projection_scipy_finds() -> None:
    """The residual of a non-negative least squares is unique (the projection onto a convex cone):
    on random problems, wide and tall, it is scipy's to rounding."""
    from scipy.optimize import nnls as scipy_nnls

    rng = np.random.default_rng(3)
    for m, n in ((4, 7), (7, 4), (11, 3), (3, 3)):
        for _ in range(20):
            A, b = rng.standard_normal((m, n)), rng.standard_normal(m)
            x = nnls(A, b, 50 * (n + 1))
            assert x.min() >= 0.0
            np.testing.assert_allclose(A @ x - b, A @ scipy_nnls(A, b, maxiter=50 * (n + 1))[0] - b,
                                       atol=1e-12)


def _null_space(B: np.ndarray) -> np.ndarray:
    """The null space of B (13, 10) as the Python support limit finds it (SVD, cutoff 1e-9)."""
    _, sv, vt = np.linalg.svd(B)
    return vt[np.sum(sv > 1e-9 * sv[0]):].T


def test_the_internal_forces_are_the_null_space_of_the_acceleration_map() -> None:
    """On the paper's double supports, either foot leading: one unit torque direction that the
    acceleration map B sends to 0 and that is ±the SVD's null space of B; with the contact points
    made to meet (a degenerate J), the SVD's basis."""
    controller, calls = _calls("paper")
    assert controller.support_limits is not None
    design = controller.support_limits.model
    states = [(q, v) for _, q, v, _, pads, *_ in calls if pads[0, 1] != 0.0 and pads[1, 1] != 0.0][::10]
    assert len(states) >= 20
    for q, v in states:
        for sides in (("right", "left"), ("left", "right")):
            feet = [FootContact.at(design, q, side, "rolling") for side in sides]
            maps = constrained_torque_maps(design, q, v, feet)
            J = constraint_jacobian(design, q, feet)
            B = maps.acceleration_map
            u = internal_forces(J, B)
            assert u.shape == (10, 1)
            assert abs(np.linalg.norm(u) - 1.0) <= 1e-14
            assert np.abs(B @ u).max() <= 1e-12 * np.abs(B).max()
            assert abs(abs(float(_null_space(B)[:, 0] @ u[:, 0])) - 1.0) <= 1e-12
    q, v = states[0]
    feet = [FootContact.at(design, q, side, "rolling") for side in ("right", "left")]
    maps = constrained_torque_maps(design, q, v, feet)
    J = constraint_jacobian(design, q, feet)
    J[2:] = J[:2]  # the trailing foot's rows the leading's: the base columns lose their rank
    u, reference = internal_forces(J, maps.acceleration_map), _null_space(maps.acceleration_map)
    assert u.shape == reference.shape == (10, 1)
    assert abs(abs(float(reference[:, 0] @ u[:, 0])) - 1.0) <= 1e-12


def test_the_one_unknown_least_distance_is_the_general_programme() -> None:
    """The shortest z with g z ≤ s, in closed form, against Lawson–Hanson's least distance on
    random problems, feasible and not (and a zero row that no z satisfies)."""
    rng = np.random.default_rng(5)
    feasible = 0
    for _ in range(400):
        k = int(rng.integers(1, 7))
        g, s = rng.standard_normal(k), rng.standard_normal(k)
        found, z = least_distance_1d(g, s)
        reference = least_distance(-g[:, None], -s)
        assert found == (reference is not None)
        if reference is not None:
            feasible += 1
            # The reduction's y = −r / rₙ₊₁ loses digits as rₙ₊₁ shrinks (measured: 1.4e-12 of a
            # z = 69.7); the closed form's z is a bound s/g rounded once, or 0.
            assert abs(z - reference[0]) <= 1e-10 * max(1.0, abs(z))
            assert np.all(g * z <= s + 1e-15 * np.abs(s) + 1e-300)
    assert 50 <= feasible <= 350
    assert least_distance_1d(np.array([0.0, 1.0]), np.array([-1.0, 2.0])) == (False, 0.0)
