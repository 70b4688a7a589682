"""Speed of the compiled contact-constrained plant (sagittal.sim) against MuJoCo's mj_step.

Run as ``python benchmarks/bench_plant.py [--quick]``.

What is measured
----------------
The full model of the Winter subject standing on its right foot (single flat stance, the
pose of ``tests.support.standing_on_right_foot``), constant joint torques (the static holding
torques from constrained inverse dynamics) and passive joint springs that keep the posture,
dt = 1 ms, integrated by the compiled loop
:func:`sagittal.sim.integrator.simulate` (no Python per step; it records q, q̇, foot forces,
centres of pressure and the unilateral-contact flags every step) with semi-implicit Euler (the
default, one KKT solve per step) and with RK4 (four). Against it, in the same run and on the
same core: MuJoCo's bare ``mj_step`` on ``mjcf_string(model)`` (the same bodies; no contacts or
constraints are exported, so it is the free-floating chain, semi-implicit Euler, 1 ms), stepped
by ``mujoco.rollout`` (a C loop, no Python per step) and by a Python loop of ``mj_step``; and,
for a like-for-like stance, MuJoCo with the right foot welded to the world (an ``<equality>``
weld added to the exported MJCF; soft constraint, its default solver).

Each figure is the best of several repeats of n steps, as a multiple of real time
(simulated time / wall time) and in µs per step. Numba compilation is excluded (one warm-up
run). A report, not a test: the script always exits 0.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import replace

import mujoco
import numpy as np
from _timing import best_time, machine_line
from mujoco import rollout

import sagittal as sg
from sagittal.model.contact import FootContact, constrained_inverse_dynamics, constraint_residual
from sagittal.model.export import mjcf_string
from sagittal.params import JointFriction
from sagittal.sim.compiled_contact import contact_arrays
from sagittal.sim.integrator import DEFAULT_STABILISATION, RK4, SEMI_IMPLICIT_EULER, simulate

DT = 1e-3
#: Passive joint springs [N·m/rad] (FullJoint order) that hold the posture, so that the stance
#: stays near the pose over the run instead of falling (constant torques alone cannot balance).
SPRINGS = np.array([1000.0, 1000.0, 1000.0, 60.0, 30.0, 3.0, 30.0, 10.0, 30.0, 10.0])
MODES = {"full": (10_000, 7), "quick": (2_000, 3)}


def _stance(model: sg.FullModel) -> tuple[np.ndarray, list[FootContact]]:
    body = model.body
    assert body is not None
    q = np.zeros(13)
    q[6:9] = [0.15, -0.3, 0.15]
    q[9:13] = [0.1, 0.2, -0.1, 0.2]
    leg = body.right_leg
    q[1] = leg.thigh.length_m + leg.shank.length_m + leg.foot.ankle_height_m
    return q, [FootContact.at(model, q, "right", "flat")]


def sagittal_runner(model: sg.FullModel, method: int, n: int) -> tuple[Callable[[], None], float]:
    """A closure running n steps, and the final constraint residual of one run [m, rad]."""
    q0, contacts = _stance(model)
    zero = np.zeros(13)
    tau = constrained_inverse_dynamics(model, q0, zero, zero, contacts).tau
    a = contact_arrays(model, contacts)
    args = (q0, zero, np.ascontiguousarray(tau[None, :]), a.kinds, a.references, a.friction, a.soles,
            model.parameter_vector, DT, n, *DEFAULT_STABILISATION, method, SPRINGS, q0[3:].copy())
    Q = simulate(*args)[0]
    drift = float(np.max(np.abs(constraint_residual(model, Q[-1], contacts))))

    def run() -> None:
        simulate(*args)

    return run, drift


def mujoco_runners(model: sg.FullModel, n: int, weld: bool) -> dict[str, Callable[[], None]]:
    xml = mjcf_string(model)
    if weld:
        xml = xml.replace("</worldbody>", '</worldbody>\n  <equality><weld body1="r_foot"/></equality>')
    mj = mujoco.MjModel.from_xml_string(xml)
    mj.opt.timestep = DT
    data = mujoco.MjData(mj)
    q0, _ = _stance(model)
    data.qpos[:] = q0  # the full model's exported coordinates are sagittal's (T = I)
    mujoco.mj_forward(mj, data)
    kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(mj, kind))
    mujoco.mj_getState(mj, data, state, kind)
    initial = state[None, :]

    def c_loop() -> None:
        rollout.rollout(mj, data, initial, nstep=n)

    def python_loop() -> None:
        mujoco.mj_setState(mj, data, state, kind)
        step = mujoco.mj_step
        for _ in range(n):
            step(mj, data)

    return {"rollout (C loop)": c_loop, "Python loop of mj_step": python_loop}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    args = parser.parse_args(argv)
    n, repeats = MODES["quick" if args.quick else "full"]
    print("sagittal compiled plant vs MuJoCo mj_step, single flat stance, dt = 1 ms")
    print(machine_line())
    print(f"mujoco {mujoco.__version__}; {n:,} steps ({n * DT:g} s simulated), best of {repeats}")
    # Friction kept (MuJoCo applies the same joint damping as passive forces).
    model = sg.FullModel(replace(sg.presets.winter_subject(), friction=JointFriction(0.1, 0.1, 0.1,
                                                                                        0.05, 0.05)))
    simulated = n * DT
    rows: list[tuple[str, float]] = []
    drifts = {}
    for label, method in (("sagittal semi-implicit Euler (default)", SEMI_IMPLICIT_EULER),
                          ("sagittal RK4", RK4)):
        run, drifts[label] = sagittal_runner(model, method, n)
        rows.append((label, best_time(run, repeats)))
    for welded in (False, True):
        for label, run in mujoco_runners(model, n, welded).items():
            name = f"MuJoCo {'weld-stance' if welded else 'bare'} {label}"
            rows.append((name, best_time(run, repeats)))
    print(f"\n{'':<50} {'× real time':>12} {'µs/step':>9}")
    for label, wall in rows:
        print(f"{label:<50} {simulated / wall:>12,.0f} {wall / n * 1e6:>9.2f}")
    times = dict(rows)
    ours = times["sagittal semi-implicit Euler (default)"]
    bare = times["MuJoCo bare rollout (C loop)"]
    weld = times["MuJoCo weld-stance rollout (C loop)"]
    print(f"\nratio sagittal (semi-implicit Euler) / MuJoCo bare mj_step (rollout): "
          f"{bare / ours:.2f}× as fast")
    print(f"ratio sagittal (semi-implicit Euler) / MuJoCo weld-stance (rollout):   "
          f"{weld / ours:.2f}× as fast")
    print(f"ratio sagittal (RK4) / MuJoCo bare mj_step (rollout):                   "
          f"{bare / times['sagittal RK4']:.2f}× as fast")
    for label, d in drifts.items():
        print(f"constraint residual after {simulated:g} s ({label}): {d:.1e} m or rad")
    print("issue 5 targets (closed loop, controller at 1 kHz, full model): ≥ 100× real time and ≥ 2× "
          "MuJoCo's bare step; this is the plant alone (the controller adds its cost).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
