"""Single support by a finite-horizon, time-varying LQR of the whole body on its rolling stance foot.

On a rolling sole the single-support body is underactuated by one: the ground carries no moment,
so the rotation of the whole body about its contact is driven only through the joints' reaction
and the centre of pressure the foot's rolling puts under it. A design that holds that rotation
(the stance leg's channel of :func:`~sagittal.control.tracking.single_support_channels` with
``stance_design="constrained"``: its trunk a held coordinate) tracks the joints and lets the body
lean: measured on the synthesized rolling walk, the trunk drifts at a constant rate through each
single support (−0.05 → −0.44° over 0.35 s), the swing foot lands early and the walk falls in its
second step. A frozen-time LQR of the whole body corrects the lean greedily at each point, as if
the point's model held for ever; over a single support of 0.4 s, in which the body passes from
behind its contact to ahead of it, that is not so.

This design (the paper's eqs. 20–23 on the stance manifold, its §2.2.4 single support "on the
constrained model including the foot's rolling") takes the whole motion of the phase into
account:

* **Model.** At every sample k of the single support, the contact-constrained full model on its
  rolling stance foot (:func:`~sagittal.control.constrained_dynamics.linearise_minimal`) in the
  minimal coordinates s = (trunk, leg joints[, arm joints]), the inputs the leg (and arm)
  torques, everything else held at its nominal value; sampled with the control period under a
  zero-order hold, (A_k, B_k). It is linearised every ``every`` samples and interpolated between.
* **Cost.** Σ_k (x_kᵀ Q_k x_k + u_kᵀ R u_k) over the phase, x the angle and rate errors: Bryson
  weights as :func:`~sagittal.control.gain_design.bandwidth_weights` (1° and 1°·ω of rate, ω the
  bandwidth; each torque's weight from its joint's effective inertia at the phase's first sample
  and the bandwidth), the
  trunk's angle weighted ``trunk_weight`` times a joint's; optionally (``landing_height_m`` > 0)
  over the phase's last ``landing_window_s`` the swing sole's height above the floor too (its
  lowest point, linearised on the stance manifold): what decides the landing's time is that
  height, which the joint angles' weights spread over every coordinate. Measured, undisturbed
  walk, 10 cycles, at 3 mm: ankle RMS 0.26 → 0.19°, the vertical ground force against Winter's
  plate 0.154 → 0.157 BW RMS (r 0.944 → 0.942); under the paper's disturbances ankle
  1.37/1.40 → 1.35/1.37°; of 20 hip pushes (undisturbed, 3 cycles) 18 survived against 19.
  Off by default.
* **Horizon.** The Riccati recursion P_k = Q + A_kᵀ P_{k+1} (A_k − B_k K_k),
  K_k = (R + B_kᵀ P_{k+1} B_k)⁻¹ B_kᵀ P_{k+1} A_k runs backward from the phase's end, where P is
  the infinite-horizon (discrete algebraic Riccati) solution of the last sample's model.
* **Integral action** (``integral_fraction`` f > 0; the paper's eq. 25): the leg joints'
  integrals ζ = ∫ (θ − θ_d) dt in the state, ζ_{k+1} = ζ_k + h θ̃_k, weighted q_θ (f ω)²
  (:func:`~sagittal.control.gain_design.integral_weight`). The trunk's is not: the joints are
  one input fewer than the trunk and the joints, and a body standing on a rolling foot holds no
  constant trunk error with constant joint errors, so a trunk integral would make the augmented
  pair unstabilisable. Nor are the arms' (with ``arms``): the double supports' designs are the
  legs', so an arm's integral would grow unopposed there (measured, the paper's scenario with
  the arms modelled: ankle RMS 2.70/2.67° with the arms' integrals, 1.88/2.39° without).
  The integrals are the walk's one shared ∫ (q − q_d) dt
  (:attr:`~sagittal.control.walk_controller.WalkController.shared_integral`), carried through
  every phase. With f = 0 (the function's default) there are no integrators, as the horizon's
  end at the landing would suggest: over a 0.4 s phase a corner near 1 rad/s does nothing.

Measured on the undisturbed walk (``sagittal walk --disturbances none``: contact plant, two-arc
soles, a gait whose heel comes down at 0.2 m/s, this single support and the double support of
``stance_design="constrained"``): 10 cycles, ankle RMS 0.26/0.26° from the second (0.21/0.17°
with integral action at 0.1 of the bandwidth, ``--integral-fraction 0.1``); with the
constrained stance throughout (``--stance-design constrained``) it falls at 4.3 s. Under the
paper's disturbances (noise seed 0) the integral action cuts the ankle's RMS from 1.37/1.40° to
0.92/0.99° at 0.1 and 0.74/0.78° at 0.15, and it costs push robustness: the largest push at mid
single support falls from 6.5/8.5 N·s (forward/backward) to 3.5/3.0 and 4.0/2.0 N·s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import scipy.linalg

from sagittal.control.cycle_table import SampledMotion
from sagittal.control.error_dynamics import ErrorDynamics, leg_joints
from sagittal.control.gain_design import discretise, integral_weight
from sagittal.control.tracking import TrackingChannel, rolling_stance_point
from sagittal.conventions import FloatArray, FullCoordinate, FullJoint, Side
from sagittal.errors import ParameterError
from sagittal.model.planar import FullModel

__all__ = ["finite_horizon_gains", "phase_samples", "time_varying_stance_channel"]

_DEG = math.pi / 180.0
_ANGLE_WEIGHT = 1.0 / _DEG**2  # Bryson's: an acceptable joint-angle error of 1°
_NQ, _NU = 13, 10
_FIRST_JOINT = int(FullCoordinate.RIGHT_HIP)  # joint j's coordinate is _FIRST_JOINT + j
_LEG_JOINTS = 6  # the state's first joints (right leg, left leg): those with integral action


def phase_samples(mask: np.ndarray) -> np.ndarray:
    """The samples of one phase in time order, shape (K,): those of ``mask`` (bool (N,)), a run
    that may wrap around the cycle's end (then its tail first)."""
    idx = np.flatnonzero(np.asarray(mask, dtype=bool))
    if idx.size == 0:
        raise ParameterError("mask", "empty", "at least one sample of the phase")
    gaps = np.flatnonzero(np.diff(idx) > 1)
    if gaps.size > 1 or (gaps.size == 1 and not (idx[0] == 0 and idx[-1] == mask.size - 1)):
        raise ParameterError("mask", f"{gaps.size + 1} runs", "one run of samples (a single phase)")
    return np.concatenate([idx[gaps[0] + 1:], idx[:gaps[0] + 1]]) if gaps.size else idx


def finite_horizon_gains(A: FloatArray, B: FloatArray, Q: FloatArray, R: FloatArray,
                         P_end: FloatArray) -> FloatArray:
    """K_k of the discrete finite-horizon LQR (module docstring), shape (K, m, n); Q of shape
    (n, n), or (K, n, n) per step.

    Parameters
    ----------
    A : ndarray, shape (K, n, n)
    B : ndarray, shape (K, n, m)
        The sampled models along the horizon.
    Q : ndarray, shape (n, n) or (K, n, n)
    R : ndarray, shape (m, m)
        Per-step weights (positive semi-definite, positive definite).
    P_end : ndarray, shape (n, n)
        The cost-to-go after the last step.
    """
    P = np.asarray(P_end, dtype=float)
    Qk = np.broadcast_to(Q, (A.shape[0], *np.shape(Q)[-2:]))
    gains = np.empty((A.shape[0], B.shape[2], A.shape[1]))
    for k in range(A.shape[0] - 1, -1, -1):
        BtP = B[k].T @ P
        gains[k] = np.linalg.solve(R + BtP @ B[k], BtP @ A[k])
        P = Qk[k] + A[k].T @ P @ (A[k] - B[k] @ gains[k])
        P = 0.5 * (P + P.T)
    return gains


def _models(design: FullModel, motion: SampledMotion, tau: FloatArray, stance: str,
            samples: np.ndarray, state: list[int], joints: list[int], h: float, every: int
            ) -> tuple[FloatArray, FloatArray, ErrorDynamics]:
    """(A_k, B_k) at every sample of the phase, linearised every ``every`` samples and linearly
    interpolated between; and the first sample's linearisation."""
    points = list(range(0, samples.size, every))
    if points[-1] != samples.size - 1:
        points.append(samples.size - 1)
    linear = [rolling_stance_point(design, motion.q, motion.qd, tau, stance, int(samples[p]), joints, state)
              for p in points]
    At, Bt = zip(*(discretise(ed.A_total, ed.b, h) for ed in linear), strict=True)
    k = np.arange(samples.size)
    j = np.clip(np.searchsorted(points, k, side="right") - 1, 0, len(points) - 2)
    f = ((k - np.asarray(points)[j]) / np.diff(points)[j])[:, None, None]
    A = (1.0 - f) * np.stack(At)[j] + f * np.stack(At)[j + 1]
    B = (1.0 - f) * np.stack(Bt)[j] + f * np.stack(Bt)[j + 1]
    return A, B, linear[0]


def _landing_costs(design: FullModel, motion: SampledMotion, stance: str, samples: np.ndarray,
                   state: list[int], Q: FloatArray, h: float, height_m: float, window_s: float) -> FloatArray:
    """Q_k (K, n, n): Q, plus over the last ``window_s`` the swing sole's height at ``height_m``:
    its gradient in the minimal coordinates g = (∂y/∂q) Φ, Φ = ∂q/∂s on the stance manifold
    (:func:`~sagittal.control.constrained_dynamics.manifold_basis`), ∂y/∂q the rate of
    :func:`~sagittal.model.contact.lowest_sole_point`'s height per unit rate of each coordinate."""
    from sagittal.control.constrained_dynamics import manifold_basis
    from sagittal.model.contact import FootContact, lowest_sole_point_rate

    swing = Side.LEFT if stance == "right" else Side.RIGHT
    m = len(state)
    costs = np.broadcast_to(Q, (samples.size, *Q.shape)).copy()
    if height_m == 0.0:
        return costs
    # The basis is over a whole set of minimal coordinates: the state's, then any it holds (the arms'
    # with arms=False), whose columns the state's do not depend on.
    held = [int(c) for c in FullCoordinate if c > FullCoordinate.HIP_Y and int(c) not in state]
    for k in range(max(0, samples.size - round(window_s / h)), samples.size):
        q = np.ascontiguousarray(motion.q[:, samples[k]])
        basis = manifold_basis(design, q, [FootContact.at(design, q, stance, "rolling")],  # type: ignore[arg-type]
                               coordinates=[*state, *held])
        dy_dq = np.array([lowest_sole_point_rate(design, q, e, swing) for e in np.eye(_NQ)])
        g = (dy_dq @ basis)[:m]
        costs[k, :m, :m] += np.outer(g, g) * h / height_m**2
    return costs


def _with_integrals(A: FloatArray, B: FloatArray, costs: FloatArray, h: float,
                    weight: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The pairs and costs (K, ·, ·) with the leg joints' integrals appended to the state (trunk,
    joints; rates), ζ_{k+1} = ζ_k + h θ̃_k, each weighted ``weight`` h; unchanged at weight 0."""
    if weight == 0.0:
        return A, B, costs
    K, n, nu = B.shape
    ni = _LEG_JOINTS  # the legs' integrals: the state's joints start with the six leg joints
    A_aug = np.zeros((K, n + ni, n + ni))
    A_aug[:, :n, :n] = A
    A_aug[:, n:, n:] = np.eye(ni)
    A_aug[:, n:, 1:1 + ni] = h * np.eye(ni)  # the state's angles are the trunk, then the joints
    B_aug = np.concatenate([B, np.zeros((K, ni, nu))], axis=1)
    Q_aug = np.zeros((K, n + ni, n + ni))
    Q_aug[:, :n, :n] = costs
    Q_aug[:, n:, n:] = weight * h * np.eye(ni)
    return A_aug, B_aug, Q_aug


def _weights(first: ErrorDynamics, n_joints: int, h: float, bandwidth_hz: float,
             trunk_weight: float) -> tuple[FloatArray, FloatArray]:
    """Per-step (Q, R) of the module docstring: the state is (trunk, joints), the inputs the joints."""
    m = n_joints + 1
    inverse_inertia = np.abs(first.b[m + 1 + np.arange(n_joints), np.arange(n_joints)])
    w = 2.0 * math.pi * bandwidth_hz
    angle = np.full(m, _ANGLE_WEIGHT)
    angle[0] *= trunk_weight
    Q = np.diag(np.concatenate([angle, np.full(m, 1.0 / (_DEG * w) ** 2)])) * h
    R = np.diag(inverse_inertia**2 / (_DEG**2 * w**4)) * h
    return Q, R


def time_varying_stance_channel(design: FullModel, motion: SampledMotion, tau: FloatArray, stance: str,
                                mask: np.ndarray, sample_time_s: float = 1e-3, bandwidth_hz: float = 12.0,
                                trunk_weight: float = 10.0, arms: bool = True, every: int = 5,
                                landing_height_m: float = 0.0, landing_window_s: float = 0.08,
                                integral_fraction: float = 0.0) -> TrackingChannel:
    """The single support's channel: the whole body's finite-horizon LQR (module docstring).

    Parameters
    ----------
    design : FullModel
        The controller's model.
    motion : SampledMotion
        The desired motion on its N samples (the control period apart).
    tau : ndarray, shape (10, N)
        Its nominal torques [N·m].
    stance : {"right", "left"}
    mask : ndarray of bool, shape (N,)
        The samples of this single support (one run, possibly across the cycle's end).
    sample_time_s : float
        The control period [s].
    bandwidth_hz : float
        For the torque weights.
    trunk_weight : float
        The trunk angle's weight over a joint angle's.
    arms : bool
        The arm joints in the state and their torques among the inputs; else held (at their
        nominal angles in the design, their nominal torques in the walk).
    every : int
        Linearise every this many samples (interpolated between).
    landing_height_m, landing_window_s : float
        The swing sole's height weighted at this scale [m] (0, default: not weighted) over the
        phase's last this many seconds (module docstring).
    integral_fraction : float
        The leg joints' integral action at this fraction of the bandwidth (module docstring).

    Returns
    -------
    TrackingChannel
        Outputs the trunk and the joints; gains on the phase's samples (the first sample's
        elsewhere), the trunk's and the arms' integral columns zero (all of them with
        ``integral_fraction`` 0); the sampled model for the delay predictor.
    """
    _check_settings(stance, trunk_weight, every, landing_height_m, landing_window_s)
    joints = [int(j) for j in (*leg_joints(design, "right"), *leg_joints(design, "left"))]
    if arms:
        joints += [int(j) for j in FullJoint if int(j) not in joints]
    state = [int(FullCoordinate.TRUNK), *(_FIRST_JOINT + j for j in joints)]
    samples = phase_samples(mask)
    if samples.size < 2:
        raise ParameterError("mask", int(samples.size), "a single support of at least 2 samples")
    h = float(sample_time_s)
    A, B, first = _models(design, motion, tau, stance, samples, state, joints, h, every)
    Q, R = _weights(first, len(joints), h, bandwidth_hz, trunk_weight)
    costs = _landing_costs(design, motion, stance, samples, state, Q, h, landing_height_m, landing_window_s)
    integral = integral_weight(_ANGLE_WEIGHT, bandwidth_hz, integral_fraction)
    A_aug, B_aug, costs = _with_integrals(A, B, costs, h, integral)
    P_end = scipy.linalg.solve_discrete_are(A_aug[-1], B_aug[-1], costs[-1], R)
    K = finite_horizon_gains(A_aug, B_aug, costs, R, P_end)
    return _channel(f"{stance} single support (whole body, time-varying LQR)", motion.samples, samples,
                    state, joints, K, A, B, h, motion)


def _check_settings(stance: str, trunk_weight: float, every: int, landing_height_m: float,
                    landing_window_s: float) -> None:
    """:func:`time_varying_stance_channel`'s settings, or a ParameterError naming the bad one."""
    if stance not in ("right", "left"):
        raise ParameterError("stance", stance, "'right' or 'left'")
    if not (math.isfinite(trunk_weight) and trunk_weight > 0.0):
        raise ParameterError("trunk_weight", trunk_weight, "a weight > 0")
    if not (isinstance(every, int) and every >= 1):
        raise ParameterError("every", every, "a whole number of samples >= 1")
    for name, value in (("landing_height_m", landing_height_m), ("landing_window_s", landing_window_s)):
        if not (math.isfinite(value) and value >= 0.0):
            raise ParameterError(name, value, "a number >= 0")


def _channel(name: str, n: int, samples: np.ndarray, state: Sequence[int], joints: Sequence[int],
             K: FloatArray, A: FloatArray, B: FloatArray, h: float, motion: SampledMotion) -> TrackingChannel:
    """The channel on all N samples: outputs y = C q of the state's coordinates, inputs E u onto
    the joints; x = (errors, rates, integrals), K's integral columns (if any) on the joints'."""
    m, nu = len(state), len(joints)
    C = np.zeros((m, _NQ))
    C[np.arange(m), list(state)] = 1.0
    E = np.zeros((_NU, nu))
    E[list(joints), np.arange(nu)] = 1.0
    gains = np.zeros((n, nu, 3 * m))
    transition = np.broadcast_to(np.eye(3 * m), (n, 3 * m, 3 * m)).copy()
    inputs = np.zeros((n, 3 * m, nu))
    order = np.concatenate([samples, np.setdiff1d(np.arange(n), samples)])
    source = np.concatenate([np.arange(samples.size), np.zeros(n - samples.size, dtype=int)])
    for i, k in zip(order, source, strict=True):
        gains[i, :, :2 * m] = K[k, :, :2 * m]
        if K.shape[2] > 2 * m:  # integral action: the legs' integrals (the trunk's and arms' none)
            gains[i, :, 2 * m + 1:2 * m + 1 + _LEG_JOINTS] = K[k, :, 2 * m:]
        transition[i, :2 * m, :2 * m] = A[k]
        transition[i, 2 * m:, :m] = h * np.eye(m)  # the integrals advance with the errors
        inputs[i, :2 * m] = B[k]
    return TrackingChannel(name, C, E, gains, C @ motion.q, C @ motion.qd, np.zeros(n, dtype=bool),
                           transition, inputs)
