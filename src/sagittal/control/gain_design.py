"""Integral augmentation (eq. 25) and LQR gains at one scheduling point.

The paper augments the error state ξ̃ of eq. (23) with integrators of the joint-angle errors
(ankle, knee, hip of one leg: three integrators) so that the scheduled controller removes steady
errors. Here ζ̇ = θ̃ = C_θ ξ̃ with C_θ the :attr:`~sagittal.control.error_dynamics.ErrorDynamics.
angle_output` of the linearisation: three per leg in the per-leg form, one per actuated joint in
the whole-system form. With ξ_aug = (ξ̃, ζ) and the matrix of the error dynamics at fixed τ̄,
A_total = A + b_d·τ̄ (eq. 23)::

    ξ̇_aug = A_aug ξ_aug + B_aug τ̃,   A_aug = [[A_total, 0], [C_θ, 0]],   B_aug = [[b], [0]],

and the correction is τ̃ = −K ξ_aug. K minimises ∫ (ξ_augᵀ Q ξ_aug + τ̃ᵀ R τ̃) dt:
K = R⁻¹ B_augᵀ P with P the stabilising solution of the continuous algebraic Riccati equation
AᵀP + PA − P B R⁻¹ Bᵀ P + Q = 0 (scipy.linalg.solve_continuous_are).

Weights (:class:`LqrWeights`). Q = blockdiag(Q_angle, Q_rate, Q_integral) over the state's angle
errors, rate errors and integral states; R over the torque corrections. Each is given as a scalar
(times the identity), a vector (the diagonal) or a full matrix. The defaults follow Bryson's rule
(weight = 1 / acceptable value²): 1° of angle error, 10°/s of rate error, 1°·s of integrated
error, 10 N·m of torque correction; i.e. Q_angle = 3283 rad⁻², Q_rate = 32.83 (rad/s)⁻²,
Q_integral = 3283 (rad·s)⁻², R = 0.01 (N·m)⁻². In the whole-system form of the full model the
"angles" include the base coordinates (metres for hip x, y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.linalg

from sagittal.control.error_dynamics import ErrorDynamics
from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError, SagittalError

__all__ = ["GainDesignError", "LqrDesign", "LqrWeights", "augment", "bandwidth_weights", "design_lqr",
           "discretise", "integral_weight"]

_DEG = math.pi / 180.0


class GainDesignError(SagittalError, ValueError):
    """A linear design with no stabilising solution: an uncontrollable (not stabilisable) or
    undetectable mode, or a Riccati solution that does not stabilise. Names the mode."""


@dataclass(frozen=True)
class LqrWeights:
    """The LQR weights of the augmented error state (module docstring); settable per block.

    Attributes
    ----------
    angle : float, array (m_q,) or (m_q, m_q)
        On the angle (coordinate) errors [rad⁻²]. Default 1/(1°)².
    rate : float, array (m_q,) or (m_q, m_q)
        On the rate errors [(rad/s)⁻²]. Default 1/(10°/s)².
    integral : float, array (m_a,) or (m_a, m_a)
        On the integral states ζ of eq. (25) [(rad·s)⁻²]. Default 1/(1°·s)².
    torque : float, array (m_u,) or (m_u, m_u)
        R, on the torque corrections [(N·m)⁻²], positive definite. Default 1/(10 N·m)².
    """

    angle: Any = 1.0 / _DEG**2
    rate: Any = 1.0 / (10.0 * _DEG) ** 2
    integral: Any = 1.0 / _DEG**2
    torque: Any = 1.0 / 10.0**2

    def matrices(self, n_angle: int, n_integral: int, n_input: int) -> tuple[FloatArray, FloatArray]:
        """(Q, R) for a state of n_angle angles, n_angle rates and n_integral integrators.

        Parameters
        ----------
        n_angle, n_integral, n_input : int

        Returns
        -------
        Q : ndarray, shape (2 n_angle + n_integral, 2 n_angle + n_integral)
            Symmetric positive semidefinite.
        R : ndarray, shape (n_input, n_input)
            Symmetric positive definite.

        Raises
        ------
        ParameterError
            Naming ``weights.<block>``: NaN or infinite entries, a wrong shape, a non-symmetric
            or indefinite Q block, a not positive definite R.
        """
        blocks = [_block("weights.angle", self.angle, n_angle, definite=False),
                  _block("weights.rate", self.rate, n_angle, definite=False),
                  _block("weights.integral", self.integral, n_integral, definite=False)]
        return scipy.linalg.block_diag(*blocks), _block("weights.torque", self.torque, n_input,
                                                        definite=True)


def _block(field: str, value: Any, n: int, definite: bool) -> FloatArray:
    kind = "positive definite" if definite else "positive semidefinite"
    expected = (f"a {kind} weight: a scalar, {n} diagonal entries or a symmetric ({n}, {n}) matrix, "
                "finite")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(field, value, expected) from None
    if not np.all(np.isfinite(arr)):
        raise ParameterError(field, value, expected + " (found NaN or infinity)")
    if arr.ndim == 0:
        W = float(arr) * np.eye(n)
    elif arr.shape == (n,):
        W = np.diag(arr)
    elif arr.shape == (n, n):
        W = arr
    else:
        raise ParameterError(field, value, expected + f" (got shape {arr.shape})")
    scale = max(1.0, float(np.max(np.abs(W)))) if W.size else 1.0
    if np.max(np.abs(W - W.T), initial=0.0) > 1e-12 * scale:
        raise ParameterError(field, value, expected + " (it is not symmetric)")
    W = 0.5 * (W + W.T)
    low = float(np.min(np.linalg.eigvalsh(W))) if W.size else 0.0
    if definite and low <= 1e-12 * scale:
        raise ParameterError(field, value, expected + f" (smallest eigenvalue {low:.3g})")
    if not definite and low < -1e-12 * scale:
        raise ParameterError(field, value, expected + f" (smallest eigenvalue {low:.3g})")
    return W


@dataclass(frozen=True)
class LqrDesign:
    """Gains at one scheduling point and what they give.

    Attributes
    ----------
    K : ndarray, shape (m_u, n_aug)
        τ̃ = −K ξ_aug [N·m per rad, per rad/s, per rad·s].
    P : ndarray, shape (n_aug, n_aug)
        The stabilising Riccati solution.
    A_aug : ndarray, shape (n_aug, n_aug)
        Eq. (25)'s augmented matrix [[A_total, 0], [C_θ, 0]].
    B_aug : ndarray, shape (n_aug, m_u)
    Q : ndarray, shape (n_aug, n_aug)
    R : ndarray, shape (m_u, m_u)
    closed_loop : ndarray, shape (n_aug, n_aug)
        A_aug − B_aug K; for a sampled design the discrete closed loop A_d − B_d K.
    eigenvalues : ndarray of complex, shape (n_aug,)
        Of the closed loop: [1/s] with negative real parts, or for a sampled design the
        discrete ones, inside the unit circle.
    riccati_residual : float
        max |AᵀP + PA − P B R⁻¹ Bᵀ P + Q| (sampled: |A_dᵀPA_d − P − A_dᵀPB_d K + Q_d|) over the
        largest entry of its terms.
    sample_time_s : float or None
        h of a sampled (discrete-time) design, None for a continuous one.
    """

    K: FloatArray
    P: FloatArray
    A_aug: FloatArray
    B_aug: FloatArray
    Q: FloatArray
    R: FloatArray
    closed_loop: FloatArray
    eigenvalues: npt.NDArray[np.complexfloating[Any, Any]]
    riccati_residual: float
    sample_time_s: float | None = None


def augment(dynamics: ErrorDynamics) -> tuple[FloatArray, FloatArray]:
    """Eq. (25): the integral-augmented pair (A_aug, B_aug).

    Parameters
    ----------
    dynamics : ErrorDynamics

    Returns
    -------
    A_aug : ndarray, shape (n + m_a, n + m_a)
        [[A_total, 0], [C_θ, 0]], with ζ̇ = C_θ ξ̃ the joint-angle errors.
    B_aug : ndarray, shape (n + m_a, m_u)
        [[b], [0]].
    """
    C = dynamics.angle_output
    m_a, n = C.shape
    A_aug = np.block([[dynamics.A_total, np.zeros((n, m_a))], [C, np.zeros((m_a, m_a))]])
    B_aug = np.vstack([dynamics.b, np.zeros((m_a, dynamics.n_input))])
    return A_aug, B_aug


def _pbh_defect(A: FloatArray, other: FloatArray, side: str) -> complex | None:
    """The first eigenvalue with Re ≥ 0 for which [A − λI, B] (side="right") or [A − λI; C]
    (side="left") loses rank, or None."""
    n = A.shape[0]
    scale = max(1.0, float(np.linalg.norm(A, 2)), float(np.linalg.norm(other, 2)))
    for lam in np.linalg.eigvals(A):
        if lam.real < -1e-9 * scale:
            continue
        shifted = A - lam * np.eye(n)
        test = np.hstack([shifted, other]) if side == "right" else np.vstack([shifted, other])
        s = np.linalg.svd(test, compute_uv=False)
        if s[n - 1] <= 1e-10 * scale:
            return complex(lam)
    return None


def design_lqr(dynamics: ErrorDynamics, weights: LqrWeights | None = None,
               sample_time_s: float | None = None) -> LqrDesign:
    """LQR gains of the integral-augmented error dynamics (eq. 25) at one scheduling point.

    Parameters
    ----------
    dynamics : ErrorDynamics
        From :func:`~sagittal.control.error_dynamics.linearise` or
        :func:`~sagittal.control.error_dynamics.linearise_joints`.
    weights : LqrWeights, optional
        Default :class:`LqrWeights` () (module docstring).
    sample_time_s : float, optional
        Design for a controller sampled every h seconds with its torques held between samples
        (zero-order hold; the simulation's 1 kHz loop): (A_aug, B_aug) discretised exactly,
        A_d = e^{A h}, B_d = ∫₀^h e^{A s} ds B (one matrix exponential), cost Q h, R h, gains
        from the discrete Riccati equation (scipy.linalg.solve_discrete_are). A continuous design
        sampled at 1 kHz is unstable on the light feet, whose continuous closed-loop poles reach
        −10⁴ s⁻¹ with the default weights (|1 + λh| > 1); the sampled design cannot be.

    Returns
    -------
    LqrDesign

    Raises
    ------
    ParameterError
        Bad weights (:meth:`LqrWeights.matrices`).
    GainDesignError
        (A_aug, B_aug) not stabilisable, (Q^{1/2}, A_aug) not detectable, or no stabilising
        Riccati solution; the message names the offending eigenvalue.
    """
    if not isinstance(dynamics, ErrorDynamics):
        raise ParameterError("dynamics", dynamics, "a sagittal.control.error_dynamics.ErrorDynamics")
    weights = LqrWeights() if weights is None else weights
    if not isinstance(weights, LqrWeights):
        raise ParameterError("weights", weights, "a sagittal.control.gain_design.LqrWeights")
    A_aug, B_aug = augment(dynamics)
    m_a = dynamics.angle_output.shape[0]
    Q, R = weights.matrices(dynamics.n_state // 2, m_a, dynamics.n_input)
    _check_design_problem(A_aug, B_aug, Q)
    if sample_time_s is not None:
        return _sampled_design(A_aug, B_aug, Q, R, float(sample_time_s))
    return _continuous_design(A_aug, B_aug, Q, R)


def _check_design_problem(A_aug: FloatArray, B_aug: FloatArray, Q: FloatArray) -> None:
    """Raise GainDesignError unless (A_aug, B_aug) is finite and stabilisable and (Q^{1/2}, A_aug)
    detectable (PBH tests)."""
    if not np.all(np.isfinite(A_aug)) or not np.all(np.isfinite(B_aug)):
        raise GainDesignError("the linearisation holds NaN or infinite entries")
    lam = _pbh_defect(A_aug, B_aug, "right")
    if lam is not None:
        raise GainDesignError(
            f"(A_aug, B_aug) is not stabilisable: the mode with eigenvalue {lam:.6g} is not "
            "reachable by the torques (e.g. the free base of the unconstrained full model); use a "
            "joint formulation (linearise_joints)")
    w, V = np.linalg.eigh(Q)
    Q_half = (V * np.sqrt(np.clip(w, 0.0, None))) @ V.T
    lam = _pbh_defect(A_aug, Q_half, "left")
    if lam is not None:
        raise GainDesignError(
            f"(Q^1/2, A_aug) is not detectable: the mode with eigenvalue {lam:.6g} is not weighted "
            "in Q (e.g. a zero integral or angle weight)")


def _continuous_design(A_aug: FloatArray, B_aug: FloatArray, Q: FloatArray, R: FloatArray) -> LqrDesign:
    """Gains from the continuous Riccati equation, the closed loop checked stable and the
    equation's relative residual recorded."""
    try:
        P = scipy.linalg.solve_continuous_are(A_aug, B_aug, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise GainDesignError(f"the Riccati equation has no stabilising solution: {exc}") from exc
    P = 0.5 * (P + P.T)
    K = np.linalg.solve(R, B_aug.T @ P)
    closed = A_aug - B_aug @ K
    eig = np.linalg.eigvals(closed).astype(complex)
    if not np.all(eig.real < 0.0):
        worst = eig[np.argmax(eig.real)]
        raise GainDesignError(f"the Riccati solution does not stabilise: closed-loop eigenvalue {worst:.6g}")
    terms = (A_aug.T @ P, P @ A_aug, P @ B_aug @ K, Q)
    residual = float(np.max(np.abs(terms[0] + terms[1] - terms[2] + terms[3]))
                     / max(float(np.max(np.abs(t))) for t in terms))
    return LqrDesign(K, P, A_aug, B_aug, Q, R, closed, eig, residual)


def discretise(A: FloatArray, B: FloatArray, h: float) -> tuple[FloatArray, FloatArray]:
    """Zero-order-hold discretisation: A_d = e^{A h}, B_d = ∫₀^h e^{A s} ds B (one exponential of
    the block matrix [[A, B], [0, 0]] h).

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    h : float
        Sample time [s].

    Returns
    -------
    A_d : ndarray, shape (n, n)
    B_d : ndarray, shape (n, m)
    """
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    E = scipy.linalg.expm(block * h)
    return E[:n, :n], E[:n, n:]


def _sampled_design(A: FloatArray, B: FloatArray, Q: FloatArray, R: FloatArray, h: float) -> LqrDesign:
    """Discrete-time LQR of the zero-order-hold sampled pair (:func:`design_lqr`)."""
    if not (math.isfinite(h) and h > 0.0):
        raise ParameterError("sample_time_s", h, "a sample time > 0 [s]")
    Ad, Bd = discretise(A, B, h)
    Qd, Rd = Q * h, R * h
    try:
        P = scipy.linalg.solve_discrete_are(Ad, Bd, Qd, Rd)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise GainDesignError(f"the discrete Riccati equation has no stabilising solution: {exc}") from exc
    P = 0.5 * (P + P.T)
    K = np.linalg.solve(Rd + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    closed = Ad - Bd @ K
    eig = np.linalg.eigvals(closed).astype(complex)
    if not np.all(np.abs(eig) < 1.0):
        worst = eig[np.argmax(np.abs(eig))]
        raise GainDesignError(f"the sampled Riccati solution does not stabilise: eigenvalue {worst:.6g}")
    terms = (Ad.T @ P @ Ad, P, Ad.T @ P @ Bd @ K, Qd)
    residual = float(np.max(np.abs(terms[0] - terms[1] - terms[2] + terms[3]))
                     / max(float(np.max(np.abs(t))) for t in terms))
    return LqrDesign(K, P, A, B, Q, R, closed, eig, residual, h)


def bandwidth_weights(dynamics: ErrorDynamics, bandwidth_hz: float = 5.0,
                      base: LqrWeights | None = None, integral_fraction: float = 0.0) -> LqrWeights:
    """Weights that put every joint's loop at one bandwidth, well damped.

    With Bryson's default weights a torque error of 10 N·m costs the same on every joint, so the
    light feet (inertia ~5e-3 kg·m²) get poles at −10⁴ s⁻¹ and the heavy stance ankle slow ones:
    too fast for a 1 kHz controller with a few milliseconds of sensor delay. For one joint of
    inertia I, LQR on (angle weight q_θ, rate weight q_ω, torque weight r) closes the loop
    s² + √(2√(q_θ/r)/I + q_ω/(r I²)) s + √(q_θ/r)/I. So

    * r_j = q_θ / (I_j² ω⁴) puts each joint's natural frequency at ω = 2π · ``bandwidth_hz``,
      I_j = 1 / b_jj from the linearisation's input matrix (the joint's effective inverse
      inertia, the others held);
    * q_ω = q_θ / ω² (Bryson's rule with the acceptable rate error ω times the acceptable angle
      error) makes the damping ratio √3/2 at every bandwidth. A rate weight kept fixed instead
      (1/(10°/s)²) adds q_ω ω⁴/q_θ to the damping term: above ~2 Hz the loop splits into a fast
      pole and a slow one pinned near (10°/s)/1° = 10 s⁻¹, whatever the bandwidth;
    * with ``integral_fraction`` f > 0, q_ζ = q_θ (f ω)² (Bryson's rule with the acceptable
      integral error 1° over 1/(f ω) seconds): the integral action's corner at f times the
      bandwidth, whatever the bandwidth (:func:`integral_weight`). Else ``base``'s integral
      weight (default 1/(1°·s)²: a corner near 1 rad/s, integral action too slow to act on a
      stride's torque bias).

    Parameters
    ----------
    dynamics : ErrorDynamics
        A joint-subset linearisation (the scale is read at this point and kept constant).
    bandwidth_hz : float
        Target loop bandwidth [Hz] (default 5 Hz: 9° of phase lag from a 5 ms delay).
    base : LqrWeights, optional
        The angle and integral weights (scalars; default :class:`LqrWeights` ()).
    integral_fraction : float
        The integral action's corner as a fraction of the bandwidth (>= 0; 0: ``base``'s).

    Returns
    -------
    LqrWeights
        ``base`` with the rate weight q_θ / ω² [(rad/s)⁻²], the torque weight the diagonal
        r_j [(N·m)⁻²] and, with ``integral_fraction``, the integral weight q_θ (f ω)²
        [(rad·s)⁻²].
    """
    base = LqrWeights() if base is None else base
    if not (math.isfinite(bandwidth_hz) and bandwidth_hz > 0.0):
        raise ParameterError("bandwidth_hz", bandwidth_hz, "a bandwidth > 0 [Hz]")
    angle = np.array(base.angle, dtype=float)
    if angle.ndim != 0:
        raise ParameterError("base.angle", base.angle, "a scalar angle weight for bandwidth_weights")
    m = dynamics.n_state // 2
    inverse_inertia = np.abs(np.diag(dynamics.b[m:, :]))
    if np.any(inverse_inertia <= 0.0) or not np.all(np.isfinite(inverse_inertia)):
        raise ParameterError("dynamics", "b",
                             "a joint-subset linearisation with a nonzero input on each joint")
    w = 2.0 * math.pi * bandwidth_hz
    torque = float(angle) * inverse_inertia**2 / w**4
    integral = (base.integral if integral_fraction == 0.0
                else integral_weight(float(angle), bandwidth_hz, integral_fraction))
    return LqrWeights(base.angle, float(angle) / w**2, integral, torque)


def integral_weight(angle_weight: float, bandwidth_hz: float, integral_fraction: float) -> float:
    """q_ζ = q_θ (f ω)² [(rad·s)⁻²], ω = 2π · ``bandwidth_hz``: the integral action's corner at
    f = ``integral_fraction`` times the bandwidth (:func:`bandwidth_weights`).

    For one joint of inertia I with the bandwidth's angle, rate and torque weights, the integral
    pole sits near −f ω and the integral gain k_i ≈ f ω k_p, so a torque bias of frequency
    ω_b ≪ f ω is cut by about ω_b / (f ω) against the loop without it.

    Raises
    ------
    ParameterError
        ``integral_fraction`` not a number in [0, 1].
    """
    if not (math.isfinite(integral_fraction) and 0.0 <= integral_fraction <= 1.0):
        raise ParameterError("integral_fraction", integral_fraction, "a fraction of the bandwidth in [0, 1]")
    return angle_weight * (integral_fraction * 2.0 * math.pi * bandwidth_hz) ** 2
