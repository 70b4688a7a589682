"""The paper's controller over a whole gait: one channel set per support configuration.

:mod:`sagittal.control.tracking` builds the per-leg channels of one support phase. Walking
switches between four configurations (§2.2.4: a single-support and a double-support schedule,
for either leg):

* ``right_support`` / ``left_support`` — that leg's stance channel (the reduced model with its
  pinned ankle; the stance hip regulates the trunk) and the other leg's swing channel;
* ``double_right_leading`` / ``double_left_leading`` — the leading leg (the one that struck last)
  as the stance channel and the trailing leg on its own full-model rows; on rolling feet (the
  constrained and time-varying designs) the trailing leg a stance leg on its toe at the strike,
  released to those rows over the phase: two channels of its joints, the two designs' shares
  (:func:`~sagittal.control.tracking.double_support_channels`).

Each configuration's schedule is designed on the samples of the nominal cycle where the nominal
motion is in that configuration, and looked up (eq. 27, by the nominal angles) at every sample
of the cycle, clamped and flagged outside it: so a configuration entered early or late (the
switch follows the measured contact force, not the clock) still has defined gains.

The cycle's desired motion and nominal torques, and the ZOH-consistent reference the controller
tracks, are the table's (:mod:`sagittal.control.cycle_table`); at time t the controller reads them
at t mod T (gains at the nearest sample).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from sagittal.control.arm_servo import ARM_COORDINATES, ARM_JOINTS
from sagittal.control.cycle_table import CycleTable, SampledMotion
from sagittal.control.estimation import ComplementaryFilter
from sagittal.control.gain_design import LqrWeights
from sagittal.control.support_limits import SupportLimits
from sagittal.control.time_varying import time_varying_stance_channel
from sagittal.control.tracking import (
    TrackingChannel,
    WeightPair,
    computed_torques,
    double_support_channels,
    leg_pid_torques,
    pid_gains,
    single_support_channels,
    single_support_weights,
)
from sagittal.conventions import SIDES, Configuration, FloatArray, Side
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact, lowest_sole_point
from sagittal.model.impact import plastic_impact
from sagittal.model.planar import FullModel

__all__ = ["CONFIGURATIONS", "IMPACT_RATE_ERRORS", "SCHEDULE_POINTS", "SoleLimits", "TouchSensing",
           "WalkComputedTorque", "WalkController", "WalkPid", "walk_channels", "walk_weights"]

#: Scheduling points of each support configuration's gains (:func:`walk_channels`): each
#: configuration needs at least this many control steps.
SCHEDULE_POINTS = 24

#: The controller's configurations (the flat foot of each, single support's stance foot or double
#: support's leading one, is :attr:`Configuration.stance`; the trailing one rolls in pre-swing).
CONFIGURATIONS = tuple(Configuration)
#: ``WalkController.impact_rate_errors``: what the rate errors do just after a sensed heel strike.
IMPACT_RATE_ERRORS = ("projected", "dropped")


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


def _configuration_masks(motion: SampledMotion) -> dict[str, np.ndarray]:
    """Each configuration's samples (bool (M,)) of the motion."""
    configs = np.array([motion.configuration(j) for j in range(motion.samples)])
    return {name: configs == name for name in CONFIGURATIONS}


def _scheduled_design(stance_design: str) -> str:
    """The scheduled channels' design: ``"time_varying"``'s double supports are ``"constrained"``'s."""
    return "constrained" if stance_design == "time_varying" else stance_design


def _stance_side(configuration: str) -> Side:
    return Configuration(configuration).stance


def walk_weights(design: FullModel, motion: SampledMotion, tau: FloatArray, bandwidth_hz: float = 5.0,
                 stance_design: str = "reduced", integral_fraction: float = 0.0) -> dict[str, WeightPair]:
    """The default weights of :func:`walk_channels`: per configuration, the (stance, swing)
    designs' :func:`~sagittal.control.tracking.single_support_weights`, the torque scale read at
    the configuration's first sample of ``motion``.

    Parameters
    ----------
    design : FullModel
    motion : SampledMotion
        The cycle's (:attr:`CycleTable.motion <sagittal.control.cycle_table.CycleTable.motion>`).
    tau : ndarray, shape (10, M)
        Its nominal torques [N·m].
    bandwidth_hz : float
        The loops' target bandwidth [Hz].
    stance_design : {"reduced", "constrained", "time_varying"}
        ``"time_varying"``: the double supports' weights are the constrained design's (its
        single supports weigh their own: :mod:`~sagittal.control.time_varying`).
    integral_fraction : float
        The integral action's corner as a fraction of the bandwidth
        (:func:`~sagittal.control.gain_design.bandwidth_weights`); 0: the default weight.

    Returns
    -------
    dict
        Configuration → (stance LqrWeights, swing LqrWeights).

    Raises
    ------
    ParameterError
        A configuration absent from the motion.
    """
    out: dict[str, WeightPair] = {}
    for name, mask in _configuration_masks(motion).items():
        if not mask.any():
            raise ParameterError("table", name, "samples of each configuration")
        out[name] = single_support_weights(design, motion.q, motion.qd, motion.qdd, tau,
                                           _stance_side(name), bandwidth_hz, mask,
                                           _scheduled_design(stance_design), integral_fraction)
    return out


def walk_channels(design: FullModel, motion: SampledMotion, tau: FloatArray,
                  weights: LqrWeights | Mapping[str, WeightPair] | None = None,
                  sample_time_s: float = 1e-3, bandwidth_hz: float = 5.0, grid_points: int = SCHEDULE_POINTS,
                  stance_design: str = "reduced", landing_height_m: float = 0.0, arms: bool = True,
                  integral_fraction: float = 0.0, trailing_release: float = 0.0, trunk_weight: float = 10.0
                  ) -> dict[str, tuple[TrackingChannel, ...]]:
    """The channel sets of the four configurations along a motion (module docstring).

    Parameters
    ----------
    design : FullModel
        The controller's model.
    motion : SampledMotion
        The cycle's, or a start's on its own samples
        (:meth:`~sagittal.control.cycle_table.CycleTable.start_motion`).
    tau : ndarray, shape (10, M)
        Its nominal torques [N·m].
    weights : LqrWeights or dict, optional
        Of every design, or per configuration the (stance, swing) pair (:func:`walk_weights`);
        default :func:`walk_weights` of ``motion`` itself. A start's channels take the cycle's
        (``walk_weights(design, cycle, tau)``), one cost for the whole walk. The default's torque
        scale, read at each configuration's first sample, would be read at the standing pose for
        the start's right support (its first stance and its second, walking one, are one
        configuration), where the stance joints' effective inertias 1/b_jj are about three times
        smaller than in walking (reduced model, ankle 0.82 against 2.4 kg·m² after the double
        support). Measured, start from standing with a 10 % heavier model: R 7–12 times the
        cycle's, and the second stance got a third to a half of the stance gains a walking
        torque scale gives it; the trunk, the sum of the stance joints' errors, leaned to −0.55°
        there (−0.42° with the cycle's weights).
    sample_time_s, bandwidth_hz : float
        The control period the gains are designed for [s]; the default weights' bandwidth [Hz].
    grid_points : int
        Scheduling points per configuration.
    stance_design : {"reduced", "constrained", "time_varying"}
        ``"time_varying"``: each single support the whole body's finite-horizon LQR on its rolling
        foot (:mod:`~sagittal.control.time_varying`); the double supports the constrained design's.
    landing_height_m, arms, integral_fraction : float, bool, float
        ``"time_varying"``: the swing sole's height weighted at this scale [m] over the last 80 ms
        of each single support (0: not), the arm joints in its designs (False holds them:
        :mod:`~sagittal.control.arm_servo`; the other designs' channels are the legs' anyway) and
        its single supports' integral action at this fraction of the bandwidth (0: none).
    trailing_release : float
        ``"constrained"``, ``"time_varying"``: the double supports' trailing leg's release
        (:func:`~sagittal.control.tracking.double_support_channels`; 0: its swing design).
    trunk_weight : float
        ``"time_varying"``: the trunk angle's weight over a joint angle's in its single supports.

    Returns
    -------
    dict
        Configuration → (stance channel, swing channel), or (whole-body channel,), or in a double
        support with a trailing release (leading leg, the trailing leg's stance and swing shares).
    """
    settings = (grid_points, sample_time_s, bandwidth_hz, stance_design, landing_height_m, arms,
                integral_fraction, trailing_release, trunk_weight)
    return {name: _configuration_channels(design, motion, tau, name, mask, _chosen(weights, name), *settings)
            for name, mask in _configuration_masks(motion).items()}


def _configuration_channels(design: FullModel, motion: SampledMotion, tau: FloatArray, name: str,
                            mask: np.ndarray, weights: LqrWeights | WeightPair | None, grid_points: int,
                            sample_time_s: float, bandwidth_hz: float, stance_design: str,
                            landing_height_m: float, arms: bool, integral_fraction: float,
                            trailing_release: float, trunk_weight: float) -> tuple[TrackingChannel, ...]:
    """Configuration ``name``'s channels (:func:`walk_channels`, its arguments)."""
    stance = _stance_side(name).value
    double = Configuration(name).is_double
    if stance_design == "time_varying" and not double:
        return (time_varying_stance_channel(design, motion, tau, stance, mask, sample_time_s, bandwidth_hz,
                                            trunk_weight, landing_height_m=landing_height_m, arms=arms,
                                            integral_fraction=integral_fraction),)
    if mask.sum() < grid_points:
        raise ParameterError("table", name, f"at least {grid_points} samples of each configuration")
    if double and _scheduled_design(stance_design) == "constrained":
        return double_support_channels(design, motion.q, motion.qd, motion.qdd, tau, stance, weights,
                                       grid_points, sample_time_s, bandwidth_hz, mask, trailing_release,
                                       integral_fraction)
    return single_support_channels(design, motion.q, motion.qd, motion.qdd, tau, stance, weights,
                                   grid_points, sample_time_s, bandwidth_hz, mask,
                                   _scheduled_design(stance_design))


def _chosen(weights: LqrWeights | Mapping[str, WeightPair] | None,
            name: str) -> LqrWeights | WeightPair | None:
    """The weights of configuration ``name`` (:func:`walk_channels`' ``weights``)."""
    if weights is None or isinstance(weights, LqrWeights):
        return weights
    if name in weights:
        return weights[name]
    raise ParameterError("weights", sorted(weights), f"weights for each of {CONFIGURATIONS}")


@dataclass
class WalkController:
    """τ = τ_nom(t) + the configuration's channel corrections, with integrators and a delay
    predictor (as :class:`~tests.support.single_phase.ScheduledController`).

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
        on :meth:`~sagittal.control.cycle_table.CycleTable.start_motion`, with the cycle's
        weights: :func:`walk_weights`), used
        while the start lasts: the cycle's schedules, looked up at the cycle's angles, fit a body
        that stands and takes its first steps poorly (5 ms delay from standing: with them the
        first stance diverges within 0.1 s).
    support_limits : SupportLimits, optional
        While both pads read a load, the command (nominal torque plus corrections) is projected
        onto torques whose ground forces both feet can take (:mod:`~sagittal.control.support_limits`,
        the model's forces corrected by the pads' reading against its prediction of the last
        step); ``soles`` then applies in single support only. The delay predictor carries the
        channels' correction before this projection (comment in :meth:`__call__`).
    touch : TouchSensing, optional
        A foot whose pad reads nothing but that touches the floor (:class:`TouchSensing`) gets
        the nominal torques, not the single-support ones
        (:meth:`~sagittal.control.cycle_table.CycleTable.nominal_torque`).
    nominal : callable, optional
        The source of τ_nom, ``nominal(t, configuration, hold_s) -> (10,)`` asked once per step
        (:mod:`sagittal.control.nominal_sources`: exact, causal or msip); None reads the table
        (:meth:`~sagittal.control.cycle_table.CycleTable.nominal_torque`, the same as ``exact``).
    shared_integral : bool
        One integral Z = ∫ (q − q_d) dt of the whole error, each channel's integrator state its
        projection C Z (its outputs are linear in q): integral action carries across the
        configuration switches. False: each configuration's channels integrate only while that
        configuration is active (measured, paper scenario: a 0.3° forward trunk lean left, trunk
        −0.70 … +0.12° against −0.35 … +0.15° shared, knee RMS 0.43° against 0.33°).
    phase_reset_s : float
        The reference's clock set on by the support switch (an event-based phase): when the
        switch turns to a configuration that the table's motion reaches within this many
        seconds — a foot that lands, or lifts off, early — the clock jumps there, so that the
        desired motion, the nominal torques and the gains of that configuration begin with it;
        0 (default) keeps the table on the walk's clock. A rolling walk's swing foot comes down
        nearly tangentially (the shipped gait's sole is 2 mm above the floor 20 ms before its
        strike), so a fraction of a degree of lean lands it tens of milliseconds early. The
        offset is :attr:`phase_offset_s`; the controller is still called with the walk's clock.
    landing_extension_s : float
        A landing overdue: while the pads still read the single support that the table's motion
        left up to this many seconds ago (the swing foot not yet down at its planned strike),
        the single support goes on — its last sample's nominal torques and gains, and its desired
        motion extended from that sample at that sample's rates (q_d + (t − t_e) q̇_d) — so that
        the foot keeps coming down at the gait's strike speed. Without it the controller reads
        the double support's motion, whose landing foot is on the floor at rest, and holds the
        late foot up: measured on the rolling walk with a 10 % heavier controller model, the hip
        4 mm high at the strike lands the swing foot 47 ms late and the walk falls at 4.0 s (2.7 s
        with the rolling walk's impact window and unfiltered angles);
        with 60 ms it walks 10 cycles. 0 (default) reads the table on the clock. Within it the
        record's desired motion stays the gait's (on the clock). Not while the table's start
        lasts (the cycle's landings are not the start's).
    impact_window_s : float
        Rolling feet (``impact_model``): for this many seconds after a planned heel strike and
        after a sensed one the rate errors are fed back impact-invariantly (after Yang & Posa,
        "Impact-invariant control with applications to bipedal locomotion", IROS 2021): both
        the measured and the desired rates are projected by P = I − M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹J, J both
        rolling feet's contact rows at the measured q, M the controller model's mass matrix.
        P q̇ is the plastic impact's q̇⁺ (:func:`~sagittal.model.impact.plastic_impact`), so the
        error does not depend on whether the strike has happened yet, in the plant (a foot
        landing late) or in the measurement (a sensor delay that still reports the pre-impact
        rates), and the controller does not answer the impact's velocity jump. Not before a
        strike: the landing foot's approach stays under control. Measured, 20 hip pushes of
        −6 … 9 N·s over the second cycle, undisturbed, 3 cycles: 19 survived with 10 ms after,
        19 without. 0 (default): off. While the table's start lasts, after a sensed strike
        only (the cycle's planned strikes are not the start's).
    impact_rate_errors : {"projected", "dropped"}
        Within ``impact_window_s`` after a sensed heel strike: the rate errors fed back projected
        as above ("projected", default), or not fed back at all, the angles' still ("dropped").
        That measurement, the delay's old one, is of a strike at a time the plan does not know:
        a landing a few milliseconds off its plan jumps the rates by what the plan's strike does
        not, and the derivative gains' answer unloads the foot that has just struck. Measured,
        the paper's scenario pushed 3 N·s backward at 1.25 s, projected: the right hip's
        correction is −480 N·m on the step after the sensed strike and the heel is off the floor
        again 6 ms later; the walk fails. Over the paper's scenario's 20 hip pushes of −6 … 9 N·s
        through the second cycle (3 cycles) 16 survive dropped, 12 projected; noise seeds 0–29
        (10 cycles) complete either way, the worse ankle's RMS from the third cycle at most 1.39°
        dropped against 1.41° (README, "The paper's scenario", for what it costs).
    impact_model : FullModel, optional
        The controller's model, for ``impact_window_s``.
    arm_gains : ndarray, shape (2, 4), optional
        The arms' own servos (:mod:`~sagittal.control.arm_servo`, ``arms = "unmodelled"``): each
        arm joint's torque is its nominal one plus k_p (q_d − q) + k_d (q̇_d − q̇) of its
        coordinate, measured and desired at the measurement's time, rows (k_p, k_d) over the
        right shoulder, elbow, left shoulder, elbow. None (default): no servo (the channels'
        designs carry the arms, or leave them to their nominal torques).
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
    phase_reset_s: float = 0.0
    landing_extension_s: float = 0.0
    impact_window_s: float = 0.0
    impact_model: FullModel | None = None
    impact_rate_errors: str = "projected"
    nominal: Callable[[float, Configuration | None, float], FloatArray] | None = None
    arm_gains: FloatArray | None = None
    _zeta: dict[str, list[FloatArray]] = field(init=False, repr=False)
    _sent: list[FloatArray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        missing = [c for c in CONFIGURATIONS if c not in self.channels]
        if missing:
            raise ParameterError("channels", sorted(self.channels), f"all of {CONFIGURATIONS}")
        for name, share, of in (("phase_reset_s", 0.5, "half"), ("landing_extension_s", 0.5, "half"),
                                ("impact_window_s", 0.25, "a quarter of")):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value < share * self.table.motion.period_s):
                raise ParameterError(name, value, f"a time in [0, {of} the gait's period) s")
        if self.impact_rate_errors not in IMPACT_RATE_ERRORS:
            raise ParameterError("impact_rate_errors", self.impact_rate_errors,
                                 f"one of {', '.join(IMPACT_RATE_ERRORS)}")
        if self.impact_window_s > 0.0 and self.impact_model is None:
            raise ParameterError("impact_model", None, "the controller's model with impact_window_s > 0")
        cycle = self.table.motion
        # The planned heel strikes: the samples that open a double support.
        self._strikes = [k for k in range(cycle.samples) if cycle.configuration(k).is_double
                         and not cycle.configuration(k - 1).is_double]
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
        self.phase_offset_s = 0.0
        self._extension_s = 0.0
        self._struck_at: float | None = None
        self._last_configuration: Configuration | None = None
        reset = getattr(self.nominal, "reset", None)
        if reset is not None:
            reset()

    def _where(self, t: float, past: float, configuration: Configuration) -> tuple[
            Sequence[TrackingChannel], list[FloatArray], int, Callable[[int], int]]:
        """The channels and integrators in use, the gains' sample now and the predictor's sample n
        steps ahead: along the start its own channels on its samples, else the cycle's."""
        start = None if self.table.start is None else self.table.start.motion
        if self.start_channels is not None and start is not None and start.lasts(past):
            samples = start.samples
            i = min(int(np.floor((past - start.time_s) / start.spacing_s)), samples - 2)
            return (self.start_channels[configuration], self._start_zeta[configuration],
                    min(round((t - start.time_s) / start.spacing_s), samples - 1),
                    lambda n: min(i + n, samples - 1))
        cycle = self.table.motion
        i = cycle.position(past)[0]
        return (self.channels[configuration], self._zeta[configuration], cycle.position(t)[0],
                lambda n: (i + n) % cycle.samples)

    def __call__(self, t: float, q: FloatArray, v: FloatArray, configuration: str | Configuration,
                 pads: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """(τ, τ_nom) (10,) [N·m] at time t from the measurement q, q̇ (of t − d·dt) and the pads'
        (Fx, Fy) (2, 2) [N] of the last step."""
        configuration = Configuration(configuration)
        previous, self._last_configuration = self._last_configuration, configuration
        switched = previous is not None and configuration != previous
        t = t + self._phase_offset(t, configuration, switched)
        t, self._extension_s = self._landing_overdue(t, configuration)
        if previous is not None and configuration.is_double and not previous.is_double:
            self._struck_at = t  # a sensed heel strike
        if self.estimator is not None:
            q = self.estimator(q, v)
        # Held over the period: the ZOH-consistent torque and reference (cycle_table's module docstring).
        # The motion's own configuration over the held step (what nominal_torque reads there).
        cycle = self.table.motion
        nominal = cycle.configuration(cycle.position(t + 0.5 * self.dt_s)[0])
        fed = _torque_configuration(configuration, nominal, pads, q, self.touch)
        tau_nom = (self.table.nominal_torque(t, fed, hold_s=self.dt_s) if self.nominal is None
                   else self.nominal(t, fed, self.dt_s))
        tau = tau_nom.copy()
        d = self.delay_steps
        past = t - d * self.dt_s
        if self.table.start is not None:
            # A measurement from before the start is of the plant at rest in the start's first
            # state (the delay line is filled with it): compare it with that state, not with the
            # cycle's motion d steps earlier.
            past = max(past, self.table.start.motion.time_s)
        through_impact = self._impact_invariance(t, q)
        if through_impact is not None:
            v = through_impact(v)
        correction, arm_servo = self._feedback(t, past, q, v, configuration, through_impact,
                                               rates_fed=not (self.impact_rate_errors == "dropped"
                                                              and self._just_struck(t)))
        correction, carried = self._limited(t, q, v, tau, correction, configuration, pads)
        if d:
            # The predictor carries what the channels' own models respond to: in single support
            # the clipped correction; in double support the channels' correction before the
            # support projection, whose change is mostly the closed chain's internal forces,
            # which move no joint (paper scenario from standing: carrying the projected
            # correction, the walk falls at 8.5 s).
            self._sent = [*self._sent[1:], carried]
        return tau + correction + arm_servo, tau_nom

    def _arm_servo(self, q: FloatArray, v: FloatArray, q_d: FloatArray, v_d: FloatArray) -> FloatArray:
        """The arm servos' torques (10,) [N·m] (``arm_gains``; zero without) from the measurement
        (q, q̇) and the desired (q_d, q̇_d) of its time."""
        out = np.zeros(10)
        if self.arm_gains is not None:
            a = ARM_COORDINATES
            out[ARM_JOINTS] = self.arm_gains[0] * (q_d[a] - q[a]) + self.arm_gains[1] * (v_d[a] - v[a])
        return out

    def _impact_invariance(self, t: float, q: FloatArray) -> Callable[[FloatArray], FloatArray] | None:
        """Up to ``impact_window_s`` after a planned heel strike (``t`` on the reference clock) or a
        sensed one, the projection P of ``impact_window_s`` at the measured q: rates → their
        plastic impact with both rolling feet held (:func:`~sagittal.model.impact.plastic_impact`);
        else None."""
        model = self.impact_model
        if self.impact_window_s == 0.0 or model is None:
            return None
        cycle = self.table.motion
        step = cycle.period_s / cycle.samples
        # The cycle's strikes are not the start's: while it lasts, only a sensed strike counts.
        window = self.impact_window_s
        planned = not self._starting(t) and any(_after(t, k * step, cycle.period_s, step) <= window
                                                for k in self._strikes)
        sensed = self._just_struck(t)
        if not (planned or sensed):
            return None
        feet = [FootContact.at(model, q, side, "rolling") for side in SIDES]
        return lambda rates: plastic_impact(model, q, rates, feet)

    def _just_struck(self, t: float) -> bool:
        """Whether ``t`` is within ``impact_window_s`` after a sensed heel strike."""
        return (self.impact_window_s > 0.0 and self._struck_at is not None
                and t - self._struck_at <= self.impact_window_s)

    def _starting(self, t: float) -> bool:
        """Whether the table's start lasts at time t [s] (its own motion, not the cycle's, is tracked)."""
        return self.table.start is not None and self.table.start.motion.lasts(t)

    def _landing_overdue(self, t: float, configuration: Configuration) -> tuple[float, float]:
        """(the time to read the table at, the extension past it [s]): a single support's last
        held step and how far past it ``t`` is while its landing is overdue (``landing_extension_s``),
        else (t, 0)."""
        if self.landing_extension_s == 0.0 or configuration.is_double or self._starting(t):
            return t, 0.0  # (the cycle's landings are not the start's)
        cycle = self.table.motion
        i = cycle.position(t)[0]
        if cycle.configuration(i) == configuration:
            return t, 0.0
        step = cycle.period_s / cycle.samples
        into = t % cycle.period_s - i * step  # how far t is into its sample i
        if into > 0.5 * cycle.period_s:  # t a rounding short of a whole cycle, read as sample 0
            into -= cycle.period_s
        for back in range(1, int(np.ceil(self.landing_extension_s / step)) + 1):
            if cycle.configuration((i - back) % cycle.samples) == configuration:
                last = t - into - (back - 1) * step - self.dt_s  # the single support's last held step
                return last, t - last
            if not cycle.configuration((i - back) % cycle.samples).is_double:
                break  # the motion left this single support longer ago than a double support
        return t, 0.0

    def _phase_offset(self, t: float, configuration: Configuration, switched: bool) -> float:
        """:attr:`phase_offset_s`, set on when the switch has turned (``switched``) to a configuration
        the table's motion has not reached yet (``phase_reset_s``)."""
        if switched and self.phase_reset_s > 0.0:
            cycle = self.table.motion
            now = t + self.phase_offset_s
            i = cycle.position(now)[0]
            step = cycle.period_s / cycle.samples
            if cycle.configuration(i) != configuration:
                for n in range(1, int(np.ceil(self.phase_reset_s / step)) + 1):
                    if cycle.configuration((i + n) % cycle.samples) == configuration:
                        self.phase_offset_s += ((i + n) * step - now % cycle.period_s) % cycle.period_s
                        break
        return self.phase_offset_s

    def _feedback(self, t: float, past: float, q: FloatArray, v: FloatArray, configuration: Configuration,
                  through_impact: Callable[[FloatArray], FloatArray] | None = None, rates_fed: bool = True
                  ) -> tuple[FloatArray, FloatArray]:
        """(the channels' correction, the arm servos' torques (:meth:`_arm_servo`)) (10,) [N·m]
        from the measurement (q, q̇) of time ``past``, and the integrators advanced; with
        ``through_impact`` the desired rates taken through it as the measured ones are
        (``impact_window_s``; the servos read the gait's own); ``rates_fed`` False: the rate
        errors zero (just after a sensed strike), before the delay's prediction."""
        channels, zetas, k_now, ahead = self._where(t, past, configuration)
        correction = np.zeros(10)
        q_d, v_d, _ = self.table.desired(past)  # the outputs are linear in q: y_d = C q_d
        v_d = v_d + self.table.velocity_offset(past, self.dt_s)
        arm_servo = self._arm_servo(q, v, q_d, v_d)
        if through_impact is not None:
            v_d = through_impact(v_d)
        q_d = q_d + self._extension_s * v_d  # a late landing's single support extended (0 else)
        for c, zeta in zip(channels, zetas, strict=True):
            y_d = c.output @ q_d
            yd_d = c.output @ v_d
            e = c.output @ q - y_d
            integral = c.output @ self._integral if self.shared_integral else zeta
            rate_error = c.output @ v - yd_d if rates_fed else np.zeros_like(e)
            x = c.predict(np.concatenate([e, rate_error, integral]),
                          ((ahead(n), c.torque_map.T @ sent) for n, sent in enumerate(self._sent)))
            correction += c.torque_map @ (-(c.gains[k_now] @ x))
            zeta += self.dt_s * e
        if self.shared_integral:
            self._integral += self.dt_s * (q - q_d)
        return correction, arm_servo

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


def _after(t: float, time_s: float, period_s: float, step_s: float) -> float:
    """How long after ``time_s`` on the cycle's clock t is [s], in [0, T): a t a rounding before it
    (within 1e-9 of a sample, as :meth:`~sagittal.control.cycle_table.CycleMotion.position` reads
    the grid) is at it, not a cycle after."""
    d = (t - time_s) % period_s
    return 0.0 if period_s - d <= 1e-9 * step_s else d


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
    joint tracks the cycle table's angle with :class:`~tests.support.single_phase.PidController`'s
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
    stance foot's ankle torque has no moment to push against (the default gait from single
    support: a just-landed leading foot then unloads and leaves the ground 0.1 s after its
    strike, and the walk falls at 0.8 s)."""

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
