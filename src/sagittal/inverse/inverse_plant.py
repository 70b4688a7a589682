"""The inverse plant (paper §2.2.2, eq. 13): nominal joint torques along the nominal motion.

Eq. (13), τ = D⁻¹ (M q̈ + C q̇ + G), is exact for the paper's reduced model (D square, the stance
ankle a pivot that takes any torque): :func:`reduced_inverse_plant`. For the full model the
ground is part of the plant, and eq. (13) becomes constrained inverse dynamics
(:func:`sagittal.model.contact.constrained_inverse_dynamics`) with the stance feet of
:func:`~sagittal.inverse.nominal_motion.nominal_motion`: :func:`full_inverse_plant`.

Foot models of the full inverse plant (``foot_model``)
------------------------------------------------------
* ``"wrench"`` (default) — every stance foot takes a full ground wrench (Fx, Fy, moment): the
  contact's Jacobian is the foot's as a rigid body (a ``flat`` FootContact placed where the foot
  is at that instant). Three base equations, three or more unknowns: single support is unique
  and exact (``residual`` at rounding), and the centre of pressure follows from the moment, as
  for a human foot and the paper's pivot with its ankle torque. Admissibility: the foot pushes,
  friction cone, CoP between heel and toe (x).
* ``"rolling"`` — the base foot as the rigid rolling sole of Fig. 7 (2 multipliers at the
  contact point). Single support is then **underactuated**: the ground cannot give the moment
  about the contact point that the human angles with an upright trunk need, the least-squares
  multipliers leave a base residual (recorded per sample, N or N·m) and the torques do not
  reproduce the motion. Kept because it is what a rigid rolling robot foot can do; its
  residual measures how far the nominal motion is from one such a robot can walk.

Double support uses both feet, with the least-torque admissible split of
:func:`~sagittal.model.contact.constrained_inverse_dynamics` (``admissible``, ``residual``,
``message`` recorded per sample). The ground force model of Fig. 18 is the whole-body law
F = m (a_com − g) (:attr:`InversePlant.com_force_N`); the split between the feet is the inverse
dynamics' per-foot forces (:attr:`InversePlant.foot_force_N`).

Normalisation (Fig. 15): torques / (BW · LL), BW = m g of the model, LL = thigh + shank + ankle
height of the right leg, only at the edge (:meth:`InversePlant.normalised_torques`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray, FullJoint, FullSegment
from sagittal.errors import ParameterError
from sagittal.inverse.nominal_motion import NominalMotion
from sagittal.model.contact import FootContact, constrained_inverse_dynamics
from sagittal.model.planar import FullModel, ReducedModel
from sagittal.reference.force_plate import ForcePlate

__all__ = [
    "GroundForceComparison",
    "InversePlant",
    "ReducedInversePlant",
    "compare_with_force_plate",
    "full_inverse_plant",
    "leg_length_m",
    "reduced_inverse_plant",
    "reduced_phi",
]

FootModel = Literal["wrench", "rolling"]
_SIDES = ("right", "left")


def leg_length_m(model: FullModel | ReducedModel) -> float:
    """LL of Fig. 15: thigh + shank + ankle height of the right leg [m]."""
    if model.body is None:
        raise ParameterError("model", model, "a model built from BodyParameters")
    return float(model.body.leg_length_m)


@dataclass(frozen=True)
class InversePlant:
    """Nominal torques and ground forces of the full model along a nominal motion.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    cycle_percent : ndarray, shape (n,)
        % of the gait cycle from right heel strike.
    phase : tuple of str, length n
    tau_Nm : ndarray, shape (10, n)
        Joint torques [N·m], rows :class:`~sagittal.conventions.FullJoint` (+ on the child).
    foot_force_N : ndarray, shape (2, 2, n)
        Ground's force on the [right, left] foot, (x, y) [N]; zero when the foot is off.
    cop_x_m : ndarray, shape (2, n)
        Centre of pressure x of each foot [m]; NaN when off (or unloaded).
    com_force_N : ndarray, shape (2, n)
        m (a_com − g) [N]: the total ground force the motion needs (Fig. 18's model force).
    residual : ndarray, shape (n,)
        Largest base-equation residual of the inverse dynamics [N or N·m].
    admissible : ndarray of bool, shape (n,)
    message : tuple of str, length n
    foot_model : str
    body_weight_N : float
        m g of the model.
    leg_length_m : float
        LL, thigh + shank + ankle height [m].
    load_share : ndarray, shape (2, n), optional
        The motion's timing-based load-transfer weights of the [right, left] foot
        (:attr:`~sagittal.inverse.nominal_motion.NominalMotion.load_share`).
    """

    time_s: FloatArray
    cycle_percent: FloatArray
    phase: tuple[str, ...]
    tau_Nm: FloatArray
    foot_force_N: FloatArray
    cop_x_m: FloatArray
    com_force_N: FloatArray
    residual: FloatArray
    admissible: npt.NDArray[np.bool_]
    message: tuple[str, ...]
    foot_model: str
    body_weight_N: float
    leg_length_m: float
    load_share: FloatArray | None = None

    def normalised_torques(self) -> FloatArray:
        """τ / (BW · LL), shape (10, n) (Fig. 15's normalisation)."""
        return self.tau_Nm / (self.body_weight_N * self.leg_length_m)

    def peak(self, joint: FullJoint, sign: float = 1.0) -> tuple[float, float]:
        """(value in BW·LL, % cycle) of the largest ``sign``·τ of one joint."""
        values = sign * self.normalised_torques()[joint]
        i = int(np.argmax(values))
        return float(sign * values[i]), float(self.cycle_percent[i])


def _wrench_contact(model: FullModel, q: FloatArray, c: FootContact) -> FootContact:
    return FootContact.at(model, q, c.side, "flat", c.friction_coefficient)


def full_inverse_plant(model: FullModel, motion: NominalMotion, foot_model: FootModel = "wrench",
                       torque_weights: FloatArray | None = None, load_share: bool = False) -> InversePlant:
    """Eq. (13) for the full model along ``motion``: constrained inverse dynamics per sample.

    Parameters
    ----------
    model : FullModel
        The model ``motion`` was made for.
    motion : NominalMotion
    foot_model : {"wrench", "rolling"}
        See the module docstring.
    torque_weights : ndarray, shape (10,), optional
        W of the double-support least-torque split.
    load_share : bool
        Impose the motion's :attr:`~sagittal.inverse.nominal_motion.NominalMotion.load_share` on
        the double-support split (a designed transfer) instead of leaving it to least torque.

    Returns
    -------
    InversePlant
    """
    if foot_model not in ("wrench", "rolling"):
        raise ParameterError("foot_model", foot_model, "'wrench' or 'rolling'")
    n = len(motion)
    tau = np.zeros((model.nu, n))
    feet = np.zeros((2, 2, n))
    cop = np.full((2, n), np.nan)
    com = np.zeros((2, n))
    residual = np.zeros(n)
    admissible = np.zeros(n, dtype=bool)
    messages = []
    gravity = np.array([0.0, -model.gravity_m_s2])
    for i in range(n):
        q, v, a = motion.state(i)
        contacts = list(motion.contacts[i])
        if foot_model == "wrench":
            contacts = [_wrench_contact(model, q, c) for c in contacts]
        share = ([float(motion.load_share[_SIDES.index(c.side), i]) for c in contacts]
                 if load_share and len(contacts) == 2 else None)
        out = constrained_inverse_dynamics(model, q, v, a, contacts, torque_weights=torque_weights,
                                           normal_share=share)
        tau[:, i] = out.tau
        for f in out.feet:
            k = _SIDES.index(f.side)
            feet[k, :, i] = f.force
            cop[k, i] = f.cop_x
        com[:, i] = model.total_mass_kg * (model.center_of_mass_acceleration(q, v, a) - gravity)
        residual[i], admissible[i] = out.residual, out.admissible
        messages.append(out.message)
    return InversePlant(motion.time_s, 100.0 * motion.cycle_fraction, tuple(motion.phase), tau, feet,
                        cop, com, residual, admissible, tuple(messages), foot_model,
                        model.total_mass_kg * model.gravity_m_s2, leg_length_m(model),
                        np.array(motion.load_share, dtype=float))


# --- the reduced model -----------------------------------------------------------------------------
def reduced_phi(model: FullModel, motion: NominalMotion) -> tuple[FloatArray, FloatArray, FloatArray,
                                                                  tuple[str, ...]]:
    """φ = [φ1, φ2, φ4, φ5, φ6] of the reduced model from the full motion, with the base foot standing.

    φ1, φ2 (stance shank, thigh from the upward vertical) equal the full model's absolute shank and
    thigh angles (the segment's ankle → knee and knee → hip lines are ``up(θ)`` when its knee →
    ankle and hip → knee lines are ``down(θ)``); φ4, φ5 (swing shank, thigh from the downward
    vertical) are the swing leg's absolute angles; φ6 is the trunk. All exact, with rates and
    accelerations (the map is linear).

    Returns
    -------
    phi, phi_d, phi_dd : ndarray, shape (5, n)
        [rad, rad/s, rad/s²].
    stance : tuple of str, length n
        The stance leg of each sample (the base foot).
    """
    S = np.asarray(model.kernels.SEGMENT_ANGLE_MAP, dtype=float)
    rows = {"right": [FullSegment.RIGHT_SHANK, FullSegment.RIGHT_THIGH],
            "left": [FullSegment.LEFT_SHANK, FullSegment.LEFT_THIGH]}
    out = [np.empty((5, len(motion))) for _ in range(3)]
    for i, side in enumerate(motion.base_side):
        swing = "left" if side == "right" else "right"
        maps = S[[*rows[side], *rows[swing], FullSegment.TRUNK]]
        for k, x in enumerate((motion.q, motion.qd, motion.qdd)):
            out[k][:, i] = maps @ x[:, i]
    return out[0], out[1], out[2], tuple(motion.base_side)


@dataclass(frozen=True)
class ReducedInversePlant:
    """Eq. (13) on the reduced model along the full motion's stance legs.

    Attributes
    ----------
    time_s, cycle_percent : ndarray, shape (n,)
    stance : tuple of str, length n
    phi : ndarray, shape (5, n)
        [rad].
    tau_Nm : ndarray, shape (5, n)
        τ = [τ1, τ2, τ4, τ5, τ6] (:class:`~sagittal.conventions.ReducedJoint`), the paper's signs:
        τ1 = −τ_ankle(full), τ4 = −τ_hip(full, stance), τ6 = −τ_hip(full, swing); knees agree.
    body_weight_N, leg_length_m : float
    """

    time_s: FloatArray
    cycle_percent: FloatArray
    stance: tuple[str, ...]
    phi: FloatArray
    tau_Nm: FloatArray
    body_weight_N: float
    leg_length_m: float

    def normalised_torques(self) -> FloatArray:
        """τ / (BW · LL), shape (5, n)."""
        return self.tau_Nm / (self.body_weight_N * self.leg_length_m)

    def full_sign_torques(self) -> FloatArray:
        """The torques in the full model's signs: stance ankle, stance knee, stance hip, swing
        knee, swing hip, shape (5, n) [N·m]."""
        signs = np.array([-1.0, 1.0, -1.0, 1.0, -1.0])[:, None]
        return signs * self.tau_Nm


def reduced_inverse_plant(full: FullModel, motion: NominalMotion) -> ReducedInversePlant:
    """Eq. (13), τ = D⁻¹ (M φ̈ + C φ̇ + G + B φ̇), on the reduced model of ``full.body`` along
    the stance legs of ``motion`` (the base foot stands; the model switches legs at heel strike).
    Double support is treated as single support on the base foot: the reduced model has no
    second contact (the paper's own simplification)."""
    if full.body is None:
        raise ParameterError("full", full, "a FullModel built from BodyParameters")
    phi, phid, phidd, stance = reduced_phi(full, motion)
    models = {s: ReducedModel(full.body, full.gravity_m_s2, stance=s) for s in _SIDES}
    tau = np.empty_like(phi)
    for i, side in enumerate(stance):
        tau[:, i] = models[side].inverse_dynamics(np.ascontiguousarray(phi[:, i]),
                                                  np.ascontiguousarray(phid[:, i]),
                                                  np.ascontiguousarray(phidd[:, i]))
    red = models["right"]
    return ReducedInversePlant(motion.time_s, 100.0 * motion.cycle_fraction, stance, phi, tau,
                               red.total_mass_kg * red.gravity_m_s2, leg_length_m(full))


# --- Fig. 18: the ground force against Winter's force plate ------------------------------------
@dataclass(frozen=True)
class GroundForceComparison:
    """The model's right-foot ground force against Winter's plate over one right stance.

    Attributes
    ----------
    time_s : ndarray, shape (m,)
        Plate frame times within the stance, from the right heel strike [s].
    model_bw, plate_bw : ndarray, shape (2, m)
        Horizontal and vertical force on the right foot (both feet for ``source="total"``), in
        body weights (model: its own BW).
    correlation : ndarray, shape (2,)
        Pearson correlation (horizontal, vertical) over the whole right stance.
    rms_bw : ndarray, shape (2,)
        RMS difference (horizontal, vertical) [BW] over the whole right stance.
    source : str
        How the model's right-foot force is taken (:func:`compare_with_force_plate`).
    single_support : ndarray of bool, shape (m,)
        The frames in the model's right single support.
    single_correlation, single_rms_bw : ndarray, shape (2,)
        The same metrics over the single-support frames alone (no split needed there).
    """

    time_s: FloatArray
    model_bw: FloatArray
    plate_bw: FloatArray
    correlation: FloatArray
    rms_bw: FloatArray
    source: str
    single_support: npt.NDArray[np.bool_]
    single_correlation: FloatArray
    single_rms_bw: FloatArray


def _metrics(model_bw: FloatArray, plate_bw: FloatArray) -> tuple[FloatArray, FloatArray]:
    corr = np.array([np.corrcoef(model_bw[k], plate_bw[k])[0, 1] for k in range(2)])
    return corr, np.sqrt(np.mean((model_bw - plate_bw) ** 2, axis=1))


def compare_with_force_plate(model: FullModel, plant_of_times: InversePlant, plate: ForcePlate,
                             source: Literal["right_foot", "com", "transfer", "total"] = "right_foot"
                             ) -> GroundForceComparison:
    """Correlation and RMS of the model's right-foot force against Winter's plate (Fig. 18).

    ``plant_of_times`` must be the inverse plant evaluated at the plate's stance frames, shifted to
    the model's clock: ``plate.time_s[plate.stance_mask()] − plate.stance_window()[0]``.

    The plate is under the right foot only; in double support the model's total ground force
    m (a_com − g) is shared between the feet, and ``source`` says how the right foot's part is
    taken:

    * ``"right_foot"`` — the inverse dynamics' per-foot force (the least-torque admissible split
      of two wrench feet; a property of the optimiser, not of a human);
    * ``"com"`` — all of m (a_com − g) on the right foot (an upper bound in double support);
    * ``"transfer"`` — the timing-based load transfer: the right share
      :attr:`InversePlant.load_share` (the quintic smoothstep of the double-support phase, 0 → 1
      in loading response and 1 → 0 in pre-swing, from the gait's heel strikes and toe offs only,
      never from the plate) times m (a_com − g);
    * ``"total"`` — no split: the model's m (a_com − g) against the plate's force on *both*
      feet by half-cycle symmetry (:meth:`~sagittal.reference.force_plate.ForcePlate.
      both_feet_bw`: right(t) + right(t + T/2)). This compares what the desired motion alone
      determines; the assumption is the plate's, not the model's.

    In single support the three agree (one foot carries everything); the single-support metrics
    (:attr:`GroundForceComparison.single_correlation`) need no split at all.
    """
    if source not in ("right_foot", "com", "transfer", "total"):
        raise ParameterError("source", source, "'right_foot', 'com', 'transfer' or 'total'")
    mask = plate.stance_mask()
    t = plate.time_s[mask] - plate.stance_window()[0]
    if plant_of_times.time_s.shape != t.shape or not np.allclose(plant_of_times.time_s, t):
        raise ParameterError("plant_of_times", "<InversePlant>",
                             "the inverse plant at the plate's right-stance frames")
    plate_bw = np.array([plate.horizontal_bw[mask], plate.vertical_bw[mask]])
    if source == "right_foot":
        force = plant_of_times.foot_force_N[0]
    elif source == "total":
        force = plant_of_times.com_force_N
        plate_bw = plate.both_feet_bw(t)
    elif source == "com":
        force = plant_of_times.com_force_N
    else:
        if plant_of_times.load_share is None:
            raise ParameterError("plant_of_times", "<InversePlant>", "an inverse plant with load_share")
        force = plant_of_times.load_share[0] * plant_of_times.com_force_N
    model_bw = force / plant_of_times.body_weight_N
    corr, rms = _metrics(model_bw, plate_bw)
    single = np.array([p == "right_support" for p in plant_of_times.phase])
    if single.sum() >= 3:
        s_corr, s_rms = _metrics(model_bw[:, single], plate_bw[:, single])
    else:
        s_corr = s_rms = np.full(2, np.nan)
    return GroundForceComparison(t, model_bw, plate_bw, corr, rms, source, single, s_corr, s_rms)
