"""The full model's nominal motion along the built-in gait: contact, derivatives, phases, jumps."""

from __future__ import annotations

import numpy as np
import pytest

import sagittal as sg
from sagittal.conventions import FullCoordinate, FullSegment
from sagittal.inverse.nominal_motion import (
    DOUBLE_SUPPORT,
    LEFT_SUPPORT,
    RIGHT_SUPPORT,
    nominal_motion,
    switch_jumps,
)
from sagittal.model.contact import FootContact
from sagittal.reference.builtin import builtin_gait


@pytest.fixture(scope="module")
def model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


@pytest.fixture(scope="module")
def gait():  # type: ignore[no-untyped-def]
    return builtin_gait()


def test_base_foot_rolls_exactly(model, gait) -> None:
    t = np.linspace(-0.3, 2.5 * gait.period_s, 601)
    motion = nominal_motion(model, gait, t)
    worst_single = worst = 0.0
    for i in range(len(motion)):
        base = [c for c in motion.contacts[i] if c.side == motion.base_side[i]]
        assert len(base) == 1 and base[0].kind == "rolling"
        r = float(np.abs(model.constraint_residual(motion.state(i)[0], base)).max())
        worst = max(worst, r)
        if motion.phase[i] != DOUBLE_SUPPORT:
            worst_single = max(worst_single, r)
        # Velocity level too: the contact point is at rest.
        v = model.constraint_jacobian(motion.state(i)[0], base) @ motion.state(i)[1]
        assert np.abs(v).max() <= 1e-9
    assert worst_single <= 1e-9
    assert worst <= 1e-9


def test_phases_follow_the_gait_events(model, gait) -> None:
    T = gait.period_s
    eps = 1e-6
    hs_l, to_l, to_r = gait.heel_strike_s("left"), gait.toe_off_s("left"), gait.toe_off_s("right")
    t = np.array([eps, to_l - eps, to_l + eps, hs_l - eps, hs_l + eps, to_r - eps, to_r + eps, T - eps])
    m = nominal_motion(model, gait, t)
    assert m.phase == (DOUBLE_SUPPORT, DOUBLE_SUPPORT, RIGHT_SUPPORT, RIGHT_SUPPORT, DOUBLE_SUPPORT,
                       DOUBLE_SUPPORT, LEFT_SUPPORT, LEFT_SUPPORT)
    assert m.base_side == ("right",) * 4 + ("left",) * 4
    assert [len(c) for c in m.contacts] == [2, 2, 1, 1, 2, 2, 1, 1]


def test_derivatives_match_finite_differences(model, gait) -> None:
    rng = np.random.default_rng(3)
    t = rng.uniform(0.0, 2 * gait.period_s, 60)
    h = 1e-6
    m0, mp, mm = (nominal_motion(model, gait, t + d) for d in (0.0, h, -h))
    foot = {"right": FullSegment.RIGHT_FOOT, "left": FullSegment.LEFT_FOOT}
    S = model._kernels.SEGMENT_ANGLE_MAP
    checked = 0
    for i in range(t.size):
        if not (m0.base_side[i] == mp.base_side[i] == mm.base_side[i]):
            continue  # a base switch inside the stencil
        angles = [(S @ x.q[:, i])[foot[m0.base_side[i]]] for x in (mm, mp)]
        if angles[0] * angles[1] <= 0:
            continue  # the sole's arc changes (h'' jumps) inside the stencil
        qd_fd = (mp.q[:, i] - mm.q[:, i]) / (2 * h)
        qdd_fd = (mp.qd[:, i] - mm.qd[:, i]) / (2 * h)
        np.testing.assert_allclose(qd_fd, m0.qd[:, i], rtol=0, atol=1e-6 * max(1, np.abs(m0.qd).max()))
        np.testing.assert_allclose(qdd_fd, m0.qdd[:, i], rtol=0,
                                   atol=1e-6 * max(1, np.abs(m0.qdd).max()))
        checked += 1
    assert checked >= 50


def test_continuity_and_jumps_at_base_switches(model, gait) -> None:
    T = gait.period_s
    jumps = switch_jumps(model, gait)
    assert [j.side for j in jumps] == ["left", "right"]
    eps = 1e-9
    for j in jumps:
        before, after = nominal_motion(model, gait, np.array([j.time_s - eps, j.time_s + eps])).q[:2].T
        # x continuous by construction; y jumps by the striking foot's height error (level ground).
        assert abs(after[0] - before[0]) <= 1e-6
        np.testing.assert_allclose(after - before, j.position_m, atol=1e-6)
        assert abs(j.position_m[1]) <= 5e-3
    # Measured (reported in the issue): |Δv| of the hip at each heel strike, m/s.
    speed_jump = [float(np.linalg.norm(j.velocity_m_s)) for j in jumps]
    assert all(0.0 < s < 1.0 for s in speed_jump)
    # The motion repeats every period, translated by one stride.
    t = np.linspace(0.0, T, 13, endpoint=False)
    a, b = nominal_motion(model, gait, t), nominal_motion(model, gait, t + T)
    np.testing.assert_allclose(b.q[0] - a.q[0], a.stride_m, atol=1e-12)
    np.testing.assert_allclose(b.q[1:], a.q[1:], atol=1e-12)
    np.testing.assert_allclose(b.qd, a.qd, atol=1e-12)


def test_trailing_foot_violation_is_measured(model, gait) -> None:
    t = np.linspace(0.0, gait.period_s, 400, endpoint=False)
    m = nominal_motion(model, gait, t)
    ds = np.array([p == DOUBLE_SUPPORT for p in m.phase])
    assert np.all(np.isnan(m.trailing_violation[:, ~ds]))
    measured = np.isfinite(m.trailing_violation[0]) & ds
    assert measured.any() and not measured[ds].all()  # the trailing contact leaves the sole
    # Where it rolls, the trailing foot's rolling contact is not satisfied: measured, bounded.
    worst = np.nanmax(np.abs(m.trailing_violation), axis=1)
    assert 1e-4 < worst.max() < 0.05
    # The trailing contact handed to inverse dynamics holds the foot where it is.
    for i in np.flatnonzero(ds)[::10]:
        trailing = [c for c in m.contacts[i] if c.side != m.base_side[i]]
        assert isinstance(trailing[0], FootContact)
        assert np.abs(model.constraint_residual(m.state(i)[0], trailing)).max() <= 1e-12


def test_trunk_and_arms_are_held(model, gait) -> None:
    m = nominal_motion(model, gait, np.linspace(0, 1, 7), trunk_rad=0.05, arm_rad=(0.1, 0.2, -0.1, 0.3))
    np.testing.assert_array_equal(m.q[FullCoordinate.TRUNK], 0.05)
    np.testing.assert_array_equal(m.q[FullCoordinate.RIGHT_SHOULDER:].T[0], [0.1, 0.2, -0.1, 0.3])
    assert not np.any(m.qd[FullCoordinate.TRUNK:FullCoordinate.RIGHT_HIP])
    assert not np.any(m.qdd[FullCoordinate.RIGHT_SHOULDER:])


# --- the absolute segment-angle reference (Table A.3) ----------------------------------------------
@pytest.fixture(scope="module")
def segments():  # type: ignore[no-untyped-def]
    from sagittal.reference.segment_reference import builtin_segment_reference

    return builtin_segment_reference()


def test_segment_reference_base_rolls_and_advances(model, segments) -> None:
    t = np.linspace(0.0, segments.period_s, 240, endpoint=False)
    m = nominal_motion(model, segments, t)
    for i in range(0, len(m), 5):
        base = [c for c in m.contacts[i] if c.side == m.base_side[i]]
        assert np.abs(model.constraint_residual(m.state(i)[0], base)).max() <= 1e-9
    # Measured (Winter subject): stride 1.29 m (joint-angle reference: 0.80 m; Winter 1.414 m),
    # hip vx 1.04 … 1.76 m/s (joint-angle reference: −0.08 … 2.19 m/s).
    assert 1.25 < m.stride_m < 1.35
    assert 1.0 < m.qd[0].min() and m.qd[0].max() < 1.8
    jumps = switch_jumps(model, segments)
    assert all(abs(j.position_m[0]) <= 1e-9 and abs(j.position_m[1]) < 0.015 for j in jumps)


def test_segment_reference_legs_ignore_the_trunk(model, segments) -> None:
    t = np.linspace(0.0, 1.0, 9)
    S = model._kernels.SEGMENT_ANGLE_MAP
    upright = nominal_motion(model, segments, t)
    leaning = nominal_motion(model, segments, t, trunk_rad=lambda s: (0.1 * np.sin(s), 0.1 * np.cos(s),
                                                                      -0.1 * np.sin(s)))
    legs = [FullSegment.RIGHT_THIGH, FullSegment.RIGHT_FOOT, FullSegment.LEFT_SHANK]
    np.testing.assert_allclose((S @ leaning.q)[legs], (S @ upright.q)[legs], atol=1e-12)
    np.testing.assert_allclose((S @ leaning.qdd)[legs], (S @ upright.qdd)[legs], atol=1e-12)
    np.testing.assert_allclose(leaning.q[:2], upright.q[:2], atol=1e-12)
