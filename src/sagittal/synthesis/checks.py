"""Consistency of a synthesised gait with the project's own dynamics and contacts.

Everything here is recomputed with the numeric model (:class:`~sagittal.model.planar.FullModel`
and :mod:`sagittal.model.contact`), not with the CasADi expressions the optimiser used:

* **Collocation defects**: the Hermite–Simpson equations on the solution [m, rad, m/s, rad/s].
* **Equation of motion** at every point: M q̈ + C q̇ + G + B q̇ − D τ − J_cᵀ λ with the project's
  constraint Jacobian (:func:`~sagittal.model.contact.constraint_jacobian`) [N, N·m].
* **Constrained inverse dynamics** at every node: the project's
  :func:`~sagittal.model.contact.constrained_inverse_dynamics` on (q, q̇, q̈) and the contact set,
  its torques and forces against the solution's. In single support (two multipliers, three
  base rows) they are unique. In double support (four multipliers) they are not: the function
  is given the solution's split (``split``) and returns the nearest forces the base equations
  admit, with the joint rows' torques for them; its own least-torque split (which a human's
  is not) is reported for information.
* **Contact conditions** at every point: F_y ≥ 0, |F_x| ≤ μ F_y, the contact point on the sole
  or its heel/toe edge (:meth:`~sagittal.model.soles.SoleGeometry.pivoting`,
  ``contact_forward``), the rolling references held (position and velocity rows at the nodes),
  the swing foot above the ground.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

from sagittal.conventions import FloatArray, FullSegment
from sagittal.model.contact import (
    FootContact,
    Side,
    constrained_inverse_dynamics,
    constraint_jacobian,
    constraint_residual,
    lowest_sole_point,
)
from sagittal.model.soles import sole_geometry
from sagittal.synthesis.problem import GaitSolution

if TYPE_CHECKING:
    from sagittal.synthesis.start import StartSolution

__all__ = ["Consistency", "consistency"]


@dataclass(frozen=True)
class Consistency:
    """Largest residuals of a solution (all absolute values).

    Attributes
    ----------
    defect_position, defect_velocity : float
        Hermite–Simpson defects, node to node and at the midpoints [m or rad; m/s or rad/s].
    equation_of_motion_N : float
        Largest EOM residual over every point [N or N·m].
    id_torque_Nm, id_force_N : float
        The project's constrained inverse dynamics against the solution's torques [N·m] and
        forces [N], over every node (double support with the solution's split).
    double_support_split_N : float
        Double support, for information: how far the inverse dynamics' least-torque split is
        from the solution's forces [N].
    contact_position_m, contact_velocity_m_s : float
        Rolling references at the nodes [m] and contact-point velocities there [m/s].
    normal_force_min_N : float
        Smallest normal force of a foot on the ground (≥ 0 required) [N].
    friction_excess_N : float
        Largest |F_x| − μ F_y (≤ 0 required) [N].
    contact_off_sole_m : float
        Largest distance of a rolling contact point outside [−heel, toe] (0 on the sole) [m].
    swing_clearance_min_m : float
        Lowest swing-foot height over single supports (the lift-off and landing nodes excluded) [m].
    """

    defect_position: float
    defect_velocity: float
    equation_of_motion_N: float
    id_torque_Nm: float
    id_force_N: float
    double_support_split_N: float
    contact_position_m: float
    contact_velocity_m_s: float
    normal_force_min_N: float
    friction_excess_N: float
    contact_off_sole_m: float
    swing_clearance_min_m: float

    def as_dict(self) -> dict[str, float]:
        """Field name → value, for reports."""
        return {k: float(v) for k, v in self.__dict__.items()}


def _hs_defects(time_s: FloatArray, q: FloatArray, v: FloatArray, a: FloatArray) -> tuple[float, float]:
    h = time_s[2] - time_s[0]
    dq, dv = 0.0, 0.0
    for k in range((time_s.size - 1) // 2):
        i0, im, i1 = 2 * k, 2 * k + 1, 2 * k + 2
        dq = max(dq, np.abs(q[:, im] - 0.5 * (q[:, i0] + q[:, i1]) - h / 8 * (v[:, i0] - v[:, i1])).max(),
                 np.abs(q[:, i1] - q[:, i0] - h / 6 * (v[:, i0] + 4 * v[:, im] + v[:, i1])).max())
        dv = max(dv, np.abs(v[:, im] - 0.5 * (v[:, i0] + v[:, i1]) - h / 8 * (a[:, i0] - a[:, i1])).max(),
                 np.abs(v[:, i1] - v[:, i0] - h / 6 * (a[:, i0] + 4 * a[:, im] + a[:, i1])).max())
    return float(dq), float(dv)


def consistency(solution: GaitSolution | StartSolution) -> Consistency:
    """Recompute every residual of :class:`Consistency` with the project's numeric model (each
    phase's rolling references its own where it has them: a start's steps)."""
    problem = solution.problem
    model = problem.model
    mu = problem.limits.friction_coefficient
    refs = {"right": solution.references["right"], "left": solution.references["left"]}
    D = model.torque_distribution()
    out = dict.fromkeys(("dq", "dv", "eom", "id_tau", "id_lam", "ds_split",
                         "pos", "vel", "off", "fric"), 0.0)
    fy_min, clearance = np.inf, np.inf
    for phase in solution.phases:
        dq, dv = _hs_defects(phase.time_s, phase.q, phase.v, phase.a)
        out["dq"], out["dv"] = max(out["dq"], dq), max(out["dv"], dv)
        at = phase.references or refs
        contacts = [FootContact(cast(Side, side), "rolling", (at[side], 0.0), mu) for side in phase.feet]
        sides = [0 if side == "right" else 1 for side in phase.feet]
        for j in range(phase.time_s.size):
            q, v, a, tau = phase.q[:, j], phase.v[:, j], phase.a[:, j], phase.tau[:, j]
            lam = np.concatenate([phase.forces[f, :, j] for f in sides])
            J = constraint_jacobian(model, q, contacts)
            rhs = model.generalized_inverse_dynamics(q, v, a)
            out["eom"] = max(out["eom"], float(np.abs(rhs - D @ tau - J.T @ lam).max()))
            for f, side in zip(sides, phase.feet, strict=True):
                fx, fy = phase.forces[f, :, j]
                fy_min = min(fy_min, float(fy))
                out["fric"] = max(out["fric"], float(abs(fx) - mu * fy))
                geometry = sole_geometry(model.body.leg(side).foot)  # type: ignore[union-attr]
                theta = float(model.segment_angles(q)[FullSegment.RIGHT_FOOT if side == "right"
                                                         else FullSegment.LEFT_FOOT])
                if geometry.pivoting(theta) == 0:
                    x = geometry.contact_forward(theta)
                    foot = model.body.leg(side).foot  # type: ignore[union-attr]
                    out["off"] = max(out["off"], max(0.0, x - foot.toe_m, -foot.heel_m - x))
            if len(phase.feet) == 1 and 0 < j < phase.time_s.size - 1:
                swing = Side.LEFT if phase.feet[0] == "right" else Side.RIGHT
                clearance = min(clearance, float(lowest_sole_point(model, q, swing)[0][1]))
            if j % 2:
                continue
            out["pos"] = max(out["pos"], float(np.abs(constraint_residual(model, q, contacts)).max()))
            out["vel"] = max(out["vel"], float(np.abs(J @ v).max()))
            result = constrained_inverse_dynamics(model, q, v, a, contacts,
                                                  split=lam if len(contacts) > 1 else None)
            out["id_tau"] = max(out["id_tau"], float(np.abs(result.tau - tau).max()))
            out["id_lam"] = max(out["id_lam"], float(np.abs(result.multipliers - lam).max()))
            if len(contacts) > 1:
                own = constrained_inverse_dynamics(model, q, v, a, contacts).multipliers
                out["ds_split"] = max(out["ds_split"], float(np.abs(own - lam).max()))
    return Consistency(out["dq"], out["dv"], out["eom"], out["id_tau"], out["id_lam"], out["ds_split"],
                       out["pos"], out["vel"], fy_min, out["fric"], out["off"], clearance)
