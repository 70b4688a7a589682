"""The scheduled walk controller's step compiled (numba): the same equations as
:class:`~sagittal.control.walk_controller.WalkController`, on its tables as plain arrays.

:func:`controller_tables` reads a made :class:`WalkController` into :class:`ControllerTables`
(the cycle's motion, nominal torques and their rates and event offsets, the four
configurations' channels, the controller model's parameters and soles) and
:func:`controller_step` is one call of the controller on them, with its state in
:class:`ControllerState`'s arrays (:func:`controller_step_into` the same into caller-owned torque
arrays, the compiled walk's call: its scratch is the state's, so that it allocates only the
impact window's factorisation and solves). :class:`CompiledWalkController` wraps the two as a
:data:`~sagittal.sim.walk.WalkControllerFn`, so that it runs in the Python walk too (the
per-call test: ``tests/sim/test_compiled_controller.py``).

What it computes, as the Python controller's ``__call__``: the landing extension (a late
landing's single support extended), the sensed heel strike, the torque configuration (with
touch sensing on the controller model's soles), the ZOH-consistent nominal torque, the impact
window's plastic impact projection of the measured and desired rates, the channels' correction
through the delay predictor with the shared integral, and in double support the support limit
(:class:`~sagittal.control.support_limits.SupportLimits` on two rolling feet: the internal-force
redistribution, else the carried nearest torques, each a least-distance programme, by
Lawson–Hanson NNLS (:func:`nnls`) or, for the one internal force two rolling feet have, in closed
form (:func:`least_distance_1d`)). Settings it does not implement are refused when the tables are
made (:func:`check_compiled_controller`, a :class:`~sagittal.errors.ParameterError` naming the
setting): a planned start, the complementary filter, the flat sole's ankle limit, the phase
reset, per-configuration integrals, a nominal source other than the exact table, a flat
leading foot in the support limit.

Configurations are codes: the index in :data:`~sagittal.control.walk_controller.CONFIGURATIONS`
(0 right support, 1 left support, 2 double right leading, 3 double left leading), so that a
configuration's stance side is ``code % 2`` (0 right, 1 left) and it is double when ``code >= 2``.

The compiled functions take the tables and the state as NamedTuples or as their bundles
(:func:`~sagittal._numba_bundle.bundle`, one reference for all their arrays), which the walk and
:class:`CompiledWalkController` pass. ``model`` in the helpers is the tables, of which they read
the controller model's arrays (``params``, ``soles``, ``friction``, ``settings``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from sagittal._numba_bundle import bundle, item
from sagittal.control.arm_servo import ARM_JOINTS
from sagittal.control.cycle_table import CycleMotion, CycleTable
from sagittal.control.nominal_sources import ExactNominal
from sagittal.control.support_limits import CARRIED, REGULARISATION
from sagittal.control.walk_controller import CONFIGURATIONS, WalkController
from sagittal.conventions import Configuration, FloatArray
from sagittal.errors import ParameterError
from sagittal.interpolation import QUINTIC_HERMITE
from sagittal.model.contact import FootContact
from sagittal.model.kernels import full as _k
from sagittal.model.planar import FullModel
from sagittal.sim.compiled_contact import (
    ANKLE_POINT,
    FOOT_ANGLE,
    KKT_WORK_SHAPE,
    ROLLING,
    TREE_PARENT,
    backward_upper_columns,
    cholesky_columns,
    cholesky_upper,
    contact_terms_into,
    forward_upper,
    sole_arrays,
    sole_height,
    tree_ltdl,
    tree_solve,
    tree_solve_transposed,
    work_block,
)

__all__ = ["CompiledWalkController", "ControllerState", "ControllerTables", "MotionTables",
           "check_compiled_controller", "configuration_code", "controller_state", "controller_step",
           "controller_step_into", "controller_tables", "desired_state", "internal_forces",
           "least_distance_1d", "nnls"]

_NQ, _NU = 13, 10
#: The arm joints' torque indices (:data:`~sagittal.control.arm_servo.ARM_JOINTS`).
_ARM_JOINTS = np.ascontiguousarray(ARM_JOINTS, dtype=np.int64)
#: The rate tables' keys in :attr:`ControllerTables.rate` (the nominal, then either foot alone).
_RATE_KEYS = ("nominal", "right_support", "left_support")


def configuration_code(configuration: str | Configuration) -> int:
    """The code (module docstring) of a configuration."""
    return CONFIGURATIONS.index(Configuration(configuration))


class MotionTables(NamedTuple):
    """A cycle's desired motion on its M samples as arrays (:func:`desired_state` reads it).

    Attributes
    ----------
    period_s, spacing_s, stride_m : float
        The cycle's period, its samples' spacing T / M [s] and base advance [m].
    q, qd, qdd : ndarray, shape (13, M)
    coefficients : ndarray, shape (M, 15, 13)
        Per interval i (samples i to i + 1) its quintic's coefficients c (rows 0–5, powers of the
        fraction s), k c_k (rows 6–10, of q̇ step) and k (k − 1) c_k (rows 11–14, of q̈ step²), as
        :func:`_quintic` forms them: made once here, so that a step only sums powers of s.
    """

    period_s: float
    spacing_s: float
    stride_m: float
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    coefficients: FloatArray

    @classmethod
    def of(cls, cycle: CycleMotion) -> MotionTables:
        """The arrays of ``cycle``."""
        q, qd, qdd = (np.ascontiguousarray(x, dtype=float) for x in (cycle.q, cycle.qd, cycle.qdd))
        spacing, stride = float(cycle.period_s / cycle.samples), float(cycle.stride_m)
        return cls(float(cycle.period_s), spacing, stride, q, qd, qdd,
                   _coefficient_table(q, qd, qdd, stride, spacing))


class ControllerTables(NamedTuple):
    """A :class:`WalkController` as arrays (module docstring); M samples of the cycle.

    Attributes
    ----------
    motion : MotionTables
        The cycle's desired motion.
    configuration : ndarray of int64, shape (M,)
        Its configuration codes.
    tau : ndarray, shape (3, 10, M)
        τ_nom [N·m]: the nominal table, then the right and the left foot alone.
    rate, acc : ndarray, shape (3, 10, M)
        Their τ̇, τ̈; ``limits`` (3, 3, 10, M) their left limits (τ, τ̇, τ̈).
    jerk : ndarray, shape (13, M)
        B τ̇_nom (:attr:`~sagittal.control.cycle_table.NominalTorques.driven_jerk`).
    event : ndarray of bool, shape (M,)
        The contact events' samples; ``event_jerk`` (13, M) and ``event_torque`` (10, M) their
        offsets (B⁻ τ̇⁻, D), zero elsewhere.
    strikes : ndarray of int64
        The planned heel strikes' samples.
    channel_of : ndarray of int64, shape (4, MAX_CHANNELS)
        Per configuration code its channels' indices into the next five tuples (−1: none).
    outputs, torque_maps, gains, transitions, inputs : tuple of ndarray
        Per channel C (m, 13), E (10, n), K (M, n, 3 m), A_d (M, 3 m, 3 m), B_d (M, 3 m, n).
    nonzero_columns, nonzero_values : ndarray, shape (channels, 3, 13, w)
        Per channel the nonzero entries of C, Eᵀ and E by row (:func:`_nonzeros`: the columns, −1
        past a row's last, and the values; rows past a matrix's own are −1): C and E select
        coordinates and torques, so the products read one entry a row instead of 13 or 10.
    felt : ndarray of int64
        Per channel how many leading entries of its augmented error reach the torque: 2 m when the
        integrals feed neither the gains nor the errors' prediction (the time-varying single
        supports: their products skip exact zeros), else 3 m.
    params, soles : ndarray
        The controller model's parameter vector and soles
        (:func:`~sagittal.sim.compiled_contact.sole_arrays`).
    friction : ndarray, shape (13, 13)
        Its viscous friction matrix B (generated ``friction_matrix``; constant), made once.
    settings : ndarray, shape (13,)
        dt [s], delay [steps], landing extension [s], impact window [s], touch tolerance [m]
        (< 0: no touch sensing), support limit on (1/0), weight [N], μ of the limit, release,
        hold [s], min_load [body weights], carried [body weights], the rate errors dropped just
        after a sensed strike (1/0: ``WalkController.impact_rate_errors``).
    arm_gains : ndarray, shape (2, 4)
        The arms' servos' (k_p, k_d) (``WalkController.arm_gains``); zero: none.
    """

    motion: MotionTables
    configuration: np.ndarray
    tau: FloatArray
    rate: FloatArray
    acc: FloatArray
    limits: FloatArray
    jerk: FloatArray
    event: np.ndarray
    event_jerk: FloatArray
    event_torque: FloatArray
    strikes: np.ndarray
    channel_of: np.ndarray
    outputs: tuple[FloatArray, ...]
    torque_maps: tuple[FloatArray, ...]
    gains: tuple[FloatArray, ...]
    transitions: tuple[FloatArray, ...]
    inputs: tuple[FloatArray, ...]
    nonzero_columns: np.ndarray
    nonzero_values: FloatArray
    felt: np.ndarray
    params: FloatArray
    soles: FloatArray
    friction: FloatArray
    settings: FloatArray
    arm_gains: FloatArray


class ControllerState(NamedTuple):
    """The controller's state between calls (arrays, updated in place).

    Attributes
    ----------
    integral : ndarray, shape (13,)
        Z = ∫ (q − q_d) dt.
    sent : ndarray, shape (d, 10)
        The corrections the delay predictor carries, oldest first.
    scalars : ndarray, shape (5,)
        The last configuration code (−1: none yet), the sensed strike's time, the time both pads
        first read a load (NaN: none), whether a double-support prediction is held (1/0), the
        landing extension [s].
    predicted : ndarray, shape (2, 2)
        The model's (Fx, Fy) [N] of each foot under the last projected command.
    work : ndarray, shape (WORK_ROWS, 3 · 13)
        Scratch rows a step writes before it reads them (:func:`_feedback`'s layout), so that the
        step allocates no temporaries; not state.
    solve : ndarray, shape (SOLVE_SIZE,)
        The same for the controller model's solves (the impact projection, the support limit):
        blocks of :func:`~sagittal.sim.compiled_contact.work_block`, the ``_S_*`` offsets.
    """

    integral: FloatArray
    sent: FloatArray
    scalars: FloatArray
    predicted: FloatArray
    work: FloatArray
    solve: FloatArray


#: Rows of :attr:`ControllerState.work`: q_d, v_d, q̈_d; the augmented error x, its next value; the
#: channel's inputs (at most 10); the arm servos' torques (10), the channels' correction (10); the
#: impact window's projected rates (13). A channel has at most 13 outputs, so 3 · 13 columns hold
#: any x.
_W_QD, _W_VD, _W_X, _W_NEXT, _W_U, _W_ARMS, _W_CORRECTION, _W_RATES = 0, 1, 3, 4, 5, 6, 7, 8
WORK_ROWS = 9
#: Channels a configuration has at most: a double support's leading leg and its trailing leg's
#: two designs while it is released (:func:`~sagittal.control.tracking.double_support_channels`).
MAX_CHANNELS = 3


def _offsets(*sizes: int) -> tuple[int, ...]:
    """The offsets of consecutive blocks of these sizes, then their total."""
    return tuple(int(x) for x in np.cumsum((0, *sizes)))


# Blocks of ControllerState.solve, each used as a C-contiguous array of its shape (work_block), so
# that the products are the gemm and gemv calls of fresh arrays. Both feet rolling: the KKT
# workspace of compiled_contact.contact_terms_into (M, then its factor), J (4, 13) and J̇ q̇ (4,)
# leading foot first and a zero rate (13,); the impact: M⁻¹ Jᵀ (13, 4), J M⁻¹ Jᵀ (4, 4), J q̇ (4,),
# M⁻¹ Jᵀ y (13,); the torque maps: [z | Y] = L⁻ᵀ [rhs₀ | Jᵀ] as rows (5, 13), D⁻¹ (13,), (M⁻¹ Jᵀ)ᵀ
# (4, 13), the gaps then [λ₀ | Λ] (4, 11), S (4, 4) and its factor (4, 4), λ₀ (4,), Λ (4, 10);
# the projection: G (6, 4), its floors (6,), G Λ (6, 10), the slack (6,), the biased λ₀ (4,), the
# command (10,), its projection (10,), the pads' bias (2, 2).
(_S_KKT, _S_J, _S_DRIFT, _S_STILL, _S_MINVJT, _S_IMPACT_SCHUR, _S_JR, _S_JUMP, _S_ZY, _S_INV_D,
 _S_MINVJT_ROWS, _S_GAPS, _S_SCHUR, _S_SCHUR_FACTOR, _S_LAM_FREE, _S_LAM_MAP, _S_G, _S_FLOOR, _S_A,
 _S_SLACK, _S_LAM0, _S_COMMAND, _S_PROJECTED, _S_BIAS, SOLVE_SIZE) = _offsets(
    KKT_WORK_SHAPE[0] * KKT_WORK_SHAPE[1], 4 * _NQ, 4, _NQ, 4 * _NQ, 16, 4, _NQ, 5 * _NQ, _NQ, 4 * _NQ,
    4 * (1 + _NU), 16, 16, 4, 4 * _NU, 24, 6, 6 * _NU, 6, 4, _NU, _NU, 4)


def controller_state(delay_steps: int) -> ControllerState:
    """A reset controller's state (``WalkController.reset``)."""
    return ControllerState(np.zeros(_NQ), np.zeros((delay_steps, _NU)),
                           np.array([-1.0, math.nan, math.nan, 0.0, 0.0]), np.zeros((2, 2)),
                           np.zeros((WORK_ROWS, 3 * _NQ)), np.zeros(SOLVE_SIZE))


# --- the tables ----------------------------------------------------------------------------------
def check_compiled_controller(controller: WalkController) -> None:
    """Refuse what :func:`controller_step` does not implement (module docstring).

    Raises
    ------
    ParameterError
        Naming the controller's setting.
    """
    refused = (("start_channels", controller.start_channels is not None or controller.table.start is not None,
                "no planned start (start = 'single_support')"),
               ("estimator", controller.estimator is not None, "None (filter_hz = 0)"),
               ("soles", controller.soles is not None, "None (no flat-sole ankle limit)"),
               ("phase_reset_s", controller.phase_reset_s != 0.0, "0 (no phase reset)"),
               ("shared_integral", not controller.shared_integral, "True"),
               ("nominal", not (controller.nominal is None or isinstance(controller.nominal, ExactNominal)),
                "the exact table (nominal = 'exact')"),
               ("support_limits", controller.support_limits is not None
                and controller.support_limits.leading_kind != "rolling", "rolling feet (foot = 'rolling')"),
               ("channels", max(len(c) for c in controller.channels.values()) > MAX_CHANNELS,
                f"at most {MAX_CHANNELS} channels a configuration"))
    for name, bad, expected in refused:
        if bad:
            raise ParameterError(name, getattr(controller, name), f"{expected} in the compiled controller")


def _torque_tables(table: CycleTable) -> tuple[FloatArray, ...]:
    """(τ, τ̇, τ̈ (3, 10, M), left limits (3, 3, 10, M)) of the nominal table and either foot alone."""
    torques = table.torques
    tau = np.stack([torques.tau if key == "nominal" else torques.single[key] for key in _RATE_KEYS])
    rates = [torques.rates[key] for key in _RATE_KEYS]
    return (tau, *(np.ascontiguousarray(np.stack([r[n] for r in rates])) for n in range(3)))


def _event_tables(table: CycleTable) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """The contact events' samples (bool (M,)) and their offsets (13, M), (10, M)."""
    m = table.motion.samples
    event, jerk, torque = np.zeros(m, dtype=bool), np.zeros((_NQ, m)), np.zeros((_NU, m))
    for j, (b_rate, d) in table.torques.event_offsets.items():
        event[j], jerk[:, j], torque[:, j] = True, b_rate, d
    return event, jerk, torque


def _nonzeros(outputs: tuple[FloatArray, ...], torque_maps: tuple[FloatArray, ...]
              ) -> tuple[np.ndarray, FloatArray]:
    """:attr:`ControllerTables.nonzero_columns` and ``nonzero_values`` of the channels' C and E:
    each row's nonzero entries in column order (w the most of any row; a shorter row's columns
    end with −1). Summed in that order they give the dense row's sum exactly (the skipped
    products are zeros; finite inputs)."""
    matrices = [(C, E.T, E) for C, E in zip(outputs, torque_maps, strict=True)]
    width = max(1, *(int((A != 0.0).sum(axis=1).max(initial=0)) for m in matrices for A in m))
    columns = np.full((len(matrices), 3, _NQ, width), -1, dtype=np.int64)
    values = np.zeros((len(matrices), 3, _NQ, width))
    for c, m in enumerate(matrices):
        for a, A in enumerate(m):
            for r, row in enumerate(A):
                nz = np.flatnonzero(row)
                columns[c, a, r, :nz.size], values[c, a, r, :nz.size] = nz, row[nz]
    return columns, values


def _channel_tables(controller: WalkController) -> tuple[np.ndarray, tuple[tuple[FloatArray, ...], ...]]:
    """channel_of (4, MAX_CHANNELS) and the five per-channel tuples of :class:`ControllerTables`."""
    channel_of = np.full((4, MAX_CHANNELS), -1, dtype=np.int64)
    found: list[tuple[FloatArray, ...]] = []
    for code, name in enumerate(CONFIGURATIONS):
        for slot, c in enumerate(controller.channels[name]):
            channel_of[code, slot] = len(found)
            found.append(tuple(np.ascontiguousarray(x, dtype=float) for x in (
                c.output, c.torque_map, c.gains, c.transition, c.input_matrix)))
    return channel_of, tuple(tuple(ch[n] for ch in found) for n in range(5))


def _felt(gains: FloatArray, transition: FloatArray) -> int:
    """:attr:`ControllerTables.felt` of one channel's K (M, n, 3 m) and A_d (M, 3 m, 3 m)."""
    m = transition.shape[1] // 3
    unfelt = not gains[:, :, 2 * m:].any() and not transition[:, :2 * m, 2 * m:].any()
    return 2 * m if unfelt else 3 * m


def _settings(controller: WalkController, model: FullModel | None) -> FloatArray:
    """:attr:`ControllerTables.settings`."""
    limits, touch = controller.support_limits, controller.touch
    weight = 0.0 if model is None else model.total_mass_kg * model.gravity_m_s2
    mu = FootContact.friction_coefficient * (1.0 - (limits.friction_margin if limits else 0.0))
    return np.array([controller.dt_s, controller.delay_steps, controller.landing_extension_s,
                     controller.impact_window_s, -1.0 if touch is None else touch.tolerance_m,
                     float(limits is not None), weight, mu, limits.release if limits else 0.0,
                     limits.hold_s if limits else 0.0, limits.min_load if limits else 0.0, CARRIED,
                     float(controller.impact_rate_errors == "dropped")])


def controller_tables(controller: WalkController) -> ControllerTables:
    """The arrays of a made controller (:class:`ControllerTables`), after
    :func:`check_compiled_controller`."""
    check_compiled_controller(controller)
    models = [m for m in (controller.impact_model,
                          None if controller.touch is None else controller.touch.model,
                          None if controller.support_limits is None else controller.support_limits.model)
              if m is not None]
    if any(m is not models[0] for m in models):
        raise ParameterError("support_limits", "<another model>", "one controller model for the impact "
                             "window, the touch sensing and the support limit in the compiled controller")
    model = models[0] if models else None
    table, cycle = controller.table, controller.table.motion
    pairs = list(zip(cycle.phase, cycle.leading, strict=True))  # a code per distinct pair: M lookups
    codes = {pair: configuration_code(Configuration.of(*pair)) for pair in set(pairs)}
    configuration = np.array([codes[pair] for pair in pairs], dtype=np.int64)
    channel_of, channels = _channel_tables(controller)
    strikes = np.array([k for k in range(cycle.samples) if configuration[k] >= 2 > configuration[k - 1]],
                       dtype=np.int64)
    params = np.zeros(1) if model is None else np.asarray(model.parameter_vector, dtype=float)
    soles = np.zeros((2, 15)) if model is None else sole_arrays(model)
    friction = np.zeros((_NQ, _NQ)) if model is None else np.asarray(_k.friction_matrix(params))
    tau, rate, acc, limits = _torque_tables(table)
    event, event_jerk, event_torque = _event_tables(table)
    outputs, torque_maps, gains, transitions, inputs = channels
    jerk = np.ascontiguousarray(table.torques.driven_jerk, dtype=float)
    return ControllerTables(MotionTables.of(cycle), configuration, tau, rate, acc, limits, jerk,
                            event, event_jerk, event_torque, strikes, channel_of, outputs, torque_maps, gains,
                            transitions, inputs, *_nonzeros(outputs, torque_maps),
                            np.array([_felt(k, a) for k, a in zip(gains, transitions, strict=True)]),
                            params, soles, friction, _settings(controller, model),
                            np.zeros((2, 4)) if controller.arm_gains is None
                            else np.ascontiguousarray(controller.arm_gains, dtype=float))


# --- the cycle's tables, read ----------------------------------------------------------------------
_QH = np.ascontiguousarray(QUINTIC_HERMITE)
#: The powers' multipliers of the quintic's first and second derivatives, (6, 1) and (4, 1).
_K = np.arange(6, dtype=np.float64).reshape(6, 1)
_K2 = np.ascontiguousarray(_K[2:] * (_K[2:] - 1.0))
_D = np.ascontiguousarray(np.asarray(_k.TORQUE_DISTRIBUTION, dtype=float))
#: numpy's lstsq cutoff (rcond=None) for the impact's 17 × 17 KKT system.
_RCOND = 17 * np.finfo(float).eps


@nb.njit(cache=True, inline="always")
def _position(mt, t):
    """(sample i, next sample, fraction) of time t on the cycle (``CycleMotion.position``)."""
    m = mt.q.shape[1]
    x = (t % mt.period_s) / mt.period_s * m
    if abs(x - round(x)) < 1e-9:  # on a sample, up to rounding
        x = float(round(x))
    low = math.floor(x)
    i = int(low) % m
    return i, (i + 1) % m, x - low


@nb.njit(cache=True)
def _quintic(a0, a1, a2, b0, b1, b2, step):
    """The coefficients (15, n) of :attr:`MotionTables.coefficients` of one interval ``step`` [s]
    long from (q, q̇, q̈) at its ends (``cycle_table._quintic``, the coefficients
    :data:`~sagittal.interpolation.QUINTIC_HERMITE`'s, the same products in the same order: the
    base's x, metres from the cycle's start, loses digits to the coefficients' cancellation, so
    another order moves its rate by ~1e-11 m/s)."""
    n = a0.shape[0]
    ends = np.empty((6, n))
    ends[0], ends[1], ends[2] = a0, step * a1, step**2 * a2
    ends[3], ends[4], ends[5] = b0, step * b1, step**2 * b2
    c = _QH @ ends
    out = np.empty((15, n))
    out[:6], out[6:11], out[11:] = c, _K[1:] * c[1:], _K2 * c[2:]
    return out


@nb.njit(cache=True)
def _coefficient_table(q, qd, qdd, stride, step):
    """:attr:`MotionTables.coefficients` (M, 15, 13) of the cycle's samples (13, M)."""
    m = q.shape[1]
    out = np.empty((m, 15, q.shape[0]))
    for i in range(m):
        j = (i + 1) % m
        q_j = q[:, j].copy()
        if j == 0:  # across the cycle end: the next cycle's base x
            q_j[0] += stride
        out[i] = _quintic(q[:, i], qd[:, i], qdd[:, i], q_j, qd[:, j], qdd[:, j], step)
    return out


@nb.njit(cache=True, inline="always")
def desired_into(mt, t, out):
    """q, q̇, q̈ of the cycle at t into the rows of ``out`` (3, 13), the base advanced by the
    cycles (``CycleMotion.desired``): the powers of the interval's fraction against its
    coefficients, by loops (three BLAS calls on 6 × 13 cost five times the sums; the sums differ
    from them in the last bit, ~2e-15 m on the base's x)."""
    i, _, s = _position(mt, t)
    c = mt.coefficients[i]
    powers = (1.0, s, math.pow(s, 2.0), math.pow(s, 3.0), math.pow(s, 4.0), math.pow(s, 5.0))
    step = mt.spacing_s
    for r in range(c.shape[1]):
        x, dx, ddx = 0.0, 0.0, 0.0
        for k in range(6):
            x += powers[k] * c[k, r]
        for k in range(5):
            dx += powers[k] * c[6 + k, r]
        for k in range(4):
            ddx += powers[k] * c[11 + k, r]
        out[0, r], out[1, r], out[2, r] = x, dx / step, ddx / step**2
    out[0, 0] += math.floor(t / mt.period_s) * mt.stride_m


@nb.njit(cache=True, inline="always")
def desired_state(mt, t):
    """q, q̇, q̈ (13,) of the cycle at t, the base advanced by the cycles (``CycleMotion.desired``)."""
    out = np.empty((3, mt.q.shape[0]))
    desired_into(mt, t, out)
    return out[0], out[1], out[2]


@nb.njit(cache=True, inline="always")
def _add_velocity_offset(tb, t, hold, v_d):
    """v_d (13,) += ε = −h²/12 B τ̇_nom at t (``CycleTable.velocity_offset``, no planned start)."""
    if hold == 0.0:
        return
    i, j, s = _position(tb.motion, t)
    scale = -(hold**2 / 12.0)
    if s == 0.0 and tb.event[i]:
        for r in range(_NQ):
            v_d[r] += scale * tb.event_jerk[r, i]  # what the held torques carry in
        return
    for r in range(_NQ):
        v_d[r] += scale * ((1.0 - s) * tb.jerk[r, i] + s * tb.jerk[r, j])


@nb.njit(cache=True, inline="always")
def _nominal_torque_into(tb, t, fed, hold, tau):
    """τ_nom (10,) into ``tau``, to hold over [t, t + h] for the torque configuration ``fed`` (code,
    −1: the nominal one) (``CycleTable.nominal_torque``, no planned start)."""
    i0, _, s0 = _position(tb.motion, t)
    event = hold != 0.0 and s0 == 0.0 and tb.event[i0]
    i, j, s = _position(tb.motion, t + 0.5 * hold)
    key = 1 + fed if (fed == 0 or fed == 1) and fed != tb.configuration[i] else 0
    step = tb.motion.spacing_s
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, 3 * s**2 - 2 * s**3, s**3 - s**2
    for r in range(_NU):
        lim = tb.limits[key, :, r, j]  # the interval's own configuration's (τ, τ̇, τ̈) at its end
        x = h00 * tb.tau[key, r, i] + h10 * step * tb.rate[key, r, i] + h01 * lim[0] + h11 * step * lim[1]
        tau[r] = x - (hold**2 / 24.0) * ((1.0 - s) * tb.acc[key, r, i] + s * lim[2])
        if key == 0 and event:
            tau[r] += -(hold / 12.0) * tb.event_torque[r, i0]


@nb.njit(cache=True, inline="always")
def _touching(model, q, side):
    """Whether the ``side`` (0, 1) sole's lowest point lies within the touch tolerance of the floor
    (``TouchSensing.touching``)."""
    points = _k.point_positions(q, model.params)
    theta = 0.0
    for j in range(_NQ):
        theta += FOOT_ANGLE[side, j] * q[j]
    h = sole_height(model.soles[side], theta)[0]
    return abs(points[ANKLE_POINT[side], 1] - h) <= model.settings[4]


@nb.njit(cache=True, inline="always")
def _fed(model, code, nominal, pads, q):
    """The configuration whose nominal torques to feed: a single support's only while the other
    foot's pad reads nothing and it does not touch the floor, else −1 (``_torque_configuration``)."""
    if code >= 2 or code == nominal:
        return code
    other = 1 - code
    if pads[other, 1] != 0.0 or (model.settings[4] >= 0.0 and _touching(model, q, other)):
        return -1
    return code


@nb.njit(cache=True, inline="always")
def _landing_overdue(settings, mt, configuration, t, code):
    """(the time to read the table at, the extension past it [s]) (``WalkController._landing_overdue``),
    of the tables' settings, motion and configuration codes."""
    extension = settings[2]
    if extension == 0.0 or code >= 2:
        return t, 0.0
    i = _position(mt, t)[0]
    if configuration[i] == code:
        return t, 0.0
    m, step = mt.q.shape[1], mt.period_s / mt.q.shape[1]
    into = t % mt.period_s - i * step  # how far t is into its sample i
    if into > 0.5 * mt.period_s:  # t a rounding short of a whole cycle, read as sample 0
        into -= mt.period_s
    for back in range(1, math.ceil(extension / step) + 1):
        before = configuration[(i - back) % m]
        if before == code:
            last = t - into - (back - 1) * step - settings[0]  # the single support's last held step
            return last, t - last
        if before < 2:
            break  # the motion left this single support longer ago than a double support
    return t, 0.0


# --- the impact window -------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _in_impact_window(settings, mt, strikes, scalars, t):
    """Whether t (reference clock) is within the impact window after a planned or the sensed
    heel strike (``WalkController._impact_invariance``)."""
    window = settings[3]
    if window == 0.0:
        return False
    step = mt.period_s / mt.q.shape[1]
    for k in strikes:
        d = (t - k * step) % mt.period_s
        if d <= window or mt.period_s - d <= 1e-9 * step:  # a rounding before the strike is at it
            return True
    return _just_struck(settings, scalars, t)


@nb.njit(cache=True, inline="always")
def _just_struck(settings, scalars, t):
    """Whether t is within the impact window after the sensed heel strike
    (``WalkController._just_struck``)."""
    window = settings[3]
    return window > 0.0 and not math.isnan(scalars[1]) and t - scalars[1] <= window


#: Both feet rolling, and no reference (the terms :func:`_both_rolling` reads do not use it).
_BOTH_ROLLING, _NO_REFERENCES = np.full(2, ROLLING, dtype=np.int64), np.zeros((2, 3))


@nb.njit(cache=True, inline="always")
def _both_rolling(model, q, v, leading, solve):
    """M (13, 13), C q̇ + G (13,), J (4, 13) and J̇ q̇ (4,) of both feet rolling at q, the
    ``leading`` foot's rows first: views of ``solve`` (:attr:`ControllerState.solve`)."""
    kkt = work_block(solve, _S_KKT, KKT_WORK_SHAPE[0], KKT_WORK_SHAPE[1])
    M, b, stacked, drift_stacked = contact_terms_into(q, v, _BOTH_ROLLING, _NO_REFERENCES, model.soles,
                                                      model.params, kkt)
    J, drift = work_block(solve, _S_J, 4, _NQ), solve[_S_DRIFT:_S_DRIFT + 4]
    for r in range(4):
        src = r if leading == 0 else (r + 2) % 4  # contact_terms stacks the right foot first
        drift[r] = drift_stacked[src]
        for j in range(_NQ):
            J[r, j] = stacked[src, j]
    return M, b, J, drift


@nb.njit(cache=True)
def _impact_system(model, q, solve):
    """M⁻¹ Jᵀ (13, 4), J (4, 13) and M of both rolling feet at q (views of ``solve``), for
    :func:`_plastic_impact`."""
    still = solve[_S_STILL:_S_STILL + _NQ]
    still[:] = 0.0
    M, _, J, _ = _both_rolling(model, q, still, 0, solve)
    MinvJt = work_block(solve, _S_MINVJT, _NQ, 4)
    for i in range(_NQ):
        for r in range(4):
            MinvJt[i, r] = J[r, i]
    cholesky_columns(np.linalg.cholesky(M), MinvJt, 4)  # M⁻¹ Jᵀ by M = L Lᵀ (scipy's cho_solve)
    return MinvJt, J, M


@nb.njit(cache=True)
def _plastic_impact(system, rates, out, solve):
    """q̇⁺ (13,) of the plastic impact of ``rates`` with both feet held (``plastic_impact``) into
    ``out`` (which may be ``rates``): q̇⁺ = q̇ − M⁻¹Jᵀ (J M⁻¹ Jᵀ)⁻¹ J q̇, the KKT system
    [[M, −Jᵀ], [J, 0]] by its Schur complement; by least squares on the KKT system, as the
    reference, when the closed chain is singular."""
    MinvJt, J, M = system
    schur, Jr = work_block(solve, _S_IMPACT_SCHUR, 4, 4), solve[_S_JR:_S_JR + 4]
    jump = solve[_S_JUMP:_S_JUMP + _NQ]
    np.dot(J, MinvJt, schur)  # the gemm and gemv of J @ MinvJt and J @ rates
    np.dot(J, rates, Jr)
    try:
        np.dot(MinvJt, np.linalg.solve(schur, Jr), jump)
    except Exception:  # straight knees: the jump is still unique, the impulses are not
        kkt = np.zeros((_NQ + 4, _NQ + 4))
        kkt[:_NQ, :_NQ], kkt[:_NQ, _NQ:], kkt[_NQ:, :_NQ] = M, -J.T, J
        rhs = np.zeros(_NQ + 4)
        rhs[_NQ:] = -Jr
        jump[:] = np.linalg.lstsq(kkt, rhs, _RCOND)[0][:_NQ]
        for i in range(_NQ):
            out[i] = rates[i] + jump[i]
        return
    for i in range(_NQ):
        out[i] = rates[i] - jump[i]


# --- the channels ------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _sparse_rows(columns, values, rows, x, out, at):
    """out[at:at + rows] = the first ``rows`` rows of one of a channel's C, Eᵀ or E times x: each
    row's nonzero products, in column order (``columns``, ``values`` (13, w): :func:`_nonzeros`'
    rows of that matrix). All rows in one call: a call costs ~40 ns of reference counts on its
    array arguments, inlined or not (measured), more than a row's product."""
    for r in range(rows):
        acc = 0.0
        for k in range(columns.shape[1]):
            j = columns[r, k]
            if j < 0:
                break
            acc += values[r, k] * x[j]
        out[at + r] = acc


@nb.njit(cache=True, inline="always")
def _error_state(tb, st, c, q, v, x):
    """The channel's augmented error x[:3 n] = (C q − C q_d, C q̇ − C q̇_d, C Z), q_d and q̇_d in the
    work rows (``WalkController._feedback``)."""
    cols, vals, n = tb.nonzero_columns[c, 0], tb.nonzero_values[c, 0], item(tb.outputs, c).shape[0]
    y_d = st.work[_W_NEXT]
    _sparse_rows(cols, vals, n, q, x, 0)
    _sparse_rows(cols, vals, n, st.work[_W_QD], y_d, 0)
    _sparse_rows(cols, vals, n, v, x, n)
    _sparse_rows(cols, vals, n, st.work[_W_VD], y_d, n)
    _sparse_rows(cols, vals, n, st.integral, x, 2 * n)
    for r in range(2 * n):
        x[r] -= y_d[r]


@nb.njit(cache=True, inline="always")
def _predict(tb, st, c, i, x):
    """x[:felt] carried through the delay: per held correction, oldest first, x ← A_d[j] x + B_d[j] Eᵀ u
    (``TrackingChannel.predict``; the sums of the dense products, in their order)."""
    m, felt, n = tb.motion.q.shape[1], tb.felt[c], item(tb.torque_maps, c).shape[1]  # n inputs
    nxt, u = st.work[_W_NEXT], st.work[_W_U]
    cols, vals = tb.nonzero_columns[c, 1], tb.nonzero_values[c, 1]
    transitions, inputs, sent = item(tb.transitions, c), item(tb.inputs, c), st.sent
    for back in range(sent.shape[0]):
        j = (i + back) % m
        for r in range(n):  # u = Eᵀ sent[back], written out (see _sparse_rows)
            acc = 0.0
            for k in range(cols.shape[1]):
                col = cols[r, k]
                if col < 0:
                    break
                acc += vals[r, k] * sent[back, col]
            u[r] = acc
        for r in range(felt):
            a = 0.0
            for k in range(felt):
                a += transitions[j, r, k] * x[k]
            b = 0.0
            for k in range(n):
                b += inputs[j, r, k] * u[k]
            nxt[r] = a + b
        for r in range(felt):
            x[r] = nxt[r]


@nb.njit(cache=True, inline="always")
def _correct(tb, st, c, k_now, x, correction):
    """correction (10,) += E (−K[k_now] x) of one channel."""
    felt, n, K = tb.felt[c], item(tb.torque_maps, c).shape[1], item(tb.gains, c)  # n inputs
    y, e = st.work[_W_U], st.work[_W_NEXT]
    for r in range(n):
        a = 0.0
        for k in range(felt):
            a += K[k_now, r, k] * x[k]
        y[r] = -a
    _sparse_rows(tb.nonzero_columns[c, 2], tb.nonzero_values[c, 2], _NU, y, e, 0)
    for r in range(_NU):
        correction[r] += e[r]


@nb.njit(cache=True, inline="always")
def _feedback(tb, st, t, past, q, v, code, system, rates_fed):
    """(the channels' correction, the arm servos' torques) (10,) [N·m] from the measurement of
    time ``past``, the shared integral advanced (``WalkController._feedback``); both are rows of
    ``st.work``, valid until the next step. ``system``: the impact window's
    (:func:`_impact_system`), whose projection the desired rates take too, or None outside it
    (typed apart, so that a step outside it makes no placeholder arrays); ``rates_fed`` False:
    the rate errors zero before the prediction (just after a sensed strike)."""
    w = st.work
    k_now, i = _position(tb.motion, t)[0], _position(tb.motion, past)[0]
    desired_into(tb.motion, past, w)  # the outputs are linear in q: y_d = C q_d
    q_d, v_d = w[_W_QD, :_NQ], w[_W_VD, :_NQ]
    _add_velocity_offset(tb, past, tb.settings[0], v_d)
    arm_servo = _arm_servo_into(tb, q, v, q_d, v_d, w[_W_ARMS, :_NU])
    if system is not None:
        _plastic_impact(system, v_d, v_d, st.solve)
    extension = st.scalars[4]
    for r in range(_NQ):
        q_d[r] = q_d[r] + extension * v_d[r]  # a late landing's single support extended (0 else)
    correction = w[_W_CORRECTION, :_NU]
    correction[:] = 0.0
    for slot in range(tb.channel_of.shape[1]):
        c = tb.channel_of[code, slot]
        if c < 0:
            continue
        x = w[_W_X]
        _error_state(tb, st, c, q, v, x)
        if not rates_fed:
            n = item(tb.outputs, c).shape[0]
            x[n:2 * n] = 0.0
        _predict(tb, st, c, i, x)
        _correct(tb, st, c, k_now, x, correction)
    for r in range(_NQ):
        st.integral[r] += tb.settings[0] * (q[r] - q_d[r])
    return correction, arm_servo


# --- the support limit -------------------------------------------------------------------------------
@nb.njit(cache=True)
def nnls(A, b, maxiter):
    """argmin ‖A x − b‖ over x ≥ 0 by Lawson & Hanson's active set (*Solving Least Squares
    Problems*, 1974, ch. 23), as :func:`scipy.optimize.nnls`; the residual A x − b is unique.

    Parameters
    ----------
    A : ndarray, shape (m, n)
    b : ndarray, shape (m,)
    maxiter : int
        Most least-squares solves.

    Returns
    -------
    ndarray, shape (n,)
    """
    m, n = A.shape
    x, passive, excluded = np.zeros(n), np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.bool_)
    tol = 10.0 * np.finfo(np.float64).eps * max(m, n) * max(1.0, np.abs(A).sum(axis=0).max())
    w = A.T @ (b - A @ x)
    s, solves = np.zeros(n), 0
    while solves < maxiter:
        j, best = -1, tol
        for k in range(n):
            if not passive[k] and not excluded[k] and w[k] > best:
                j, best = k, w[k]
        if j < 0:
            break
        passive[j] = True
        while solves < maxiter:
            solves += 1
            cols = np.flatnonzero(passive)
            s = np.zeros(n)
            s[cols] = np.linalg.lstsq(np.ascontiguousarray(A[:, cols]), b, -1.0)[0]
            if np.all(s[cols] > tol):
                break
            alpha = 1.0
            for k in cols:
                if s[k] <= tol and x[k] - s[k] > 0.0:
                    alpha = min(alpha, x[k] / (x[k] - s[k]))
            x = x + alpha * (s - x)
            passive &= x > tol
            if not passive[j]:  # the column just taken cannot carry the fit (rounding): set aside
                excluded[j] = True
            x[~passive] = 0.0
            if not passive.any():
                s = x.copy()
                break
        if passive[j]:
            excluded[:] = False
        x = np.where(passive, s, 0.0)
        w = A.T @ (b - A @ x)
    return x


@nb.njit(cache=True)
def _least_distance(G, h):
    """(found, the shortest y with G y ≥ h) (``support_limits.least_distance``: one NNLS)."""
    n = G.shape[1]
    if np.all(h <= 0.0):
        return True, np.zeros(n)
    E = np.empty((n + 1, G.shape[0]))
    E[:n] = G.T
    E[n] = h
    f = np.zeros(n + 1)
    f[n] = 1.0
    r = E @ nnls(E, f, 50 * (n + 1)) - f
    if abs(r[n]) < 1e-12:
        return False, np.zeros(n)
    return True, -r[:n] / r[n]


@nb.njit(cache=True, inline="always")
def _torque_maps(model, q, v, leading, solve):
    """(λ₀ (4,), Λ (4, 10)) of both feet rolling, the ``leading`` foot's rows first
    (``model.contact.constrained_torque_maps``, no stabilisation): views of ``solve`` (its KKT
    block left holding M's factor).

    The multipliers are λ = λ₀ + Λ τ with S = J M⁻¹ Jᵀ, S λ₀ = −J̇ q̇ − J M⁻¹ rhs₀ and
    S Λ = −(M⁻¹ Jᵀ)ᵀ D (M symmetric), so that one factorisation M = Lᵀ D L (``tree_ltdl``, as
    the plant's) and five substitutions [z | Y] = L⁻ᵀ [rhs₀ | Jᵀ] give them: J M⁻¹ rhs₀ = Yᵀ D⁻¹ z,
    S = Yᵀ D⁻¹ Y and M⁻¹ Jᵀ = L⁻¹ D⁻¹ Y. The acceleration map B = M⁻¹ (D + Jᵀ Λ), which only a
    redistribution reads, is left to it.
    """
    M, b, J, drift = _both_rolling(model, q, v, leading, solve)
    W, inv_d, B_fric = work_block(solve, _S_ZY, 5, _NQ), solve[_S_INV_D:_S_INV_D + _NQ], model.friction
    for i in range(_NQ):
        f = 0.0
        for j in range(_NQ):
            f += B_fric[i, j] * v[j]  # B q̇, the sums of the generated friction_forces
        W[0, i] = -b[i] - f
        for r in range(4):
            W[1 + r, i] = J[r, i]
    if not tree_ltdl(M, _NQ, TREE_PARENT, inv_d):
        raise np.linalg.LinAlgError("the controller model's mass matrix is not positive definite")
    tree_solve_transposed(M, _NQ, TREE_PARENT, W, 0, 5)
    gaps, schur = work_block(solve, _S_GAPS, 4, 1 + _NU), work_block(solve, _S_SCHUR, 4, 4)
    minv_jt = work_block(solve, _S_MINVJT_ROWS, 4, _NQ)  # (M⁻¹ Jᵀ)ᵀ, a row per constraint
    for r in range(4):
        s = 0.0
        for i in range(_NQ):
            s += W[1 + r, i] * inv_d[i] * W[0, i]
            minv_jt[r, i] = W[1 + r, i] * inv_d[i]
        gaps[r, 0] = -drift[r] - s
        for c in range(4):
            s = 0.0
            for i in range(_NQ):
                s += W[1 + r, i] * inv_d[i] * W[1 + c, i]
            schur[r, c] = s
        tree_solve(M, _NQ, TREE_PARENT, minv_jt[r])
        for j in range(_NU):
            s = 0.0
            for i in range(_NQ):
                s += minv_jt[r, i] * _D[i, j]
            gaps[r, 1 + j] = -s
    return _multiplier_maps(schur, gaps, solve)


@nb.njit(cache=True, inline="always")
def _multiplier_maps(schur, gaps, solve):
    """(λ₀ (4,), Λ (4, 10)) of :func:`_torque_maps` from S [λ₀ | Λ] = gaps (4, 11), in ``solve``:
    by Cholesky, or least-norm when S is singular (a kinematically singular closed chain)."""
    lam0, lam_map = solve[_S_LAM_FREE:_S_LAM_FREE + 4], work_block(solve, _S_LAM_MAP, 4, _NU)
    factor = work_block(solve, _S_SCHUR_FACTOR, 4, 4)
    factor[:, :] = schur
    if cholesky_upper(factor, 4, 0.0):
        forward_upper(factor, gaps, 4, 1 + _NU)
        backward_upper_columns(factor, gaps, 4, 1 + _NU)
        solved = gaps
    else:
        solved = np.linalg.lstsq(schur.copy(), gaps.copy(), 4 * np.finfo(np.float64).eps)[0]
    for r in range(4):
        lam0[r] = solved[r, 0]
        for j in range(_NU):
            lam_map[r, j] = solved[r, 1 + j]
    return lam0, lam_map


@nb.njit(cache=True)
def _acceleration_map(J, lam_map, solve):
    """B = M⁻¹ (D + Jᵀ Λ) (13, 10) of both feet rolling (``TorqueMaps.acceleration_map``) from
    the factor M = Lᵀ D L that :func:`_torque_maps` left in ``solve``, J (4, 13) and Λ (4, 10)
    its rows; allocates (a redistribution's, a rare step)."""
    L = work_block(solve, _S_KKT, KKT_WORK_SHAPE[0], KKT_WORK_SHAPE[1])[:_NQ]
    inv_d = solve[_S_INV_D:_S_INV_D + _NQ]
    columns = np.empty((_NU, _NQ))  # (D + Jᵀ Λ)ᵀ, a row per torque
    for j in range(_NU):
        for i in range(_NQ):
            s = _D[i, j]
            for r in range(4):
                s += J[r, i] * lam_map[r, j]
            columns[j, i] = s
    tree_solve_transposed(L, _NQ, TREE_PARENT, columns, 0, _NU)
    for j in range(_NU):
        for i in range(_NQ):
            columns[j, i] *= inv_d[i]
        tree_solve(L, _NQ, TREE_PARENT, columns[j])
    return np.ascontiguousarray(columns.T)


@nb.njit(cache=True, inline="always")
def _admissible_rows(model, pads, other, since, solve):
    """G (k, 4) with G λ ≤ 0 for the admissible forces of both rolling feet (leading first), the
    trailing foot's rows dropped once released, and each row's floor [N] (the held normal
    forces' min_load) (``SupportLimits._admissible_rows``, ``model.contact.admissibility``):
    views of ``solve``."""
    mu, weight = model.settings[7], model.settings[6]
    keep_trailing = not (pads[other, 1] <= model.settings[8] * weight and since >= model.settings[9])
    k = 6 if keep_trailing else 3
    G, floor = work_block(solve, _S_G, k, 4), solve[_S_FLOOR:_S_FLOOR + k]
    G[:, :] = 0.0
    floor[:] = 0.0
    for foot in range(k // 3):
        x, y, r = 2 * foot, 2 * foot + 1, 3 * foot
        G[r, y] = -1.0  # pulls on the ground (Fy < 0)
        G[r + 1, x], G[r + 1, y] = 1.0, -mu  # slips forward
        G[r + 2, x], G[r + 2, y] = -1.0, -mu  # slips backward
        floor[r] = model.settings[10] * weight
    return G, floor


@nb.njit(cache=True, inline="always")
def _carried_nearest(model, q, lam0, lam_map, B, A, slack, tau):
    """(found, Δτ): the nearest torques in W = Bᵀ M B that keep the body carried
    (``SupportLimits._carried_nearest``)."""
    carried = np.zeros(4)
    carried[1], carried[3] = -1.0, -1.0
    A2 = np.empty((A.shape[0] + 1, _NU))
    A2[:-1], A2[-1] = A, carried @ lam_map
    slack2 = np.empty(slack.size + 1)
    slack2[:-1] = slack
    slack2[-1] = -model.settings[11] * model.settings[6] - carried @ (lam0 + lam_map @ tau)
    W = B.T @ _k.mass_matrix(q, model.params) @ B
    W += REGULARISATION * np.trace(W) * np.eye(_NU)
    R = np.ascontiguousarray(np.linalg.cholesky(W).T)  # W = Rᵀ R
    found, y = _least_distance(-np.linalg.solve(np.ascontiguousarray(R.T), np.ascontiguousarray(A2.T)).T,
                               -slack2)
    return found, np.linalg.solve(R, y) if found else np.zeros(_NU)


@nb.njit(cache=True)
def _project(model, q, v, tau, leading, pads, since, bias, biased, solve, out, predicted):
    """The admissible command nearest ``tau`` (10,) into ``out`` (10,), the model's (Fx, Fy) of
    each foot under it into ``predicted`` (2, 2) (``SupportLimits.project`` on two rolling feet);
    ``solve`` the scratch (:attr:`ControllerState.solve`)."""
    other = 1 - leading
    G, floor = _admissible_rows(model, pads, other, since, solve)
    lam_free, lam_map = _torque_maps(model, q, v, leading, solve)
    lam0 = solve[_S_LAM0:_S_LAM0 + 4]
    lam0[:] = lam_free
    if biased:
        for j in range(2):
            lam0[j] += bias[leading, j]
            lam0[2 + j] += bias[other, j]
    k = G.shape[0]
    A, slack = work_block(solve, _S_A, k, _NU), solve[_S_SLACK:_S_SLACK + k]
    short = False
    for i in range(k):  # A = G Λ, slack = −G λ₀ − floor − A τ
        g_lam, a_tau = 0.0, 0.0
        for r in range(4):
            g_lam += G[i, r] * lam0[r]
        for j in range(_NU):
            a = 0.0
            for r in range(4):
                a += G[i, r] * lam_map[r, j]
            A[i, j] = a
            a_tau += a * tau[j]
        slack[i] = (-g_lam - floor[i]) - a_tau
        short = short or slack[i] < 0.0
    out[:] = tau
    if short:
        _redistributed(model, q, work_block(solve, _S_J, 4, _NQ), lam0, lam_map, A, slack, tau, out, solve)
    for r in range(4):
        s = 0.0
        for j in range(_NU):
            s += lam_map[r, j] * out[j]
        s += lam_free[r]
        if r < 2:
            predicted[leading, r] = s
        else:
            predicted[other, r - 2] = s


@nb.njit(cache=True)
def _redistributed(model, q, J, lam0, lam_map, A, slack, tau, out, solve):
    """``out`` (10,) moved into the admissible set when the command ``tau`` leaves it (some slack
    < 0): by the internal forces (B Δτ = 0) if they reach it, else the nearest carried torques
    (``SupportLimits.project``); J (4, 13) the feet's rows, ``solve`` holding
    :func:`_torque_maps`' factor; allocates (a rare step)."""
    B = _acceleration_map(J, lam_map, solve)
    internal = internal_forces(J, B)
    found = False
    if internal.shape[1] == 1:
        found, z = least_distance_1d(A @ np.ascontiguousarray(internal[:, 0]), slack)
        if found:
            for j in range(_NU):
                out[j] += internal[j, 0] * z
    elif internal.shape[1]:
        found, y = _least_distance(-(A @ internal), -slack)
        if found:
            out[:] = out + internal @ y
    if not found:
        found, step = _carried_nearest(model, q, lam0, lam_map, B, A, slack, tau)
        if found:
            out[:] = out + step


@nb.njit(cache=True)
def internal_forces(J, B):
    """An orthonormal basis (10, k) of the internal forces of both feet rolling: the torques with
    B Δτ = 0, which change the feet's forces and move no joint. J (4, 13) the constraint's
    Jacobian (the leading foot's rows first), B (13, 10) the acceleration map.

    With D = [0; I] (the base unactuated), B Δτ = M⁻¹ (D Δτ + Jᵀ Λ Δτ) = 0 holds exactly for
    Δτ = −(Jᵀ μ)[3:] with (Jᵀ μ)[:3] = 0 (then Λ Δτ = μ, S being invertible): the multipliers that
    load the base with nothing, the feet's squeeze along the line between them. J (4, 13) has
    rank 3 in its base columns unless the contact points meet, so μ is the one null vector of
    J[:, :3]ᵀ (3 × 4), its cofactors. A degenerate chain falls back to the null space of B by SVD,
    as the Python projection finds it (``np.linalg.svd``, relative cutoff 1e-9), which costs ~20 µs.
    """
    mu = np.empty(4)
    rows = np.empty(3, dtype=np.int64)
    scale = 0.0
    for r in range(4):
        for c in range(3):
            scale = max(scale, abs(J[r, c]))
    for drop in range(4):
        n = 0
        for r in range(4):
            if r != drop:
                rows[n] = r
                n += 1
        a, b, c = J[rows[0]], J[rows[1]], J[rows[2]]
        det = (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
               + a[2] * (b[0] * c[1] - b[1] * c[0]))
        mu[drop] = -det if drop % 2 else det
    if math.sqrt(mu @ mu) > 1e-9 * scale ** 3:
        u = np.empty((_NU, 1))
        for j in range(_NU):
            s = 0.0
            for r in range(4):
                s += J[r, 3 + j] * mu[r]
            u[j, 0] = -s
        return u / math.sqrt(np.sum(u * u))
    _, sv, vt = np.linalg.svd(B)
    return np.ascontiguousarray(vt[np.sum(sv > 1e-9 * sv[0]):].T)


@nb.njit(cache=True)
def least_distance_1d(g, s):
    """(found, the z of least |z| with g z ≤ s) (g, s (k,)): :func:`_least_distance` of one unknown,
    the interval every row leaves, in closed form."""
    lo, hi = -np.inf, np.inf
    for i in range(g.size):
        if g[i] > 0.0:
            hi = min(hi, s[i] / g[i])
        elif g[i] < 0.0:
            lo = max(lo, s[i] / g[i])
        elif s[i] < 0.0:
            return False, 0.0
    if lo > hi:
        return False, 0.0
    return True, min(max(0.0, lo), hi)


@nb.njit(cache=True, inline="always")
def _limited(model, st, t, q, v, tau, correction, code, pads):
    """``correction`` (10,) limited in place to what the feet can pass to the ground
    (``WalkController._limited`` with the support limit, no sole limits)."""
    on_both = pads[0, 1] != 0.0 and pads[1, 1] != 0.0
    if not on_both:
        st.scalars[2] = math.nan
    elif math.isnan(st.scalars[2]):
        st.scalars[2] = t
    if model.settings[5] != 0.0 and on_both:
        # The leading foot struck last: the configuration's, or the one that has just landed.
        leading = code % 2 if code >= 2 else 1 - code % 2
        solve = st.solve
        command, projected = solve[_S_COMMAND:_S_COMMAND + _NU], solve[_S_PROJECTED:_S_PROJECTED + _NU]
        bias = work_block(solve, _S_BIAS, 2, 2)
        for r in range(_NU):
            command[r] = tau[r] + correction[r]
        for f in range(2):
            for j in range(2):
                bias[f, j] = pads[f, j] - st.predicted[f, j]
        _project(model, q, v, command, leading, pads, t - st.scalars[2], bias, st.scalars[3] != 0.0, solve,
                 projected, st.predicted)
        st.scalars[3] = 1.0
        for r in range(_NU):
            correction[r] = projected[r] - tau[r]
        return
    st.scalars[3] = 0.0


@nb.njit(cache=True)
def controller_step(tb, st, t, q, v, code, pads):
    """One call of the controller (``WalkController.__call__``): :func:`controller_step_into` into
    fresh arrays.

    Returns
    -------
    tau, tau_nominal : ndarray, shape (10,)
        [N·m].
    """
    tau, tau_nom = np.empty(_NU), np.empty(_NU)
    controller_step_into(tb, st, t, q, v, code, pads, tau, tau_nom)
    return tau, tau_nom


@nb.njit(cache=True)
def controller_step_into(tb, st, t, q, v, code, pads, tau, tau_nom):
    """One call of the controller (``WalkController.__call__``), into caller-owned arrays; outside
    the support limit's rare redistribution it allocates only the impact window's Cholesky and
    solves.

    Parameters
    ----------
    tb : ControllerTables
    st : ControllerState
        Updated in place.
    t : float
        The walk's clock [s].
    q, v : ndarray, shape (13,)
        The measurement.
    code : int
        The support switch's configuration (module docstring).
    pads : ndarray, shape (2, 2)
        The pads' (Fx, Fy) [N] of the last step.
    tau, tau_nom : ndarray, shape (10,)
        Receive the torques and their nominal part [N·m].
    """
    dt, d = tb.settings[0], st.sent.shape[0]
    previous = int(st.scalars[0])
    st.scalars[0] = code
    t, st.scalars[4] = _landing_overdue(tb.settings, tb.motion, tb.configuration, t, code)
    if previous >= 0 and code >= 2 > previous:
        st.scalars[1] = t  # a sensed heel strike
    nominal = tb.configuration[_position(tb.motion, t + 0.5 * dt)[0]]
    _nominal_torque_into(tb, t, _fed(tb, code, nominal, pads, q), dt, tau_nom)
    # The rate errors dropped just after a sensed strike (WalkController.impact_rate_errors).
    rates_fed = not (tb.settings[12] != 0.0 and _just_struck(tb.settings, st.scalars, t))
    if _in_impact_window(tb.settings, tb.motion, tb.strikes, st.scalars, t):
        system = _impact_system(tb, q, st.solve)
        rates = st.work[_W_RATES, :_NQ]
        _plastic_impact(system, v, rates, st.solve)
        correction, arm_servo = _feedback(tb, st, t, t - d * dt, q, rates, code, system, rates_fed)
    else:
        rates = v
        correction, arm_servo = _feedback(tb, st, t, t - d * dt, q, v, code, None, rates_fed)
    for n in range(d - 1):  # the predictor's history, shifted; it carries the unlimited correction
        st.sent[n] = st.sent[n + 1]
    if d:
        st.sent[d - 1] = correction
    _limited(tb, st, t, q, rates, tau_nom, correction, code, pads)
    for r in range(_NU):
        tau[r] = tau_nom[r] + correction[r] + arm_servo[r]


@nb.njit(cache=True, inline="always")
def _arm_servo_into(tb, q, v, q_d, v_d, out):
    """The arm servos' torques (10,) into ``out``, returned (``WalkController._arm_servo``; zero
    with zero gains)."""
    out[:] = 0.0
    for k in range(4):
        j = _ARM_JOINTS[k]
        c = j + 3
        out[j] = tb.arm_gains[0, k] * (q_d[c] - q[c]) + tb.arm_gains[1, k] * (v_d[c] - v[c])
    return out


class CompiledWalkController:
    """:func:`controller_step` as a walk controller, ``(t, q, v, configuration, pads) → (τ, τ_nom)``.

    Parameters
    ----------
    controller : WalkController
        Made as the walk makes it; its tables are read once (:func:`controller_tables`).
    """

    #: The reference clock's offset (no phase reset here), read by the walk's desired motion.
    phase_offset_s = 0.0

    def __init__(self, controller: WalkController) -> None:
        self.tables = controller_tables(controller)
        self._tables = bundle(self.tables)  # what the compiled step takes: the same arrays
        self.delay_steps = int(controller.delay_steps)
        self.reset()

    def reset(self) -> None:
        """Zero the integral and the correction history."""
        self.state = controller_state(self.delay_steps)
        self._state = bundle(self.state)

    def __call__(self, t: float, q: FloatArray, v: FloatArray, configuration: str | Configuration,
                 pads: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """(τ, τ_nom) (10,) [N·m] at time t from the measurement and the pads (2, 2) [N]."""
        if pads is None:
            raise ParameterError("pads", pads, "the pads' (Fx, Fy) (2, 2) [N]")
        return controller_step(self._tables, self._state, float(t), np.ascontiguousarray(q, dtype=float),
                               np.ascontiguousarray(v, dtype=float), configuration_code(configuration),
                               np.ascontiguousarray(pads, dtype=float))
