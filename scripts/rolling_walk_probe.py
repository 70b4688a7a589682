"""Probe: the shipped synthesized gait on the honest contact plant, rolling soles (issue 16's ground).

``python scripts/rolling_walk_probe.py [cycles] [bandwidth_hz] [-v] [gait=FOLDER] [min_swing=S]
[min_double=S]`` prints three measurements (``-v``: item 3's configuration, forces and errors
every 20 ms). ``gait`` is a folder of ``sagittal synthesize`` (default the shipped gait), walked on
the soles it was made on; ``min_swing`` and ``min_double`` [s] debounce item 3's pad switch
(:class:`~sagittal.sim.support_switch.SupportSwitch`; default 0, none).

1. **Contact consistency of the gait at the acceleration level.** The collocation enforces the
   rolling contact's position and velocity rows at its points, not J q̈ + J̇ q̇ = 0; this is the
   largest contact-point acceleration the stored q̈ implies, per phase (0 for a gait a rigid
   rolling contact can follow).
2. **Open loop from mid single support** (0.15 s, 0.2 s of motion, no feedback, dt 0.5 ms) with
   the gait's own torques and with *consistent* torques: the stored q̈ projected onto the contact
   (q̈_c = q̈ − M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹(J q̈ + J̇ q̇), the least change in the M-norm) and the torques
   and forces of the constrained inverse dynamics closest to the gait's.
3. **The paper's scheduled LQR** (:class:`~sagittal.control.walk_controller.WalkController`,
   stance designed on the constrained model, sampled at 1 ms) along the gait with consistent
   torques, on :class:`~sagittal.sim.contact_plant.ContactPlant` (two-arc soles, μ = 0.8), from
   the gait's own state in right single support, the configuration switched on the feet's
   forces as the walk does (:class:`~sagittal.sim.support_switch.SupportSwitch`), a touching
   foot given the nominal torques (:class:`~sagittal.control.walk_controller.TouchSensing`,
   0.1 mm), no estimator filter: how long it walks and the largest error per quarter second.

The gains of 3 take about 20 s to design.
"""

from __future__ import annotations

import sys
import time

import numpy as np

import sagittal as sg
from sagittal.control.synthesized_table import GaitSampler, synthesized_cycle_table
from sagittal.control.walk_controller import TouchSensing, WalkController, walk_channels
from sagittal.conventions import Configuration, FloatArray, Side
from sagittal.model.contact import FootContact, constraint_drift, constraint_jacobian
from sagittal.sim.contact_plant import ContactPlant, FloorContact, simulate_contact
from sagittal.sim.support_switch import SupportSwitch
from sagittal.synthesis.gait_folder import default_gait, load_gait


def consistency(torques: GaitSampler) -> None:
    gait, model = torques.gait, torques.model
    worst: dict[str, float] = {}
    for i in range(gait.q.shape[1]):
        # The stored half stride starts at the right heel strike: right (and left) on the ground.
        q, v = gait.q[:, i], gait.v[:, i]
        contacts = [FootContact.at(model, q, s, "rolling")
                    for s in (("right",) if gait.phase[i] == "single" else ("right", "left"))]
        J, drift = constraint_jacobian(model, q, contacts), constraint_drift(model, q, v, contacts)
        implied = float(np.abs(J @ gait.a[:, i] + drift).max())
        worst[gait.phase[i]] = max(worst.get(gait.phase[i], 0.0), implied)
    print("1. contact-point acceleration implied by the gait's q̈ (0 if consistent): "
          + ", ".join(f"{k} support ≤ {v:.2f} m/s²" for k, v in worst.items()))


def open_loop(torques: GaitSampler, model: sg.FullModel) -> None:
    t0, duration, dt = 0.15, 0.2, 5e-4
    plant = ContactPlant(model, FloorContact(sole="rolling", friction_coefficient=0.8), dt=dt)
    q0, v0, _ = torques.gait.motion(t0)
    for name in ("gait's", "consistent"):
        def law(t: float, q: FloatArray, v: FloatArray, name: str = name) -> FloatArray:
            at = t + t0
            return (torques.gait_torques(at, torques.feet(at))[0] if name == "gait's"
                    else torques.consistent(at)[0])

        run = simulate_contact(plant, q0, v0, duration, law)
        error = [np.degrees(np.abs(run.q[round(x / dt), 2:] - torques.gait.motion(x + t0)[0][2:]).max())
                 for x in (0.05, 0.1, 0.2)]
        print(f"2. open loop, {name} torques: largest joint/trunk error at 0.05/0.1/0.2 s: "
              + " / ".join(f"{e:.2f}°" for e in error))


def closed_loop(torques: GaitSampler, model: sg.FullModel, cycles: float, bandwidth_hz: float,
                verbose: bool = False, min_swing_s: float = 0.0, min_double_s: float = 0.0) -> None:
    dt = 1e-3
    table = synthesized_cycle_table(model, torques.gait, dt)
    tic = time.perf_counter()
    channels = walk_channels(model, table.motion, table.torques.tau, sample_time_s=dt,
                             bandwidth_hz=bandwidth_hz, stance_design="constrained")
    print(f"3. gains designed in {time.perf_counter() - tic:.1f} s")
    controller = WalkController(table, channels, dt_s=dt, touch=TouchSensing(model, 1e-4))
    plant = ContactPlant(model, FloorContact(sole="rolling", friction_coefficient=0.8), dt=dt)
    weight = model.total_mass_kg * model.gravity_m_s2
    t = 0.25
    q, v, _ = torques.gait.motion(t)
    pads: FloatArray = np.zeros((2, 2))
    # The walk's pressure-pad switch (sagittal.sim.walk's thresholds).
    switch = SupportSwitch(Configuration.RIGHT_SUPPORT, 0.05 * weight, 0.02 * weight, 10,
                           round(min_swing_s / dt), round(min_double_s / dt))
    errors, status = [], "walked"
    for _ in range(int(cycles * table.motion.period_s / dt)):
        switch.update({Side.RIGHT: float(pads[0, 1]), Side.LEFT: float(pads[1, 1])})
        configuration = switch.configuration
        tau, _ = controller(t, q, v, configuration, pads)
        step = plant.step(q, v, tau)
        if not step.solved:
            status = f"plant: {step.status}"
            break
        q, v, pads, t = step.q, step.v, step.forces, t + dt
        errors.append(np.degrees(np.abs(q[2:9] - table.desired(t)[0][2:9])).max())
        if verbose and len(errors) % 20 == 0:
            nominal = table.motion.configuration(table.motion.position(t)[0]).value
            print(f"   {t:.3f} {configuration.value:21s} (gait {nominal:21s}) Fy {pads[:, 1].round(0)} "
                  f"error {np.degrees(q[2:9] - table.desired(t)[0][2:9]).round(2)}")
        if q[1] < 0.5 or errors[-1] > 45.0:
            status = "fell"
            break
    quarters = " ".join(f"{max(errors[i:i + 250]):.2f}" for i in range(0, len(errors), 250))
    print(f"   {status} after {len(errors) * dt:.3f} s of {cycles * table.motion.period_s:.3f} s; "
          f"largest trunk/leg error per 0.25 s [°]: {quarters}")


def main(argv: list[str]) -> int:
    options = dict(a.split("=", 1) for a in argv if "=" in a)
    numbers = [a for a in argv if a != "-v" and "=" not in a]
    cycles = float(numbers[0]) if numbers else 3.0
    bandwidth_hz = float(numbers[1]) if len(numbers) > 1 else 12.0
    gait = load_gait(options["gait"]) if "gait" in options else default_gait()
    model = sg.FullModel(gait.body_for(sg.presets.winter_subject()))
    torques = GaitSampler(model, gait)
    consistency(torques)
    open_loop(torques, model)
    closed_loop(torques, model, cycles, bandwidth_hz, verbose="-v" in argv,
                min_swing_s=float(options.get("min_swing", 0.0)),
                min_double_s=float(options.get("min_double", 0.0)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
