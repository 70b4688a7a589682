"""The gait problem: a periodic half stride of the full model on rolling soles, by collocation.

Transcription
-------------
* **Half stride, mirrored.** Right heel strike → left heel strike; the state at the end,
  left and right exchanged and moved back half a stride, is the state at the start (q and q̇).
  The gait is symmetric by construction and the problem half the size of a whole stride.
* **Phases at Winter's timing.** Double support (both feet rolling, right leading) from right
  heel strike to left toe off at Winter's fraction of the cycle, then single support on the
  right foot to left heel strike (:func:`~sagittal.synthesis.targets.gait_timing`). Fixed
  event times keep the problem smooth; they are the human's.
* **Soft touchdown (default) or a plastic heel strike; soft lift-off.** By default the landing
  foot arrives on the ground with its contact point at rest (no impulse): Winter's force plate
  rises from zero over ~20 ms at heel strike, with no impulse a rigid plastic impact would put
  into it. A tangential landing is, though, one no feedback can time: the shipped gait's sole is
  2 mm above the floor 20 ms before its strike, so a few tenths of a degree of lean land it tens
  of milliseconds early, in an impact the gait did not plan (on the contact plant the walk then
  falls in its second step). ``GaitProblem.heel_strike_m_s`` > 0 makes the landing a plastic
  impact (:func:`~sagittal.model.impact.plastic_impact`'s map, both feet held after it): the
  heel's contact point comes down at that speed, after descending at half of it or more over the
  last 15 % of the swing, moving forward or back at most ``heel_slide_m_s``, and the impulses on
  both feet push (Λ_y ≥ 0) inside the friction cone; the double support starts from the
  post-impact rates. Optionally (``heel_approach_m_s``) the heel's horizontal speed is bounded
  over that window too, so that a foot landing early lands on a heel nearly at rest. The
  leaving foot's normal force is zero at toe off.
* **Hermite–Simpson collocation** (separated form): q, q̇, q̈, τ and the contact forces at the
  nodes and the interval midpoints; q̈ enters through the implicit equation of motion
  M q̈ + C q̇ + G + B q̇ = D τ + Σ J_cᵀ λ at every point. Fourth order in the step (backward
  Euler is first order); each defect divided by the step h.
* **Contact rows at the nodes, position and velocity.** With Hermite–Simpson the node's
  position depends on the midpoint acceleration only and its velocity on the midpoint's and
  the end node's, so the two rows are independent (with the trapezoid both depend on the sum
  of the end accelerations: rank deficient). No acceleration-level rows (the
  two-arc sole's curvature jumps at foot flat and at its edges). The one direction the rows
  leave free (the node and midpoint forces trading off, a zig-zag) is fixed by a penalty on
  the force rate between consecutive points.
* **Sole branches free from the cold guess, scheduled otherwise.** The sole's branch at a point
  (toe edge, toe arc, heel arc, heel edge; the ellipse has one rolling branch) follows from its
  foot angle, so h″ jumps where a point crosses a branch boundary. From the cold guess the first
  solve leaves every point free to cross (measured converging at 0.8, 1.2, 1.41 and 1.8 m/s, with
  the ellipse and with moment tracking: 64–175 iterations). From a previous solution, whose
  points sit on the boundaries (the foot flat), a free solve cycles there (measured: 1000
  iterations at +0.1 m/s); then, and if the free solve fails, each point of a foot on the
  ground is held on one branch by bounds on its foot angle, taken from the initial guess;
  after a solve, points that a branch boundary holds (active, with a multiplier pushing
  across) move to the neighbouring branch and the problem is solved again from there, until
  none is held: within one solve the constraint functions are then smooth. A point held from
  both sides (it left a branch and is pushed back into it) sits on the kink between them and
  stays: both one-sided solves give it the same place (measured at +0.1 m/s: the right heel
  at heel strike, on its heel corner).
  Not with ``optimise_sole`` (the boundaries move with the fit: free only).
* **Contact conditions** at every point: F_y ≥ 0 and |F_x| ≤ μ F_y; the contact point is
  on the sole or its heel/toe edge by construction (:func:`~sagittal.synthesis.rolling.support`).
  The swing foot's lowest point stays above the ground (a clearance in mid swing).
* **Objective** (:class:`Weights`): the time average over the half stride (Simpson's rule on
  the points) of squared, scaled errors — Winter's hip, knee and ankle angles (both legs, scale
  2°), his ground forces (both feet, both components, scale 0.05 BW), the trunk angle against
  upright or Winter's (``GaitProblem.trunk``, scale 2°), the project's bottom-up moments of his
  legs (scale 0.1 N·m/kg) — plus small regularisations of the joint torques (scale 1 N·m/kg),
  their rates and the forces' rates (between consecutive points), the arm angles (scale 10°)
  and, off by default, the arm torques (scale 0.05 N·m/kg).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from typing import Any

import casadi as ca
import numpy as np

from sagittal.conventions import GRAVITY_M_S2, FloatArray, Side
from sagittal.errors import ParameterError
from sagittal.model.contact import lowest_sole_point
from sagittal.model.planar import FullModel
from sagittal.params.body import BodyParameters, Foot, TwoArcSole
from sagittal.synthesis.dynamics import SIDES, CasadiFullModel, casadi_model
from sagittal.synthesis.rolling import boundaries
from sagittal.synthesis.soles import with_sole_parameters
from sagittal.synthesis.symmetry import MIRROR
from sagittal.synthesis.targets import (
    TRUNK_SETTINGS,
    GaitTiming,
    WinterTargets,
    gait_timing,
    winter_targets,
)

__all__ = ["GaitProblem", "GaitSolution", "Limits", "Weights", "check_sole_reaches_the_foot",
           "check_step_reach", "default_problem", "heel_strike_problem", "solve_from_touchdown", "solve_gait"]

NQ, NU = 13, 10
#: Solves of the sole-branch schedule at most, after a free solve that failed: each moves the
#: points that a sole-branch boundary holds to the neighbouring branch and re-solves from the
#: last one (warm), until no boundary holds a point.
MAX_SCHEDULE_PASSES = 4
#: The free solve's iteration limit before the sole-branch schedule takes over (it converges in
#: 64–175 where it does; where it cycles at a branch boundary, it does not in 1000).
FREE_PASS_ITERATIONS = 300
#: The tracked joints: q[3:9] (right hip, knee, ankle, left hip, knee, ankle).
LEG_JOINTS = slice(3, 9)
#: Bounds of the hip's height q[1] [m].
HIP_HEIGHT_M = (0.3, 1.5)


def _nonnegative(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not (
            math.isfinite(value) and value >= 0.0):
        raise ParameterError(name, value, "a finite number >= 0")
    return float(value)


#: The weights of the human's curves; at least one must be > 0.
TRACKING_WEIGHTS = ("angles", "forces", "moments")
#: The largest weight accepted (the terms are O(1) at the scales below; beyond this IPOPT's
#: scaling breaks down).
MAX_WEIGHT = 1e6


@dataclass(frozen=True)
class Weights:
    """Objective weights (dimensionless; each multiplies a squared error over its scale).

    Attributes
    ----------
    angles : float
        Hip, knee, ankle of both legs against Winter's, per (2°)².
    forces : float
        Each foot's F_x and F_y against Winter's plate, per (0.05 BW)².
    trunk : float
        Trunk angle against the tracked trunk (upright or Winter's, ``GaitProblem.trunk``),
        per (2°)².
    moments : float
        The six leg torques against the human's bottom-up joint moments
        (:func:`~sagittal.synthesis.targets.human_moments`), per (0.1 N·m/kg)². Default 0.3:
        at Winter's speed on the two-arc sole, measured against 0 (and 1), the moments' RMS
        from the human's hip/knee/ankle 0.19/0.17/0.29 N·m/kg (0.60/0.35/0.34; 1: 0.13/0.13/
        0.24) for angles 2.86/2.10/3.06° (2.85/2.04/2.24°; 1: 2.93/2.29/4.30°), the ground
        forces within their targets (at 1 the horizontal is at its 0.04 BW limit).
    torque : float
        Joint torques, per (1 N·m/kg)².
    torque_rate : float
        Torque rates, per (10 N·m/kg/s)².
    force_rate : float
        Contact-force rates, per (10 BW/s)².
    acceleration_rate : float
        The 13 coordinates' acceleration rates between consecutive points, per
        (10⁴ rad/s³ or m/s³)². The accelerations are free at each point (separated
        Hermite–Simpson), and a light segment's (a swing foot's, a forearm's) cost little torque:
        without this term the shipped gaits sit on the transcription's ±1000 rad/s² bound at
        62–88 points, mostly alternating between a node and its midpoint, which the quintic
        Hermite the walk tracks turns into 125 Hz ripple in the desired motion. Default 0 (the
        shipped gaits). Measured at 1e-2 (``scripts/regenerate_default_gait.py``'s problems,
        cold): the default problem's bound hits 75 → 13 and Σ(Δq̈)²/Δt 12× smaller, its angles
        from Winter's 2.86/2.10/3.07° → 2.88/2.12/3.11°, 131 → 104 iterations; the ellipse
        heel strike's hits 79 → 15, 692 → 103 iterations (35 → 5 s).
    arms : float
        Shoulder and elbow angles against hanging (0), per (10°)².
    arm_torque : float
        Shoulder and elbow torques, per (0.05 N·m/kg)² (≈ 3 N·m: arms that swing nearly
        passively). Default 0: at Winter's speed on the two-arc sole, measured at 1 (and 0.01),
        the shoulders' torques 3 (34) N·m RMS instead of 62–68, and the legs further from the
        human, hip/knee/ankle 4.27/3.99/5.34° (3.09/2.47/3.66°), moments 0.33/0.22/0.26
        (0.18/0.20/0.30) N·m/kg: the arms' free swing absorbs the whole body's angular momentum
        that the sole's contact point and Winter's legs do not balance (scripts/synthesis_tradeoff.py).
    """

    angles: float = 1.0
    forces: float = 1.0
    trunk: float = 1.0
    moments: float = 0.3
    torque: float = 1e-2
    torque_rate: float = 1e-2
    force_rate: float = 1e-3
    acceleration_rate: float = 0.0
    arms: float = 1e-1
    arm_torque: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if _nonnegative(f"weights.{f.name}", value) > MAX_WEIGHT:
                raise ParameterError(f"weights.{f.name}", value, f"a number in [0, {MAX_WEIGHT:g}]")
        if not any(getattr(self, name) > 0.0 for name in TRACKING_WEIGHTS):
            raise ParameterError("weights", {n: getattr(self, n) for n in TRACKING_WEIGHTS},
                                 f"at least one of {', '.join(TRACKING_WEIGHTS)} > 0 (a curve to track)")


@dataclass(frozen=True)
class Limits:
    """Bounds of the motion and the actuators.

    Attributes
    ----------
    friction_coefficient : float
        μ of the friction cone, > 0.
    torque_n_m_per_kg : float
        |τ| of every leg joint ≤ this × body mass [N·m/kg]; arms 0.5 of it.
    clearance_m : float
        The swing foot's lowest point above the ground over the middle 60 % of swing [m].
    hip_rad, knee_rad, ankle_rad, trunk_rad : (float, float)
        Ranges of motion [rad].
    """

    friction_coefficient: float = 0.6
    torque_n_m_per_kg: float = 4.0
    clearance_m: float = 0.01
    hip_rad: tuple[float, float] = (math.radians(-40.0), math.radians(90.0))
    knee_rad: tuple[float, float] = (math.radians(-130.0), math.radians(5.0))
    ankle_rad: tuple[float, float] = (math.radians(-45.0), math.radians(35.0))
    trunk_rad: tuple[float, float] = (math.radians(-30.0), math.radians(30.0))

    def __post_init__(self) -> None:
        if not (_nonnegative("friction_coefficient", self.friction_coefficient) > 0.0):
            raise ParameterError("friction_coefficient", self.friction_coefficient, "a number > 0")
        if not (_nonnegative("torque_n_m_per_kg", self.torque_n_m_per_kg) > 0.0):
            raise ParameterError("torque_n_m_per_kg", self.torque_n_m_per_kg, "a number > 0")
        _nonnegative("clearance_m", self.clearance_m)
        for name in ("hip_rad", "knee_rad", "ankle_rad", "trunk_rad"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ParameterError(name, (lo, hi), "a range (low < high) of finite angles [rad]")


@dataclass(frozen=True)
class GaitProblem:
    """The problem's settings.

    Attributes
    ----------
    model : FullModel
        Built from BodyParameters (its soles are the feet's).
    timing : GaitTiming
        Speed, stride and events (:func:`~sagittal.synthesis.targets.gait_timing`).
    weights : Weights
    limits : Limits
    intervals : (int, int)
        Collocation intervals of double and single support.
    optimise_sole : bool
        Make the sole's three shape parameters (both feet alike) decision variables within
        :func:`sole_bounds`, starting from the body's sole.
    trunk : {"upright", "winter"}
        The trunk the objective tracks (:data:`~sagittal.synthesis.targets.TRUNK_SETTINGS`);
        the hip targets follow it, so the thighs in space are Winter's either way.
    heel_strike_m_s : float
        0 (default): a soft touchdown; > 0: a plastic heel strike, the heel coming down at this
        speed [m/s] (module docstring), at most 1 m/s.
    heel_slide_m_s : float
        With a heel strike: the heel's contact point's horizontal speed at the strike at most this
        [m/s]. Unbounded, the optimiser lands the heel sliding forward at 3.4 m/s (at 0.2 m/s
        down), a horizontal impact the rolling walk does not survive (it falls in its second
        step); with 0.5 m/s it walks.
    heel_approach_m_s : float
        With a heel strike: the heel's contact point's (the landing foot's lowest sole point's)
        horizontal material speed at most this [m/s] over the last 15 % of the swing before the
        strike, where the descent is bounded; ``math.inf`` (default): only at the strike
        (``heel_slide_m_s``). The swing's sole is millimetres above the floor there, so a
        tracking error of a tenth of a degree lands it early, at the speed the gait has then.
        Measured at 0.2 m/s down (``sagittal walk``, 10 cycles, no disturbance): the ellipse sole
        unbounded lands its second strike 12 ms early with the heel at 1.37 m/s forward and
        falls at 4.3 s; bounded at 0.5 m/s (the shipped ellipse gait's
        :data:`~sagittal.synthesis.gait_folder.ELLIPSE_HEEL_APPROACH_M_S`) it walks (ankle RMS
        0.51/0.57°), at 0.25 and 0.75 m/s it does not, at 1.0 m/s it does (0.93/0.95°). The
        two-arc sole's shipped gait is unbounded: bounded at 0.5 m/s its solution tracks Winter
        closer (objective 7.7 against 13.4) but the walk along it falls at 2.7 s.
    """

    model: FullModel
    timing: GaitTiming = field(default_factory=gait_timing)
    weights: Weights = field(default_factory=Weights)
    limits: Limits = field(default_factory=Limits)
    intervals: tuple[int, int] = (6, 24)
    optimise_sole: bool = False
    trunk: str = "upright"
    heel_strike_m_s: float = 0.0
    heel_slide_m_s: float = 0.5
    heel_approach_m_s: float = math.inf

    def __post_init__(self) -> None:
        if not (isinstance(self.heel_slide_m_s, int | float) and math.isfinite(self.heel_slide_m_s)
                and self.heel_slide_m_s >= 0.0):
            raise ParameterError("heel_slide_m_s", self.heel_slide_m_s, "a speed >= 0 [m/s]")
        if not (isinstance(self.heel_approach_m_s, int | float) and self.heel_approach_m_s >= 0.0):
            raise ParameterError("heel_approach_m_s", self.heel_approach_m_s,
                                 "a speed >= 0 [m/s] (inf: unbounded)")
        if not (isinstance(self.heel_strike_m_s, int | float) and math.isfinite(self.heel_strike_m_s)
                and 0.0 <= self.heel_strike_m_s <= 1.0):
            raise ParameterError("heel_strike_m_s", self.heel_strike_m_s, "a speed in [0, 1] m/s")
        if self.trunk not in TRUNK_SETTINGS:
            raise ParameterError("trunk", self.trunk, f"one of {', '.join(TRUNK_SETTINGS)}")
        if self.model.body is None:
            raise ParameterError("model", self.model, "a FullModel built from BodyParameters")
        if self.optimise_sole and self.model.body.right_leg.foot != self.model.body.left_leg.foot:
            raise ParameterError("optimise_sole", True, "a body with equal feet (one sole shape is fitted)")
        n_ds, n_ss = self.intervals
        for name, n in (("intervals.double_support", n_ds), ("intervals.single_support", n_ss)):
            if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 400:
                raise ParameterError(name, n, "a whole number of collocation intervals in [2, 400]")
        for side in ("right", "left"):
            check_sole_reaches_the_foot(self.model.body.leg(side).foot, f"{side}_leg.foot.sole")
        check_step_reach(self.model.body, self.timing)


def check_sole_reaches_the_foot(foot: Foot, name: str) -> None:
    """The sole's rolling range reaches the foot's heel and toe (the edges a foot pivots on).

    A two-arc sole's toe arc reaches the toe when its radius is at least the toe's distance from
    the arcs' contact point, ``toe_radius_m ≥ toe − contact_forward`` (the heel arc likewise);
    an ellipse reaches both when its forward semi-axis is at least the distance from its centre
    to either end. Past a sole too small for its foot the edges do not exist (the branch
    boundaries of :func:`~sagittal.synthesis.rolling.edges` are undefined).

    Raises
    ------
    ParameterError
        Naming the parameter, its value and the least value that reaches the foot's end.
    """
    sole = foot.sole
    needs: tuple[tuple[str, float, float, str], ...]
    if isinstance(sole, TwoArcSole):
        needs = (("toe_radius_m", sole.toe_radius_m, foot.toe_m - sole.contact_forward_m, "toe"),
                 ("heel_radius_m", sole.heel_radius_m, foot.heel_m + sole.contact_forward_m, "heel"))
    else:
        reach = max(foot.toe_m - sole.center_forward_m, foot.heel_m + sole.center_forward_m)
        needs = (("semi_axis_forward_m", sole.semi_axis_forward_m, reach, "heel and the toe"),)
    for field_name, value, least, end in needs:
        if not value > least:
            raise ParameterError(f"{name}.{field_name}", value,
                                 f"> {least:.4f} m, so that the sole reaches the foot's {end} (a sole "
                                 "too small for its foot cannot roll to the edge it pivots on)")


def check_step_reach(body: BodyParameters, timing: GaitTiming) -> None:
    """The legs can span the step: half a stride between the feet's contact points in double
    support, with the hip at least :data:`HIP_HEIGHT_M` [0] above the ground.

    A necessary condition: each leg, stretched (thigh + shank + ankle to its heel or toe corner),
    reaches at most √(ℓ² − y²) horizontally from a hip at height y; the front foot lands on its
    heel, the rear one leaves from its toe, so half a stride must not exceed the two reaches.

    Raises
    ------
    ParameterError
        ``speed``: a speed whose stride (the scaling of
        :func:`~sagittal.synthesis.targets.gait_timing`) these legs and feet cannot span.
    """
    y = HIP_HEIGHT_M[0]
    reach = 0.0
    for side, corner in (("right", "heel_m"), ("left", "toe_m")):
        leg = body.leg(side)
        length = (leg.thigh.length_m + leg.shank.length_m
                  + math.hypot(getattr(leg.foot, corner), leg.foot.ankle_height_m))
        reach += math.sqrt(max(0.0, length**2 - y**2))
    step = 0.5 * timing.stride_length_m
    if step >= reach:
        raise ParameterError("speed", timing.speed_m_s,
                             f"a speed this body can reach: its half stride {step:.3f} m is beyond "
                             f"what the legs and feet span ({reach:.3f} m)")


@dataclass(frozen=True)
class Phase:
    """One phase of the solution on its points (nodes and midpoints alternate, 2K + 1).

    Attributes
    ----------
    name : {"double", "single"}
    time_s : ndarray, shape (2K+1,)
    q, v, a : ndarray, shape (13, 2K+1)
    tau : ndarray, shape (10, 2K+1)
    forces : ndarray, shape (2, 2, 2K+1)
        [foot (right, left), (F_x, F_y)] [N]; zero for a foot off the ground.
    feet : tuple of str
        The feet on the ground.
    references : dict of str to float, optional
        The rolling references x₀ [m] of the feet on the ground in this phase, where they are
        not the solution's (:attr:`GaitSolution.references`): a start's steps.
    """

    name: str
    time_s: FloatArray
    q: FloatArray
    v: FloatArray
    a: FloatArray
    tau: FloatArray
    forces: FloatArray
    feet: tuple[str, ...]
    references: dict[str, float] | None = None


@dataclass(frozen=True)
class GaitSolution:
    """A solved (or last-iterate) half stride.

    Attributes
    ----------
    problem : GaitProblem
    phases : tuple of Phase
        Double support, then single support.
    success : bool
    status : str
        IPOPT's return status.
    iterations : int
    solve_s : float
        Wall time of the solve [s] (building the problem excluded).
    build_s : float
        Wall time to build the NLP [s].
    objective : float
    objective_terms : dict of str to float
        Each weighted term's value.
    references : dict of str to float
        The rolling references x₀ of the feet [m]: right, left (double support), left landing.
    values : dict of str to ndarray
        The NLP's decision variables by name (a warm start).
    fitted_sole : dict of str to float, optional
        With ``optimise_sole``: the fitted shape parameters [m]; ``problem.model`` then has the
        fitted soles.
    multipliers : (ndarray, ndarray), optional
        IPOPT's multipliers of the bounds and of the constraints (a warm start's duals).
    passes : tuple of int
        IPOPT's iterations in each solve: the free one (cold), then those of the sole-branch
        schedule (:data:`MAX_SCHEDULE_PASSES`; a later pass whose solve with
        :data:`RESCHEDULE_OPTIONS` fails adds the warm solve after it); ``iterations`` is their
        sum.
    """

    problem: GaitProblem
    phases: tuple[Phase, ...]
    success: bool
    status: str
    iterations: int
    solve_s: float
    build_s: float
    objective: float
    objective_terms: dict[str, float]
    references: dict[str, float]
    values: dict[str, FloatArray]
    fitted_sole: dict[str, float] | None = None
    multipliers: tuple[FloatArray, FloatArray] | None = None
    passes: tuple[int, ...] = ()


#: Smallest overhang of a fitted sole beyond the foot's heel and toe, and the margin of its
#: rolling-range end points from them [m].
SOLE_MARGIN_M = 0.005


def sole_bounds(foot: Foot) -> tuple[tuple[str, str, str], FloatArray, FloatArray]:
    """Names and bounds of a fitted sole's parameters [m] (with ``optimise_sole``).

    Two arcs: heel radius [0.02, 0.6], toe radius [0.02, 1.0], contact forward within the foot
    (1 cm inside heel and toe); ellipse: forward semi-axis [0.05, 0.4], vertical [0.01, 0.3],
    centre within the foot likewise. The rolling range must reach the heel and the toe
    (constraints of the problem: e.g. toe radius ≥ toe − contact forward + :data:`SOLE_MARGIN_M`).
    """
    inside = (-foot.heel_m + 0.01, foot.toe_m - 0.01)
    if isinstance(foot.sole, TwoArcSole):
        return (("heel_radius_m", "toe_radius_m", "contact_forward_m"),
                np.array([0.02, 0.02, inside[0]]), np.array([0.6, 1.0, inside[1]]))
    return (("semi_axis_forward_m", "semi_axis_vertical_m", "center_forward_m"),
            np.array([0.05, 0.01, inside[0]]), np.array([0.4, 0.3, inside[1]]))


def fitted_body(body: BodyParameters, values: FloatArray) -> BodyParameters:
    """``body`` with both soles' shape parameters set to ``values`` (:func:`sole_bounds` order)."""
    names = sole_bounds(body.right_leg.foot)[0]
    return with_sole_parameters(body, dict(zip(names, values, strict=True)))


@dataclass
class _PhaseVars:
    """One phase's decision variables (CasADi SX) and grid."""

    name: str
    q: Any
    v: Any
    a: Any
    tau: Any
    lam: dict[str, Any]
    times: FloatArray
    feet: tuple[str, ...]
    h: float
    n: int
    target: WinterTargets


class _Transcription:
    """The NLP of one :class:`GaitProblem`: decision variables, constraints, objective."""

    #: Whether a failed free solve's last iterate, not x₀, starts the sole-branch schedule.
    schedule_from_free = False

    def __init__(self, problem: GaitProblem):
        self.problem = problem
        self.cm: CasadiFullModel = casadi_model(problem.model)
        self.mass = problem.model.total_mass_kg
        self.weight = self.mass * float(problem.model.parameter_vector[-1])
        timing = problem.timing
        n_ds, n_ss = problem.intervals
        half = timing.stride_length_m / 2.0
        #: Each phase's name, start and end [s], intervals and feet on the ground.
        self.phase_specs: tuple[tuple[str, float, float, int, tuple[str, ...]], ...] = (
            ("double", 0.0, timing.double_support_s, n_ds, ("right", "left")),
            ("single", timing.double_support_s, timing.half_period_s, n_ss, ("right",)),
        )
        self.references = {"right": 0.0, "left": -half, "left_landing": half}
        self.phases: list[_PhaseVars] = []
        self._g_function: Any = None
        self.x: list[ca.SX] = []
        self.lbx: list[FloatArray] = []
        self.ubx: list[FloatArray] = []
        self.g: list[ca.SX] = []
        self.lbg: list[FloatArray] = []
        self.ubg: list[FloatArray] = []
        self.layout: list[tuple[str, int, tuple[int, int]]] = []
        self._offset = 0
        self.terms: dict[str, ca.SX] = {}
        self._build()

    # --- helpers -------------------------------------------------------------------------------
    def _var(self, name: str, rows: int, cols: int, lo: FloatArray | float, hi: FloatArray | float) -> ca.SX:
        x = ca.SX.sym(name, rows, cols)
        self.x.append(ca.vec(x))
        for bounds, value in ((self.lbx, lo), (self.ubx, hi)):  # per row (a vector) or one number
            column = np.asarray(value, dtype=float).reshape(-1, 1) if np.ndim(value) else value
            bounds.append(np.broadcast_to(column, (rows, cols)).flatten(order="F"))
        self.layout.append((name, self._offset, (rows, cols)))
        self._offset += rows * cols
        return x

    def _rows(self, expr: ca.SX, lo: float, hi: float) -> None:
        e = ca.vec(expr)
        self.g.append(e)
        self.lbg.append(np.full(e.shape[0], lo))
        self.ubg.append(np.full(e.shape[0], hi))

    def _eq(self, expr: ca.SX) -> None:
        self._rows(expr, 0.0, 0.0)

    def _free(self, expr: ca.SX) -> None:
        self._rows(expr, -np.inf, np.inf)

    def _ge(self, expr: ca.SX, lo: float = 0.0) -> None:
        self._rows(expr, lo, np.inf)

    def branch_schedule(self, x: FloatArray) -> dict[tuple[str, str, int], int]:
        """The branch of every scheduled point at decision vector x: the number of branch
        boundaries below its foot angle."""
        g = np.asarray(self._g_function(x)).ravel()
        return {(ph, side, j): int(np.sum(g[first:first + n] > 0.0))
                for ph, side, j, first, n in self.branch_rows}

    def branch_bounds(self, schedule: dict[tuple[str, str, int], int]) -> tuple[FloatArray, FloatArray]:
        """lbg, ubg with every scheduled point held in its branch."""
        lbg, ubg = np.concatenate(self.lbg), np.concatenate(self.ubg)
        for ph, side, j, first, n in self.branch_rows:
            b = schedule[(ph, side, j)]
            # rows = θ − boundary_i, increasing boundaries: branch b has rows < b ≥ 0, ≥ b ≤ 0.
            lbg[first:first + b] = 0.0
            ubg[first + b:first + n] = 0.0
        return lbg, ubg

    def switched(self, schedule: dict[tuple[str, str, int], int], x: FloatArray, lam_g: FloatArray,
                 left: dict[tuple[str, str, int], set[int]] | None = None) -> dict[tuple[str, str, int], int]:
        """The schedule with every point whose branch boundary holds it (an active row with a
        multiplier pushing across) moved to the neighbouring branch, unless the point has already
        left that branch (``left``: the branches each point was moved out of, updated here).

        A point held from both sides sits on the boundary between two branches, a kink of the
        sole where both one-sided solves give the same point: it stays (moving it back and forth
        would cycle)."""
        g = np.asarray(self._g_function(x)).ravel()
        left = {} if left is None else left
        out = dict(schedule)
        for ph, side, j, first, n in self.branch_rows:
            key, b = (ph, side, j), schedule[(ph, side, j)]
            if b > 0 and abs(g[first + b - 1]) < 1e-7 and lam_g[first + b - 1] < -1e-9:
                out[key] = b - 1
            elif b < n and abs(g[first + b]) < 1e-7 and lam_g[first + b] > 1e-9:
                out[key] = b + 1
            if out[key] in left.get(key, set()):
                out[key] = b
            elif out[key] != b:
                left.setdefault(key, set()).add(b)
        return out

    # --- the problem ---------------------------------------------------------------------------
    def _build(self) -> None:
        q_lo, q_hi, t_max = self._bounds()
        self._functions()
        cost = {f.name: ca.SX(0) for f in fields(Weights)}
        phases = []
        for name, t0, t1, n, feet in self.phase_specs:
            ph = self._phase_variables(name, t0, t1, n, feet, q_lo, q_hi, t_max)
            self._point_rows(ph)
            self._defects(ph)
            self._stance_rows(ph)
            self._phase_cost(ph, cost)
            phases.append(ph)
        self._junction_swing_and_period(*phases)
        self.phases = phases
        self.terms = cost
        self.objective = sum(cost.values(), ca.SX(0))

    def _bounds(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Bounds of q (ranges of motion, hip height, arms ±80°) and |τ| (arms half the legs')."""
        lim = self.problem.limits
        q_lo = np.full(NQ, -np.inf)
        q_hi = np.full(NQ, np.inf)
        q_lo[1], q_hi[1] = HIP_HEIGHT_M
        q_lo[2], q_hi[2] = lim.trunk_rad
        for base in (3, 6):
            for i, (lo, hi) in enumerate((lim.hip_rad, lim.knee_rad, lim.ankle_rad)):
                q_lo[base + i], q_hi[base + i] = lo, hi
        q_lo[9:], q_hi[9:] = -math.radians(80.0), math.radians(80.0)
        t_max = np.full(NU, lim.torque_n_m_per_kg * self.mass)
        t_max[6:] *= 0.5
        return q_lo, q_hi, t_max

    def _functions(self) -> None:
        """Pre-built functions (one SX graph each, called at every point) of the state, the forces
        and the soles' shape parameters (right then left, 3 each: numbers, or with
        ``optimise_sole`` decision variables): the equation of motion per phase (single support
        on the right foot, and on the left for a start's second step), each foot's
        contact position and Jacobian, and its sole-branch boundaries."""
        p, cm, bw = self.problem, self.cm, self.weight
        qs, vs, as_, ts = (ca.SX.sym(n, k) for n, k in (("q", NQ), ("v", NQ), ("a", NQ), ("t", NU)))
        lr, ll = ca.SX.sym("lr", 2), ca.SX.sym("ll", 2)
        sp = ca.SX.sym("sole", 6)
        shapes = {side: replace(cm.soles[side], parameters=(sp[3 * i], sp[3 * i + 1], sp[3 * i + 2]))
                  for i, side in enumerate(SIDES)}
        self.eom = {
            "double": ca.Function("eom2", [qs, vs, as_, ts, lr, ll, sp],
                                  [cm.dynamics_residual(qs, vs, as_, ts, {"right": lr, "left": ll},
                                                        shapes) / bw]),
            "single": ca.Function("eom1", [qs, vs, as_, ts, lr, sp],
                                  [cm.dynamics_residual(qs, vs, as_, ts, {"right": lr}, shapes) / bw]),
            "single_left": ca.Function("eom1_left", [qs, vs, as_, ts, ll, sp],
                                       [cm.dynamics_residual(qs, vs, as_, ts, {"left": ll}, shapes) / bw]),
        }
        self.contact_f = {side: ca.Function(f"contact_{side}", [qs, vs, sp],
                                            list(cm.contact(qs, vs, side, shapes[side]))[:2])
                          for side in SIDES}
        if p.optimise_sole:
            foot = p.model.body.right_leg.foot  # type: ignore[union-attr]
            _, lo, hi = sole_bounds(foot)
            sole = self._var("sole", 3, 1, lo, hi)
            self.sole_args: Any = ca.vertcat(sole, sole)
            # The rolling range reaches the toe and the heel (the arcs', or the ellipse's).
            toe = sole[1] if isinstance(foot.sole, TwoArcSole) else sole[0]
            self._ge(toe - (foot.toe_m - sole[2]), SOLE_MARGIN_M)
            self._ge(sole[0] - (foot.heel_m + sole[2]), SOLE_MARGIN_M)
        else:
            self.sole_args = ca.DM([float(x) for side in SIDES for x in cm.soles[side].parameters])
        # The sole's branch at every point of a foot on the ground (rolling on which arc, or
        # pivoting on which edge): rows θ − boundaries, free or held by a schedule's bounds.
        bounds_f = {side: ca.Function(f"bounds_{side}", [sp], [ca.vertcat(*boundaries(shapes[side]))])
                    for side in SIDES}
        self.branch_boundaries = {side: bounds_f[side](self.sole_args) for side in SIDES}
        self.branch_rows: list[tuple[str, str, int, int, int]] = []  # phase, side, point, first row, count

    def contact(self, side: str, q: Any, v: Any) -> Any:
        """A foot's contact position (2,) and Jacobian (2, 13) at (q, q̇) (:meth:`CasadiFullModel.contact`)."""
        return self.contact_f[side](q, v, self.sole_args)

    def _phase_variables(self, name: str, t0: float, t1: float, n: int, feet: tuple[str, ...],
                         q_lo: FloatArray, q_hi: FloatArray, t_max: FloatArray) -> _PhaseVars:
        """One phase's grid, targets and decision variables (forces in body weights, F_y ≥ 0)."""
        npts = 2 * n + 1
        h = (t1 - t0) / n
        times = t0 + 0.5 * h * np.arange(npts)
        q = self._var(f"{name}.q", NQ, npts, q_lo, q_hi)
        v = self._var(f"{name}.v", NQ, npts, -30.0, 30.0)
        a = self._var(f"{name}.a", NQ, npts, -1000.0, 1000.0)
        tau = self._var(f"{name}.tau", NU, npts, -t_max, t_max)
        lam = {side: self._var(f"{name}.force_{side}", 2, npts, np.array([-np.inf, 0.0]),
                               np.array([np.inf, 5.0])) for side in feet}
        return _PhaseVars(name, q, v, a, tau, lam, times, feet, h, n,
                          winter_targets(self.problem.timing, times, self.problem.trunk))

    def _point_rows(self, ph: _PhaseVars) -> None:
        """At every point: the branch rows of the feet on the ground (not with a fitted sole,
        whose boundaries move with it), the equation of motion, the friction cone."""
        mu = self.problem.limits.friction_coefficient
        for j in range(ph.times.size):
            for side in ph.feet if not self.problem.optimise_sole else ():
                rows = self.cm.foot_angle(ph.q[:, j], side) - self.branch_boundaries[side]
                first = sum(g.shape[0] for g in self.g)
                self._free(rows)
                self.branch_rows.append((ph.name, side, j, first, rows.shape[0]))
            forces = [ph.lam[side][:, j] * self.weight for side in ph.feet]
            self._eq(self.eom[ph.name](ph.q[:, j], ph.v[:, j], ph.a[:, j], ph.tau[:, j], *forces,
                                       self.sole_args))
            for side in ph.feet:
                self._ge(mu * ph.lam[side][1, j] - ph.lam[side][0, j])
                self._ge(mu * ph.lam[side][1, j] + ph.lam[side][0, j])

    def _defects(self, ph: _PhaseVars) -> None:
        """Hermite–Simpson (separated): midpoint interpolation and Simpson quadrature of q and q̇,
        each divided by the step h."""
        q, v, a, h = ph.q, ph.v, ph.a, ph.h
        for k in range(ph.n):
            i0, im, i1 = 2 * k, 2 * k + 1, 2 * k + 2
            self._eq((q[:, im] - 0.5 * (q[:, i0] + q[:, i1]) - h / 8.0 * (v[:, i0] - v[:, i1])) / h)
            self._eq((v[:, im] - 0.5 * (v[:, i0] + v[:, i1]) - h / 8.0 * (a[:, i0] - a[:, i1])) / h)
            self._eq((q[:, i1] - q[:, i0]) / h - (v[:, i0] + 4.0 * v[:, im] + v[:, i1]) / 6.0)
            self._eq((v[:, i1] - v[:, i0]) / h - (a[:, i0] + 4.0 * a[:, im] + a[:, i1]) / 6.0)

    def _stance_rows(self, ph: _PhaseVars, references: dict[str, Any] | None = None,
                     last: bool = True) -> None:
        """The feet on the ground hold their rolling references (position and velocity rows) at
        the nodes after node 0, the last one too unless not ``last`` (``references``: side → x₀
        [m], a number or an expression; default :attr:`references`). Node 0's are implied: double
        support's by the mirrored periodicity (the end's stance and landing rows), single
        support's by the junction (the same state)."""
        refs = self.references if references is None else references
        for j in range(2, ph.times.size if last else ph.times.size - 1, 2):
            for side in ph.feet:
                pos, jac = self.contact(side, ph.q[:, j], ph.v[:, j])
                self._eq(pos - ca.vertcat(refs[side], 0.0))
                self._eq(ca.mtimes(jac, ph.v[:, j]))

    def _phase_cost(self, ph: _PhaseVars, cost: dict[str, Any]) -> None:
        """Add the phase's terms to ``cost``: Simpson's rule over its points of the tracking and
        regularisation terms, as a fraction of the half stride; rates between consecutive points."""
        w, total, mass = self.problem.weights, self.problem.timing.half_period_s, self.mass
        deg2, target, npts = math.radians(2.0), ph.target, ph.times.size
        simpson = np.zeros(npts)
        for k in range(ph.n):
            simpson[2 * k:2 * k + 3] += np.array([1.0, 4.0, 1.0]) * ph.h / 6.0 / total
        q, tau, lam = ph.q, ph.tau, ph.lam
        for j in range(npts):
            cost["angles"] += (w.angles * simpson[j] / 6.0
                               * ca.sumsqr((q[LEG_JOINTS, j] - target.joints[:, j]) / deg2))
            cost["trunk"] += w.trunk * simpson[j] * ((q[2, j] - target.trunk[j]) / deg2) ** 2
            cost["moments"] += w.moments * simpson[j] * ca.sumsqr(
                (tau[:6, j] / mass - target.moments_Nm_per_kg[:, j]) / 0.1) / 6.0
            cost["arms"] += w.arms * simpson[j] * ca.sumsqr(q[9:, j] / math.radians(10.0)) / 4.0
            cost["torque"] += w.torque * simpson[j] * ca.sumsqr(tau[:, j] / mass) / NU
            cost["arm_torque"] += w.arm_torque * simpson[j] * ca.sumsqr(tau[6:, j] / mass / 0.05) / 4.0
            for f, side in enumerate(SIDES):
                got: Any = lam[side][:, j] if side in lam else ca.DM.zeros(2)
                cost["forces"] += (w.forces * simpson[j] / 4.0
                                   * ca.sumsqr((got - target.forces_bw[f, :, j]) / 0.05))
        dt = 0.5 * ph.h
        for j in range(npts - 1):
            cost["acceleration_rate"] += (w.acceleration_rate * dt / total / NQ
                                          * ca.sumsqr((ph.a[:, j + 1] - ph.a[:, j]) / dt / 1e4))
            cost["torque_rate"] += (w.torque_rate * dt / total / NU
                                    * ca.sumsqr((tau[:, j + 1] - tau[:, j]) / dt / (10.0 * mass)))
            for side in ph.feet:
                cost["force_rate"] += (w.force_rate * dt / total / 4.0
                                       * ca.sumsqr((lam[side][:, j + 1] - lam[side][:, j]) / dt / 10.0))

    def _junction_swing_and_period(self, ds: _PhaseVars, ss: _PhaseVars) -> None:
        """The state continuous at left toe off, the left foot leaving unloaded; its swing above
        the ground (the clearance over the middle 60 %) and its landing at the landing reference,
        soft or a heel strike (:meth:`_heel_strike`); the mirrored periodicity (the end, left and
        right exchanged and moved back half a stride, after the landing, is the start)."""
        self._toe_off(ds, ss, "left")
        qss, vss = ss.q, ss.v
        jac = self._swing_rows(ss, "left", self.references["left_landing"])
        if self.problem.heel_strike_m_s > 0.0:
            after = self._heel_strike(ss)
        else:
            self._eq(ca.mtimes(jac, vss[:, -1]))
            after = vss[:, -1]
        shift = np.zeros(NQ)
        shift[0] = self.problem.timing.stride_length_m / 2.0
        end_q = qss[:, -1]
        self._eq(ca.vertcat(*[end_q[int(i)] for i in MIRROR]) - ca.DM(shift) - ds.q[:, 0])
        self._eq(ca.vertcat(*[after[int(i)] for i in MIRROR]) - ds.v[:, 0])

    def _toe_off(self, ds: _PhaseVars, ss: _PhaseVars, leaving: str) -> None:
        """The state continuous from double support ``ds`` into single support ``ss``, the
        ``leaving`` foot unloaded at the toe off."""
        self._eq(ds.q[:, -1] - ss.q[:, 0])
        self._eq(ds.v[:, -1] - ss.v[:, 0])
        self._eq(ds.lam[leaving][1, -1])

    def _swing_rows(self, ss: _PhaseVars, side: str, landing: Any) -> Any:
        """The ``side`` foot's swing over single support ``ss``: above the ground (the clearance
        over the middle 60 %), landing at the reference ``landing`` [m] at the end (None: the
        landing is set otherwise, e.g. by a joined state); its contact Jacobian (2, 13) at the
        landing."""
        qss, vss = ss.q, ss.v
        npts = qss.shape[1]
        for j in range(1, npts - 1):
            pos, _ = self.contact(side, qss[:, j], vss[:, j])
            self._ge(pos[1], self.problem.limits.clearance_m if 0.2 <= j / (npts - 1) <= 0.8 else 0.0)
        pos, jac = self.contact(side, qss[:, -1], vss[:, -1])
        if landing is not None:
            self._eq(pos - ca.vertcat(landing, 0.0))
        return jac

    def _heel_descent(self, ss: _PhaseVars, side: str, strike: bool = True) -> None:
        """The landing ``side`` heel's contact point over the last 15 % of single support ``ss``:
        descending at half the strike speed or more, its horizontal speed at most
        ``heel_approach_m_s`` (no rows when unbounded), at the strike (``strike``; else it is set
        otherwise, e.g. by a joined state) at that speed, sliding at most ``heel_slide_m_s``."""
        speed, slide = self.problem.heel_strike_m_s, self.problem.heel_slide_m_s
        approach = self.problem.heel_approach_m_s
        npts = ss.q.shape[1]
        for j in range(int(0.85 * (npts - 1)), npts if strike else npts - 1):
            _, jac = self.contact(side, ss.q[:, j], ss.v[:, j])
            rate = ca.mtimes(jac, ss.v[:, j])
            if j == npts - 1:
                self._eq(rate[1] + speed)
                self._rows(rate[0], -slide, slide)
            else:
                self._ge(-rate[1], 0.5 * speed)
                if math.isfinite(approach):  # no rows when unbounded: the shipped two-arc NLP unchanged
                    self._rows(rate[0], -approach, approach)

    def _heel_strike(self, ss: _PhaseVars) -> Any:
        """The plastic heel strike at the end of single support (module docstring): the left
        heel's descent, the impact M (q̇⁺ − q̇⁻) = Jᵀ Λ with both feet held after it (J q̇⁺ = 0),
        Λ (4,) [BW·s] pushing inside the friction cone; the post-impact rates q̇⁺ (13,)."""
        mu = self.problem.limits.friction_coefficient
        self._heel_descent(ss, "left")
        q, v = ss.q[:, -1], ss.v[:, -1]
        J = ca.vertcat(self.contact("right", q, v)[1], self.contact("left", q, v)[1])
        after = self._var("heel_strike.v", NQ, 1, -30.0, 30.0)
        impulse = self._var("heel_strike.impulse", 4, 1, np.array([-np.inf, 0.0, -np.inf, 0.0]), np.inf)
        M = self.cm.terms(q, v)[0]
        self._eq((ca.mtimes(M, after - v) - ca.mtimes(J.T, impulse) * self.weight) / self.weight)
        self._eq(ca.mtimes(J, after))
        for k in (0, 2):
            self._ge(mu * impulse[k + 1] - impulse[k])
            self._ge(mu * impulse[k + 1] + impulse[k])
        return after

    # --- solve ---------------------------------------------------------------------------------
    def initial_guess(self) -> FloatArray:
        """Winter's joint angles, the tracked trunk, arms hanging, the base from forward kinematics
        (the right foot on its rolling reference), rates by differences, forces from the plate."""
        model = self.problem.model
        values: dict[str, FloatArray] = {}
        all_times = np.concatenate([ph.times for ph in self.phases])

        def at(t: FloatArray) -> FloatArray:
            out = np.zeros((NQ, t.size))
            target = winter_targets(self.problem.timing, t, self.problem.trunk)
            out[LEG_JOINTS] = target.joints
            out[2] = target.trunk
            for j in range(t.size):
                ankle = model.point_positions(out[:, j])[model.point_names.index("r_ankle")]
                point, H = lowest_sole_point(model, out[:, j], Side.RIGHT)
                out[0, j] = self.references["right"] - (ankle[0] + H)
                out[1, j] = -point[1]
            return out

        # Rates by central differences in time (the guess need not be exact).
        dt = 1e-3
        q_all = at(all_times)
        v_all = (at(all_times + dt) - at(all_times - dt)) / (2 * dt)
        a_all = (at(all_times + dt) - 2 * q_all + at(all_times - dt)) / dt**2
        start = 0
        for ph in self.phases:
            n = ph.times.size
            sl = slice(start, start + n)
            start += n
            values[f"{ph.name}.q"] = q_all[:, sl]
            values[f"{ph.name}.v"] = v_all[:, sl]
            values[f"{ph.name}.a"] = np.clip(a_all[:, sl], -900, 900)
            values[f"{ph.name}.tau"] = np.zeros((NU, n))
            if self.problem.optimise_sole:
                values["sole"] = np.array([float(x) for x in self.cm.soles["right"].parameters])
            for f, side in enumerate(("right", "left")):
                if side in ph.feet:
                    values[f"{ph.name}.force_{side}"] = np.clip(ph.target.forces_bw[f], [[-1], [0]], 5)
        return self.pack(values)

    def pack(self, values: dict[str, FloatArray]) -> FloatArray:
        x = np.zeros(self._offset)
        for name, off, shape in self.layout:
            if name in values:
                value = np.asarray(values[name], dtype=float).reshape(shape)
                x[off:off + shape[0] * shape[1]] = value.flatten(order="F")
        return x

    def unpack(self, x: FloatArray) -> dict[str, FloatArray]:
        return {name: np.asarray(x[off:off + r * c]).reshape((r, c), order="F")
                for name, off, (r, c) in self.layout}


#: IPOPT's options (single-threaded MUMPS; tight tolerances: the defects must reach 1e-8).
IPOPT_OPTIONS: dict[str, Any] = {
    "ipopt.tol": 1e-8, "ipopt.constr_viol_tol": 1e-10, "ipopt.acceptable_iter": 0,
    "ipopt.linear_solver": "mumps", "ipopt.mu_strategy": "adaptive",
    "ipopt.nlp_scaling_method": "gradient-based", "print_time": False}
#: Added for a solve from a previous iterate and its multipliers: IPOPT starts near the central
#: path (bounds and multipliers pushed inward by 1e-6 only) with a small barrier parameter that
#: only decreases (the adaptive strategy recomputes μ from the complementarity at the start,
#: ignoring μ_init). Measured on the warm re-solve at +0.1 m/s, the schedule's first solve:
#: 41 iterations with these (adaptive: 46 whatever μ_init); μ_init 1e-6 with pushes of 1e-9
#: (:data:`RESCHEDULE_OPTIONS`) 39, but from them the speed sequence
#: (scripts/synthesis_speeds.py) failed at 0.8 m/s: these converge at every speed.
WARM_OPTIONS: dict[str, Any] = {
    "ipopt.warm_start_init_point": "yes", "ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-4,
    "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6,
    "ipopt.warm_start_slack_bound_push": 1e-6}
#: For the later solves of the sole-branch schedule (the same problem from the previous solve's
#: solution and multipliers, a few points' branch bounds moved): IPOPT starts closer still to
#: the solution (μ_init 1e-6, pushes of 1e-9). Measured on the warm re-solve at +0.1 m/s: the
#: second solve 7 iterations (with :data:`WARM_OPTIONS` 43).
RESCHEDULE_OPTIONS: dict[str, Any] = {
    **WARM_OPTIONS, "ipopt.mu_init": 1e-6, "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.warm_start_slack_bound_push": 1e-9}
#: The iteration limit of a solve with :data:`RESCHEDULE_OPTIONS`; past it the pass is solved
#: again from the same start with :data:`WARM_OPTIONS` (measured: at 0.8 m/s, warm-started from
#: 1.0 m/s, the second solve does not converge in 1000 iterations with them).
RESCHEDULE_ITERATIONS = 60


class _Solvers:
    """The NLP's IPOPT solvers (cold or warm, an iteration limit), each built once when first
    asked for (a build generates the Hessian's code: seconds); ``build_s`` sums their build
    times [s]."""

    def __init__(self, nlp: dict[str, Any], max_iterations: int, print_level: int):
        self.nlp = nlp
        self.max_iterations = max_iterations
        self.options = {**IPOPT_OPTIONS, "ipopt.print_level": print_level}
        if print_level == 0:
            self.options["ipopt.sb"] = "yes"
        self.built: dict[tuple[str, int], Any] = {}
        self.build_s = 0.0

    def get(self, warm: bool, max_iterations: int | None = None, reschedule: bool = False) -> Any:
        """The solver: cold (IPOPT's options), ``warm`` (:data:`WARM_OPTIONS`) or ``reschedule``
        (:data:`RESCHEDULE_OPTIONS`), with an iteration limit (at most the one given)."""
        limit = self.max_iterations if max_iterations is None else min(max_iterations, self.max_iterations)
        mode = "reschedule" if reschedule else "warm" if warm else "cold"
        key = (mode, limit)
        if key not in self.built:
            start = time.perf_counter()
            extra = {"cold": {}, "warm": WARM_OPTIONS, "reschedule": RESCHEDULE_OPTIONS}[mode]
            self.built[key] = ca.nlpsol("gait", "ipopt", self.nlp, {
                **self.options, "ipopt.max_iter": key[1], **extra})
            self.build_s += time.perf_counter() - start
        return self.built[key]


def _warm_guess(tr: _Transcription, problem: GaitProblem, warm_start: GaitSolution
                ) -> tuple[FloatArray, dict[str, FloatArray]]:
    """x₀ from a previous solution (base x scaled to this stride, rates to this period; what it
    lacks from the cold guess) and its multipliers when the NLP has the same size."""
    values = tr.unpack(tr.initial_guess())
    values.update({k: v for k, v in warm_start.values.items() if k in values and k != "sole"})
    scale = problem.timing.stride_length_m / warm_start.problem.timing.stride_length_m
    tscale = warm_start.problem.timing.half_period_s / problem.timing.half_period_s
    for key in list(values):
        if key.endswith(".q"):
            values[key] = values[key].copy()
            values[key][0] *= scale
        elif key.endswith(".v"):
            values[key] = values[key] * tscale
        elif key.endswith(".a"):
            values[key] = values[key] * tscale**2
    x0 = tr.pack(values)
    m = warm_start.multipliers
    if m is not None and m[0].size == x0.size and m[1].size == sum(g.size for g in tr.lbg):
        return x0, {"lam_x0": m[0], "lam_g0": m[1]}
    return x0, {}


def _solve_schedule(tr: _Transcription, solvers: _Solvers, x0: FloatArray, duals: dict[str, FloatArray],
                    free_first: bool) -> tuple[dict[str, Any], dict[str, Any], list[int]]:
    """IPOPT with every point free to change sole branch (``free_first``, or without branch
    rows); if that fails or is not asked for, on the sole-branch schedule of x₀ (of the free
    solve's last iterate, from there, with ``tr.schedule_from_free``), re-solved
    (warm) with every point a branch boundary holds moved on, until none is or
    :data:`MAX_SCHEDULE_PASSES`. A free solve from the cold guess stops after
    :data:`FREE_PASS_ITERATIONS` (the schedule, or for a fitted sole :func:`solve_gait`'s
    fallback, takes over). The last solution, its stats and each pass's iterations."""
    lbx, ubx = np.concatenate(tr.lbx), np.concatenate(tr.ubx)
    x0 = np.clip(x0, lbx, ubx)
    passes: list[int] = []
    if free_first or not tr.branch_rows:
        limit = FREE_PASS_ITERATIONS if free_first else None
        solver = solvers.get(warm=bool(duals), max_iterations=limit)
        sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=np.concatenate(tr.lbg), ubg=np.concatenate(tr.ubg), **duals)
        stats = solver.stats()
        passes.append(int(stats["iter_count"]))
        if stats["success"] or not tr.branch_rows:
            return sol, stats, passes
        if tr.schedule_from_free:
            x0 = np.clip(np.asarray(sol["x"]).ravel(), lbx, ubx)
    schedule = tr.branch_schedule(x0)
    left: dict[tuple[str, str, int], set[int]] = {}
    for attempt in range(MAX_SCHEDULE_PASSES):
        lbg, ubg = tr.branch_bounds(schedule)
        sol, stats = _schedule_pass(solvers, attempt > 0, passes, x0=x0, lbx=lbx, ubx=ubx, lbg=lbg,
                                    ubg=ubg, **duals)
        x0 = np.asarray(sol["x"]).ravel()
        lam_g = np.asarray(sol["lam_g"]).ravel()
        new = tr.switched(schedule, x0, lam_g, left)
        if not stats["success"] or attempt == MAX_SCHEDULE_PASSES - 1 or new == schedule:
            break
        schedule = new
        duals = {"lam_x0": np.asarray(sol["lam_x"]).ravel(), "lam_g0": lam_g}
    return sol, stats, passes


def _schedule_pass(solvers: _Solvers, reschedule: bool, passes: list[int], **arguments: Any
                   ) -> tuple[dict[str, Any], dict[str, Any]]:
    """One solve of the sole-branch schedule: warm (:data:`WARM_OPTIONS`, or cold without
    multipliers), or after a first solve ``reschedule`` (:data:`RESCHEDULE_OPTIONS`, at most
    :data:`RESCHEDULE_ITERATIONS`) and, if that fails, warm from the same start. Appends each
    IPOPT run's iterations to ``passes``; the solution and its stats."""
    warm = "lam_g0" in arguments
    if reschedule and warm:
        solver = solvers.get(warm=True, max_iterations=RESCHEDULE_ITERATIONS, reschedule=True)
        sol = solver(**arguments)
        stats = solver.stats()
        passes.append(int(stats["iter_count"]))
        if stats["success"]:
            return sol, stats
    solver = solvers.get(warm=warm)
    sol = solver(**arguments)
    stats = solver.stats()
    passes.append(int(stats["iter_count"]))
    return sol, stats


def _phases(tr: _Transcription, values: dict[str, FloatArray]) -> tuple[Phase, ...]:
    """The solution's phases from the decision variables (forces in N)."""
    phases = []
    for ph in tr.phases:
        forces = np.zeros((2, 2, ph.times.size))
        for f, side in enumerate(SIDES):
            if side in ph.feet:
                forces[f] = values[f"{ph.name}.force_{side}"] * tr.weight
        phases.append(Phase(ph.name, ph.times, values[f"{ph.name}.q"], values[f"{ph.name}.v"],
                            values[f"{ph.name}.a"], values[f"{ph.name}.tau"], forces, ph.feet))
    return tuple(phases)


def solve_transcription(tr: _Transcription, guess: Callable[[], tuple[FloatArray, dict[str, FloatArray]]],
                        max_iterations: int, print_level: int,
                        free_first: bool) -> tuple[dict[str, Any], dict[str, Any], list[int], float, float,
                                                   dict[str, float], dict[str, FloatArray]]:
    """Build ``tr``'s NLP and solvers and solve it on the sole-branch schedule
    (:func:`_solve_schedule`) from ``guess()`` (x₀ and its duals, made after the NLP: timed
    with the build). The solution, IPOPT's stats, each pass's iterations, IPOPT's time [s], the
    build's [s], each objective term's value and the decision variables by name."""
    start = time.perf_counter()
    nlp = {"x": ca.vertcat(*tr.x), "f": tr.objective, "g": ca.vertcat(*tr.g)}
    tr._g_function = ca.Function("g", [nlp["x"]], [nlp["g"]])
    solvers = _Solvers(nlp, max_iterations, print_level)
    x0, duals = guess()
    solvers.get(warm=bool(duals))
    setup_s, setup_builds_s = time.perf_counter() - start, solvers.build_s
    t0 = time.perf_counter()
    sol, stats, passes = _solve_schedule(tr, solvers, x0, duals, free_first=free_first)
    later_builds_s = solvers.build_s - setup_builds_s  # the warm solver, built in the schedule
    solve_s = time.perf_counter() - t0 - later_builds_s
    x = np.asarray(sol["x"]).ravel()
    terms = ca.Function("terms", [nlp["x"]], list(tr.terms.values()))(x)
    term_values = {k: float(v) for k, v in zip(tr.terms, terms, strict=True)}
    return sol, stats, passes, solve_s, setup_s + later_builds_s, term_values, tr.unpack(x)


#: Cold starts of :func:`solve_gait`: from the transcription's initial guess, or (a heel strike)
#: from the same problem's soft-touchdown gait (:func:`solve_from_touchdown`).
STARTS = ("guess", "touchdown")
#: The heel-strike solve from the touchdown gait's variables (cold, no multipliers) stops after
#: this many iterations; the warm re-solve from its last iterate finishes. Measured on the two-arc
#: heel strike: unlimited, that solve sits at objective 5.471 for 1000 iterations without
#: converging; stopped at 300 and re-solved warm it converges in 59 more, at 5.453.
TOUCHDOWN_START_ITERATIONS = 300


def solve_gait(problem: GaitProblem, warm_start: GaitSolution | None = None, *,
               max_iterations: int = 1000, print_level: int = 0, start: str = "guess") -> GaitSolution:
    """Solve the gait problem with IPOPT (single-threaded MUMPS).

    Parameters
    ----------
    problem : GaitProblem
    warm_start : GaitSolution, optional
        A previous solution of a problem with the same grid (another speed or sole): its
        decision variables, the base x scaled to this stride and the rates to this period,
        start the solve, with its multipliers when the NLP has the same size (variables it
        lacks, e.g. a sole's shape, start from the cold guess).
    max_iterations : int
        Per solve of the sole-branch schedule.
    print_level : int
        IPOPT's print level (0 silent, 5 its iteration table).
    start : {"guess", "touchdown"}
        Without ``warm_start``: from the transcription's initial guess (Winter's angles), or,
        for a heel strike (``problem.heel_strike_m_s > 0``), from the same problem's
        soft-touchdown gait (:func:`solve_from_touchdown`; the same as "guess" otherwise).

    Returns
    -------
    GaitSolution
        ``success`` False with IPOPT's status when it did not converge (the last iterate).
        ``build_s`` counts the NLP's and its solvers' construction, ``solve_s`` IPOPT alone.

    Raises
    ------
    ParameterError
        ``start`` not one of :data:`STARTS`.
    """
    if start not in STARTS:
        raise ParameterError("start", start, f"one of {', '.join(STARTS)}")
    if start == "touchdown" and warm_start is None and problem.heel_strike_m_s > 0.0:
        return solve_from_touchdown(problem, max_iterations=max_iterations, print_level=print_level)
    tr = _Transcription(problem)

    def guess() -> tuple[FloatArray, dict[str, FloatArray]]:
        if warm_start is not None and warm_start.problem.intervals == problem.intervals:
            return _warm_guess(tr, problem, warm_start)
        return tr.initial_guess(), {}

    sol, stats, passes, solve_s, build_s, term_values, values = solve_transcription(
        tr, guess, max_iterations, print_level, free_first=warm_start is None)
    fitted, original_model = None, problem.model
    if problem.optimise_sole:
        assert problem.model.body is not None
        names = sole_bounds(problem.model.body.right_leg.foot)[0]
        fitted = {n: float(v) for n, v in zip(names, values["sole"].ravel(), strict=True)}
        body = fitted_body(problem.model.body, values["sole"].ravel())
        problem = replace(problem, model=FullModel(body, float(problem.model.parameter_vector[-1])))
    solution = GaitSolution(
        problem, _phases(tr, values), bool(stats["success"]), str(stats["return_status"]), sum(passes),
        solve_s, build_s, float(sol["f"]), term_values, dict(tr.references), values, fitted,
        (np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel()), tuple(passes))
    if solution.success or not (problem.optimise_sole and warm_start is None):
        return solution
    return _fit_from_the_given_sole(replace(problem, model=original_model), solution, max_iterations,
                                    print_level)


def solve_from_touchdown(problem: GaitProblem, *, max_iterations: int = 1000,
                         print_level: int = 0) -> GaitSolution:
    """A heel-strike problem solved from its soft-touchdown gait: the problem with
    ``heel_strike_m_s = 0`` solved cold, then the heel strike from that gait's variables (no
    multipliers: its landing constraints differ) for at most
    :data:`TOUCHDOWN_START_ITERATIONS`, then warm from that last iterate.

    The cold guess is Winter's angles with the base from forward kinematics, far from a gait
    whose heel lands at a set speed, and on the two-arc sole IPOPT takes it into a poorer local
    minimum. Measured at Winter's speed (``heel_strike_problem``;
    ``scripts/heel_strike_starts.py``): on the two arcs, from the guess objective 13.36 (164
    iterations, 13 s), hip/knee/ankle 5.47/6.01/4.50° from Winter's; from the touchdown gait 5.45
    (131 + 300 + 59 iterations, 30 s), 2.88/3.16/2.62°. On the ellipse both reach 9.37 (692
    iterations from the guess; 114 + 115 + 30, half the time).
    Times and iterations are those of all solves. If the touchdown gait does not converge, the
    heel strike is solved from the guess after it.
    """
    touchdown = solve_gait(replace(problem, heel_strike_m_s=0.0, heel_approach_m_s=math.inf),
                           max_iterations=max_iterations, print_level=print_level)
    if not touchdown.success:
        runs = [touchdown, solve_gait(problem, max_iterations=max_iterations, print_level=print_level)]
    else:
        first = solve_gait(problem, replace(touchdown, multipliers=None),
                           max_iterations=min(max_iterations, TOUCHDOWN_START_ITERATIONS),
                           print_level=print_level)
        runs = [touchdown, first]
        if not first.success:
            runs.append(solve_gait(problem, first, max_iterations=max_iterations, print_level=print_level))
    last = runs[-1]
    return replace(last, iterations=sum(r.iterations for r in runs), solve_s=sum(r.solve_s for r in runs),
                   build_s=sum(r.build_s for r in runs), passes=tuple(n for r in runs for n in r.passes))


def _fit_from_the_given_sole(problem: GaitProblem, failed: GaitSolution, max_iterations: int,
                             print_level: int) -> GaitSolution:
    """A fitted sole's solve from the cold guess failed: solve with the given sole, then fit the
    sole from that solution (with moment tracking off the direct fit stops at 1000 iterations;
    from the given sole's gait it converges in 124). Times and iterations are
    those of all three solves; the failed one's result if the given sole's fails too."""
    given = solve_gait(replace(problem, optimise_sole=False), max_iterations=max_iterations,
                       print_level=print_level)
    if not given.success:
        return failed
    fitted = solve_gait(problem, given, max_iterations=max_iterations, print_level=print_level)
    runs = (failed, given, fitted)
    return replace(fitted, iterations=sum(r.iterations for r in runs), solve_s=sum(r.solve_s for r in runs),
                   build_s=sum(r.build_s for r in runs), passes=tuple(n for r in runs for n in r.passes))


def default_problem(speed_m_s: float | None = None, model: FullModel | None = None) -> GaitProblem:
    """The default problem: Winter's subject, his speed (or ``speed_m_s``), the two-arc sole."""
    from sagittal.params.presets import winter_subject

    return GaitProblem(model or FullModel(winter_subject(), GRAVITY_M_S2), gait_timing(speed_m_s))


def heel_strike_problem(sole: str = "two_arc") -> GaitProblem:
    """The problem of a shipped heel-strike gait: :func:`default_problem` on both feet's ``sole``
    (:func:`~sagittal.synthesis.soles.with_sole`), landing at
    :data:`~sagittal.synthesis.gait_folder.HEEL_STRIKE_M_S`; on the ellipse the heel's approach
    bounded at :data:`~sagittal.synthesis.gait_folder.ELLIPSE_HEEL_APPROACH_M_S`
    (``GaitProblem.heel_approach_m_s``, measured there), on the two arcs not."""
    from sagittal.params.presets import winter_subject
    from sagittal.synthesis.gait_folder import ELLIPSE_HEEL_APPROACH_M_S, HEEL_STRIKE_M_S
    from sagittal.synthesis.soles import with_sole

    model = FullModel(with_sole(winter_subject(), sole), GRAVITY_M_S2)
    approach = ELLIPSE_HEEL_APPROACH_M_S if sole == "ellipse" else math.inf
    return replace(default_problem(model=model), heel_strike_m_s=HEEL_STRIKE_M_S, heel_approach_m_s=approach)
