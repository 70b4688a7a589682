"""One walk from one configuration: what ``sagittal walk`` runs, from Python too.

:class:`WalkConfig` holds every choice of a run (body, gait cycles, controller, disturbances,
numerics), is written to TOML whole and read from it strictly (every key known; a missing key takes
its default), and
:func:`run_walk` turns it into a :class:`~sagittal.sim.walk_record.WalkRecord`:

1. the controller's model: the body with its masses scaled by 1 + ``mass_mismatch`` (the plant
   keeps the true body);
2. the desired motion on one cycle — by default (rolling feet) the shipped heel-strike gait of
   ``sagittal synthesize`` on the two-arc soles (``gait="heel_strike"``; or ``"synthesized"``,
   ``"ellipse_heel_strike"``, a gait folder) with its contact-consistent nominal torques
   (:func:`~sagittal.control.synthesized_table.synthesized_cycle_table`); with ``gait="winter"``
   Winter's gait: on ``foot="flat"`` the flat-footed motion
   (:func:`~sagittal.inverse.flat_foot_motion.flat_foot_motion`), on rolling feet his
   rolling-foot one (:func:`~sagittal.inverse.nominal_motion.nominal_motion`,
   ``base="winter_zmp"``), and its nominal torques (the exact inverse plant, eq. 13, with the
   motion's own contacts and designed load transfer for flat feet), tabled at the control period
   (:func:`~sagittal.control.walk_table.cycle_table`);
3. the controller: the paper's scheme (:func:`~sagittal.control.walk_controller.walk_channels`,
   sampled LQR, delay predictor for ``sensor_delay_ms``, the flat stance foot's ankle torque held
   to its sole, a complementary filter on the measured angles), or a baseline (PID, computed
   torque);
4. the start: the desired state at ``start_time_s`` (default in right single support), the
   stance foot set on the ground, its velocity made consistent with the contact, plus
   ``initial_error_deg`` on every leg joint; or ``start="standing"``: the paper's start,
   standing on both soles at zero angles (the knees bent by the gait's least flexion, 10°), at
   rest, the weight on the right foot, along a planned gait initiation — two steps whose ZMP
   stays on the soles, into the cycle at its left heel strike
   (:func:`~sagittal.inverse.gait_initiation.initiation_motion`; its nominal torques by the
   inverse plant with its contacts), from the gait-clock time that plan starts at. On rolling
   feet the start is the synthesized one (:mod:`sagittal.synthesis.start`: standing on both
   soles, the weight passed to the right foot, two steps into the heel-strike gait at its right
   heel strike; its nominal torques by :func:`~sagittal.control.synthesized_table.with_synthesized_start`);
5. :func:`~sagittal.sim.walk.simulate_walk` for ``cycles`` gait cycles, and the metrics.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import time
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from sagittal.control.arm_servo import arm_servo_gains
from sagittal.control.cycle_table import CycleTable, DesiredMotion, SampledMotion
from sagittal.control.estimation import ComplementaryFilter
from sagittal.control.mass_calibration import REST_WEIGHING_S, MassCalibrated, PadWeighing
from sagittal.control.nominal_sources import CausalNominal, ExactNominal, MsipNominal, check_nominal
from sagittal.control.support_limits import SupportLimits
from sagittal.control.synthesized_table import synthesized_cycle_table, with_synthesized_start
from sagittal.control.tracking import TrackingChannel, leg_joint_errors
from sagittal.control.walk_controller import (
    IMPACT_RATE_ERRORS,
    SCHEDULE_POINTS,
    SoleLimits,
    TouchSensing,
    WalkComputedTorque,
    WalkController,
    WalkPid,
    walk_channels,
    walk_weights,
)
from sagittal.control.walk_table import (
    cycle_motion,
    cycle_table,
    nominal_cycle,
    walk_gait,
    with_planned_start,
)
from sagittal.conventions import (
    LEG_COORDINATES,
    SIDES,
    FloatArray,
    FullCoordinate,
    Phase,
    Side,
)
from sagittal.errors import DataFileError, ParameterError, shown
from sagittal.inverse.flat_foot_motion import FlatFootGait
from sagittal.inverse.gait_initiation import GaitInitiation
from sagittal.model.contact import (
    FootContact,
    lowest_sole_point,
)
from sagittal.model.impact import plastic_impact
from sagittal.model.planar import FullModel
from sagittal.params.body import BodyParameters
from sagittal.params.presets import PRESETS
from sagittal.sim.compiled_walk import check_compiled_walk, simulate_compiled_walk
from sagittal.sim.kernel_cache import compile_seconds
from sagittal.sim.setup_cache import cached_setup
from sagittal.sim.walk import LANDING_TOLERANCE_M, WalkControllerFn, WalkScenario, simulate_walk
from sagittal.sim.walk_events import Push
from sagittal.sim.walk_record import (
    LEG_JOINT_NAMES,
    PHASE_NAMES,
    WalkRecord,
    landing_bounces,
    squared_error_by_phase,
)
from sagittal.synthesis.gait_folder import (
    SynthesizedGait,
    default_gait,
    ellipse_heel_strike_gait,
    heel_strike_gait,
    load_gait,
)
from sagittal.synthesis.start_folder import ROLLING_START_GAIT, rolling_start

__all__ = ["ARMS", "CONTROLLERS", "DISTURBANCES", "DISTURBANCE_ARMS", "ENGINES", "WalkConfig", "WalkParts",
           "heel_strike_errors", "load_walk_config", "run_walk", "simulate_python_walk", "walk_config_toml",
           "walk_disturbances", "walk_gait", "walk_metrics", "walk_parts"]

CONTROLLERS = ("scheduled", "pid", "computed_torque")
#: The walk's loops (WalkConfig.engine).
ENGINES = ("auto", "python", "compiled")

#: ``WalkConfig.disturbances``: the values of (mass_mismatch, sensor_delay_ms, noise_deg) each names.
#: "paper": the disturbances §2.2.4 lists (a model error, sensor delay, measurement error), at the
#: sizes this project's paper scenario fixes (the paper gives none): every segment's mass 10 % off
#: in the controller's model, 5 ms of delay, 0.1° of angle noise.
DISTURBANCES = {"paper": (0.1, 5.0, 0.1), "none": (0.0, 0.0, 0.0)}
#: ``WalkConfig.arms``' "auto" under each of :data:`DISTURBANCES`: the paper's scenario leaves the
#: arms out of the controller's feedback design (§2.2.4), a disturbance (:mod:`~sagittal.control.arm_servo`).
DISTURBANCE_ARMS = {"paper": "unmodelled", "none": "modelled"}
#: ``WalkConfig.arms``.
ARMS = ("auto", "modelled", "unmodelled")


def _set_arms(disturbances: str, controller: str) -> str:
    """``WalkConfig.arms``' "auto" under the set ``disturbances`` (:data:`DISTURBANCE_ARMS`) with
    ``controller`` (a baseline's arms are modelled: it has no design to leave them out of)."""
    return DISTURBANCE_ARMS[disturbances] if controller == "scheduled" else "modelled"


#: Accepted ranges of the numeric settings.
#: The single supports' designs (:func:`~sagittal.control.walk_controller.walk_channels`).
STANCE_DESIGNS = ("reduced", "constrained", "time_varying")

_RANGES = (("dt_ms", 0.05, 10.0), ("start_time_s", 0.0, 100.0), ("first_stance_s", 0.2, 5.0),
           ("first_step_m", 0.0, 1.0),
           ("initial_error_deg", -30.0, 30.0),
           ("mass_mismatch", -0.5, 1.0), ("sensor_delay_ms", 0.0, 100.0), ("noise_deg", 0.0, 10.0),
           ("noise_deg_s", 0.0, 1000.0), ("push_time_s", 0.0, 1e4), ("push_N_s", -1e3, 1e3),
           ("bandwidth_hz", 0.1, 100.0), ("filter_hz", 0.0, 500.0), ("mu_rad_s", 0.0, 1e3),
           ("phase_reset_ms", 0.0, 200.0), ("landing_extension_ms", 0.0, 200.0),
           ("impact_window_ms", 0.0, 200.0), ("landing_height_mm", 0.0, 100.0),
           ("integral_fraction", 0.0, 1.0), ("trailing_release", 0.0, 1.0), ("trunk_weight", 0.1, 1000.0))


@dataclass(frozen=True)
class WalkConfig:
    """Every choice of one walk (module docstring). Angles in degrees and times in ms here, at the
    edge where people type them; converted to SI inside.

    Attributes
    ----------
    preset : str
        ``"winter_subject"`` or ``"adult"``.
    cycles : int
        Gait cycles to walk.
    controller : str
        One of :data:`CONTROLLERS`.
    foot : str
        ``"rolling"`` (default: the Fig. 7 soles throughout, underactuated in single support) or
        ``"flat"`` (the stance foot held flat where it landed, the paper's pinned ankle, along the
        flat-footed desired motion of :func:`~sagittal.inverse.flat_foot_motion.flat_foot_motion`;
        rolling on its sole in pre-swing). It sets the ``"auto"`` defaults of ``gait``,
        ``plant`` and ``stance_design``: rolling feet walk the shipped heel-strike gait on the
        contact plant with the time-varying single support (the paper's walk); flat feet
        Winter's flat-footed motion on the welded plant with the reduced design. They are
        resolved when the configuration is made, so that it names what runs; ``dataclasses.
        replace`` of a made one keeps them (changing ``foot`` there, give the others too).
    gait : str
        ``"auto"`` (default): ``"heel_strike"`` on rolling feet, ``"winter"`` on flat ones.
        ``"winter"``: the walks' gait, Winter's retimed onto the control grid
        (:func:`~sagittal.control.walk_table.walk_gait`), as the motion ``foot`` names;
        ``"synthesized"``: the shipped gait of ``sagittal synthesize`` (Winter's speed, the
        two-arc sole: :func:`~sagittal.synthesis.gait_folder.default_gait`); ``"heel_strike"``:
        the same problem landing in a plastic heel strike at 0.2 m/s
        (:func:`~sagittal.synthesis.gait_folder.heel_strike_gait`, the one the rolling walk on
        the contact plant with ``stance_design="time_varying"`` walks);
        ``"ellipse_heel_strike"``: that heel strike on the ellipse soles, its heel's approach
        bounded (:func:`~sagittal.synthesis.gait_folder.ellipse_heel_strike_gait`; it walks
        undisturbed, not the paper's scenario); or the path of a gait folder ``sagittal
        synthesize`` wrote. A synthesized gait needs ``foot="rolling"`` and
        ``start="single_support"``, and is walked on the soles it was made on (the ellipse
        of ``--sole ellipse``, a fitted sole) by the body it was made for (the preset's mass).
    dt_ms : float
        Control period = plant step [ms].
    method : str
        ``"rk4"`` (default) or ``"semi_implicit_euler"``. The walk's cost is the controller's, not
        the plant's (measured: RK4 no slower in wall time over 10 cycles), and the
        semi-implicit step's O(h²) bias sets a ~0.1° tracking floor at 1 kHz (RK4: 0.03° knee
        RMS), under which no heel strike's error settles below 0.1°.
    impacts : bool
        Plastic heel-strike impacts.
    start : str
        ``"single_support"`` (the desired state at ``start_time_s``) or ``"standing"`` (module
        docstring): on flat feet the planned gait initiation, on rolling feet the synthesized
        start (:func:`~sagittal.synthesis.start_folder.rolling_start`, into ``gait =
        "heel_strike"`` only).
    start_time_s : float
        Phase of the gait at a single-support start [s from right heel strike], taken to the
        nearest control step (the gait's events are on the control grid: :func:`walk_gait`).
    first_stance_s, first_step_m : float
        ``start="standing"``: from standing still to the first heel strike [s], and the first
        step's length [m] (:class:`~sagittal.inverse.gait_initiation.GaitInitiation`).
    initial_error_deg : float
        Added to every leg joint at the start.
    disturbances : str
        The defaults of ``arms``, ``mass_mismatch``, ``sensor_delay_ms`` and ``noise_deg`` (those
        left ``"auto"``): ``"paper"`` (default), the paper's scenario — the arms unmodelled in
        the controller's feedback design (:data:`DISTURBANCE_ARMS`), its model 10 % heavier on
        every segment, a 5 ms sensor delay, 0.1° angle noise (:data:`DISTURBANCES`); ``"none"``:
        the ideal measurement and model (arms modelled, 0, 0, 0). A value given for one of the
        four is kept over it.
    mass_mismatch : float
        The controller model's masses are (1 + this) × the plant's.
    arms : str
        Scheduled controller: ``"modelled"``, the arm joints in its single supports' feedback
        designs, or ``"unmodelled"``, left out of them and held to the gait by their own PD
        servos around their nominal torques (the paper's §2.2.4: the arms' relative dynamics "a
        disturbance"; :mod:`~sagittal.control.arm_servo`). ``"auto"`` (default): as
        ``disturbances`` says (:data:`DISTURBANCE_ARMS`: unmodelled in the paper's scenario), and
        modelled with a baseline controller.
    sensor_delay_ms, noise_deg, noise_deg_s : float
        Measurement delay and noise (standard deviations on angles and rates).
    seed : int
    push_time_s : float
        When the hip is pushed [s after the start] (only with ``push_N_s`` ≠ 0).
    push_N_s : float
        Forward impulse at the hip [N·s] (negative: backward).
    bandwidth_hz : float
        Target loop bandwidth of the scheduled LQR (and of the baselines;
        :func:`~sagittal.control.gain_design.bandwidth_weights`). Default 12 Hz: measured on the
        paper's scenario, noise seeds 0–29, every walk fails at 5 Hz, all complete at 8, 10, 12
        and 14 Hz (worst ankle RMS from the third cycle 2.38, 1.74, 1.41, 1.66°), 26 of 30 fail
        at 16 Hz.
    mu_rad_s : float
        Eq. (28)'s frozen-time bound, monitored.
    stance_design : str
        The scheduled stance leg's design model: ``"auto"`` (default: ``"time_varying"`` on
        rolling feet along a synthesized gait, else ``"reduced"``), ``"reduced"`` (the paper's,
        pinned ankle),
        ``"constrained"`` (the full model on its rolling foot) or ``"time_varying"`` (``foot =
        "rolling"``: each single support the whole body's finite-horizon LQR on its rolling foot,
        :mod:`~sagittal.control.time_varying`; the double supports as ``"constrained"``).
    integral_fraction : float
        Scheduled controller: integral action that acts within a stride, its corner at this
        fraction of ``bandwidth_hz`` (the integral weight q_θ (f ω)²:
        :func:`~sagittal.control.gain_design.integral_weight`), in the double supports' designs
        and, with ``stance_design="time_varying"``, the leg joints' integrals in its single
        supports'. 0 (default): the single supports without integrators and the double supports'
        integral weight 1/(1°·s)², a corner near 1 rad/s. Measured under the paper's scenario,
        10 cycles: at 0.1 and 12 Hz the noise seeds 0–29 all complete, worst ankle RMS from the
        third cycle 1.01° (1.41° at 0), knee 0.40° (0.44°), but the trunk's error reaches −0.89°
        (−0.52°); at 0.1 and 14 Hz all 30 complete, worst ankle 1.15° (seed 13; the others
        ≤ 0.75°), knee 0.40°. It costs robustness: at 12 Hz the largest push at mid single support falls from
        6.5/8.5 to 3.5/3.0 N·s (forward/backward), the push study's survivors from 12 to 7 of
        20 (3 at 14 Hz), and at 8 Hz 4 of the seeds 0–9 fail (none at 0).
    trailing_release : float
        ``stance_design`` ``"constrained"`` or ``"time_varying"``: each double support's trailing
        leg, on its toe and still carrying most of the weight at the strike, designed as a stance
        leg on that foot and released to its swing design over this fraction of the phase: two
        channels on its joints, their gains times a smoothstep α and 1 − α
        (:func:`~sagittal.control.tracking.double_support_channels`); 0 (default): the swing
        design throughout. Measured under the paper's scenario, 10 cycles, ankle RMS from the
        third cycle (noise seed 0): 1.39/1.41° at 0, 1.04/1.04° at 0.2, 0.91/1.00° at 0.4,
        0.85/0.87° at 0.8. It is off by default because no value pays on every count (README,
        "The paper's scenario", has the table): at 0.2 the ellipse gait's undisturbed walk fails
        at 13.8 s and one of the noise seeds 0–9 at 14 Hz; from 0.4 on the heavier model alone
        (no delay, no noise) tracks worse (1.43° at 0.4 against 0.97°).
    trunk_weight : float
        ``stance_design="time_varying"``: the trunk angle's weight over a joint angle's in its
        single supports' cost (:func:`~sagittal.control.time_varying.time_varying_stance_channel`;
        default 10). Measured under the paper's scenario at 15 Hz, integral fraction 0.07 and
        trailing release 0.2, noise seeds 0–9, 10 cycles, RMS from the third: at 10 the worst
        ankle 0.53° (seeds 0–2), the trunk −0.46 … +0.42°; at 20 all ten complete, the worst
        ankle 0.49°, knee 0.39°, the trunk −0.49 … +0.31° (README, "The paper's scenario").
    ankle_limit : bool
        ``foot="flat"``, scheduled controller: hold the flat stance foot's ankle torque to what
        the foot can pass to the ground with its centre of pressure 10 mm inside heel and toe,
        from the pads' measured force (:class:`~sagittal.control.walk_controller.SoleLimits`).
    support_limit : bool
        Scheduled controller: in double support, keep the torques within what both feet can pass
        to the ground — no pull, inside the friction cone and, on flat feet, the leading foot's
        centre of pressure 10 mm inside its sole (:class:`~sagittal.control.support_limits.SupportLimits`;
        on rolling feet both are point contacts). Measured over 10 cycles, flat feet, with the
        pads reading the impacts (:mod:`sagittal.sim.walk`), walked on past its contact
        violations: the ZMP inside the support on every sample undisturbed and on 99.97 % under
        the paper's disturbances (99.63 % and 99.77 % without it). Rolling walk, the paper's
        scenario: without it the walk diverges at 0.98 s; with it, COMPLETED over 10 cycles.
    filter_hz : float
        Scheduled controller: crossover of the complementary filter on the measured angles
        (:class:`~sagittal.control.estimation.ComplementaryFilter`); 0 feeds them in unfiltered.
        ``"auto"`` (default): 5 on flat feet (whose ankle torque noise would move the centre of
        pressure off the sole), 0 along a synthesized gait on rolling feet (paper scenario, 10
        cycles, noise seeds 0–4: all COMPLETED either way, right ankle RMS from the third cycle
        1.36–1.39° unfiltered, 1.38–1.40° at 5 Hz).
    on_contact_violation : str
        ``"stop"`` (default): the run ends at the first sample a stance foot carries a force a
        real foot cannot (status CONTACT_VIOLATED, :mod:`sagittal.sim.walk`); ``"continue"``
        walks on with the welded contacts carrying it, for studies of the numerics, and still
        ends CONTACT_VIOLATED, never COMPLETED.
    plant : str
        ``"auto"`` (default): ``"contact"`` along a synthesized gait, else ``"welded"``.
        ``"welded"``: the stance feet held by contact constraints that the walk's events
        switch (:mod:`sagittal.sim.walk`); ``"contact"``: the honest contact plant, the floor
        deciding every foot's contact each step (:mod:`sagittal.sim.contact_walk`), with the
        soles of ``foot``. The controller is the same.
    phase_reset_ms : float
        Scheduled controller: a foot that lands or lifts off up to this many ms before the gait
        does sets the controller's reference clock on to it
        (:attr:`~sagittal.control.walk_controller.WalkController.phase_reset_s`); the
        record's desired motion is read on that clock. 0 (default): off.
    landing_extension_ms : float
        Scheduled controller: a swing foot not yet down at its planned strike keeps the single
        support's reference, extended at its strike rates, for up to this many ms
        (:attr:`~sagittal.control.walk_controller.WalkController.landing_extension_s`); 0: off.
        ``"auto"`` (default): 60 along a synthesized gait on rolling feet (measured on the
        rolling walk, the paper's scenario: FAILED at 1.9 s with 0, COMPLETED over 10 cycles
        with 60), else 0 (the flat walk's feet land on their
        nominal samples, and its switch, a step behind them, would read the single support
        extended).
    impact_window_ms : float
        Scheduled controller, rolling feet: for this many ms after a planned or a sensed heel
        strike the rate errors are fed back impact-invariantly
        (:attr:`~sagittal.control.walk_controller.WalkController.impact_window_s`); 0: off.
        ``"auto"`` (default): 10 along a synthesized gait on rolling feet, else 0.
    impact_rate_errors : {"projected", "dropped"}
        Within the impact window after a sensed heel strike the rate errors fed back projected
        (default) or not at all, the angles' still
        (:attr:`~sagittal.control.walk_controller.WalkController.impact_rate_errors`). Measured,
        the paper's scenario's 20 hip pushes of ``sagittal sweep --example push``: 16 survive
        dropped, 12 projected.
    landing_height_mm : float
        ``stance_design="time_varying"``: the swing sole's height above the floor weighed at this
        scale [mm] over the last 80 ms of each single support
        (:mod:`~sagittal.control.time_varying`); 0 (default): not weighed. Measured at 3 mm,
        undisturbed: ankle RMS 0.26 → 0.19°, the vertical ground force 0.154 → 0.157 BW RMS from
        Winter's.
    calibrate_mass : bool
        Scheduled controller (beyond the paper): its model scaled to the body's weight as the
        pads read it over the last gait cycle (:mod:`~sagittal.control.mass_calibration`), from
        the second cycle on; a start from standing first stands still for
        :data:`~sagittal.control.mass_calibration.REST_WEIGHING_S` while the pads weigh it (rolling
        feet: the start table's hold). The record's ``metrics.mass_calibration`` holds the last
        estimate (``scale``, ``model_mass_kg``, ``estimated_mass_kg``, ``body_mass_kg``). It runs
        on the Python loop (``engine = "python"``). Measured, the paper's scenario, 10 cycles,
        noise seeds 0–9, RMS from cycle 3: right ankle 0.40–0.47°, left 0.37–0.43°, trunk error
        within −0.39 … +0.10° (without: 1.34–1.39°, 1.38–1.41°, −0.53 … +0.47°). Off (default):
        the paper's controller.
    nominal : str
        The scheduled controller's nominal torques (:mod:`sagittal.control.nominal_sources`):
        ``"exact"`` (default: the inverse plant tabled along the known gait), ``"causal"`` (the
        causal inverse plant online on the desired angles) or ``"msip"`` (Fig. 3: the MSIP's
        stance torques, eqs. 14–17, over the inverse plant's); the last two with Winter's gait
        and a single-support start.
    engine : str
        The loop that runs the walk: ``"python"``, the readable reference
        (:func:`~sagittal.sim.walk.simulate_walk`), or ``"compiled"``, the same walk in numba
        (:func:`~sagittal.sim.compiled_walk.simulate_compiled_walk`: the same record to 1e-12 rad,
        ~10× faster), which runs the scheduled controller on the contact plant with rolling feet
        and neither filter nor phase reset nor planned start
        (:func:`~sagittal.sim.compiled_walk.check_compiled_walk`). ``"auto"`` (default):
        ``"compiled"`` where it runs, else ``"python"``; ``"compiled"`` elsewhere is refused,
        naming the field that asks for the Python walk.
    """

    preset: str = "winter_subject"
    cycles: int = 10
    controller: str = "scheduled"
    foot: str = "rolling"
    dt_ms: float = 1.0
    method: str = "rk4"
    impacts: bool = True
    start: str = "single_support"
    start_time_s: float = 0.25
    first_stance_s: float = GaitInitiation.first_stance_s
    first_step_m: float = GaitInitiation.step_m
    initial_error_deg: float = 0.0
    disturbances: str = "paper"
    mass_mismatch: float | str = "auto"
    arms: str = "auto"
    sensor_delay_ms: float | str = "auto"
    noise_deg: float | str = "auto"
    noise_deg_s: float = 0.0
    seed: int = 0
    push_time_s: float = 2.0
    push_N_s: float = 0.0
    bandwidth_hz: float = 12.0
    mu_rad_s: float = 6.0
    stance_design: str = "auto"
    integral_fraction: float = 0.0
    trailing_release: float = 0.0
    trunk_weight: float = 10.0
    ankle_limit: bool = True
    support_limit: bool = True
    filter_hz: float | str = "auto"
    on_contact_violation: str = "stop"
    plant: str = "auto"
    gait: str = "auto"
    phase_reset_ms: float = 0.0
    landing_extension_ms: float | str = "auto"
    impact_window_ms: float | str = "auto"
    impact_rate_errors: str = "projected"
    landing_height_mm: float = 0.0
    calibrate_mass: bool = False
    nominal: str = "exact"
    engine: str = "auto"

    def __post_init__(self) -> None:
        def need(ok: bool, name: str, expected: str) -> None:
            if not ok:
                raise ParameterError(name, getattr(self, name), expected)

        self._resolve_automatic()
        need(self.preset in PRESETS, "preset", f"one of {sorted(PRESETS)}")
        need(isinstance(self.cycles, int) and not isinstance(self.cycles, bool)
             and 1 <= self.cycles <= 1000, "cycles", "an integer in 1 … 1000")
        need(self.controller in CONTROLLERS, "controller", f"one of {CONTROLLERS}")
        need(isinstance(self.impacts, bool), "impacts", "true or false")
        need(isinstance(self.ankle_limit, bool), "ankle_limit", "true or false")
        need(isinstance(self.support_limit, bool), "support_limit", "true or false")
        need(isinstance(self.calibrate_mass, bool), "calibrate_mass", "true or false")
        need(not self.calibrate_mass or self.controller == "scheduled", "calibrate_mass",
             "false with a baseline controller (the scheduled controller's model is what it scales)")
        need(self.arms in ARMS, "arms", f"one of {ARMS}")
        need(self.arms == "modelled" or self.controller == "scheduled", "arms",
             "'modelled' with a baseline controller (the scheduled controller's design leaves them out)")
        need(self.start in ("single_support", "standing"), "start", "'single_support' or 'standing'")
        need(self.start != "standing" or self.foot == "flat" or self.gait == ROLLING_START_GAIT, "start",
             f"'single_support' on rolling feet with gait = {shown(self.gait)} (the synthesized start "
             f"from standing joins gait = {ROLLING_START_GAIT!r})")
        need(isinstance(self.seed, int) and not isinstance(self.seed, bool) and 0 <= self.seed < 2**63,
             "seed", "an integer in 0 … 2⁶³ − 1")
        for name, lo, hi in _RANGES:
            value = getattr(self, name)
            need(isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
                 and lo <= value <= hi, name, f"a number in [{lo:g}, {hi:g}]")
        need(self.on_contact_violation in ("stop", "continue"), "on_contact_violation",
             "'stop' or 'continue'")
        need(isinstance(self.gait, str) and self.gait != "", "gait",
             "'winter', 'synthesized', 'heel_strike', 'ellipse_heel_strike' or a gait folder of "
             "`sagittal synthesize`")
        if self.gait != "winter":
            need(self.foot == "rolling", "foot", f"'rolling' with gait = {shown(self.gait)} (a synthesized "
                 "gait walks on the rolling soles)")
            self.body()  # the gait readable (or a clear error naming the folder) and made for this body
        shortest, what = _shortest_configuration_s(self.dt_ms * 1e-3, self.synthesized_gait())
        largest_ms = math.floor(1e3 * shortest / SCHEDULE_POINTS * 100) / 100
        need(round(shortest / (self.dt_ms * 1e-3)) >= SCHEDULE_POINTS, "dt_ms",
             f"a control period with at least {SCHEDULE_POINTS} steps in each support configuration "
             f"(the gain schedule's points; the shortest, {what}, lasts {shortest:.3f} s): at most about "
             f"{largest_ms:g} ms")
        need(self.stance_design in STANCE_DESIGNS, "stance_design", f"one of {STANCE_DESIGNS}")
        if self.stance_design == "time_varying":
            need(self.foot == "rolling", "foot", "'rolling' with stance_design = 'time_varying' (its single "
                 "support stands on the rolling sole)")
        self._check_impact_rate_errors()
        check_nominal(self.nominal)
        if self.nominal != "exact":
            with_it = f"with nominal = {shown(self.nominal)}"
            need(self.controller == "scheduled", "controller", f"'scheduled' {with_it}")
            need(self.gait == "winter", "gait", f"'winter' {with_it}")
            need(self.start == "single_support", "start", f"'single_support' {with_it}")
        self.scenario()  # the loop's own settings (foot, method) checked where the loop defines them
        self._resolve_engine()

    def _check_impact_rate_errors(self) -> None:
        """``impact_rate_errors`` one of its values, and "dropped" only with an impact window."""
        if self.impact_rate_errors not in IMPACT_RATE_ERRORS:
            raise ParameterError("impact_rate_errors", self.impact_rate_errors,
                                 f"one of {', '.join(IMPACT_RATE_ERRORS)}")
        if self.impact_rate_errors == "dropped" and float(self.impact_window_ms) == 0.0:
            raise ParameterError("impact_rate_errors", self.impact_rate_errors,
                                 "'projected' without an impact window (impact_window_ms = 0; 'dropped' "
                                 "acts within it)")

    def _resolve_engine(self) -> None:
        """``engine`` checked, and ``"auto"`` made concrete (its docstring)."""
        if self.engine not in ENGINES:
            raise ParameterError("engine", self.engine, f"one of {ENGINES}")
        if self.engine == "python":
            return
        try:
            check_compiled_walk(self)
        except ParameterError as refused:
            if self.engine == "compiled":
                raise ParameterError(refused.field, refused.value,
                                     f"{refused.expected}, with engine = 'compiled'") from None
            object.__setattr__(self, "engine", "python")
            return
        object.__setattr__(self, "engine", "compiled")

    def _resolve_automatic(self) -> None:
        """The ``"auto"`` settings made concrete (``foot``'s and ``disturbances``' docstrings)."""
        if not isinstance(self.disturbances, str) or self.disturbances not in DISTURBANCES:
            raise ParameterError("disturbances", self.disturbances, f"one of {sorted(DISTURBANCES)}")
        for name, value in zip(("mass_mismatch", "sensor_delay_ms", "noise_deg"),
                               DISTURBANCES[self.disturbances], strict=True):
            if getattr(self, name) == "auto":
                object.__setattr__(self, name, value)
        if self.arms == "auto":
            object.__setattr__(self, "arms", _set_arms(self.disturbances, self.controller))
        rolling = self.foot == "rolling"
        if self.gait == "auto":
            object.__setattr__(self, "gait", "heel_strike" if rolling else "winter")
        synthesized = self.gait != "winter"
        if self.plant == "auto":
            object.__setattr__(self, "plant", "contact" if synthesized else "welded")
        if self.stance_design == "auto":
            design = "time_varying" if synthesized and rolling else "reduced"
            object.__setattr__(self, "stance_design", design)
        rolling_gait = synthesized and rolling
        for name, on_rolling, otherwise in (("landing_extension_ms", 60.0, 0.0),
                                            ("impact_window_ms", 10.0, 0.0), ("filter_hz", 0.0, 5.0)):
            if getattr(self, name) == "auto":
                object.__setattr__(self, name, on_rolling if rolling_gait else otherwise)

    @property
    def dt_s(self) -> float:
        """The control period [s]."""
        return self.dt_ms * 1e-3

    @property
    def delay_steps(self) -> int:
        """The sensor delay in whole control periods."""
        return round(float(self.sensor_delay_ms) * 1e-3 / self.dt_s)

    def body(self) -> BodyParameters:
        """The plant's body: the preset's, on a synthesized gait's soles when ``gait`` names one
        (:meth:`~sagittal.synthesis.gait_folder.SynthesizedGait.body_for`)."""
        body = PRESETS[self.preset]()
        gait = self.synthesized_gait()
        return body if gait is None else gait.body_for(body)

    def synthesized_gait(self) -> SynthesizedGait | None:
        """The synthesized gait ``gait`` names, or None for Winter's."""
        return None if self.gait == "winter" else _load_synthesized(self.gait)

    @property
    def period_s(self) -> float:
        """The desired gait's cycle at the control period [s]."""
        gait = self.synthesized_gait()
        return walk_gait(self.dt_s).period_s if gait is None else gait.period_s

    def scenario(self) -> WalkScenario:
        """What the loop (:func:`~sagittal.sim.walk.simulate_walk`) takes of this configuration, in
        SI: ``cycles`` of the walks' gait (:func:`walk_gait`), the numerics, the disturbances; the
        loop's own thresholds at their defaults."""
        dt = self.dt_s
        push = Push(self.push_time_s, (self.push_N_s, 0.0)) if self.push_N_s else None
        return WalkScenario(duration_s=self.cycles * self.period_s, dt_s=dt, method=self.method,
                            impacts=self.impacts, sensor_delay_s=self.delay_steps * dt,
                            angle_noise_rad=math.radians(float(self.noise_deg)),
                            rate_noise_rad_s=math.radians(self.noise_deg_s), seed=self.seed, push=push,
                            foot=self.foot, stop_on_contact_violation=self.on_contact_violation == "stop",
                            plant=self.plant)

    @property
    def flat_foot_gait(self) -> FlatFootGait:
        """The flat-footed desired motion's settings: with impacts, :class:`FlatFootGait`'s
        (each foot lands at ``touchdown_speed_m_s``, the plastic impact of :mod:`sagittal.sim.walk`
        stops it, and the new foot takes ``strike_load_share`` at once); without, a soft landing
        (touchdown speed 0 and the load transfer starting from 0): a rigid foot that reaches the
        ground moving, with no impact to stop it, is stopped by the contact's stabilisation
        alone (huge constraint forces), and a nominal load that jumps at a landing without an
        impact is a torque step no plant follows."""
        if self.impacts:
            return FlatFootGait()
        return FlatFootGait(touchdown_speed_m_s=0.0, strike_load_share=0.0)


def _shortest_configuration_s(dt: float, synthesized: SynthesizedGait | None = None) -> tuple[float, str]:
    """The shortest support configuration of the walk's gait at control period ``dt`` [s] (Winter's,
    or ``synthesized``), and its name: the gait's contact events split its cycle into the four
    configurations."""
    if synthesized is not None:
        double = float(synthesized.metadata["gait"]["double_support_s"])
        single = 0.5 * synthesized.period_s - double
        return min((double, "double support"), (single, "single support"))
    gait = walk_gait(dt)
    T = gait.period_s
    events = sorted(((gait.heel_strike_s("right"), "double support after the right heel strike"),
                     (gait.toe_off_s("left"), "right single support"),
                     (gait.heel_strike_s("left"), "double support after the left heel strike"),
                     (gait.toe_off_s("right"), "left single support")))
    spans = [((events[(i + 1) % 4][0] - t) % T, name) for i, (t, name) in enumerate(events)]
    return min(spans)


@functools.cache
def _load_synthesized(name: str) -> SynthesizedGait:
    """The shipped synthesized gaits (``"synthesized"``, ``"heel_strike"``,
    ``"ellipse_heel_strike"``) or the gait folder at ``name``."""
    shipped = {"synthesized": default_gait, "heel_strike": heel_strike_gait,
               "ellipse_heel_strike": ellipse_heel_strike_gait}
    return shipped[name]() if name in shipped else load_gait(name)


def walk_config_toml(config: WalkConfig) -> str:
    """The configuration as TOML (``[walk]`` table, every key), re-runnable with ``--config``."""
    return tomli_w.dumps({"walk": dataclasses.asdict(config)})


def load_walk_config(path: str | os.PathLike[str],
                     overrides: Mapping[str, Any] | None = None) -> WalkConfig:
    """Read a ``[walk]`` TOML file: the keys it has, the defaults for the rest, ``overrides``
    (e.g. the command line's) over both — before the ``"auto"`` settings are resolved.

    Raises
    ------
    DataFileError
        The file is missing, not UTF-8 text or not TOML.
    ParameterError
        An unknown key or a bad value (the message names the file and the key).
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFileError(str(path), "not found") from None
    except UnicodeDecodeError:
        raise DataFileError(str(path), "not a TOML file (not UTF-8 text)") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(str(path), f"not valid TOML ({exc})") from None
    table = data.get("walk")
    if not isinstance(table, dict) or set(data) != {"walk"}:
        raise ParameterError(f"{path}", sorted(data), "one [walk] table")
    names = [f.name for f in fields(WalkConfig)]
    for key in table:
        if key not in names:
            raise ParameterError(f"{path}: walk.{key}", table[key],
                                 f"no such key; the keys are {', '.join(names)}")
    try:
        WalkConfig(**table)
    except ParameterError as err:
        raise err.within("walk", source=str(path)) from None
    return WalkConfig(**{**table, **(overrides or {})})


def run_walk(config: WalkConfig, progress: Callable[[float], None] | None = None) -> WalkRecord:
    """Simulate the walk ``config`` describes (module docstring). The metrics' ``wall_time_s``
    is the set-up and simulation without compiling; ``compile_time_s`` is numba's compiling
    (or loading from its cache) on the way."""
    started = time.perf_counter()
    with compile_seconds() as compiling:
        record = _simulate(config, progress)
    wall = time.perf_counter() - started
    metrics = {**record.metrics, **walk_metrics(record, wall - compiling[0], compiling[0]),
               "disturbances": walk_disturbances(config)}
    return dataclasses.replace(record, metrics=metrics)


def walk_disturbances(config: WalkConfig) -> dict[str, Any]:
    """What disturbed the walk (the summary's ``metrics.disturbances``): ``name`` (``disturbances``,
    or ``"custom"`` when a value differs from its set), ``arms``, ``mass_mismatch``, ``sensor_delay_ms`` (as
    applied: whole control periods), ``noise_deg``, ``noise_deg_s``, ``seed``, ``push_time_s`` and
    ``push_N_s`` (None without a push)."""
    applied = (config.mass_mismatch, config.delay_steps * config.dt_ms, config.noise_deg)
    named = all(math.isclose(float(a), b, abs_tol=1e-12)
                for a, b in zip(applied, DISTURBANCES[config.disturbances], strict=True))
    named = named and config.arms == _set_arms(config.disturbances, config.controller)
    push = config.push_N_s != 0.0
    return {"name": config.disturbances if named and config.noise_deg_s == 0.0 else "custom",
            "arms": config.arms,
            "mass_mismatch": float(config.mass_mismatch), "sensor_delay_ms": float(applied[1]),
            "noise_deg": float(config.noise_deg), "noise_deg_s": float(config.noise_deg_s),
            "seed": config.seed, "push_time_s": config.push_time_s if push else None,
            "push_N_s": config.push_N_s if push else None}


def _simulate(config: WalkConfig, progress: Callable[[float], None] | None) -> WalkRecord:
    """:func:`run_walk`'s set-up and simulation."""
    parts = walk_parts(config, shared=config.engine == "compiled")
    if config.engine == "compiled":
        if progress is not None:
            progress(0.0)
        record = simulate_compiled_walk(parts, config.mu_rad_s, config.controller)
        if progress is not None:
            progress(1.0)
        return record
    record = simulate_python_walk(parts, config.mu_rad_s, config.controller, progress)
    if not isinstance(parts.controller, MassCalibrated):
        return record
    weighing = parts.controller.weighing
    model_kg = weighing.model_weight_N / parts.plant.gravity_m_s2
    return dataclasses.replace(record, metrics={"mass_calibration": {
        "scale": weighing.scale, "model_mass_kg": model_kg, "estimated_mass_kg": weighing.scale * model_kg,
        "body_mass_kg": parts.plant.total_mass_kg}})


def simulate_python_walk(parts: WalkParts, mu_rad_s: float, controller: str,
                         progress: Callable[[float], None] | None = None) -> WalkRecord:
    """The Python walk (:func:`~sagittal.sim.walk.simulate_walk`) of ``parts``, from its start: the
    readable reference of :func:`~sagittal.sim.compiled_walk.simulate_compiled_walk`, which takes
    the same arguments. ``parts.controller`` carries the walk's state: reset it to walk again."""
    return simulate_walk(parts.plant, parts.controller, parts.start.q, parts.start.v, parts.start.contacts,
                         parts.scenario, parts.desired, parts.rate, mu_rad_s, parts.period_s, controller,
                         progress, parts.start.time_s)


@dataclass(frozen=True)
class _Start:
    """The plant's first state: (q, q̇) (13,), its stance contacts and the gait-clock time [s]."""

    q: np.ndarray
    v: np.ndarray
    contacts: list[FootContact]
    time_s: float


@dataclass(frozen=True)
class WalkParts:
    """What :func:`walk_parts` makes of a configuration: the loop's inputs.

    Attributes
    ----------
    plant : FullModel
    controller : WalkControllerFn
    start : _Start
        The plant's first state, its stance contacts and the gait-clock time.
    scenario : WalkScenario
    desired : callable
        ``t → (q_d, q̇_d, q̈_d)`` of the plant's desired motion, on the controller's clock.
    rate : callable
        ``t → ‖q̇_d‖₁`` of the leg joints (eq. 28).
    period_s : float
        The desired gait's cycle [s].
    truth : DesiredMotion
        The plant's desired motion (``desired`` reads it).
    """

    plant: FullModel
    controller: WalkControllerFn
    start: _Start
    scenario: WalkScenario
    desired: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]
    rate: Callable[[float], float]
    period_s: float
    truth: DesiredMotion


def walk_parts(config: WalkConfig, shared: bool = False) -> WalkParts:
    """The set-up of a walk (module docstring, items 1–4): models, table, controller, start; from
    the set-up cache when it holds this configuration's (:mod:`sagittal.sim.setup_cache`).

    Parameters
    ----------
    config : WalkConfig
    shared : bool
        The caller changes none of the parts (the compiled walk, which reads the controller and
        walks arrays of its own): the set-up cache may give the objects it gave before
        (``cached_setup``'s ``shared``). False (default): parts of the caller's own, as the Python
        walk needs (its controller carries the walk's state).
    """
    plant, controller, start, truth, period_s = cached_setup(config, lambda: _made(config), shared)

    def desired(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # On the controller's reference clock (set on by early support events, WalkConfig.phase_reset_ms).
        return truth.desired(t + getattr(controller, "phase_offset_s", 0.0))

    def rate(t: float) -> float:
        return float(np.abs(desired(t)[1][LEG_COORDINATES]).sum())

    return WalkParts(plant, controller, start, config.scenario(), desired, rate, period_s, truth)


def _made(config: WalkConfig) -> tuple[FullModel, WalkControllerFn, _Start, DesiredMotion, float]:
    """:func:`walk_parts`' set-up made: (plant, controller, start, the plant's desired motion, the
    cycle's period [s])."""
    body = config.body()
    plant = FullModel(body)
    design = (plant if config.mass_mismatch == 0.0
              else FullModel(body.with_masses_scaled(1.0 + float(config.mass_mismatch))))
    dt = config.dt_s
    synthesized = config.synthesized_gait()
    if synthesized is not None:  # the motion is the gait's on any model; the torques the design's
        table = synthesized_cycle_table(design, synthesized, dt)
        truth = DesiredMotion(table.motion)
    else:
        table = cycle_table(design, dt, foot=config.foot, gait_settings=config.flat_foot_gait)
        truth = DesiredMotion(table.motion if design is plant
                              else cycle_motion(plant, dt, config.foot, config.flat_foot_gait))
    table, truth, start = _start(config, plant, design, table, truth, dt)
    controller = _controller(config, design, table, dt, config.delay_steps)
    return plant, controller, start, truth, table.motion.period_s


def _start(config: WalkConfig, plant: FullModel, design: FullModel, table: CycleTable, truth: DesiredMotion,
           dt: float) -> tuple[CycleTable, DesiredMotion, _Start]:
    """The start (module docstring, item 4): the controller's and the plant's desired motion with the
    planned start from standing where there is one, and the plant's first state."""
    t0 = round(config.start_time_s / dt) * dt  # on the control grid, as the gait's events (walk_gait)
    q0: np.ndarray
    v0: np.ndarray
    sides: list[Side]
    if config.start == "standing":
        if config.foot == "rolling":
            # Synthesized on the rolling soles, standing on both, the weight passed to the right
            # foot over the standing phase (synthesis.start).
            # With the mass calibration, the body first stands still while its pads weigh it.
            hold_s = REST_WEIGHING_S if config.calibrate_mass else 0.0
            table, q0 = with_synthesized_start(design, table, rolling_start(), hold_s)
            sides = [Side.RIGHT, Side.LEFT]
        else:
            swing_s = min(GaitInitiation.first_swing_s, config.first_stance_s)
            initiation = GaitInitiation(first_stance_s=config.first_stance_s, step_m=config.first_step_m,
                                        first_swing_s=swing_s)
            table, q0 = with_planned_start(design, table, config.flat_foot_gait, initiation)
            # Both soles on the ground, the body's weight on the right: the left foot, unloaded, is
            # the first to lift (a sagittal model shifts weight by the load split alone, no sway).
            sides = [Side.RIGHT]
        assert table.start is not None
        t0 = table.start.motion.time_s
        v0 = table.desired(t0)[1]  # within a step of rest
    else:
        q0, v0, _ = truth.desired(t0)
        # On the controller's ZOH-consistent reference (walk_controller's module docstring).
        q0, v0 = q0.copy(), v0 + table.velocity_offset(t0, dt)
        q0[LEG_COORDINATES] += math.radians(config.initial_error_deg)
        cycle = truth.cycle
        sides = [Side.RIGHT if cycle.phase[cycle.position(t0)[0]] != Phase.LEFT_SUPPORT else Side.LEFT]
    point, _ = lowest_sole_point(plant, q0, sides[0])
    q0[FullCoordinate.HIP_Y] -= point[1]  # the first stance foot on the ground, y = 0
    contacts = []
    for s in sides:
        if config.foot == "flat":
            contacts.append(FootContact.at(plant, q0, s, "flat"))
            continue
        _, H = lowest_sole_point(plant, q0, s)
        ankle = plant.point_positions(q0)[plant.point_names.index(f"{s[0]}_ankle")]
        contacts.append(FootContact(s, "rolling", (float(ankle[0] + H), 0.0)))
    v0 = plastic_impact(plant, q0, v0, contacts)
    if table.start is not None:
        # The desired motion is the planned start until it joins the cycle (StartMotion).
        truth = DesiredMotion(truth.cycle, table.start.motion)
    return table, truth, _Start(q0, v0, contacts, t0)


def _controller(config: WalkConfig, design: FullModel, table: CycleTable, dt: float, delay: int
                ) -> WalkControllerFn:
    """The controller (module docstring, item 3) on the controller's model and table."""
    if config.controller == "pid":
        return WalkPid(table, np.diag(design.mass_matrix(table.motion.q[:, 0]))[3:], dt, config.bandwidth_hz)
    if config.controller == "computed_torque":
        return WalkComputedTorque(design, table, config.bandwidth_hz, flat_feet=config.foot == "flat")
    soles = ({side: SoleLimits.of(design, side) for side in SIDES}
             if config.foot == "flat" and config.ankle_limit else None)
    # One cost for the whole walk: the start's channels take the cycle's weights (their torque
    # scale read in the walking configurations, not at the standing pose: walk_channels).
    weights = walk_weights(design, table.motion, table.torques.tau, config.bandwidth_hz, config.stance_design,
                           config.integral_fraction)

    def channels(of: SampledMotion, tau: np.ndarray) -> dict[str, tuple[TrackingChannel, ...]]:
        return walk_channels(design, of, tau, weights, sample_time_s=dt, bandwidth_hz=config.bandwidth_hz,
                             stance_design=config.stance_design,
                             landing_height_m=config.landing_height_mm * 1e-3,
                             arms=config.arms == "modelled",
                             integral_fraction=config.integral_fraction,
                             trailing_release=config.trailing_release, trunk_weight=config.trunk_weight)

    filter_hz = float(config.filter_hz)
    estimator = ComplementaryFilter(dt, filter_hz) if filter_hz > 0.0 else None
    start = None if table.start is None else channels(table.start_motion(), table.start.tau)
    scheme = WalkController(table, channels(table.motion, table.torques.tau), dt, delay, soles,
                          estimator=estimator, start_channels=start,
                          support_limits=(SupportLimits(design, leading_kind=config.foot)
                                          if config.support_limit else None),
                          touch=TouchSensing(design, LANDING_TOLERANCE_M),
                          phase_reset_s=config.phase_reset_ms * 1e-3,
                          landing_extension_s=float(config.landing_extension_ms) * 1e-3,
                          impact_window_s=float(config.impact_window_ms) * 1e-3,
                          impact_model=design if config.foot == "rolling" else None,
                          impact_rate_errors=config.impact_rate_errors,
                          nominal=_nominal_source(config, design, table, dt),
                          arm_gains=(arm_servo_gains(design, table.motion.q[:, 0])
                                     if config.arms == "unmodelled" else None))
    if not config.calibrate_mass:
        return scheme
    window = round(table.motion.period_s / dt)
    # A start from standing is at rest: the pads weigh the body before it walks.
    rest = min(window, round(REST_WEIGHING_S / dt)) if config.start == "standing" else 0
    weighing = PadWeighing(design.total_mass_kg * design.gravity_m_s2, window, rest, dt, design.gravity_m_s2)
    return MassCalibrated(scheme, weighing, design)


def _nominal_source(config: WalkConfig, design: FullModel, table: CycleTable, dt: float
                    ) -> ExactNominal | CausalNominal | MsipNominal:
    """The scheduled controller's source of τ_nom, ``config.nominal``
    (:mod:`sagittal.control.nominal_sources`)."""
    if config.nominal == "causal":
        return CausalNominal(design, table, nominal_cycle(design, dt, config.foot, config.flat_foot_gait), dt,
                             config.foot)
    if config.nominal == "msip":
        return MsipNominal(design, table, MsipNominal.periodic_gait(design, table))
    return ExactNominal(table)


def walk_metrics(record: WalkRecord, wall_s: float, compile_s: float = 0.0) -> dict[str, Any]:
    """RMS and largest tracking errors from the second cycle on (the paper's) and where they are
    (:func:`~sagittal.sim.walk_record.tracking_by_phase`), trunk range, counts, each heel
    strike's error peak and decay, the landings that bounced."""
    errors = np.degrees(leg_joint_errors(record.q, record.q_desired))
    later = record.time_s >= record.time_s[0] + record.period_s
    window = later if later.sum() > 10 else np.ones_like(later, dtype=bool)
    windowed = errors[:, window]
    squared = windowed ** 2
    total = squared.sum(axis=1)
    rms = np.sqrt(total / squared.shape[1])  # np.mean(squared, axis=1): the same sum over the count
    # The largest |error| is the same in any order: read from a C-ordered copy, which numpy reduces
    # along its rows ten times faster than the window's own layout.
    largest = np.abs(np.ascontiguousarray(windowed)).max(axis=1)
    trunk = np.degrees(record.q[2, window])
    simulated = float(record.time_s[-1] - record.time_s[0]) if len(record) > 1 else 0.0
    return {
        "rms_error_deg_from_cycle_2": dict(zip(LEG_JOINT_NAMES, rms.tolist(), strict=True)),
        "max_error_deg_from_cycle_2": dict(zip(LEG_JOINT_NAMES, largest.tolist(), strict=True)),
        "trunk_deg_range_from_cycle_2": [float(trunk.min()), float(trunk.max())],
        "tracking_by_phase_from_cycle_2": squared_error_by_phase(squared, record.phase[window], total),
        "heel_strikes": sum(e.kind == "heel_strike" for e in record.events),
        "simulated_s": simulated,
        "wall_time_s": wall_s,
        "compile_time_s": compile_s,
        "phases_visited": sorted({PHASE_NAMES[p] for p in np.unique(record.phase).tolist()}),
        "heel_strike_errors": heel_strike_errors(record, errors_deg=errors),
        "bounced_landings": landing_bounces(record.events),
    }


def heel_strike_errors(record: WalkRecord, threshold_deg: float = 0.1, errors_deg: FloatArray | None = None
                       ) -> list[dict[str, Any]]:
    """Per heel strike: the largest leg-joint tracking error until the next strike (or the end)
    [deg], and how long after the strike it takes to stay below ``threshold_deg`` for the rest
    of that window [s] (None if it does not).

    Parameters
    ----------
    record : WalkRecord
        Its samples in time order (a walk's are).
    threshold_deg : float
    errors_deg : ndarray, shape (6, n), optional
        The record's leg-joint errors in degrees, ``np.degrees(leg_joint_errors(q, q_desired))``,
        where the caller has them (:func:`walk_metrics`); else computed.

    Returns
    -------
    list of dict
        ``time_s``, ``side``, ``peak_error_deg``, ``decay_s``.
    """
    if errors_deg is None:
        errors_deg = np.degrees(leg_joint_errors(record.q, record.q_desired))
    errors = np.abs(errors_deg).max(axis=0)  # |x| · 180/π is |x · 180/π|: the same either way round
    strikes = [e for e in record.events if e.kind == "heel_strike"]
    out = []
    for n, strike in enumerate(strikes):
        end = strikes[n + 1].time_s if n + 1 < len(strikes) else math.inf
        # The samples from the strike to the next (t ≥ its time, t < the next's, 1e-12 s early):
        # found by bisection on the ordered times, not a mask over all of them per strike.
        first, stop = np.searchsorted(record.time_s, (strike.time_s - 1e-12, end - 1e-12), side="left")
        if stop <= first:
            continue
        t, e = record.time_s[first:stop], errors[first:stop]
        above = np.flatnonzero(e >= threshold_deg)
        if above.size == 0:
            decay: float | None = 0.0
        elif above[-1] + 1 < e.size:
            decay = float(t[above[-1] + 1] - strike.time_s)
        else:
            decay = None
        out.append({"time_s": float(strike.time_s), "side": strike.side, "peak_error_deg": float(e.max()),
                    "decay_s": decay})
    return out
