"""The full model's equation of motion and rolling contacts as CasADi functions.

Built from the generated module (:mod:`sagittal.synthesis.casadi_codegen`: the project's sympy
derivation after CSE, never retyped) bound to one body's parameter vector, and from the soles'
CasADi geometry (:mod:`sagittal.synthesis.rolling`). The equation of motion is the project's::

    M(q) q̈ + C(q, q̇) q̇ + G(q) + B q̇ = D τ + Σ_feet J_cᵀ λ,

with λ = (F_x, F_y) the ground's force on a foot at its contact point [N] and J_c the Jacobian
of the sole's material point at the contact: rows J_ankle,x + h e and J_ankle,y − h′ e (e the
foot's row of the segment-angle map), as :mod:`sagittal.model.contact`'s rolling contact.
The position-level contact rows are a_x + H(θ) − x₀ and a_y − h(θ) − ground height.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from sagittal.conventions import FullSegment
from sagittal.errors import ParameterError
from sagittal.model.planar import FullModel
from sagittal.synthesis._generated import full_casadi
from sagittal.synthesis.rolling import SoleShape, sole_shape, support

__all__ = ["SIDES", "CasadiFullModel", "casadi_model"]

SIDES = ("right", "left")
_FOOT = {"right": FullSegment.RIGHT_FOOT, "left": FullSegment.LEFT_FOOT}


@dataclass(frozen=True)
class CasadiFullModel:
    """A body's full model as CasADi expressions.

    Attributes
    ----------
    model : FullModel
        The numeric model (its parameter vector and kernels).
    soles : dict of str to SoleShape
        Each foot's sole ("right", "left").
    """

    model: FullModel
    soles: dict[str, SoleShape]

    @property
    def parameters(self) -> ca.DM:
        """The parameter vector (56,) as a CasADi constant."""
        return ca.DM(self.model.parameter_vector)

    def terms(self, q: Any, v: Any) -> tuple[Any, ...]:
        """M (13, 13), b = C q̇ + G (13, 1), B (13, 13), points (14, 2), ankle Jacobians (4, 13)
        and drifts (4, 1) (right x, y, left x, y) at (q, q̇): the generated terms."""
        return full_casadi.full_terms(q, v, self.parameters)

    def foot_angle(self, q: Any, side: str) -> Any:
        """The foot's absolute angle [rad] (a row of the segment-angle map)."""
        row = np.asarray(self.model.kernels.SEGMENT_ANGLE_MAP[_FOOT[side]], dtype=float)
        return ca.mtimes(ca.DM(row).T, q)

    def contact(self, q: Any, v: Any, side: str, sole: SoleShape | None = None,
                terms: tuple[Any, ...] | None = None) -> tuple[Any, Any, Any, Any]:
        """One foot's rolling contact at (q, q̇).

        Parameters
        ----------
        q, v : casadi column vectors (13)
        side : {"right", "left"}
        sole : SoleShape, optional
            Another shape than :attr:`soles` (e.g. with decision-variable parameters).
        terms : tuple, optional
            :meth:`terms` at (q, q̇), if already built.

        Returns
        -------
        position : (2, 1)
            (a_x + H(θ), a_y − h(θ)) [m]: the rolling reference x₀ and the lowest sole point's
            height; a foot in contact holds both constant (x₀, ground height).
        jacobian : (2, 13)
            J_c: the contact point's material velocity is J_c q̇ [m/s].
        drift : (2, 1)
            J̇_c q̇ [m/s²] (soles.py's rolling drift: J̇_ankle q̇ + (h′ ω², −h″ ω²)).
        contact_x : scalar
            World x of the contact point, a_x − h′(θ) [m].
        """
        if side not in SIDES:
            raise ParameterError("side", side, "'right' or 'left'")
        _, _, _, x, J, Jdv = terms if terms is not None else self.terms(q, v)
        i = 0 if side == "right" else 2
        ankle = x[self.model.point_names.index(f"{side[0]}_ankle"), :].T
        row = np.asarray(self.model.kernels.SEGMENT_ANGLE_MAP[_FOOT[side]], dtype=float)
        e = ca.DM(row).T
        theta = ca.mtimes(e, q)
        omega = ca.mtimes(e, v)
        h, dh, ddh, H = support(sole or self.soles[side], theta)
        position = ca.vertcat(ankle[0] + H, ankle[1] - h)
        jac = ca.vertcat(J[i, :] + h * e, J[i + 1, :] - dh * e)
        drift = ca.vertcat(Jdv[i] + dh * omega**2, Jdv[i + 1] - ddh * omega**2)
        return position, jac, drift, ankle[0] - dh

    def dynamics_residual(self, q: Any, v: Any, a: Any, tau: Any,
                          forces: dict[str, Any], soles: dict[str, SoleShape] | None = None) -> Any:
        """M q̈ + C q̇ + G + B q̇ − D τ − Σ J_cᵀ λ, (13, 1) [N, N·m].

        Parameters
        ----------
        q, v, a : (13,) ; tau : (10,)
        forces : dict of side to (2,)
            The ground's force (F_x, F_y) on each foot in contact [N].
        soles : dict, optional
            Sole shapes overriding :attr:`soles`.
        """
        terms = self.terms(q, v)
        M, b, B = terms[:3]
        D = ca.DM(self.model.torque_distribution())
        res = ca.mtimes(M, a) + b + ca.mtimes(B, v) - ca.mtimes(D, tau)
        for side, lam in forces.items():
            _, jac, _, _ = self.contact(q, v, side, (soles or {}).get(side), terms)
            res = res - ca.mtimes(jac.T, lam)
        return res


def casadi_model(model: FullModel) -> CasadiFullModel:
    """The CasADi form of a :class:`FullModel` built from :class:`BodyParameters`."""
    if model.body is None:
        raise ParameterError("model.body", None, "a FullModel built from BodyParameters (its soles)")
    if full_casadi.PARAMETER_NAMES != model.parameter_names:
        raise ParameterError("model.parameter_names", model.parameter_names,
                             "the generated CasADi module's parameter order (regenerate it)")
    return CasadiFullModel(model, {side: sole_shape(model.body.leg(side).foot) for side in SIDES})
