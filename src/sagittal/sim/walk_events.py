"""The walk's hybrid events, each a guard (when it fires) and a reset (what it does to the state).

The walk (:mod:`sagittal.sim.walk`) advances a :class:`WalkState` one control step at a time on
its active contacts (:class:`PlantStep`); between and within steps these events change it:

* :class:`HipPush` — the scenario's impulse at the hip, before the first step at or after its time;
* :class:`TangentialLanding` — a foot at the ground and at rest on it lands if the step taken with
  its contact loads it (F_y ≥ 0 at the step's start), else the step is taken without it;
* :class:`ToeOff` — one of two stance feet whose ground force pulls at a step's start leaves the
  ground, and the step is taken again without it;
* :class:`HeelStrike` — a foot in the air whose sole reaches the ground (faster or deeper than a
  tangential landing) takes a contact where it touched, with a plastic impact;
* :class:`ContactViolation`, :class:`Diverged`, :class:`Fall` — the run ends CONTACT_VIOLATED,
  FAILED or FALLEN.

The rules and their figures are the module docstring of :mod:`sagittal.sim.walk`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sagittal.conventions import SIDES, FloatArray, FullCoordinate, Side
from sagittal.model.contact import FootContact, lowest_sole_point, lowest_sole_point_rate
from sagittal.model.impact import hip_push_jump, plastic_impact, plastic_impact_impulses
from sagittal.model.planar import FullModel
from sagittal.sim.compiled_contact import (
    MAX_ROWS,
    WORK_SHAPE,
    ContactArrays,
    contact_arrays,
    foot_forces_from,
)
from sagittal.sim.integrator import COP_OFF_SOLE, METHODS, PULLS, SLIPS, SOLE_IN_FLOOR, step
from sagittal.sim.walk_record import WalkEvent

__all__ = ["CLEARANCE_M", "DIVERGED_RATE", "LANDING_SPEED_M_S", "LANDING_TOLERANCE_M", "MIN_STANCE_S",
           "PENETRATION_M", "ContactViolation", "Diverged", "Ending", "Fall", "HeelStrike", "HipPush",
           "PlantStep", "Push", "SoleInFloor", "StepForces", "TangentialLanding", "ToeOff", "WalkState",
           "landed_contacts"]

#: A foot lifts off only after standing this long [s] (no bounce right after its heel strike).
MIN_STANCE_S = 0.05
#: A foot that left the ground lands again only after its sole has cleared it by this much [m].
CLEARANCE_M = 0.002
#: A tangential landing (:mod:`sagittal.sim.walk`): a sole this close to the ground [m], above or below ...
LANDING_TOLERANCE_M = 1e-5
#: ... and moving up or down slower than this [m/s] (a tenth of the designed impacts' touchdown
#: speed) lands if the ground pushes on it.
LANDING_SPEED_M_S = 1e-2
#: A rate beyond this [rad/s, m/s] is a diverged integration, not a walk or a fall (the PID
#: baseline from standing jumped from a 13° trunk lean to −32 000° in one step).
DIVERGED_RATE = 1e3


@dataclass(frozen=True)
class Push:
    """An impulse at the hip.

    Attributes
    ----------
    time_s : float
        When [s] (applied before the first step at or after it).
    impulse_N_s : tuple of float
        (x, y) [N·s], + forward / up.
    """

    time_s: float
    impulse_N_s: tuple[float, float]


@dataclass
class WalkState:
    """The walk's state between steps: the plant's and the event logic's memory.

    Attributes
    ----------
    q, v : ndarray, shape (13,)
        The plant's coordinates and rates.
    contacts : dict
        Side → its FootContact, or None in the air.
    since : dict
        Side → when it last landed [s] (−inf: not in this run).
    armed : dict
        Side → whether it may land: its sole has cleared the ground by :data:`CLEARANCE_M` since
        it left (a foot resting on the ground unloaded first lifts).
    soft : list of Side
        Feet at the ground and at rest on it: tried as tangential landings with the next step.
    pads : ndarray, shape (2, 2)
        The (Fx, Fy) [N] the (right, left) pressure pads read at the last step.
    measured_fy : dict
        Side → its pad's normal force [N] (what the support switch reads).
    """

    q: FloatArray
    v: FloatArray
    contacts: dict[Side, FootContact | None]
    since: dict[Side, float]
    armed: dict[Side, bool]
    soft: list[Side]
    pads: FloatArray
    measured_fy: dict[Side, float]

    @classmethod
    def start(cls, plant: FullModel, q0: FloatArray, v0: FloatArray, contacts0: list[FootContact]
              ) -> WalkState:
        """At rest on ``contacts0``: the stance pads read the body's weight each."""
        body_weight = plant.total_mass_kg * plant.gravity_m_s2
        q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
        contacts: dict[Side, FootContact | None] = {s: None for s in SIDES}
        for c in contacts0:
            contacts[c.side] = c
        measured_fy = {s: (body_weight if contacts[s] is not None else 0.0) for s in SIDES}
        armed = {s: contacts[s] is None and lowest_sole_point(plant, q, s)[0][1] > CLEARANCE_M for s in SIDES}
        return cls(q, v, contacts, {s: -math.inf for s in SIDES}, armed, [],
                   np.array([[0.0, measured_fy[s]] for s in SIDES]), measured_fy)

    @property
    def active(self) -> list[FootContact]:
        """The stance feet, right first."""
        return [c for c in self.contacts.values() if c is not None]


@dataclass(frozen=True)
class StepForces:
    """What one step on ``arrays``' contacts read at its start: the feet's (Fx, Fy, M) (2, 3)
    [N, N, N·m] and centres of pressure x (2,) [m]."""

    forces: FloatArray
    cop: FloatArray
    arrays: ContactArrays


class PlantStep:
    """One control step of the compiled plant (:func:`~sagittal.sim.integrator.step`) with its
    workspace: the model's data, kept between steps."""

    def __init__(self, plant: FullModel, dt_s: float, method: str, stabilisation: tuple[float, float]
                 ) -> None:
        self.plant, self.dt_s = plant, dt_s
        self._p = plant.parameter_vector
        self._zeros = np.zeros(plant.nu)
        self._work, self._lam, self._stage = np.empty(WORK_SHAPE), np.zeros(MAX_ROWS), np.empty((7, plant.nq))
        self._alpha, self._beta = stabilisation
        self._method = METHODS[method]

    def arrays(self, contacts: list[FootContact]) -> ContactArrays:
        return contact_arrays(self.plant, contacts)

    def take(self, q: FloatArray, v: FloatArray, tau: FloatArray, arrays: ContactArrays,
             q_start: FloatArray) -> StepForces:
        """Advance (q, v) in place by one step on ``arrays``' contacts from q_start (= q)."""
        _, P = step(q, v, tau, self._zeros, self._zeros, arrays.kinds, arrays.references, arrays.soles,
                    self._p, self.dt_s, self._alpha, self._beta, self._method, self._work, self._lam,
                    self._stage)
        forces, cop = foot_forces_from(P, q_start, self._lam, arrays.kinds, arrays.soles)
        return StepForces(np.array(forces), np.array(cop), arrays)


def landed_contacts(model: FullModel, q: FloatArray, contacts: dict[Side, FootContact | None], side: Side,
                    foot: str) -> dict[Side, FootContact | None]:
    """The contacts once the ``side`` foot has landed at q: with ``foot="flat"`` held flat (sole
    level, ankle at its height) where it landed — a foot that lands slightly tilted slaps flat —
    and the other stance foot, if any, now rolling on its sole (pre-swing); with ``"rolling"`` on
    its sole at x₀ = a_x + H(θ)."""
    out = dict(contacts)
    ankle = model.point_positions(q)[model.point_names.index(f"{side[0]}_ankle")]
    if foot == "flat":
        assert model.body is not None
        height = model.body.leg(side).foot.ankle_height_m
        out[side] = FootContact(side, "flat", (float(ankle[0]), height, 0.0))
        other = side.other
        if out[other] is not None:
            out[other] = FootContact.at(model, q, other, "rolling")
    else:
        _, H = lowest_sole_point(model, q, side)
        out[side] = FootContact(side, "rolling", (float(ankle[0] + H), 0.0))
    return out


@dataclass
class HipPush:
    """The scenario's push: guard, the first step at or after its time (``offset_s`` the run's
    start on the gait clock); reset, the hip's velocity jump with the stance held."""

    push: Push | None
    offset_s: float
    done: bool = False

    def __post_init__(self) -> None:
        self.done = self.push is None

    def fire(self, plant: FullModel, state: WalkState, t: float) -> WalkEvent | None:
        if self.done or self.push is None or t - self.offset_s < self.push.time_s - 1e-12:
            return None
        state.v = state.v + hip_push_jump(plant, state.q, state.active, self.push.impulse_N_s)
        self.done = True
        return WalkEvent(t, "push", "", f"{self.push.impulse_N_s} N·s at the hip")


@dataclass(frozen=True)
class TangentialLanding:
    """A foot at the ground and at rest on it (guard at the state: :meth:`candidate`) lands if the
    step taken with its contact loads it (guard in the step); reset: that step, its residual
    approach speed (the held torques' O(h²), ~1e-4 m/s) stopped by the contact's impulse, not left
    to the stabilisation's 50 ms."""

    foot: str

    @staticmethod
    def candidate(height_m: float, rate_m_s: float) -> bool:
        """Whether a sole at ``height_m`` above the ground moving at ``rate_m_s`` is at rest on it."""
        return abs(rate_m_s) <= LANDING_SPEED_M_S and abs(height_m) <= LANDING_TOLERANCE_M

    def fire(self, stepper: PlantStep, state: WalkState, t: float, q_start: FloatArray, v_start: FloatArray,
             tau: FloatArray, taken: StepForces) -> tuple[StepForces, list[WalkEvent]]:
        """Try each of ``state.soft`` with the step from (q_start, v_start); the step kept."""
        events = []
        for s in state.soft:
            trial = landed_contacts(stepper.plant, q_start, state.contacts, s, self.foot)
            held = [c for c in trial.values() if c is not None]
            trial_arrays = stepper.arrays(held)
            q_try = q_start.copy()
            v_try = plastic_impact(stepper.plant, q_start, v_start, held)
            tried = stepper.take(q_try, v_try, tau, trial_arrays, q_start)
            if tried.forces[s.row, 1] >= 0.0:
                state.contacts, state.since[s] = trial, t
                state.q[:], state.v[:], taken = q_try, v_try, tried
                events.append(WalkEvent(t, "heel_strike", s.value, "tangential"))
        return taken, events


class ToeOff:
    """One of two stance feet whose ground force pulls (F_y < 0) at the step's start (guard; not
    within :data:`MIN_STANCE_S` of either foot's landing, the impact's transient; the most
    pulling) leaves the ground; reset: the step taken again from its start without it."""

    @staticmethod
    def fire(stepper: PlantStep, state: WalkState, t: float, q_start: FloatArray, v_start: FloatArray,
             tau: FloatArray, taken: StepForces) -> tuple[StepForces, WalkEvent | None]:
        forces = taken.forces
        settled = all(t - state.since[x] >= MIN_STANCE_S - 1e-12 for x in SIDES)
        lifting = [s for s in SIDES if state.contacts[s] is not None and forces[s.row, 1] < 0.0]
        if not (len(state.active) == 2 and settled and lifting):
            return taken, None
        s = min(lifting, key=lambda x: forces[x.row, 1])
        event = WalkEvent(t, "toe_off", s.value, f"F_y {forces[s.row, 1]:.1f} N")
        state.contacts[s], state.armed[s] = None, False
        state.q[:], state.v[:] = q_start, v_start
        return stepper.take(state.q, state.v, tau, stepper.arrays(state.active), q_start), event


@dataclass(frozen=True)
class HeelStrike:
    """A foot in the air, armed, whose sole reaches the ground (y ≤ 0) and is no tangential
    landing (guard, at the state after a step); reset: its contact where it touched
    (:func:`landed_contacts`) from the next step on, and with ``impacts`` a plastic impact with
    every active contact, the landing foot's pad reading its impulse over the step (the sample's
    mean force, so the controller's next step knows both feet are down)."""

    foot: str
    impacts: bool

    def fire(self, plant: FullModel, state: WalkState, t_next: float, dt_s: float) -> list[WalkEvent]:
        """Arm, classify and land every foot in the air at the state reached at ``t_next``: the
        tangential candidates into ``state.soft``, the strikes landed (returned)."""
        state.soft = []
        events = []
        for s in SIDES:
            if state.contacts[s] is not None:
                continue
            point, _ = lowest_sole_point(plant, state.q, s)
            if point[1] > CLEARANCE_M:
                state.armed[s] = True
            if not state.armed[s]:
                continue
            if TangentialLanding.candidate(point[1], lowest_sole_point_rate(plant, state.q, state.v, s)):
                state.soft.append(s)
            elif point[1] <= 0.0:
                events.append(self._land(plant, state, s, t_next, dt_s))
        return events

    def _land(self, plant: FullModel, state: WalkState, s: Side, t_next: float, dt_s: float) -> WalkEvent:
        state.contacts = landed_contacts(plant, state.q, state.contacts, s, self.foot)
        state.since[s] = t_next
        detail = ""
        if self.impacts:
            before = state.v.copy()
            held = state.active
            state.v, impulses = plastic_impact_impulses(plant, state.q, state.v, held)
            detail = f"|Δq̇| {float(np.abs(state.v - before).max()):.3f}"
            # The landing foot's rows among the stacked impulses. Read as 0, that step's
            # single-support torques made the trailing foot pull 60-260 N at every strike of the
            # paper scenario.
            row = 0
            for c in held:
                if c.side == s:
                    break
                row += c.rows
            state.pads[s.row] = impulses[row:row + 2] / dt_s
            state.measured_fy[s] = float(state.pads[s.row, 1])
        return WalkEvent(t_next, "heel_strike", s.value, detail)


@dataclass(frozen=True)
class Ending:
    """Why a run stops early: its status and reason, and the event recorded."""

    status: str
    reason: str
    event: WalkEvent


class ContactViolation:
    """Guard: a stance foot carries a force a real foot cannot — a pull, a force outside the
    friction cone, or (flat) a centre of pressure off the sole, each past rounding
    (:func:`~sagittal.sim.integrator.contact_flags`) — or a sole is in the floor
    (:class:`SoleInFloor`). The welded stance contacts would carry it;
    what follows is no real body's motion: the run ends CONTACT_VIOLATED, at that sample unless
    the scenario walks on past it (``stop_on_contact_violation``)."""

    @staticmethod
    def check(plant: FullModel, t: float, flags: np.ndarray, taken: StepForces, points: FloatArray,
              q: FloatArray, foot: str) -> Ending | None:
        """``flags`` (2,) the sample's contact checks (with :class:`SoleInFloor`'s bits), ``q``
        (13,) and ``points`` (n_points, 2) [m] its state and point positions, ``foot`` the
        scenario's."""
        if not flags.any():
            return None
        f = int(np.flatnonzero(flags)[0])
        side = SIDES[f]
        fx, fy = float(taken.forces[f, 0]), float(taken.forces[f, 1])
        friction = taken.arrays.friction
        word = int(flags[f])
        if word & PULLS:
            what = f"pulls on the ground (Fy = {fy:.4g} N < 0)"
        elif word & SLIPS:
            what = (f"would slip: |Fx| = {abs(fx):.4g} N > μ Fy = {float(friction[f]) * fy:.4g} N "
                    f"(|Fx|/Fy = {abs(fx) / fy:.4g}, μ = {float(friction[f]):g})")
        elif word & COP_OFF_SOLE:
            heel = float(points[plant.point_names.index(f"{side[0]}_heel"), 0])
            toe = float(points[plant.point_names.index(f"{side[0]}_toe"), 0])
            what = (f"has its centre of pressure off the sole (x = {float(taken.cop[f]):.4f} m, sole "
                    f"{heel:.4f} … {toe:.4f} m)")
        else:
            where, depth = SoleInFloor.depth(plant, q, points, foot, side)
            reason = (f"at t = {t:.3f} s the {side} foot's {where} is {1e3 * depth:.2f} mm below the floor "
                      f"(more than {1e3 * PENETRATION_M:g} mm): a foot cannot go through the floor (the "
                      "welded plant holds only the stance feet's contact points on it)")
            return Ending("CONTACT_VIOLATED", reason, WalkEvent(t, "contact_violation", side.value, reason))
        reason = (f"at t = {t:.3f} s the {side} foot {what}: a force a real foot cannot carry (the welded "
                  "stance contact carried it)")
        return Ending("CONTACT_VIOLATED", reason, WalkEvent(t, "contact_violation", side.value, reason))


#: How deep a foot may be below the floor before the run ends [m]: a landing foot is up to its
#: speed × dt below it in the step it lands in (0.3 mm at 0.3 m/s and 1 ms), and the welded
#: contacts drift by µm.
PENETRATION_M = 1e-3


class SoleInFloor:
    """Check: a foot's sole deeper than :data:`PENETRATION_M` in the floor, in stance or in swing —
    for ``foot="flat"`` the lower of its sole's heel and toe corners, for ``foot="rolling"`` its
    rolling profile's lowest point (:func:`~sagittal.model.contact.lowest_sole_point`); the
    sample's :data:`~sagittal.sim.integrator.SOLE_IN_FLOOR` bits, which
    :class:`ContactViolation` reads with the force checks.

    The welded plant holds only the stance feet's contact points on the floor; nothing stops the
    rest of a foot going through it. A flat foot that rolls on the curved toe edge of its rolling
    profile in pre-swing (the flat-footed walk's toe off) puts its flat sole's toe corner into the
    floor: one foot cannot be both shapes."""

    @staticmethod
    def depth(plant: FullModel, q: FloatArray, points: FloatArray, foot: str, side: Side
              ) -> tuple[str, float]:
        """Which point of the ``side`` sole is lowest and how deep it is below the floor [m]
        (negative above it); ``q`` (13,), ``points`` (n_points, 2) [m] at q."""
        if foot == "flat":
            depths = {c: -float(points[plant.point_names.index(f"{side.value[0]}_{c}"), 1])
                      for c in ("heel", "toe")}
            where = max(depths, key=lambda c: depths[c])
            return where, depths[where]
        return "sole", -float(lowest_sole_point(plant, q, side)[0][1])

    @staticmethod
    def flags(plant: FullModel, q: FloatArray, points: FloatArray, foot: str) -> np.ndarray:
        """(2,) int: :data:`~sagittal.sim.integrator.SOLE_IN_FLOOR` for each foot (right, left)
        deeper than :data:`PENETRATION_M`, else 0."""
        return np.array([SOLE_IN_FLOOR if SoleInFloor.depth(plant, q, points, foot, s)[1] > PENETRATION_M
                         else 0 for s in SIDES], dtype=np.int64)


class Diverged:
    """Guard: the state is not finite or a rate exceeds :data:`DIVERGED_RATE`; the run ends FAILED."""

    @staticmethod
    def check(state: WalkState, t: float) -> Ending | None:
        q, v = state.q, state.v
        if not np.all(np.isfinite(q)) or not np.all(np.isfinite(v)):
            reason = f"the integration diverged at t = {t:.3f} s (non-finite state)"
        elif np.abs(v).max() > DIVERGED_RATE:
            reason = (f"the integration diverged at t = {t:.3f} s (a rate of "
                      f"{np.abs(v).max():.3g} rad/s or m/s, above {DIVERGED_RATE:g})")
        else:
            return None
        return Ending("FAILED", reason, WalkEvent(t, "fail", "", reason))


@dataclass(frozen=True)
class Fall:
    """Guard: the trunk beyond ±``trunk_rad`` or the hip below ``hip_height_m``; the run ends FALLEN."""

    trunk_rad: float
    hip_height_m: float

    def check(self, state: WalkState, t: float) -> Ending | None:
        q = state.q
        trunk = float(q[FullCoordinate.TRUNK])
        if not (abs(trunk) > self.trunk_rad or q[FullCoordinate.HIP_Y] < self.hip_height_m):
            return None
        reason = (f"fell at t = {t:.3f} s: trunk {math.degrees(trunk):.1f}° (limit ±"
                  f"{math.degrees(self.trunk_rad):.0f}°), hip height {q[FullCoordinate.HIP_Y]:.3f} m (limit "
                  f"{self.hip_height_m:.2f} m)")
        return Ending("FALLEN", reason, WalkEvent(t, "fall", "", reason))
