"""The compiled walk against the Python walk (its oracle): the same record from the same parts."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from sagittal.errors import ParameterError
from sagittal.sim.compiled_controller import controller_tables
from sagittal.sim.compiled_walk import (
    _controller_bundles,
    _start_arrays,
    check_compiled_walk,
    simulate_compiled_walk,
)
from sagittal.sim.engine_agreement import per_cycle_gap, rounding_spread
from sagittal.sim.setup_cache import derived
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, simulate_python_walk, walk_parts

#: The undisturbed walk, the paper's scenario (the default), a push the walk does not survive (the
#: push, the run's end: it throws the body off the floor, where the stance gains spin the feet up
#: past the divergence guard, FAILED at 0.865 s), the paper's scenario with integral action and
#: with the double support's trailing leg released from a stance design, and with the rate errors
#: dropped just after each sensed heel strike.
SCENARIOS = {"undisturbed": {"disturbances": "none"}, "paper": {},
             "pushed_off": {"cycles": 2, "push_N_s": 60.0, "push_time_s": 0.3},
             "integral": {"integral_fraction": 0.1}, "trailing": {"trailing_release": 0.4},
             "rates_dropped": {"impact_rate_errors": "dropped"}}
#: The scenarios whose states must agree to 1e-12 rad over the whole walk: the default walk (issue
#: 17's named criterion) and the push. The others are held to the Python walk's own rounding
#: spread (:func:`sagittal.sim.engine_agreement.rounding_spread`, the largest of four probes),
#: which their trajectories grow past 1e-12 by the tenth cycle: measured, the engines' |Δq| reach
#: 1.8e-12 (undisturbed), 1.2e-12 (integral action) and 1.0e-11 rad (trailing release), against
#: spreads of 1.6e-12, 9.3e-13 and 1.8e-11 (scripts/walk_rounding_spread.py).
FIXED = {"paper", "pushed_off"}
#: How far the records may part, as a multiple of the walking scenarios' tolerances. A body thrown
#: off the floor is unstable and its feet slide as it goes, so that the support limit's
#: internal-force share — rounding in the Python walk itself (test docstring) — moves it, and the
#: difference then grows: measured, the pushed walk's states part from 1e-13 to 1e-12 rad between
#: 0.56 and 0.68 s and stay below 1e-10 rad to its end. Its events, status and reason are still exact.
LOOSER = {"pushed_off": 1e6}
#: The spread-held scenarios' bound on the engines' |Δq| up to each cycle: this multiple of the
#: Python walk's spread so far (measured up to 2.6×, integral action's first cycle), and never
#: below SPREAD_FLOOR [rad] (the first cycles', where neither has grown: 9e-15 to 2e-13 measured).
SPREAD_FACTOR = 4.0
SPREAD_FLOOR = 1e-13


def _both(settings: dict) -> tuple[WalkRecord, WalkRecord]:
    """(Python, compiled) records of one configuration's parts (10 cycles unless it says)."""
    config = WalkConfig(**{"cycles": 10, **settings})
    parts = walk_parts(config)
    return (simulate_python_walk(parts, config.mu_rad_s, config.controller),
            simulate_compiled_walk(parts, config.mu_rad_s, config.controller))


def _spread_scale(name: str, python: WalkRecord, compiled: WalkRecord) -> float:
    """1 for the FIXED scenarios; else, having checked the engines' |Δq| up to each cycle against
    SPREAD_FACTOR × the Python walk's own spread so far, how many times 1e-12 the largest bound is
    (the scale of every series' tolerance)."""
    if name in FIXED:
        return 1.0
    config = WalkConfig(**{"cycles": 10, **SCENARIOS[name]})
    engines = np.maximum.accumulate(per_cycle_gap(compiled, python))
    bound = np.maximum(SPREAD_FACTOR * rounding_spread(config, python), SPREAD_FLOOR)
    assert np.all(engines <= bound), f"the engines' |dq| by cycle {engines} against {bound}"
    return max(1.0, float(bound.max()) / 1e-12)


def _same_floor_forces(compiled: np.ndarray, python: np.ndarray, atol: float) -> None:
    """The feet's forces (2, 3, n) agree to ``atol`` N, except that in double support the pair's
    horizontal squeeze (equal and opposite Fx, which moves nothing) may part by 10 ``atol``:
    like the torques' internal-force share, it is set by the solve's regularisation (measured,
    the paper's scenario with integral action: 1.15e-6 N at two samples, the pair's sum to
    1.0e-8 N)."""
    difference = compiled - python
    both = (python[0, 1] != 0.0) & (python[1, 1] != 0.0)
    np.testing.assert_allclose(compiled.sum(axis=0), python.sum(axis=0), rtol=0.0, atol=atol)
    np.testing.assert_allclose(compiled[:, 1:], python[:, 1:], rtol=0.0, atol=atol)
    assert np.abs(difference[:, 0, ~both]).max(initial=0.0) <= atol
    assert np.abs(difference[:, 0, both]).max(initial=0.0) <= 10.0 * atol


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_compiled_walk_records_the_python_walk(name: str) -> None:
    """Every sample's state to 1e-12 rad (and m) — in the scenarios outside FIXED, to a few times
    the Python walk's own rounding spread — the desired motion, codes and events exactly, the
    status and reason. The torques agree to 1e-6 N·m and the floor forces to 1e-6 N: in double
    support the support limit's internal-force share (torques that move no joint) is set by its
    metric's 1e-9 regularisation, where the Python projection itself moves ~4e-8 N·m for a 1e-15
    change of its input (tests/sim/test_compiled_controller.py); the rates, which the impacts
    jump, to 1e-8. Outside FIXED every tolerance is scaled as the states'."""
    python, compiled = _both(SCENARIOS[name])
    looser = LOOSER.get(name, 1.0) * _spread_scale(name, python, compiled)
    assert (compiled.status, compiled.reason) == (python.status, python.reason)
    assert compiled.events == python.events
    assert compiled.time_s.shape == python.time_s.shape
    np.testing.assert_array_equal(compiled.time_s, python.time_s)
    _same_floor_forces(compiled.foot_forces_N, python.foot_forces_N, 1e-6 * looser)
    for series, atol in (("q", 1e-12), ("q_desired", 1e-12), ("v_desired", 1e-12), ("tau_nominal_Nm", 1e-12),
                         ("v", 1e-8), ("tau_Nm", 1e-6), ("cop_x_m", 1e-12),
                         ("support_min_m", 1e-12), ("support_max_m", 1e-12), ("zmp_x_m", 1e-9),
                         ("rate_norm_rad_s", 1e-12)):
        np.testing.assert_allclose(getattr(compiled, series), getattr(python, series), rtol=0.0,
                                   atol=atol * looser, err_msg=series)
    for series in ("contact", "phase", "flags"):
        np.testing.assert_array_equal(getattr(compiled, series), getattr(python, series), err_msg=series)


@pytest.mark.parametrize(("settings", "field"), [({"controller": "pid"}, "controller"),
                                                 ({"foot": "flat"}, "plant"),
                                                 ({"filter_hz": 5.0}, "filter_hz"),
                                                 ({"phase_reset_ms": 10.0}, "phase_reset_ms")])
def test_the_compiled_walk_refuses_what_it_does_not_run(settings: dict, field: str) -> None:
    with pytest.raises(ParameterError) as raised:
        check_compiled_walk(WalkConfig(**settings))
    assert raised.value.field == field


def _assert_same(a: Any, b: Any, where: str = "") -> None:
    """Two NamedTuples (or tuples) of arrays and numbers hold the same values, bit for bit."""
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True), where
    elif isinstance(a, tuple):
        names = getattr(a, "_fields", range(len(a)))
        for name, x, y in zip(names, a, b, strict=True):
            _assert_same(x, y, f"{where}.{name}")
    else:
        assert a == b or (a != a and b != b), where


@pytest.mark.slow
def test_a_compiled_walk_writes_none_of_what_it_reads_once() -> None:
    """The compiled walk reads its controller's tables and its start's arrays once per set-up (and
    walk_parts(shared=True) gives a study's walks one set-up): so no walk may write them. After two
    walks of the same parts, a noisy one and an undisturbed one, they equal those read afresh, and
    the noisy walk walked again records the same."""
    config = WalkConfig(cycles=1, noise_deg=0.1, seed=3)
    parts = walk_parts(config)
    first = simulate_compiled_walk(parts, config.mu_rad_s)
    quiet = dataclasses.replace(parts, scenario=WalkConfig(cycles=1, disturbances="none").scenario())
    simulate_compiled_walk(quiet, config.mu_rad_s)
    again = simulate_compiled_walk(parts, config.mu_rad_s)
    for field in dataclasses.fields(WalkRecord):
        x, y = getattr(first, field.name), getattr(again, field.name)
        assert (np.array_equal(x, y, equal_nan=True) if isinstance(x, np.ndarray) else x == y), field.name
    tables, _ = derived(_controller_bundles, parts.controller)
    _assert_same(tables.owner, controller_tables(parts.controller), "tables")
    state, weight, soles, params = derived(_start_arrays, parts.plant, parts.start)
    fresh = _start_arrays(parts.plant, parts.start)
    _assert_same((state.q, state.v, state.pads, weight, soles, params),
                 (fresh[0].q, fresh[0].v, fresh[0].pads, *fresh[1:]), "start")
