"""Speed of the honest contact plant (sagittal.sim.contact_plant) against MuJoCo with contacts.

Run as ``python benchmarks/bench_contact_plant.py [--quick]``.

What is measured
----------------
Winter's subject standing on both feet, its posture held by a PD on the ten joints
(τ = −Kp (q − q₀) − Kd q̇), dt = 1 ms, for flat soles (heel and toe corners: four contact points)
and for the two-arc rolling soles (two points):

* sagittal, compiled loop: the PD and :func:`~sagittal.sim.contact_plant.contact_step_into` in
  one numba loop (no Python per step, its workspace made once): one Stewart–Trinkle LCP per
  step, solved by Lemke;
* sagittal, Python loop: :meth:`ContactPlant.step` with the PD in Python (what a user's script
  pays);
* MuJoCo, Python loop: ``mj_step`` on the exported body with the same soles
  (``ExportedContact``), the same PD in Python through ``qfrc_applied``; with its default
  pyramidal cone and with the elliptic cone and no-slip iterations the cross-check tests use
  (tests/sim/test_contact_plant_mujoco.py) — both soft contact, its default solver;
* MuJoCo's bare ``mj_step`` (``mujoco.rollout``: a C loop, no Python per step) with the
  contacts, without the PD.

Each figure is the best of several repeats of n steps, in µs per step and as a multiple of real
time; ratios against MuJoCo's Python loop and its bare step are printed beside them. Numba
compilation is excluded (one warm-up run). A report, not a test: the script always exits 0.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

import mujoco
import numba as nb
import numpy as np
from _timing import best_time, machine_line
from mujoco import rollout

import sagittal as sg
from sagittal.inverse.gait_initiation import standing_pose
from sagittal.model.export import ExportedContact, mjcf_string
from sagittal.model.kernels import full as kernels
from sagittal.sim.contact_plant import ContactPlant, FloorContact, contact_step_into, new_contact_work

DT = 1e-3
KP, KD = 3000.0, 5.0
MODES = {"full": (5_000, 5), "quick": (1_000, 3)}
_D = np.ascontiguousarray(np.asarray(kernels.TORQUE_DISTRIBUTION))


@nb.njit(cache=True)
def _held(q0, v0, n, shapes, soles, friction, p, dt, kp, kd):
    """n steps of the plant under the posture PD; returns the final state."""
    q, v, q1, v1, forces = q0.copy(), v0.copy(), np.empty(13), np.empty(13), np.empty((2, 4))
    tau = np.empty(10)
    zero = np.zeros(13)
    work = new_contact_work()  # made once, as in the walk
    for _ in range(n):
        for j in range(10):
            tau[j] = -kp * (q[3 + j] - q0[3 + j]) - kd * v[3 + j]
        status, _ = contact_step_into(q, v, tau, zero, shapes, soles, friction, 0.0, p, dt, 20.0, work,
                                      q1, v1, forces)
        if status != 0:
            break
        q, q1, v, v1 = q1, q, v1, v
    return q, v


def sagittal_runners(model: sg.FullModel, sole: str, n: int) -> dict[str, Callable[[], None]]:
    plant = ContactPlant(model, FloorContact(sole=sole), dt=DT)  # type: ignore[arg-type]
    assert model.body is not None
    q0 = standing_pose(model.body, 0.0, 0.1)
    args = (q0, np.zeros(13), n, plant._shapes, plant._soles, plant._friction, model.parameter_vector,
            DT, KP, KD)

    def compiled() -> None:
        _held(*args)

    def python() -> None:
        q, v = q0.copy(), np.zeros(13)
        for _ in range(n):
            s = plant.step(q, v, -KP * (q[3:] - q0[3:]) - KD * v[3:])
            q, v = s.q, s.v

    return {"sagittal, compiled loop": compiled, "sagittal, Python loop": python}


def mujoco_runners(model: sg.FullModel, sole: str, n: int) -> dict[str, Callable[[], None]]:
    assert model.body is not None
    q0 = standing_pose(model.body, 0.0, 0.1)
    out: dict[str, Callable[[], None]] = {}
    for name, elliptic in (("MuJoCo, Python loop (pyramidal)", False),
                           ("MuJoCo, Python loop (elliptic, no-slip)", True)):
        m = mujoco.MjModel.from_xml_string(mjcf_string(model, ExportedContact(soles=(sole, sole))))
        m.opt.timestep = DT
        if elliptic:
            m.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
            m.opt.noslip_iterations = 30
        d = mujoco.MjData(m)

        def loop(m: mujoco.MjModel = m, d: mujoco.MjData = d) -> None:
            d.qpos[:], d.qvel[:] = q0, 0.0
            for _ in range(n):
                d.qfrc_applied[:] = _D @ (-KP * (d.qpos[3:] - q0[3:]) - KD * d.qvel[3:])
                mujoco.mj_step(m, d)

        out[name] = loop
    m = mujoco.MjModel.from_xml_string(mjcf_string(model, ExportedContact(soles=(sole, sole))))
    m.opt.timestep = DT
    d = mujoco.MjData(m)
    state = np.zeros((1, mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    d.qpos[:] = q0
    mujoco.mj_getState(m, d, state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)

    def bare() -> None:
        rollout.rollout(m, d, state, nstep=n)

    out["MuJoCo, bare mj_step (rollout)"] = bare
    return out


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    args = parser.parse_args(argv)
    n, repeats = MODES["quick" if args.quick else "full"]
    model = sg.FullModel(sg.presets.winter_subject())
    print(machine_line())
    print(f"standing, posture PD, dt = {DT * 1e3:g} ms, best of {repeats} × {n} steps")
    for sole in ("flat", "rolling"):
        runners = {**sagittal_runners(model, sole, n), **mujoco_runners(model, sole, n)}
        times = {name: best_time(run, repeats) / n for name, run in runners.items()}
        loop, bare = times["MuJoCo, Python loop (pyramidal)"], times["MuJoCo, bare mj_step (rollout)"]
        print(f"\n{sole} soles{'':28s}  µs/step   × real time   / MuJoCo loop   / MuJoCo bare")
        for name, t in times.items():
            print(f"  {name:40s} {t * 1e6:7.1f}   {DT / t:10.0f}   {t / loop:12.2f}   {t / bare:11.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
