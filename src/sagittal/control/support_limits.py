"""Double support: keep the commanded torques within what both feet can pass to the ground.

In double support the split of the body's weight between the feet is set by the joint torques
(the closed chain has more actuators than degrees of freedom), so a tracking correction can ask
a foot to *pull* on the ground. A heel strike does exactly that: the plastic impact leaves the
joints 1–2 rad/s off their desired rates, the scheduled channels answer with corrections of up
to ~100 N·m, and measured over the default walk the foot that has just landed pulled with up to
440 N for 1–4 ms after each strike, the zero-moment point of those samples metres off the feet.

:class:`SupportLimits` projects the command τ_c onto the torques whose ground forces are
admissible (:func:`~sagittal.model.contact.admissibility`: normal force ≥ 0, the friction cone,
the flat foot's centre of pressure ``cop_margin_m`` inside its sole). With the controller's model
at the measured state the multipliers are affine in τ, λ = λ₀ + Λ τ
(:func:`~sagittal.model.contact.constrained_torque_maps`), so the admissible set is a polyhedron
G (λ₀ + Λ τ) ≤ 0, and the projection is done in two steps:

1. **Redistribute.** The closed chain's internal forces — torques with B Δτ = 0 (B = ∂q̈/∂τ),
   i.e. D Δτ ∈ range(Jᵀ): two directions for a flat and a rolling foot — move the split
   between the feet and not one joint, and they are kinematic, the same for the plant's masses
   as for the model's. The shortest such Δτ that makes the forces admissible, if there is one,
   is taken: the motion is left exactly as commanded.
2. **Otherwise** (the command asks more of the pair of feet than a split can give, e.g. both
   together pulling the body down after a hard strike), the nearest admissible torques in
   W = Bᵀ M B, the change of the accelerations in the kinetic-energy metric (Gauss's least
   constraint), keeping the feet's normal forces together at least :data:`CARRIED` body
   weights: without that row, the cheapest way to meet constraints homogeneous in λ is to drop
   the body (start from standing: both feet at 10 N for 10 ms after the first strike).

Each step is a least-distance programme (min ‖y‖, G y ≥ h; step 2 with y = R (τ − τ_c),
W = RᵀR), solved exactly by one non-negative least squares (Lawson & Hanson, *Solving Least
Squares Problems*, 1974, ch. 23) with scipy's :func:`~scipy.optimize.nnls`: a handful of rows,
no iterative QP solver needed.

Which rows: the leading foot (it struck last; flat on the ground, or rolling on its sole with
``leading_kind="rolling"``) keeps all of them. The
trailing foot, rolling in pre-swing, is to leave the ground at its toe off — the motion's swing
lifts it, its force passing through zero (:class:`~sagittal.inverse.flat_foot_motion.FlatFootGait`)
— so its rows are kept only while its pad still reads more than ``release`` body weights, or
within ``hold_s`` of both feet touching down (the impact's transient unloads it for a moment):
unloading it is the gait, not a violation. All its rows go, the friction cone too, which would
hold a force passing through zero down (paper scenario with the cone kept: the walk falls at
5.9 s, 29° heel-strike peaks at every right strike; default walk: trunk −0.20 … +0.19° with the
cone kept, −0.07 … +0.05° without it). A normal force that is held is held at ``min_load``
body weights or more, and the model's forces are corrected by
what the pads read against what the model predicted one step before (``bias``): the prediction
is of the controller's model (10 % heavier in the paper's scenario) at a state the sensors'
delay makes old.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls

from sagittal.conventions import FloatArray, Side
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact, TorqueMaps, admissibility, constrained_torque_maps
from sagittal.model.planar import FullModel

__all__ = ["REGULARISATION", "SupportLimits", "SupportProjection", "least_distance"]

#: W + REGULARISATION · tr(W) · I: the closed chain's internal forces move λ but not q̈, so W
#: alone is only semidefinite; a trace-relative 1e-9 keeps it definite and barely prices them.
REGULARISATION = 1e-9
#: Step 2 keeps the feet's normal forces together at least this many body weights.
CARRIED = 0.5


def least_distance(G: FloatArray, h: FloatArray) -> FloatArray | None:
    """The shortest y with G y ≥ h (least-distance programming), or None if there is none.

    Lawson & Hanson's reduction: with E = [Gᵀ; hᵀ] and f = (0, …, 0, 1), the non-negative least
    squares u = argmin ‖E u − f‖, u ≥ 0, has residual r = E u − f, and y = −r₁..ₙ / rₙ₊₁
    (rₙ₊₁ = 0: infeasible).

    Parameters
    ----------
    G : ndarray, shape (k, n)
    h : ndarray, shape (k,)

    Returns
    -------
    ndarray, shape (n,), or None
    """
    G, h = np.asarray(G, dtype=float), np.asarray(h, dtype=float)
    n = G.shape[1]
    if np.all(h <= 0.0):
        return np.zeros(n)
    E = np.vstack([G.T, h[None, :]])
    f = np.zeros(n + 1)
    f[-1] = 1.0
    u, _ = nnls(E, f, maxiter=50 * (n + 1))
    r = E @ u - f
    if abs(r[-1]) < 1e-12:
        return None
    return -r[:-1] / r[-1]


@dataclass(frozen=True)
class SupportLimits:
    """Project a double-support torque command onto admissible ground forces (module docstring).

    Parameters
    ----------
    model : FullModel
        The controller's model (its mass matrix and contacts at the measured state).
    cop_margin_m : float
        The leading flat foot's centre of pressure stays this far inside heel and toe [m].
    release : float
        The trailing foot's forces are held admissible only while its pad reads more than this
        [body weights]; below, it is unloading towards its toe off ...
    hold_s : float
        ... except for this long after both feet are on the ground [s] (an impact's transient
        unloads it for a moment).
    min_load : float
        The feet's normal forces are held at least this large [body weights]: the prediction is
        of the controller's model, from a measurement that may be old (paper scenario from
        standing: at 0.02 a just-landed foot still pulls 34–38 N on 2 samples of 9868).
    leading_kind : {"flat", "rolling"}
        The leading foot's contact: flat on its sole (its centre of pressure held inside it) or
        rolling on its sole (a point contact: its normal force and friction cone only); the
        trailing foot rolls.
    friction_margin : float
        The feet's forces stay inside the friction cone narrowed to μ (1 − this). The command
        is shaped on the controller's estimate of the state, which lags the velocity jump of a
        heel strike (the complementary filter), so the plant's force on the step after a strike
        lies up to ~2.5 % of μ beyond the shaped one: default walk, with 2 % the just-landed
        foot carries |Fx| / Fy = 0.803 > μ = 0.8 on 2 of 9861 samples (a force a real foot
        cannot carry); with 5 % the largest is 0.798.
    """

    model: FullModel
    cop_margin_m: float = 0.01
    release: float = 0.1
    hold_s: float = 0.05
    min_load: float = 0.05
    friction_margin: float = 0.05
    leading_kind: str = "flat"

    def __post_init__(self) -> None:
        if self.leading_kind not in ("flat", "rolling"):
            raise ParameterError("leading_kind", self.leading_kind, "'flat' or 'rolling'")
        if not 0.0 <= self.cop_margin_m < 0.05:
            raise ParameterError("cop_margin_m", self.cop_margin_m, "a margin in [0, 0.05) m")
        if not 0.0 <= self.release < 1.0:
            raise ParameterError("release", self.release, "a fraction of body weight in [0, 1)")
        if not 0.0 <= self.hold_s < 1.0:
            raise ParameterError("hold_s", self.hold_s, "a duration in [0, 1) s")
        if not 0.0 <= self.friction_margin < 1.0:
            raise ParameterError("friction_margin", self.friction_margin, "a fraction of μ in [0, 1)")
        if not 0.0 <= self.min_load < 0.5:
            raise ParameterError("min_load", self.min_load, "a fraction of body weight in [0, 0.5)")

    def project(self, q: FloatArray, v: FloatArray, tau: FloatArray, leading: str, pads: FloatArray,
                since_strike_s: float = np.inf, bias: FloatArray | None = None) -> SupportProjection:
        """The admissible torques nearest ``tau`` (module docstring).

        Parameters
        ----------
        q, v : ndarray, shape (13,)
            The measured state.
        tau : ndarray, shape (10,)
            The command [N·m].
        leading : {"right", "left"}
            The foot that struck last (``leading_kind``); the other rolls in pre-swing.
        pads : ndarray, shape (2, 2)
            The (right, left) pads' (Fx, Fy) [N] of the last step.
        since_strike_s : float
            The time since both feet are on the ground [s] (the trailing foot is held down for
            ``hold_s`` after it).
        bias : ndarray, shape (2, 2), optional
            Added to the model's (Fx, Fy) of each foot [N]: what the pads read minus what the
            model predicted for the last step (model mismatch, the measurement's delay).

        Returns
        -------
        SupportProjection
        """
        model = self.model
        other = "left" if leading == "right" else "right"
        mu = FootContact.friction_coefficient * (1.0 - self.friction_margin)
        contacts = [FootContact.at(model, q, leading, self.leading_kind, mu),  # type: ignore[arg-type]
                    FootContact.at(model, q, other, "rolling", mu)]  # type: ignore[arg-type]
        rows = {leading: [0, 1], other: [contacts[0].rows, contacts[0].rows + 1]}  # (Fx, Fy) among the λ
        weight = model.total_mass_kg * model.gravity_m_s2
        G, labels = self._admissible_rows(q, contacts, other, pads, since_strike_s, weight)
        # Normal forces held at min_load body weights or more: the model's prediction is a step
        # old and of the controller's model, not the plant's. (Capped at what the pads read, or at
        # the pads' error against the last prediction, so as not to press a soft landing whose
        # load is designed to grow from 0: measured, paper scenario from standing, 2 and 3
        # samples of 9868 with the ZMP off the feet; an ideal walk wants no limit at all.)
        floor = np.array([self.min_load * weight if "pulls" in label else 0.0 for label in labels])
        maps = constrained_torque_maps(model, q, v, contacts)
        lam0 = maps.multipliers.copy()
        if bias is not None:
            for side, r in rows.items():
                lam0[r] += bias[Side(side).row]
        A, b = G @ maps.multiplier_map, -(G @ lam0) - floor  # admissible: A τ ≤ b
        slack = b - A @ tau
        out, moved = np.asarray(tau, dtype=float), False
        if np.any(slack < 0.0):
            z, internal = _redistribution(maps, A, slack)
            if z is not None:
                out, moved = out + internal @ z, True
            else:
                step = self._carried_nearest(q, maps, A, slack, lam0, tau, rows, weight)
                if step is not None:
                    out, moved = out + step, True
        lam = maps.multipliers + maps.multiplier_map @ out
        predicted = np.zeros((2, 2))
        for side, r in rows.items():
            predicted[Side(side).row] = lam[r]
        return SupportProjection(out, moved, predicted)

    def _admissible_rows(self, q: FloatArray, contacts: list[FootContact], other: str, pads: FloatArray,
                         since_strike_s: float, weight: float) -> tuple[FloatArray, list[str]]:
        """The admissibility rows G λ ≤ 0 of both feet (:func:`admissibility`) and their labels;
        once released the trailing foot's rows all go: a foot whose force passes through zero
        cannot be held inside its friction cone without being held down."""
        G, labels = admissibility(self.model, q, contacts, self.cop_margin_m)
        if float(pads[Side(other).row, 1]) <= self.release * weight and since_strike_s >= self.hold_s:
            keep = [i for i, label in enumerate(labels) if not label.startswith(f"{other} ")]
            G, labels = G[keep], [labels[i] for i in keep]
        return G, labels

    def _carried_nearest(self, q: FloatArray, maps: TorqueMaps, A: FloatArray,
                         slack: FloatArray, lam0: FloatArray, tau: FloatArray,
                         rows: dict[str, list[int]], weight: float) -> FloatArray | None:
        """Step 2 of the projection, Δτ or None if infeasible: the nearest torques in the metric
        W that keep the body carried, the feet's normal forces together at least half its weight
        (W alone would let a command that pulls the body down drop it, the cheapest way to
        satisfy rows that are homogeneous in λ)."""
        carried = np.zeros(lam0.size)
        for r in rows.values():
            carried[r[1]] = -1.0
        A = np.vstack([A, carried @ maps.multiplier_map])
        slack = np.append(slack, -CARRIED * weight - carried @ (lam0 + maps.multiplier_map @ tau))
        B = maps.acceleration_map
        W = B.T @ self.model.mass_matrix(q) @ B
        W += REGULARISATION * float(np.trace(W)) * np.eye(W.shape[0])
        R = np.linalg.cholesky(W).T  # W = Rᵀ R
        y = least_distance(-np.linalg.solve(R.T, A.T).T, -slack)  # A Δτ ≤ slack, Δτ = R⁻¹ y
        return None if y is None else np.linalg.solve(R, y)


def _redistribution(maps: TorqueMaps, A: FloatArray,
                    slack: FloatArray) -> tuple[FloatArray | None, FloatArray]:
    """Step 1 of the projection: z (or None if infeasible) and the basis of the torques that move
    no joint, B Δτ = 0 with Δτ = internal z (D Δτ ∈ range(Jᵀ): the closed chain's internal
    forces, kinematic, so the same for the plant's masses)."""
    _, sv, vt = np.linalg.svd(maps.acceleration_map)
    internal = vt[int(np.sum(sv > 1e-9 * sv[0])):].T  # (10, k), orthonormal columns
    z = least_distance(-(A @ internal), -slack) if internal.shape[1] else None
    return z, internal


@dataclass(frozen=True)
class SupportProjection:
    """What :meth:`SupportLimits.project` returns.

    Attributes
    ----------
    tau : ndarray, shape (10,)
        The admissible command [N·m]: the given one where it is admissible (or where nothing
        admissible is near, the constraints infeasible at this state), else its projection.
    moved : bool
    predicted : ndarray, shape (2, 2)
        The model's (Fx, Fy) [N] of the (right, left) foot under ``tau``, without the bias.
    """

    tau: FloatArray
    moved: bool
    predicted: FloatArray
