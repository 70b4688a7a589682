"""The walk on the contact plant compiled (numba): the loop of :mod:`sagittal.sim.contact_walk`
with the scheduled controller's step (:mod:`sagittal.sim.compiled_controller`) inside it.

:func:`simulate_compiled_walk` takes what :func:`~sagittal.sim.walk_setup.walk_parts` makes of a
configuration and returns the same :class:`~sagittal.sim.walk_record.WalkRecord` as the Python
walk (:func:`~sagittal.sim.walk.simulate_walk`), which stays the readable reference and this
one's test oracle (``tests/sim/test_compiled_walk.py``). One compiled call, :func:`walk_loop`,
runs every step: the pad switch (:class:`~sagittal.sim.support_switch.SupportSwitch`'s
hysteresis), the sensor (:class:`~sagittal.sim.sensor.DelayLine`, the noise drawn in Python up
front from the same seeded generator, in the order the Python sensor draws it), the
controller, a push, the plant step (:func:`~sagittal.sim.contact_plant.contact_step_into`), the
sample (the desired motion, ZMP, support polygon), the floor read-outs
(:class:`~sagittal.sim.contact_walk.FootTouch`) and the end checks
(:class:`~sagittal.sim.walk_events.Diverged`, :class:`~sagittal.sim.walk_events.Fall`, an
unsolved step). The events come back as codes, and Python makes the same
:class:`~sagittal.sim.walk_record.WalkEvent` objects and end reasons from them with the Python
walk's own functions.

The loop's arrays are made once per walk, in Python (:class:`LoopArrays`: the state, the sensor's
lines, the plant's :class:`~sagittal.sim.contact_plant.ContactWork`; the controller state's
scratch), and passed as bundles (:func:`~sagittal._numba_bundle.bundle`: one reference each,
their arrays borrowed, so that a step counts no references to them), so that a step allocates
only what numba's LAPACK calls copy: the controller model's factorisation and solves
in an impact window (the plant and the support limit factorise M in their scratch); rarer steps
more (Lemke's refinement, the support limit's redistribution).

What it does not run — the welded plant, a baseline controller, the pad switch's debounces, the
controller settings :func:`~sagittal.sim.compiled_controller.check_compiled_controller` refuses —
:func:`check_compiled_walk` refuses by the :class:`~sagittal.sim.walk_setup.WalkConfig` field
that asks for it (a :class:`~sagittal.errors.ParameterError`).
"""

from __future__ import annotations

import math
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, NamedTuple

import numba as nb
import numpy as np

from sagittal._numba_bundle import Bundle, bundle
from sagittal.control.walk_controller import CONFIGURATIONS, WalkController
from sagittal.conventions import LEG_COORDINATES, SIDES, FloatArray, FullCoordinate
from sagittal.errors import ParameterError
from sagittal.model.kernels import full as _k
from sagittal.sim.compiled_contact import HEEL_POINT, ROLLING, TOE_POINT, sole_arrays
from sagittal.sim.compiled_controller import (
    MotionTables,
    configuration_code,
    controller_state,
    controller_step_into,
    controller_tables,
    desired_into,
)
from sagittal.sim.contact_plant import (
    DEFAULT_DRIFT_RATE,
    STEP_OK,
    ContactStep,
    ContactWork,
    contact_step_into,
    new_contact_work,
)
from sagittal.sim.contact_walk import TOUCH_STEPS, ContactWalk, push_event, touch_event
from sagittal.sim.setup_cache import derived
from sagittal.sim.support_switch import SupportSwitch
from sagittal.sim.walk_events import DIVERGED_RATE, Diverged, Ending, Fall, WalkState
from sagittal.sim.walk_record import CONTACT_NAMES, WalkEvent, WalkRecord
from sagittal.sim.walk_recorder import ZMP_MIN_LOAD, walk_record

if TYPE_CHECKING:
    from sagittal.control.cycle_table import CycleMotion
    from sagittal.model.planar import FullModel
    from sagittal.sim.walk_setup import WalkConfig, WalkParts, _Start

__all__ = ["LoopArrays", "Samples", "WalkArrays", "check_compiled_walk", "simulate_compiled_walk",
           "walk_loop"]

_NQ, _NU = 13, 10
#: Event codes of :func:`walk_loop` (column 1 of its events).
_PHASE, _LANDED, _LIFTED, _PUSH = 0, 1, 2, 3
#: End codes of :func:`walk_loop`.
_COMPLETED, _UNSOLVED, _DIVERGED, _FALLEN = 0, 1, 2, 3
_TRUNK, _HIP_Y = int(FullCoordinate.TRUNK), int(FullCoordinate.HIP_Y)
_LEGS = np.arange(LEG_COORDINATES.start, LEG_COORDINATES.stop)
_ROLLING_CODE = CONTACT_NAMES.index("rolling")
_NONE_CODE = CONTACT_NAMES.index("none")
#: The recorded phase code (:class:`~sagittal.conventions.Phase`) of each configuration code.
_PHASE_CODE = np.array([c.phase.code for c in CONFIGURATIONS], dtype=np.int64)


class WalkArrays(NamedTuple):
    """The loop's settings and start as arrays (:func:`walk_loop`).

    Attributes
    ----------
    q0, v0 : ndarray, shape (13,)
    noise : ndarray, shape (n + 1, 2, 13)
        Per step the sensor's noise on (q, q̇) [rad, m; rad/s, m/s] (zeros without noise).
    push : ndarray, shape (13,)
        The push's generalized force over its step [N] (zeros: none) ...
    push_step : int
        ... and its step (−1: none).
    soles, params : ndarray
        The plant's soles and parameter vector.
    settings : ndarray, shape (13,)
        dt [s], the start's gait-clock time [s], steps n, delay [steps], μ, floor height [m],
        drift rate [1/s], switch on [N], off [N], off steps, fall trunk [rad], fall hip height [m],
        the body's weight [N].
    configuration : int
        The switch's first configuration code.
    pads0 : ndarray, shape (2, 2)
        The pads' (Fx, Fy) [N] before the first step (``WalkState.start``).
    on0 : ndarray of bool, shape (2,)
        Which feet stand on the floor at the start.
    shapes, friction, still : ndarray, shapes (2,), (2,), (13,)
        The contact step's soles (both rolling), μ per foot and the zero generalized force of a
        step without the push: made once, not per step.
    """

    q0: FloatArray
    v0: FloatArray
    noise: FloatArray
    push: FloatArray
    push_step: int
    soles: FloatArray
    params: FloatArray
    settings: FloatArray
    configuration: int
    pads0: FloatArray
    on0: np.ndarray
    shapes: np.ndarray
    friction: FloatArray
    still: FloatArray


class Samples(NamedTuple):
    """The record's series as the loop fills them, sample-major (``walk_recorder.SERIES``)."""

    t: FloatArray
    q: FloatArray
    v: FloatArray
    qd: FloatArray
    vd: FloatArray
    tau: FloatArray
    tnom: FloatArray
    F: FloatArray
    cop: FloatArray
    zmp: FloatArray
    lo: FloatArray
    hi: FloatArray
    contact: np.ndarray
    phase: np.ndarray
    flags: np.ndarray
    rate: FloatArray

    @classmethod
    def empty(cls, n: int) -> Samples:
        """Room for n samples."""
        f, i = np.zeros, np.int64
        return cls(f(n), f((n, _NQ)), f((n, _NQ)), f((n, _NQ)), f((n, _NQ)), f((n, _NU)), f((n, _NU)),
                   f((n, 2, 3)), f((n, 2)), f(n), f(n), f(n), np.zeros((n, 2), dtype=i),
                   np.zeros(n, dtype=i), np.zeros((n, 2), dtype=i), f(n))


class LoopArrays(NamedTuple):
    """The loop's arrays, made once per walk (its steps make none of their own), from the walk's
    start (:meth:`of`).

    Attributes
    ----------
    q, v : ndarray, shape (13,)
        The state, the start's; ``q1``, ``v1`` the plant step's end state (swapped in after it).
    pads : ndarray, shape (2, 2)
        The pads' (Fx, Fy) [N], the start's.
    line_q, line_v : ndarray, shape (d + 1, 13)
        The sensor's delay lines, filled with the start; ``sensed_q``, ``sensed_v`` (13,) its
        readings.
    desired : ndarray, shape (3, 13)
        The desired motion's scratch.
    tau, tau_nom : ndarray, shape (10,)
        The controller's torques and their nominal part.
    work : ContactWork
        The plant step's workspace.
    read : ndarray, shape (2, 4)
        The plant step's floor read-out, set to what the last sample repeats if there is no step
        (the start's pads, NaN centres of pressure, no sliding).
    on : ndarray of bool, shape (2,)
        Whether each foot touches, the start's.
    unloaded, pending : ndarray of int64, shape (2,)
        The pad switch's unloaded steps and the read-outs' pending ones.
    """

    q: FloatArray
    v: FloatArray
    pads: FloatArray
    line_q: FloatArray
    line_v: FloatArray
    sensed_q: FloatArray
    sensed_v: FloatArray
    desired: FloatArray
    tau: FloatArray
    tau_nom: FloatArray
    work: ContactWork
    q1: FloatArray
    v1: FloatArray
    read: FloatArray
    on: np.ndarray
    unloaded: np.ndarray
    pending: np.ndarray

    @classmethod
    def of(cls, wa: WalkArrays) -> LoopArrays:
        """The arrays of a walk that starts as ``wa`` says."""
        d = int(wa.settings[3])
        read = np.empty((2, 4))
        read[:, :2], read[:, 2], read[:, 3] = wa.pads0, np.nan, 0.0
        return cls(wa.q0.copy(), wa.v0.copy(), wa.pads0.copy(), np.tile(wa.q0, (d + 1, 1)),
                   np.tile(wa.v0, (d + 1, 1)), np.empty(_NQ), np.empty(_NQ), np.empty((3, _NQ)),
                   np.empty(_NU), np.empty(_NU), new_contact_work(), np.empty(_NQ), np.empty(_NQ), read,
                   wa.on0.copy(), np.zeros(2, np.int64), np.zeros(2, np.int64))


# --- the loop's parts --------------------------------------------------------------------------------
@nb.njit(cache=True)
def _event(events, count, t, kind, what):
    """Event ``count`` (t [s], its code, a configuration code or a side); the new count."""
    events[count, 0], events[count, 1], events[count, 2] = t, kind, what
    return count + 1


@nb.njit(cache=True)
def _switch(code, fy, unloaded, on_n, off_n, off_steps):
    """The pad switch's next configuration code (``SupportSwitch._switch``, no debounces)."""
    for s in range(2):
        unloaded[s] = unloaded[s] + 1 if fy[s] < off_n else 0
    if code < 2:
        if fy[1 - code] > on_n:
            return 2 + (1 - code)  # the other foot leads
        return code
    lead, trail = code - 2, 1 - (code - 2)
    if unloaded[trail] >= off_steps or fy[trail] == 0.0:  # the trailing foot is off
        return lead
    if (unloaded[lead] >= off_steps or fy[lead] == 0.0) and fy[trail] > on_n:
        return trail
    return code


@nb.njit(cache=True)
def _touch(on, pending, fy, t, dt, events, count):
    """The floor read-outs' landings and lift-offs (``FootTouch.update``) appended to ``events``;
    their new count."""
    for s in range(2):
        touching = fy[s] > 0.0
        pending[s] = pending[s] + 1 if touching != on[s] else 0
        if pending[s] >= TOUCH_STEPS:
            on[s], pending[s] = touching, 0
            count = _event(events, count, t - (TOUCH_STEPS - 1) * dt, _LANDED if touching else _LIFTED, s)
    return count


@nb.njit(cache=True)
def _record(out, k, t, q, v, mt, tau, tau_nom, read, code, params, weight, desired):
    """Sample k (``ContactWalk._record``, ``WalkRecorder.add_sample``): the state at t, the step's
    floor read-out ``read`` (2, 4) (per foot Fx, Fy [N], centre of pressure [m], sliding speed);
    ``desired`` (3, 13) scratch for the desired motion."""
    forces, cop = read[:, :2], read[:, 2]
    desired_into(mt, t, desired)
    q_d, v_d = desired[0], desired[1]
    out.t[k], out.q[k], out.v[k], out.qd[k], out.vd[k] = t, q, v, q_d, v_d
    out.tau[k], out.tnom[k], out.cop[k], out.phase[k] = tau, tau_nom, cop, _PHASE_CODE[code]
    out.F[k, :, :2], out.F[k, :, 2] = forces, 0.0
    points = _k.point_positions(q, params)
    total, loaded, lo, hi = forces[0, 1] + forces[1, 1], 0.0, math.inf, -math.inf
    for s in range(2):
        on = forces[s, 1] > 0.0
        out.contact[k, s] = _ROLLING_CODE if on else _NONE_CODE
        if on:
            loaded += forces[s, 1] * (0.0 if math.isnan(cop[s]) else cop[s])
            lo = min(lo, points[HEEL_POINT[s], 0], points[TOE_POINT[s], 0])
            hi = max(hi, points[HEEL_POINT[s], 0], points[TOE_POINT[s], 0])
    out.zmp[k] = loaded / total if total > ZMP_MIN_LOAD * weight else math.nan
    out.lo[k], out.hi[k] = (lo, hi) if hi >= lo else (math.nan, math.nan)
    rate = 0.0
    for j in _LEGS:
        rate += abs(v_d[j])
    out.rate[k] = rate


@nb.njit(cache=True)
def _ending(q, v, settings):
    """:data:`_DIVERGED` (``Diverged``), :data:`_FALLEN` (``Fall``) or :data:`_COMPLETED` (walking on)."""
    fastest = 0.0
    for i in range(q.shape[0]):
        if not (math.isfinite(q[i]) and math.isfinite(v[i])):
            return _DIVERGED
        fastest = max(fastest, abs(v[i]))
    if fastest > DIVERGED_RATE:
        return _DIVERGED
    if abs(q[_TRUNK]) > settings[10] or q[_HIP_Y] < settings[11]:
        return _FALLEN
    return _COMPLETED


@nb.njit(cache=True)
def _plant_step(wa, work, q, v, tau, pushed, q1, v1, read):
    """One step of the contact plant from (q, v) under τ (and the push), in the workspace ``work``
    (:class:`~sagittal.sim.contact_plant.ContactWork`): (q, q̇) after it into q1, v1 (13,), the
    floor read-out into ``read`` (2, 4) (:func:`~sagittal.sim.contact_plant.contact_step_into`'s
    ``forces``: per foot Fx, Fy [N], centre of pressure [m], sliding speed [m/s]); (status, LCP
    residual)."""
    return contact_step_into(q, v, tau, wa.push if pushed else wa.still, wa.shapes, wa.soles, wa.friction,
                             wa.settings[5], wa.params, wa.settings[0], wa.settings[6], work, q1, v1, read)


@nb.njit(cache=True)
def walk_loop(tb, st, mt, wa, la, out, events):
    """The walk (``ContactWalk.run``): switch → sensor → controller → (push) → plant step → sample →
    read-outs → end checks, every step in one call, its arrays made once (``la``; a step allocates
    only an impact window's LAPACK calls: module notes); the NamedTuples as they are or bundled.

    Parameters
    ----------
    tb : ControllerTables
    st : ControllerState
    mt : MotionTables
        The plant's desired motion (recorded).
    wa : WalkArrays
    la : LoopArrays
        Of ``wa`` (:meth:`LoopArrays.of`), used up by the walk.
    out : Samples
        Filled with the samples.
    events : ndarray, shape (E, 3)
        Filled with (time [s], event code, configuration code or side) per event.

    Returns
    -------
    last, count : int
        The last sample's index, the events' count.
    end : int
        The end code (:data:`_COMPLETED`, …).
    status, residual : int, float
        An unsolved step's status and LCP residual.
    q, v : ndarray, shape (13,)
        The state the end checks read (copies).
    """
    dt, offset, n, d = wa.settings[0], wa.settings[1], int(wa.settings[2]), int(wa.settings[3])
    q, v, q1, v1, pads, read = la.q, la.v, la.q1, la.v1, la.pads, la.read  # the rest read as la.*
    code, count, nxt = wa.configuration, 0, 0
    for k in range(n + 1):
        t = offset + k * dt
        new = _switch(code, pads[:, 1], la.unloaded, wa.settings[7], wa.settings[8], wa.settings[9])
        if new != code:
            code, count = new, _event(events, count, t, _PHASE, new)
        la.line_q[nxt], la.line_v[nxt] = q, v  # the sensor's delay line, then its noise
        nxt = (nxt + 1) % (d + 1)
        for i in range(_NQ):
            la.sensed_q[i] = la.line_q[nxt, i] + wa.noise[k, 0, i]
            la.sensed_v[i] = la.line_v[nxt, i] + wa.noise[k, 1, i]
        controller_step_into(tb, st, t, la.sensed_q, la.sensed_v, code, pads, la.tau, la.tau_nom)
        status, residual = STEP_OK, 0.0
        if k < n:  # the last sample repeats the last step's read-outs
            if k == wa.push_step:
                count = _event(events, count, t, _PUSH, 0)
            status, residual = _plant_step(wa, la.work, q, v, la.tau, k == wa.push_step, q1, v1, read)
        _record(out, k, t, q, v, mt, la.tau, la.tau_nom, read, code, wa.params, wa.settings[12], la.desired)
        if status != STEP_OK:
            return k, count, _UNSOLVED, status, residual, q1.copy(), v1.copy()
        count = _touch(la.on, la.pending, read[:, 1], t, dt, events, count)
        if k < n:
            q, q1, v, v1 = q1, q, v1, v  # the step's end is the next start
        pads[:, :] = read[:, :2]
        end = _ending(q, v, wa.settings)
        if end != _COMPLETED:
            return k, count, end, status, residual, q.copy(), v.copy()
    return n, count, _COMPLETED, STEP_OK, 0.0, q.copy(), v.copy()


# --- Python side ---------------------------------------------------------------------------------------
#: What the compiled walk runs, by WalkConfig field: (field, the value it needs, in words).
_NEEDS = (("plant", "contact", "'contact' (the compiled walk runs the contact plant)"),
          ("controller", "scheduled", "'scheduled' (the compiled walk runs the scheduled controller)"),
          ("foot", "rolling", "'rolling' (the compiled walk stands on the rolling soles)"),
          ("start", "single_support", "'single_support' (no planned start in the compiled walk)"),
          ("filter_hz", 0.0, "0 (the compiled walk feeds the angles unfiltered)"),
          ("phase_reset_ms", 0.0, "0 (no phase reset in the compiled walk)"),
          ("nominal", "exact", "'exact' (the compiled walk reads the nominal torques' table)"),
          ("calibrate_mass", False, "false (no mass calibration in the compiled walk)"))


def check_compiled_walk(config: WalkConfig) -> None:
    """Refuse a configuration the compiled walk does not run (module docstring).

    Raises
    ------
    ParameterError
        Naming the first :class:`~sagittal.sim.walk_setup.WalkConfig` field that asks for it.
    """
    for name, needed, expected in _NEEDS:
        if getattr(config, name) != needed:
            raise ParameterError(name, getattr(config, name), expected)


def _start_arrays(plant: FullModel, start: _Start) -> tuple[WalkState, float, FloatArray, FloatArray]:
    """(the walk's first state, the body's weight [N], the plant's soles and parameter vector) of a
    plant and its start: what :func:`_walk_arrays` reads of them (the loop writes none of it)."""
    state = WalkState.start(plant, start.q, start.v, start.contacts)
    return (state, plant.total_mass_kg * plant.gravity_m_s2, sole_arrays(plant),
            np.asarray(plant.parameter_vector, dtype=float))


def _walk_arrays(parts: WalkParts, scenario_noise: FloatArray, n: int) -> WalkArrays:
    """The loop's :class:`WalkArrays` of a walk's parts."""
    sc = parts.scenario
    # Once per plant and start (derived): a study's walks of one set-up share them.
    state, weight, soles, params = derived(_start_arrays, parts.plant, parts.start)
    push, push_step = np.zeros(_NQ), -1
    if sc.push is not None:
        push[[FullCoordinate.HIP_X, FullCoordinate.HIP_Y]] = np.divide(sc.push.impulse_N_s, sc.dt_s)
        offset = parts.start.time_s
        # The first step from a time at or after the push's (ContactWalk._push_force).
        push_step = next((k for k in range(n) if offset + k * sc.dt_s - offset >= sc.push.time_s - 1e-12),
                         -1)
    mu = parts.start.contacts[0].friction_coefficient if parts.start.contacts else 0.8
    settings = np.array([sc.dt_s, parts.start.time_s, n, round(sc.sensor_delay_s / sc.dt_s), mu, 0.0,
                         DEFAULT_DRIFT_RATE, sc.contact_on * weight, sc.contact_off * weight,
                         sc.switch_off_steps, sc.fall_trunk_rad, sc.fall_hip_height_m, weight])
    first = SupportSwitch.on(state.contacts, settings[7], settings[8], sc.switch_off_steps).configuration
    return WalkArrays(state.q, state.v, scenario_noise, push, push_step, soles, params, settings,
                      configuration_code(first),
                      state.pads.copy(), np.array([state.contacts[s] is not None for s in SIDES]),
                      np.full(2, ROLLING, dtype=np.int64), np.full(2, mu), np.zeros(_NQ))


def _noise(parts: WalkParts, n: int) -> FloatArray:
    """(n + 1, 2, 13): the sensor's noise on (q, q̇) per step, drawn from its seeded generator in
    the order :class:`~sagittal.sim.sensor.Sensor` draws it (q's 13 normals, then q̇'s, each step)."""
    sc = parts.scenario
    if sc.angle_noise_rad == 0.0 and sc.rate_noise_rad_s == 0.0:
        return np.zeros((n + 1, 2, _NQ))
    z = np.random.default_rng(sc.seed).standard_normal((n + 1, 2, _NQ))
    # One pass over the draws, each by its row's noise (broadcast): the sensor's products (noise × normal).
    z *= np.array([[sc.angle_noise_rad], [sc.rate_noise_rad_s]])
    return z


def _controller_bundles(controller: WalkController) -> tuple[Bundle, Bundle]:
    """The bundles of a controller's tables (:func:`controller_tables`) and of its cycle's motion
    (theirs)."""
    tables = controller_tables(controller)
    return bundle(tables), bundle(tables.motion)


def _motion_bundle(cycle: CycleMotion) -> Bundle:
    """The bundle of a cycle's :class:`MotionTables`."""
    return bundle(MotionTables.of(cycle))


def _events(parts: WalkParts, events: FloatArray) -> list[WalkEvent]:
    """The loop's event codes as the Python walk's events."""
    out = []
    for t, kind, what in events:
        if kind == _PHASE:
            out.append(WalkEvent(float(t), "phase", "", CONFIGURATIONS[int(what)].value))
        elif kind == _PUSH:
            assert parts.scenario.push is not None
            out.append(push_event(float(t), parts.scenario.push))
        else:
            out.append(touch_event(float(t), SIDES[int(what)], kind == _LANDED))
    return out


def _end(parts: WalkParts, end: int, t: float, step: tuple[int, float, FloatArray, FloatArray]
         ) -> tuple[str, str, WalkEvent | None]:
    """(status, reason, its event) of the loop's end code at the last sample's time t, with the
    Python walk's own end checks."""
    status, residual, q, v = step
    if end == _COMPLETED:
        return "COMPLETED", "", None
    ending: Ending | None
    if end == _UNSOLVED:
        step_read = ContactStep(q, v, np.zeros((2, 2)), np.full(2, np.nan), np.zeros(2), status, residual)
        ending = ContactWalk.unsolved(step_read, t)
    else:
        state = WalkState.start(parts.plant, q, v, [])
        sc, after = parts.scenario, t + parts.scenario.dt_s
        fall = Fall(sc.fall_trunk_rad, sc.fall_hip_height_m)
        ending = Diverged.check(state, after) or fall.check(state, after)
    assert ending is not None
    return ending.status, ending.reason, ending.event


@contextmanager
def _interrupts_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM held until the block ends (then delivered): numba's dispatcher runs
    Python while it loads a function from its cache, and an interrupt raised there comes out as a
    SystemError, not as the KeyboardInterrupt the command line answers (the loop itself takes a
    fraction of a second)."""
    held = {signal.SIGINT, signal.SIGTERM}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def simulate_compiled_walk(parts: WalkParts, mu_rad_s: float, controller_name: str = "scheduled"
                           ) -> WalkRecord:
    """The walk of ``parts`` (:func:`~sagittal.sim.walk_setup.walk_parts`), compiled: the record
    :func:`~sagittal.sim.walk.simulate_walk` gives for the same parts (module docstring).

    Parameters
    ----------
    parts : WalkParts
        Of a configuration :func:`check_compiled_walk` accepts.
    mu_rad_s : float
        Eq. (28)'s bound, recorded.
    controller_name : str

    Returns
    -------
    WalkRecord

    Raises
    ------
    ParameterError
        Parts the compiled walk does not run (the controller's refused settings, the pad
        switch's debounces, a planned start).
    """
    sc, controller = parts.scenario, parts.controller
    if not isinstance(controller, WalkController):
        raise ParameterError("controller", type(controller).__name__,
                             "a WalkController (controller = 'scheduled')")
    if sc.plant != "contact":
        raise ParameterError("plant", sc.plant, "'contact' (the compiled walk runs the contact plant)")
    for name in ("min_swing_s", "min_double_s"):
        if getattr(sc, name) != 0.0:
            raise ParameterError(name, getattr(sc, name), "0 (no debounce in the compiled walk)")
    if parts.truth.start is not None:
        raise ParameterError("start", "standing", "'single_support' (no planned start in the compiled walk)")
    n = round(sc.duration_s / sc.dt_s)
    # The tables once per controller and per cycle (derived: the loop writes none of them), so that
    # a study's walks of one set-up (walk_parts' shared) read them once.
    tables, cycle = derived(_controller_bundles, controller)
    # The plant's desired motion is the controller's cycle, unless the walk gave it another.
    own = parts.truth.cycle is controller.table.motion
    motion = cycle if own else derived(_motion_bundle, parts.truth.cycle)
    out, events = Samples.empty(n + 1), np.zeros((4 * (n + 1), 3))
    arrays = _walk_arrays(parts, _noise(parts, n), n)
    with _interrupts_deferred():
        last, count, end, status, residual, q, v = walk_loop(
            tables, bundle(controller_state(controller.delay_steps)), motion, bundle(arrays),
            bundle(LoopArrays.of(arrays)), bundle(out), events)
    series = {name: getattr(out, name)[:last + 1] for name in Samples._fields}
    status_name, reason, ending = _end(parts, end, float(out.t[last]), (status, residual, q, v))
    found = _events(parts, events[:count]) + ([ending] if ending is not None else [])
    return walk_record(series, parts.plant, found, status_name, reason, mu_rad_s, parts.period_s, sc.dt_s,
                       controller_name)
