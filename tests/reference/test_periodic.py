"""Fourier series: exact fits, derivatives, periodicity, and the number of harmonics for Winter's stride."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sagittal.errors import ParameterError
from sagittal.reference.builtin import BUILTIN_HARMONICS
from sagittal.reference.gait import WINTER_FRAME_INTERVAL_S, load_winter_angles
from sagittal.reference.periodic import FourierSeries
from tests.support import WINTER_DIR


def _known() -> FourierSeries:
    rng = np.random.default_rng(7)
    offset, cosine, sine = rng.normal(size=2), rng.normal(size=(4, 2)), rng.normal(size=(4, 2))
    return FourierSeries(1.3, offset, cosine, sine, ("a", "b"))


def test_fit_recovers_a_band_limited_series_exactly() -> None:
    true = _known()
    t = np.linspace(0.0, 1.3, 23, endpoint=False) + 0.4  # any phase; 23 >= 2·4 + 1 samples
    fitted = FourierSeries.fit(t, true.evaluate(t).q, 1.3, 4, names=("a", "b"))
    for name in ("offset", "cosine", "sine"):
        assert np.allclose(getattr(fitted, name), getattr(true, name), atol=1e-12)
    assert fitted.names == ("a", "b") and fitted.n_harmonics == 4 and fitted.n_signals == 2


def test_derivatives_match_finite_differences() -> None:
    series = _known()
    t = np.linspace(-2.0, 3.0, 41)
    h = 1e-5
    q, qd, qdd = series.evaluate(t)
    plus, minus = series.evaluate(t + h), series.evaluate(t - h)
    assert np.allclose((plus.q - minus.q) / (2 * h), qd, atol=1e-6)
    assert np.allclose((plus.qd - minus.qd) / (2 * h), qdd, atol=1e-5)
    assert np.allclose((plus.q - 2 * q + minus.q) / h**2, qdd, atol=1e-3)


def test_shapes_follow_t() -> None:
    series = _known()
    assert series.evaluate(0.2).q.shape == (2,)
    assert series.evaluate(np.zeros((3, 5))).qdd.shape == (2, 3, 5)
    one = FourierSeries.fit(np.linspace(0, 1, 10, endpoint=False), np.sin(2 * np.pi * np.linspace(0, 1, 10,
                            endpoint=False)), 1.0, 2)
    assert one.evaluate(0.25).q.shape == (1,) and one.evaluate(0.25).q[0] == pytest.approx(1.0)


def _largest_difference(x: tuple[np.ndarray, ...], y: tuple[np.ndarray, ...]) -> float:
    return max(float(np.max(np.abs(a - b))) for a, b in zip(x, y, strict=True))


def test_continuity_across_the_cycle_boundary() -> None:
    """Periodic by construction: q, q̇, q̈ agree across t = T and from cycle to cycle.

    q(T ± ε) differs from q(±ε) only by rounding; between T − ε and T + ε the signals also move by
    2ε × their derivative, so that jump is compared with the Taylor term (the built-in gait's
    plain T ± ε residuals are in test_builtin)."""
    series = _known()
    T = series.period_s
    eps = 1e-13
    before, after = series.evaluate(T - eps), series.evaluate(T + eps)
    assert _largest_difference(before, series.evaluate(-eps)) < 1e-12
    assert _largest_difference(after, series.evaluate(eps)) < 1e-12
    w = series.fundamental_rad_s * np.arange(1, 5)[:, None]
    jerk = np.sum(w**3 * series.sine, axis=0)  # d³q/dt³ at t = 0 (= T)
    slopes = (series.evaluate(T).qd, series.evaluate(T).qdd, -jerk)
    jumps = [float(np.max(np.abs(b - a - 2 * eps * d)))
             for a, b, d in zip(before, after, slopes, strict=True)]
    print(f"jump across T ± 1e-13 s beyond 2ε·derivative: q {jumps[0]:.1e}, q̇ {jumps[1]:.1e}, "
          f"q̈ {jumps[2]:.1e}")
    assert max(jumps) < 1e-9
    at0, atT = series.evaluate(0.0), series.evaluate(T)
    assert all(np.array_equal(a, b) for a, b in zip(at0, atT, strict=True))
    later = series.evaluate(0.37 + 1000 * T)
    assert all(np.allclose(a, b, atol=1e-9) for a, b in zip(series.evaluate(0.37), later, strict=True))


def test_scaled_multiplies_each_harmonic() -> None:
    series = _known()
    half = series.scaled([0.5, 1.0, 0.0, 2.0])
    assert np.array_equal(half.offset, series.offset)
    assert np.allclose(half.cosine[[0, 2, 3]], series.cosine[[0, 2, 3]] * np.array([[0.5], [0.0], [2.0]]))
    with pytest.raises(ParameterError):
        series.scaled([1.0, 2.0])


def test_bad_arguments() -> None:
    t = np.linspace(0, 1, 8, endpoint=False)
    with pytest.raises(ParameterError, match="harmonics"):
        FourierSeries.fit(t, np.sin(t), 1.0, 4)  # 9 unknowns, 8 samples
    with pytest.raises(ParameterError, match="harmonics"):
        FourierSeries.fit(np.zeros(9), np.zeros(9), 1.0, 2)  # all at one phase
    with pytest.raises(ParameterError):
        FourierSeries.fit(t, np.zeros(7), 1.0, 1)
    with pytest.raises(ParameterError):
        FourierSeries(0.0, np.zeros(1), np.zeros((1, 1)), np.zeros((1, 1)))
    with pytest.raises(ParameterError):
        FourierSeries(1.0, np.zeros(2), np.zeros((1, 1)), np.zeros((1, 1)))
    with pytest.raises(ParameterError):
        _known().evaluate(float("nan"))


def test_nine_harmonics_reproduce_winters_angles_velocities_and_accelerations() -> None:
    """The choice of H: every H >= 4 keeps the angles within 1° RMS, but the accelerations of
    Table A.4 are matched best at H = 9; beyond it the error grows again (the fit follows noise)."""
    w = load_winter_angles(WINTER_DIR)
    stride = slice(27, 96)  # frames 28 … 96: one period
    t = np.arange(69) * WINTER_FRAME_INTERVAL_S
    T = 69 * WINTER_FRAME_INTERVAL_S
    q_table = w.angles.as_array()[:, stride]
    errors = {}
    for h in range(1, 16):
        q, qd, qdd = FourierSeries.fit(t, q_table, T, h).evaluate(t)
        errors[h] = (np.degrees(np.sqrt(np.mean((q - q_table) ** 2, axis=1))),
                     np.sqrt(np.mean((qd - w.omega_rad_s[:, stride]) ** 2, axis=1)),
                     np.sqrt(np.mean((qdd - w.alpha_rad_s2[:, stride]) ** 2, axis=1)))
    for h in (3, 4, 5, 7, 9, 10, 12):
        angle, omega, alpha = errors[h]
        print(f"H = {h:2d}: RMS (hip, knee, ankle) angle {np.round(angle, 3)}°, "
              f"ω {np.round(omega, 3)} rad/s, α {np.round(alpha, 2)} rad/s²")
    assert min(h for h in errors if np.all(errors[h][0] <= 1.0)) == 4
    assert min(errors, key=lambda h: float(errors[h][2].sum())) == BUILTIN_HARMONICS == 9
    angle, omega, alpha = errors[9]
    assert np.all(angle < 0.15) and np.all(omega < 0.15) and np.all(alpha < 5.0)
    alpha_rms = np.sqrt(np.mean(w.alpha_rad_s2[:, stride] ** 2, axis=1))
    assert np.all(alpha / alpha_rms < 0.15)  # within 15 % of each joint's RMS acceleration
    assert np.all(errors[4][2] / alpha_rms > 0.2)  # where 4 harmonics fall short
    assert math.isclose(T, 0.9867)
