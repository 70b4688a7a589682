"""The closed-loop walk: the full model on the ground, heel strikes, double support, toe offs.

The plant is the full model with its stance feet as contact constraints
(:mod:`sagittal.sim.compiled_contact`), advanced one control period per step. Between steps the
contact set changes by events the plant's own state decides — never a clock:

* **heel strike** — a foot in the air whose sole reaches the ground (its lowest point, the
  rolling contact point a − (h′, h) of :mod:`sagittal.model.soles`, at y ≤ 0; or a soft,
  tangential landing: within :data:`LANDING_TOLERANCE_M` of the ground, moving by less than
  :data:`LANDING_SPEED_M_S` and loaded by the step it lands in, see below) takes a contact where
  it touched: with
  ``foot="rolling"`` a rolling contact at x₀ = a_x + H(θ); with ``foot="flat"`` it is held
  level (sole flat, ankle at its height) where it landed, the paper's pinned stance ankle, and
  the other stance foot, if any, now rolls on its sole (pre-swing) until its toe off. With
  impacts on, the velocity jumps as a perfectly plastic impact with every active contact:
  M (q̇⁺ − q̇⁻) = Jᵀ Λ, J q̇⁺ = 0, and the landing foot's pad reads Λ / dt, the impact's mean
  force over its step; off, the foot takes the contact with the velocity it has (Baumgarte
  absorbs it);
* **toe off** — one of two stance feet whose ground force pulls (F_y < 0) at a step's start
  leaves the ground then: the step is taken again without its contact (an active-set step, so
  the ground never pulls on a foot about to leave it; past the toe of its sole the foot pivots
  on the toe edge until then; :mod:`sagittal.model.soles`). To keep the event logic from
  chattering (a plastic impact can leave the new contact pulling for a step, a lifted foot still
  touches), a foot lifts only when both feet have stood :data:`MIN_STANCE_S`, never the last stance foot,
  and lands again only after its sole has cleared the ground by :data:`CLEARANCE_M`.

A foot aimed tangentially at the ground (touchdown speed 0, the motion an impact-free walk
needs) approaches it as (t* − t)³ (95 m/s³ · (t* − t)³ for the built-in gait) and, tracked to a
few 1e-6 m, may hover above it or reach it a step early: no step boundary is its touchdown,
and a foot welded where it first touches hits the ground at ~3 c^(1/3) e^(2/3) for a tracking
error e (2e-3 m/s for 2 µm), an impact an impact-free walk does not have. A foot within
:data:`LANDING_TOLERANCE_M` of the ground (above or below) and slower than
:data:`LANDING_SPEED_M_S` lands as the unilateral contact's complementarity decides: the next
step is taken with its contact, and kept if the ground pushes on it (F_y ≥ 0 at the step's
start), else taken again without it (the foot still decelerating onto the ground would need a
pull; its contact is tried again at the next step). A foot that reaches the ground faster or
deeper lands at once (with impacts, plastically). The controller senses the touch of a foot
its pad cannot tell from one in the air
(:class:`~sagittal.control.walk_controller.TouchSensing`).

The controller (:class:`~sagittal.control.walk_controller.WalkController` or a baseline) sees
the state delayed and noisy (:class:`~sagittal.sim.sensor.Sensor`) and the support configuration,
which switches on the *measured* normal forces with hysteresis (the paper's pressure pads):
double support once the swing foot carries more than ``contact_on`` body weights, single support
once the trailing foot carries less than ``contact_off`` (for ``switch_off_steps`` steps, or at
once when its pad reads 0: in the air); it also receives the pads' (Fx, Fy). A run ends
FALLEN when the trunk leaves ±``fall_trunk_rad`` or the hip drops below ``fall_hip_height_m``,
FAILED when the integration produces non-finite numbers or rates no body reaches
(:data:`DIVERGED_RATE`) or a step cannot be taken (an unreachable pose, a singular contact),
and CONTACT_VIOLATED at the first sample where a stance foot carries a force a real foot
cannot: a pull, a force outside the friction cone, or (flat) a centre of pressure off the sole,
each by more than rounding (:data:`~sagittal.sim.integrator.FORCE_ROUNDING_N`, 1e-6 N;
:data:`~sagittal.sim.integrator.COP_ROUNDING_M`, 1e-6 m), or where a sole is more than
:data:`~sagittal.sim.walk_events.PENETRATION_M` below the floor (the welded contacts hold only
the stance feet's contact points on it: the flat-footed walk's trailing foot, rolling on its
rolling profile's toe arc in pre-swing, puts its flat sole's toe corner into the floor). The
stance contacts are welded constraints, which would carry such a force; what follows it is no
real body's motion, so the run stops there (or, with ``stop_on_contact_violation=False``, walks
on and still ends CONTACT_VIOLATED). The record then holds the samples so far and the reason.

``WalkScenario(plant="contact")`` runs the same controller on the honest contact plant
instead, where the floor decides every foot's contact each step (:mod:`sagittal.sim.contact_walk`).

Each event is an object with its guard and its reset (:mod:`sagittal.sim.walk_events`); the
switch (:mod:`sagittal.sim.support_switch`), the measurement (:mod:`sagittal.sim.sensor`) and the
record (:mod:`sagittal.sim.walk_recorder`) are objects of their own, and :func:`simulate_walk` is
the loop: measure → control → step (with the events inside a step) → record → end checks → landings.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sagittal.conventions import SIDES, Configuration, FloatArray
from sagittal.errors import ParameterError, SagittalError
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel
from sagittal.sim.contact_walk import ContactWalk
from sagittal.sim.integrator import DEFAULT_STABILISATION, METHODS
from sagittal.sim.sensor import Sensor
from sagittal.sim.support_switch import SupportSwitch
from sagittal.sim.walk_events import (
    CLEARANCE_M,
    DIVERGED_RATE,
    LANDING_SPEED_M_S,
    LANDING_TOLERANCE_M,
    MIN_STANCE_S,
    ContactViolation,
    Diverged,
    Fall,
    HeelStrike,
    HipPush,
    PlantStep,
    Push,
    SoleInFloor,
    StepForces,
    TangentialLanding,
    ToeOff,
    WalkState,
)
from sagittal.sim.walk_record import WalkEvent, WalkRecord
from sagittal.sim.walk_recorder import ZMP_MIN_LOAD, WalkRecorder

__all__ = ["CLEARANCE_M", "DIVERGED_RATE", "LANDING_SPEED_M_S", "LANDING_TOLERANCE_M", "MIN_STANCE_S",
           "PLANTS", "ZMP_MIN_LOAD", "WalkControllerFn", "WalkScenario", "simulate_walk"]

#: The walk's plants: the stance feet welded by events (this module), or the honest contact plant.
PLANTS = ("welded", "contact")

#: Walk controllers: (t, q_measured, v_measured, configuration, pads) → (τ, τ_nominal); pads (2, 2)
#: are the (Fx, Fy) [N] the (right, left) foot's pressure pads read at the last step.
WalkControllerFn = Callable[[float, FloatArray, FloatArray, Configuration, FloatArray],
                            tuple[FloatArray, FloatArray]]


@dataclass(frozen=True)
class WalkScenario:
    """Numerics, disturbances and event thresholds of a walk (all settable; ``sagittal walk``'s from
    :meth:`~sagittal.sim.walk_setup.WalkConfig.scenario`, which this validates).

    Attributes
    ----------
    duration_s : float
    dt_s : float
        Plant step = control period [s].
    method : {"semi_implicit_euler", "rk4"}
    impacts : bool
        Plastic heel-strike impacts (module docstring).
    sensor_delay_s, angle_noise_rad, rate_noise_rad_s, seed
        Measurement delay and noise (seeded).
    push : Push, optional
    contact_on, contact_off : float
        Hysteresis of the configuration switch [body weights].
    switch_off_steps : int
        A foot on the ground counts as unloaded once its force has stayed below ``contact_off``
        this many steps (a just-landed foot carries little load, and its force flickers after
        the impact); a foot in the air (its pad reads exactly 0) at once.
    fall_trunk_rad, fall_hip_height_m : float
    stabilisation : (float, float)
        Baumgarte (α, β) [1/s].
    foot : {"rolling", "flat"}
        How a landed foot stands (module docstring): ``"rolling"`` on its sole throughout;
        ``"flat"``: held flat where it landed (a welded contact, the paper's pinned stance ankle)
        until the other foot lands, then rolling on its sole (pre-swing) until its toe off.
    stop_on_contact_violation : bool
        End the run at the first sample a foot carries a force a real foot cannot (module
        docstring; default). False walks on — the welded contacts carry it — for studies of
        the numerics; the run still ends CONTACT_VIOLATED (unless it falls or fails), never
        COMPLETED.
    plant : {"welded", "contact"}
        ``"welded"`` (default): this module's plant, the stance feet as contact constraints
        switched by the events above. ``"contact"``: the honest contact plant, where the floor
        decides every foot's contact each step (:mod:`sagittal.sim.contact_walk`); the events,
        the contact violation guards and ``impacts`` do not apply there (its landings are
        always plastic impacts).
    min_swing_s, min_double_s : float
        ``plant="contact"``: the pad switch's debounces
        (:class:`~sagittal.sim.support_switch.SupportSwitch`) [s], default 0 (none) — a foot that
        left is no landing for ``min_swing_s``, a landed foot no lift-off for ``min_double_s``, as
        the welded plant's events hold (:data:`MIN_STANCE_S`, :data:`CLEARANCE_M`). Measured on
        the synthesized rolling walk they trade one failure for another: with 0.15 / 0.1 s the
        ellipse gait walks 1.23 s instead of 0.70 s, the two-arc gait diverges at 0.55 s instead
        of falling at 1.08 s (a foot held in double support while in the air).
    """

    duration_s: float = 1.0
    dt_s: float = 1e-3
    method: str = "semi_implicit_euler"
    impacts: bool = True
    sensor_delay_s: float = 0.0
    angle_noise_rad: float = 0.0
    rate_noise_rad_s: float = 0.0
    seed: int = 0
    push: Push | None = None
    contact_on: float = 0.05
    contact_off: float = 0.02
    switch_off_steps: int = 10
    fall_trunk_rad: float = math.radians(30.0)
    fall_hip_height_m: float = 0.45
    stabilisation: tuple[float, float] = DEFAULT_STABILISATION
    foot: str = "rolling"
    stop_on_contact_violation: bool = True
    plant: str = "welded"
    min_swing_s: float = 0.0
    min_double_s: float = 0.0

    def __post_init__(self) -> None:
        if self.foot not in ("rolling", "flat"):
            raise ParameterError("foot", self.foot, "'rolling' or 'flat'")
        if self.plant not in PLANTS:
            raise ParameterError("plant", self.plant, f"one of {PLANTS}")
        for name in ("min_swing_s", "min_double_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value < 1.0):
                raise ParameterError(name, value, "a time in [0, 1) s")
        if not (math.isfinite(self.duration_s) and self.duration_s > 0.0):
            raise ParameterError("duration_s", self.duration_s, "a duration > 0 [s]")
        if not (math.isfinite(self.dt_s) and 0.0 < self.dt_s <= 0.01):
            raise ParameterError("dt_s", self.dt_s, "a step in (0, 0.01] s")
        if self.method not in METHODS:
            raise ParameterError("method", self.method, "'semi_implicit_euler' or 'rk4'")
        if not 0.0 <= self.contact_off < self.contact_on < 1.0:
            raise ParameterError("contact_on", (self.contact_on, self.contact_off),
                                 "0 <= contact_off < contact_on < 1 body weight")


def simulate_walk(plant: FullModel, controller: WalkControllerFn, q0: FloatArray, v0: FloatArray,
                  contacts0: list[FootContact], scenario: WalkScenario,
                  desired: Callable[[float], tuple[FloatArray, FloatArray, FloatArray]],
                  rate_norm: Callable[[float], float], mu_rad_s: float, period_s: float,
                  controller_name: str = "scheduled", progress: Callable[[float], None] | None = None,
                  time_offset_s: float = 0.0) -> WalkRecord:
    """Walk for ``scenario.duration_s`` (module docstring).

    Parameters
    ----------
    plant : FullModel
    controller : callable
        ``(t, q_meas, v_meas, configuration, pads) → (τ, τ_nominal)``; pads (2, 2): each foot's
        measured (Fx, Fy) [N] of the last step.
    q0, v0 : ndarray, shape (13,)
    contacts0 : list of FootContact
        The stance feet at the start.
    scenario : WalkScenario
    desired : callable
        ``t → (q_d, q̇_d, q̈_d)``, recorded beside the plant's state.
    rate_norm : callable
        ``t → ‖q̇_des‖₁`` of the scheduled joints (eq. 28), recorded.
    mu_rad_s : float
    period_s : float
        The desired gait's cycle.
    controller_name : str
    progress : callable, optional
        Called with the fraction done, now and then.
    time_offset_s : float
        The gait-clock time of the start: ``controller``, ``desired`` and ``rate_norm`` are called
        with t + offset, and the record's times and events are on that clock.

    Returns
    -------
    WalkRecord
    """
    walk = (ContactWalk if scenario.plant == "contact" else _Walk)(plant, q0, v0, contacts0, scenario,
                                                                   time_offset_s)
    events, status, reason = walk.run(controller, desired, rate_norm, progress)
    return walk.recorder.record(events, status, reason, mu_rad_s, period_s, scenario.dt_s, controller_name)


class _Walk:
    """One run of :func:`simulate_walk`: its parts, and the loop."""

    def __init__(self, plant: FullModel, q0: FloatArray, v0: FloatArray, contacts0: list[FootContact],
                 scenario: WalkScenario, time_offset_s: float) -> None:
        sc = self.scenario = scenario
        self.plant, self.offset_s = plant, time_offset_s
        self.state = WalkState.start(plant, q0, v0, contacts0)
        weight = plant.total_mass_kg * plant.gravity_m_s2
        self.switch = SupportSwitch.on(self.state.contacts, sc.contact_on * weight, sc.contact_off * weight,
                                       sc.switch_off_steps)
        self.sensor = Sensor(self.state.q, self.state.v, round(sc.sensor_delay_s / sc.dt_s),
                             sc.angle_noise_rad, sc.rate_noise_rad_s, sc.seed)
        self.stepper = PlantStep(plant, sc.dt_s, sc.method, sc.stabilisation)
        self.recorder = WalkRecorder(plant)
        self.push, self.tangential = HipPush(sc.push, time_offset_s), TangentialLanding(sc.foot)
        self.strike = HeelStrike(sc.foot, sc.impacts)
        self.fall = Fall(sc.fall_trunk_rad, sc.fall_hip_height_m)

    def run(self, controller: WalkControllerFn, desired: Callable[[float], tuple[FloatArray, ...]],
            rate_norm: Callable[[float], float], progress: Callable[[float], None] | None
            ) -> tuple[list[WalkEvent], str, str]:
        """Walk: measure → control → step (with the events inside it) → record → end checks →
        landings; the events, the status and the reason."""
        state, switch, recorder, dt = self.state, self.switch, self.recorder, self.scenario.dt_s
        n_steps = round(self.scenario.duration_s / dt)
        events: list[WalkEvent] = []
        status, reason, t = "COMPLETED", "", self.offset_s
        violated = ""  # why the first sample a foot carried a force a real foot cannot was one
        try:
            for k in range(n_steps + 1):
                t = self.offset_s + k * dt
                events += [e for e in (self.push.fire(self.plant, state, t),) if e is not None]
                if switch.update(state.measured_fy):
                    events.append(WalkEvent(t, "phase", "", switch.configuration.value))
                tau, tau_nom = controller(t, *self.sensor.read(state.q, state.v), switch.configuration,
                                          state.pads)
                tau = np.ascontiguousarray(tau, dtype=float)
                q_start, v_start = state.q.copy(), state.v.copy()
                if k < n_steps:
                    taken = self._step(tau, t, q_start, v_start, events)
                else:  # the last sample: the state reached, read as the last step read
                    taken = StepForces(*recorder.last, self.stepper.arrays(state.active))
                q_d, v_d, _ = desired(t)
                points = self.plant.point_positions(q_start)
                below = SoleInFloor.flags(self.plant, q_start, points, self.scenario.foot)
                flags = recorder.add(t, q_start, v_start, (q_d, v_d), tau, tau_nom, taken, state.contacts,
                                     switch.configuration, rate_norm(t), points, below)
                state.measured_fy = {s: float(taken.forces[s.row, 1]) for s in SIDES}
                state.pads = np.array(taken.forces[:, :2], dtype=float)
                if progress is not None and k % 500 == 0:
                    progress(k / max(n_steps, 1))
                violation = None if violated else ContactViolation.check(self.plant, t, flags, taken, points,
                                                                         q_start, self.scenario.foot)
                if violation is not None:
                    violated = violation.reason
                    events.append(violation.event)
                    if self.scenario.stop_on_contact_violation:
                        break
                ending = Diverged.check(state, t) or self.fall.check(state, t)
                if ending is not None:
                    status, reason = ending.status, ending.reason
                    events.append(ending.event)
                    break
                if k < n_steps:
                    events += self.strike.fire(self.plant, state, t + dt, dt)
        except (SagittalError, np.linalg.LinAlgError, FloatingPointError, ValueError) as exc:
            # A scenario that cannot be walked (an unreachable pose, a singular contact, a diverging
            # solve) ends FAILED with its reason; the samples so far are kept, aligned.
            status, reason = "FAILED", f"at t = {t:.3f} s: {exc}"
            events.append(WalkEvent(t, "fail", "", reason))
            recorder.truncate()
        if violated and status == "COMPLETED":
            status, reason = "CONTACT_VIOLATED", violated
        if progress is not None:
            progress(1.0)
        return events, status, reason

    def _step(self, tau: FloatArray, t: float, q_start: FloatArray, v_start: FloatArray,
              events: list[WalkEvent]) -> StepForces:
        """One step from (q_start, v_start) = the state at t, with the events inside it: tangential
        landings tried, then a toe off (each step taken again as its event needs); the events
        appended."""
        stepper, state = self.stepper, self.state
        taken = stepper.take(state.q, state.v, tau, stepper.arrays(state.active), q_start)
        taken, landed = self.tangential.fire(stepper, state, t, q_start, v_start, tau, taken)
        taken, lifted = ToeOff.fire(stepper, state, t, q_start, v_start, tau, taken)
        events += landed + ([lifted] if lifted is not None else [])
        return taken
