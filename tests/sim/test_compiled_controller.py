"""The compiled scheduled controller against the Python WalkController, call by call."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

from sagittal.control.estimation import ComplementaryFilter
from sagittal.control.walk_controller import WalkController
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact, constrained_torque_maps
from sagittal.sim.compiled_controller import CompiledWalkController, nnls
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
