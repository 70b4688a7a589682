"""The inverse plant (eq. 13) along the nominal motion: consistency, forces, peaks, Winter's plate."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.inverse.inverse_plant import (
    full_inverse_plant,
    leg_length_m,
    reduced_inverse_plant,
)
from sagittal.inverse.nominal_motion import DOUBLE_SUPPORT, nominal_motion
from sagittal.model.contact import (
    FootContact,
    constrained_forward_dynamics,
    constrained_inverse_dynamics,
    constraint_jacobian,
)
from sagittal.reference.builtin import builtin_gait


@pytest.fixture(scope="module")
def model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


@pytest.fixture(scope="module")
def motion(model):  # type: ignore[no-untyped-def]
    gait = builtin_gait()
    return nominal_motion(model, gait, np.linspace(0.0, 2 * gait.period_s, 300, endpoint=False))


@pytest.fixture(scope="module")
def wrench(model, motion):  # type: ignore[no-untyped-def]
    return full_inverse_plant(model, motion, "wrench")


@pytest.fixture(scope="module")
def rolling(model, motion):  # type: ignore[no-untyped-def]
    return full_inverse_plant(model, motion, "rolling")


def _single(plant) -> np.ndarray:  # type: ignore[no-untyped-def]
    return np.array([p != DOUBLE_SUPPORT for p in plant.phase])


def test_wrench_torques_reproduce_the_motion(model, motion, wrench) -> None:
    assert wrench.residual.max() <= 1e-8
    for i in range(0, len(motion), 7):
        q, v, a = motion.state(i)
        contacts = [FootContact.at(model, q, c.side, "flat") for c in motion.contacts[i]]
        out = constrained_inverse_dynamics(model, q, v, a, contacts)
        np.testing.assert_allclose(out.tau, wrench.tau_Nm[:, i], atol=1e-9)
        J = constraint_jacobian(model, q, contacts)
        generalized = model.torque_distribution() @ out.tau + J.T @ out.multipliers
        acc = model.forward_dynamics(q, v, generalized)
        np.testing.assert_allclose(acc, a, rtol=0, atol=1e-8 * max(1.0, np.abs(a).max()))


def test_rolling_inverse_plant_inverts_constrained_forward_dynamics(model, motion, rolling) -> None:
    single = _single(rolling)
    # Along the nominal motion single rolling support is underactuated: a base residual remains
    # (the ground moment about the contact point the motion would need), so the torques alone do
    # not reproduce it. Recorded, not hidden:
    assert rolling.residual[single].max() > 1.0
    assert rolling.residual[~single].max() <= 1e-8
    # Where the motion is dynamically consistent (the accelerations that constrained forward
    # dynamics gives), the rolling inverse plant returns the torques it was given.
    for i in np.flatnonzero(single)[::9]:
        q, v, _ = motion.state(i)
        contacts = list(motion.contacts[i])
        tau = rolling.tau_Nm[:, i]
        fd = constrained_forward_dynamics(model, q, v, tau, contacts)
        back = constrained_inverse_dynamics(model, q, v, fd.acceleration, contacts)
        assert back.residual <= 1e-8
        np.testing.assert_allclose(back.tau, tau, rtol=0, atol=1e-8 * max(1.0, np.abs(tau).max()))


def test_foot_forces_sum_to_the_com_law(wrench, rolling) -> None:
    total = wrench.foot_force_N.sum(axis=0)
    assert np.abs(total - wrench.com_force_N).max() <= 1e-8 * wrench.body_weight_N
    ds = ~_single(rolling)
    total = rolling.foot_force_N.sum(axis=0)[:, ds]
    assert np.abs(total - rolling.com_force_N[:, ds]).max() <= 1e-8 * rolling.body_weight_N


def test_normalisation(model, wrench) -> None:
    body = model.body
    assert wrench.leg_length_m == pytest.approx(body.right_leg.thigh.length_m
                                                + body.right_leg.shank.length_m
                                                + body.right_leg.foot.ankle_height_m)
    assert leg_length_m(model) == wrench.leg_length_m
    np.testing.assert_allclose(wrench.normalised_torques() * wrench.body_weight_N * wrench.leg_length_m,
                               wrench.tau_Nm)


def test_reduced_inverse_plant_signs(model, motion) -> None:
    red = reduced_inverse_plant(model, motion)
    assert red.tau_Nm.shape == (5, len(motion)) and np.all(np.isfinite(red.tau_Nm))
    np.testing.assert_allclose(red.full_sign_torques()[[0, 2, 4]], -red.tau_Nm[[0, 2, 4]])
    # Measured: the stance ankle carries the largest torque of the reduced model.
    peak = np.abs(red.normalised_torques()).max(axis=1)
    assert peak.argmax() == 0


def test_plate_comparison_splits_and_single_support(model) -> None:
    from sagittal.inverse.inverse_plant import compare_with_force_plate
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.reference.segment_reference import builtin_segment_reference

    plate = load_winter_force_plate()
    t = plate.time_s[plate.stance_mask()] - plate.stance_window()[0]
    plant = full_inverse_plant(model, nominal_motion(model, builtin_segment_reference(), t))
    out = {s: compare_with_force_plate(model, plant, plate, source=s)
           for s in ("right_foot", "com", "transfer")}
    single = out["com"].single_support
    assert 10 < single.sum() < single.size
    # Single support needs no split: the three sources agree there, frame by frame and in metrics.
    for s in ("right_foot", "transfer"):
        np.testing.assert_allclose(out[s].model_bw[:, single], out["com"].model_bw[:, single], atol=1e-9)
        np.testing.assert_allclose(out[s].single_rms_bw, out["com"].single_rms_bw, atol=1e-12)
    # The transfer split is the timing weight times the whole-body force, in [0, 1] of it.
    share = plant.load_share[0]
    np.testing.assert_allclose(out["transfer"].model_bw, share * out["com"].model_bw, atol=1e-12)
    assert np.all(np.isfinite(out["transfer"].correlation))
    with pytest.raises(sg.errors.ParameterError):
        compare_with_force_plate(model, plant, plate, source="plate")  # type: ignore[arg-type]


def test_winter_body_com_base_matches_the_plate_in_single_support(model) -> None:
    from sagittal.inverse.inverse_plant import compare_with_force_plate
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.reference.segment_reference import builtin_segment_reference

    plate = load_winter_force_plate()
    t = plate.time_s[plate.stance_mask()] - plate.stance_window()[0]
    motion = nominal_motion(model, builtin_segment_reference(), t, base="winter_body_com")
    plant = full_inverse_plant(model, motion)
    c = compare_with_force_plate(model, plant, plate, source="com")
    # Measured (Winter subject): single-support vertical correlation 0.963 (rolling-foot base
    # 0.53), RMS 0.085 BW; horizontal 0.92, 0.056 BW.
    assert c.single_correlation[1] >= 0.95
    # Split-free over the whole right stance, against both feet by half-cycle symmetry:
    # measured vertical 0.960 / 0.067 BW, horizontal 0.914 / 0.084 BW (issue target 0.95 / 0.08).
    total = compare_with_force_plate(model, plant, plate, source="total")
    print(f"\nmodel total vs plate both feet over stance: correlation {total.correlation}, "
          f"RMS {total.rms_bw} BW (horizontal, vertical)")
    assert total.correlation[1] >= 0.95 and total.rms_bw[1] <= 0.08
    np.testing.assert_allclose(total.model_bw, plant.com_force_N / plant.body_weight_N, atol=1e-12)


def test_zmp_base_meets_the_plate_targets_and_the_fig15_shape(model) -> None:
    from sagittal.conventions import FullJoint
    from sagittal.inverse.inverse_plant import compare_with_force_plate
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.reference.segment_reference import builtin_segment_reference

    gait = builtin_segment_reference()
    plate = load_winter_force_plate()
    t = plate.time_s[plate.stance_mask()] - plate.stance_window()[0]
    at_plate = full_inverse_plant(model, nominal_motion(model, gait, t, base="winter_zmp"))
    split = compare_with_force_plate(model, at_plate, plate, source="right_foot")
    total = compare_with_force_plate(model, at_plate, plate, source="total")
    print(f"\nwinter_zmp vs plate over stance, (horizontal, vertical): right foot correlation "
          f"{split.correlation}, RMS {split.rms_bw} BW; both feet {total.correlation}, {total.rms_bw} BW")
    # Measured: right foot 0.982 / 0.073 BW vertical; both feet 0.960 / 0.067 BW.
    assert split.correlation[1] >= 0.95 and split.rms_bw[1] <= 0.08
    assert total.correlation[1] >= 0.95 and total.rms_bw[1] <= 0.08
    cycle = np.linspace(0.0, gait.period_s, 200, endpoint=False)
    plant = full_inverse_plant(model, nominal_motion(model, gait, cycle, base="winter_zmp"))
    value, where = plant.peak(FullJoint.RIGHT_ANKLE, -1.0)
    print(f"right ankle plantarflexion peak {value:.3f} BW·LL at {where:.1f} % "
          f"(admissible {100 * plant.admissible.mean():.0f} %)")
    # Fig. 15's shape: the plantarflexion peak in late stance (measured −0.201 BW·LL at 44.5 %;
    # Winter bottom-up 0.195 BW·LL at 47.8 %).
    assert 35.0 <= where <= 60.0 and -0.3 < value < -0.15
    assert plant.admissible.mean() > 0.9
