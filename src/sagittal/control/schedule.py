"""The gain schedule (paper eqs. 26–28): gains on the nominal joint angles, per support phase.

Scheduling variable (eq. 27). The vector v_s of the nominal joint angles of the scheduled joints
(ankle, knee, hip of one leg in the per-leg form; every actuated joint in the whole-system form):
:attr:`~sagittal.control.error_dynamics.ErrorDynamics.scheduling`.

Grid. The gains are designed (:func:`~sagittal.control.gain_design.design_lqr`) at N points of
the nominal trajectory (:func:`design_schedule`); the grid's scheduling coordinates are the
nominal angles there, and each point also keeps its gait phase (e.g. the cycle fraction).

Interpolation. Along a gait the scheduling points lie on a one-dimensional curve in angle space
(closed over a whole cycle, an open arc over one support phase), not on a tensor grid, so
multilinear interpolation does not apply and scattered-data interpolation would mix gains from
distant parts of the cycle that happen to be near in angle space. The schedule is therefore the
polyline through the grid points in gait order: a query v is projected onto the nearest segment
[v_i, v_{i+1}] (the nearest point of the polyline, in the Euclidean norm on radians; ties go to
the earlier segment) at fraction s ∈ [0, 1], and ``K = (1 − s) K_i + s K_{i+1}``: linear in the
curve parameter, exact at the grid points (s = 0 there), and a constant table gives that constant
everywhere. :meth:`GainSchedule.lookup_phase` does the same by gait phase instead of by angles.

Outside the grid (a defined behaviour). The gains are never extrapolated: the query is clamped to
the nearest point of the polyline. The lookup's ``outside`` flag is set when (a) the curve is open
and the query projects beyond its first or last point, or (b) the query is farther than
``max_distance_rad`` (default 0.1 rad) from the curve. By phase, an open schedule clamps to its
first or last point (flagged), a closed one wraps with its period.

Support phases. :class:`SupportSchedules` holds one schedule for single support and one for
double support (the paper's two controller configurations), keyed by ``"single"`` and
``"double"``; the nominal motion's phase labels (``"right_support"``, ``"left_support"``,
``"double_support"``) map onto them.

Frozen-time bound (eqs. 26, 28). Gain scheduling on frozen linearisations is justified only for
slowly varying scheduling variables: ‖v̇_s(t)‖ ≤ μ (eq. 26), with the l1 norm (eq. 28, read as the
*sum* |v̇_1| + |v̇_2| + |v̇_3|; the printed line shows the terms without their + signs) and
μ ≈ 6 rad/s (§2.2.4). :func:`rate_bound` reports where a trajectory violates it. Measured on the
built-in gait (Winter subject, 60 samples per cycle): the full model's right-leg (ankle, knee, hip)
nominal rates exceed 6 rad/s over 43 % of the cycle (49.5–91.4 %, swing; peak 11.7 rad/s), while
the reduced model's stance-leg rates over right single support stay below it (peak 5.6 rad/s).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sagittal.control.error_dynamics import linearise_along
from sagittal.control.gain_design import LqrDesign, LqrWeights, design_lqr
from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError
from sagittal.model.planar import PlanarModel

__all__ = [
    "DEFAULT_MU_RAD_S",
    "GainSchedule",
    "RateBoundReport",
    "ScheduleLookup",
    "SupportSchedules",
    "design_schedule",
    "phase_runs",
    "rate_bound",
]

#: μ of eq. (26) for the paper's design [rad/s] (§2.2.4).
DEFAULT_MU_RAD_S = 6.0

_SUPPORT_KEYS = {"single": "single", "double": "double", "right_support": "single",
                 "left_support": "single", "double_support": "double"}


@dataclass(frozen=True)
class ScheduleLookup:
    """The scheduled gains at one query and where on the schedule they came from.

    Attributes
    ----------
    K : ndarray, shape (m_u, n_aug)
    segment : int
        Index i of the segment [i, i + 1] (the last point of a closed curve joins the first).
    fraction : float
        s ∈ [0, 1] along that segment.
    phase : float
        The interpolated gait phase of the projected point.
    distance_rad : float
        Distance of the query from the curve [rad] (0 for a phase lookup).
    outside : bool
        The query was outside the grid and clamped (module docstring).
    """

    K: FloatArray
    segment: int
    fraction: float
    phase: float
    distance_rad: float
    outside: bool


@dataclass(frozen=True)
class GainSchedule:
    """Gains designed at N scheduling points along a nominal trajectory.

    Attributes
    ----------
    points : ndarray, shape (m_a, N)
        The scheduling coordinates: nominal joint angles (eq. 27) [rad], in gait order.
    gains : ndarray, shape (N, m_u, n_aug)
        K at each point.
    phase : ndarray, shape (N,)
        Gait phase of each point (strictly increasing, e.g. cycle fraction or time).
    closed : bool
        The curve closes (the last point joins the first), e.g. a whole cycle.
    period : float
        The phase period of a closed schedule (NaN when open).
    designs : tuple of LqrDesign, length N, optional
        The designs behind the gains (empty for a table given directly).
    max_distance_rad : float
        Queries farther from the curve are flagged outside.
    """

    points: FloatArray
    gains: FloatArray
    phase: FloatArray
    closed: bool = False
    period: float = float("nan")
    designs: tuple[LqrDesign, ...] = ()
    max_distance_rad: float = 0.1

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=float)
        gains = np.asarray(self.gains, dtype=float)
        phase = np.asarray(self.phase, dtype=float)
        if points.ndim != 2 or points.shape[1] < 1 or not np.all(np.isfinite(points)):
            raise ParameterError("points", points.shape, "finite scheduling points of shape (m_a, N), N >= 1")
        n = points.shape[1]
        if gains.ndim != 3 or gains.shape[0] != n or not np.all(np.isfinite(gains)):
            raise ParameterError("gains", gains.shape, f"finite gains of shape ({n}, m_u, n_aug)")
        if phase.shape != (n,) or not np.all(np.isfinite(phase)) or np.any(np.diff(phase) <= 0):
            raise ParameterError("phase", self.phase, f"{n} finite, strictly increasing phases")
        if self.closed:
            if not (np.isfinite(self.period) and self.period > phase[-1] - phase[0]):
                raise ParameterError("period", self.period,
                                     f"a phase period > {phase[-1] - phase[0]!r} for a closed schedule")
        if self.designs and len(self.designs) != n:
            raise ParameterError("designs", len(self.designs), f"{n} designs or none")
        if not (np.isfinite(self.max_distance_rad) and self.max_distance_rad > 0):
            raise ParameterError("max_distance_rad", self.max_distance_rad, "a finite distance > 0 [rad]")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "gains", gains)
        object.__setattr__(self, "phase", phase)

    def __len__(self) -> int:
        return int(self.points.shape[1])

    def _segments(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        n = len(self)
        start = np.arange(n - 1 + (1 if self.closed and n > 1 else 0))
        return start, (start + 1) % n

    def _phase_at(self, i: int, j: int, s: float) -> float:
        a, b = self.phase[i], self.phase[j]
        if j < i:  # closing segment
            b = b + self.period
        value = float((1.0 - s) * a + s * b)
        return float(self.phase[0] + np.mod(value - self.phase[0], self.period)) if self.closed else value

    def _blend(self, i: int, j: int, s: float) -> FloatArray:
        if s == 0.0:
            return self.gains[i].copy()
        if s == 1.0:
            return self.gains[j].copy()
        return (1.0 - s) * self.gains[i] + s * self.gains[j]

    def lookup(self, v: npt.ArrayLike) -> ScheduleLookup:
        """The gains at scheduling vector v (eq. 27), by nearest-segment projection.

        Parameters
        ----------
        v : array, shape (m_a,)
            Nominal joint angles [rad].

        Returns
        -------
        ScheduleLookup
        """
        x = np.asarray(v, dtype=float)
        m_a, n = self.points.shape
        if x.shape != (m_a,) or not np.all(np.isfinite(x)):
            raise ParameterError("v", v, f"{m_a} finite joint angles [rad]")
        if n == 1:
            dist = float(np.linalg.norm(x - self.points[:, 0]))
            return ScheduleLookup(self.gains[0].copy(), 0, 0.0, float(self.phase[0]), dist,
                                  dist > self.max_distance_rad)
        start, end = self._segments()
        a, b = self.points[:, start], self.points[:, end]
        d = b - a
        dd = np.einsum("ij,ij->j", d, d)
        raw = np.divide(np.einsum("ij,ij->j", x[:, None] - a, d), dd, out=np.zeros_like(dd), where=dd > 0)
        s = np.clip(raw, 0.0, 1.0)
        dist = np.linalg.norm(x[:, None] - (a + s * d), axis=0)
        k = int(np.argmin(dist))
        i, j, sk = int(start[k]), int(end[k]), float(s[k])
        beyond = not self.closed and ((k == 0 and raw[k] < 0.0) or (k == start.size - 1 and raw[k] > 1.0))
        return ScheduleLookup(self._blend(i, j, sk), i, sk, self._phase_at(i, j, sk), float(dist[k]),
                              bool(beyond or dist[k] > self.max_distance_rad))

    def gains_at(self, v: npt.ArrayLike) -> FloatArray:
        """K (m_u, n_aug) at scheduling vector v; :meth:`lookup` without the diagnostics."""
        return self.lookup(v).K

    def lookup_phase(self, phase: float) -> ScheduleLookup:
        """The gains at a gait phase, linear between grid phases.

        Open schedules clamp outside [phase[0], phase[-1]] (flagged ``outside``); closed ones
        wrap with :attr:`period`.

        Parameters
        ----------
        phase : float

        Returns
        -------
        ScheduleLookup
            ``distance_rad`` is 0.
        """
        p = float(phase)
        if not np.isfinite(p):
            raise ParameterError("phase", phase, "a finite phase")
        ph, n = self.phase, len(self)
        outside = False
        if self.closed:
            p = float(ph[0] + np.mod(p - ph[0], self.period))
            ext = np.append(ph, ph[0] + self.period)
            i = min(int(np.searchsorted(ext, p, side="right")) - 1, n - 1)
            s = (p - ext[i]) / (ext[i + 1] - ext[i])
            return ScheduleLookup(self._blend(i, (i + 1) % n, float(s)), i, float(s), p, 0.0, False)
        if p <= ph[0] or n == 1:
            outside = p < ph[0] or (n == 1 and p != ph[0])
            return ScheduleLookup(self.gains[0].copy(), 0, 0.0, float(ph[0]), 0.0, outside)
        if p >= ph[-1]:
            return ScheduleLookup(self.gains[-1].copy(), n - 2, 1.0, float(ph[-1]), 0.0, p > ph[-1])
        i = int(np.searchsorted(ph, p, side="right")) - 1
        s = (p - ph[i]) / (ph[i + 1] - ph[i])
        return ScheduleLookup(self._blend(i, i + 1, float(s)), i, float(s), p, 0.0, False)


def design_schedule(model: PlanarModel, q: FloatArray, v: FloatArray, tau: FloatArray,
                    phase: npt.ArrayLike, joints: Sequence[int] | None = None,
                    weights: LqrWeights | None = None, closed: bool = False,
                    period: float = float("nan"), max_distance_rad: float = 0.1,
                    sample_time_s: float | None = None) -> GainSchedule:
    """Linearise (eqs. 20–24) and design LQR gains (eq. 25) at N nominal points: the schedule.

    Parameters
    ----------
    model : FullModel or ReducedModel
    q, v : ndarray, shape (nq, N)
        Nominal coordinates and rates at the grid points, in gait order.
    tau : ndarray, shape (nu, N)
        Nominal torques [N·m] (e.g. the inverse plant's).
    phase : array, shape (N,)
        Gait phase of each point, strictly increasing (cycle fraction or time).
    joints : sequence of int, optional
        A joint subset (per-leg form,
        :func:`~sagittal.control.error_dynamics.leg_joints`); None for the whole system.
    weights : LqrWeights, optional
    closed : bool
        The points span a whole cycle (the last joins the first after ``period``).
    period : float
        Phase period for a closed schedule.
    max_distance_rad : float
    sample_time_s : float, optional
        Sampled (discrete-time) designs for a controller at this period
        (:func:`~sagittal.control.gain_design.design_lqr`).

    Returns
    -------
    GainSchedule
        With the designs kept (:attr:`GainSchedule.designs`).
    """
    trajectory = linearise_along(model, q, v, tau, joints)
    designs = [design_lqr(trajectory[i], weights, sample_time_s) for i in range(len(trajectory))]
    return GainSchedule(trajectory.scheduling, np.stack([d.K for d in designs]), np.asarray(phase, float),
                        closed, period, tuple(designs), max_distance_rad)


@dataclass(frozen=True)
class SupportSchedules:
    """The two controller configurations: a schedule for single and one for double support.

    Attributes
    ----------
    single, double : GainSchedule
    """

    single: GainSchedule
    double: GainSchedule

    def __post_init__(self) -> None:
        for name in ("single", "double"):
            if not isinstance(getattr(self, name), GainSchedule):
                raise ParameterError(name, getattr(self, name), "a GainSchedule")

    def __getitem__(self, phase: str) -> GainSchedule:
        """The schedule for ``"single"``/``"double"`` or a motion phase label (``"right_support"``,
        ``"left_support"`` → single; ``"double_support"`` → double)."""
        key = _SUPPORT_KEYS.get(phase) if isinstance(phase, str) else None
        if key is None:
            raise ParameterError("phase", phase, f"one of {', '.join(map(repr, _SUPPORT_KEYS))}")
        return self.single if key == "single" else self.double

    def lookup(self, phase: str, v: npt.ArrayLike) -> ScheduleLookup:
        """:meth:`GainSchedule.lookup` on the schedule of ``phase``."""
        return self[phase].lookup(v)


def phase_runs(labels: Sequence[object], label: object) -> list[npt.NDArray[np.intp]]:
    """Index runs of consecutive samples carrying ``label`` (e.g. a motion's ``phase``).

    Parameters
    ----------
    labels : sequence, length n
        E.g. str phase labels, or bools.
    label : object

    Returns
    -------
    list of ndarray of int
        Each run's sample indices, in order.
    """
    mask = np.array([lab == label for lab in labels], dtype=bool)
    if not mask.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [np.arange(a, b) for a, b in zip(edges[::2], edges[1::2], strict=True)]


@dataclass(frozen=True)
class RateBoundReport:
    """Where a trajectory violates the frozen-time bound ‖v̇_s‖₁ ≤ μ (eqs. 26, 28).

    Attributes
    ----------
    mu_rad_s : float
    norm_rad_s : ndarray, shape (n,)
        Σ_j |v̇_j| at each sample [rad/s].
    violated : ndarray of bool, shape (n,)
        norm > μ at the sample.
    intervals_s : tuple of (float, float)
        Time intervals of violation; ends between samples are placed where the linearly
        interpolated norm crosses μ (a run touching the first or last sample starts or ends there).
    violated_time_s : float
        Total length of the intervals [s].
    fraction : float
        violated_time_s / duration (0 for a single sample: then ``violated[0]`` says it).
    max_rad_s : float
        The largest norm [rad/s].
    time_of_max_s : float
    """

    mu_rad_s: float
    norm_rad_s: FloatArray
    violated: npt.NDArray[np.bool_]
    intervals_s: tuple[tuple[float, float], ...]
    violated_time_s: float
    fraction: float
    max_rad_s: float
    time_of_max_s: float

    @property
    def satisfied(self) -> bool:
        return not bool(self.violated.any())


def rate_bound(time_s: npt.ArrayLike, rates: npt.ArrayLike, mu_rad_s: float = DEFAULT_MU_RAD_S
               ) -> RateBoundReport:
    """Monitor the frozen-time bound of eq. (26) in eq. (28)'s l1 norm: Σ_j |v̇_j(t)| ≤ μ.

    Parameters
    ----------
    time_s : array, shape (n,)
        Strictly increasing times [s].
    rates : array, shape (m, n)
        Rates of the scheduling variables, e.g. the nominal joint rates of the scheduled joints
        (P q̇̄, :func:`~sagittal.control.error_dynamics.joint_maps`) [rad/s].
    mu_rad_s : float
        μ > 0 [rad/s]; default 6 (the paper's).

    Returns
    -------
    RateBoundReport
    """
    t = np.asarray(time_s, dtype=float)
    w = np.asarray(rates, dtype=float)
    if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ParameterError("time_s", time_s, "finite, strictly increasing times [s]")
    if w.ndim == 1:
        w = w[None]
    if w.ndim != 2 or w.shape[1] != t.size or not np.all(np.isfinite(w)):
        raise ParameterError("rates", np.shape(rates), f"finite rates of shape (m, {t.size}) [rad/s]")
    if isinstance(mu_rad_s, bool) or not np.isfinite(mu_rad_s) or mu_rad_s <= 0:
        raise ParameterError("mu_rad_s", mu_rad_s, "a finite rate > 0 [rad/s]")
    norm = np.sum(np.abs(w), axis=0)
    over = norm > mu_rad_s
    intervals = []
    for run in phase_runs(list(over), True):
        a, b = int(run[0]), int(run[-1])
        start, end = t[a], t[b]
        if a > 0:  # the norm crosses μ upwards between samples a − 1 and a
            start = t[a - 1] + (mu_rad_s - norm[a - 1]) / (norm[a] - norm[a - 1]) * (t[a] - t[a - 1])
        if b < t.size - 1:  # and downwards between b and b + 1
            end = t[b] + (norm[b] - mu_rad_s) / (norm[b] - norm[b + 1]) * (t[b + 1] - t[b])
        intervals.append((float(start), float(end)))
    total = float(sum(e - s for s, e in intervals))
    duration = float(t[-1] - t[0])
    k = int(np.argmax(norm))
    return RateBoundReport(float(mu_rad_s), norm, over, tuple(intervals), total,
                           total / duration if duration > 0 else 0.0, float(norm[k]), float(t[k]))
