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
from sagittal.model.contact import constraint_jacobian, constraint_residual
from sagittal.reference.builtin import builtin_gait
from sagittal.reference.segment_reference import builtin_segment_reference


@pytest.fixture(scope="module")
def model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


@pytest.fixture(scope="module")
def gait():  # type: ignore[no-untyped-def]
    return builtin_gait()


def test_base_foot_rolls_exactly_in_single_support(model, gait) -> None:
    t = np.linspace(-0.3, 2.5 * gait.period_s, 601)
    motion = nominal_motion(model, gait, t)
    single = 0
    for i in range(len(motion)):
        q, v, _ = motion.state(i)
        if motion.phase[i] == DOUBLE_SUPPORT:
            # Double support: the hip blends the heel-strike jump away, so neither foot rolls
            # exactly; the contacts handed to inverse dynamics hold both feet where they are.
            assert len(motion.contacts[i]) == 2
            assert np.abs(constraint_residual(model, q, list(motion.contacts[i]))).max() <= 1e-12
            continue
        (base,) = motion.contacts[i]
        assert base.side == motion.base_side[i] and base.kind == "rolling"
        assert np.abs(constraint_residual(model, q, [base])).max() <= 1e-9
        # Velocity level too: the contact point is at rest.
        assert np.abs(constraint_jacobian(model, q, [base]) @ v).max() <= 1e-9
        single += 1
    assert single > 300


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
    S = model.kernels.SEGMENT_ANGLE_MAP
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


def _event_times(gait) -> list[float]:  # type: ignore[no-untyped-def]
    T = gait.period_s
    return [0.0, gait.toe_off_s("left"), gait.heel_strike_s("left"), gait.toe_off_s("right"), T]


@pytest.mark.parametrize("which", ["joints", "segments"])
def test_base_is_c2_across_every_event(model, gait, which) -> None:
    from sagittal.reference.segment_reference import builtin_segment_reference

    ref = gait if which == "joints" else builtin_segment_reference()
    eps = 1e-8
    for t0 in _event_times(ref):
        m = nominal_motion(model, ref, np.array([t0 - eps, t0 + eps]))
        # One-sided values differ by O(eps · next derivative) only: no jump in q, q̇ or q̈.
        assert np.abs(np.diff(m.q[:2])).max() <= 1e-6
        assert np.abs(np.diff(m.qd[:2])).max() <= 1e-5
        assert np.abs(np.diff(m.qdd[:2])).max() <= 1e-3


def test_switch_jumps_are_blended_over_double_support(model, gait) -> None:
    T = gait.period_s
    jumps = switch_jumps(model, gait)
    assert [j.side for j in jumps] == ["left", "right"]
    for j in jumps:
        # The two chains' difference at the strike (x continuous by the choice of x0, y the
        # striking foot's height error) is what the double-support blend takes away.
        assert abs(j.position_m[0]) <= 1e-9 and abs(j.position_m[1]) <= 5e-3
        assert 0.0 < float(np.linalg.norm(j.velocity_m_s)) < 1.0
        m = nominal_motion(model, gait, np.array([j.time_s + 1e-12]))
        # Just after the strike the base foot is off by exactly minus the jump.
        np.testing.assert_allclose(m.leading_violation[:, 0], -j.position_m, atol=1e-9)
    # The motion repeats every period, translated by one stride.
    t = np.linspace(0.0, T, 13, endpoint=False)
    a, b = nominal_motion(model, gait, t), nominal_motion(model, gait, t + T)
    np.testing.assert_allclose(b.q[0] - a.q[0], a.stride_m, atol=1e-12)
    np.testing.assert_allclose(b.q[1:], a.q[1:], atol=1e-12)
    np.testing.assert_allclose(b.qd, a.qd, atol=1e-12)


def test_double_support_violations_are_measured(model, gait) -> None:
    t = np.linspace(0.0, gait.period_s, 400, endpoint=False)
    m = nominal_motion(model, gait, t)
    ds = np.array([p == DOUBLE_SUPPORT for p in m.phase])
    for v in (m.trailing_violation, m.leading_violation, m.trailing_slip_m_s):
        assert np.all(np.isnan(v[:, ~ds])) and np.all(np.isfinite(v[:, ds]))
    # Measured (joint-angle reference): trailing foot up to 0.12 m (x) / 0.064 m (y) from its
    # rolling-then-toe-pivot reference, leading foot up to 0.010 / 0.011 m.
    assert 1e-4 < np.abs(m.trailing_violation).max(initial=0.0, where=ds) < 0.15
    assert np.abs(m.leading_violation).max(initial=0.0, where=ds) < 0.02
    # Load transfer: the feet's shares sum to 1, in [0, 1], one foot only in single support.
    np.testing.assert_allclose(m.load_share.sum(axis=0), 1.0, atol=1e-12)
    assert np.all((m.load_share >= 0.0) & (m.load_share <= 1.0))
    assert np.all(np.isin(m.load_share[:, ~ds], (0.0, 1.0)))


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
        if m.phase[i] != DOUBLE_SUPPORT:
            assert np.abs(constraint_residual(model, m.state(i)[0], list(m.contacts[i]))).max() <= 1e-9
    # Measured (Winter subject): stride 1.29 m (joint-angle reference: 0.80 m; Winter 1.414 m),
    # hip vx 1.04 … 1.80 m/s with the double-support blend (1.76 with the former switch at heel
    # strike; joint-angle reference: −0.08 … 2.19 m/s).
    assert 1.25 < m.stride_m < 1.35
    assert 1.0 < m.qd[0].min() and m.qd[0].max() < 1.85
    jumps = switch_jumps(model, segments)
    assert all(abs(j.position_m[0]) <= 1e-9 and abs(j.position_m[1]) < 0.015 for j in jumps)


def test_segment_reference_legs_ignore_the_trunk(model, segments) -> None:
    t = np.linspace(0.0, 1.0, 9)
    S = model.kernels.SEGMENT_ANGLE_MAP
    upright = nominal_motion(model, segments, t)
    leaning = nominal_motion(model, segments, t, trunk_rad=lambda s: (0.1 * np.sin(s), 0.1 * np.cos(s),
                                                                      -0.1 * np.sin(s)))
    legs = [FullSegment.RIGHT_THIGH, FullSegment.RIGHT_FOOT, FullSegment.LEFT_SHANK]
    np.testing.assert_allclose((S @ leaning.q)[legs], (S @ upright.q)[legs], atol=1e-12)
    np.testing.assert_allclose((S @ leaning.qdd)[legs], (S @ upright.qdd)[legs], atol=1e-12)
    np.testing.assert_allclose(leaning.q[:2], upright.q[:2], atol=1e-12)


@pytest.mark.parametrize("base", ["winter_hat_com", "winter_body_com"])
def test_com_path_bases_follow_winter(model, segments, base) -> None:
    t = np.linspace(0.0, 2 * segments.period_s, 160, endpoint=False)
    m = nominal_motion(model, segments, t, base=base)
    rolling = nominal_motion(model, segments, t)
    np.testing.assert_allclose(m.q[2:], rolling.q[2:], atol=1e-12)  # trunk, legs, arms unchanged
    np.testing.assert_allclose(m.base_drift, m.q[:2] - rolling.q[:2], atol=1e-12)
    assert np.all(rolling.base_drift == 0.0)
    path = segments.hat_com if base == "winter_hat_com" else segments.body_com
    point = "com_trunk" if base == "winter_hat_com" else "com"
    want = path.evaluate(t)
    speed = m.stride_m / m.period_s
    got = np.array([[np.asarray(k) for k in model.kinematics(*m.state(i))[point]] for i in range(len(m))])
    # The path's fluctuation about the model's mean speed, exactly (rates and accelerations).
    fluct = got[:, 0, :].T - np.array([speed * t, 0 * t])
    np.testing.assert_allclose(fluct - fluct.mean(axis=1, keepdims=True),
                               want.q - want.q.mean(axis=1, keepdims=True), atol=1e-9)
    np.testing.assert_allclose(got[:, 1, :].T - [[speed], [0.0]], want.qd, atol=1e-9)
    np.testing.assert_allclose(got[:, 2, :].T, want.qdd, atol=1e-9)
    # Every stance foot is held where it is (for wrench feet), consistent with q.
    for i in range(0, len(m), 7):
        feet = [c.side for c in m.contacts[i]]
        assert feet == (["right", "left"] if m.phase[i] == DOUBLE_SUPPORT else [m.base_side[i]])
        assert np.abs(constraint_residual(model, m.state(i)[0], list(m.contacts[i]))).max() <= 1e-9
    # Measured single-support drift of the stance foot (x, y): ½HAT −21 … 27, −34 … 12 mm;
    # whole body −8 … 11, −18 … 12 mm.
    single = np.array([p != DOUBLE_SUPPORT for p in m.phase])
    assert np.abs(m.base_drift[:, single]).max() < 0.04


def test_com_path_base_needs_a_segment_reference_with_the_path(model, gait, segments) -> None:
    with pytest.raises(sg.errors.ParameterError):
        nominal_motion(model, gait, [0.1], base="winter_body_com")
    with pytest.raises(sg.errors.ParameterError):
        nominal_motion(model, segments, [0.1], base="hip")  # type: ignore[arg-type]


def test_zmp_base_puts_the_zmp_on_the_designed_reference(model, segments) -> None:
    from sagittal.balance.zmp import zero_moment_point
    from sagittal.inverse.nominal_motion import ZMP_SOLE_MARGIN_M, zmp_transfer_weight

    t = np.linspace(0.013, 2 * segments.period_s + 0.013, 150, endpoint=False)
    m = nominal_motion(model, segments, t, base="winter_zmp")
    body = nominal_motion(model, segments, t, base="winter_body_com")
    # Legs, trunk, arms and the COM height are the whole-body-COM base's; only x is redesigned.
    np.testing.assert_allclose(m.q[1:], body.q[1:], atol=1e-12)
    assert m.zmp_reference_x_m is not None and body.zmp_reference_x_m is None
    zmp = np.array([zero_moment_point(model, *m.state(i)).x for i in range(len(m))])
    err = np.abs(zmp - m.zmp_reference_x_m)
    drift = 1000 * m.base_drift[0]
    print(f"\nwinter_zmp: shift δ {1000 * m.zmp_shift_m:.1f} mm, ZMP − reference max "
          f"{1000 * err.max():.3f} mm, stance-foot drift x {drift.min():.1f} … {drift.max():.1f} mm")
    assert err.max() < 0.003  # the harmonic fit of the acceleration (measured 1.9 mm at the kinks)
    assert 0.0 < m.zmp_shift_m < 0.1
    # The reference lies on the stance soles (heel to toe, inside the margin) ...
    names = model.point_names
    for i in range(len(m)):
        P = model.point_positions(m.state(i)[0])
        feet = [c.side[0] for c in m.contacts[i]]
        lo = min(P[names.index(f"{f}_heel"), 0] for f in feet)
        hi = max(P[names.index(f"{f}_toe"), 0] for f in feet)
        assert lo + ZMP_SOLE_MARGIN_M - 1e-9 <= m.zmp_reference_x_m[i] <= hi - ZMP_SOLE_MARGIN_M + 1e-9
    # ... the load moves linearly between the feet in double support, and the base is periodic.
    ds = np.array([p == DOUBLE_SUPPORT for p in m.phase])
    assert np.allclose(m.load_share.sum(axis=0), 1.0) and np.all(np.diff(m.load_share[0][ds][:3]) > 0)
    assert zmp_transfer_weight(np.array([-1.0, 0.25, 2.0])).tolist() == [0.0, 0.25, 1.0]
    later = nominal_motion(model, segments, t[:5] + m.period_s, base="winter_zmp")
    np.testing.assert_allclose(later.q[0] - m.q[0, :5], m.stride_m, atol=1e-9)
    np.testing.assert_allclose(later.qd[:2], m.qd[:2, :5], atol=1e-9)


def test_zmp_base_is_c2(model, segments) -> None:
    h = 1e-5
    t = np.linspace(0.0, segments.period_s, 37, endpoint=False) + 0.003
    m0, mp, mm = (nominal_motion(model, segments, t + d, base="winter_zmp") for d in (0.0, h, -h))
    np.testing.assert_allclose((mp.q[:2] - mm.q[:2]) / (2 * h), m0.qd[:2], atol=1e-5)
    np.testing.assert_allclose((mp.qd[:2] - mm.qd[:2]) / (2 * h), m0.qdd[:2], atol=2e-3)


def test_zmp_base_needs_the_centre_of_pressure(model, segments) -> None:
    import dataclasses

    with pytest.raises(sg.errors.ParameterError, match="centre of pressure"):
        nominal_motion(model, dataclasses.replace(segments, cop_from_ankle=None), [0.1], base="winter_zmp")


def test_samples_are_the_motion_at_those_times(model) -> None:
    """NominalMotion.samples: a slice of one call equals a call at the sliced times, field by field."""
    gait = builtin_segment_reference()
    t = np.linspace(0.0, 1.2, 13)
    whole = nominal_motion(model, gait, t, base="winter_zmp")
    part, alone = whole.samples(slice(4, 9)), nominal_motion(model, gait, t[4:9], base="winter_zmp")
    for name in ("time_s", "cycle_fraction", "q", "qd", "qdd", "load_share", "base_drift",
                 "zmp_reference_x_m"):
        np.testing.assert_allclose(getattr(part, name), getattr(alone, name), atol=1e-12, err_msg=name)
    assert part.phase == alone.phase and part.base_side == alone.base_side and part.contacts == alone.contacts
    np.testing.assert_array_equal(np.isnan(part.trailing_violation), np.isnan(alone.trailing_violation))
    assert part.stride_m == whole.stride_m and len(part) == 5
