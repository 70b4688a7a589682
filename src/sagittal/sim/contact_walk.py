"""The walk on the honest contact plant: what the feet do is the plant's answer, never an event's.

:func:`~sagittal.sim.walk.simulate_walk` with ``WalkScenario(plant="contact")`` runs this loop on
:class:`~sagittal.sim.contact_plant.ContactPlant` — one Stewart–Trinkle LCP per step, so a foot
lifts, lands (a plastic impact in the step its sole reaches the floor), sticks, slides by
Coulomb's law, rolls on its sole and tips about an edge only as a rigid foot can, with its floor
force never pulling and never outside the friction cone. The loop is the welded walk's
(:mod:`sagittal.sim.walk`) with its parts — the sensor's delay and noise, the pressure-pad switch,
the recorder, the fall and divergence guards — and without the contact events: nothing here
decides a contact.

* **The soles** are the scenario's ``foot``: ``"rolling"``, each foot's rolling profile (Fig. 7)
  with its heel and toe edges; ``"flat"``, each foot's flat heel–toe segment (it tips when the
  centre of pressure reaches a corner).
* **The pad switch** can be debounced (``min_swing_s``, ``min_double_s`` of the scenario; off by
  default): a rigid sole's force flickers at a landing and a trailing toe may touch again after
  its toe off, which the welded plant's events (its minimum stance, its clearance before a
  landing) keep from the controller there.
* **Read-outs**: a foot *lands* (event ``heel_strike``) when its floor force turns positive after
  :data:`TOUCH_STEPS` steps off the floor, and *lifts* (``toe_off``) once it has carried nothing
  for :data:`TOUCH_STEPS` steps (the events' times are the first step of the new state). The pads
  read the step's mean floor force (a landing's impulse / dt in the step it lands), as on the
  welded plant. The samples' contact check bits are 0: no contact law can be broken here (a
  foot that slides does so by Coulomb's law, which the welded plant's ``SLIPS`` bit is not).
* **A push** is its impulse at the hip spread over one step (the generalized force
  ``P / dt`` on the hip's coordinates), the floor answering as the LCP decides.
* **Status**: ``COMPLETED``; ``FALLEN`` and ``FAILED`` (non-finite or diverging state) as on the
  welded plant; ``CONTACT_UNSOLVED`` when a step's contact problem has no solution found
  (:data:`~sagittal.sim.contact_plant.STEP_CONTACT_UNSOLVED`): the model cannot say what the
  feet do, so the run ends there and never reads COMPLETED.

Recorded forces are the floor's on each foot at its centre of pressure on the floor, so the
recorded moment (the third column of ``forces``) is 0.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from sagittal.conventions import SIDES, FloatArray, FullCoordinate, Side
from sagittal.model.contact import FootContact
from sagittal.model.planar import FullModel
from sagittal.sim.contact_plant import STEP_NOT_FINITE, ContactPlant, ContactStep, FloorContact
from sagittal.sim.sensor import Sensor
from sagittal.sim.support_switch import SupportSwitch
from sagittal.sim.walk_events import Diverged, Ending, Fall, Push, WalkState
from sagittal.sim.walk_record import WalkEvent
from sagittal.sim.walk_recorder import WalkRecorder

if TYPE_CHECKING:
    from sagittal.sim.walk import WalkControllerFn, WalkScenario

__all__ = ["TOUCH_STEPS", "ContactWalk", "FootTouch", "push_event", "touch_event"]

#: A foot's floor contact counts as changed (landed, lifted) once the new state has held this many
#: steps: a rigid sole's force flickers for a step or two as it settles after an impact.
TOUCH_STEPS = 3


@dataclass
class FootTouch:
    """Whether each foot is on the floor, read from the plant's forces with :data:`TOUCH_STEPS`
    steps of debounce; the events of the changes."""

    on: dict[Side, bool]
    _pending: dict[Side, int] = field(default_factory=lambda: {s: 0 for s in SIDES})

    def update(self, t: float, fy: FloatArray, dt: float) -> list[WalkEvent]:
        """Read the step's normal forces ``fy`` (2,) [N] (right, left), the step starting at t;
        the landings and lift-offs that now hold, at the step each began."""
        events = []
        for s in SIDES:
            touching = bool(fy[s.row] > 0.0)
            self._pending[s] = self._pending[s] + 1 if touching != self.on[s] else 0
            if self._pending[s] >= TOUCH_STEPS:
                self.on[s], self._pending[s] = touching, 0
                events.append(touch_event(t - (TOUCH_STEPS - 1) * dt, s, touching))
        return events


def touch_event(began: float, side: Side, touching: bool) -> WalkEvent:
    """The event of a foot's contact change that began at ``began`` [s]: a landing (``touching``)
    or a lift-off."""
    kind, what = ("heel_strike", "on the floor") if touching else ("toe_off", "off the floor")
    return WalkEvent(began, kind, side.value, what)


def push_event(t: float, push: Push) -> WalkEvent:
    """The event of ``push`` applied over the step from t [s]."""
    return WalkEvent(t, "push", "", f"{push.impulse_N_s} N·s at the hip")


class ContactWalk:
    """One run of :func:`~sagittal.sim.walk.simulate_walk` on the contact plant (module docstring):
    its parts, and the loop.

    Parameters
    ----------
    plant : FullModel
    q0, v0 : ndarray, shape (13,)
    contacts0 : list of FootContact
        The stance feet at the start (the support switch's first configuration; their friction
        coefficient is the floor's).
    scenario : WalkScenario
    time_offset_s : float
        The gait-clock time of the start [s].
    """

    def __init__(self, plant: FullModel, q0: FloatArray, v0: FloatArray, contacts0: list[FootContact],
                 scenario: WalkScenario, time_offset_s: float) -> None:
        sc = self.scenario = scenario
        self.plant, self.offset_s = plant, time_offset_s
        mu = contacts0[0].friction_coefficient if contacts0 else FootContact.friction_coefficient
        self.floor = ContactPlant(plant, FloorContact(sole="flat" if sc.foot == "flat" else "rolling",
                                                      friction_coefficient=mu), dt=sc.dt_s)
        self.state = WalkState.start(plant, q0, v0, contacts0)
        weight = plant.total_mass_kg * plant.gravity_m_s2
        self.switch = SupportSwitch.on(self.state.contacts, sc.contact_on * weight, sc.contact_off * weight,
                                       sc.switch_off_steps, round(sc.min_swing_s / sc.dt_s),
                                       round(sc.min_double_s / sc.dt_s))
        self.touch = FootTouch({s: self.state.contacts[s] is not None for s in SIDES})
        self.sensor = Sensor(self.state.q, self.state.v, round(sc.sensor_delay_s / sc.dt_s),
                             sc.angle_noise_rad, sc.rate_noise_rad_s, sc.seed)
        self.recorder = WalkRecorder(plant)
        self.fall = Fall(sc.fall_trunk_rad, sc.fall_hip_height_m)
        self._push: Push | None = sc.push

    def run(self, controller: WalkControllerFn, desired: Callable[[float], tuple[FloatArray, ...]],
            rate_norm: Callable[[float], float], progress: Callable[[float], None] | None
            ) -> tuple[list[WalkEvent], str, str]:
        """Walk: measure → control → step → record → read-outs → end checks; the events, the status
        and the reason."""
        state, dt = self.state, self.scenario.dt_s
        n_steps = round(self.scenario.duration_s / dt)
        events: list[WalkEvent] = []
        last = ContactStep(state.q, state.v, state.pads.copy(), np.full(2, np.nan), np.zeros(2), 0, 0.0)
        for k in range(n_steps + 1):
            t = self.offset_s + k * dt
            if self.switch.update(state.measured_fy):
                events.append(WalkEvent(t, "phase", "", self.switch.configuration.value))
            tau, tau_nom = controller(t, *self.sensor.read(state.q, state.v), self.switch.configuration,
                                      state.pads)
            step = self.floor.step(state.q, state.v, np.ascontiguousarray(tau, dtype=float),
                                   self._push_force(t, events)) if k < n_steps else last
            self._record(t, step, desired, tau, tau_nom, rate_norm(t))
            if progress is not None and k % 500 == 0:
                progress(k / max(n_steps, 1))
            ending: Ending | None
            if not step.solved:
                ending = self.unsolved(step, t)
            else:
                events += self.touch.update(t, step.forces[:, 1], dt)
                state.q, state.v, last = step.q, step.v, step
                state.pads = np.array(step.forces, dtype=float)
                state.measured_fy = {s: float(step.forces[s.row, 1]) for s in SIDES}
                ending = Diverged.check(state, t + dt) or self.fall.check(state, t + dt)
            if ending is not None:
                events.append(ending.event)
                return events, ending.status, ending.reason
        if progress is not None:
            progress(1.0)
        return events, "COMPLETED", ""

    def _push_force(self, t: float, events: list[WalkEvent]) -> FloatArray | None:
        """The push's generalized force over the step from t (13,) [N], or None."""
        push = self._push
        if push is None or t - self.offset_s < push.time_s - 1e-12:
            return None
        self._push = None
        force = np.zeros(self.plant.nq)
        force[[FullCoordinate.HIP_X, FullCoordinate.HIP_Y]] = np.divide(push.impulse_N_s, self.scenario.dt_s)
        events.append(push_event(t, push))
        return force

    def _record(self, t: float, step: ContactStep, desired: Callable[[float], tuple[FloatArray, ...]],
                tau: FloatArray, tau_nom: FloatArray, rate: float) -> None:
        """The sample at t: the state the step started from and the step's floor forces."""
        q_d, v_d = desired(t)[:2]
        forces = np.column_stack([step.forces, np.zeros(2)])
        kinds = {s: (self.floor.floor.soles[s.row] if step.forces[s.row, 1] > 0.0 else None) for s in SIDES}
        flags = np.zeros(2, dtype=np.int64)
        self.recorder.add_sample(t, self.state.q, self.state.v, (q_d, v_d), np.asarray(tau, dtype=float),
                                 np.asarray(tau_nom, dtype=float), forces, step.cop, kinds, flags,
                                 self.switch.configuration, rate, self.plant.point_positions(self.state.q))

    @staticmethod
    def unsolved(step: ContactStep, t: float) -> Ending:
        """Why the step from t was not taken."""
        if step.status == STEP_NOT_FINITE:
            reason = f"the integration diverged at t = {t:.3f} s (a non-finite state or torque)"
            return Ending("FAILED", reason, WalkEvent(t, "fail", "", reason))
        reason = (f"at t = {t:.3f} s the feet's contact problem had no solution (LCP residual "
                  f"{step.lcp_residual:.2g} m/s): the model cannot say what the feet do")
        return Ending("CONTACT_UNSOLVED", reason, WalkEvent(t, "fail", "", reason))
