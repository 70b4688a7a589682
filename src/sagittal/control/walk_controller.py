"""The paper's controller over a whole gait: one channel set per support configuration.

:mod:`sagittal.control.tracking` builds the per-leg channels of one support phase. Walking
switches between four configurations (§2.2.4: a single-support and a double-support schedule,
for either leg):

* ``right_support`` / ``left_support`` — that leg's stance channel (the reduced model with its
  pinned ankle; the stance hip regulates the trunk) and the other leg's swing channel;
* ``double_right_leading`` / ``double_left_leading`` — the leading leg (the one that struck last)
  as the stance channel and the trailing leg on its own full-model rows.

Each configuration's schedule is designed on the samples of the nominal cycle where the nominal
motion is in that configuration, and looked up (eq. 27, by the nominal angles) at every sample
of the cycle, clamped and flagged outside it: so a configuration entered early or late (the
switch follows the measured contact force, not the clock) still has defined gains.

The desired motion, its nominal torques, gains and the predictor's sampled models are tabled on
M samples of one cycle; at time t the controller reads them at t mod T (gains at the nearest
sample). The desired motion is interpolated by quintic Hermite from (q, q̇, q̈) at the samples
(:meth:`CycleTable.desired`): linear interpolation misses q by up to Δ² q̈ / 8, ~6e-6 rad at
1 kHz in swing — the table's spacing is T / round(T / dt), not dt, so the controller's times
drift across the samples.

The torque is held over the control period (zero-order hold, ZOH), and a held torque cannot
follow a time-varying τ_nom: the plant's sampled state cannot be (q_d, q̇_d) at every sample.
With B = ∂q̈/∂τ (the constrained model's, the motion's contacts), a torque τ_k held over
[t_k, t_k + h] from (q_d, q̇_d + ε_k) gives, to O(h⁴) (Taylor in s of τ_nom(t_k + s)):

    q_{k+1} − q_d(t_{k+1}) = h ε_k + B [h²/2 (τ_k − τ̄_k) + h³/12 τ̇ + h⁴/24 τ̈],
    ε_{k+1} = ε_k + B h (τ_k − τ̄_k),   τ̄_k = τ(t_k + h/2) + h²/24 τ̈ (the step's mean).

Holding the mean (ε = 0, the velocity kept) leaves the position B τ̇ h³/12 off per step,
which the feedback meets as an O(h²) tracking floor (measured, ideal single support at 1 kHz:
2.8e-5 rad; 4.9e-4 rad reading τ_nom at t, the hold lagging by h/2). The positions are exact at
every sample with

    ε_k = −h²/12 B τ̇(t_k),   τ_k = τ(t_k + h/2) − h²/24 τ̈,

the ZOH-consistent reference: the controller tracks q_d and q̇_d + ε
(:meth:`CycleTable.velocity_offset`) and feeds the torque of :meth:`CycleTable.nominal_torque`
with ``hold_s = h``. τ̇, τ̈ are the table's finite differences within each configuration (the
torques jump at contact changes) and τ between samples is cubic Hermite from (τ, τ̇).

Contact events lie on samples (the walks' gait is retimed onto the control grid,
:meth:`~sagittal.reference.segment_reference.SegmentReference.on_grid`), so each held step lies
within one configuration: the step that ends on an event holds the old configuration's torque,
from its left limits there (:func:`torque_rates`). The offset ε changes at an event: the plant
arrives with the old one, ε⁻ = −h²/12 B⁻ τ̇⁻ (projected onto the new contacts P ε⁻ where a foot
lands: the impact, or the tangential landing's impulse, stops the foot's share of it), and the
new configuration needs ε⁺ = −h²/12 B τ̇. The event's first step carries Δτ = B⁺ (ε⁺ − P ε⁻) / h,
which moves the offset in one step at a cost of (h/2) |ε⁺ − P ε⁻| in position
(:attr:`CycleTable.event_offsets`; measured, ideal walk: 1.9e-5 rad by the first toe off without
it, 2.7e-7 rad over 10 cycles with it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from sagittal.control.estimation import ComplementaryFilter
from sagittal.control.gain_design import LqrWeights
from sagittal.control.support_limits import SupportLimits
from sagittal.control.tracking import (
    TrackingChannel,
    WeightPair,
    computed_torques,
    leg_pid_torques,
    pid_gains,
    single_support_channels,
    single_support_weights,
)
from sagittal.conventions import Configuration, FloatArray, Side
from sagittal.errors import ParameterError
from sagittal.interpolation import quintic_hermite
from sagittal.model.contact import FootContact, lowest_sole_point
from sagittal.model.planar import FullModel

__all__ = ["CONFIGURATIONS", "SCHEDULE_POINTS", "CycleTable", "SoleLimits", "StartMotion", "TouchSensing",
           "WalkController", "torque_rates", "walk_channels", "walk_weights"]

#: Scheduling points of each support configuration's gains (:func:`walk_channels`): each
#: configuration needs at least this many control steps.
SCHEDULE_POINTS = 24

#: The controller's configurations (the flat foot of each, single support's stance foot or double
#: support's leading one, is :attr:`Configuration.stance`; the trailing one rolls in pre-swing).
CONFIGURATIONS = tuple(Configuration)


@dataclass(frozen=True)
class SoleLimits:
    """What a flat foot can pass to the ground: its heel and toe ahead of the ankle, the ankle's
    height, and the moment of the foot's weight about the ankle.

    A still, flat foot balances the ankle torque τ (on the foot), the ground force (Fx, Fy) at
    the centre of pressure x_c and its weight: x_c − x_a = (w − τ − h Fx) / Fy with
    w = m_f g c_f (checked against the constrained inverse dynamics to 2 mm, the foot's own
    inertia neglected). Keeping x_c within [heel + margin, toe − margin] bounds τ.

    Attributes
    ----------
    heel_m, toe_m : float
        Heel (< 0) and toe (> 0) x relative to the ankle [m].
    ankle_height_m : float
    weight_moment_Nm : float
        w = m_f g c_f [N·m].
    """

    heel_m: float
    toe_m: float
    ankle_height_m: float
    weight_moment_Nm: float

    @classmethod
    def of(cls, model: FullModel, side: str) -> SoleLimits:
        assert model.body is not None
        foot = model.body.leg(side).foot
        return cls(-foot.heel_m, foot.toe_m, foot.ankle_height_m,
                   foot.mass_kg * model.gravity_m_s2 * foot.com_forward_m)

    def ankle_torque_range(self, fx: float, fy: float, margin: float) -> tuple[float, float]:
        """(lo, hi) of τ [N·m] with the centre of pressure inside by ``margin`` [m]; (inf, −inf)
        (empty) for a foot that carries no load."""
        if fy <= 0.0:
            return math.inf, -math.inf
        base = self.weight_moment_Nm - self.ankle_height_m * fx
        return base - fy * (self.toe_m - margin), base - fy * (self.heel_m + margin)


@dataclass(frozen=True)
class TouchSensing:
    """Whether a foot whose pad reads nothing touches the floor: its sole's lowest point, by the
    measured angles and the controller's model, within ``tolerance_m`` of it.

    A foot set down tangentially, at rest (an impact-free walk's landing), touches the floor
    carrying nothing: its pad reads 0 as in the air, and the single-support torques, which fit
    it in the air as well (they hold it where it is), would never load it. Touching, it gets
    the nominal configuration's torques, which put the designed load on it.

    Attributes
    ----------
    model : FullModel
    tolerance_m : float
        [m]; default :data:`~sagittal.sim.walk.LANDING_TOLERANCE_M`'s 10 µm, far below a
        measured pose's noise (0.1° on a leg is ~1 mm at the sole): a touch sensed this way
        needs a clean measurement.
    """

    model: FullModel
    tolerance_m: float = 1e-5

    def touching(self, q: FloatArray, side: str) -> bool:
        """Whether the ``side`` sole lies within the tolerance of the floor at q (13,)."""
        point, _ = lowest_sole_point(self.model, q, side)  # type: ignore[arg-type]
        return abs(float(point[1])) <= self.tolerance_m


@dataclass(frozen=True)
class StartMotion:
    """A desired motion that starts the walk and joins the cycle, as offsets from the cycle.

    Tabled on K samples ``spacing_s`` apart from ``time_s``: (q, q̇, q̈) of the start minus the
    cycle's. :meth:`CycleTable.desired` interpolates the start's own states (cycle plus offset
    at the samples) between them; before ``time_s`` (a delayed measurement's time) it holds the
    first, after the last sample the start has joined the cycle. Made from a planned start
    (:func:`~sagittal.inverse.gait_initiation.initiation_motion`) by :meth:`of`.

    Attributes
    ----------
    time_s : float
        The start [s, gait clock].
    spacing_s : float
    dq, dv, da : ndarray, shape (13, K)
    """

    time_s: float
    spacing_s: float
    dq: FloatArray
    dv: FloatArray
    da: FloatArray

    def __post_init__(self) -> None:
        if not (math.isfinite(self.spacing_s) and self.spacing_s > 0.0):
            raise ParameterError("spacing_s", self.spacing_s, "a sample spacing > 0 [s]")
        if not self.dq.shape == self.dv.shape == self.da.shape or self.dq.ndim != 2 or self.dq.shape[1] < 2:
            raise ParameterError("dq", self.dq.shape, "offsets (13, K), K ≥ 2, the same for dq, dv, da")

    @classmethod
    def of(cls, times: FloatArray, q: FloatArray, qd: FloatArray, qdd: FloatArray,
           cycle: Callable[[float], tuple[FloatArray, FloatArray, FloatArray]]) -> StartMotion:
        """The offsets of the start (q, q̇, q̈) (13, K) at evenly spaced ``times`` from ``cycle``."""
        rows = [np.array(x).T for x in zip(*(cycle(float(t)) for t in times), strict=True)]
        return cls(float(times[0]), float(times[1] - times[0]), q - rows[0], qd - rows[1], qdd - rows[2])

    @property
    def duration_s(self) -> float:
        """From ``time_s`` to the last sample [s]."""
        return self.spacing_s * (self.dq.shape[1] - 1)


@dataclass(frozen=True)
class CycleTable:
    """The desired motion and nominal torques on M samples of one cycle (t = 0 at right heel strike).

    Attributes
    ----------
    period_s : float
    stride_m : float
        Base advance per cycle [m].
    q, qd, qdd : ndarray, shape (13, M)
    tau_nominal : ndarray, shape (10, M)
        [N·m].
    phase : tuple of str, length M
        The nominal motion's phase labels.
    leading : tuple of str, length M
        The leading (base) foot of each sample.
    tau_single : dict, optional
        ``"right_support"`` / ``"left_support"`` → (10, M): the inverse plant of the same desired
        motion with that foot alone on the ground (held as a wrench), at every sample. When the
        measured contacts put the walk in single support while the nominal motion is still in
        double support (an early toe off) or the reverse, the nominal torques follow the
        *measured* configuration: a foot that has left the ground gets its swing torques, not its
        push-off.
    start : StartMotion, optional
        Added to :meth:`desired` (and to the channels' desired outputs by the controllers).
    start_torques : ndarray, shape (10, K), optional
        The nominal torques of the start on its K samples (the inverse plant of the start's
        motion, which the cycle's torques are not); :meth:`nominal_torque` reads them over the
        start.
    start_phase, start_leading : tuple of str, length K, optional
        The start's phase labels and leading feet (:meth:`start_table`).
    torque_rates : dict, optional
        ``"nominal"`` and the keys of :attr:`tau_single` → (τ̇, τ̈, left limits): the tables'
        time derivatives, each (10, M), and (τ, τ̇, τ̈) (3, 10, M) of the configuration before
        each sample (:func:`torque_rates`), for the ZOH-consistent torque (module docstring).
        Without them :meth:`nominal_torque` interpolates linearly.
    driven_jerk : ndarray, shape (13, M), optional
        B τ̇_nom: the rate of the desired acceleration the nominal torque's rate drives (B the
        constrained ∂q̈/∂τ with the motion's contacts), for :meth:`velocity_offset`.
    event_offsets : dict, optional
        Sample j of a contact event → (B⁻ τ̇⁻ (13,), D (10,)): the old configuration's B τ̇
        (its contacts, its left-limit rate), which the held torques leave in the state measured
        at the event, and D = B⁺ (B τ̇ − P B⁻ τ̇⁻), with which the event's first step moves the
        velocity offset to the new configuration's (P: projected onto the new contacts where a
        foot lands, as the plant's landing does; module docstring).
    """

    period_s: float
    stride_m: float
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    tau_nominal: FloatArray
    phase: tuple[str, ...]
    leading: tuple[str, ...]
    tau_single: Mapping[str, FloatArray] | None = None
    start: StartMotion | None = None
    start_torques: FloatArray | None = None
    start_phase: tuple[str, ...] | None = None
    start_leading: tuple[str, ...] | None = None
    torque_rates: dict[str, tuple[FloatArray, FloatArray, FloatArray]] | None = None
    driven_jerk: FloatArray | None = None
    event_offsets: dict[int, tuple[FloatArray, FloatArray]] | None = None

    @property
    def samples(self) -> int:
        return int(self.q.shape[1])

    def configuration(self, j: int) -> Configuration:
        """The nominal configuration at sample j."""
        return Configuration.of(self.phase[j], self.leading[j])

    def position(self, t: float) -> tuple[int, int, float]:
        """(sample i, next sample, fraction) of time t on the cycle."""
        x = (t % self.period_s) / self.period_s * self.samples
        if abs(x - round(x)) < 1e-9:  # on a sample (a time on the control grid, up to rounding)
            x = float(round(x))
        i = int(np.floor(x)) % self.samples
        return i, (i + 1) % self.samples, float(x - np.floor(x))

    def desired(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """q, q̇, q̈ (13,) of the desired motion at time t (base x advanced by the cycles): quintic
        Hermite between the samples from their (q, q̇, q̈), exact to O(Δ⁶) where the motion is
        smooth (module docstring). While the start lasts, between the start's own samples (the
        cycle's plus the start's offsets there); before it, the start's first state."""
        start = self.start
        if start is not None:
            x = (t - start.time_s) / start.spacing_s
            if abs(x - round(x)) < 1e-9:  # on a sample: that sample's own state, not its interval's end
                x = float(round(x))
            last = start.dq.shape[1] - 1
            if x < last:
                # Not the cycle plus interpolated offsets: the cycle's own jumps (its heel strikes'
                # velocity, its toe offs' acceleration) would leak into the start between two of
                # its samples (measured, from standing: a 60 N·m ankle spike at the cycle's right
                # heel strike, 0.99 s, in the start's first stance).
                k = min(max(int(np.floor(x)), 0), last - 1)
                f = min(max(x - k, 0.0), 1.0)
                states = self._start_states
                return _quintic([y[:, k] for y in states], [y[:, k + 1] for y in states], f, start.spacing_s)
        i, j, s = self.position(t)
        step = self.period_s / self.samples
        q_j = self.q[:, j].copy()
        if j == 0:  # across the cycle end: the next cycle's base x
            q_j[0] += self.stride_m
        q, qd, qdd = _quintic((self.q[:, i], self.qd[:, i], self.qdd[:, i]),
                              (q_j, self.qd[:, j], self.qdd[:, j]), s, step)
        q[0] += np.floor(t / self.period_s) * self.stride_m
        return q, qd, qdd

    def start_table(self) -> CycleTable:
        """The start (:attr:`start`, :attr:`start_torques`) as a table of its own samples: its
        desired motion, nominal torques and configurations (for :func:`walk_channels`)."""
        if (self.start is None or self.start_torques is None or self.start_phase is None
                or self.start_leading is None):
            raise ParameterError("start", self.start, "a start with its torques, phases and leading feet")
        q, qd, qdd = self._start_states
        return CycleTable(self.period_s, self.stride_m, q, qd, qdd, self.start_torques, self.start_phase,
                          self.start_leading)

    @cached_property
    def _start_states(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(q, q̇, q̈) (13, K) of the start at its samples: the cycle's there plus the offsets."""
        start = self.start
        assert start is not None
        times = start.time_s + np.arange(start.dq.shape[1]) * start.spacing_s
        rows = [np.array(x).T for x in zip(*(replace(self, start=None).desired(float(t)) for t in times),
                                           strict=True)]
        return rows[0] + start.dq, rows[1] + start.dv, rows[2] + start.da

    def velocity_offset(self, t: float, hold_s: float) -> FloatArray:
        """ε (13,) = −h²/12 B τ̇_nom at time t, h = ``hold_s``: the ZOH-consistent reference
        velocity is q̇_d + ε (module docstring); zero without :attr:`driven_jerk`, and while the
        start lasts (its own B τ̇ is not tabled; the cycle's is not its)."""
        start = self.start
        if (self.driven_jerk is None or hold_s == 0.0
                or (start is not None and t < start.time_s + start.duration_s)):
            return np.zeros(self.q.shape[0])
        i, j, s = self.position(t)
        if s == 0.0 and self.event_offsets is not None and i in self.event_offsets:
            return -(hold_s**2 / 12.0) * self.event_offsets[i][0]  # what the held torques carry in
        return -(hold_s**2 / 12.0) * ((1.0 - s) * self.driven_jerk[:, i] + s * self.driven_jerk[:, j])

    def nominal_torque(self, t: float, configuration: str | None = None, hold_s: float = 0.0) -> FloatArray:
        """τ_nom (10,) at time t; for a single-support ``configuration`` that differs from the
        nominal one, the inverse plant with that foot alone (:attr:`tau_single`).

        ``hold_s`` = h > 0: the torque to hold over [t, t + h], τ(t + h/2) − h²/24 τ̈ (the
        ZOH-consistent torque of the module docstring; with :attr:`torque_rates`, τ by cubic
        Hermite between the samples; without, linearly at t + h/2)."""
        event = self._event_torque(t, hold_s)
        t = t + 0.5 * hold_s
        if self.start is not None and self.start_torques is not None:
            x = (t - self.start.time_s) / self.start.spacing_s
            k = int(np.floor(x))
            if 0 <= k < self.start_torques.shape[1] - 1:
                f = x - k
                return np.asarray((1.0 - f) * self.start_torques[:, k] + f * self.start_torques[:, k + 1])
        i, j, s = self.position(t)
        table, key = self.tau_nominal, "nominal"
        if (configuration is not None and self.tau_single is not None and configuration in self.tau_single
                and configuration != self.configuration(i)):
            table, key = self.tau_single[configuration], configuration
        if self.torque_rates is None or key not in self.torque_rates:
            tau = (1.0 - s) * table[:, i] + s * table[:, j]
            return np.asarray(tau + event if key == "nominal" else tau)
        rate, acc, limits = self.torque_rates[key]
        step = self.period_s / self.samples
        # At j's end the interval's own configuration's (τ, τ̇, τ̈): its left limits where j
        # opens another (a contact event on the sample: the step before it is wholly before it).
        end = limits[:, :, j]
        # Cubic Hermite from (τ, τ̇) at samples i and j (the rates one-sided inside a configuration).
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, 3 * s**2 - 2 * s**3, s**3 - s**2
        tau = h00 * table[:, i] + h10 * step * rate[:, i] + h01 * end[0] + h11 * step * end[1]
        tau = tau - (hold_s**2 / 24.0) * ((1.0 - s) * acc[:, i] + s * end[2])
        return np.asarray(tau + event if key == "nominal" else tau)

    def _event_torque(self, t: float, hold_s: float) -> FloatArray | float:
        """−h/12 D (10,) for the step held from t on a contact event's sample (:attr:`event_offsets`),
        else 0."""
        if hold_s == 0.0 or self.event_offsets is None:
            return 0.0
        i, _, s = self.position(t)
        if s != 0.0 or i not in self.event_offsets:
            return 0.0
        return -(hold_s / 12.0) * self.event_offsets[i][1]


def _quintic(a: Sequence[FloatArray], b: Sequence[FloatArray], s: float, step: float
             ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(q, q̇, q̈) at fraction s of a ``step`` [s] long interval from (q, q̇, q̈) ``a`` at its start
    and ``b`` at its end (:func:`~sagittal.interpolation.quintic_hermite`)."""
    ends = np.stack([a[0], step * a[1], step**2 * a[2], b[0], step * b[1], step**2 * b[2]])
    p, dp, ddp = quintic_hermite(ends, s)
    return p, dp / step, ddp / step**2


def torque_rates(tau: FloatArray, segments: Sequence[str], step_s: float,
                 stencil: int = 5) -> tuple[FloatArray, FloatArray, FloatArray]:
    """τ̇, τ̈ (each like ``tau``, (n, M)) of a periodic table sampled every ``step_s``, by
    finite differences inside each run of equal ``segments`` labels (the configurations: the
    torques jump where the contacts change): at each sample the Lagrange polynomial through the
    ``stencil`` nearest samples of its run (centred where it can be, one-sided at the run's ends;
    error O(Δ^(stencil − 1)) for τ̇); and the left limits (3, n, M): (τ, τ̇, τ̈) the run before a
    run's first sample extrapolates to there (its last ``stencil`` samples' polynomial), the
    sample's own elsewhere — a step that ends on a contact event holds the torque of the
    configuration before it (:meth:`CycleTable.nominal_torque`)."""
    n = tau.shape[1]
    labels = list(segments)
    rate, acc = np.zeros_like(tau), np.zeros_like(tau)
    # Runs of equal labels on the cycle (a run may wrap around the cycle end).
    starts = [j for j in range(n) if labels[j] != labels[j - 1]] or [0]

    def weights(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The value, first and second derivative weights at 0 of the samples at offsets x."""
        m = x.size
        V = np.vander(x, m, increasing=True).T  # V[k, i] = x_i^k
        e = np.zeros((m, 3))
        e[0, 0] = 1.0
        if m > 1:
            e[1, 1] = 1.0
        if m > 2:
            e[2, 2] = 2.0
        w = np.linalg.solve(V, e)
        return w[:, 0], w[:, 1], w[:, 2]

    limits = np.zeros((3, *tau.shape))
    for r, a in enumerate(starts):
        b = starts[(r + 1) % len(starts)] if len(starts) > 1 else a + n
        length = (b - a) % n or n
        idx = (a + np.arange(length)) % n
        m = min(stencil, length)
        for p in range(length):
            lo = min(max(p - m // 2, 0), length - m)
            _, w1, w2 = weights((np.arange(lo, lo + m) - p) * step_s)
            cols = idx[lo:lo + m]
            rate[:, idx[p]] = tau[:, cols] @ w1
            acc[:, idx[p]] = tau[:, cols] @ w2
        if len(starts) > 1:  # this run's last samples extrapolated one step on, to the next run's start
            w0, w1, w2 = weights((np.arange(length - m, length) - length) * step_s)
            cols = idx[length - m:]
            limits[:, :, b % n] = np.stack([tau[:, cols] @ w for w in (w0, w1, w2)])
    inside = np.ones(n, dtype=bool)
    if len(starts) > 1:
        inside[starts] = False
    for k, own in enumerate((tau, rate, acc)):
        limits[k][:, inside] = own[:, inside]
    return rate, acc, limits


def _configuration_masks(table: CycleTable) -> dict[str, np.ndarray]:
    """Each configuration's samples (bool (M,)) on the table."""
    configs = np.array([table.configuration(j) for j in range(table.samples)])
    return {name: configs == name for name in CONFIGURATIONS}


def _stance_side(configuration: str) -> Side:
    return Configuration(configuration).stance


def walk_weights(design: FullModel, table: CycleTable, bandwidth_hz: float = 5.0,
                 stance_design: str = "reduced") -> dict[str, WeightPair]:
    """The default weights of :func:`walk_channels`: per configuration, the (stance, swing)
    designs' :func:`~sagittal.control.tracking.single_support_weights`, the torque scale read at
    the configuration's first sample on ``table``.

    Parameters
    ----------
    design : FullModel
    table : CycleTable
    bandwidth_hz : float
        The loops' target bandwidth [Hz].
    stance_design : {"reduced", "constrained"}

    Returns
    -------
    dict
        Configuration → (stance LqrWeights, swing LqrWeights).

    Raises
    ------
    ParameterError
        A configuration absent from the table.
    """
    out: dict[str, WeightPair] = {}
    for name, mask in _configuration_masks(table).items():
        if not mask.any():
            raise ParameterError("table", name, "samples of each configuration")
        out[name] = single_support_weights(design, table.q, table.qd, table.qdd, table.tau_nominal,
                                           _stance_side(name), bandwidth_hz, mask, stance_design)
    return out


def walk_channels(design: FullModel, table: CycleTable,
                  weights: LqrWeights | Mapping[str, WeightPair] | None = None,
                  sample_time_s: float = 1e-3, bandwidth_hz: float = 5.0, grid_points: int = SCHEDULE_POINTS,
                  stance_design: str = "reduced") -> dict[str, tuple[TrackingChannel, TrackingChannel]]:
    """The channel sets of the four configurations along the table (module docstring).

    Parameters
    ----------
    design : FullModel
        The controller's model.
    table : CycleTable
        The cycle, or a start's own samples (:meth:`CycleTable.start_table`).
    weights : LqrWeights or dict, optional
        Of every design, or per configuration the (stance, swing) pair (:func:`walk_weights`);
        default :func:`walk_weights` of ``table`` itself. A start's channels take the cycle's
        (``walk_weights(design, cycle)``), one cost for the whole walk. The default's torque
        scale, read at each configuration's first sample, would be read at the standing pose for
        the start's right support (its first stance and its second, walking one, are one
        configuration), where the stance joints' effective inertias 1/b_jj are about three times
        smaller than in walking (reduced model, ankle 0.82 against 2.4 kg·m² after the double
        support). Measured, start from standing with a 10 % heavier model: R 7–12 times the
        cycle's, and the second stance got a third to a half of the stance gains a walking
        torque scale gives it; the trunk, the sum of the stance joints' errors, leaned to −0.55°
        there (−0.42° with the cycle's weights).
    sample_time_s : float
        The control period the gains are designed for [s].
    bandwidth_hz : float
        For the default weights [Hz].
    grid_points : int
        Scheduling points per configuration.
    stance_design : {"reduced", "constrained"}

    Returns
    -------
    dict
        Configuration → (stance channel, swing channel).
    """
    out: dict[str, tuple[TrackingChannel, TrackingChannel]] = {}
    for name, mask in _configuration_masks(table).items():
        if mask.sum() < grid_points:
            raise ParameterError("table", name, f"at least {grid_points} samples of each configuration")
        if weights is None or isinstance(weights, LqrWeights):
            chosen: LqrWeights | WeightPair | None = weights
        elif name in weights:
            chosen = weights[name]
        else:
            raise ParameterError("weights", sorted(weights), f"weights for each of {CONFIGURATIONS}")
        out[name] = single_support_channels(design, table.q, table.qd, table.qdd, table.tau_nominal,
                                            _stance_side(name), chosen, grid_points, sample_time_s,
                                            bandwidth_hz, mask, stance_design)
    return out


@dataclass
class WalkController:
    """τ = τ_nom(t) + the configuration's channel corrections, with integrators and a delay
    predictor (as :class:`~sagittal.control.tracking.ScheduledController`).

    Parameters
    ----------
    table : CycleTable
    channels : dict
        Configuration → channels (:func:`walk_channels`); each channel's arrays on the M samples.
    dt_s : float
    delay_steps : int
        Measurement delay compensated by the predictor.
    soles : dict, optional
        ``"right"`` / ``"left"`` → :class:`SoleLimits`: the flat stance foot's ankle torque is then
        held to what that foot can pass to the ground with its centre of pressure at least
        ``cop_margin_m`` inside heel and toe, from the pads' measured force (module docstring of
        :class:`SoleLimits`). The correction the predictor carries is the one applied.
    cop_margin_m : float
    estimator : ComplementaryFilter, optional
        Applied to the measured angles before the tracking law (sensor noise).
    start_channels : dict, optional
        Configuration → channels designed along the table's start motion (:func:`walk_channels`
        on :meth:`CycleTable.start_table`, with the cycle's weights: :func:`walk_weights`), used
        while the start lasts: the cycle's schedules, looked up at the cycle's angles, fit a body
        that stands and takes its first steps poorly (measured, 5 ms delay from standing: the
        first stance diverged within 0.1 s).
    support_limits : SupportLimits, optional
        While both pads read a load, the command (nominal torque plus corrections) is projected
        onto torques whose ground forces both feet can take (:mod:`~sagittal.control.support_limits`,
        the model's forces corrected by the pads' reading against its prediction of the last
        step); ``soles`` then applies in single support only. The delay predictor carries the
        channels' correction before this projection (comment in :meth:`__call__`).
    touch : TouchSensing, optional
        A foot whose pad reads nothing but that touches the floor (:class:`TouchSensing`) gets
        the nominal torques, not the single-support ones (:meth:`CycleTable.nominal_torque`).
    shared_integral : bool
        One integral Z = ∫ (q − q_d) dt of the whole error, each channel's integrator state its
        projection C Z (its outputs are linear in q): integral action carries across the
        configuration switches. False: each configuration's channels integrate only while that
        configuration is active (measured, paper scenario: a 0.3° forward trunk lean left, trunk
        −0.70 … +0.12° against −0.35 … +0.15° shared, knee RMS 0.43° against 0.33°).
    """

    table: CycleTable
    channels: Mapping[str, Sequence[TrackingChannel]]
    dt_s: float
    delay_steps: int = 0
    soles: Mapping[Side, SoleLimits] | None = None
    cop_margin_m: float = 0.01
    estimator: ComplementaryFilter | None = None
    shared_integral: bool = True
    start_channels: Mapping[str, Sequence[TrackingChannel]] | None = None
    support_limits: SupportLimits | None = None
    touch: TouchSensing | None = None
    _zeta: dict[str, list[FloatArray]] = field(init=False, repr=False)
    _sent: list[FloatArray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        missing = [c for c in CONFIGURATIONS if c not in self.channels]
        if missing:
            raise ParameterError("channels", sorted(self.channels), f"all of {CONFIGURATIONS}")
        self.reset()

    def reset(self) -> None:
        """Zero the integrators and the correction history."""
        self._zeta = {k: [np.zeros(c.output.shape[0]) for c in v] for k, v in self.channels.items()}
        starts = self.start_channels or {}
        self._start_zeta: dict[str, list[FloatArray]] = {k: [np.zeros(c.output.shape[0]) for c in v]
                                                         for k, v in starts.items()}
        self._integral = np.zeros(13)
        self._both_since: float | None = None
        # The model's (Fx, Fy) (2, 2) of the feet under the last command projected in double support.
        self._predicted: FloatArray | None = None
        self._sent = [np.zeros(10) for _ in range(self.delay_steps)]
        if self.estimator is not None:
            self.estimator.reset()

    def _where(self, t: float, past: float, configuration: Configuration) -> tuple[
            Sequence[TrackingChannel], list[FloatArray], int, Callable[[int], int]]:
        """The channels and integrators in use, the gains' sample now and the predictor's sample n
        steps ahead: along the start its own channels on its samples, else the cycle's."""
        start = self.table.start
        if self.start_channels is not None and start is not None and past < start.time_s + start.duration_s:
            samples = start.dq.shape[1]
            i = min(int(np.floor((past - start.time_s) / start.spacing_s)), samples - 2)
            return (self.start_channels[configuration], self._start_zeta[configuration],
                    min(round((t - start.time_s) / start.spacing_s), samples - 1),
                    lambda n: min(i + n, samples - 1))
        i = self.table.position(past)[0]
        return (self.channels[configuration], self._zeta[configuration], self.table.position(t)[0],
                lambda n: (i + n) % self.table.samples)

    def __call__(self, t: float, q: FloatArray, v: FloatArray, configuration: str | Configuration,
                 pads: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """(τ, τ_nom) (10,) [N·m] at time t from the measurement q, q̇ (of t − d·dt) and the pads'
        (Fx, Fy) (2, 2) [N] of the last step."""
        configuration = Configuration(configuration)
        if self.estimator is not None:
            q = self.estimator(q, v)
        # Held over the period: the ZOH-consistent torque and reference (module docstring).
        # The motion's own configuration over the held step (what nominal_torque reads there).
        nominal = self.table.configuration(self.table.position(t + 0.5 * self.dt_s)[0])
        fed = _torque_configuration(configuration, nominal, pads, q, self.touch)
        tau_nom = self.table.nominal_torque(t, fed, hold_s=self.dt_s)
        tau = tau_nom.copy()
        d = self.delay_steps
        past = t - d * self.dt_s
        if self.table.start is not None:
            # A measurement from before the start is of the plant at rest in the start's first
            # state (the delay line is filled with it): compare it with that state, not with the
            # cycle's motion d steps earlier.
            past = max(past, self.table.start.time_s)
        correction = self._feedback(t, past, q, v, configuration)
        correction, carried = self._limited(t, q, v, tau, correction, configuration, pads)
        if d:
            # The predictor carries what the channels' own models respond to: in single support
            # the clipped correction; in double support the channels' correction before the
            # support projection, whose change is mostly the closed chain's internal forces,
            # which move no joint (measured, paper scenario from standing: carrying the projected
            # correction it fell at 8.5 s).
            self._sent = [*self._sent[1:], carried]
        return tau + correction, tau_nom

    def _feedback(self, t: float, past: float, q: FloatArray, v: FloatArray, configuration: Configuration
                  ) -> FloatArray:
        """The channels' correction (10,) [N·m] from the measurement (q, q̇) of time ``past``, and
        the integrators advanced."""
        channels, zetas, k_now, ahead = self._where(t, past, configuration)
        correction = np.zeros(10)
        q_d, v_d, _ = self.table.desired(past)  # the outputs are linear in q: y_d = C q_d
        v_d = v_d + self.table.velocity_offset(past, self.dt_s)
        for c, zeta in zip(channels, zetas, strict=True):
            y_d = c.output @ q_d
            yd_d = c.output @ v_d
            e = c.output @ q - y_d
            integral = c.output @ self._integral if self.shared_integral else zeta
            x = c.predict(np.concatenate([e, c.output @ v - yd_d, integral]),
                          ((ahead(n), c.torque_map.T @ sent) for n, sent in enumerate(self._sent)))
            correction += c.torque_map @ (-(c.gains[k_now] @ x))
            zeta += self.dt_s * e
        if self.shared_integral:
            self._integral += self.dt_s * (q - q_d)
        return correction

    def _limited(self, t: float, q: FloatArray, v: FloatArray, tau: FloatArray, correction: FloatArray,
                 configuration: Configuration, pads: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        """(the correction within what the feet can pass to the ground, the correction the delay
        predictor carries): in double support projected (``support_limits``), else the flat stance
        foot's ankle held to its sole (``soles``)."""
        on_both = pads is not None and pads[0, 1] != 0.0 and pads[1, 1] != 0.0
        if not on_both:
            self._both_since = None
        elif self._both_since is None:
            self._both_since = t
        carried = correction.copy()  # what the delay predictor carries in double support (__call__)
        if self.support_limits is not None and pads is not None and on_both:
            # The leading foot struck last: the configuration's, or the one that has just landed
            # while the switch still reads single support.
            leading = configuration.stance if configuration.is_double else configuration.stance.other
            since = t - (self._both_since if self._both_since is not None else t)
            bias = None if self._predicted is None else pads - self._predicted
            result = self.support_limits.project(q, v, tau + correction, leading, pads, since, bias)
            correction = result.tau - tau
            self._predicted = result.predicted
        else:
            self._predicted = None
            if self.soles is not None and pads is not None:
                side = configuration.stance
                k = side.ankle_joint
                fx, fy = (float(x) for x in pads[side.row])
                lo, hi = self.soles[side].ankle_torque_range(fx, fy, self.cop_margin_m)
                if lo <= hi:
                    correction[k] = float(np.clip(tau[k] + correction[k], lo, hi)) - tau[k]
            carried = correction
        return correction, carried


def _torque_configuration(configuration: Configuration, nominal: Configuration, pads: FloatArray | None,
                          q: FloatArray, touch: TouchSensing | None) -> Configuration | None:
    """The configuration whose nominal torques to feed (:meth:`CycleTable.nominal_torque`): a
    single-support ``configuration`` only while the other foot's pad reads nothing (exactly 0:
    in the air) and it does not touch the floor (``touch``), else the nominal one (None). A foot
    that has landed but carries less than the switch's threshold is on the ground: the
    single-support torques, which load the stance foot alone, would ask the other foot — rolling
    in pre-swing — for a moment it cannot take. Where the motion's own configuration ``nominal``
    is ``configuration`` both give the same torques: the touch is not sensed (it costs a
    forward kinematics on most steps of a single support)."""
    if pads is None or configuration.is_double or configuration == nominal:
        return configuration
    other = configuration.stance.other
    if pads[other.row, 1] != 0.0 or (touch is not None and touch.touching(q, other)):
        return None
    return configuration


@dataclass
class WalkPid:
    """The independent-joint PID baseline over the gait (no model, no nominal torques): each leg
    joint tracks the cycle table's angle with :class:`~sagittal.control.tracking.PidController`'s
    gains (decoupled second-order design on the joint's inertia at the table's first sample)."""

    table: CycleTable
    inertia: FloatArray
    dt_s: float
    bandwidth_hz: float = 5.0
    damping_ratio: float = 1.0

    def __post_init__(self) -> None:
        self.kp, self.kd, self.ki = pid_gains(self.inertia, self.bandwidth_hz, self.damping_ratio)
        self.reset()

    def reset(self) -> None:
        self._zeta = np.zeros(10)

    def __call__(self, t: float, q: FloatArray, v: FloatArray, configuration: str | Configuration,
                 pads: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        q_d, v_d, _ = self.table.desired(t)
        tau = leg_pid_torques((self.kp, self.kd, self.ki), self._zeta, q, v, q_d, v_d, self.dt_s)
        return tau, np.zeros(10)


@dataclass
class WalkComputedTorque:
    """Computed-torque PD over the gait on the controller's full model: the commanded joint
    accelerations q̈_d + K_d ė + K_p e with the base accelerations that keep the configuration's
    stance feet, held where they are at the measurement, through constrained inverse dynamics;
    arms not driven.

    With ``flat_feet`` the feet stand as the flat-footed plant's do: the single-support stance
    foot and the leading foot of a double support flat (a welded contact, which takes a moment),
    the trailing foot rolling on its sole. Holding every foot as a rolling contact, a flat
    stance foot's ankle torque has no moment to push against (measured, the default gait from
    single support: a just-landed leading foot unloaded and left the ground 0.1 s after its
    strike, and the walk fell at 0.8 s)."""

    model: FullModel
    table: CycleTable
    bandwidth_hz: float = 5.0
    damping_ratio: float = 1.0
    flat_feet: bool = True

    def reset(self) -> None:
        """Stateless."""

    def __call__(self, t: float, q: FloatArray, v: FloatArray, configuration: str | Configuration,
                 pads: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        q_d, v_d, a_d = self.table.desired(t)
        configuration = Configuration(configuration)
        stance = configuration.stance
        sides = [stance, stance.other] if configuration.is_double else [stance]
        contacts = [FootContact.at(self.model, np.ascontiguousarray(q), s,
                                   "flat" if self.flat_feet and s == stance else "rolling")
                    for s in sides]
        tau = computed_torques(self.model, q, v, q_d, v_d, a_d, contacts, self.bandwidth_hz,
                               self.damping_ratio)
        return tau, tau.copy()
