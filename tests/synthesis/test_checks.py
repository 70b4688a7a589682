"""The consistency check, and the given-split option of the project's constrained inverse dynamics
it runs through in double support."""

from __future__ import annotations

from dataclasses import replace
from typing import cast

import numpy as np
import pytest
from scipy.linalg import null_space

from sagittal.conventions import FullCoordinate, Side
from sagittal.errors import ParameterError
from sagittal.model.contact import FootContact, constrained_inverse_dynamics, constraint_jacobian
from sagittal.synthesis.checks import consistency


def _double_support_node(gait):  # type: ignore[no-untyped-def]
    phase = gait.phases[0]
    j = 2 * ((phase.time_s.size - 1) // 4)  # a node in the middle of double support
    contacts = [FootContact(cast(Side, side), "rolling", (gait.references[side], 0.0), 0.6)
                for side in phase.feet]
    lam = np.concatenate([phase.forces[0, :, j], phase.forces[1, :, j]])
    return phase.q[:, j], phase.v[:, j], phase.a[:, j], phase.tau[:, j], contacts, lam


def test_a_given_split_keeps_its_free_part_and_the_motion_fixes_the_rest(default_gait) -> None:  # type: ignore[no-untyped-def]
    model = default_gait.problem.model
    q, v, a, tau, contacts, lam = _double_support_node(default_gait)
    same = constrained_inverse_dynamics(model, q, v, a, contacts, split=lam)
    np.testing.assert_allclose(same.multipliers, lam, atol=1e-6)
    np.testing.assert_allclose(same.tau, tau, atol=1e-6)
    base = constraint_jacobian(model, q, contacts).T[:FullCoordinate.RIGHT_HIP]
    free = null_space(base)[:, 0]  # the one direction the base equations leave free
    shifted = constrained_inverse_dynamics(model, q, v, a, contacts, split=lam + 50.0 * free)
    np.testing.assert_allclose(shifted.multipliers, lam + 50.0 * free, atol=1e-6)
    assert np.abs(shifted.tau - tau).max() > 1.0  # a different split needs different torques
    rejected = base.T @ np.array([40.0, -30.0, 5.0])  # a change the base equations reject
    back = constrained_inverse_dynamics(model, q, v, a, contacts, split=lam + rejected)
    np.testing.assert_allclose(back.multipliers, lam, atol=1e-6)
    assert back.residual <= 1e-6


def test_a_split_of_the_wrong_size_or_with_normal_share_is_refused(default_gait) -> None:  # type: ignore[no-untyped-def]
    model = default_gait.problem.model
    q, v, a, _, contacts, lam = _double_support_node(default_gait)
    with pytest.raises(ParameterError, match="split"):
        constrained_inverse_dynamics(model, q, v, a, contacts, split=lam[:3])
    with pytest.raises(ParameterError, match="split"):
        constrained_inverse_dynamics(model, q, v, a, contacts, split=lam, normal_share=(0.5, 0.5))


def test_the_check_sees_torques_that_do_not_match_the_split(default_gait) -> None:  # type: ignore[no-untyped-def]
    phase = default_gait.phases[0]
    tau = phase.tau.copy()
    tau[0, 2] += 1.0  # the right hip at a double-support node, 1 N·m off
    broken = replace(default_gait, phases=(replace(phase, tau=tau), *default_gait.phases[1:]))
    assert consistency(broken).id_torque_Nm == pytest.approx(1.0, abs=1e-5)
    assert consistency(default_gait).id_torque_Nm <= 1e-6
