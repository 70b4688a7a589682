"""The complementary filter: angle noise low-passed, the true motion passed without lag."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.estimation import ComplementaryFilter


def _signal(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A joint-like motion (rad, rad/s): two harmonics of a 1 s gait."""
    w = 2 * math.pi
    q = 0.5 * np.sin(w * t) + 0.2 * np.cos(3 * w * t)
    return q, 0.5 * w * np.cos(w * t) - 0.6 * w * np.sin(3 * w * t)


def test_noise_free_angles_and_rates_are_passed_without_lag() -> None:
    """Exact measurements: the estimate stays on the signal to the trapezoidal rate integration's
    error (measured 3.3e-6 rad)."""
    h = 1e-3
    t = np.arange(2000) * h
    q, v = _signal(t)
    f = ComplementaryFilter(h, 5.0)
    est = np.array([f(np.array([a]), np.array([b]))[0] for a, b in zip(q, v, strict=True)])
    assert np.abs(est - q).max() < 3e-5


def test_angle_noise_is_reduced_by_the_crossover() -> None:
    """0.1° white angle noise with exact rates: the estimate's error is several times smaller,
    about √(α/2) of the noise (α = 1 − exp(−2π f_c h))."""
    h = 1e-3
    t = np.arange(20000) * h
    q, v = _signal(t)
    sigma = math.radians(0.1)
    noisy = q + np.random.default_rng(1).normal(0.0, sigma, t.size)
    f = ComplementaryFilter(h, 5.0)
    est = np.array([f(np.array([a]), np.array([b]))[0] for a, b in zip(noisy, v, strict=True)])
    ratio = float(np.std(est[1000:] - q[1000:]) / sigma)
    expected = math.sqrt(f.alpha / (2 - f.alpha))  # the first-order filter's noise gain
    assert ratio < 0.2
    assert ratio == pytest.approx(expected, rel=0.1)


def test_reset_restarts_from_the_next_measurement_and_bad_settings_raise() -> None:
    f = ComplementaryFilter(1e-3)
    f(np.array([1.0]), np.array([0.0]))
    f.reset()
    assert f(np.array([2.0]), np.array([0.0]))[0] == 2.0
    with pytest.raises(sg.errors.ParameterError):
        ComplementaryFilter(0.0)
    with pytest.raises(sg.errors.ParameterError):
        ComplementaryFilter(1e-3, -1.0)
