"""The whole walk's speed: compiled and Python, beside the single-phase compiled loop and MuJoCo's bare step.

Run as ``python benchmarks/bench_walk.py [--quick] [--cli]``.

What is measured
----------------
The walk users run (``sagittal walk``): the default configuration — the heel-strike gait on the
rolling soles, the honest contact plant, the scheduled controller with its time-varying single
supports, impact window, landing extension and support limit — and the paper's scenario (10 %
heavier controller model, the arms unmodelled in its design, 5 ms delay, 0.1° noise), 10 cycles
(9.87 s) at 1 kHz, one core:

* **compiled walk**: :func:`~sagittal.sim.compiled_walk.simulate_compiled_walk` on the
  configuration's parts (the controller's tables read, the loop, the record), and its loop alone
  (:func:`~sagittal.sim.compiled_walk.walk_loop`);
* **its parts**, each alone in a compiled loop along the walk's own recorded states: the contact
  plant's step (:func:`~sagittal.sim.contact_plant.contact_step_into`) and the controller's step
  (:func:`~sagittal.sim.compiled_controller.controller_step_into`);
* **Python walk**: :func:`~sagittal.sim.walk.simulate_walk` on the same parts (the reference);
* **set-up**: :func:`~sagittal.sim.walk_setup.walk_parts` (desired motion, nominal torques, gain
  schedule), and :func:`~sagittal.sim.walk_setup.run_walk` in all (set-up, walk, metrics);
  with ``--cli`` also ``sagittal walk`` in a fresh process, warm (run folder, figures, GIF).

Beside them, in the same run (``bench_closed_loop.py``'s set-up): the single-phase compiled
closed loop (the full model on its flat right foot, two scheduled channels, semi-implicit Euler)
and MuJoCo's bare ``mj_step`` on the exported full body (free-floating, no contacts; the C loop
of ``mujoco.rollout``). Each figure is the best of several repeats, as a multiple of real time
and in µs per step; numba compilation is excluded (a warm-up run first). The issue-17 targets are
printed with PASS/FAIL. A report, not a test: the script always exits 0.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

import numba as nb
import numpy as np
from _timing import best_time, machine_line
from bench_closed_loop import Setup, _loop_runner, _mujoco_runner

from sagittal._numba_bundle import bundle
from sagittal.sim.compiled_controller import (
    MotionTables,
    configuration_code,
    controller_state,
    controller_step_into,
    controller_tables,
)
from sagittal.sim.compiled_walk import (
    LoopArrays,
    Samples,
    _noise,
    _plant_step,
    _walk_arrays,
    simulate_compiled_walk,
    walk_loop,
)
from sagittal.sim.contact_plant import new_contact_work
from sagittal.sim.integrator import SEMI_IMPLICIT_EULER
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, WalkParts, run_walk, simulate_python_walk, walk_parts
from tests.support.compiled_loop import full_loop

#: (repeats of the compiled timings, of the Python walk's).
MODES = {"full": (7, 3), "quick": (3, 1)}
SCENARIOS = {"default": {}, "undisturbed": {"disturbances": "none"}}  # the default: the paper's scenario
TARGET_REAL_TIME, TARGET_CLI_S = 500.0, 3.0
#: The compiled walk's row (repeated on the same parts: its tables read once per controller).
_COMPILED = "compiled walk (simulate_compiled_walk: loop, record; tables once per controller)"


def _python_walk(parts: WalkParts, config: WalkConfig) -> WalkRecord:
    """The Python walk of ``parts`` (the controller reset first: its state is the walk's)."""
    reset = getattr(parts.controller, "reset", None)
    if reset is not None:
        reset()
    return simulate_python_walk(parts, config.mu_rad_s, config.controller)


def _loop_alone(parts: WalkParts) -> Callable[[], None]:
    """:func:`walk_loop` alone, its arguments made once (a fresh controller state each run)."""
    sc = parts.scenario
    n = round(sc.duration_s / sc.dt_s)
    tables = bundle(controller_tables(parts.controller))  # type: ignore[arg-type]
    motion = bundle(MotionTables.of(parts.truth.cycle))
    walk = _walk_arrays(parts, _noise(parts, n), n)
    arrays = bundle(walk)
    out, events = bundle(Samples.empty(n + 1)), np.zeros((4 * (n + 1), 3))
    delay = round(sc.sensor_delay_s / sc.dt_s)

    def run() -> None:
        walk_loop(tables, bundle(controller_state(delay)), motion, arrays, bundle(LoopArrays.of(walk)), out,
                  events)

    return run


@nb.njit(cache=True)
def _plants(arrays, q, v, tau):  # type: ignore[no-untyped-def]
    """The contact plant's step from each recorded state under its recorded torque (in one workspace,
    as the walk's loop steps it)."""
    work = new_contact_work()
    q1, v1, read = np.empty(q.shape[1]), np.empty(q.shape[1]), np.empty((2, 4))
    for k in range(q.shape[0] - 1):
        _plant_step(arrays, work, q[k], v[k], tau[k], False, q1, v1, read)


@nb.njit(cache=True)
def _controllers(tables, state, t, q, v, codes, pads):  # type: ignore[no-untyped-def]
    """The controller's step at each recorded state, configuration and pad reading (into one pair
    of torque arrays, as the walk's loop calls it)."""
    tau, tau_nom = np.empty(tables.tau.shape[1]), np.empty(tables.tau.shape[1])
    for k in range(t.size):
        controller_step_into(tables, state, t[k], q[k], v[k], codes[k], pads[k], tau, tau_nom)


def _codes(record: WalkRecord, first: int) -> np.ndarray:
    """The switch's configuration code at each sample (from the record's phase events)."""
    codes, code = np.empty(len(record.time_s), dtype=np.int64), first
    switches = iter(e for e in record.events if e.kind == "phase")
    upcoming = next(switches, None)
    for k, t in enumerate(record.time_s):
        while upcoming is not None and upcoming.time_s <= t + 1e-12:
            code, upcoming = configuration_code(upcoming.detail), next(switches, None)
        codes[k] = code
    return codes


def _parts_alone(parts: WalkParts, record: WalkRecord) -> tuple[Callable[[], None], Callable[[], None]]:
    """The plant's and the controller's steps, each alone in a compiled loop along ``record``."""
    n = len(record.time_s) - 1
    arrays = _walk_arrays(parts, _noise(parts, n), n)
    q, v = np.ascontiguousarray(record.q.T), np.ascontiguousarray(record.v.T)
    tau = np.ascontiguousarray(record.tau_Nm.T)
    pads = np.ascontiguousarray(np.moveaxis(record.foot_forces_N[:, :2], -1, 0))
    tables = bundle(controller_tables(parts.controller))  # type: ignore[arg-type]
    codes = _codes(record, arrays.configuration)
    delay = round(parts.scenario.sensor_delay_s / parts.scenario.dt_s)
    walk = bundle(arrays)

    def plant() -> None:
        _plants(walk, q, v, tau)

    def controller() -> None:
        _controllers(tables, bundle(controller_state(delay)), record.time_s, q, v, codes, pads)

    return plant, controller


def _cli_seconds() -> float:
    """``sagittal walk`` on defaults in a fresh process, warm (one untimed run first) [s]."""
    with tempfile.TemporaryDirectory() as folder:
        command = [sys.executable, "-m", "sagittal.cli", "walk", "-o", os.path.join(folder, "walk")]
        subprocess.run(command, check=True, capture_output=True)
        t0 = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        return time.perf_counter() - t0


def _walk_rows(name: str, settings: dict, repeats: int, python_repeats: int
               ) -> tuple[list[tuple[str, float, int]], dict[str, float]]:
    """(label, wall [s], steps) rows of one configuration's walk, and its key timings."""
    config = WalkConfig(**settings)
    t0 = time.perf_counter()
    parts = walk_parts(config)
    setup_s = time.perf_counter() - t0
    steps = round(parts.scenario.duration_s / parts.scenario.dt_s)
    record = simulate_compiled_walk(parts, config.mu_rad_s)
    compiled = best_time(lambda: simulate_compiled_walk(parts, config.mu_rad_s), repeats)
    plant, controller = _parts_alone(parts, record)
    times = {"compiled": compiled, "loop": best_time(_loop_alone(parts), repeats),
             "plant": best_time(plant, repeats), "controller": best_time(controller, repeats),
             "python": best_time(lambda: _python_walk(parts, config), python_repeats), "setup": setup_s,
             "run_walk": best_time(lambda: run_walk(config), 1)}
    print(f"{name}: {record.status}, {len(record.time_s)} samples, {config.engine} engine; set-up "
          f"(walk_parts) {setup_s:.2f} s, run_walk in all {times['run_walk']:.2f} s")
    rows = [(f"{name}: {_COMPILED}", compiled, steps),
            (f"{name}: compiled walk's loop alone (walk_loop)", times["loop"], steps),
            (f"{name}:   its contact plant step alone (contact_step_into)", times["plant"], steps),
            (f"{name}:   its controller step alone (controller_step_into)", times["controller"], steps),
            (f"{name}: Python walk (simulate_walk, the reference)", times["python"], steps)]
    return rows, times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--cli", action="store_true",
                        help="also time `sagittal walk` warm in a fresh process")
    args = parser.parse_args(argv)
    repeats, python_repeats = MODES["quick" if args.quick else "full"]
    t_start = time.perf_counter()
    print("sagittal walk: compiled vs Python, beside the single-phase compiled loop and MuJoCo's bare step, "
          "dt = 1 ms")
    print(machine_line())
    print("load average (1, 5, 15 min): {:.2f} {:.2f} {:.2f} (a busy machine slows every row alike)".format(
        *os.getloadavg()))
    rows: list[tuple[str, float, int]] = []
    timings: dict[str, dict[str, float]] = {}
    for name, settings in SCENARIOS.items():
        found, timings[name] = _walk_rows(name, settings, repeats, python_repeats)
        rows += found
    setup = Setup()
    phases = 30
    run, fell = _loop_runner(full_loop, setup.full_args(SEMI_IMPLICIT_EULER, 0), phases)
    label = "single-phase compiled closed loop, full model, flat right foot, SIE"
    rows.append((label + (" (FELL)" if fell else ""), best_time(run, repeats), phases * setup.n))
    mujoco_steps = phases * setup.n
    q0 = setup.desired.q[:, 0]  # type: ignore[attr-defined]
    rows.append(("MuJoCo bare mj_step, exported full body (rollout, C loop)",
                 best_time(_mujoco_runner(setup.full, q0, mujoco_steps), repeats), mujoco_steps))
    print(f"\n{'':<78} {'× real time':>12} {'µs/step':>9}")
    speed = {}
    for label, wall, steps in rows:
        speed[label] = steps * 1e-3 / wall
        print(f"{label:<78} {speed[label]:>12,.1f} {wall / steps * 1e6:>9.2f}")
    _ratios(rows, speed, timings, args.cli)
    print(f"total runtime: {time.perf_counter() - t_start:.1f} s (a report, not a test: exit status 0)")
    return 0


def _ratios(rows: list[tuple[str, float, int]], speed: dict[str, float],
            timings: dict[str, dict[str, float]], cli: bool) -> None:
    """The ratios and the issue-17 targets."""
    single, mujoco = speed[rows[-2][0]], speed[rows[-1][0]]
    print("\nratios (real-time factors):")
    for name in SCENARIOS:
        compiled = speed[f"{name}: {_COMPILED}"]
        python = speed[f"{name}: Python walk (simulate_walk, the reference)"]
        print(f"  {name}: compiled / Python walk {compiled / python:6.1f}×; compiled walk / single-phase "
              f"loop {compiled / single:5.2f}; compiled walk / MuJoCo bare step {compiled / mujoco:5.2f}")
    print("\nissue 17 targets (one core; the default walk):")
    compiled = speed[f"default: {_COMPILED}"]
    verdict = "PASS" if compiled >= TARGET_REAL_TIME else "FAIL"
    print(f"  {verdict}: the compiled walk ≥ {TARGET_REAL_TIME:g}× real time including events: "
          f"{compiled:,.1f}")
    plant = speed["default:   its contact plant step alone (contact_step_into)"]
    print(f"    (the contact plant's step alone runs at {plant:,.0f}× real time: the ceiling of any walk "
          "on it)")
    run_all = timings["default"]["run_walk"]
    verdict = "PASS" if run_all <= TARGET_CLI_S else "FAIL"
    print(f"  {verdict}: run_walk(WalkConfig()) warm ≤ {TARGET_CLI_S:g} s in all (set-up "
          f"{timings['default']['setup']:.2f} s): {run_all:.2f} s")
    if cli:
        seconds = _cli_seconds()
        verdict = "PASS" if seconds <= TARGET_CLI_S else "FAIL"
        print(f"  {verdict}: `sagittal walk` warm ≤ {TARGET_CLI_S:g} s wall in all (a fresh process: "
              f"imports, set-up, walk, run folder with figures and GIF): {seconds:.2f} s")


if __name__ == "__main__":
    sys.exit(main())
