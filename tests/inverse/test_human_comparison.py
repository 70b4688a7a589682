"""Top-down nominal torques against the bottom-up human moments: conventions and alignment."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.conventions import FullJoint
from sagittal.inverse.human import CLINICAL_SIGN, winter_joint_moments
from sagittal.inverse.human_comparison import compare_with_human, model_clinical_moments
from sagittal.inverse.inverse_plant import full_inverse_plant
from sagittal.inverse.nominal_motion import nominal_motion
from sagittal.reference.segment_reference import builtin_segment_reference
from tests.support import WINTER_DIR

MODEL = sg.FullModel(sg.presets.winter_subject())
FRAME_S = 0.0143


def _plant(times: np.ndarray):  # type: ignore[no-untyped-def]
    return full_inverse_plant(MODEL, nominal_motion(MODEL, builtin_segment_reference(), times))


def test_clinical_signs_of_the_model_torques() -> None:
    plant = _plant(np.array([0.1, 0.3]))
    clinical = model_clinical_moments(plant)
    rows = [FullJoint.RIGHT_HIP, FullJoint.RIGHT_KNEE, FullJoint.RIGHT_ANKLE]
    np.testing.assert_array_equal(clinical, np.asarray(CLINICAL_SIGN)[:, None] * plant.tau_Nm[rows])


def test_comparison_over_single_support() -> None:
    human = winter_joint_moments(WINTER_DIR)
    plant = _plant(np.arange(69) * FRAME_S)
    result = compare_with_human(plant, human, 28, FRAME_S, MODEL.total_mass_kg)
    # Right single support: left toe off (≈ 11 %) to left heel contact (50 %) of 69 frames.
    assert 24 <= result.time_s.size <= 30
    assert np.all(np.isfinite(result.rms_Nm_per_kg)) and np.all(np.abs(result.correlation) <= 1.0)
    print("top-down vs bottom-up over right single support:", result.as_dict())


def test_misaligned_times_are_refused() -> None:
    human = winter_joint_moments(WINTER_DIR)
    with pytest.raises(sg.ParameterError, match="frame times"):
        compare_with_human(_plant(np.array([0.001, 0.1])), human, 28, FRAME_S, MODEL.total_mass_kg)
