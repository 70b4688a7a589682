"""The tracking controller of Fig. 13: its channels, and the two baselines' torque laws.

The paper's scheme (§2.2.4, Fig. 13): the joint torques are the inverse plant's nominal torques
plus a correction from the linearised error dynamics with integral action, whose gains are
scheduled on the nominal joint angles (eq. 27)::

    τ_k = τ_nom,k + Σ_c E_c u_c,   u_c = −K_c,k [y_c − y_c,d ; ẏ_c − ẏ_c,d ; ζ_c],
    ζ_c ← ζ_c + dt (y_c − y_c,d),

over *channels* c: a set of outputs y_c = C_c q that one linear design controls (the paper's
per-leg three-joint subsystems) and the map E_c of its inputs onto the full model's torques. The
gains K_c,k come from a :class:`~sagittal.control.schedule.GainSchedule` looked up at the
nominal outputs of step k (the scheduling variable is the *nominal* joint angles, so the lookups
are made once, before the run, along the desired motion).

Channels of the single-support scheme (:func:`single_support_channels`):

* **stance leg** — the paper's design model, the reduced model with its pinned stance ankle
  (:class:`~sagittal.model.planar.ReducedModel`), joints τ1 (ankle), τ2 (knee), τ4 (hip): its
  outputs are θ = Dᵀφ of those joints, φ the reduced model's absolute angles read off the full
  model's q (stance shank, stance thigh, swing shank, swing thigh, trunk: ``reduced_phi``). The
  hip's output is trunk − thigh, so the stance hip regulates the trunk's absolute angle, as the
  paper's does. Its inputs map onto the full model's stance ankle, knee, hip with signs −1, +1,
  −1 (:meth:`~sagittal.inverse.inverse_plant.ReducedInversePlant.full_sign_torques`);
* **swing leg** — the full model's rows of the swing ankle, knee, hip
  (:func:`~sagittal.control.error_dynamics.linearise_joints`, the rest held): outputs and inputs
  are those joint coordinates and torques.

A double support on rolling feet (:func:`double_support_channels`) has the leading leg's
constrained stance channel and a trailing-leg channel. The trailing leg stands on its foot's toe
and passes its share of the weight to the leading foot over the phase (the shipped gait's: 76 %
at the strike, none at the toe off). While it carries load its ankle works against the body, not
the foot alone: the swing design's gains, sized for the foot's inertia (37 N·m/rad on the
ankle's own angle at the shipped gait's strike, against the stance design's 415), leave a 10 %
heavier model's excess push-off uncorrected. So it is designed as a stance leg on its own foot
(the constrained design on that foot, its weights read at the phase's first sample), released
to the swing design over the first part of the phase, well before the unloaded foot leaves the
floor. The release is two channels of the same joints, each design's gains with its own sampled
model, their corrections weighed α and 1 − α. It cannot be one channel of blended gains and
models: the delay predictor (:meth:`TrackingChannel.predict`) feeds the last sent torque back
through K B, and the blend's cross term α (1 − α) K_stance B_swing — the stance design's ankle
gain on the free foot's light inertia — made that loop gain reach 5.6 on a straight-kneed gait
(0.14 and 0.29 for each design alone), its corrections growing 4.5× a step until the walk
diverged (the 5 ms delay alone, 10 ms into the double support).

The arms are not driven (zero torque): they are the disturbance the paper leaves them as.

Baselines track the same six leg joints: independent-joint PID with no model (:func:`pid_gains`,
:func:`leg_pid_torques`: the "traditional" control the paper argues against), and computed-torque
PD on the full model with its stance contacts (:func:`computed_torques`). The walk's controllers
are :mod:`sagittal.control.walk_controller`'s.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from sagittal.control.error_dynamics import ErrorDynamics, leg_joints, linearise_joints
from sagittal.control.gain_design import LqrWeights, bandwidth_weights, discretise
from sagittal.control.schedule import GainSchedule, design_schedule
from sagittal.conventions import FloatArray, FullJoint, FullSegment
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact, constrained_torque_maps, constraint_jacobian
from sagittal.model.planar import FullModel, ReducedModel

__all__ = [
    "TrackingChannel",
    "computed_torques",
    "double_support_channels",
    "leg_joint_errors",
    "leg_pid_torques",
    "pid_gains",
    "reduced_angle_map",
    "rolling_stance_point",
    "single_support_channels",
    "single_support_weights",
]

_LEG_JOINTS = {"right": (FullJoint.RIGHT_ANKLE, FullJoint.RIGHT_KNEE, FullJoint.RIGHT_HIP),
               "left": (FullJoint.LEFT_ANKLE, FullJoint.LEFT_KNEE, FullJoint.LEFT_HIP)}
_LEGS = (*_LEG_JOINTS["right"], *_LEG_JOINTS["left"])
_ARMS = (FullJoint.RIGHT_SHOULDER, FullJoint.RIGHT_ELBOW, FullJoint.LEFT_SHOULDER, FullJoint.LEFT_ELBOW)
_NQ, _NU = 13, 10
_FREE = _NQ - _NU  # base coordinates before the joints


def reduced_angle_map(model: FullModel, stance: str) -> FloatArray:
    """Φ (5, 13): the reduced model's φ = [φ1, φ2, φ4, φ5, φ6] = Φ q from the full model's q.

    φ1, φ2 are the stance shank and thigh, φ4, φ5 the swing shank and thigh (absolute angles;
    equal to the full model's, ``inverse_plant.reduced_phi``), φ6 the trunk.
    """
    S = np.asarray(model.kernels.SEGMENT_ANGLE_MAP, dtype=float)
    swing = "left" if stance == "right" else "right"
    seg = {"right": (FullSegment.RIGHT_SHANK, FullSegment.RIGHT_THIGH),
           "left": (FullSegment.LEFT_SHANK, FullSegment.LEFT_THIGH)}
    return np.ascontiguousarray(S[[*seg[stance], *seg[swing], FullSegment.TRUNK]])


@dataclass(frozen=True)
class TrackingChannel:
    """One scheduled linear design inside the controller (module docstring).

    Attributes
    ----------
    name : str
    output : ndarray, shape (m, 13)
        C: y = C q, ẏ = C q̇.
    torque_map : ndarray, shape (10, m)
        E: the channel's inputs u onto the full model's joint torques.
    gains : ndarray, shape (N, m, 3 m)
        K at each control step (angle, rate and integral errors).
    y_desired, y_rate_desired : ndarray, shape (m, N)
        Desired outputs and rates at each control step [rad, rad/s].
    outside : ndarray of bool, shape (N,)
        Whether the schedule lookup of that step fell outside the grid (clamped).
    transition, input_matrix : ndarray, shape (N, 3 m, 3 m) and (N, 3 m, m)
        The sampled augmented error dynamics at each step (the scheduled linear model, blended
        as the gains are and discretised with the control period), for the delay predictor of
        :class:`ScheduledController`.
    """

    name: str
    output: FloatArray
    torque_map: FloatArray
    gains: FloatArray
    y_desired: FloatArray
    y_rate_desired: FloatArray
    outside: np.ndarray
    transition: FloatArray
    input_matrix: FloatArray

    def predict(self, x: FloatArray, steps: Iterable[tuple[int, FloatArray]]) -> FloatArray:
        """The augmented error x (3 m,) carried through ``steps`` of the sampled model: for each
        (sample j, input u), x ← A_d[j] x + B_d[j] u (the delay predictor)."""
        for j, u in steps:
            x = self.transition[j] @ x + self.input_matrix[j] @ u
        return x


def _lookups(schedule: GainSchedule, y_nominal: FloatArray, h: float
             ) -> tuple[FloatArray, np.ndarray, FloatArray, FloatArray]:
    """Gains, outside flags and the sampled (A_aug, B_aug) blended as the gains, per step."""
    looked = [schedule.lookup(y_nominal[:, k]) for k in range(y_nominal.shape[1])]
    designs = schedule.designs
    Ad, Bd = [], []
    for x in looked:
        j = (x.segment + 1) % len(designs)
        A = (1.0 - x.fraction) * designs[x.segment].A_aug + x.fraction * designs[j].A_aug
        B = (1.0 - x.fraction) * designs[x.segment].B_aug + x.fraction * designs[j].B_aug
        a, b = discretise(A, B, h)
        Ad.append(a)
        Bd.append(b)
    return (np.stack([x.K for x in looked]), np.array([x.outside for x in looked]), np.stack(Ad),
            np.stack(Bd))


def channel_tracks(schedule: GainSchedule, y: FloatArray, y_rate: FloatArray, h: float
                    ) -> tuple[FloatArray, FloatArray, FloatArray, np.ndarray, FloatArray, FloatArray]:
    gains, outside, Ad, Bd = _lookups(schedule, y, h)
    return gains, y, y_rate, outside, Ad, Bd


def _reduced_stance(design: FullModel, q: FloatArray, qd: FloatArray, qdd: FloatArray, stance: str,
                    grid: np.ndarray) -> tuple[ReducedModel, FloatArray, FloatArray, FloatArray, FloatArray]:
    """The reduced model, Φ, and its φ, φ̇ and inverse-dynamics torques (3, len(grid)) at ``grid``."""
    assert design.body is not None
    reduced = ReducedModel(design.body, design.gravity_m_s2, stance=stance)
    Phi = reduced_angle_map(design, stance)
    phi, phid, phidd = (x[:, grid] for x in (Phi @ q, Phi @ qd, Phi @ qdd))
    tau_red = np.column_stack([reduced.inverse_dynamics(np.ascontiguousarray(phi[:, k]),
                                                        np.ascontiguousarray(phid[:, k]),
                                                        np.ascontiguousarray(phidd[:, k]))
                               for k in range(len(grid))])
    return reduced, Phi, phi, phid, tau_red


def _reduced_stance_channel(design: FullModel, q: FloatArray, qd: FloatArray, qdd: FloatArray,
                            stance: str, grid: np.ndarray, phase: FloatArray, weights: LqrWeights,
                            sample_time_s: float | None, h: float) -> TrackingChannel:
    """The stance leg on the reduced model (pinned ankle), joints τ1, τ2, τ4."""
    reduced, Phi, phi, phid, tau_red = _reduced_stance(design, q, qd, qdd, stance, grid)
    joints_red = leg_joints(reduced, "stance")
    schedule_red = design_schedule(reduced, phi, phid, tau_red, phase, joints_red, weights,
                                   sample_time_s=sample_time_s)
    D_red = np.asarray(reduced.torque_distribution(), dtype=float)
    C_stance = D_red.T[list(joints_red)] @ Phi
    E_stance = np.zeros((_NU, 3))
    ankle, knee, hip = _LEG_JOINTS[stance]
    for col, (joint, sign) in enumerate(((ankle, -1.0), (knee, 1.0), (hip, -1.0))):
        E_stance[joint, col] = sign
    y = C_stance @ q
    return TrackingChannel(f"{stance} stance leg (reduced model: τ1, τ2, τ4)", C_stance, E_stance,
                           *channel_tracks(schedule_red, y, C_stance @ qd, h))


def rolling_stance_point(design: FullModel, q: FloatArray, qd: FloatArray, tau: FloatArray,
                         stance: str, i: int, joints: Sequence[int] | None = None,
                         state: Sequence[int] | None = None) -> ErrorDynamics:
    """The full model on its rolling ``stance`` foot at sample i of (q, q̇, τ) (13 or 10, N), in
    minimal coordinates (:func:`~sagittal.control.constrained_dynamics.linearise_minimal`): by
    default the stance leg's joints driven by their torques, or ``state`` driven by ``joints``."""
    from sagittal.control.constrained_dynamics import linearise_minimal

    qi = np.ascontiguousarray(q[:, i])
    foot = FootContact.at(design, qi, stance, "rolling")  # type: ignore[arg-type]
    J = constraint_jacobian(design, qi, [foot])
    # The desired motion's stance foot drifts by mm/s: its velocity projected on the contact.
    vi = qd[:, i] - np.linalg.pinv(J) @ (J @ qd[:, i])
    return linearise_minimal(design, qi, vi, tau[:, i], [foot],
                             joints=leg_joints(design, stance) if joints is None else joints, state=state)


def _constrained_stance_channel(design: FullModel, q: FloatArray, qd: FloatArray, tau: FloatArray,
                                stance: str, grid: np.ndarray, phase: FloatArray, weights: LqrWeights,
                                sample_time_s: float | None, h: float) -> TrackingChannel:
    """The stance leg on the full model standing on its rolling foot (minimal coordinates)."""
    from sagittal.control.gain_design import design_lqr

    joints = leg_joints(design, stance)
    designs, points = [], []
    for i in grid:
        ed = rolling_stance_point(design, q, qd, tau, stance, int(i))
        designs.append(design_lqr(ed, weights, sample_time_s))
        points.append(ed.scheduling)
    schedule = GainSchedule(np.stack(points, axis=1), np.stack([d.K for d in designs]), phase, False,
                            float("nan"), tuple(designs))
    C = np.zeros((3, _NQ))
    E = np.zeros((_NU, 3))
    for col, index in enumerate(joints):
        C[col, _FREE + index] = 1.0
        E[index, col] = 1.0
    return TrackingChannel(f"{stance} stance leg (full model on its rolling foot)", C, E,
                           *channel_tracks(schedule, C @ q, C @ qd, h))


#: Weights of the stance and the swing design (:func:`single_support_channels`).
WeightPair = tuple[LqrWeights, LqrWeights]


def _design_steps(design: FullModel, stance: str, n: int, design_mask: np.ndarray | None) -> np.ndarray:
    """The steps the schedules are designed on (all N, or those of ``design_mask``), checked."""
    if design.body is None:
        raise ParameterError("design", design, "a FullModel built from BodyParameters")
    if stance not in _LEG_JOINTS:
        raise ParameterError("stance", stance, "'right' or 'left'")
    return np.arange(n) if design_mask is None else np.flatnonzero(np.asarray(design_mask, dtype=bool))


def single_support_weights(design: FullModel, q: FloatArray, qd: FloatArray, qdd: FloatArray,
                           tau_nominal: FloatArray, stance: str = "right", bandwidth_hz: float = 5.0,
                           design_mask: np.ndarray | None = None, stance_design: str = "reduced",
                           integral_fraction: float = 0.0) -> WeightPair:
    """The default weights of :func:`single_support_channels`' two designs: each design's
    :func:`~sagittal.control.gain_design.bandwidth_weights` at ``bandwidth_hz``, its torque scale
    read at the first scheduling point (the first step of ``design_mask``) and kept along the
    schedule.

    Parameters are those of :func:`single_support_channels`; ``integral_fraction`` that of
    :func:`~sagittal.control.gain_design.bandwidth_weights` (0: the default integral weight).

    Returns
    -------
    (LqrWeights, LqrWeights)
        Stance design, swing design; the torque weights [(N·m)⁻²] on the diagonal.
    """
    q, qd, qdd, tau_nominal = (np.asarray(x, dtype=float) for x in (q, qd, qdd, tau_nominal))
    steps = _design_steps(design, stance, q.shape[1], design_mask)
    if steps.size == 0:
        raise ParameterError("design_mask", design_mask, "at least one step to design on")
    first = steps[:1]
    if stance_design == "constrained":
        stance_w = _rolling_stance_weights(design, q, qd, tau_nominal, stance, int(first[0]), bandwidth_hz,
                                           integral_fraction)
    elif stance_design == "reduced":
        reduced, _, phi, phid, tau_red = _reduced_stance(design, q, qd, qdd, stance, first)
        stance_w = bandwidth_weights(linearise_joints(reduced, phi[:, 0], phid[:, 0], tau_red[:, 0],
                                                      leg_joints(reduced, "stance")), bandwidth_hz,
                                     integral_fraction=integral_fraction)
    else:
        raise ParameterError("stance_design", stance_design, "'reduced' or 'constrained'")
    swing = "left" if stance == "right" else "right"
    i = int(first[0])
    swing_w = bandwidth_weights(linearise_joints(design, q[:, i], qd[:, i], tau_nominal[:, i],
                                                 leg_joints(design, swing)), bandwidth_hz,
                                integral_fraction=integral_fraction)
    return stance_w, swing_w


def _rolling_stance_weights(design: FullModel, q: FloatArray, qd: FloatArray, tau: FloatArray, stance: str,
                            step: int, bandwidth_hz: float, integral_fraction: float) -> LqrWeights:
    """The constrained stance design's :func:`~sagittal.control.gain_design.bandwidth_weights`, its
    torque scale read on the rolling foot at ``step`` (:func:`single_support_weights`,
    :func:`double_support_channels`' trailing leg)."""
    return bandwidth_weights(rolling_stance_point(design, q, qd, tau, stance, step), bandwidth_hz,
                             integral_fraction=integral_fraction)


def single_support_channels(design: FullModel, q: FloatArray, qd: FloatArray, qdd: FloatArray,
                            tau_nominal: FloatArray, stance: str = "right",
                            weights: LqrWeights | WeightPair | None = None, grid_points: int = 34,
                            sample_time_s: float | None = 1e-3, bandwidth_hz: float = 5.0,
                            design_mask: np.ndarray | None = None, stance_design: str = "reduced"
                            ) -> tuple[TrackingChannel, TrackingChannel]:
    """The stance- and swing-leg channels of the paper's scheme along a desired single support.

    Parameters
    ----------
    design : FullModel
        The controller's model (may differ from the plant: mass or length mismatch); its body
        also gives the reduced design model.
    q, qd, qdd : ndarray, shape (13, N)
        The desired motion at the N control steps.
    tau_nominal : ndarray, shape (10, N)
        The nominal torques there (the swing channel's linearisation point) [N·m].
    stance : {"right", "left"}
    weights : LqrWeights or (LqrWeights, LqrWeights), optional
        Of both designs, or of the stance and the swing design; default
        :func:`single_support_weights` (:func:`~sagittal.control.gain_design.bandwidth_weights`
        at ``bandwidth_hz`` on each channel, read at its first scheduling point).
    grid_points : int
        Scheduling points, spread evenly over the N steps (>= 2), or over the steps of
        ``design_mask``.
    sample_time_s : float or None
        The control period the gains are designed for (sampled LQR; default 1 ms); None for
        continuous designs.
    bandwidth_hz : float
        For the default weights.
    design_mask : ndarray of bool, shape (N,), optional
        Design the schedule on these steps only (e.g. one support phase of a whole cycle); the
        gains are still looked up at every step (clamped and flagged outside the phase).
    stance_design : {"reduced", "constrained"}
        The stance leg's design model: the paper's reduced model with its pinned ankle (outputs
        θ = Dᵀφ, the hip regulating the trunk), or the full model on its rolling stance foot
        (:func:`~sagittal.control.constrained_dynamics.linearise_minimal`, outputs the stance
        joints, the other minimal coordinates held) — the foot then rolls or pivots in the
        design as on the ground.

    Returns
    -------
    (TrackingChannel, TrackingChannel)
        Stance leg, swing leg.
    """
    q, qd, qdd, tau_nominal = (np.asarray(x, dtype=float) for x in (q, qd, qdd, tau_nominal))
    candidates = _design_steps(design, stance, q.shape[1], design_mask)
    grid = _design_grid(candidates, grid_points, stance_design)
    stance_w, swing_w = (_weight_pair(weights) if weights is not None else single_support_weights(
        design, q, qd, qdd, tau_nominal, stance, bandwidth_hz, design_mask, stance_design))
    h = 1e-3 if sample_time_s is None else float(sample_time_s)
    phase = grid.astype(float)
    if stance_design == "constrained":
        stance_channel = _constrained_stance_channel(design, q, qd, tau_nominal, stance, grid, phase,
                                                     stance_w, sample_time_s, h)
    else:
        stance_channel = _reduced_stance_channel(design, q, qd, qdd, stance, grid, phase, stance_w,
                                                 sample_time_s, h)
    return stance_channel, _swing_channel(design, q, qd, tau_nominal, stance, grid, phase, swing_w,
                                          sample_time_s, h)


def double_support_channels(design: FullModel, q: FloatArray, qd: FloatArray, qdd: FloatArray,
                            tau_nominal: FloatArray, leading: str = "right",
                            weights: LqrWeights | WeightPair | None = None, grid_points: int = 34,
                            sample_time_s: float | None = 1e-3, bandwidth_hz: float = 5.0,
                            design_mask: np.ndarray | None = None, trailing_release: float = 0.4,
                            integral_fraction: float = 0.0) -> tuple[TrackingChannel, ...]:
    """The leading- and trailing-leg channels along a desired double support on rolling feet
    (module docstring): the leading leg's :func:`single_support_channels`' constrained stance
    channel; the trailing leg's stance design on its toe at the strike, passing to the swing
    design's by a smoothstep α = 3x² − 2x³, x = 1 − s / ``trailing_release``, s the phase's elapsed
    fraction: the stance design's channel with its gains times α, and the swing design's with its
    gains times 1 − α, each with its own sampled model (the corrections weighed, not the
    matrices: module docstring).

    Parameters
    ----------
    design, q, qd, qdd, tau_nominal, weights, grid_points, sample_time_s, bandwidth_hz
        As :func:`single_support_channels` (``weights``: the leading stance and the trailing swing
        design's).
    leading : {"right", "left"}
        The leg that struck last.
    design_mask : ndarray of bool, shape (N,)
        The double support's steps (one run, which may wrap around the cycle's end).
    trailing_release : float
        In [0, 1]; 0: the trailing leg's swing design throughout.
    integral_fraction : float
        The trailing stance design's integral weight
        (:func:`~sagittal.control.gain_design.bandwidth_weights`).

    Returns
    -------
    tuple of TrackingChannel
        Leading leg, trailing leg: (lead, swing) with ``trailing_release`` 0, else (lead, the
        trailing stance design's share, the swing design's share).

    Raises
    ------
    ParameterError
        ``trailing_release`` outside [0, 1], or no ``design_mask``.
    """
    if not (np.isfinite(trailing_release) and 0.0 <= trailing_release <= 1.0):
        raise ParameterError("trailing_release", trailing_release,
                             "a fraction of the double support in [0, 1]")
    if design_mask is None:
        raise ParameterError("design_mask", design_mask, "the double support's steps")
    q, qd, qdd, tau_nominal = (np.asarray(x, dtype=float) for x in (q, qd, qdd, tau_nominal))
    lead_channel, swing = single_support_channels(design, q, qd, qdd, tau_nominal, leading, weights,
                                                  grid_points, sample_time_s, bandwidth_hz, design_mask,
                                                  "constrained")
    if trailing_release == 0.0:
        return lead_channel, swing
    trailing = "left" if leading == "right" else "right"
    stance = _trailing_stance_channel(design, q, qd, tau_nominal, trailing, grid_points, sample_time_s,
                                      bandwidth_hz, design_mask, integral_fraction)
    from sagittal.control.time_varying import phase_samples  # it builds on this module

    alpha = _release_blend(q.shape[1], phase_samples(design_mask), trailing_release)
    return (lead_channel,
            _weighed(f"{trailing} trailing leg's stance design on its toe (share α)", stance, alpha),
            _weighed(f"{trailing} trailing leg's swing design (share 1 − α)", swing, 1.0 - alpha))


def _trailing_stance_channel(design: FullModel, q: FloatArray, qd: FloatArray, tau: FloatArray,
                             trailing: str, grid_points: int, sample_time_s: float | None,
                             bandwidth_hz: float, design_mask: np.ndarray, integral_fraction: float
                             ) -> TrackingChannel:
    """The trailing leg's stance design on its own foot (:func:`double_support_channels`)."""
    grid = _design_grid(_design_steps(design, trailing, q.shape[1], design_mask), grid_points, "constrained")
    weights = _rolling_stance_weights(design, q, qd, tau, trailing, int(grid[0]), bandwidth_hz,
                                      integral_fraction)
    h = 1e-3 if sample_time_s is None else float(sample_time_s)
    return _constrained_stance_channel(design, q, qd, tau, trailing, grid, grid.astype(float), weights,
                                       sample_time_s, h)


def _release_blend(n: int, steps: np.ndarray, release: float) -> FloatArray:
    """α (n,) of :func:`double_support_channels`: the smoothstep on the phase's ``steps``, 0 elsewhere."""
    alpha = np.zeros(n)
    elapsed = (steps - steps[0]) / max(1, steps[-1] - steps[0])
    x = np.clip(1.0 - elapsed / release, 0.0, 1.0)
    alpha[steps] = x * x * (3.0 - 2.0 * x)
    return alpha


def _weighed(name: str, channel: TrackingChannel, share: FloatArray) -> TrackingChannel:
    """``channel`` with its gains times ``share`` (N,) per step, its sampled model its own."""
    return TrackingChannel(name, channel.output, channel.torque_map, share[:, None, None] * channel.gains,
                           channel.y_desired, channel.y_rate_desired, channel.outside, channel.transition,
                           channel.input_matrix)


def _design_grid(candidates: np.ndarray, grid_points: int,
                 stance_design: str) -> np.ndarray:
    """``grid_points`` scheduling steps spread evenly over the candidate steps (the arguments
    checked)."""
    if grid_points < 2 or grid_points > candidates.size:
        raise ParameterError("grid_points", grid_points, f"an integer in 2 … {candidates.size}")
    if stance_design not in ("reduced", "constrained"):
        raise ParameterError("stance_design", stance_design, "'reduced' or 'constrained'")
    return candidates[np.unique(np.linspace(0, candidates.size - 1, grid_points).round().astype(int))]


def _weight_pair(weights: LqrWeights | WeightPair) -> WeightPair:
    """The (stance, swing) weights: one LqrWeights for both, or a pair as given."""
    if isinstance(weights, LqrWeights):
        return weights, weights
    if (isinstance(weights, tuple) and len(weights) == 2
            and all(isinstance(w, LqrWeights) for w in weights)):
        return weights
    raise ParameterError("weights", weights, "LqrWeights, or a (stance, swing) pair of them")


def _swing_channel(design: FullModel, q: FloatArray, qd: FloatArray, tau_nominal: FloatArray,
                   stance: str, grid: np.ndarray, phase: FloatArray, swing_w: LqrWeights,
                   sample_time_s: float | None, h: float) -> TrackingChannel:
    """The swing leg's channel (the leg other than ``stance``): the full model's rows of that leg."""
    swing = "left" if stance == "right" else "right"
    joints_full = leg_joints(design, swing)
    schedule_full = design_schedule(design, q[:, grid], qd[:, grid], tau_nominal[:, grid], phase,
                                    joints_full, swing_w, sample_time_s=sample_time_s)
    C_swing = np.zeros((3, _NQ))
    E_swing = np.zeros((_NU, 3))
    for col, index in enumerate(joints_full):
        C_swing[col, _FREE + index] = 1.0
        E_swing[index, col] = 1.0
    y = C_swing @ q
    return TrackingChannel(f"{swing} swing leg (full model rows)", C_swing, E_swing,
                           *channel_tracks(schedule_full, y, C_swing @ qd, h))


def leg_joint_errors(q: FloatArray, q_desired: FloatArray) -> FloatArray:
    """Errors of the six leg joints (right ankle, knee, hip, left ankle, knee, hip) [rad],
    shape (6, ...) for q of shape (13, ...)."""
    rows = [_FREE + j for j in (*_LEG_JOINTS["right"], *_LEG_JOINTS["left"])]
    return np.asarray(q)[rows] - np.asarray(q_desired)[rows]


def pid_gains(inertia: FloatArray, bandwidth_hz: float, damping_ratio: float
              ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(K_p, K_d, K_i) per joint of the independent-joint PID: a decoupled second-order design on
    each joint's inertia I, K_p = I ω², K_d = 2 ζ I ω, K_i = K_p ω / 10 (ω = 2π · bandwidth)."""
    w = 2.0 * np.pi * bandwidth_hz
    inertia_ = np.asarray(inertia, dtype=float)
    kp = inertia_ * w * w
    return kp, 2.0 * damping_ratio * inertia_ * w, kp * w / 10.0


def leg_pid_torques(gains: tuple[FloatArray, FloatArray, FloatArray], zeta: FloatArray, q: FloatArray,
                    v: FloatArray, q_desired: FloatArray, v_desired: FloatArray, dt_s: float) -> FloatArray:
    """τ (10,) of the independent-joint PID on the six leg joints (arms 0), from the joint errors
    e = q_j − q_j,d; ``zeta`` (10,), the integrals, is advanced in place by dt e."""
    kp, kd, ki = gains
    e = q[_FREE:] - q_desired[_FREE:]
    de = v[_FREE:] - v_desired[_FREE:]
    tau = np.zeros(_NU)
    legs = list(_LEGS)
    tau[legs] = -(kp[legs] * e[legs] + kd[legs] * de[legs] + ki[legs] * zeta[legs])
    zeta += dt_s * e
    return tau


def computed_torques(model: FullModel, q: FloatArray, v: FloatArray, q_desired: FloatArray,
                     v_desired: FloatArray, a_desired: FloatArray, contacts: list[FootContact],
                     bandwidth_hz: float, damping_ratio: float) -> FloatArray:
    """τ (10,) of computed-torque PD on ``model`` with the stance ``contacts`` (arms not driven).

    The commanded leg accelerations a_c = q̈_d + K_d (q̇_d − q̇) + K_p (q_d − q) (K_p = ω²,
    K_d = 2 ζ ω) through the constrained dynamics at the measured state, the arms passive
    (zero torque): with q̈ = a₀ + B τ (:func:`~sagittal.model.contact.constrained_torque_maps`),
    the leg torques solve B_legs τ_legs = a_c − a₀,legs — exactly on one flat foot; on two feet,
    a closed chain, the leg accelerations nearest a_c the chain allows, by the least torques
    (least squares, least norm). The arms' desired accelerations are not commanded: inverse
    dynamics of a whole desired acceleration would compute the torques for arm motions the
    undriven arms do not make (default gait from single support: the swing foot then lands
    10 ms early and the walk falls within its first cycle).
    """
    q, v = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(v, dtype=float)
    w = 2.0 * np.pi * bandwidth_hz
    joints, rows = list(_LEGS), [_FREE + j for j in _LEGS]
    commanded = (a_desired[rows] + 2.0 * damping_ratio * w * (v_desired[rows] - v[rows])
                 + w * w * (q_desired[rows] - q[rows]))
    maps = constrained_torque_maps(model, q, v, contacts)
    tau = np.zeros(_NU)
    # The closed chain's B_legs has rank 4 of 6: its rounding-level singular values cut, not inverted.
    tau[joints] = np.linalg.lstsq(maps.acceleration_map[np.ix_(rows, joints)],
                                  commanded - maps.acceleration[rows], rcond=1e-9)[0]
    return tau
