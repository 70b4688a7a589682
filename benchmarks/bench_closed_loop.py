"""Closed-loop simulation speed (controller at 1 kHz) against MuJoCo's bare mj_step, same body, same run.

Run as ``python benchmarks/bench_closed_loop.py [--quick]``.

What is measured
----------------
The issue-5 benchmark: the whole closed loop — measurement (delay ring buffer), the paper's
gain-scheduled controller (:class:`~tests.support.single_phase.ScheduledController`: nominal
torques plus two scheduled LQR channels with integral action, stance leg and swing leg) and the
plant — compiled into one numba loop (:mod:`tests.support.compiled_loop`), dt = 1 ms, one core:

* **reduced model**: the 5-DOF model with its pinned stance ankle (no contact to solve), the
  per-leg scheme designed on it (:func:`~tests.support.compiled_loop.reduced_single_support_channels`:
  stance leg τ1, τ2, τ4; swing leg τ5, τ6), along the reduced angles of the built-in gait's right
  single support (0.13 … 0.47 s, 340 steps);
* **full model**: the 13-DOF model standing on its flat right foot (the pinned single support of
  ``tests/control/test_tracking.py``: KKT solve with Baumgarte every step, foot forces, centres
  of pressure and contact checks recorded), the two channels of
  :func:`~sagittal.control.tracking.single_support_channels`.

Both are run with semi-implicit Euler (MuJoCo's own scheme; the headline rows, against which
the targets are checked) and RK4, without delay and with the paper's 5 ms sensor delay
compensated by the controller's predictor. Against them, in the same run: MuJoCo's bare
``mj_step`` on ``mjcf_string(model)`` of the same bodies (reduced: the 5-joint chain on a fixed
base; full: the free-floating chain, no contacts), semi-implicit Euler at 1 ms, stepped by
``mujoco.rollout`` (a C loop, no Python per step, as ``bench_plant.py``), and, for scale, the
Python closed loop :func:`~tests.support.single_phase.run_phase` of the full model.

Each figure is the best of several repeats of a batch of back-to-back runs of the 340-step phase
(or as many MuJoCo steps), as a multiple of real time (simulated time / wall time) and in µs per
step. Numba compilation is excluded (a warm-up run first). A report, not a test: the script
always exits 0.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
from _timing import best_time, machine_line
from mujoco import rollout

import sagittal as sg
from sagittal.control.tracking import reduced_angle_map, single_support_channels
from sagittal.model.export import exported_coordinates, mjcf_string
from sagittal.sim.compiled_contact import contact_arrays
from sagittal.sim.integrator import DEFAULT_STABILISATION, RK4, SEMI_IMPLICIT_EULER, simulate

# The single-phase loops are test support (no product path runs one phase alone): the
# repository on the path.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tests.support.compiled_loop import (
    full_loop,
    reduced_loop,
    reduced_single_support_channels,
    stack_controller,
)
from tests.support.pinned_stance import pinned_stance_run
from tests.support.single_phase import PhaseScenario, ScheduledController, run_phase

DT = 1e-3
#: (phases per timed batch, repeats).
MODES = {"full": (30, 7), "quick": (6, 3)}
TARGET_REDUCED, TARGET_FULL, TARGET_VS_MUJOCO = 1000.0, 100.0, 2.0
METHODS = {"semi-implicit Euler": SEMI_IMPLICIT_EULER, "RK4": RK4}
FALL_TRUNK, FALL_HIP = np.radians(30.0), 0.4


def _desired(model: sg.FullModel) -> tuple[object, np.ndarray]:
    """The pinned-stance desired motion at the steps and its torques held over the steps."""
    return pinned_stance_run(model, DT)


class Setup:
    """Both models' closed loops, ready to call (compiled loop arguments prepared once)."""

    def __init__(self) -> None:
        body = sg.presets.winter_subject()
        self.full = sg.FullModel(body)
        self.reduced = sg.ReducedModel(body, stance="right")
        desired, tau = _desired(self.full)
        self.desired, self.tau = desired, tau
        self.n = len(desired) - 1  # type: ignore[arg-type]
        q, qd, qdd = desired.q, desired.qd, desired.qdd  # type: ignore[attr-defined]
        self.full_channels = single_support_channels(self.full, q, qd, qdd, tau)
        Phi = reduced_angle_map(self.full, "right")
        self.phi, self.phid, phidd = (np.ascontiguousarray(Phi @ x) for x in (q, qd, qdd))
        self.tau_red = np.column_stack([
            self.reduced.inverse_dynamics(self.phi[:, i].copy(), self.phid[:, i].copy(), phidd[:, i].copy())
            for i in range(self.phi.shape[1])])
        self.reduced_channels = reduced_single_support_channels(self.reduced, self.phi, self.phid,
                                                                self.tau_red)
        self.contact = contact_arrays(self.full, [desired.contact])  # type: ignore[attr-defined]

    def full_args(self, method: int, delay: int) -> tuple[object, ...]:
        arrays = stack_controller(ScheduledController(self.tau, self.full_channels, DT, delay_steps=delay))
        c = self.contact
        empty = np.zeros((0, 13))
        q0 = np.ascontiguousarray(self.desired.q[:, 0])  # type: ignore[attr-defined]
        v0 = np.ascontiguousarray(self.desired.qd[:, 0])  # type: ignore[attr-defined]
        return (q0, v0, self.n, delay, empty, empty, *arrays.args(), c.kinds, c.references, c.friction,
                c.soles, self.full.parameter_vector, *DEFAULT_STABILISATION, method, FALL_TRUNK, FALL_HIP)

    def reduced_args(self, method: int, delay: int) -> tuple[object, ...]:
        controller = ScheduledController(self.tau_red, self.reduced_channels, DT, delay_steps=delay)
        arrays = stack_controller(controller)
        empty = np.zeros((0, 5))
        return (np.ascontiguousarray(self.phi[:, 0]), np.ascontiguousarray(self.phid[:, 0]), self.n, delay,
                empty, empty, *arrays.args(), self.reduced.parameter_vector, method, FALL_TRUNK, FALL_HIP)


def _loop_runner(loop: Callable[..., tuple[object, ...]], args: tuple[object, ...], phases: int
                 ) -> tuple[Callable[[], None], bool]:
    """A batch of ``phases`` runs, and whether one run fell."""
    fell = bool(loop(*args)[-1])

    def run() -> None:
        for _ in range(phases):
            loop(*args)

    return run, fell


def _mujoco_runner(model: sg.ReducedModel | sg.FullModel, q0: np.ndarray, n: int) -> Callable[[], None]:
    mj = mujoco.MjModel.from_xml_string(mjcf_string(model))
    mj.opt.timestep = DT
    data = mujoco.MjData(mj)
    data.qpos[:] = exported_coordinates(model, q0)[0]
    mujoco.mj_forward(mj, data)
    kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(mj, kind))
    mujoco.mj_getState(mj, data, state, kind)
    initial = state[None, :]

    def run() -> None:
        rollout.rollout(mj, data, initial, nstep=n)

    return run


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer runs and repeats")
    args = parser.parse_args(argv)
    phases, repeats = MODES["quick" if args.quick else "full"]
    t_start = time.perf_counter()
    setup = Setup()
    n = setup.n
    steps = phases * n
    simulated = steps * DT
    print("sagittal compiled closed loop (scheduled controller at 1 kHz + plant) vs MuJoCo mj_step, "
          "dt = 1 ms")
    print(machine_line())
    print(f"mujoco {mujoco.__version__}; {phases} × {n} steps ({simulated:g} s simulated) per timing, "
          f"best of {repeats}; set-up {time.perf_counter() - t_start:.1f} s")
    print("scenario: winter_subject, built-in gait's right single support 0.13 … 0.47 s; controller = plant "
          "model; two scheduled channels (stance leg, swing leg)")

    rows: list[tuple[str, float, str]] = []
    for model_name, loop, make in (("reduced", reduced_loop, setup.reduced_args),
                                   ("full", full_loop, setup.full_args)):
        for method_name, method in METHODS.items():
            for delay in (0, 5):
                label = (f"sagittal {model_name} closed loop, {method_name}"
                         + (", 5 ms delay + predictor" if delay else ""))
                run, fell = _loop_runner(loop, make(method, delay), phases)
                rows.append((label, best_time(run, repeats), "FALLEN" if fell else ""))
    c, zero = setup.contact, np.zeros(10)
    plant_args = (np.ascontiguousarray(setup.desired.q[:, 0]),  # type: ignore[attr-defined]
                  np.ascontiguousarray(setup.desired.qd[:, 0]),  # type: ignore[attr-defined]
                  np.ascontiguousarray(setup.tau.T), c.kinds, c.references, c.friction, c.soles,
                  setup.full.parameter_vector, DT, n, *DEFAULT_STABILISATION, SEMI_IMPLICIT_EULER, zero, zero)

    def plant_alone() -> None:
        for _ in range(phases):
            simulate(*plant_args)

    rows.append(("sagittal full plant alone (integrator.simulate, nominal τ), SIE",
                 best_time(plant_alone, repeats), "open loop"))
    for model_name, model, q0 in (("reduced", setup.reduced, setup.phi[:, 0]),
                                  ("full", setup.full, setup.desired.q[:, 0])):  # type: ignore[attr-defined]
        rows.append((f"MuJoCo bare mj_step, {model_name} body (rollout, C loop)",
                     best_time(_mujoco_runner(model, q0, steps), repeats), ""))

    def python_loop() -> None:
        ctrl = ScheduledController(setup.tau, setup.full_channels, DT)
        run_phase(setup.full, ctrl, setup.desired.q[:, 0], setup.desired.qd[:, 0],  # type: ignore[attr-defined]
                  [setup.desired.contact], n, PhaseScenario(method="semi_implicit_euler"))  # type: ignore[attr-defined]

    python_wall = best_time(python_loop, max(1, repeats // 2))
    print(f"\n{'':<72} {'× real time':>12} {'µs/step':>9}")
    for label, wall, note in rows:
        print(f"{label:<72} {simulated / wall:>12,.0f} {wall / steps * 1e6:>9.2f}  {note}")
    print(f"{'Python closed loop run_phase + ScheduledController, full, SIE':<72} "
          f"{n * DT / python_wall:>12,.1f} {python_wall / n * 1e6:>9.2f}")

    times = {label: wall for label, wall, _ in rows}
    red = times["sagittal reduced closed loop, semi-implicit Euler"]
    full = times["sagittal full closed loop, semi-implicit Euler"]
    red_d = times["sagittal reduced closed loop, semi-implicit Euler, 5 ms delay + predictor"]
    full_d = times["sagittal full closed loop, semi-implicit Euler, 5 ms delay + predictor"]
    mj_red = times["MuJoCo bare mj_step, reduced body (rollout, C loop)"]
    mj_full = times["MuJoCo bare mj_step, full body (rollout, C loop)"]
    print("\nratios (MuJoCo bare step time / sagittal closed-loop time; > 1: the closed loop is faster):")
    print(f"  reduced closed loop vs MuJoCo bare reduced body:            {mj_red / red:5.2f}×")
    print(f"  full closed loop vs MuJoCo bare full body:                  {mj_full / full:5.2f}×")
    print(f"  full closed loop, 5 ms delay + predictor, vs MuJoCo bare:   {mj_full / full_d:5.2f}×")
    speedup = python_wall / n / (full / steps)
    print(f"  Python closed loop / compiled (full, SIE):                  {speedup:5.0f}×")

    print("\nissue 5 targets (closed loop, controller at 1 kHz, one core; semi-implicit Euler, no delay):")
    checks = [
        (f"reduced model ≥ {TARGET_REDUCED:g}× real time", simulated / red, TARGET_REDUCED),
        (f"full model ≥ {TARGET_FULL:g}× real time", simulated / full, TARGET_FULL),
        (f"full closed loop ≥ {TARGET_VS_MUJOCO:g}× as fast as MuJoCo's bare step", mj_full / full,
         TARGET_VS_MUJOCO),
    ]
    informative = [
        (f"reduced model, 5 ms delay + predictor ≥ {TARGET_REDUCED:g}× real time", simulated / red_d,
         TARGET_REDUCED),
        (f"full model, 5 ms delay + predictor ≥ {TARGET_FULL:g}× real time", simulated / full_d, TARGET_FULL),
        (f"full closed loop, 5 ms delay + predictor, ≥ {TARGET_VS_MUJOCO:g}× MuJoCo's bare step",
         mj_full / full_d, TARGET_VS_MUJOCO),
    ]
    for text, value, target in checks:
        print(f"  {_verdict(value >= target)}: {text}: {value:,.2f}")
    print("  with the paper scenario's 5 ms sensor delay (predictor on; same targets, for information):")
    for text, value, target in informative:
        print(f"    {_verdict(value >= target)}: {text}: {value:,.2f}")
    plant = times["sagittal full plant alone (integrator.simulate, nominal τ), SIE"]
    print(f"  the full plant step alone is {mj_full / plant:.2f}× MuJoCo's bare step "
          f"({plant / steps * 1e6:.2f} µs/step, its KKT step with the records); the controller and "
          f"measurement add {(full - plant) / steps * 1e6:.2f} µs/step ({(full_d - plant) / steps * 1e6:.2f} "
          "with the predictor)")
    print(f"total runtime: {time.perf_counter() - t_start:.1f} s (a report, not a test: exit status 0)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
