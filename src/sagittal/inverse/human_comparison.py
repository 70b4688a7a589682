"""Model-based (top-down) nominal torques against the human's bottom-up joint moments.

The inverse plant's joint torque acts + on the child segment, CCW (docs/conventions.md); that is
the net moment on the distal segment that :mod:`sagittal.inverse.human` computes bottom-up from
Winter's force plate. Both are turned into Winter's clinical convention (hip extensor, knee
extensor, ankle plantarflexor +, :data:`~sagittal.inverse.human.CLINICAL_SIGN`) and compared in
N·m/kg over the right leg's single support.

Measured (``sagittal torques``, desired motion ``base="winter_zmp"``, Winter subject), RMS and
correlation over right single support: hip 0.46 N·m/kg (0.80), knee 0.44 (−0.56), ankle 0.48
(0.96); with ``base="winter_body_com"`` hip 0.49 (0.80), knee 0.52 (−0.66), ankle 0.60 (0.29).
The main sources of the differences:

1. **Where the ground force acts.** Top-down, the stance foot's centre of pressure is the
   desired motion's ZMP; bottom-up it is the plate's. The ZMP design follows Winter's progression
   but, for the model's gait to be periodic, δ = 7 cm further forward
   (:mod:`sagittal.inverse.nominal_motion`). 7 cm under about one body weight is ≈ 0.7 N·m/kg
   at the ankle — the early-stance plantarflexor moment the model shows (0.74 against 0.01 at
   11 %) and most of the ankle RMS; late in stance, where the toe limits both, they agree
   (1.60 against 1.53 N·m/kg at 49 %). The same forward shift moves the force line ahead of
   the knee and hip, turning Winter's early-stance knee extensor moment (0.62) into a small
   flexor one (−0.30) and adding a hip extensor moment: the knee's negative correlation.
2. **Kinematics that differ from the human's.** The trunk is held upright and the arms fixed
   (Winter's ½HAT line sways ±9°; the arms swing), so the model's angular momentum and its
   centre of mass relative to the feet differ; that mismatch is what δ absorbs.
3. **Winter's own inconsistency.** His kinematic centre of mass and his plate disagree by up to
   0.3 BW horizontally in double support and by 4 % in the vertical impulse over a stride
   (:meth:`~sagittal.reference.force_plate.ForcePlate.both_feet_bw`); the top-down moments
   inherit the first, the bottom-up the second.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray, FullJoint
from sagittal.errors import ParameterError
from sagittal.inverse.human import CLINICAL_SIGN, JOINTS, HumanJointMoments
from sagittal.inverse.inverse_plant import InversePlant
from sagittal.inverse.nominal_motion import RIGHT_SUPPORT

__all__ = ["HumanComparison", "compare_with_human", "model_clinical_moments"]

_RIGHT_JOINTS = (FullJoint.RIGHT_HIP, FullJoint.RIGHT_KNEE, FullJoint.RIGHT_ANKLE)


def model_clinical_moments(plant: InversePlant) -> FloatArray:
    """The right leg's nominal torques in Winter's clinical convention [N·m], shape (3, n),
    rows hip, knee, ankle (:data:`~sagittal.inverse.human.JOINTS`)."""
    tau = np.asarray(plant.tau_Nm)[list(_RIGHT_JOINTS)]
    return np.asarray(CLINICAL_SIGN)[:, None] * tau


@dataclass(frozen=True)
class HumanComparison:
    """Top-down against bottom-up moments on the frames of the right single support.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        Model clock (0 at right heel contact) [s].
    model_Nm_per_kg, human_Nm_per_kg : ndarray, shape (3, n)
        Clinical moments, rows hip, knee, ankle [N·m/kg].
    rms_Nm_per_kg : ndarray, shape (3,)
        RMS of model − human per joint [N·m/kg].
    correlation : ndarray, shape (3,)
        Pearson correlation per joint.
    """

    time_s: FloatArray
    model_Nm_per_kg: FloatArray
    human_Nm_per_kg: FloatArray
    rms_Nm_per_kg: FloatArray
    correlation: FloatArray

    def as_dict(self) -> dict[str, dict[str, float]]:
        """{joint: {"rms_Nm_per_kg": …, "correlation": …}} for reports."""
        return {j: {"rms_Nm_per_kg": float(self.rms_Nm_per_kg[i]), "correlation": float(self.correlation[i])}
                for i, j in enumerate(JOINTS)}


def compare_with_human(plant: InversePlant, human: HumanJointMoments, heel_strike_frame: int,
                       frame_interval_s: float, body_mass_kg: float) -> HumanComparison:
    """RMS and correlation of the model's right-leg torques against the human's, single support.

    Parameters
    ----------
    plant : InversePlant
        Evaluated at the human's frames on the model clock: ``plant.time_s[k]`` must be
        ``(frame_k − heel_strike_frame) · frame_interval_s`` for the frames of one stride.
    human : HumanJointMoments
    heel_strike_frame : int
        The human's right heel-contact frame that the model clock starts at (Winter: 28).
    frame_interval_s : float
        [s] (Winter: 0.0143).
    body_mass_kg : float
        Mass for the per-kg normalisation of the model torques [kg].
    """
    frames = heel_strike_frame + np.rint(np.asarray(plant.time_s) / frame_interval_s).astype(int)
    if not np.allclose((frames - heel_strike_frame) * frame_interval_s, plant.time_s, atol=1e-9):
        raise ParameterError("plant.time_s", "<times>", "the human's frame times on the model clock")
    index = {int(f): i for i, f in enumerate(human.frame)}
    missing = [int(f) for f in frames if int(f) not in index]
    if missing:
        raise ParameterError("plant.time_s", f"frames {missing[:3]}…", "frames the human data hold")
    single: npt.NDArray[np.bool_] = np.array([p == RIGHT_SUPPORT for p in plant.phase])
    cols = np.array([index[int(f)] for f in frames])[single]
    human_m = np.asarray(human.clinical_Nm_per_kg)[:, cols]
    model_m = model_clinical_moments(plant)[:, single] / body_mass_kg
    rms = np.sqrt(np.mean((model_m - human_m) ** 2, axis=1))
    corr = np.array([np.corrcoef(model_m[i], human_m[i])[0, 1] for i in range(3)])
    return HumanComparison(np.asarray(plant.time_s)[single], model_m, human_m, rms, corr)
