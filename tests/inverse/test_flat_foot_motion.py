"""The flat-footed desired motion: exact contacts, derivatives, designed touchdown, ZMP, knees, load
share, periodicity and its settings."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pytest

from sagittal.balance.zmp import zero_moment_point
from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError
from sagittal.inverse.flat_foot_motion import FlatFootGait, flat_foot_motion
from sagittal.inverse.inverse_plant import full_inverse_plant
from sagittal.inverse.nominal_motion import DOUBLE_SUPPORT, NominalMotion, nominal_motion
from sagittal.model.contact import constraint_drift, constraint_jacobian, constraint_residual
from sagittal.model.planar import FullModel
from sagittal.params.presets import winter_subject
from sagittal.reference.segment_reference import SegmentReference, builtin_segment_reference

N = 400  # samples of one period
H = 1e-6  # [s] central-difference step
PROBE = 1e-4  # [s] how far before / after a heel strike the ankle's velocity is taken
SIDES = ("right", "left")
KNEE = {"right": 4, "left": 7}  # q rows of the knees (flexion < 0)


@dataclass(frozen=True)
class Runs:
    """The motion at the times the tests need, from one call of ``flat_foot_motion``."""

    grid: NominalMotion  # t_k = k T / N
    mid: NominalMotion  # t_k + T / (2N), between the samples
    plus: NominalMotion  # t_k + H
    minus: NominalMotion  # t_k − H
    next_period: NominalMotion  # t_k + T
    strike: dict[str, NominalMotion]  # per side: t_hs − PROBE ∓ H, then t_hs + PROBE ∓ H


@pytest.fixture(scope="module")
def model() -> FullModel:
    return FullModel(winter_subject())


@pytest.fixture(scope="module")
def gait() -> SegmentReference:
    return builtin_segment_reference()


@pytest.fixture(scope="module")
def runs(model: FullModel, gait: SegmentReference) -> Runs:
    # One call for every time the tests need (a plan takes ~3 s): the hip's path and drop are
    # solved on the module's own PLAN_SAMPLES grid whatever t is, so this is the same motion as
    # separate calls (test_motion_does_not_depend_on_the_other_times checks it).
    T = gait.period_s
    t = np.arange(N) * (T / N)
    strikes = [gait.heel_strike_s(side) + np.array([-PROBE - H, -PROBE + H, PROBE - H, PROBE + H])
               for side in SIDES]
    blocks = [t, t + T / (2 * N), t + H, t - H, t + T, *strikes]
    motion = flat_foot_motion(model, gait, np.concatenate(blocks))
    edges = np.cumsum([0, *[b.size for b in blocks]])
    grid, mid, plus, minus, next_period, *strike = (motion.samples(slice(int(a), int(b)))
                                                    for a, b in itertools.pairwise(edges))
    return Runs(grid, mid, plus, minus, next_period, dict(zip(SIDES, strike, strict=True)))


def _cycle_distance(t: FloatArray, events: list[float], period: float) -> FloatArray:
    """|t − the nearest event| on the periodic clock [s]."""
    return np.min([np.abs((t - e + period / 2) % period - period / 2) for e in events], axis=0)


def _strikes(gait: SegmentReference) -> list[float]:
    return [gait.heel_strike_s("right"), gait.heel_strike_s("left")]


def test_contacts_are_exact(model: FullModel, runs: Runs) -> None:
    """Every stance foot's contact holds at position, velocity and acceleration level, on and between
    the samples."""
    worst = np.zeros(3)
    for motion in (runs.grid, runs.mid):
        for i in range(len(motion)):
            q, v, a = motion.state(i)
            contacts = list(motion.contacts[i])
            assert len(contacts) == (2 if motion.phase[i] == DOUBLE_SUPPORT else 1)
            J = constraint_jacobian(model, q, contacts)
            worst = np.maximum(worst, [np.abs(constraint_residual(model, q, contacts)).max(),
                                       np.abs(J @ v).max(),
                                       np.abs(J @ a + constraint_drift(model, q, v, contacts)).max()])
    print(f"contact residual {worst[0]:.1e} m, velocity {worst[1]:.1e} m/s, acceleration {worst[2]:.1e} m/s²")
    # Measured: 1.2e-15, 8.9e-16, 2.9e-14 (q̈ reaches 420 rad/s²).
    assert worst[0] < 1e-9
    assert worst[1] < 1e-9
    assert worst[2] < 1e-9


def test_rates_and_accelerations_are_the_derivatives(gait: SegmentReference, runs: Runs) -> None:
    """q̇ and q̈ match central differences of the motion (h = 1e-6 s) away from the heel strikes."""
    T = gait.period_s
    keep = _cycle_distance(runs.grid.time_s, _strikes(gait), T) > 2.5 * T / N  # 2 samples each side
    assert np.count_nonzero(~keep) == 10
    fd_qd = (runs.plus.q - runs.minus.q) / (2 * H)
    fd_qdd = (runs.plus.qd - runs.minus.qd) / (2 * H)
    qd, qdd = runs.grid.qd[:, keep], runs.grid.qdd[:, keep]
    err_qd = np.max(np.abs(fd_qd[:, keep] - qd) / np.maximum(1.0, np.abs(qd)))
    err_qdd = np.max(np.abs(fd_qdd[:, keep] - qdd) / np.maximum(1.0, np.abs(qdd)))
    print(f"relative/absolute error: q̇ {err_qd:.1e}, q̈ {err_qdd:.1e}")
    # Measured 2.0e-8 (q̇, |q̇| up to 9 rad/s) and 1.0e-7 to 1.8e-7 (q̈, up to 420 rad/s²; it varies
    # with the rounding of the batch): the difference's own error (h = 1e-5 s gives 4.5e-6, h = 1e-7 s
    # 1.3e-6). Tolerances 10x that.
    assert err_qd < 2e-7
    assert err_qdd < 2e-6


@pytest.mark.parametrize("side", SIDES)
def test_heel_strike_is_the_designed_touchdown(model: FullModel, gait: SegmentReference, runs: Runs,
                                               side: str) -> None:
    """Just before its heel strike the swing ankle moves straight down at the touchdown speed; just
    after it the foot stands flat and still."""
    motion = runs.strike[side]
    ankle = model.point_names.index(f"{side[0]}_ankle")
    p = np.array([model.point_positions(motion.q[:, i])[ankle] for i in range(4)])
    before, after = (p[1] - p[0]) / (2 * H), (p[3] - p[2]) / (2 * H)
    print(f"{side} ankle velocity {PROBE:g} s before the strike {before}, after {after} m/s")
    assert all(c.side != side for c in motion.contacts[1])
    assert (side, "flat") in [(c.side, c.kind) for c in motion.contacts[2]]
    # Measured: (2.7e-6, −0.1000027) m/s before (the path's acceleration is 0 at the strike, so
    # 1e-4 s early changes it by ~1e-6), (3e-11, 3e-11) after.
    speed = FlatFootGait().touchdown_speed_m_s
    assert before[1] == pytest.approx(-speed, abs=3e-5)
    assert abs(before[0]) < 3e-5
    assert np.abs(after).max() < 1e-9


def test_zmp_follows_its_reference_under_the_stance_feet(model: FullModel, gait: SegmentReference,
                                                         runs: Runs) -> None:
    """The ZMP (eq. 19) follows the designed reference and stays between the heel and toe of the
    stance feet."""
    names = model.point_names
    far = []
    for motion in (runs.grid, runs.mid):
        assert motion.zmp_reference_x_m is not None
        zmp = np.array([zero_moment_point(model, *motion.state(i)).x for i in range(len(motion))])
        error = np.abs(zmp - motion.zmp_reference_x_m)
        far.append(error[_cycle_distance(motion.time_s, _strikes(gait), gait.period_s) > 0.02])
        if motion is runs.grid:
            print(f"|ZMP − reference| on the samples: {error.max() * 100:.2f} cm")
            # Measured 1.63 cm, at the last sample before each heel strike (elsewhere < 1.5 mm). Between
            # the samples it reaches 4.3 cm in the last ~2 ms before a strike, where the reference steps
            # (the strike load share) and the hip's Fourier acceleration cannot: not checked here.
            assert error.max() < 0.02
        behind, ahead = np.inf, np.inf
        for i in range(len(motion)):
            p = model.point_positions(motion.q[:, i])
            feet = [c.side[0] for c in motion.contacts[i]]
            heel = min(p[names.index(f"{s}_heel"), 0] for s in feet)
            toe = max(p[names.index(f"{s}_toe"), 0] for s in feet)
            behind, ahead = min(behind, zmp[i] - heel), min(ahead, toe - zmp[i])
        print(f"ZMP margins to the support polygon: heel {behind * 100:.1f} cm, toe {ahead * 100:.1f} cm")
        # Measured on the samples: 5.4 cm ahead of the rearmost heel, 15 cm behind the foremost toe.
        assert behind > 0.0
        assert ahead > 0.0
    worst_far = float(np.concatenate(far).max())
    print(f"|ZMP − reference| more than 20 ms from a heel strike: {worst_far * 1000:.2f} mm")
    # Measured 1.4 mm (on and between the samples).
    assert worst_far < 0.005


def test_knees_stay_bent(runs: Runs) -> None:
    """Both knees are bent at least min_knee_flexion_rad at every sample, and the hip is dropped no
    more than needed (the bound is reached)."""
    least = FlatFootGait().min_knee_flexion_rad
    for side in SIDES:
        knee = np.concatenate([m.q[KNEE[side]] for m in (runs.grid, runs.mid, *runs.strike.values())])
        print(f"{side} knee: least flexion {-knee.max():.6f} rad (bound {least:.6f})")
        assert knee.max() <= -least + 1e-9
    # The drop is the least that keeps the bound: on the plan's samples some knee reaches it (measured
    # to 1e-15 rad).
    assert max(runs.grid.q[KNEE[s]].max() for s in SIDES) > -least - 1e-6


def test_inverse_plant_is_admissible_with_the_designed_load_share(model: FullModel, runs: Runs) -> None:
    """The rolling-foot inverse plant is exact and admissible at every sample, and in double support the
    feet's vertical forces split as the motion's load share."""
    motion = runs.grid
    plant = full_inverse_plant(model, motion, foot_model="rolling", load_share=True)
    assert plant.foot_force_N.shape == (2, 2, N)
    # On a strike's own sample the trailing foot rolls (the plant's landing sets it so), and the
    # leading foot, which takes the strike's load share at once, holds the moment alone: its centre
    # of pressure lies 1.0 cm behind its heel there (measured), where the plan's ZMP misses its
    # reference's step (PLAN_ZMP_TOLERANCE_M). Everywhere else the motion is admissible.
    strikes = [i for i in range(N)
               if motion.phase[i] == DOUBLE_SUPPORT and motion.phase[i - 1] != DOUBLE_SUPPORT]
    assert len(strikes) == 2
    others = np.ones(N, dtype=bool)
    others[strikes] = False
    assert plant.admissible[others].all(), [m for m in plant.message if m]
    for i in strikes:
        lead = motion.base_side[i]
        assert plant.message[i] == f"{lead} centre of pressure behind the heel"
        heel = -model.body.leg(lead).foot.heel_m
        ankle = motion.contacts[i][SIDES.index(lead)].reference[0]
        assert heel - 0.015 < plant.cop_x_m[SIDES.index(lead), i] - ankle < heel
    # Measured 1.7e-12 N: single support is on a flat foot (fully actuated), double support closed.
    assert plant.residual.max() < 1e-8
    double = np.array([p == DOUBLE_SUPPORT for p in motion.phase])
    assert np.count_nonzero(double) > 50
    fy = plant.foot_force_N[:, 1, double]
    share = fy / fy.sum(axis=0)
    error = np.abs(share - motion.load_share[:, double]).max()
    print(f"load share error {error:.1e}; least vertical force in double support {fy.min():.1f} N")
    assert error < 1e-6  # measured 1e-15
    # Left to least torque, the split is another one (measured: up to 0.16 off the design).
    free = full_inverse_plant(model, motion, foot_model="rolling").foot_force_N[:, 1, double]
    assert np.abs(free / free.sum(axis=0) - motion.load_share[:, double]).max() > 0.05


def test_motion_is_periodic(model: FullModel, gait: SegmentReference, runs: Runs) -> None:
    """The motion one period later is the same, translated by the stride (stride_scale times the
    rolling-foot gait's) in q[0], contacts too."""
    now, later = runs.grid, runs.next_period
    rolling = nominal_motion(model, gait, [0.0], base="winter_zmp").stride_m
    assert now.stride_m == pytest.approx(FlatFootGait().stride_scale * rolling, rel=1e-12)
    shift = np.zeros((13, 1))
    shift[0] = now.stride_m
    scale = np.maximum(1.0, np.abs(now.qdd))
    errors = [np.abs(later.q - now.q - shift).max(), np.abs(later.qd - now.qd).max(),
              (np.abs(later.qdd - now.qdd) / scale).max()]
    print("periodicity errors (q, q̇, q̈ relative):", errors)
    assert max(errors) < 1e-9  # measured 4e-14, 9e-13, 2e-13
    assert later.phase == now.phase
    for a, b in zip(now.contacts, later.contacts, strict=True):
        assert [(c.side, c.kind) for c in a] == [(c.side, c.kind) for c in b]
        for ca, cb in zip(a, b, strict=True):
            np.testing.assert_allclose(cb.reference[0] - ca.reference[0], now.stride_m, atol=1e-9)
            np.testing.assert_allclose(cb.reference[1:], ca.reference[1:], atol=1e-12)


def test_motion_does_not_depend_on_the_other_times(model: FullModel, gait: SegmentReference,
                                                   runs: Runs) -> None:
    """A few times on their own give the motion of the big evaluation the other tests share."""
    some = slice(None, None, 37)
    alone = flat_foot_motion(model, gait, runs.plus.time_s[some])
    for name in ("q", "qd", "qdd"):
        np.testing.assert_allclose(getattr(alone, name), getattr(runs.plus, name)[:, some], rtol=0,
                                   atol=1e-12)
    assert alone.contacts == runs.plus.contacts[some]


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("stride_scale", 5.0),
        ("toe_off_foot_angle_rad", 0.3),
        ("min_knee_flexion_rad", -0.1),
        ("touchdown_speed_m_s", float("nan")),
        ("strike_load_share", 1.0),
    ],
)
def test_settings_out_of_range_are_refused(name: str, value: float) -> None:
    """A setting outside its range raises ParameterError naming it."""
    with pytest.raises(ParameterError) as err:
        FlatFootGait(**{name: value})
    assert err.value.field == name


def test_toe_off_past_the_toe_edge_is_refused(model: FullModel, gait: SegmentReference) -> None:
    """A toe-off angle beyond the sole's toe edge (the foot would leave its toe arc) is refused."""
    with pytest.raises(ParameterError, match="toe edge") as err:
        flat_foot_motion(model, gait, [0.0], FlatFootGait(toe_off_foot_angle_rad=-0.7))
    assert err.value.field == "toe_off_foot_angle_rad"


@pytest.mark.parametrize("settings", [FlatFootGait(stride_scale=1.4, min_knee_flexion_rad=1.0),
                                      FlatFootGait(stride_scale=1.5)])
def test_stride_that_cannot_be_walked_is_refused(model: FullModel, gait: SegmentReference,
                                                 settings: FlatFootGait) -> None:
    """A stride the legs cannot reach with the knees bent as required raises ParameterError."""
    with pytest.raises(ParameterError, match="bent leg reaches") as err:
        flat_foot_motion(model, gait, [0.0], settings)
    assert err.value.field == "min_knee_flexion_rad"


@pytest.mark.parametrize("scale", [1.0, 1.4])
def test_a_stride_too_long_for_flat_feet_is_refused(scale: float) -> None:
    """Strides a flat foot cannot carry (Winter's full stride: its ZMP plan misses by 3.7 cm; 1.4:
    the legs would fold past their limit) raise ParameterError naming stride_scale."""
    model = FullModel(winter_subject())
    with pytest.raises(ParameterError, match="stride_scale"):
        flat_foot_motion(model, builtin_segment_reference(), np.array([0.1]),
                         FlatFootGait(stride_scale=scale))
