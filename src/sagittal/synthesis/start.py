"""The paper's start on rolling feet: from standing at rest into the periodic heel-strike gait.

The paper starts its walk "with zero initial conditions (zero angles, which means the standing
anatomical position, and zero angular velocities)". :func:`solve_start` synthesises that start
on the same soles, dynamics and contacts as the periodic gait (:mod:`sagittal.synthesis.problem`,
whose transcription it extends: Hermite–Simpson collocation, rolling contacts, the sole-branch
schedule, the plastic heel strike), as one transient of four phases on the start's own clock
(t = 0 standing):

1. **standing** (``standing_s``): both feet side by side on their soles at the same rolling
   reference x₀ = 0. At t = 0 the body is at rest (q̇ = 0) and in equilibrium (q̈ = 0): the
   anatomical position as near as the soles allow — trunk upright, arms hanging, both legs alike,
   the feet flat (on the arcs' junction, the contact under the ankle: ``contact_forward_m``),
   the knees bent by ``knee_bend_rad`` and the hips and ankles as the equilibrium (the centre of
   mass over the contacts) sets them (the pose term weighs them against zero, where a looser
   standing would let them move). Straight knees make the two-footed stance a singular closed
   chain (the legs' vertical rows vanish: the load split between them is set by nothing), as
   :func:`~sagittal.inverse.gait_initiation.standing_pose` says for flat feet; the default
   10° is the flat start's. While standing, both feet stay within ``standing_tilt_rad`` of flat
   and the left foot's load never rises: it leaves unloaded at the phase's end (optionally the
   contacts kept apart and the centre of pressure off both: :class:`StartProblem`'s notes). A
   rolling sole's centre of pressure is its contact point, so the body starts to fall forward by
   the feet rocking back onto their heels; unbounded, the solve rocks them 31° toe-up and hands
   the weight from one foot to the other and back (the walk on that plan falls at 1.9 s, its left
   foot lifting early); at 6° and a monotone unloading over 1.2 s the walk from it completes undisturbed
   (tests/sim/test_walk.py).
2. **first step** (``first_step_s``): single support on the right foot; the left swings and
   lands ``first_step_m`` ahead (a decision variable within its bounds) in the periodic gait's
   plastic heel strike (:meth:`~sagittal.synthesis.problem._Transcription._heel_strike`: the heel
   coming down at ``heel_strike_m_s``, both feet held after it, the impulses pushing inside the
   friction cone).
3. **second double support** (the gait's duration): left leading, right trailing at x₀ = 0; the
   right foot leaves unloaded at its end.
4. **second step** (the gait's single support): on the left foot, the right swinging; the phase
   ends on the periodic gait's own state just before its right heel strike (the mirror of its
   half stride's last point, moved forward to the left foot's footprint): from there the walk
   is the gait, whose strike the gait's impact model makes.

Every point has the periodic problem's conditions: the equation of motion, F_y ≥ 0 and the
friction cone, the contact point on its sole (the sole-branch rows), the swing foot above the
ground (the clearance in mid swing), the ranges of motion and the torque limits
(:class:`~sagittal.synthesis.problem.Limits`). The objective (:class:`StartWeights`), a time
average over the start: torques and their rates, the trunk against upright, the arms against
hanging, the forces' rates, plus the standing pose's hips and ankles against zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import casadi as ca
import numpy as np

from sagittal.conventions import FloatArray, Side
from sagittal.errors import ParameterError
from sagittal.model.contact import lowest_sole_point
from sagittal.model.planar import FullModel
from sagittal.synthesis.gait_folder import SynthesizedGait, heel_strike_gait
from sagittal.synthesis.problem import (
    NQ,
    NU,
    GaitProblem,
    Limits,
    Phase,
    _PhaseVars,
    _Transcription,
    heel_strike_problem,
    solve_transcription,
)
from sagittal.synthesis.start_folder import StartGait
from sagittal.synthesis.symmetry import MIRROR

__all__ = ["START_PHASES", "StartProblem", "StartSolution", "StartWeights", "default_start_problem",
           "joined_state", "shipped_solution", "solve_start"]

#: The start's phases: name, the equation of motion's kind, the feet on the ground.
START_PHASES = (("standing", "double", ("right", "left")), ("first_step", "single", ("right",)),
                ("second_double", "double", ("right", "left")), ("second_step", "single_left", ("left",)))
#: Leg joints of the right and left leg in q (hip, knee, ankle).
_RIGHT_LEG, _LEFT_LEG = slice(3, 6), slice(6, 9)


@dataclass(frozen=True)
class StartWeights:
    """Objective weights of the start (dimensionless; each multiplies a squared error over its
    scale, averaged over the start's duration).

    Attributes
    ----------
    torque : float
        Joint torques, per (1 N·m/kg)².
    torque_rate : float
        Torque rates, per (10 N·m/kg/s)².
    trunk : float
        Trunk angle against upright, per (2°)².
    arms : float
        Shoulder and elbow angles against hanging, per (10°)².
    force_rate : float
        Contact-force rates, per (10 BW/s)² (a hundred times the periodic gait's: while standing,
        the load split between two feet on one footprint is otherwise nearly free).
    pose : float
        At t = 0, the hips and ankles against zero, per (2°)² (not averaged: one point).
    """

    torque: float = 1.0
    torque_rate: float = 0.1
    trunk: float = 1.0
    arms: float = 0.1
    force_rate: float = 0.1
    pose: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not (isinstance(value, int | float) and math.isfinite(value)
                                               and 0.0 <= value <= 1e6):
                raise ParameterError(f"weights.{f.name}", value, "a number in [0, 1e6]")


@dataclass(frozen=True)
class StartProblem:
    """The start's settings (module docstring).

    Attributes
    ----------
    gait_problem : GaitProblem
        The periodic gait's problem: its model, limits and heel strike (speed > 0).
    gait : SynthesizedGait
        The periodic gait the start joins (solved from ``gait_problem``).
    standing_s, first_step_s : float
        Durations of the standing double support and of the first step's single support [s].
    intervals : (int, int, int, int)
        Collocation intervals of the four phases.
    knee_bend_rad : float
        The standing knees' flexion [rad] (> 0: bent).
    standing_tilt_rad : float
        While standing, the bound on either foot's angle from flat [rad].
    stance_tilt_rad : float, optional
        While standing, a tighter bound on the right foot's angle [rad] (None:
        ``standing_tilt_rad``): the first step, on that foot, has to roll back what it tilted.
    standing_spread_m : float
        While standing, the least distance the left foot's contact point keeps ahead of the
        right's [m], ramped from 0 at t = 0 (flat feet: one point) over ``spread_s``; 0: no rows.
        The right foot rolls back onto its heel arc, the left forward onto its toe arc (its heel
        rising, as a human's swing heel does before its toe off). See :class:`StartProblem`'s
        notes for why.
    standing_margin_m : float
        From ``spread_s`` until ``unload_s`` before the standing phase's end, the least distance
        of the centre of pressure from either contact point [m] (0: no rows); in the last
        ``unload_s`` the left foot unloads.
    spread_s, unload_s : float
        The spread's ramp and the left foot's unloading at the end of standing [s].
    first_step_m : (float, float)
        Bounds of the first step's length, the left foot's footprint ahead of the right [m].
    weights : StartWeights

    Notes
    -----
    Two rolling contacts carry four force components, of which the motion sets three (the net
    force and moment); the fourth, free, is the horizontal squeeze. So the vertical split follows
    the centre of pressure: F_yL / F_y = (CoP − x_R) / (x_L − x_R). Any joint torque error δτ
    changes the body's angular momentum rate and moves the centre of pressure by about
    δτ / (m g). Measured on the shipped start under the paper's scenario: 0.1° of angle noise
    drives the stance hip's corrections by ±5 N·m, ±9 mm of centre of pressure, while the
    shipped plan's contacts (6° of tilt) lie 0–13 mm apart (0.7–0.9 s: the same point), so the
    split flips and a foot leaves 0.19 s into the standing phase. ``standing_spread_m`` and
    ``standing_margin_m`` keep the contacts apart and the centre of pressure away from both;
    the README has the walks measured on such plans.
    """

    gait_problem: GaitProblem
    gait: SynthesizedGait
    standing_s: float = 1.2
    first_step_s: float = 0.5
    intervals: tuple[int, int, int, int] = (24, 20, 6, 24)
    knee_bend_rad: float = math.radians(10.0)
    standing_tilt_rad: float = math.radians(6.0)
    stance_tilt_rad: float | None = None
    standing_spread_m: float = 0.0
    standing_margin_m: float = 0.0
    spread_s: float = 0.3
    unload_s: float = 0.3
    first_step_m: tuple[float, float] = (0.2, 0.707)
    weights: StartWeights = field(default_factory=StartWeights)

    def __post_init__(self) -> None:
        for name, lo, hi in (("standing_s", 0.1, 5.0), ("first_step_s", 0.2, 2.0),
                             ("knee_bend_rad", math.radians(1.0), math.radians(60.0)),
                             ("standing_tilt_rad", math.radians(0.5), math.radians(45.0)),
                             ("standing_spread_m", 0.0, 0.3), ("standing_margin_m", 0.0, 0.1),
                             ("spread_s", 0.01, 5.0), ("unload_s", 0.0, 5.0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not (isinstance(value, int | float) and math.isfinite(value)
                                               and lo <= value <= hi):
                raise ParameterError(name, value, f"a number in [{lo:g}, {hi:g}]")
        if len(self.intervals) != 4 or any(isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 400
                                           for n in self.intervals):
            raise ParameterError("intervals", self.intervals, "four whole numbers of intervals in [2, 400]")
        lo, hi = self.first_step_m
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi <= self.gait.stride_length_m):
            raise ParameterError("first_step_m", self.first_step_m,
                                 f"bounds 0 < low < high ≤ the stride ({self.gait.stride_length_m:g} m)")
        stance = self.stance_tilt_rad
        if stance is not None and (isinstance(stance, bool) or not isinstance(stance, int | float)
                                   or not math.radians(0.5) <= stance <= self.standing_tilt_rad):
            raise ParameterError("stance_tilt_rad", stance,
                                 f"None or in [{math.radians(0.5):.4g}, {self.standing_tilt_rad:g}] rad")
        if self.spread_s + self.unload_s > self.standing_s:
            raise ParameterError("spread_s", self.spread_s,
                                 f"spread_s + unload_s ≤ standing_s ({self.standing_s:g} s)")
        if not self.gait_problem.heel_strike_m_s > 0.0:
            raise ParameterError("gait_problem.heel_strike_m_s", self.gait_problem.heel_strike_m_s,
                                 "> 0: the start joins a gait with a plastic heel strike")

    @property
    def model(self) -> FullModel:
        return self.gait_problem.model

    @property
    def limits(self) -> Limits:
        return self.gait_problem.limits

    @property
    def durations_s(self) -> tuple[float, float, float, float]:
        """The four phases' durations [s]: the last two the gait's double and single support."""
        double = float(self.gait.metadata["gait"]["double_support_s"])
        return (self.standing_s, self.first_step_s, double, 0.5 * self.gait.period_s - double)

    @property
    def duration_s(self) -> float:
        """From standing to the joined heel strike [s]."""
        return float(sum(self.durations_s))


def default_start_problem() -> StartProblem:
    """The shipped start's problem: the shipped heel-strike gait's problem and gait."""
    return StartProblem(heel_strike_problem("two_arc"), heel_strike_gait())


@dataclass(frozen=True)
class StartSolution:
    """A solved (or last-iterate) start.

    Attributes
    ----------
    problem : StartProblem
    phases : tuple of Phase
        :data:`START_PHASES`, each with its feet's rolling references.
    success : bool
    status : str
        IPOPT's return status.
    iterations : int
    solve_s, build_s : float
        IPOPT's wall time and the NLP's construction [s].
    objective : float
    objective_terms : dict of str to float
    first_step_m : float
        The first step's length [m] (the left footprint's x₀).
    impulse : ndarray, shape (4,)
        The first heel strike's impulses on the right and the left foot (Λ_x, Λ_y each) [N·s].
    references : dict of str to float
        The standing feet's rolling references [m] (0, 0).
    values : dict of str to ndarray
        The NLP's decision variables by name.
    passes : tuple of int
        IPOPT's iterations in each solve of the sole-branch schedule.
    """

    problem: StartProblem
    phases: tuple[Phase, ...]
    success: bool
    status: str
    iterations: int
    solve_s: float
    build_s: float
    objective: float
    objective_terms: dict[str, float]
    first_step_m: float
    impulse: FloatArray
    references: dict[str, float]
    values: dict[str, FloatArray]
    passes: tuple[int, ...] = ()


def joined_state(gait: SynthesizedGait, footprint_m: float) -> tuple[FloatArray, FloatArray]:
    """(q, q̇) (13,) of ``gait`` just before its right heel strike, its left foot's rolling
    reference at ``footprint_m`` [m]: the mirror of its half stride's last point (the left heel
    strike, right foot at 0) moved forward."""
    q = gait.q[MIRROR, -1].copy()
    q[0] += footprint_m
    return q, gait.v[MIRROR, -1].copy()


class _StartTranscription(_Transcription):
    """The start's NLP (module docstring): the periodic problem's transcription with the start's
    phases, junctions and objective."""

    #: The free solve from the cold guess (the standing pose blended into the gait) gets near a
    #: solution without converging (measured: 300 iterations): the schedule starts from there.
    schedule_from_free = True

    def __init__(self, start: StartProblem):
        self.start = start
        super().__init__(start.gait_problem)

    def _build(self) -> None:
        q_lo, q_hi, t_max = self._bounds()
        self._functions()
        for name, kind, _ in START_PHASES:  # the phases' equations of motion by their names
            self.eom[name] = self.eom[kind]
        ends = np.cumsum((0.0, *self.start.durations_s))
        self.phase_specs = tuple((name, float(ends[i]), float(ends[i + 1]), self.start.intervals[i], feet)
                                 for i, (name, _, feet) in enumerate(START_PHASES))
        self.references = {"right": 0.0, "left": 0.0}
        step = self._var("first_step_m", 1, 1, *self.start.first_step_m)
        self.phase_references: dict[str, dict[str, Any]] = {
            "standing": {"right": 0.0, "left": 0.0}, "first_step": {"right": 0.0},
            "second_double": {"right": 0.0, "left": step}, "second_step": {"left": step}}
        cost = {f.name: ca.SX(0) for f in fields(StartWeights)}
        phases = []
        for name, t0, t1, n, feet in self.phase_specs:
            ph = self._phase_variables(name, t0, t1, n, feet, q_lo, q_hi, t_max)
            self._point_rows(ph)
            self._defects(ph)
            # The last node's contact rows are the joined gait's state's own.
            self._stance_rows(ph, self.phase_references[name], last=name != "second_step")
            self._start_cost(ph, cost)
            phases.append(ph)
        self.phases = phases
        self._standing(phases[0], cost)
        self._steps(phases, step)
        self.terms = cost
        self.objective = sum(cost.values(), ca.SX(0))

    def _standing(self, ph: _PhaseVars, cost: dict[str, Any]) -> None:
        """At t = 0: at rest and in equilibrium, trunk upright, arms hanging, the legs alike with
        the knees bent by ``knee_bend_rad``, the right foot on its reference (the left's is then
        implied); the pose term on the hips and ankles. At every point: both feet within
        ``standing_tilt_rad`` of flat (the right within ``stance_tilt_rad`` if set), the left foot's
        normal force not rising."""
        q = ph.q[:, 0]
        self._eq(ph.v[:, 0])
        self._eq(ph.a[:, 0])
        self._eq(q[2])
        self._eq(q[9:])
        self._eq(q[_RIGHT_LEG] - q[_LEFT_LEG])
        self._eq(q[4] + self.start.knee_bend_rad)
        self._eq(self.cm.foot_angle(q, "right"))
        pos, _ = self.contact("right", q, ph.v[:, 0])
        self._eq(pos)
        deg2 = math.radians(2.0)
        cost["pose"] += self.start.weights.pose * ((q[3] / deg2) ** 2 + (q[5] / deg2) ** 2) / 2.0
        both = self.start.standing_tilt_rad
        right = both if self.start.stance_tilt_rad is None else self.start.stance_tilt_rad
        for j in range(ph.times.size):
            for side, tilt in (("right", right), ("left", both)):
                self._rows(self.cm.foot_angle(ph.q[:, j], side), -tilt, tilt)
        for j in range(ph.times.size - 1):
            self._ge(ph.lam["left"][1, j] - ph.lam["left"][1, j + 1])
        self._standing_support(ph)

    def _standing_support(self, ph: _PhaseVars) -> None:
        """While standing (:class:`StartProblem`'s notes): the left foot's contact point at least
        ``standing_spread_m`` ahead of the right's (ramped over ``spread_s``), and between
        ``spread_s`` and ``unload_s`` before the end the centre of pressure at least
        ``standing_margin_m`` from either contact point: F_y,side (x_L − x_R) ≥ margin F_y."""
        start = self.start
        spread, margin = start.standing_spread_m, start.standing_margin_m
        first = sum(g.shape[0] for g in self.g)
        for j in range(1, ph.times.size):
            t = float(ph.times[j])
            q, v = ph.q[:, j], ph.v[:, j]
            apart = self.cm.contact(q, v, "left")[3] - self.cm.contact(q, v, "right")[3]
            if spread > 0.0:
                self._ge(apart, spread * min(1.0, t / start.spread_s))
            if margin > 0.0 and start.spread_s <= t <= start.standing_s - start.unload_s:
                left, right = ph.lam["left"][1, j], ph.lam["right"][1, j]
                for side in (left, right):
                    self._ge(side * apart - margin * (left + right))
        #: The rows of the spread and the margin in g (the spread's first at each point).
        self.support_rows = slice(first, sum(g.shape[0] for g in self.g))

    def _steps(self, phases: list[_PhaseVars], step: Any) -> None:
        """The junctions: the left foot's lift-off, its swing and heel strike ``step`` ahead, the
        right foot's lift-off and swing, and the joined gait's state at the end."""
        standing, first, double, second = phases
        self._toe_off(standing, first, "left")
        self._swing_rows(first, "left", step)
        after = self._heel_strike(first)
        self._eq(first.q[:, -1] - double.q[:, 0])
        self._eq(after - double.v[:, 0])
        self._toe_off(double, second, "right")
        self._swing_rows(second, "right", None)
        self._heel_descent(second, "right", strike=False)
        q, v = joined_state(self.start.gait, 0.0)
        shift = np.zeros(NQ)
        shift[0] = 1.0
        self._eq(second.q[:, -1] - ca.DM(q) - ca.DM(shift) * step)
        self._eq(second.v[:, -1] - ca.DM(v))

    def _start_cost(self, ph: _PhaseVars, cost: dict[str, Any]) -> None:
        """Add the phase's terms to ``cost``: Simpson's rule over its points as a fraction of the
        start's duration; the rates between consecutive points."""
        w, mass, total = self.start.weights, self.mass, self.start.duration_s
        simpson = np.zeros(ph.times.size)
        for k in range(ph.n):
            simpson[2 * k:2 * k + 3] += np.array([1.0, 4.0, 1.0]) * ph.h / 6.0 / total
        q, tau = ph.q, ph.tau
        for j in range(ph.times.size):
            cost["torque"] += w.torque * simpson[j] * ca.sumsqr(tau[:, j] / mass) / NU
            cost["trunk"] += w.trunk * simpson[j] * (q[2, j] / math.radians(2.0)) ** 2
            cost["arms"] += w.arms * simpson[j] * ca.sumsqr(q[9:, j] / math.radians(10.0)) / 4.0
        dt = 0.5 * ph.h
        for j in range(ph.times.size - 1):
            cost["torque_rate"] += (w.torque_rate * dt / total / NU
                                    * ca.sumsqr((tau[:, j + 1] - tau[:, j]) / dt / (10.0 * mass)))
            for side in ph.feet:
                cost["force_rate"] += (w.force_rate * dt / total / 4.0
                                       * ca.sumsqr((ph.lam[side][:, j + 1] - ph.lam[side][:, j]) / dt / 10.0))

    def initial_guess(self) -> FloatArray:
        """The standing pose blended (smoothstep) into the gait's left heel strike over the first
        step, the right foot on its reference; then the gait's second half (left leading) moved
        to the first step's footprint (the bounds' middle); rates by differences; the weight
        shared by the feet on the ground."""
        from sagittal.inverse.gait_initiation import standing_pose

        model, gait, start = self.problem.model, self.start.gait, self.start
        assert model.body is not None
        step = 0.5 * sum(start.first_step_m)
        strike = start.standing_s + start.first_step_s
        stand, target = standing_pose(model.body, 0.0, start.knee_bend_rad), gait.q[:, -1]

        def at(t: float) -> FloatArray:
            if t > strike:
                q = gait.motion(0.5 * gait.period_s + t - strike)[0]
                q[0] += step - 0.5 * gait.stride_length_m
                return q
            s = min(max(t / strike, 0.0), 1.0)
            q = stand + (3 * s**2 - 2 * s**3) * (target - stand)
            ankle = model.point_positions(q)[model.point_names.index("r_ankle")]
            point, H = lowest_sole_point(model, q, Side.RIGHT)
            q[0] -= ankle[0] + H
            q[1] -= point[1]
            return q

        values: dict[str, FloatArray] = {"first_step_m": np.array([[step]])}
        dt = 1e-3
        for ph in self.phases:
            times = [float(t) for t in ph.times]
            q = np.column_stack([at(t) for t in times])
            ahead, behind = (np.column_stack([at(t + d) for t in times]) for d in (dt, -dt))
            values[f"{ph.name}.q"] = q
            values[f"{ph.name}.v"] = (ahead - behind) / (2 * dt)
            values[f"{ph.name}.a"] = np.clip((ahead - 2 * q + behind) / dt**2, -900, 900)
            for side in ph.feet:
                values[f"{ph.name}.force_{side}"] = np.tile([[0.0], [1.0 / len(ph.feet)]], (1, ph.times.size))
        values["heel_strike.v"] = values["second_double.v"][:, :1]
        return self.pack(values)

    def guess_from(self, start: StartGait) -> FloatArray:
        """x₀ from a stored start on the same phases and intervals (:func:`solve_start`)."""
        values = self.unpack(self.initial_guess())
        values.update(_stored_values(self, start))
        return self.pack(values)


def _stored_values(tr: _StartTranscription, start: StartGait) -> dict[str, FloatArray]:
    """``start``'s points as ``tr``'s decision variables (forces in body weights)."""
    values: dict[str, FloatArray] = {}
    for ph in tr.phases:
        rows = np.flatnonzero(np.asarray(start.phase) == ph.name)
        if rows.size != ph.times.size:
            raise ParameterError("warm_start", f"{rows.size} points in {ph.name}",
                                 f"{ph.times.size}: the problem's intervals")
        for key, points in (("q", start.q), ("v", start.v), ("a", start.a), ("tau", start.tau)):
            values[f"{ph.name}.{key}"] = points[:, rows]
        for f, side in enumerate(("right", "left")):
            if side in ph.feet:
                values[f"{ph.name}.force_{side}"] = start.forces[f][:, rows] / tr.weight
    meta = start.metadata["start"]
    values["first_step_m"] = np.array([[float(meta["first_step_m"])]])
    impulse = np.asarray(meta["first_heel_strike_impulse_N_s"], dtype=float).reshape(4, 1)
    values["heel_strike.impulse"] = impulse / tr.weight
    values["heel_strike.v"] = values["second_double.v"][:, :1]
    return values


def solve_start(problem: StartProblem | None = None, *, max_iterations: int = 1000,
                print_level: int = 0, warm_start: StartGait | None = None) -> StartSolution:
    """Solve the start (module docstring) with IPOPT from :meth:`_StartTranscription.initial_guess`
    or from a stored start.

    Parameters
    ----------
    problem : StartProblem, optional
        Default :func:`default_start_problem`.
    warm_start : StartGait, optional
        A start on the same phases and intervals (e.g. the shipped one,
        :func:`~sagittal.synthesis.start_folder.rolling_start`) to start from instead of the
        cold guess: its points, forces, first step and heel strike.
    max_iterations : int
        Per solve of the sole-branch schedule.
    print_level : int
        IPOPT's print level (0 silent).

    Returns
    -------
    StartSolution
        ``success`` False with IPOPT's status when it did not converge (the last iterate).
    """
    problem = problem or default_start_problem()
    tr = _StartTranscription(problem)
    guess = tr.initial_guess if warm_start is None else (lambda: tr.guess_from(warm_start))
    sol, stats, passes, solve_s, build_s, terms, values = solve_transcription(
        tr, lambda: (guess(), {}), max_iterations, print_level, free_first=True)
    step = float(values["first_step_m"].ravel()[0])
    phases = []
    for ph in tr.phases:
        forces = np.zeros((2, 2, ph.times.size))
        for f, side in enumerate(("right", "left")):
            if side in ph.feet:
                forces[f] = values[f"{ph.name}.force_{side}"] * tr.weight
        refs = {side: (step if side == "left" and ph.name.startswith("second") else 0.0) for side in ph.feet}
        phases.append(Phase(ph.name, ph.times, values[f"{ph.name}.q"], values[f"{ph.name}.v"],
                            values[f"{ph.name}.a"], values[f"{ph.name}.tau"], forces, ph.feet, refs))
    return StartSolution(problem, tuple(phases), bool(stats["success"]), str(stats["return_status"]),
                         sum(passes), solve_s, build_s, float(sol["f"]), terms, step,
                         values["heel_strike.impulse"].ravel() * tr.weight, dict(tr.references), values,
                         tuple(passes))


def shipped_solution(start: StartGait, problem: StartProblem | None = None) -> StartSolution:
    """A start read back from its folder (:func:`~sagittal.synthesis.start_folder.load_start`) as a
    :class:`StartSolution` of ``problem`` (default :func:`default_start_problem`), its phases
    split at the stored points, for :func:`~sagittal.synthesis.checks.consistency`."""
    problem = problem or default_start_problem()
    phases = []
    for spec in start.metadata["phases"]:
        rows = [j for j, name in enumerate(start.phase) if name == spec["name"]]
        pick = np.array(rows)
        phases.append(Phase(spec["name"], start.time_s[pick], start.q[:, pick], start.v[:, pick],
                            start.a[:, pick], start.tau[:, pick], start.forces[:, :, pick],
                            tuple(spec["feet"]), {k: float(v) for k, v in spec["reference_x_m"].items()}))
    meta = start.metadata["start"]
    solver = start.metadata["solver"]
    return StartSolution(problem, tuple(phases), bool(solver["success"]), str(solver["status"]),
                         int(solver["iterations"]), float(solver["solve_s"]), 0.0, math.nan, {},
                         float(meta["first_step_m"]), np.asarray(meta["first_heel_strike_impulse_N_s"]),
                         {"right": 0.0, "left": 0.0}, {})
