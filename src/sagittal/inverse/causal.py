"""Causal inverse plant: eq. (13) fed by an exponentially convergent derivative estimator (§2.2.2).

The inverse plant (paper eq. 13, with the model's friction kept)

    τ = D⁻¹ (M(q_d) q̈_d + C(q_d, q̇_d) q̇_d + G(q_d) + B q̇_d)

needs q̇_d and q̈_d, i.e. future samples of the desired motion (the paper: "the derivatives of the
desired trajectories include the points placed at future time instants, which makes the control
system noncausal"). The paper answers with "an estimator by setting up a Hurwitz polynomial",
stabilised by back-stepping so that the inverse plant "will unconditionally provide the nominal
torques ... and the rate of the convergence toward the nominal torques will be exponential"; the
stabilised equations are not printed. This module builds such an inverse plant from the samples
q_d(t_k), k ≤ now, alone.

Estimator: an observer of the signal's own generator (internal model)
----------------------------------------------------------------------
Each desired angle is modelled as the output of a known linear *exosystem* (the same for every
joint) — a :class:`SignalModel`::

    ẇ = S w,   q_d = C w,   q̇_d = C S w,   q̈_d = C S² w,
    S = blockdiag(J_m, Ω_1, …, Ω_H),   J_m = m-integrator chain,   Ω_k = [[0, kω], [−kω, 0]],

so q_d = (polynomial of degree < m) + Σ_k a_k cos kωt + b_k sin kωt, ω = 2π/T. The built-in gait
(:func:`~sagittal.reference.builtin.builtin_gait`) *is* such a signal with T = 0.9867 s, H = 9
(harmonics up to 9ω = 57.3 rad/s) and any m ≥ 1 (its mean), and so is any reduced-model φ made
of its joint angles. The estimator is the sampled observer (current form, at sample time Δt)::

    ŵ⁺_k = ŵ⁻_k + K (q_d,k − C ŵ⁻_k),    [q̂, q̇̂, q̈̂]_k = Γ ŵ⁺_k,  Γ = [C; CS; CS²],
    ŵ⁻_{k+1} = Φ ŵ⁺_k,   Φ = e^{SΔt}   (exact: the exosystem has no input),

and its error e_k = ŵ⁺_k − w(t_k) obeys, **exactly** (no discretisation error),

    e_{k+1} = A e_k,   A = (I − K C) Φ,   spectrum(A) = {e^{ν_j Δt}}.

The gain K is computed (:func:`design_estimator`) so that the error's characteristic polynomial
is the Hurwitz polynomial chosen below; q̂, q̇̂, q̈̂ then converge to the exact q_d, q̇_d, q̈_d
exponentially, for *any* initial state, with no steady-state error for signals of the model.

The Hurwitz polynomial, and why
-------------------------------
Every exosystem mode is moved left by the same design rate λ [1/s]:

    p(s) = Π_k ((s + λ)² + (kω)²) · c_m(s),   c_1 = s + λ,   c_3 = (s + λ)((s + λ)² + (ω/2)²)

(c_2 = (s + λ)² + (ω/2)²; the chain's poles sit between the harmonics so that no two poles
coincide). All roots have real part −λ, so p is Hurwitz and *every* mode of the error decays at
exactly e^{−λt}: no slower mode, and no Jordan block (all poles are distinct, A is
diagonalisable). With V the eigenvectors of A, κ = cond(V) (:attr:`EstimatorDesign.peaking_bound`):

    ‖e_k‖ ≤ κ e^{−λ t_k} ‖e_0‖,   and ‖V⁻¹ e‖² is a Lyapunov function that falls by e^{−2λΔt} per step.

**The choice: m = 3, H = 9, λ = 5 s⁻¹** (:data:`DEFAULT_RATE_PER_S`, Δt = 1 ms; numbers measured
with this module on the built-in gait mapped to the reduced model as in ``tests/inverse/
test_causal.py``, peak nominal torque 1933 N·m):

* *Bandwidth vs. the gait's content.* No bandwidth has to cover the gait's 57 rad/s: the internal
  model reproduces every harmonic exactly whatever λ is. What limits λ is the *spacing* of the
  modes, ω = 6.37 rad/s: separating 21 coefficients in much less than a period takes huge,
  cancelling gains. κ = 3.3e2, 1.3e3, 5.0e3, 1.7e4, 1.9e5 and ‖K‖ = 0.11, 0.23, 0.48, 0.97, 3.7
  for λ = 3, 4, 5, 6, 8 (m = 1: κ = 14, 32, 75, 1.7e2, 9.1e2); at λ = 20, κ ≈ 3e10 (unusable).
* *Noise.* White sample noise of σ = 0.1° (1.75e-3 rad) gives steady-state standard deviations
  (:meth:`EstimatorDesign.noise_std`) q̂ 0.49e-3 rad (the estimator *attenuates* the noise),
  q̇̂ 0.025 rad/s, q̈̂ 0.69 rad/s² at λ = 5 (0.36e-3, 0.013, 0.47 at λ = 3; 0.54e-3, 0.033, 1.0
  at λ = 6; 0.63e-3, 0.052, 2.2 at λ = 8), against gait accelerations of tens of rad/s². The
  torque error is then ≈ 0.5 % of the peak torque RMS (3.4 % at worst), 0.9–1.2 % of each
  joint's own peak RMS.
* *Transient.* From :meth:`CausalInversePlant.reset` (angles known, rates, accelerations and
  harmonics zero) the estimate needs about one period to separate the harmonics (the error first
  grows, as κ allows), then decays at λ (measured 4.7 s⁻¹). The torque error stays below 1 % of
  the peak torque after 1.88, 1.77, 1.71 s for λ = 4, 5, 6: past λ = 5 the transient hardly
  shortens (the period dominates) while noise and κ grow fast, so λ = 5 = 0.79 ω is the knee.
  :data:`GAIT_TRANSIENT_S` = 2.5 s is the stated, tested bound; the error then keeps falling to
  round-off (≈ 4e-6 N·m in the 6th second).
* *m = 3 rather than 1.* The chain makes offsets, ramps and parabolas (a planner shifting the
  motion slowly) part of the model: for a slow drift at 0.1 rad/s the q̈̂ error is 1.3 × the
  drift's own acceleration with m = 3 and 3.8e3 × with m = 1 (:meth:`EstimatorDesign.relative_error`),
  at the same transient and 10 % more noise.
* *Phase lag.* None in steady state for signals of the model (the error tends to 0). A change of
  the motion *within* the model (new amplitudes or offsets, same period) is a new initial error,
  forgotten at the rate λ. **Outside the model the estimator is poor**: content between the
  harmonics is badly differentiated (q̈̂ error 8.6 × at 9.5 rad/s, 1.2 × above the 9th harmonic),
  and a wrong period is the worst case: the gait played 0.5 %, 1 %, 2 % slower than the design
  period leaves 15 %, 29 %, 58 % of the peak torque as steady error. The period must be known
  (or estimated and the design redone).

**Why not a generic high-gain estimator.** The m = 3 chain alone (no harmonics: p = (s + λ)³, the
classical third-order estimator / state-variable filter, :meth:`SignalModel.generic`) reproduces
only parabolas; for a harmonic at ω ≪ λ its acceleration error is ≈ 3ω/λ of that harmonic's
acceleration (a phase lag), its angle error (ω/λ)³. On the built-in gait the steady torque error
is then 41 %, 15 %, 4.4 % of the peak torque for λ = 100, 300, 1000 s⁻¹, while the q̈̂ noise
std for σ = 0.1° is 2.4, 37, 6.2e2 rad/s² (∝ λ^2.5): no λ gives both, hence the internal model.
The generic design stays available for signals of unknown period.

Stabilisation (the paper's "back-stepping") and the torque bound
----------------------------------------------------------------
The paper does not print its back-stepping design. Here the system to stabilise is the
estimator's error e, which is linear; the output-error injection K is the stabilising feedback
(the dual of a state feedback on (Φᵀ, Cᵀ), which is where a recursive back-stepping design would
act) and the pole assignment gives the same end: global exponential stability at a chosen rate
with an explicit Lyapunov certificate. The torques then follow from eq. (13) evaluated on the
estimates, τ̂ = F(q̂, q̇̂, q̈̂) with F = :meth:`~sagittal.ReducedModel.inverse_dynamics`. F is
smooth — affine in q̈, quadratic in q̇, trigonometric in q — so on any bounded set of states it is
Lipschitz with some L_F, and since the estimates stay within κ‖Γ‖‖e_0‖ of the true trajectory,

    ‖τ̂_k − τ_k‖ ≤ L_F ‖Γ e_k‖ ≤ L_F ‖Γ‖ κ ‖e_0‖ e^{−λ t_k}:

the torques converge to the exact nominal torques exponentially at rate λ for a signal of the
model. For a signal outside it, ‖τ̂ − τ‖ is bounded by L_F times the steady derivative error of
the estimator (:meth:`EstimatorDesign.relative_error`), not zero.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import scipy.linalg

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError
from sagittal.model import FullModel, ReducedModel
from sagittal.reference.periodic import Trajectory

__all__ = [
    "DEFAULT_RATE_PER_S",
    "DEFAULT_SAMPLE_TIME_S",
    "GAIT_TRANSIENT_S",
    "CausalInversePlant",
    "CausalInverseRun",
    "EstimatorDesign",
    "SignalModel",
    "design_estimator",
    "inverse_plant_torques",
    "is_hurwitz",
    "run_causal_inverse",
]

#: Design decay rate λ of the estimator error [1/s] (module docstring: the choice).
DEFAULT_RATE_PER_S = 5.0
#: Sample time of the discrete implementation [s] (1 kHz).
DEFAULT_SAMPLE_TIME_S = 1e-3
#: From :meth:`CausalInversePlant.reset`, the torque error on the built-in gait is below 1 % of the
#: peak nominal torque after this time [s] (λ = 5 s⁻¹, 1 kHz; measured ≈ 1.8 s).
GAIT_TRANSIENT_S = 2.5


def _positive(name: str, value: object, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
            or value <= 0:
        raise ParameterError(name, value, f"a finite number > 0 ({unit})")
    return float(value)


@dataclass(frozen=True)
class SignalModel:
    """The class of desired trajectories the estimator reproduces exactly (the exosystem).

    q_d(t) = (polynomial of degree < ``polynomial_order``) + Σ_{k=1..H} a_k cos kωt + b_k sin kωt,
    ω = 2π / ``period_s``, the same model for every joint.

    Parameters
    ----------
    polynomial_order : {1, 2, 3}
        m, the length of the integrator chain: 1 = constant offset, 2 = ramps, 3 = parabolas.
    harmonics : int
        H >= 0 harmonics of the period.
    period_s : float or None
        T [s], needed when H > 0.
    """

    polynomial_order: int = 1
    harmonics: int = 0
    period_s: float | None = None

    def __post_init__(self) -> None:
        if self.polynomial_order not in (1, 2, 3) or isinstance(self.polynomial_order, bool):
            raise ParameterError("polynomial_order", self.polynomial_order, "1, 2 or 3")
        if isinstance(self.harmonics, bool) or not isinstance(self.harmonics, int) or self.harmonics < 0:
            raise ParameterError("harmonics", self.harmonics, "an integer >= 0")
        if self.harmonics > 0:
            object.__setattr__(self, "period_s", _positive("period_s", self.period_s, "s"))
        elif self.period_s is not None:
            object.__setattr__(self, "period_s", _positive("period_s", self.period_s, "s"))

    @classmethod
    def periodic(cls, period_s: float, harmonics: int, polynomial_order: int = 1) -> SignalModel:
        """A periodic motion of period T [s] with H harmonics (plus a polynomial of degree < m)."""
        return cls(polynomial_order, harmonics, period_s)

    @classmethod
    def builtin_gait(cls, polynomial_order: int = 3) -> SignalModel:
        """The built-in gait's class: T = 0.9867 s, H = 9
        (:func:`~sagittal.reference.builtin.builtin_gait`), by default with m = 3 (module docstring)."""
        from sagittal.reference.builtin import BUILTIN_HARMONICS, builtin_gait

        return cls(polynomial_order, BUILTIN_HARMONICS, builtin_gait().period_s)

    @classmethod
    def generic(cls, polynomial_order: int = 3) -> SignalModel:
        """No harmonics: the classical high-gain estimator of q, q̇, q̈ (exact for parabolas)."""
        return cls(polynomial_order, 0, None)

    @property
    def fundamental_rad_s(self) -> float | None:
        """ω = 2π/T [rad/s], or None without harmonics."""
        return None if self.period_s is None or self.harmonics == 0 else 2.0 * math.pi / self.period_s

    @property
    def n_states(self) -> int:
        """Exosystem states per joint, m + 2H."""
        return self.polynomial_order + 2 * self.harmonics

    def generator(self) -> tuple[FloatArray, FloatArray]:
        """S (n, n) and C (n,) of ẇ = S w, q = C w.

        States: the chain [p, ṗ, p̈][:m] (rad, rad/s, rad/s²), then for each harmonic k
        [h_k, ḣ_k/(kω)] (rad, rad).
        """
        m, n = self.polynomial_order, self.n_states
        S = np.zeros((n, n))
        C = np.zeros(n)
        S[np.arange(m - 1), np.arange(1, m)] = 1.0
        C[0] = 1.0
        w = self.fundamental_rad_s or 0.0
        for k in range(1, self.harmonics + 1):
            i = m + 2 * (k - 1)
            S[i, i + 1], S[i + 1, i] = k * w, -k * w
            C[i] = 1.0
        return S, C

    def design_poles(self, rate_per_s: float) -> tuple[complex, ...]:
        """Continuous-time roots ν of the estimator's characteristic polynomial [1/s].

        Each harmonic ±jkω moves to −λ ± jkω; the chain's m-fold root 0 moves to
        −λ (m = 1), −λ ± jω/2 (m = 2), −λ and −λ ± jω/2 (m = 3) with harmonics, and to the m-fold
        root −λ without them ((s + λ)^m). Conjugates are listed as pairs.
        """
        lam = _positive("rate_per_s", rate_per_s, "1/s")
        w = self.fundamental_rad_s
        if w is None:
            chain = [complex(-lam)] * self.polynomial_order
        else:
            half = 0.5 * w
            chain = {1: [complex(-lam)], 2: [complex(-lam, half), complex(-lam, -half)],
                     3: [complex(-lam), complex(-lam, half), complex(-lam, -half)]}[self.polynomial_order]
            for k in range(1, self.harmonics + 1):
                chain += [complex(-lam, k * w), complex(-lam, -k * w)]
        return tuple(chain)


@dataclass(frozen=True)
class EstimatorDesign:
    """A sampled derivative estimator with its exponential convergence certificate.

    Build it with :func:`design_estimator`. All joints share it.

    Parameters
    ----------
    signal : SignalModel
    rate_per_s : float
        λ: every mode of the error decays as e^{−λt} [1/s].
    sample_time_s : float
        Δt [s].
    transition : (n, n) array
        Φ = e^{SΔt}.
    output : (n,) array
        C.
    derivatives : (3, n) array
        Γ = [C; CS; CS²]: q̂, q̇̂, q̈̂ = Γ ŵ.
    gain : (n,) array
        K of the correction ŵ⁺ = ŵ⁻ + K (q_d − C ŵ⁻).
    poles_s : tuple of complex
        The roots ν_j of the characteristic polynomial p(s) [1/s].
    peaking_bound : float
        κ = cond(V), V the eigenvectors of A = (I − KC)Φ: ‖e_k‖ ≤ κ e^{−λ t_k} ‖e_0‖ (inf when
        A is not diagonalisable, as for the generic (s + λ)^m design: a polynomial factor
        multiplies e^{−λt} then).
    """

    signal: SignalModel
    rate_per_s: float
    sample_time_s: float
    transition: FloatArray = field(repr=False)
    output: FloatArray = field(repr=False)
    derivatives: FloatArray = field(repr=False)
    gain: FloatArray = field(repr=False)
    poles_s: tuple[complex, ...]
    peaking_bound: float

    @property
    def n_states(self) -> int:
        return int(self.output.size)

    @property
    def error_matrix(self) -> FloatArray:
        """A = (I − KC) Φ, (n, n): e_{k+1} = A e_k for the current estimate's error."""
        return (np.eye(self.n_states) - np.outer(self.gain, self.output)) @ self.transition

    def characteristic_polynomial(self) -> FloatArray:
        """Coefficients of p(s) = Π (s − ν_j), highest power first, (n + 1,), real."""
        return np.real(np.poly(np.array(self.poles_s)))

    def noise_std(self, sigma_rad: float) -> FloatArray:
        """Steady-state standard deviations of q̂, q̇̂, q̈̂ [rad, rad/s, rad/s²], (3,), when each
        sample carries independent zero-mean noise of standard deviation ``sigma_rad`` [rad]."""
        K, C, n = self.gain, self.output, self.n_states
        IK = np.eye(n) - np.outer(K, C)
        L = self.transition @ K  # prior error: e⁻_{k+1} = Φ(I − KC) e⁻_k + ΦK ν_k
        prior = _discrete_lyapunov(self.transition @ IK, np.outer(L, L))
        post = IK @ prior @ IK.T + np.outer(K, K)  # e⁺_k = (I − KC) e⁻_k + K ν_k
        return np.asarray(sigma_rad * np.sqrt(np.diag(self.derivatives @ post @ self.derivatives.T)))

    def relative_error(self, omega_rad_s: npt.ArrayLike) -> FloatArray:
        """Steady-state relative error of q̂, q̇̂, q̈̂ for a sinusoid of frequency ω, (3, *ω.shape).

        |Ĝ_i(e^{jωΔt}) / (jω)^i − 1| for i = 0, 1, 2, Ĝ_i the transfer function from the samples
        to the i-th estimate: 0 at the modes of the signal model, e.g. 3ω/λ for q̈̂ of the
        generic (s + λ)³ estimator when ω ≪ λ. ω > 0 [rad/s].
        """
        omega = np.asarray(omega_rad_s, dtype=float)
        if np.any(omega <= 0) or not np.all(np.isfinite(omega)):
            raise ParameterError("omega_rad_s", omega_rad_s, "finite frequencies > 0 (rad/s)")
        n, K, C = self.n_states, self.gain, self.output
        IK = np.eye(n) - np.outer(K, C)
        L = self.transition @ K
        Ap = self.transition @ IK
        out = np.empty((3, *omega.shape))
        for idx, w in np.ndenumerate(omega):
            z = cmath.exp(1j * w * self.sample_time_s)
            prior = np.linalg.solve(z * np.eye(n) - Ap, L)  # ŵ⁻_k = X z^k for samples y_k = z^k
            post = IK @ prior + K
            est = self.derivatives @ post
            ideal = np.array([1.0, 1j * w, -(w * w)])
            out[(slice(None), *idx)] = np.abs(est / ideal - 1.0)
        return out


def _discrete_lyapunov(A: FloatArray, Q: FloatArray) -> FloatArray:
    """P = Σ_k A^k Q (Aᵀ)^k (P = A P Aᵀ + Q) by doubling; robust for badly scaled states."""
    P, Ak = Q.copy(), A.copy()
    for _ in range(64):  # after j doublings the tail is ~ρ^(2^j)
        P = P + Ak @ P @ Ak.T
        Ak = Ak @ Ak
    return P


def _assign(transition: FloatArray, output: FloatArray, poles_z: list[complex]) -> FloatArray:
    """The predictor gain L with spectrum(Φ − L C) = ``poles_z`` (conjugates as pairs; repeats allowed).

    det(zI − Φ + LC) = det(zI − Φ) (1 + C (zI − Φ)⁻¹ L), so each root z₀ of multiplicity r gives
    the linear conditions C (z₀I − Φ)⁻¹ L = −1 and C (z₀I − Φ)^{−j} L = 0, j = 2 … r. Real and
    imaginary parts of one member of each conjugate pair make the n real equations.
    """
    n = output.size
    rows: list[FloatArray] = []
    rhs: list[float] = []
    seen: dict[complex, int] = {}
    for z in poles_z:
        if z.imag < 0:
            continue
        key = complex(round(z.real, 14), round(z.imag, 14))
        seen[key] = seen.get(key, 0) + 1
        power = seen[key]
        resolvent = np.linalg.solve((z * np.eye(n) - transition).T, output.astype(complex))
        row = resolvent.copy()
        for _ in range(power - 1):
            row = np.linalg.solve((z * np.eye(n) - transition).T, row)
        target = -1.0 if power == 1 else 0.0
        rows.append(row.real)
        rhs.append(target)
        if abs(z.imag) > 0:
            rows.append(row.imag)
            rhs.append(0.0)
    return np.asarray(np.linalg.solve(np.array(rows), np.array(rhs)), dtype=float)


def design_estimator(signal: SignalModel | None = None, rate_per_s: float = DEFAULT_RATE_PER_S,
                     sample_time_s: float = DEFAULT_SAMPLE_TIME_S) -> EstimatorDesign:
    """Design the sampled estimator of q_d, q̇_d, q̈_d whose error decays as e^{−λt}.

    Parameters
    ----------
    signal : SignalModel, optional
        Default :meth:`SignalModel.builtin_gait`.
    rate_per_s : float
        λ [1/s] (module docstring: 5 s⁻¹ for the gait; hundreds for :meth:`SignalModel.generic`).
    sample_time_s : float
        Δt [s]; the discrete poles are e^{ν_j Δt}, exactly the sampled continuous design.

    Returns
    -------
    EstimatorDesign
    """
    signal = SignalModel.builtin_gait() if signal is None else signal
    lam = _positive("rate_per_s", rate_per_s, "1/s")
    dt = _positive("sample_time_s", sample_time_s, "s")
    w = signal.fundamental_rad_s
    if w is not None and signal.harmonics * w * dt >= math.pi:
        raise ParameterError("sample_time_s", sample_time_s,
                             f"< {math.pi / (signal.harmonics * w):.3g} s (the highest harmonic must be "
                             "below the Nyquist frequency)")
    S, C = signal.generator()
    Phi = scipy.linalg.expm(S * dt)
    poles = signal.design_poles(lam)
    L = _assign(Phi, C, [cmath.exp(p * dt) for p in poles])
    K = np.linalg.solve(Phi, L)  # Φ − LC = Φ(I − KC), similar to (I − KC)Φ
    A = (np.eye(C.size) - np.outer(K, C)) @ Phi
    distinct = len({complex(round(p.real, 9), round(p.imag, 9)) for p in poles}) == len(poles)
    peaking = float(np.linalg.cond(np.linalg.eig(A)[1])) if distinct else math.inf
    Gamma = np.vstack([C, C @ S, C @ S @ S])
    for arr in (Phi, C, Gamma, K):
        arr.setflags(write=False)
    return EstimatorDesign(signal, lam, dt, Phi, C, Gamma, K, poles, peaking)


def is_hurwitz(coefficients: npt.ArrayLike) -> bool:
    """True when every root of the polynomial (coefficients highest power first) has Re < 0."""
    c = np.trim_zeros(np.asarray(coefficients, dtype=float), "f")
    return bool(c.size >= 1 and np.all(np.roots(c).real < 0))


def inverse_plant_torques(model: ReducedModel | FullModel, q: npt.ArrayLike, qd: npt.ArrayLike,
                          qdd: npt.ArrayLike) -> FloatArray:
    """Eq. (13) over samples: τ_k = D⁻¹ (M q̈ + C q̇ + G + B q̇) at each column k.

    Parameters
    ----------
    model : ReducedModel or FullModel
        Usually :class:`~sagittal.ReducedModel` (τ (5,)); a :class:`~sagittal.FullModel` gives its
        generalized forces (13,).
    q, qd, qdd : (nq, N) arrays
        Angles [rad], rates [rad/s], accelerations [rad/s²].

    Returns
    -------
    (nu, N) array
        Torques [N·m] (or generalized forces).
    """
    qs, vs, as_ = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
    cols = [model.inverse_dynamics(np.ascontiguousarray(qs[:, k]), np.ascontiguousarray(vs[:, k]),
                                   np.ascontiguousarray(as_[:, k])) for k in range(qs.shape[1])]
    return np.asarray(np.stack(cols, axis=1))


class CausalInversePlant:
    """The causal inverse plant: the estimator of :func:`design_estimator` followed by eq. (13).

    Feed it one desired sample per Δt with :meth:`step`; it returns τ̂, which converges to the
    exact nominal torques of eq. (13) at the rate λ for signals of its :class:`SignalModel`
    (module docstring).

    Parameters
    ----------
    model : ReducedModel or FullModel
        The plant whose inverse is wanted (``sg.ReducedModel(...)``).
    signal : SignalModel, optional
        Default :meth:`SignalModel.builtin_gait`.
    rate_per_s : float
        λ [1/s], default :data:`DEFAULT_RATE_PER_S`.
    sample_time_s : float
        Δt [s], default :data:`DEFAULT_SAMPLE_TIME_S`.
    design : EstimatorDesign, optional
        A ready design (then ``signal``, ``rate_per_s`` and ``sample_time_s`` are ignored).
    """

    def __init__(self, model: ReducedModel | FullModel, signal: SignalModel | None = None,
                 rate_per_s: float = DEFAULT_RATE_PER_S, sample_time_s: float = DEFAULT_SAMPLE_TIME_S,
                 design: EstimatorDesign | None = None):
        if not isinstance(model, ReducedModel | FullModel):
            raise ParameterError("model", model, "a sagittal ReducedModel or FullModel")
        self.model = model
        self.design = design if design is not None else design_estimator(signal, rate_per_s, sample_time_s)
        self._prior: FloatArray | None = None  # ŵ⁻, (n, nq)
        self._estimate: FloatArray = np.zeros((3, model.nq))
        self._steps = 0

    @property
    def sample_time_s(self) -> float:
        return self.design.sample_time_s

    @property
    def time_s(self) -> float:
        """Time of the last processed sample since :meth:`reset` [s] (−Δt before the first)."""
        return (self._steps - 1) * self.design.sample_time_s

    @property
    def estimate(self) -> Trajectory:
        """q̂ [rad], q̇̂ [rad/s], q̈̂ [rad/s²] at the last sample, each (nq,)."""
        return Trajectory(*(self._estimate[i].copy() for i in range(3)))

    def reset(self, q0: npt.ArrayLike) -> None:
        """Start from rest at q0 (nq,) [rad]: q̂ = q0, every derivative and harmonic zero."""
        q = np.asarray(q0, dtype=float)
        if q.shape != (self.model.nq,) or not np.all(np.isfinite(q)):
            raise ParameterError("q0", q0, f"{self.model.nq} finite angles (rad)")
        w = np.zeros((self.design.n_states, self.model.nq))
        w[0] = q
        self._prior = w
        self._steps = 0

    def step(self, q_d: npt.ArrayLike) -> FloatArray:
        """Process the desired sample q_d(t_k) (nq,) [rad]; return τ̂_k (nu,) [N·m].

        Uses only this and earlier samples. The first call after construction resets at q_d.
        """
        y = np.asarray(q_d, dtype=float)
        if y.shape != (self.model.nq,) or not np.all(np.isfinite(y)):
            raise ParameterError("q_d", q_d, f"{self.model.nq} finite angles (rad)")
        if self._prior is None:
            self.reset(y)
        assert self._prior is not None
        d = self.design
        post = self._prior + np.outer(d.gain, y - d.output @ self._prior)
        self._estimate = d.derivatives @ post
        self._prior = d.transition @ post
        self._steps += 1
        q, v, a = (np.ascontiguousarray(self._estimate[i]) for i in range(3))
        return np.asarray(self.model.inverse_dynamics(q, v, a))


@dataclass(frozen=True)
class CausalInverseRun:
    """The causal inverse plant over a sampled trajectory (:func:`run_causal_inverse`).

    Parameters
    ----------
    time_s : (N,) array
        t_k = k Δt [s].
    estimate : Trajectory
        q̂, q̇̂, q̈̂, each (nq, N) [rad, rad/s, rad/s²].
    tau : (nu, N) array
        τ̂ [N·m].
    design : EstimatorDesign
    """

    time_s: FloatArray
    estimate: Trajectory
    tau: FloatArray
    design: EstimatorDesign


def run_causal_inverse(model: ReducedModel | FullModel, q_d: npt.ArrayLike, signal: SignalModel | None = None,
                       rate_per_s: float = DEFAULT_RATE_PER_S,
                       sample_time_s: float = DEFAULT_SAMPLE_TIME_S,
                       q0: npt.ArrayLike | None = None) -> CausalInverseRun:
    """Run :class:`CausalInversePlant` over desired samples taken every ``sample_time_s``.

    Parameters
    ----------
    model : ReducedModel or FullModel
    q_d : (nq, N) array
        Desired angles [rad], column k at t_k = k Δt.
    signal, rate_per_s, sample_time_s : as :class:`CausalInversePlant`
    q0 : (nq,) array, optional
        Where to :meth:`~CausalInversePlant.reset`; default the first sample.

    Returns
    -------
    CausalInverseRun
    """
    samples = np.asarray(q_d, dtype=float)
    if samples.ndim != 2 or samples.shape[0] != model.nq or samples.shape[1] < 1:
        raise ParameterError("q_d", f"<array of shape {samples.shape}>", f"an array ({model.nq}, N), N >= 1")
    plant = CausalInversePlant(model, signal, rate_per_s, sample_time_s)
    plant.reset(samples[:, 0] if q0 is None else q0)
    n = samples.shape[1]
    est = np.empty((3, model.nq, n))
    taus = []
    for k in range(n):
        taus.append(plant.step(samples[:, k]))
        est[:, :, k] = plant._estimate
    time = np.arange(n) * plant.sample_time_s
    return CausalInverseRun(time, Trajectory(est[0], est[1], est[2]), np.stack(taus, axis=1), plant.design)
