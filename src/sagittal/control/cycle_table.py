"""The walk controller's table: the desired motion and its nominal torques on the samples of one cycle.

A :class:`CycleTable` is made of parts that are each complete: the cycle's motion
(:class:`CycleMotion`), its nominal torques with their rates and contact-event offsets
(:class:`NominalTorques`) and, for a start from standing, the planned start (:class:`PlannedStart`:
its motion as offsets from the cycle, :class:`StartMotion`, and its own torques).
:class:`DesiredMotion` is the motion alone (the cycle, and the start's offsets where there is one):
what a plant's desired motion is when the controller's table is built on another model.
:mod:`sagittal.control.walk_table` builds them.

The desired motion is tabled on M samples of one cycle; at time t it is read at t mod T. It is
interpolated by quintic Hermite from (q, q̇, q̈) at the samples (:meth:`CycleMotion.desired`):
linear interpolation misses q by up to Δ² q̈ / 8, ~6e-6 rad at 1 kHz in swing — the table's
spacing is T / round(T / dt), not dt, so the controller's times drift across the samples.

The torque is held over the control period (zero-order hold, ZOH), and a held torque cannot
follow a time-varying τ_nom: the plant's sampled state cannot be (q_d, q̇_d) at every sample.
With B = ∂q̈/∂τ (the constrained model's, the motion's contacts), a torque τ_k held over
[t_k, t_k + h] from (q_d, q̇_d + ε_k) gives, to O(h⁴) (Taylor in s of τ_nom(t_k + s)):

    q_{k+1} − q_d(t_{k+1}) = h ε_k + B [h²/2 (τ_k − τ̄_k) + h³/12 τ̇ + h⁴/24 τ̈],
    ε_{k+1} = ε_k + B h (τ_k − τ̄_k),   τ̄_k = τ(t_k + h/2) + h²/24 τ̈ (the step's mean).

Holding the mean (ε = 0, the velocity kept) leaves the position B τ̇ h³/12 off per step,
which the feedback meets as an O(h²) tracking floor (ideal single support at 1 kHz: 2.8e-5 rad;
4.9e-4 rad reading τ_nom at t, the hold lagging by h/2). The positions are exact at every
sample with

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
(:attr:`NominalTorques.event_offsets`; ideal walk: 1.9e-5 rad by the first toe off without it,
2.7e-7 rad over 10 cycles with it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from sagittal.conventions import Configuration, FloatArray
from sagittal.errors import ParameterError
from sagittal.interpolation import quintic_hermite

__all__ = ["CycleMotion", "CycleTable", "DesiredMotion", "NominalTorques", "PlannedStart", "SampledMotion",
           "StartMotion", "torque_rates"]

#: τ̇, τ̈ (each (10, M)) and the left limits (τ, τ̇, τ̈) (3, 10, M) of one table (:func:`torque_rates`).
TorqueRates = tuple[FloatArray, FloatArray, FloatArray]


@dataclass(frozen=True)
class SampledMotion:
    """A desired motion on M samples: (q, q̇, q̈) and the support at each.

    Attributes
    ----------
    q, qd, qdd : ndarray, shape (13, M)
    phase : tuple of str, length M
        The motion's phase labels (:class:`~sagittal.conventions.Phase` values).
    leading : tuple of str, length M
        The leading (base) foot of each sample.
    """

    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    phase: tuple[str, ...]
    leading: tuple[str, ...]

    @property
    def samples(self) -> int:
        return int(self.q.shape[1])

    def configuration(self, j: int) -> Configuration:
        """The motion's configuration at sample j."""
        return Configuration.of(self.phase[j], self.leading[j])


@dataclass(frozen=True, kw_only=True)
class CycleMotion(SampledMotion):
    """One cycle of the desired motion on M evenly spaced samples (t = 0 at right heel strike).

    Attributes
    ----------
    period_s : float
    stride_m : float
        Base advance per cycle [m].
    """

    period_s: float
    stride_m: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.period_s) and self.period_s > 0.0):
            raise ParameterError("period_s", self.period_s, "a cycle period > 0 [s]")

    def position(self, t: float) -> tuple[int, int, float]:
        """(sample i, next sample, fraction) of time t on the cycle."""
        x = (t % self.period_s) / self.period_s * self.samples
        if abs(x - round(x)) < 1e-9:  # on a sample (a time on the control grid, up to rounding)
            x = float(round(x))
        i = int(np.floor(x)) % self.samples
        return i, (i + 1) % self.samples, float(x - np.floor(x))

    def desired(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """q, q̇, q̈ (13,) at time t (base x advanced by the cycles): quintic Hermite between the
        samples from their (q, q̇, q̈), exact to O(Δ⁶) where the motion is smooth (module
        docstring)."""
        i, j, s = self.position(t)
        step = self.period_s / self.samples
        q_j = self.q[:, j].copy()
        if j == 0:  # across the cycle end: the next cycle's base x
            q_j[0] += self.stride_m
        q, qd, qdd = _quintic((self.q[:, i], self.qd[:, i], self.qdd[:, i]),
                              (q_j, self.qd[:, j], self.qdd[:, j]), s, step)
        q[0] += np.floor(t / self.period_s) * self.stride_m
        return q, qd, qdd


@dataclass(frozen=True)
class StartMotion:
    """A desired motion that starts the walk and joins the cycle, as offsets from the cycle.

    Tabled on K samples ``spacing_s`` apart from ``time_s``: (q, q̇, q̈) of the start minus the
    cycle's. :meth:`DesiredMotion.desired` interpolates the start's own states (cycle plus offset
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
    def samples(self) -> int:
        return int(self.dq.shape[1])

    @property
    def duration_s(self) -> float:
        """From ``time_s`` to the last sample [s]."""
        return self.spacing_s * (self.dq.shape[1] - 1)

    def lasts(self, t: float) -> bool:
        """Whether time t [s] is before the start's last sample."""
        return t < self.time_s + self.duration_s


@dataclass(frozen=True)
class DesiredMotion:
    """The desired motion: the cycle, and the start that joins it where there is one.

    Attributes
    ----------
    cycle : CycleMotion
    start : StartMotion, optional
    """

    cycle: CycleMotion
    start: StartMotion | None = None

    def desired(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """q, q̇, q̈ (13,) at time t: the cycle's (:meth:`CycleMotion.desired`); while the start
        lasts, quintic Hermite between the start's own samples (the cycle's plus the start's
        offsets there); before it, the start's first state."""
        start = self.start
        if start is not None:
            x = (t - start.time_s) / start.spacing_s
            if abs(x - round(x)) < 1e-9:  # on a sample: that sample's own state, not its interval's end
                x = float(round(x))
            last = start.dq.shape[1] - 1
            if x < last:
                # Not the cycle plus interpolated offsets: the cycle's own jumps (its heel strikes'
                # velocity, its toe offs' acceleration) would leak into the start between two of
                # its samples (from standing: a 60 N·m ankle spike at the cycle's right heel
                # strike, 0.99 s, in the start's first stance).
                k = min(max(int(np.floor(x)), 0), last - 1)
                f = min(max(x - k, 0.0), 1.0)
                states = self.start_states
                return _quintic([y[:, k] for y in states], [y[:, k + 1] for y in states], f, start.spacing_s)
        return self.cycle.desired(t)

    @cached_property
    def start_states(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(q, q̇, q̈) (13, K) of the start at its samples: the cycle's there plus the offsets."""
        start = self.start
        if start is None:
            raise ParameterError("start", start, "a start motion")
        times = start.time_s + np.arange(start.dq.shape[1]) * start.spacing_s
        rows = [np.array(x).T for x in zip(*(self.cycle.desired(float(t)) for t in times), strict=True)]
        return rows[0] + start.dq, rows[1] + start.dv, rows[2] + start.da


@dataclass(frozen=True)
class NominalTorques:
    """The nominal torques of a cycle on its M samples, their rates and the contact events' offsets.

    Attributes
    ----------
    tau : ndarray, shape (10, M)
        [N·m].
    single : dict
        ``"right_support"`` / ``"left_support"`` → (10, M): the inverse plant of the same desired
        motion with that foot alone on the ground (held as a wrench), at every sample. When the
        measured contacts put the walk in single support while the nominal motion is still in
        double support (an early toe off) or the reverse, the nominal torques follow the
        *measured* configuration: a foot that has left the ground gets its swing torques, not its
        push-off.
    rates : dict
        ``"nominal"`` and the keys of :attr:`single` → (τ̇, τ̈, left limits): the tables' time
        derivatives, each (10, M), and (τ, τ̇, τ̈) (3, 10, M) of the configuration before each
        sample (:func:`torque_rates`), for the ZOH-consistent torque (module docstring).
    driven_jerk : ndarray, shape (13, M)
        B τ̇_nom: the rate of the desired acceleration the nominal torque's rate drives (B the
        constrained ∂q̈/∂τ with the motion's contacts), for :meth:`CycleTable.velocity_offset`.
    event_offsets : dict
        Sample j of a contact event → (B⁻ τ̇⁻ (13,), D (10,)): the old configuration's B τ̇
        (its contacts, its left-limit rate), which the held torques leave in the state measured
        at the event, and D = B⁺ (B τ̇ − P B⁻ τ̇⁻), with which the event's first step moves the
        velocity offset to the new configuration's (P: projected onto the new contacts where a
        foot lands, as the plant's landing does; module docstring).
    """

    tau: FloatArray
    single: Mapping[str, FloatArray]
    rates: Mapping[str, TorqueRates]
    driven_jerk: FloatArray
    event_offsets: Mapping[int, tuple[FloatArray, FloatArray]]

    def __post_init__(self) -> None:
        missing = sorted({"nominal", *self.single} - set(self.rates))
        if missing:
            raise ParameterError("rates", sorted(self.rates), f"the rates of {missing} as well")


@dataclass(frozen=True)
class PlannedStart:
    """The planned start from standing: its motion and its own nominal torques on its K samples.

    Attributes
    ----------
    motion : StartMotion
        Offsets from the cycle (added to :meth:`CycleTable.desired`, and to the channels' desired
        outputs by the controllers).
    tau : ndarray, shape (10, K)
        The inverse plant of the start's motion (which the cycle's torques are not);
        :meth:`CycleTable.nominal_torque` reads them over the start.
    phase, leading : tuple of str, length K
        The start's phase labels and leading feet (:meth:`CycleTable.start_motion`).
    single : dict, optional
        ``"right_support"`` / ``"left_support"`` → (10, K): the start's motion with that foot
        alone on the ground, for a measured configuration that differs from the start's (as
        :attr:`NominalTorques.single` for the cycle).
    """

    motion: StartMotion
    tau: FloatArray
    phase: tuple[str, ...]
    leading: tuple[str, ...]
    single: Mapping[str, FloatArray] | None = None

    def __post_init__(self) -> None:
        k = self.motion.samples
        if self.tau.shape[1:] != (k,) or len(self.phase) != k or len(self.leading) != k:
            raise ParameterError("tau", self.tau.shape,
                                 f"torques, phases and leading feet on the start's {k} samples")


@dataclass(frozen=True)
class CycleTable:
    """The controller's table: the cycle's motion, its nominal torques and the planned start, if any.

    Attributes
    ----------
    motion : CycleMotion
    torques : NominalTorques
        On the motion's samples.
    start : PlannedStart, optional
    """

    motion: CycleMotion
    torques: NominalTorques
    start: PlannedStart | None = None

    @cached_property
    def desired_motion(self) -> DesiredMotion:
        """The motion alone: the cycle and the start's offsets."""
        return DesiredMotion(self.motion, None if self.start is None else self.start.motion)

    def desired(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """q, q̇, q̈ (13,) of the desired motion at time t (:meth:`DesiredMotion.desired`)."""
        return self.desired_motion.desired(t)

    def start_motion(self) -> SampledMotion:
        """The start's desired motion on its own samples (for
        :func:`~sagittal.control.walk_controller.walk_channels`, with :attr:`PlannedStart.tau`)."""
        if self.start is None:
            raise ParameterError("start", self.start, "a planned start")
        q, qd, qdd = self.desired_motion.start_states
        return SampledMotion(q, qd, qdd, self.start.phase, self.start.leading)

    def velocity_offset(self, t: float, hold_s: float) -> FloatArray:
        """ε (13,) = −h²/12 B τ̇_nom at time t, h = ``hold_s``: the ZOH-consistent reference
        velocity is q̇_d + ε (module docstring); zero while the start lasts (its own B τ̇ is not
        tabled; the cycle's is not its)."""
        if hold_s == 0.0 or (self.start is not None and self.start.motion.lasts(t)):
            return np.zeros(self.motion.q.shape[0])
        i, j, s = self.motion.position(t)
        offsets, jerk = self.torques.event_offsets, self.torques.driven_jerk
        if s == 0.0 and i in offsets:
            return -(hold_s**2 / 12.0) * offsets[i][0]  # what the held torques carry in
        return -(hold_s**2 / 12.0) * ((1.0 - s) * jerk[:, i] + s * jerk[:, j])

    def nominal_torque(self, t: float, configuration: str | None = None, hold_s: float = 0.0) -> FloatArray:
        """τ_nom (10,) at time t; for a single-support ``configuration`` that differs from the
        nominal one, the inverse plant with that foot alone (:attr:`NominalTorques.single`).

        ``hold_s`` = h > 0: the torque to hold over [t, t + h], τ(t + h/2) − h²/24 τ̈ (the
        ZOH-consistent torque of the module docstring; τ by cubic Hermite between the samples).
        Over the start, its own torques, linearly between its samples (those with one foot alone
        for a single-support ``configuration`` that differs from the start's, where tabled)."""
        event = self._event_torque(t, hold_s)
        t = t + 0.5 * hold_s
        if self.start is not None:
            start = self.start.motion
            x = (t - start.time_s) / start.spacing_s
            k = int(np.floor(x))
            if 0 <= k < self.start.tau.shape[1] - 1:
                f = x - k
                own = Configuration.of(self.start.phase[k], self.start.leading[k])
                table, single = self.start.tau, self.start.single or {}
                if configuration is not None and configuration != own and configuration in single:
                    table = single[configuration]
                return np.asarray((1.0 - f) * table[:, k] + f * table[:, k + 1])
        i, j, s = self.motion.position(t)
        table, key = self.torques.tau, "nominal"
        single = self.torques.single
        if (configuration is not None and configuration in single
                and configuration != self.motion.configuration(i)):
            table, key = single[configuration], configuration
        rate, acc, limits = self.torques.rates[key]
        step = self.motion.period_s / self.motion.samples
        # At j's end the interval's own configuration's (τ, τ̇, τ̈): its left limits where j
        # opens another (a contact event on the sample: the step before it is wholly before it).
        end = limits[:, :, j]
        # Cubic Hermite from (τ, τ̇) at samples i and j (the rates one-sided inside a configuration).
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, 3 * s**2 - 2 * s**3, s**3 - s**2
        tau = h00 * table[:, i] + h10 * step * rate[:, i] + h01 * end[0] + h11 * step * end[1]
        tau = tau - (hold_s**2 / 24.0) * ((1.0 - s) * acc[:, i] + s * end[2])
        return np.asarray(tau + event if key == "nominal" else tau)

    def _event_torque(self, t: float, hold_s: float) -> FloatArray | float:
        """−h/12 D (10,) for the step held from t on a contact event's sample
        (:attr:`NominalTorques.event_offsets`), else 0."""
        if hold_s == 0.0:
            return 0.0
        i, _, s = self.motion.position(t)
        if s != 0.0 or i not in self.torques.event_offsets:
            return 0.0
        return -(hold_s / 12.0) * self.torques.event_offsets[i][1]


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


def _quintic(a: Sequence[FloatArray], b: Sequence[FloatArray], s: float, step: float
             ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(q, q̇, q̈) at fraction s of a ``step`` [s] long interval from (q, q̇, q̈) ``a`` at its start
    and ``b`` at its end (:func:`~sagittal.interpolation.quintic_hermite`)."""
    ends = np.stack([a[0], step * a[1], step**2 * a[2], b[0], step * b[1], step**2 * b[2]])
    p, dp, ddp = quintic_hermite(ends, s)
    return p, dp / step, ddp / step**2
