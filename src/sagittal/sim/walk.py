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
  and lands again only after its sole has cleared the ground by :data:`CLEARANCE_M`. (Until
  2026-12 a foot lifted after pulling for 3 steps: the ground held it down 3 ms, and the ZMP
  of those steps, weighted by a pulling force, lay metres off the feet.)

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
the state delayed and noisy (as :mod:`sagittal.sim.closed_loop`) and the support configuration,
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
:data:`~sagittal.sim.integrator.COP_ROUNDING_M`, 1e-6 m). The stance contacts are welded
constraints, which would carry such a force; what follows it is no real body's motion, so the
run stops there (or, with ``stop_on_contact_violation=False``, walks on and still ends
CONTACT_VIOLATED). The record then holds the samples so far and the reason.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sagittal.conventions import FloatArray, FullCoordinate
from sagittal.errors import ParameterError, SagittalError
from sagittal.model.contact import (
    FootContact,
    Side,
    constraint_jacobian,
    lowest_sole_point,
    lowest_sole_point_rate,
)
from sagittal.model.planar import FullModel
from sagittal.sim.closed_loop import Push, _push_jump, impulsive_event
from sagittal.sim.compiled_contact import (
    MAX_ROWS,
    WORK_SHAPE,
    ContactArrays,
    _foot_forces_from,
    contact_arrays,
)
from sagittal.sim.integrator import (
    _METHODS,
    DEFAULT_STABILISATION,
    PULLS,
    SLIPS,
    contact_flags,
    step,
)
from sagittal.sim.walk_record import CONTACT_NAMES, PHASE_NAMES, WalkEvent, WalkRecord

__all__ = ["CLEARANCE_M", "DIVERGED_RATE", "LANDING_SPEED_M_S", "LANDING_TOLERANCE_M", "MIN_STANCE_S",
           "ZMP_MIN_LOAD", "WalkScenario", "simulate_walk"]

#: A foot lifts off only after standing this long [s] (no bounce right after its heel strike).
MIN_STANCE_S = 0.05
#: A foot that left the ground lands again only after its sole has cleared it by this much [m].
CLEARANCE_M = 0.002
#: A tangential landing (module docstring): a sole this close to the ground [m], above or below ...
LANDING_TOLERANCE_M = 1e-5
#: ... and moving up or down slower than this [m/s] (a tenth of the designed impacts' touchdown
#: speed) lands if the ground pushes on it.
LANDING_SPEED_M_S = 1e-2
#: A rate beyond this [rad/s, m/s] is a diverged integration, not a walk or a fall (measured: the
#: PID baseline from standing jumped from a 13° trunk lean to −32 000° in one step at 0.73 s, and
#: was reported fallen with those angles).
DIVERGED_RATE = 1e3
#: The ZMP is recorded only while the ground carries more than this [body weights].
ZMP_MIN_LOAD = 0.05

_SIDES: tuple[Side, Side] = ("right", "left")
_OTHER = {"right": "left", "left": "right"}
#: Walk controllers: (t, q_measured, v_measured, configuration, pads) → (τ, τ_nominal); pads (2, 2)
#: are the (Fx, Fy) [N] the (right, left) foot's pressure pads read at the last step.
WalkControllerFn = Callable[[float, FloatArray, FloatArray, str, FloatArray], tuple[FloatArray, FloatArray]]


@dataclass(frozen=True)
class WalkScenario:
    """Numerics, disturbances and event thresholds of a walk (all settable).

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

    def __post_init__(self) -> None:
        if self.foot not in ("rolling", "flat"):
            raise ParameterError("foot", self.foot, "'rolling' or 'flat'")
        if not (math.isfinite(self.duration_s) and self.duration_s > 0.0):
            raise ParameterError("duration_s", self.duration_s, "a duration > 0 [s]")
        if not (math.isfinite(self.dt_s) and 0.0 < self.dt_s <= 0.01):
            raise ParameterError("dt_s", self.dt_s, "a step in (0, 0.01] s")
        if self.method not in _METHODS:
            raise ParameterError("method", self.method, "'semi_implicit_euler' or 'rk4'")
        if not 0.0 <= self.contact_off < self.contact_on < 1.0:
            raise ParameterError("contact_on", (self.contact_on, self.contact_off),
                                 "0 <= contact_off < contact_on < 1 body weight")


def _landed(model: FullModel, q: FloatArray, contacts: dict[str, FootContact | None], side: Side,
            foot: str) -> dict[str, FootContact | None]:
    """The contacts once the ``side`` foot has landed at q (module docstring): with ``foot="flat"``
    held flat (sole level, ankle at its height) where it landed — a foot that lands slightly
    tilted slaps flat — and the other stance foot, if any, now rolling on its sole (pre-swing);
    with ``"rolling"`` on its sole at x₀ = a_x + H(θ)."""
    out = dict(contacts)
    ankle = model.point_positions(q)[model.point_names.index(f"{side[0]}_ankle")]
    if foot == "flat":
        out[side] = FootContact(side, "flat", (float(ankle[0]), _ankle_height(model, side), 0.0))
        other = _OTHER[side]
        if out[other] is not None:
            out[other] = FootContact.at(model, q, other, "rolling")  # type: ignore[arg-type]
    else:
        _, H = lowest_sole_point(model, q, side)
        out[side] = FootContact(side, "rolling", (float(ankle[0] + H), 0.0))
    return out


def _ankle_height(model: FullModel, side: str) -> float:
    """The ankle's height above a level sole [m]."""
    assert model.body is not None
    return model.body.leg(side).foot.ankle_height_m


def _impact(model: FullModel, q: FloatArray, v: FloatArray, contacts: list[FootContact]) -> FloatArray:
    """q̇⁺ of a perfectly plastic impact with every active contact (module docstring)."""
    return _plastic_impact(model, q, v, contacts)[0]


def _plastic_impact(model: FullModel, q: FloatArray, v: FloatArray, contacts: list[FootContact]
                    ) -> tuple[FloatArray, FloatArray]:
    """(q̇⁺, the contacts' impulses Λ) of :func:`_impact`'s impact."""
    J = constraint_jacobian(model, q, contacts)
    jump, impulses = impulsive_event(model, q, contacts, np.zeros(model.nq), -(J @ v))
    return v + jump, impulses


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
    sc = scenario
    body_weight = plant.total_mass_kg * plant.gravity_m_s2
    p = plant.parameter_vector
    n_steps = round(sc.duration_s / sc.dt_s)
    q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
    contacts: dict[str, FootContact | None] = {s: None for s in _SIDES}
    for c in contacts0:
        contacts[c.side] = c
    leading = "right" if contacts["right"] is not None else "left"
    configuration = "double_right_leading" if all(contacts.values()) else f"{leading}_support"
    delay = round(sc.sensor_delay_s / sc.dt_s)
    hq, hv = [q.copy()] * (delay + 1), [v.copy()] * (delay + 1)
    rng = np.random.default_rng(sc.seed)
    zeros = np.zeros(plant.nu)
    work, lam, stage = np.empty(WORK_SHAPE), np.zeros(MAX_ROWS), np.empty((7, plant.nq))
    alpha, beta = sc.stabilisation
    method = _METHODS[sc.method]
    rec: dict[str, list] = {k: [] for k in ("t", "q", "v", "qd", "vd", "tau", "tnom", "F", "cop", "zmp", "lo",
                                             "hi", "contact", "phase", "flags", "rate")}
    events: list[WalkEvent] = []
    status, reason = "COMPLETED", ""
    violated = ""  # why the first sample a foot carried a force a real foot cannot was one
    pushed = sc.push is None
    measured_fy = {s: (body_weight if contacts[s] is not None else 0.0) for s in _SIDES}
    pads = np.array([[0.0, measured_fy[s]] for s in _SIDES])
    since = {s: -math.inf for s in _SIDES}
    unloaded = {s: 0 for s in _SIDES}
    # A foot in the air at the start lands only once it has cleared the ground (a foot resting on
    # it unloaded, as in the standing start, first lifts).
    armed = {s: contacts[s] is None and lowest_sole_point(plant, q, s)[0][1] > CLEARANCE_M for s in _SIDES}
    t = time_offset_s
    soft: list[Side] = []  # feet at the ground and at rest on it, landing if the next step loads them

    def _take_step(q: FloatArray, v: FloatArray, tau: FloatArray, arrays: ContactArrays,
                   q_start: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Advance (q, v) in place by one step on ``arrays``' contacts; the feet's (Fx, Fy) (2, 2)
        [N] and centres of pressure (2,) [m] at the step's start."""
        _, P = step(q, v, tau, zeros, zeros, arrays.kinds, arrays.references, arrays.soles, p, sc.dt_s, alpha,
                    beta, method, work, lam, stage)
        forces, cop = _foot_forces_from(P, q_start, lam, arrays.kinds, arrays.soles)
        return np.array(forces), np.array(cop)

    try:
        for k in range(n_steps + 1):
            t = time_offset_s + k * sc.dt_s
            if not pushed and sc.push is not None and t - time_offset_s >= sc.push.time_s - 1e-12:
                active = [c for c in contacts.values() if c is not None]
                v = v + _push_jump(plant, q, active, sc.push.impulse_N_s)
                events.append(WalkEvent(t, "push", "", f"{sc.push.impulse_N_s} N·s at the hip"))
                pushed = True
            # Configuration: switched by the measured normal forces, with hysteresis.
            on: dict[str, bool] = {s: measured_fy[s] > sc.contact_on * body_weight for s in _SIDES}
            for s in _SIDES:
                unloaded[s] = unloaded[s] + 1 if measured_fy[s] < sc.contact_off * body_weight else 0
            # A pad reads exactly 0 with its foot in the air: unloaded at once, no debounce.
            off: dict[str, bool] = {s: unloaded[s] >= sc.switch_off_steps or measured_fy[s] == 0.0
                                    for s in _SIDES}
            new = configuration
            if configuration.endswith("_support"):
                stance = configuration.split("_")[0]
                other = "left" if stance == "right" else "right"
                if on[other]:
                    new = f"double_{other}_leading"
            else:
                lead = configuration.split("_")[1]
                trail = "left" if lead == "right" else "right"
                if off[trail]:
                    new = f"{lead}_support"
                elif off[lead] and on[trail]:
                    new = f"{trail}_support"
            if new != configuration:
                events.append(WalkEvent(t, "phase", "", new))
                configuration = new
            hq, hv = [*hq[1:], q.copy()], [*hv[1:], v.copy()]
            q_meas = hq[0] + sc.angle_noise_rad * rng.standard_normal(plant.nq)
            v_meas = hv[0] + sc.rate_noise_rad_s * rng.standard_normal(plant.nq)
            tau, tau_nom = controller(t, q_meas, v_meas, configuration, pads)
            tau = np.ascontiguousarray(tau, dtype=float)
            active = [c for c in contacts.values() if c is not None]
            arrays = contact_arrays(plant, active)
            q_start, v_start = q.copy(), v.copy()
            if k < n_steps:
                forces, cop = _take_step(q, v, tau, arrays, q_start)
                # A tangential landing (module docstring) holds if the ground pushes on the foot
                # through the step with its contact: tried, kept or taken again without.
                for s in soft:
                    trial = _landed(plant, q_start, contacts, s, sc.foot)
                    held = [c for c in trial.values() if c is not None]
                    trial_arrays = contact_arrays(plant, held)
                    # The residual approach speed (the held torques' O(h²), ~1e-4 m/s) stopped by
                    # the contact's impulse, not left to its stabilisation's 50 ms.
                    q_try = q_start.copy()
                    v_try = _impact(plant, q_start, v_start, held)
                    trial_forces, trial_cop = _take_step(q_try, v_try, tau, trial_arrays, q_start)
                    if trial_forces[_SIDES.index(s), 1] >= 0.0:
                        contacts, arrays, since[s] = trial, trial_arrays, t
                        q[:], v[:], forces, cop = q_try, v_try, trial_forces, trial_cop
                        active = held
                        events.append(WalkEvent(t, "heel_strike", s, "tangential"))
                # Toe off (module docstring): one of two feet whose ground force pulls at the step's
                # start leaves the ground now, and the step is taken again without it — not within
                # MIN_STANCE_S of either foot's strike (the impact's transient).
                settled = all(t - since[x] >= MIN_STANCE_S - 1e-12 for x in _SIDES)
                lifting = [s for i, s in enumerate(_SIDES) if contacts[s] is not None and forces[i, 1] < 0.0]
                if len(active) == 2 and settled and lifting:
                    s = min(lifting, key=lambda x: forces[_SIDES.index(x), 1])
                    events.append(WalkEvent(t, "toe_off", s, f"F_y {forces[_SIDES.index(s), 1]:.1f} N"))
                    contacts[s], armed[s] = None, False
                    q[:], v[:] = q_start, v_start
                    active = [c for c in contacts.values() if c is not None]
                    arrays = contact_arrays(plant, active)
                    forces, cop = _take_step(q, v, tau, arrays, q_start)
            else:
                forces, cop = rec["F"][-1], rec["cop"][-1]
            flags = np.array(contact_flags(q_start, arrays.kinds, arrays.friction, arrays.soles, forces, cop,
                                           p))
            fy = forces[:, 1]
            total = float(fy.sum())
            loaded = np.where(fy > 0, fy * np.nan_to_num(cop), 0.0)
            # The ZMP of a body the ground hardly carries (a flicker of force, a pull) is no point
            # of the floor worth drawing: undefined below ZMP_MIN_LOAD body weights.
            zmp = float(np.nansum(loaded) / total) if total > ZMP_MIN_LOAD * body_weight else math.nan
            P0 = plant.point_positions(q_start)
            stance_x = [P0[plant.point_names.index(f"{c.side[0]}_{pt}"), 0]
                        for c in active for pt in ("heel", "toe")]
            q_d, v_d, _ = desired(t)
            for key, value in (("t", t), ("q", q_start), ("v", v_start), ("qd", q_d), ("vd", v_d),
                               ("tau", tau),
                               ("tnom", tau_nom), ("F", forces), ("cop", cop), ("zmp", zmp),
                               ("lo", min(stance_x) if stance_x else math.nan),
                               ("hi", max(stance_x) if stance_x else math.nan),
                               ("contact", _contact_codes(contacts)),
                               ("phase", _phase_code(configuration)), ("flags", flags),
                               ("rate", rate_norm(t))):
                rec[key].append(value)
            measured_fy = {s: float(fy[i]) for i, s in enumerate(_SIDES)}
            pads = np.array(forces[:, :2], dtype=float)
            if progress is not None and k % 500 == 0:
                progress(k / max(n_steps, 1))
            if flags.any() and not violated:
                violated = _violation_reason(t, flags, forces, cop, arrays.friction, P0, plant)
                events.append(WalkEvent(t, "contact_violation", _SIDES[int(np.flatnonzero(flags)[0])],
                                        violated))
                if sc.stop_on_contact_violation:
                    break
            if not np.all(np.isfinite(q)) or not np.all(np.isfinite(v)):
                status, reason = "FAILED", f"the integration diverged at t = {t:.3f} s (non-finite state)"
                events.append(WalkEvent(t, "fail", "", reason))
                break
            if np.abs(v).max() > DIVERGED_RATE:
                status, reason = "FAILED", (f"the integration diverged at t = {t:.3f} s (a rate of "
                                            f"{np.abs(v).max():.3g} rad/s or m/s, above {DIVERGED_RATE:g})")
                events.append(WalkEvent(t, "fail", "", reason))
                break
            trunk = float(q[FullCoordinate.TRUNK])
            if abs(trunk) > sc.fall_trunk_rad or q[FullCoordinate.HIP_Y] < sc.fall_hip_height_m:
                status = "FALLEN"
                reason = (f"fell at t = {t:.3f} s: trunk {math.degrees(trunk):.1f}° (limit ±"
                          f"{math.degrees(sc.fall_trunk_rad):.0f}°), hip height {q[1]:.3f} m (limit "
                          f"{sc.fall_hip_height_m:.2f} m)")
                events.append(WalkEvent(t, "fall", "", reason))
                break
            if k == n_steps:
                break
            # Landings at the new state (module docstring): once the sole reaches the ground after
            # it has cleared it by CLEARANCE_M; a tangential one is tried with the next step.
            soft = []
            for s in _SIDES:
                if contacts[s] is not None:
                    continue
                point, _ = lowest_sole_point(plant, q, s)
                if point[1] > CLEARANCE_M:
                    armed[s] = True
                if not armed[s]:
                    continue
                slow = abs(lowest_sole_point_rate(plant, q, v, s)) <= LANDING_SPEED_M_S
                if slow and abs(point[1]) <= LANDING_TOLERANCE_M:
                    soft.append(s)
                elif point[1] <= 0.0:
                    contacts = _landed(plant, q, contacts, s, sc.foot)
                    since[s] = t + sc.dt_s
                    detail = ""
                    if sc.impacts:
                        before = v.copy()
                        held = [x for x in contacts.values() if x is not None]
                        v, impulses = _plastic_impact(plant, q, v, held)
                        detail = f"|Δq̇| {float(np.abs(v - before).max()):.3f}"
                        # The landing foot's pad reads the impact: its impulse over the step it
                        # falls in, the sample's mean force, so the controller's next step knows
                        # both feet are down (measured, paper scenario: read as 0, that step's
                        # single-support torques made the trailing foot pull 60-260 N at every
                        # strike, the ZMP off the feet on 5 samples of 9865).
                        row = 0
                        for c in held:  # the landing foot's rows among the stacked impulses
                            if c.side == s:
                                break
                            row += c.rows
                        pads[_SIDES.index(s)] = impulses[row:row + 2] / sc.dt_s
                        measured_fy[s] = float(pads[_SIDES.index(s), 1])
                    events.append(WalkEvent(t + sc.dt_s, "heel_strike", s, detail))
    except (SagittalError, np.linalg.LinAlgError, FloatingPointError, ValueError) as exc:
        # A scenario that cannot be walked (an unreachable pose, a singular contact, a diverging
        # solve) ends FAILED with its reason; the samples so far are kept, aligned.
        status, reason = "FAILED", f"at t = {t:.3f} s: {exc}"
        events.append(WalkEvent(t, "fail", "", reason))
        shortest = min(len(x) for x in rec.values())
        for key in rec:
            del rec[key][shortest:]
    if violated and status == "COMPLETED":
        status, reason = "CONTACT_VIOLATED", violated
    if progress is not None:
        progress(1.0)
    arr = {k: np.array(v_) for k, v_ in rec.items()}
    return WalkRecord(arr["t"], arr["q"].T, arr["v"].T, arr["qd"].T, arr["vd"].T, arr["tau"].T, arr["tnom"].T,
                      np.moveaxis(arr["F"], 0, -1), arr["cop"].T, arr["zmp"], arr["lo"], arr["hi"],
                      arr["contact"].T, arr["phase"], arr["flags"].T, arr["rate"], mu_rad_s, tuple(events),
                      status, reason, period_s, sc.dt_s, controller_name, plant.body)


def _violation_reason(t: float, flags: FloatArray, forces: FloatArray, cop: FloatArray, friction: FloatArray,
                      points: FloatArray, plant: FullModel) -> str:
    """Why a sample's contact is not one a real foot has: the first foot with a flag, its kind and
    the numbers that break it (:func:`~sagittal.sim.integrator.contact_flags`)."""
    f = int(np.flatnonzero(flags)[0])
    side = _SIDES[f]
    fx, fy = float(forces[f, 0]), float(forces[f, 1])
    word = int(flags[f])
    if word & PULLS:
        what = f"pulls on the ground (Fy = {fy:.4g} N < 0)"
    elif word & SLIPS:
        what = (f"would slip: |Fx| = {abs(fx):.4g} N > μ Fy = {float(friction[f]) * fy:.4g} N "
                f"(|Fx|/Fy = {abs(fx) / fy:.4g}, μ = {float(friction[f]):g})")
    else:
        heel = float(points[plant.point_names.index(f"{side[0]}_heel"), 0])
        toe = float(points[plant.point_names.index(f"{side[0]}_toe"), 0])
        what = (f"has its centre of pressure off the sole (x = {float(cop[f]):.4f} m, sole "
                f"{heel:.4f} … {toe:.4f} m)")
    return (f"at t = {t:.3f} s the {side} foot {what}: a force a real foot cannot carry (the welded "
            "stance contact carried it)")


def _contact_codes(contacts: dict[str, FootContact | None]) -> list[int]:
    return [CONTACT_NAMES.index(c.kind) if c is not None else 0 for c in (contacts[s] for s in _SIDES)]


def _phase_code(configuration: str) -> int:
    if configuration.startswith("double"):
        return PHASE_NAMES.index("double_support")
    return PHASE_NAMES.index(configuration)
