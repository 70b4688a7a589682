"""The paper's 30 rad/s zero-phase low-pass (§2.2.1): gains, padding, and the smoothing pipeline."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sagittal.errors import ParameterError
from sagittal.reference.filtering import (
    PAPER_CUTOFF_RAD_S,
    lowpass,
    smooth_trajectory,
    zero_phase_gain,
)

FS = 1.0 / 0.0143  # Winter's 69.93 Hz


def _amplitude(t: np.ndarray, x: np.ndarray, omega: float) -> float:
    """Least-squares amplitude of the component at omega."""
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t)])
    coefficients, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(np.hypot(*coefficients))


def test_design_gains_at_10_30_and_100_rad_s() -> None:
    gains = zero_phase_gain([10.0, PAPER_CUTOFF_RAD_S, 100.0], FS)
    db = 20 * np.log10(gains)
    print(f"zero-phase gain at 69.93 Hz: 10 rad/s {gains[0]:.5f} ({db[0]:.4f} dB), "
          f"30 rad/s {db[1]:.3f} dB, 100 rad/s {db[2]:.1f} dB")
    assert abs(gains[0] - 1.0) < 0.01
    assert gains[1] == pytest.approx(1 / math.sqrt(2), rel=1e-9)  # the cutoff is the −3 dB point
    assert db[2] <= -40.0


@pytest.mark.parametrize("fs", [FS, 100.0, 1000.0])
def test_order_three_is_the_smallest_that_meets_both_targets(fs: float) -> None:
    for order, meets in ((2, fs < 80.0), (3, True)):
        gains = zero_phase_gain([10.0, 100.0], fs, order=order)
        ok = abs(gains[0] - 1.0) < 0.01 and 20 * math.log10(gains[1]) <= -40.0
        assert ok == meets, (order, fs, gains)
    # the analogue limit 1 / (1 + (ω/ω_p)^6) for fast sampling
    wp = PAPER_CUTOFF_RAD_S / (math.sqrt(2) - 1) ** (1 / 6)
    assert zero_phase_gain(10.0, 1e5) == pytest.approx(1 / (1 + (10 / wp) ** 6), rel=1e-6)


@pytest.mark.parametrize("periodic", [False, True])
def test_sinusoids_through_the_filter(periodic: bool) -> None:
    """A 10 rad/s sinusoid passes within 1 %, a 100 rad/s one is attenuated by >= 40 dB, with no
    phase shift. The record is 7 periods of 10 rad/s (70 of 100 rad/s), so it is also periodic."""
    n = 300
    fs = n * 10.0 / (2 * math.pi * 7)  # ≈ 68 Hz, close to Winter's rate
    t = np.arange(n) / fs
    slow, fast = np.sin(10.0 * t + 0.3), np.sin(100.0 * t + 0.3)
    out_slow = lowpass(slow, fs, periodic=periodic)
    out_fast = lowpass(fast, fs, periodic=periodic)
    middle = slice(None) if periodic else slice(n // 4, 3 * n // 4)
    gain_slow = _amplitude(t[middle], out_slow[middle], 10.0)
    gain_fast = _amplitude(t[middle], out_fast[middle], 100.0)
    print(f"periodic={periodic}: measured gain 10 rad/s {gain_slow:.5f}, 100 rad/s "
          f"{20 * math.log10(gain_fast):.1f} dB")
    assert abs(gain_slow - 1.0) < 0.01 and 20 * math.log10(gain_fast) <= -40.0
    assert np.max(np.abs(out_slow[middle] - gain_slow * slow[middle])) < 1e-3  # zero phase
    if periodic:
        assert gain_slow == pytest.approx(float(zero_phase_gain(10.0, fs)), abs=1e-9)


def test_odd_padding_keeps_a_ramp_and_periodic_padding_has_no_ends() -> None:
    t = np.arange(200) / FS
    ramp = 0.3 + 2.0 * t
    assert np.allclose(lowpass(ramp, FS), ramp, atol=1e-9)  # odd extension continues the slope
    cycle = np.sin(2 * np.pi * np.arange(69) / 69)  # one period of ≈ 6.4 rad/s
    out = lowpass(cycle, FS, periodic=True)
    gain = float(zero_phase_gain(2 * np.pi * FS / 69, FS))
    assert np.allclose(out, gain * cycle, atol=1e-12)


def test_smoothing_pipeline_gives_derivatives() -> None:
    """q = F q, q̇ = F dq/dt, q̈ = dq̇/dt (paper §2.2.1) on a slow periodic motion with noise."""
    n = 140
    fs = 70.0
    t = np.arange(n) / fs
    omega = 2 * np.pi * fs / n * 3  # three cycles in the record: ≈ 9.4 rad/s
    rng = np.random.default_rng(1)
    q = 0.5 * np.sin(omega * t) + 0.002 * rng.standard_normal(n)
    smooth = smooth_trajectory(t, q, periodic=True)
    assert smooth.q.shape == smooth.qd.shape == smooth.qdd.shape == (1, n)
    assert np.max(np.abs(smooth.q[0] - 0.5 * np.sin(omega * t))) < 0.003
    assert np.max(np.abs(smooth.qd[0] - 0.5 * omega * np.cos(omega * t))) < 0.05
    assert np.max(np.abs(smooth.qdd[0] + 0.5 * omega**2 * np.sin(omega * t))) < 1.0
    raw_acc = np.gradient(np.gradient(q, t), t)
    assert np.std(raw_acc + 0.5 * omega**2 * np.sin(omega * t)) > 5 * np.std(
        smooth.qdd[0] + 0.5 * omega**2 * np.sin(omega * t))  # the noise the filter is for
    open_ended = smooth_trajectory(t, 0.5 * np.sin(omega * t))
    inner = slice(20, -20)
    assert np.allclose(open_ended.qd[0][inner], 0.5 * omega * np.cos(omega * t[inner]), atol=0.01)


def test_bad_arguments() -> None:
    with pytest.raises(ParameterError, match="Nyquist"):
        lowpass(np.zeros(10), 5.0)  # 30 rad/s > π·5 Hz
    with pytest.raises(ParameterError):
        lowpass(np.zeros(10), FS, order=0)
    with pytest.raises(ParameterError):
        lowpass(np.array([0.0, np.nan]), FS)
    with pytest.raises(ParameterError, match="evenly"):
        smooth_trajectory(np.array([0.0, 0.1, 0.3, 0.31]), np.zeros(4))
