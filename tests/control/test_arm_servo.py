"""The arms unmodelled by the feedback design (control/arm_servo.py): their servos' gains, and a
made controller whose arm joints answer only their own errors, and its legs not at all."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.arm_servo import ARM_COORDINATES, ARM_JOINTS, ARM_SERVO_HZ, arm_servo_gains
from sagittal.sim.walk_setup import WalkConfig, walk_parts


def test_the_gains_put_each_arm_joint_at_the_servo_bandwidth_with_the_body_free() -> None:
    """k_p / I = ω² and k_d / I = 2ω for I = 1/(M⁻¹)_jj: the joint's inertia with the rest of the
    body free, below the diagonal M_jj (the rest held), most for the elbows."""
    model = sg.FullModel(sg.presets.winter_subject())
    q = np.zeros(13)
    q[1] = 0.9
    kp, kd = arm_servo_gains(model, q)
    mass = model.mass_matrix(q)
    free = 1.0 / np.diag(np.linalg.inv(mass))[ARM_COORDINATES]
    w = 2.0 * np.pi * ARM_SERVO_HZ
    np.testing.assert_allclose(kp, free * w**2, rtol=1e-12)
    np.testing.assert_allclose(kd, 2.0 * free * w, rtol=1e-12)
    held = np.diag(mass)[ARM_COORDINATES]
    assert np.all(free < held)


@pytest.fixture(scope="module")
def controllers():  # type: ignore[no-untyped-def]
    """The undisturbed walk's controller with the arms unmodelled and modelled, and its gait."""
    made = {arms: walk_parts(WalkConfig(disturbances="none", arms=arms, cycles=1, engine="python"))
            for arms in ("unmodelled", "modelled")}
    return made


@pytest.mark.parametrize("coordinate", list(ARM_COORDINATES))
def test_an_arm_error_moves_only_its_own_joint_when_the_arms_are_unmodelled(controllers, coordinate) -> None:  # type: ignore[no-untyped-def]
    """A measured arm angle δ off: unmodelled, its own joint's torque changes by −k_p δ and no
    other joint's at all; modelled, the single support's whole-body design answers it on the
    legs too."""
    changes = {}
    for arms, parts in controllers.items():
        t, (q, v, _) = 0.3, parts.desired(0.3)
        answers = []
        for delta in (0.0, 1e-3):
            controller = copy.deepcopy(parts.controller)
            measured = q.copy()
            measured[coordinate] += delta
            tau, _ = controller(t, measured, v.copy(), "right_support", np.array([[0.0, 600.0], [0.0, 0.0]]))
            answers.append(tau)
        changes[arms] = answers[1] - answers[0]
    joint = coordinate - 3
    kp = controllers["unmodelled"].controller.arm_gains[0][list(ARM_JOINTS).index(joint)]
    unmodelled = changes["unmodelled"]
    assert unmodelled[joint] == pytest.approx(-kp * 1e-3, rel=1e-9)
    others = np.delete(np.arange(10), joint)
    assert np.abs(unmodelled[others]).max() < 1e-9
    assert np.abs(changes["modelled"][:6]).max() > 1e-3  # the legs answer a modelled arm
