"""Compiled (numba) closed loops: the scheduled controller and the plant in one loop, no Python per step.

:func:`tests.support.single_phase.run_phase` calls a Python controller once per control period;
at 1 kHz that call (numpy on 3 × 13 matrices, a few µs) costs more than the compiled plant
step it drives. The loops here run the same closed loop entirely in compiled code:

1. **Measurement.** The state ``delay`` steps earlier (a ring buffer of d + 1 states, filled
   with the initial state, as ``run_phase``'s history), plus an optional *precomputed* noise
   sample per step (arrays of shape (N + 1, nq), so that a run is deterministic and reproduces
   ``run_phase``'s seeded draws: :func:`phase_noise`).
2. **Controller.** :class:`~tests.support.single_phase.ScheduledController`'s equations, channel by
   channel (the channels' arrays stacked and zero-padded to the widest channel,
   :class:`ControllerArrays`)::

       x_c = [C_c q − y_d,c[k−d]; C_c q̇ − ẏ_d,c[k−d]; ζ_c],
       x̂_c = Φ_c[k] x_c + Σ_i Γ_c,i[k] u_c,k−d+i   (the delay predictor, i = 0 … d − 1),
       u_c = −K_c[k] x̂_c,   τ = τ_nom[k] + Σ_c E_c u_c,   ζ_c ← ζ_c + dt (C_c q − y_d,c[k−d]),

   with the same indices and clamping as ``ScheduledController.__call__`` (which see). Its
   predictor applies x ← A_d[j_i] x + B_d[j_i] u_i for i = 0 … d − 1 (j_i = min(k − d + i, N − 1),
   k − d clamped at 0); here the d steps are composed once, before the run (:func:`stack_controller`):
   Φ[k] = A_d[j_{d−1}] ⋯ A_d[j_0] and Γ_i[k] = A_d[j_{d−1}] ⋯ A_d[j_{i+1}] B_d[j_i], the same linear
   map in one matrix-vector product instead of d (2.5× fewer operations at d = 5 for the paper's
   3-joint channels), equal to rounding.
3. **Plant.** The full model: :func:`sagittal.sim.integrator.step` with the run's fixed stance
   feet (semi-implicit Euler or RK4, Baumgarte). The reduced model: its generated forward
   dynamics (the stance ankle is a pinned pivot by construction, so there is no contact to
   solve), integrated by the same two schemes as ``integrator.step``.

The full-model loop records what ``run_phase`` records (state, torque, foot forces, centres of
pressure, contact flags, the fall check) in the same order, and :func:`run_phase_compiled`
returns the same :class:`~tests.support.single_phase.PhaseRun`: with the same controller and
scenario the two agree to rounding (the tests: ≤ 1e-12). A push is not supported here (its
velocity jump is a Python KKT solve between steps): use ``run_phase``.

For the reduced model (:func:`run_reduced_compiled`), :func:`reduced_single_support_channels`
builds the paper's per-leg scheme on the reduced model itself (stance leg τ1, τ2, τ4 and swing
leg τ5, τ6, gains scheduled on the nominal joint angles).

The compiled controller starts from a reset controller (ζ = 0, no corrections sent) and does
not change the :class:`~tests.support.single_phase.ScheduledController` it was built from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, cast

import numba as nb
import numpy as np

from sagittal.control.error_dynamics import leg_joints, linearise_joints
from sagittal.control.gain_design import LqrWeights, bandwidth_weights
from sagittal.control.schedule import design_schedule
from sagittal.control.tracking import TrackingChannel, channel_tracks
from sagittal.conventions import FloatArray, FullCoordinate, ReducedCoordinate
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact
from sagittal.model.kernels import full as _fk
from sagittal.model.kernels import reduced as _rk
from sagittal.model.planar import FullModel, ReducedModel
from sagittal.sim.compiled_contact import (
    MAX_ROWS,
    WORK_SHAPE,
    backward_upper,
    cholesky_upper,
    contact_arrays,
    foot_forces_into,
)
from sagittal.sim.integrator import METHODS, SEMI_IMPLICIT_EULER, flags_into, step
from tests.support.single_phase import PhaseRun, PhaseScenario, ScheduledController

__all__ = [
    "ControllerArrays",
    "ReducedRun",
    "full_loop",
    "phase_noise",
    "reduced_loop",
    "reduced_single_support_channels",
    "run_phase_compiled",
    "run_reduced_compiled",
    "stack_controller",
]

_RNQ = int(_rk.NQ)
_RNU = int(_rk.NU)
_RD = np.ascontiguousarray(_rk.TORQUE_DISTRIBUTION, dtype=float)
#: The reduced model's shank and thigh lengths in its parameter vector (the hip's height).
_L1 = _rk.PARAMETER_NAMES.index("l1")
_L2 = _rk.PARAMETER_NAMES.index("l2")
_TRUNK = int(FullCoordinate.TRUNK)
_HIP_Y = int(FullCoordinate.HIP_Y)
_PHI6 = int(ReducedCoordinate.PHI6)


# --- the controller's arrays ------------------------------------------------------------------
@dataclass(frozen=True)
class ControllerArrays:
    """A :class:`~tests.support.single_phase.ScheduledController` as plain arrays (module notes).

    Channels are stacked on the first axis and zero-padded to the widest channel, m̄ outputs;
    channel c uses the leading m_c rows (and the leading 3 m_c columns of its augmented state,
    ordered [angle errors; rate errors; integrals] as in the channel).

    Attributes
    ----------
    tau_nominal : ndarray, shape (N, nu)
        Nominal torques per control step [N·m].
    sizes : ndarray of int64, shape (n_c,)
        m_c, the outputs of each channel.
    output : ndarray, shape (n_c, m̄, nq)
        C_c.
    torque_map : ndarray, shape (n_c, nu, m̄)
        E_c.
    y_desired, y_rate_desired : ndarray, shape (n_c, m̄, N)
        [rad], [rad/s].
    gains : ndarray, shape (n_c, N, m̄, 3 m̄)
        K_c per step.
    prediction : ndarray, shape (n_c, N, 3 m̄, 3 m̄)
        Φ_c[k], the delay predictor's transition over the d steps (identity for d = 0).
    prediction_inputs : ndarray, shape (n_c, N, 3 m̄, max(d, 1) m̄)
        [Γ_c,0[k] … Γ_c,d−1[k]], its input matrices of the d corrections sent, oldest first
        (zero for d = 0).
    dt_s : float
        Control period [s] (the integrators' step).
    delay_steps : int
        d, the delay the predictor compensates.
    """

    tau_nominal: FloatArray
    sizes: np.ndarray
    output: FloatArray
    torque_map: FloatArray
    y_desired: FloatArray
    y_rate_desired: FloatArray
    gains: FloatArray
    prediction: FloatArray
    prediction_inputs: FloatArray
    dt_s: float
    delay_steps: int

    @property
    def n_steps(self) -> int:
        """N, the control steps the controller has arrays for."""
        return int(self.tau_nominal.shape[0])

    @property
    def nq(self) -> int:
        """Coordinates of the model the outputs are read from."""
        return int(self.output.shape[2])

    def args(self) -> tuple[object, ...]:
        """The arrays in the order the compiled loops take them."""
        return (self.tau_nominal, self.sizes, self.output, self.torque_map, self.y_desired,
                self.y_rate_desired, self.gains, self.prediction, self.prediction_inputs, float(self.dt_s),
                int(self.delay_steps))


def stack_controller(controller: ScheduledController) -> ControllerArrays:
    """The arrays of a scheduled controller for the compiled loops.

    Parameters
    ----------
    controller : ScheduledController
        Its channels may have different output counts and any nq (13: full model, 5: reduced).

    Returns
    -------
    ControllerArrays
    """
    channels = list(controller.channels)
    if not channels:
        raise ParameterError("channels", channels, "at least one TrackingChannel")
    tau = np.asarray(controller.tau_nominal, dtype=float)
    nu, n = tau.shape
    nq = channels[0].output.shape[1]
    sizes = np.array([c.output.shape[0] for c in channels], dtype=np.int64)
    nt = channels[0].transition.shape[0]
    for c in channels:
        if c.output.shape[1] != nq or c.torque_map.shape[0] != nu:
            raise ParameterError("channels", c.name, f"outputs of ({c.output.shape[0]}, {nq}), torque maps "
                                                     f"of ({nu}, m)")
        if c.transition.shape[0] != nt:
            raise ParameterError("channels", c.name, f"{nt} predictor models as the first channel")
    nc, mb = len(channels), int(sizes.max())
    d = int(controller.delay_steps)
    db = max(d, 1)
    C = np.zeros((nc, mb, nq))
    E = np.zeros((nc, nu, mb))
    yd = np.zeros((nc, mb, n))
    yr = np.zeros((nc, mb, n))
    K = np.zeros((nc, n, mb, 3 * mb))
    Phi = np.zeros((nc, n, 3 * mb, 3 * mb))
    Gamma = np.zeros((nc, n, 3 * mb, db * mb))
    for i, c in enumerate(channels):
        m = int(sizes[i])
        C[i, :m] = c.output
        E[i, :, :m] = c.torque_map
        yd[i, :m] = c.y_desired
        yr[i, :m] = c.y_rate_desired
        K[i, :, :m, :3 * m] = c.gains
        for k in range(n):
            past = max(k - d, 0)
            P = np.eye(3 * m)
            G: list[FloatArray] = []
            for s in range(d):
                j = min(past + s, nt - 1)
                A = c.transition[j]
                P = A @ P
                G = [A @ g for g in G] + [c.input_matrix[j]]
            Phi[i, k, :3 * m, :3 * m] = P
            for s, g in enumerate(G):
                Gamma[i, k, :3 * m, s * mb:s * mb + m] = g
    return ControllerArrays(np.ascontiguousarray(tau.T), sizes, C, E, yd, yr, K, Phi, Gamma,
                            float(controller.dt_s), d)


# --- compiled pieces ---------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _control_into(k, q, v, tau_nominal, sizes, C, E, yd, yr, K, Phi, Gamma, dt, d, zeta, sent, x, e, u,
                  tau):
    """One call of the scheduled controller at step k (ScheduledController.__call__), into tau.

    zeta (n_c, m̄) and the corrections sent, a shift register (n_c, max(d, 1) m̄) oldest first,
    are updated. x (3 m̄,), e, u (m̄,) are scratch. The stacked arrays are indexed in place (no
    per-channel views: in a compiled loop each costs a reference count taken and dropped).
    """
    nq = q.shape[0]
    nu = tau.shape[0]
    mb = C.shape[1]
    past = max(k - d, 0)
    for r in range(nu):
        tau[r] = tau_nominal[k, r]
    for c in range(sizes.shape[0]):
        m = sizes[c]
        for i in range(m):
            s = 0.0
            w = 0.0
            for j in range(nq):
                s += C[c, i, j] * q[j]
                w += C[c, i, j] * v[j]
            e[i] = s - yd[c, i, past]
            x[i] = e[i]
            x[m + i] = w - yr[c, i, past]
            x[2 * m + i] = zeta[c, i]
        if d > 0:  # u = −K (Φ x + Γ s): predict, then the gains
            ns = d * mb
            for i in range(m):
                u[i] = 0.0
            for r in range(3 * m):
                s = 0.0
                for col in range(3 * m):
                    s += Phi[c, k, r, col] * x[col]
                w = 0.0
                for col in range(ns):
                    w += Gamma[c, k, r, col] * sent[c, col]
                xr = s + w
                for i in range(m):
                    u[i] -= K[c, k, i, r] * xr
        else:
            for i in range(m):
                s = 0.0
                for col in range(3 * m):
                    s += K[c, k, i, col] * x[col]
                u[i] = -s
        for r in range(nu):
            s = 0.0
            for i in range(m):
                s += E[c, r, i] * u[i]
            tau[r] += s
        for i in range(m):
            zeta[c, i] += dt * e[i]
        if d > 0:
            for i in range((d - 1) * mb):
                sent[c, i] = sent[c, i + mb]
            for i in range(mb):
                sent[c, (d - 1) * mb + i] = u[i] if i < m else 0.0


@nb.njit(cache=True, inline="always")
def _measure(k, q, v, ring_q, ring_v, d, noise_q, noise_v, qm, vm):
    """Store (q, v) as step k's state and write the measurement of step k (state at k − d)."""
    nq = q.shape[0]
    n = d + 1
    w = k % n
    for i in range(nq):
        ring_q[w, i] = q[i]
        ring_v[w, i] = v[i]
    r = (k + 1) % n  # the slot of step k − d (still the initial state while k < d)
    for i in range(nq):
        qm[i] = ring_q[r, i]
        vm[i] = ring_v[r, i]
    if noise_q.shape[0] > 0:
        for i in range(nq):
            qm[i] += noise_q[k, i]
    if noise_v.shape[0] > 0:
        for i in range(nq):
            vm[i] += noise_v[k, i]


@nb.njit(cache=True)
def full_loop(q0, v0, n_steps, sensor_delay, noise_q, noise_v, tau_nominal, sizes, C, E, yd, yr, K, Phi,
              Gamma, dt, d, kinds, references, friction, soles, p, alpha, beta, method, fall_trunk,
              fall_hip):
    """The closed loop of one support phase of the full model (module notes; ``run_phase``'s order).

    Parameters
    ----------
    q0, v0 : ndarray, shape (13,)
        Initial state (consistent with the stance feet).
    n_steps : int
        Control periods N (the controller is called N + 1 times, the last at step N − 1 again,
        as ``run_phase`` does for the torque it records with the last sample).
    sensor_delay : int
        Measurement delay [steps].
    noise_q, noise_v : ndarray, shape (N + 1, 13) or (0, 13)
        Measurement noise added to the delayed state at each step [m, rad; m/s, rad/s]; empty
        for none.
    tau_nominal, sizes, C, E, yd, yr, K, Phi, Gamma, dt, d
        :meth:`ControllerArrays.args`.
    kinds, references, friction, soles : ndarray
        The stance feet (:func:`~sagittal.sim.compiled_contact.contact_arrays`).
    p : ndarray
        ``model.parameter_vector``.
    alpha, beta : float
        Baumgarte gains [1/s].
    method : int
        :data:`~sagittal.sim.integrator.SEMI_IMPLICIT_EULER` or :data:`~sagittal.sim.integrator.RK4`.
    fall_trunk, fall_hip : float
        Fall envelope: |trunk| [rad] and hip height [m].

    Returns
    -------
    Q, V : ndarray, shape (N + 1, 13)
        State at the step boundaries (rows ≥ ``count`` unset).
    TAU : ndarray, shape (N + 1, 10)
        Torque over the step that starts at each sample [N·m].
    F : ndarray, shape (N + 1, 2, 3)
        Foot forces at each sample [N, N, N·m].
    COP : ndarray, shape (N + 1, 2)
        Centres of pressure x [m].
    FLAGS : ndarray of int64, shape (N + 1, 2)
        Contact-check bits.
    count : int
        Samples recorded (N + 1, or fewer when it fell).
    fell : bool
    """
    nq = q0.shape[0]
    nu = tau_nominal.shape[1]
    nc, mb = C.shape[0], C.shape[1]
    Q = np.empty((n_steps + 1, nq))
    V = np.empty((n_steps + 1, nq))
    TAU = np.empty((n_steps + 1, nu))
    F = np.zeros((n_steps + 1, 2, 3))
    COP = np.empty((n_steps + 1, 2))
    FLAGS = np.zeros((n_steps + 1, 2), dtype=np.int64)
    q = q0.copy()
    v = v0.copy()
    ring_q = np.empty((sensor_delay + 1, nq))
    ring_v = np.empty((sensor_delay + 1, nq))
    for i in range(sensor_delay + 1):
        ring_q[i] = q0
        ring_v[i] = v0
    qm = np.empty(nq)
    vm = np.empty(nq)
    zeta = np.zeros((nc, mb))
    sent = np.zeros((nc, max(d, 1) * mb))
    x = np.empty(3 * mb)
    e = np.empty(mb)
    u = np.empty(mb)
    tau = np.empty(nu)
    zeros = np.zeros(nu)
    work = np.empty(WORK_SHAPE)
    lam = np.zeros(MAX_ROWS)
    stage = np.empty((7, nq))
    count = 0
    fell = False
    for k in range(n_steps + 1):
        _measure(k, q, v, ring_q, ring_v, sensor_delay, noise_q, noise_v, qm, vm)
        _control_into(min(k, n_steps - 1), qm, vm, tau_nominal, sizes, C, E, yd, yr, K, Phi, Gamma, dt,
                      d, zeta, sent, x, e, u, tau)
        Q[k] = q
        V[k] = v
        TAU[k] = tau
        if k < n_steps:
            _, P = step(q, v, tau, zeros, zeros, kinds, references, soles, p, dt, alpha, beta, method,
                        work, lam, stage)
            foot_forces_into(P, Q[k], lam, kinds, soles, F[k], COP[k])
        else:
            P = _flags_points(Q[k], p)
            F[k] = F[k - 1]
            COP[k] = COP[k - 1]
        flags_into(P, kinds, friction, F[k], COP[k], FLAGS[k])
        count = k + 1
        finite = True
        for i in range(nq):
            if not math.isfinite(q[i]):
                finite = False
        if not finite or abs(Q[k, _TRUNK]) > fall_trunk or Q[k, _HIP_Y] < fall_hip:
            fell = True
            break
    return Q, V, TAU, F, COP, FLAGS, count, fell


@nb.njit(cache=True)
def _flags_points(q, p):
    return _fk.point_positions(q, p)


@nb.njit(cache=True)
def _reduced_acceleration(q, v, tau, p, B, acc):
    """q̈ (5,) of the reduced model into acc: M q̈ = D τ − (C q̇ + G) − B q̇ (Cholesky in place)."""
    M, b = _rk.dynamics_terms(q, v, p)
    n = q.shape[0]
    for i in range(n):
        s = -b[i]
        for j in range(n):
            s += _RD[i, j] * tau[j] - B[i, j] * v[j]
        acc[i] = s
    if not cholesky_upper(M, n, 0.0):
        raise np.linalg.LinAlgError("mass matrix is not positive definite")
    for i in range(n):  # Uᵀ y = rhs
        s = acc[i]
        for j in range(i):
            s -= M[j, i] * acc[j]
        acc[i] = s / M[i, i]
    backward_upper(M, acc, n)


@nb.njit(cache=True)
def reduced_step(q, v, tau, p, B, dt, method, stage):
    """Advance the reduced model's (q, v) by one fixed step dt in place (torque held).

    The same two schemes as :func:`sagittal.sim.integrator.step` (semi-implicit Euler: v ← v +
    dt q̈(q, v), q ← q + dt v; RK4 on (q, v)); no contact: the stance ankle is the pinned base.

    Parameters
    ----------
    q, v : ndarray, shape (5,)
        φ [rad] and φ̇ [rad/s]; overwritten.
    tau : ndarray, shape (5,)
        Joint torques [N·m].
    p : ndarray
        ``model.parameter_vector``.
    B : ndarray, shape (5, 5)
        The friction matrix (``_kernels.friction_matrix(p)``).
    dt : float
        [s].
    method : int
    stage : ndarray, shape (6, 5)
        Scratch.
    """
    n = q.shape[0]
    acc = stage[0]
    _reduced_acceleration(q, v, tau, p, B, acc)
    if method == SEMI_IMPLICIT_EULER:
        for i in range(n):
            v[i] += dt * acc[i]
            q[i] += dt * v[i]
        return
    qs, vs, sq, sv, ac = stage[1], stage[2], stage[3], stage[4], stage[5]
    for i in range(n):
        sq[i] = v[i]
        sv[i] = acc[i]
        qs[i] = q[i] + 0.5 * dt * v[i]
        vs[i] = v[i] + 0.5 * dt * acc[i]
    for s in range(3):
        _reduced_acceleration(qs, vs, tau, p, B, ac)
        w = 2.0 if s < 2 else 1.0
        h = 0.5 * dt if s == 0 else dt
        for i in range(n):
            sq[i] += w * vs[i]
            sv[i] += w * ac[i]
        if s < 2:
            for i in range(n):
                vi = vs[i]
                qs[i] = q[i] + h * vi
                vs[i] = v[i] + h * ac[i]
    for i in range(n):
        q[i] += dt / 6.0 * sq[i]
        v[i] += dt / 6.0 * sv[i]


@nb.njit(cache=True)
def reduced_loop(q0, v0, n_steps, sensor_delay, noise_q, noise_v, tau_nominal, sizes, C, E, yd, yr, K,
                 Phi, Gamma, dt, d, p, method, fall_trunk, fall_hip):
    """The closed loop of the reduced model (pinned stance ankle) over N control periods.

    Parameters
    ----------
    q0, v0 : ndarray, shape (5,)
        Initial φ [rad], φ̇ [rad/s].
    n_steps, sensor_delay, noise_q, noise_v
        As :func:`full_loop` (noise of shape (N + 1, 5) or (0, 5)).
    tau_nominal, sizes, C, E, yd, yr, K, Phi, Gamma, dt, d
        :meth:`ControllerArrays.args` of a controller on the reduced model (nq = nu = 5).
    p : ndarray
        ``model.parameter_vector``.
    method : int
    fall_trunk, fall_hip : float
        Fall envelope: |φ6| [rad], hip height above the stance ankle [m].

    Returns
    -------
    Q, V : ndarray, shape (N + 1, 5)
    TAU : ndarray, shape (N + 1, 5)
    count : int
    fell : bool
    """
    nq = q0.shape[0]
    nu = tau_nominal.shape[1]
    nc, mb = C.shape[0], C.shape[1]
    Q = np.empty((n_steps + 1, nq))
    V = np.empty((n_steps + 1, nq))
    TAU = np.empty((n_steps + 1, nu))
    q = q0.copy()
    v = v0.copy()
    ring_q = np.empty((sensor_delay + 1, nq))
    ring_v = np.empty((sensor_delay + 1, nq))
    for i in range(sensor_delay + 1):
        ring_q[i] = q0
        ring_v[i] = v0
    qm = np.empty(nq)
    vm = np.empty(nq)
    zeta = np.zeros((nc, mb))
    sent = np.zeros((nc, max(d, 1) * mb))
    x = np.empty(3 * mb)
    e = np.empty(mb)
    u = np.empty(mb)
    tau = np.empty(nu)
    B = _rk.friction_matrix(p)
    l1, l2 = p[_L1], p[_L2]
    stage = np.empty((6, nq))
    count = 0
    fell = False
    for k in range(n_steps + 1):
        _measure(k, q, v, ring_q, ring_v, sensor_delay, noise_q, noise_v, qm, vm)
        _control_into(min(k, n_steps - 1), qm, vm, tau_nominal, sizes, C, E, yd, yr, K, Phi, Gamma, dt,
                      d, zeta, sent, x, e, u, tau)
        Q[k] = q
        V[k] = v
        TAU[k] = tau
        if k < n_steps:
            reduced_step(q, v, tau, p, B, dt, method, stage)
        count = k + 1
        finite = True
        for i in range(nq):
            if not math.isfinite(q[i]):
                finite = False
        hip = l1 * math.cos(Q[k, 0]) + l2 * math.cos(Q[k, 1])  # above the stance ankle
        if not finite or abs(Q[k, _PHI6]) > fall_trunk or hip < fall_hip:
            fell = True
            break
    return Q, V, TAU, count, fell


# --- Python side -------------------------------------------------------------------------------
def phase_noise(scenario: PhaseScenario, n_steps: int, nq: int) -> tuple[FloatArray, FloatArray]:
    """The measurement noise ``run_phase`` draws for a scenario, as arrays.

    ``run_phase`` draws, at each of its N + 1 steps, nq normal numbers for the angles then nq for
    the rates from ``numpy.random.default_rng(seed)``; these are the same draws, scaled.

    Parameters
    ----------
    scenario : PhaseScenario
    n_steps : int
        N.
    nq : int

    Returns
    -------
    noise_q, noise_v : ndarray, shape (N + 1, nq), or (0, nq) when that noise is zero
        [m, rad] and [m/s, rad/s].
    """
    empty = np.zeros((0, nq))
    if scenario.angle_noise_rad == 0.0 and scenario.rate_noise_rad_s == 0.0:
        return empty, empty.copy()
    draws = np.random.default_rng(scenario.seed).standard_normal((n_steps + 1, 2, nq))
    nq_ = scenario.angle_noise_rad * draws[:, 0]
    nv_ = scenario.rate_noise_rad_s * draws[:, 1]
    return (np.ascontiguousarray(nq_) if scenario.angle_noise_rad else empty,
            np.ascontiguousarray(nv_) if scenario.rate_noise_rad_s else empty.copy())


def _check(controller: ScheduledController | ControllerArrays, n_steps: int, nq: int,
           scenario: PhaseScenario) -> ControllerArrays:
    arrays = controller if isinstance(controller, ControllerArrays) else stack_controller(controller)
    if not (isinstance(n_steps, int | np.integer) and 1 <= n_steps <= arrays.n_steps):
        raise ParameterError("n_steps", n_steps,
                             f"an integer in 1 … {arrays.n_steps} (the controller's steps)")
    if arrays.nq != nq:
        raise ParameterError("controller", arrays.nq, f"a controller reading {nq} coordinates")
    if scenario.push is not None:
        raise ParameterError("scenario.push", scenario.push, "None (pushes: run_phase)")
    return arrays


def run_phase_compiled(plant: FullModel, controller: ScheduledController | ControllerArrays, q0: FloatArray,
                       v0: FloatArray, contacts: list[FootContact], n_steps: int,
                       scenario: PhaseScenario | None = None) -> PhaseRun:
    """:func:`~tests.support.single_phase.run_phase` with a scheduled controller, compiled.

    Parameters
    ----------
    plant : FullModel
    controller : ScheduledController or ControllerArrays
        Used from its reset state (not modified).
    q0, v0 : ndarray, shape (13,)
    contacts : list of FootContact
        The stance feet, fixed over the run.
    n_steps : int
        N ≤ the controller's steps.
    scenario : PhaseScenario, optional
        Without a push.

    Returns
    -------
    PhaseRun
        As ``run_phase``'s, to rounding.
    """
    sc = PhaseScenario() if scenario is None else scenario
    arrays = _check(controller, n_steps, plant.nq, sc)
    contact = contact_arrays(plant, contacts)
    noise_q, noise_v = phase_noise(sc, int(n_steps), plant.nq)
    c = np.ascontiguousarray
    Q, V, TAU, F, COP, FLAGS, count, fell = cast(Any, full_loop)(  # arguments spread from a tuple
        c(q0, dtype=float), c(v0, dtype=float), int(n_steps), round(sc.sensor_delay_s / sc.dt_s), noise_q,
        noise_v, *arrays.args(), contact.kinds, contact.references, contact.friction, contact.soles,
        plant.parameter_vector, float(sc.stabilisation[0]), float(sc.stabilisation[1]), METHODS[sc.method],
        float(sc.fall_trunk_rad), float(sc.fall_hip_height_m))
    n = int(count)
    status, reason = "COMPLETED", ""
    if fell:
        status = "FALLEN"
        q = Q[n - 1]
        reason = (f"at t = {(n - 1) * sc.dt_s:.3f} s: trunk {math.degrees(q[FullCoordinate.TRUNK]):.1f}° "
                  f"(limit ±{math.degrees(sc.fall_trunk_rad):.0f}°), hip height {q[1]:.3f} m (limit "
                  f"{sc.fall_hip_height_m:.2f} m)")
    return PhaseRun(np.arange(n) * sc.dt_s, Q[:n].T, V[:n].T, TAU[:n].T, np.moveaxis(F[:n], 0, -1),
                    COP[:n].T, FLAGS[:n].T, status, reason)


@dataclass(frozen=True)
class ReducedRun:
    """A recorded run of the reduced model: N + 1 samples (fewer if it fell).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    q, v : ndarray, shape (5, n)
        φ [rad], φ̇ [rad/s].
    tau_Nm : ndarray, shape (5, n)
        Torque over the step that starts at each sample (the last repeats the controller's
        output at step N − 1).
    status : str
        ``"COMPLETED"`` or ``"FALLEN"``.
    reason : str
    """

    time_s: FloatArray
    q: FloatArray
    v: FloatArray
    tau_Nm: FloatArray
    status: str
    reason: str


def run_reduced_compiled(plant: ReducedModel, controller: ScheduledController | ControllerArrays,
                         q0: FloatArray, v0: FloatArray, n_steps: int,
                         scenario: PhaseScenario | None = None) -> ReducedRun:
    """The compiled closed loop of the reduced model (:func:`reduced_loop`).

    Parameters
    ----------
    plant : ReducedModel
    controller : ScheduledController or ControllerArrays
        Channels on the reduced model (outputs (m, 5), torque maps (5, m)), e.g.
        :func:`reduced_single_support_channels`.
    q0, v0 : ndarray, shape (5,)
    n_steps : int
    scenario : PhaseScenario, optional
        dt, method, sensor delay, noise (seeded, as :func:`phase_noise`), fall envelope (trunk φ6,
        hip height above the stance ankle); no push; the stabilisation is unused (no contact).

    Returns
    -------
    ReducedRun
    """
    sc = PhaseScenario() if scenario is None else scenario
    arrays = _check(controller, n_steps, plant.nq, sc)
    noise_q, noise_v = phase_noise(sc, int(n_steps), plant.nq)
    c = np.ascontiguousarray
    Q, V, TAU, count, fell = cast(Any, reduced_loop)(  # arguments spread from a tuple
        c(q0, dtype=float), c(v0, dtype=float), int(n_steps), round(sc.sensor_delay_s / sc.dt_s), noise_q,
        noise_v, *arrays.args(), plant.parameter_vector, METHODS[sc.method], float(sc.fall_trunk_rad),
        float(sc.fall_hip_height_m))
    n = int(count)
    status, reason = "COMPLETED", ""
    if fell:
        status = "FALLEN"
        q = Q[n - 1]
        reason = (f"at t = {(n - 1) * sc.dt_s:.3f} s: trunk {math.degrees(q[ReducedCoordinate.PHI6]):.1f}° "
                  f"(limit ±{math.degrees(sc.fall_trunk_rad):.0f}°)")
    return ReducedRun(np.arange(n) * sc.dt_s, Q[:n].T, V[:n].T, TAU[:n].T, status, reason)


def reduced_single_support_channels(reduced: ReducedModel, phi: FloatArray, phi_rate: FloatArray,
                                    tau_nominal: FloatArray, grid_points: int = 34,
                                    sample_time_s: float | None = 1e-3, bandwidth_hz: float = 5.0,
                                    weights: LqrWeights | None = None
                                    ) -> tuple[TrackingChannel, TrackingChannel]:
    """The paper's per-leg scheme on the reduced model itself: stance leg and swing leg channels.

    Stance leg: joints τ1, τ2, τ4 (outputs θ = Dᵀφ of those joints; the hip regulates the trunk),
    swing leg: τ5, τ6; each a :func:`~sagittal.control.schedule.design_schedule` of
    :func:`~sagittal.control.error_dynamics.linearise_joints` designs on ``reduced`` at
    ``grid_points`` points spread evenly over the steps, looked up at every step, as
    :func:`~sagittal.control.tracking.single_support_channels` does for the full model.

    Parameters
    ----------
    reduced : ReducedModel
    phi, phi_rate : ndarray, shape (5, N)
        Desired φ [rad] and φ̇ [rad/s] at the control steps (e.g. ``reduced_angle_map(full, stance)
        @ q`` of a full-model motion).
    tau_nominal : ndarray, shape (5, N)
        The reduced model's nominal torques there [N·m] (its inverse dynamics).
    grid_points : int
    sample_time_s : float or None
        Control period of the sampled designs (None: continuous).
    bandwidth_hz : float
        Of the default weights (:func:`~sagittal.control.gain_design.bandwidth_weights`).
    weights : LqrWeights, optional

    Returns
    -------
    (TrackingChannel, TrackingChannel)
        Outputs (m, 5) and torque maps (5, m) on the reduced model's φ and τ.
    """
    phi, phi_rate, tau = (np.asarray(x, dtype=float) for x in (phi, phi_rate, tau_nominal))
    n = phi.shape[1]
    if phi.shape != (_RNQ, n) or phi_rate.shape != phi.shape or tau.shape != (_RNU, n):
        raise ParameterError("phi", phi.shape, f"phi, phi_rate of ({_RNQ}, N) and tau_nominal of ({_RNU}, N)")
    if not 2 <= grid_points <= n:
        raise ParameterError("grid_points", grid_points, f"an integer in 2 … {n}")
    grid = np.unique(np.linspace(0, n - 1, grid_points).round().astype(int))
    h = 1e-3 if sample_time_s is None else float(sample_time_s)
    D = np.asarray(reduced.torque_distribution(), dtype=float)
    channels = []
    for leg, name in (("stance", "stance leg (reduced model: τ1, τ2, τ4)"),
                      ("swing", "swing leg (reduced model: τ5, τ6)")):
        joints = leg_joints(reduced, leg)
        w = weights if weights is not None else bandwidth_weights(
            linearise_joints(reduced, phi[:, grid[0]], phi_rate[:, grid[0]], tau[:, grid[0]], joints),
            bandwidth_hz)
        schedule = design_schedule(reduced, phi[:, grid], phi_rate[:, grid], tau[:, grid], grid.astype(float),
                                   joints, w, sample_time_s=sample_time_s)
        C = np.ascontiguousarray(D.T[list(joints)])
        E = np.zeros((_RNU, len(joints)))
        for col, j in enumerate(joints):
            E[j, col] = 1.0
        channels.append(TrackingChannel(name, C, E, *channel_tracks(schedule, C @ phi, C @ phi_rate, h)))
    return channels[0], channels[1]
