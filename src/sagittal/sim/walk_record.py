"""What a closed-loop walk records: the data contract between the simulation and its reports.

:func:`sagittal.sim.walk.simulate_walk` fills a :class:`WalkRecord`; the figures, the animation
and the run folder of ``sagittal walk`` (:mod:`sagittal.analysis.walk_report`) read it and
nothing else. Samples are at the control steps (t_k = k dt); a run that falls stops early, so
every array ends at the same sample n.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagittal.conventions import FloatArray, Phase

__all__ = ["BOUNCE_WINDOW_S", "CONTACT_NAMES", "LEG_JOINT_NAMES", "PHASE_NAMES", "WalkEvent", "WalkRecord",
           "landing_bounces", "squared_error_by_phase", "tracking_by_phase"]

#: Support phase codes of :attr:`WalkRecord.phase` (the controller's, switched by contact force):
#: the names of :class:`~sagittal.conventions.Phase` in its order.
PHASE_NAMES = tuple(phase.value for phase in Phase)
#: Contact codes of :attr:`WalkRecord.contact` per foot.
CONTACT_NAMES = ("none", "flat", "rolling")
#: The rows of :func:`~sagittal.control.tracking.leg_joint_errors`, as the summary names them.
LEG_JOINT_NAMES = ("right_ankle", "right_knee", "right_hip", "left_ankle", "left_knee", "left_hip")


@dataclass(frozen=True)
class WalkEvent:
    """A discrete event of the walk.

    Attributes
    ----------
    time_s : float
    kind : str
        ``"heel_strike"``, ``"toe_off"``, ``"phase"`` (the controller switched configuration),
        ``"push"``, ``"fall"``, ``"fail"`` or ``"contact_violation"``.
    side : str
        ``"right"``, ``"left"`` or ``""``.
    detail : str
        Free text (e.g. the impact's velocity jump, the new phase).
    """

    time_s: float
    kind: str
    side: str = ""
    detail: str = ""


@dataclass(frozen=True)
class WalkRecord:
    """A recorded closed-loop walk (n samples).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        [s].
    q, v : ndarray, shape (13, n)
        The plant's coordinates and rates (:class:`~sagittal.conventions.FullCoordinate` rows).
    q_desired, v_desired : ndarray, shape (13, n)
        The desired motion at the same times.
    tau_Nm, tau_nominal_Nm : ndarray, shape (10, n)
        Applied and nominal (inverse plant) joint torques [N·m]
        (:class:`~sagittal.conventions.FullJoint` rows).
    foot_forces_N : ndarray, shape (2, 3, n)
        Ground on the (right, left) foot: (Fx [N], Fy [N], M [N·m]); zero in the air.
    cop_x_m : ndarray, shape (2, n)
        Each foot's centre of pressure x [m]; NaN in the air.
    zmp_x_m : ndarray, shape (n,)
        The whole ground force's centre of pressure (= ZMP) [m]; NaN in flight.
    support_min_m, support_max_m : ndarray, shape (n,)
        The support polygon (heel of the rearmost to toe of the foremost stance foot) [m].
    contact : ndarray of int, shape (2, n)
        Per foot, an index into :data:`CONTACT_NAMES`.
    phase : ndarray of int, shape (n,)
        The controller's configuration, an index into :data:`PHASE_NAMES`.
    flags : ndarray of int, shape (2, n)
        Unilateral-contact check bits per foot (:func:`~sagittal.sim.integrator.contact_flags`).
    rate_norm_rad_s : ndarray, shape (n,)
        ‖q̇_des‖₁ of the scheduled joints (eq. 28's frozen-time bound is on it).
    mu_rad_s : float
        The bound μ.
    events : tuple of WalkEvent
    status : str
        ``"COMPLETED"``, ``"FALLEN"``, ``"FAILED"``, ``"CONTACT_VIOLATED"`` (on the welded plant:
        a stance foot carried a force a real foot cannot, or a sole went into the floor;
        :mod:`sagittal.sim.walk`) or ``"CONTACT_UNSOLVED"`` (on the contact plant: a step's
        contact problem had no solution; :mod:`sagittal.sim.contact_walk`).
    reason : str
        Why it ended, when not COMPLETED.
    period_s : float
        The desired gait's cycle [s].
    dt_s : float
        The control step [s].
    controller : str
        Which controller ran (``"scheduled"``, ``"pid"``, ``"computed_torque"``).
    body : Any
        The plant's :class:`~sagittal.params.body.BodyParameters` (for the stick figure).
    metrics : dict
        Scalar results (RMS errors, ranges, counts) for the summary.
    """

    time_s: FloatArray
    q: FloatArray
    v: FloatArray
    q_desired: FloatArray
    v_desired: FloatArray
    tau_Nm: FloatArray
    tau_nominal_Nm: FloatArray
    foot_forces_N: FloatArray
    cop_x_m: FloatArray
    zmp_x_m: FloatArray
    support_min_m: FloatArray
    support_max_m: FloatArray
    contact: np.ndarray
    phase: np.ndarray
    flags: np.ndarray
    rate_norm_rad_s: FloatArray
    mu_rad_s: float
    events: tuple[WalkEvent, ...]
    status: str
    reason: str
    period_s: float
    dt_s: float
    controller: str
    body: Any
    metrics: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.time_s.size)


#: A foot that leaves the floor again this soon after it landed [s] has bounced: a stance lasts
#: over half a gait cycle (0.60 s of the shipped gait's 0.99 s), so no planned toe-off comes this early.
BOUNCE_WINDOW_S = 0.05


def landing_bounces(events: Sequence[WalkEvent], window_s: float = BOUNCE_WINDOW_S) -> list[dict[str, Any]]:
    """The landings after which the same foot left the floor again within ``window_s``.

    A bounce is the sign of a landing the controller did not hold: its corrections unloaded the
    foot that had just struck (measured on the default walk's pushes, most walks that fall
    bounced a foot first). A foot that bounces several times counts each landing. The events'
    lifts are the plant's, debounced (:data:`~sagittal.sim.contact_walk.TOUCH_STEPS`).

    Parameters
    ----------
    events : sequence of WalkEvent
        The record's events, in time order.
    window_s : float
        [s].

    Returns
    -------
    list of dict
        Per bounced landing: ``time_s`` (the strike), ``side`` and ``lifted_after_s`` (from the
        strike to the toe-off) [s].
    """
    out = []
    for n, strike in enumerate(events):
        if strike.kind != "heel_strike":
            continue
        lift = next((e for e in events[n + 1:] if e.side == strike.side
                     and e.kind in ("toe_off", "heel_strike")), None)
        if lift is not None and lift.kind == "toe_off" and lift.time_s - strike.time_s <= window_s:
            out.append({"time_s": float(strike.time_s), "side": strike.side,
                        "lifted_after_s": float(lift.time_s - strike.time_s)})
    return out


def tracking_by_phase(errors_deg: FloatArray, phase: np.ndarray, window: np.ndarray
                      ) -> dict[str, dict[str, Any]]:
    """Where the tracking error is: per support phase of the controller, its share of the samples
    of ``window``, each leg joint's RMS error over its samples there, and its share of that
    joint's squared error summed over the window.

    Parameters
    ----------
    errors_deg : ndarray, shape (6, n)
        The leg joints' errors (:data:`LEG_JOINT_NAMES` rows) [deg].
    phase : ndarray of int, shape (n,)
        :attr:`WalkRecord.phase`.
    window : ndarray of bool, shape (n,)
        The samples counted (e.g. from the second cycle on).

    Returns
    -------
    dict
        Phase name (:data:`PHASE_NAMES`, in their order, those with samples in the window) →
        ``{"time_share": f, "rms_error_deg": {joint: deg}, "squared_error_share": {joint: f}}``;
        a joint with no error in the window has shares of 0. Over the phases the time shares
        sum to 1, each joint's squared-error shares to 1 (or 0), and Σ time_share · rms² is the
        window's mean square.
    """
    squared = np.asarray(errors_deg, dtype=float)[:, window] ** 2
    return squared_error_by_phase(squared, np.asarray(phase)[window], squared.sum(axis=1))


def squared_error_by_phase(squared: FloatArray, codes: np.ndarray, total: FloatArray
                           ) -> dict[str, dict[str, Any]]:
    """:func:`tracking_by_phase` of the window's samples, for a caller that has their squares.

    Parameters
    ----------
    squared : ndarray, shape (6, k)
        The leg joints' squared errors over the window's samples [deg²] (``errors_deg[:, window] ** 2``).
    codes : ndarray of int, shape (k,)
        Their phase codes.
    total : ndarray, shape (6,)
        ``squared.sum(axis=1)``.

    Returns
    -------
    dict
        As :func:`tracking_by_phase`'s.
    """
    out: dict[str, dict[str, Any]] = {}
    for code, name in enumerate(PHASE_NAMES):
        here = codes == code
        if not here.any():
            continue
        part = squared[:, here]
        summed = part.sum(axis=1)
        share = np.divide(summed, total, out=np.zeros_like(total), where=total > 0.0)
        rms = np.sqrt(summed / part.shape[1])  # part.mean(axis=1): its sum over its count
        out[name] = {"time_share": float(here.mean()),
                     "rms_error_deg": dict(zip(LEG_JOINT_NAMES, rms.tolist(), strict=True)),
                     "squared_error_share": dict(zip(LEG_JOINT_NAMES, share.tolist(), strict=True))}
    return out
