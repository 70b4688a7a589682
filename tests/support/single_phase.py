"""Test support: the closed loop of one support phase, and the single-phase controllers.

No product path runs a single support phase alone (the walk, :mod:`sagittal.sim.walk`, runs the
whole gait); the tracking tests, the compiled loop's tests and the closed-loop benchmark do.

:func:`run_phase`: a controller at the plant's step on the compiled plant.

The plant is the full model with its stance foot as a contact constraint
(:mod:`sagittal.sim.compiled_contact`), advanced one fixed step per control period by
:func:`sagittal.sim.integrator.step` (torques held over the step). Each step the controller sees
a *measurement* (:class:`~sagittal.sim.sensor.Sensor`): the plant's state ``delay`` steps earlier
plus Gaussian noise on the angles and the rates (seeded: the same seed gives the same run), and
returns the joint torques. A push is an impulse P at the hip applied between two steps: the
velocity jump of the constrained plant, M Δq̇ = J_hipᵀ P + J_cᵀ Λ with J_c Δq̇ = 0 (the stance
holds; :func:`~sagittal.model.impact.hip_push_jump`). The run ends early with status ``FALLEN``
when the trunk leaves ±``fall_trunk_rad`` from the vertical or the hip drops below ``fall_hip_height_m``.

The controllers are called as ``(k, q, v) → τ`` at control step k along a tabled motion:
:class:`ScheduledController`, the paper's scheme (Fig. 13, channels of
:func:`~sagittal.control.tracking.single_support_channels`), and the two baselines on the same
six leg joints, :class:`PidController` (independent-joint PID with no model, the "traditional"
control the paper argues against) and :class:`ComputedTorqueController` (computed-torque PD on
the full model with its stance contact). The walk's own are in
:mod:`sagittal.control.walk_controller`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from sagittal.control.tracking import TrackingChannel, computed_torques, leg_pid_torques, pid_gains
from sagittal.conventions import FloatArray, FullCoordinate
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact
from sagittal.model.impact import hip_push_jump
from sagittal.model.planar import FullModel
from sagittal.sim.compiled_contact import MAX_ROWS, WORK_SHAPE, contact_arrays, foot_forces_from
from sagittal.sim.integrator import DEFAULT_STABILISATION, METHODS, contact_flags, step
from sagittal.sim.sensor import Sensor
from sagittal.sim.walk_events import Push

__all__ = ["ComputedTorqueController", "PhaseRun", "PhaseScenario", "PidController", "ScheduledController",
           "run_phase"]

Controller = Callable[[int, FloatArray, FloatArray], FloatArray]


@dataclass(frozen=True)
class PhaseScenario:
    """Disturbances and numerics of a run (all settable; defaults: none, 1 ms, RK4).

    Attributes
    ----------
    dt_s : float
        Plant step = control period [s].
    method : {"rk4", "semi_implicit_euler"}
    sensor_delay_s : float
        Rounded to whole steps.
    angle_noise_rad, rate_noise_rad_s : float
        Standard deviations of the measurement noise on every coordinate's angle (and the base
        position, in metres) and rate.
    seed : int
    push : Push, optional
    fall_trunk_rad : float
        |trunk| beyond which the run ends FALLEN (default 30°).
    fall_hip_height_m : float
        Hip height below which the run ends FALLEN.
    stabilisation : (float, float)
        Baumgarte (α, β) of the plant [1/s].
    """

    dt_s: float = 1e-3
    method: str = "rk4"
    sensor_delay_s: float = 0.0
    angle_noise_rad: float = 0.0
    rate_noise_rad_s: float = 0.0
    seed: int = 0
    push: Push | None = None
    fall_trunk_rad: float = math.radians(30.0)
    fall_hip_height_m: float = 0.4
    stabilisation: tuple[float, float] = DEFAULT_STABILISATION

    def __post_init__(self) -> None:
        if not (math.isfinite(self.dt_s) and self.dt_s > 0.0):
            raise ParameterError("dt_s", self.dt_s, "a step > 0 [s]")
        if self.method not in METHODS:
            raise ParameterError("method", self.method, "'rk4' or 'semi_implicit_euler'")
        for name in ("sensor_delay_s", "angle_noise_rad", "rate_noise_rad_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(name, value, "a finite value >= 0")


@dataclass(frozen=True)
class PhaseRun:
    """A recorded run: N + 1 samples at the step boundaries (fewer if it fell).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    q, v : ndarray, shape (13, n)
        The plant's state.
    tau_Nm : ndarray, shape (10, n)
        Applied torques over the step that starts at each sample (the last repeats).
    foot_forces : ndarray, shape (2, 3, n)
        Ground on (right, left) foot: (Fx, Fy, M) [N, N, N·m].
    cop_x_m : ndarray, shape (2, n)
    flags : ndarray of int, shape (2, n)
        Unilateral-contact check bits of the (right, left) foot (:func:`~sagittal.sim.integrator.
        contact_flags`; 0 when admissible or in the air).
    status : str
        ``"COMPLETED"`` or ``"FALLEN"``.
    reason : str
    """

    time_s: FloatArray
    q: FloatArray
    v: FloatArray
    tau_Nm: FloatArray
    foot_forces: FloatArray
    cop_x_m: FloatArray
    flags: np.ndarray
    status: str
    reason: str


def run_phase(plant: FullModel, controller: Controller, q0: FloatArray, v0: FloatArray,
              contacts: list[FootContact], n_steps: int,
              scenario: PhaseScenario | None = None) -> PhaseRun:
    """Simulate ``n_steps`` control periods of the closed loop (module docstring).

    Parameters
    ----------
    plant : FullModel
        The true body.
    controller : callable
        ``(k, q_measured, v_measured) → τ (10,)`` at step k.
    q0, v0 : ndarray, shape (13,)
        Initial state (consistent with ``contacts``).
    contacts : list of FootContact
        The stance feet, fixed over the run.
    n_steps : int
    scenario : PhaseScenario, optional

    Returns
    -------
    PhaseRun
    """
    sc = PhaseScenario() if scenario is None else scenario
    if not (isinstance(n_steps, int | np.integer) and n_steps >= 1):
        raise ParameterError("n_steps", n_steps, "an integer >= 1")
    arrays = contact_arrays(plant, contacts)
    p = plant.parameter_vector
    q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
    sensor = Sensor(q, v, round(sc.sensor_delay_s / sc.dt_s), sc.angle_noise_rad, sc.rate_noise_rad_s,
                    sc.seed)
    zeros = np.zeros(plant.nu)
    work, lam, stage = np.empty(WORK_SHAPE), np.zeros(MAX_ROWS), np.empty((7, plant.nq))
    method = METHODS[sc.method]
    alpha, beta = sc.stabilisation
    T: list[float] = []
    Q: list[FloatArray] = []
    V: list[FloatArray] = []
    U: list[FloatArray] = []
    F: list[FloatArray] = []
    C: list[FloatArray] = []
    FL: list[np.ndarray] = []
    status, reason = "COMPLETED", ""
    pushed = sc.push is None
    for k in range(n_steps + 1):
        t = k * sc.dt_s
        if not pushed and sc.push is not None and t >= sc.push.time_s - 1e-12:
            v = v + hip_push_jump(plant, q, contacts, sc.push.impulse_N_s)
            pushed = True
        q_meas, v_meas = sensor.read(q, v)
        tau = np.ascontiguousarray(controller(min(k, n_steps - 1), q_meas, v_meas), dtype=float)
        q_start, v_start = q.copy(), v.copy()
        if k < n_steps:
            _, P = step(q, v, tau, zeros, zeros, arrays.kinds, arrays.references, arrays.soles, p,
                        sc.dt_s, alpha, beta, method, work, lam, stage)
            forces, cop = foot_forces_from(P, q_start, lam, arrays.kinds, arrays.soles)
        else:
            forces, cop = F[-1], C[-1]
        T.append(t)
        Q.append(q_start)
        V.append(v_start)
        U.append(tau)
        F.append(np.array(forces))
        C.append(np.array(cop))
        FL.append(np.array(contact_flags(q_start, arrays.kinds, arrays.friction, arrays.soles,
                                         np.array(forces), np.array(cop), p)))
        trunk = q_start[FullCoordinate.TRUNK]
        fell = abs(trunk) > sc.fall_trunk_rad or q_start[1] < sc.fall_hip_height_m
        if not np.all(np.isfinite(q)) or fell:
            status = "FALLEN"
            reason = (f"at t = {t:.3f} s: trunk {math.degrees(trunk):.1f}° (limit "
                      f"±{math.degrees(sc.fall_trunk_rad):.0f}°), hip height {q_start[1]:.3f} m (limit "
                      f"{sc.fall_hip_height_m:.2f} m)")
            break
    return PhaseRun(np.array(T), np.array(Q).T, np.array(V).T, np.array(U).T,
                    np.moveaxis(np.array(F), 0, -1), np.array(C).T, np.array(FL).T, status, reason)


@dataclass
class ScheduledController:
    """The paper's controller (Fig. 13): τ = τ_nom + Σ_c E_c u_c (module docstring).

    With a sensor delay of d steps the measurement at step k is the state at k − d. The error is
    then taken against the desired motion *at k − d* and carried to step k by the scheduled
    linear model of each channel and the corrections already sent (a state predictor, the
    discrete Smith predictor): x̂_{j+1} = A_d,j x̂_j + B_d,j u_j for j = k − d … k − 1, and
    u_k = −K_k x̂_k. Without it, comparing a 5 ms old state with the present desired motion
    reads the gait's own progress (≈ 5 ms × 5 rad/s ≈ 1.4°) as an error.

    Parameters
    ----------
    tau_nominal : ndarray, shape (10, N)
        Nominal torques at the control steps [N·m].
    channels : sequence of TrackingChannel
    dt_s : float
        Control period [s] (the integrators' step).
    delay_steps : int
        d, the measurement delay the controller compensates (0: none).
    """

    tau_nominal: FloatArray
    channels: Sequence[TrackingChannel]
    dt_s: float
    delay_steps: int = 0
    _zeta: list[FloatArray] = field(init=False, repr=False)
    _sent: list[list[FloatArray]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.tau_nominal = np.asarray(self.tau_nominal, dtype=float)
        n = self.tau_nominal.shape[1]
        for c in self.channels:
            if c.gains.shape[0] != n or c.y_desired.shape[1] != n:
                raise ParameterError("channels", c.name,
                                     f"gains and desired outputs at the {n} control steps")
        if not (isinstance(self.delay_steps, int | np.integer) and self.delay_steps >= 0):
            raise ParameterError("delay_steps", self.delay_steps, "an integer >= 0")
        self.reset()

    def reset(self) -> None:
        """Zero the integrators and forget the corrections sent."""
        self._zeta = [np.zeros(c.output.shape[0]) for c in self.channels]
        self._sent = [[np.zeros(c.output.shape[0]) for _ in range(self.delay_steps)] for c in self.channels]

    def __call__(self, k: int, q: FloatArray, v: FloatArray) -> FloatArray:
        """Torques (10,) [N·m] at control step k from the measurement q, q̇ (13,) (of step k − d)."""
        tau = self.tau_nominal[:, k].copy()
        d = self.delay_steps
        past = max(k - d, 0)
        for c, zeta, sent in zip(self.channels, self._zeta, self._sent, strict=True):
            e = c.output @ q - c.y_desired[:, past]
            de = c.output @ v - c.y_rate_desired[:, past]
            last = c.transition.shape[0] - 1  # the corrections of steps k − d … k − 1
            x = c.predict(np.concatenate([e, de, zeta]),
                          ((min(past + i, last), u) for i, u in enumerate(sent)))
            u_k = -(c.gains[k] @ x)
            tau += c.torque_map @ u_k
            zeta += self.dt_s * e
            if d:
                sent.pop(0)
                sent.append(u_k)
        return tau


@dataclass
class PidController:
    """Independent-joint PID on the six leg joints, no model ("traditional" control).

    Each joint j: τ_j = −(K_p e_j + K_d ė_j + K_i ∫e_j), e = q_j − q_j,d, gains from a decoupled
    second-order design on the joint's own inertia I_j (the diagonal of the mass matrix at the
    first desired state): K_p = I_j ω², K_d = 2 ζ I_j ω, K_i = K_p ω / 10 (the integrator an
    order of magnitude slower). Arms not driven.

    Parameters
    ----------
    q_desired, v_desired : ndarray, shape (13, N)
    inertia : ndarray, shape (10,)
        I_j [kg·m²].
    dt_s : float
    bandwidth_hz : float
        ω / 2π (default 5 Hz).
    damping_ratio : float
    """

    q_desired: FloatArray
    v_desired: FloatArray
    inertia: FloatArray
    dt_s: float
    bandwidth_hz: float = 5.0
    damping_ratio: float = 1.0
    _zeta: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.kp, self.kd, self.ki = pid_gains(self.inertia, self.bandwidth_hz, self.damping_ratio)
        self.reset()

    def reset(self) -> None:
        self._zeta = np.zeros(10)

    def __call__(self, k: int, q: FloatArray, v: FloatArray) -> FloatArray:
        return leg_pid_torques((self.kp, self.kd, self.ki), self._zeta, q, v, self.q_desired[:, k],
                               self.v_desired[:, k], self.dt_s)


@dataclass
class ComputedTorqueController:
    """Computed-torque PD on the full model with its stance contact (a model-based baseline).

    The commanded joint acceleration a_j = q̈_d + K_d (q̇_d − q̇) + K_p (q_d − q) (K_p = ω²,
    K_d = 2 ζ ω) with the base acceleration that keeps the stance contact (J a = −J̇ q̇), turned
    into torques by the controller model's constrained inverse dynamics at the measured state.
    The arms' torques are dropped (not driven, as in the other schemes).

    Parameters
    ----------
    model : FullModel
        The controller's model.
    contact : FootContact
    q_desired, v_desired, a_desired : ndarray, shape (13, N)
    bandwidth_hz, damping_ratio : float
    """

    model: FullModel
    contact: FootContact
    q_desired: FloatArray
    v_desired: FloatArray
    a_desired: FloatArray
    bandwidth_hz: float = 5.0
    damping_ratio: float = 1.0

    def reset(self) -> None:
        """Stateless."""

    def __call__(self, k: int, q: FloatArray, v: FloatArray) -> FloatArray:
        return computed_torques(self.model, q, v, self.q_desired[:, k], self.v_desired[:, k],
                                self.a_desired[:, k], [self.contact], self.bandwidth_hz, self.damping_ratio)

