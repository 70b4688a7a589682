"""Zero-phase low-pass filtering of joint trajectories and their derivatives (paper §2.2.1, Figs. 10, 11).

The paper: recorded trajectories carry noise whose derivatives "can dominate the nominal angular
velocities and accelerations", so "the low-pass filter cut-off frequency was 30 rad/s, for the
joint trajectories and their first derivatives". :func:`smooth_trajectory` does exactly that
with a Butterworth filter run forwards and backwards (``scipy.signal.butter`` +
``sosfiltfilt``), so the reference is not delayed:

1. q = F(q_recorded);  2. q̇ = F(dq/dt);  3. q̈ = dq̇/dt.

Design choices
--------------
* **Cutoff = −3 dB of the complete zero-phase filter.** Running a filter twice squares its
  magnitude, so a Butterworth of cutoff ω_p per pass would be at −6 dB at ω_p. Each pass is
  therefore designed with the cutoff moved up so that the forward-backward pair is at 1/√2 at
  ``cutoff_rad_s`` (Winter 2009 §3.4.4's correction for a second pass; exact here for the
  bilinear-transform design: ``tan(ω_p Δt/2) = tan(ω_c Δt/2) / (√2 − 1)^(1/(2N))``).
* **Order N = 3 per pass** (6 overall), the smallest that meets both acceptance figures of the
  issue at every sample rate. The forward-backward gain is ``1/(1 + (ω/ω_p)^(2N))`` (analog
  limit; the bilinear transform only steepens it): with a 30 rad/s cutoff and N = 3 it is
  0.99948 (−0.005 dB) at 10 rad/s and −64.4 dB at 100 rad/s at Winter's 69.93 Hz (−55.1 dB in
  the limit of fast sampling). N = 2 keeps 0.995 at 10 rad/s but reaches −40.5 dB at 100 rad/s
  only at 70 Hz, where the warping helps, and −37 dB at 100 Hz, −34 dB for fast sampling.
* **Padding.** Without periodicity (``periodic=False``) both ends are extended by *odd*
  reflection (``2 x₀ − x_k``, scipy's ``padtype="odd"``), which continues the value and the slope
  of the signal, so the filter sees no step or kink at the ends; the extension covers about
  three periods of the cutoff, long enough for the start-up transient to die out before the
  data. For one cycle of a **periodic** signal (``periodic=True``; the samples cover exactly one
  period, the first sample not repeated at the end), the record is extended by wrapping it
  around, i.e. by the signal itself: the result is then the steady-state response to the
  periodic gait and has no end effects at all.
* **Derivatives** by five-point central differences (fourth order; the error at 30 rad/s and
  70 Hz is 0.1 %), wrapped around for periodic data; second-order one-sided differences
  (``numpy.gradient``) at the two ends of a non-periodic record.

The samples must be evenly spaced in time (within 10 %, which allows time stamps rounded to
1 ms at 70 Hz); the sample rate is the mean one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError

__all__ = [
    "PAPER_CUTOFF_RAD_S",
    "SmoothedTrajectory",
    "lowpass",
    "lowpass_sos",
    "smooth_trajectory",
    "zero_phase_gain",
]

#: The paper's cutoff for the joint trajectories and their first derivatives [rad/s] (§2.2.1).
PAPER_CUTOFF_RAD_S = 30.0
#: Butterworth order per pass (see the module docstring for why 3).
DEFAULT_ORDER = 3


def _signal() -> Any:
    """scipy.signal, imported where a filter is designed or run: its import is ~0.3 s, paid
    otherwise by every command that loads the gaits (the walk's among them) and filters nothing."""
    import scipy.signal

    return scipy.signal


def _positive(name: str, value: object, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
            or value <= 0:
        raise ParameterError(name, value, f"a finite number > 0 [{unit}]")
    return float(value)


def _order(order: object) -> int:
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 10:
        raise ParameterError("order", order, "an integer from 1 to 10 (Butterworth order per pass)")
    return order


def lowpass_sos(sample_rate_hz: float, cutoff_rad_s: float = PAPER_CUTOFF_RAD_S,
                order: int = DEFAULT_ORDER) -> FloatArray:
    """Second-order sections of one pass of the Butterworth low-pass used by :func:`lowpass`.

    Parameters
    ----------
    sample_rate_hz : float
        Sampling rate [Hz].
    cutoff_rad_s : float
        −3 dB frequency of the **forward-backward** filter [rad/s]; below the Nyquist frequency.
    order : int
        Butterworth order of each pass.

    Returns
    -------
    (n_sections, 6) array
        For ``scipy.signal.sosfiltfilt``; the per-pass cutoff is raised as the module docstring
        explains.
    """
    fs = _positive("sample_rate_hz", sample_rate_hz, "Hz")
    wc = _positive("cutoff_rad_s", cutoff_rad_s, "rad/s")
    n = _order(order)
    nyquist = math.pi * fs
    if wc >= nyquist:
        raise ParameterError("cutoff_rad_s", cutoff_rad_s,
                             f"below the Nyquist frequency π·fs = {nyquist:.4g} rad/s")
    dt = 1.0 / fs
    warped = math.tan(wc * dt / 2.0) / (math.sqrt(2.0) - 1.0) ** (1.0 / (2 * n))
    per_pass_hz = (2.0 / dt) * math.atan(warped) / (2.0 * math.pi)
    sos: FloatArray = _signal().butter(n, per_pass_hz, btype="low", output="sos", fs=fs)
    return sos


def zero_phase_gain(omega_rad_s: npt.ArrayLike, sample_rate_hz: float,
                    cutoff_rad_s: float = PAPER_CUTOFF_RAD_S, order: int = DEFAULT_ORDER) -> FloatArray:
    """Amplitude gain of the forward-backward filter at the given frequencies.

    ``|H(e^{jωΔt})|²`` of the designed sections (``scipy.signal.sosfreqz``): the factor by which
    :func:`lowpass` multiplies a sinusoid of frequency ω in steady state (its phase is zero).

    Parameters
    ----------
    omega_rad_s : float or array
        Frequencies [rad/s], 0 … π·fs.
    sample_rate_hz, cutoff_rad_s, order
        As :func:`lowpass_sos`.

    Returns
    -------
    array of the shape of ``omega_rad_s``
        Gains in [0, 1]; 1/√2 at the cutoff.
    """
    sos = lowpass_sos(sample_rate_hz, cutoff_rad_s, order)
    w = np.asarray(omega_rad_s, dtype=float)
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ParameterError("omega_rad_s", "<array>", "finite frequencies >= 0 [rad/s]")
    _, h = _signal().sosfreqz(sos, worN=np.atleast_1d(w).ravel() / (2.0 * math.pi), fs=float(sample_rate_hz))
    gain: FloatArray = (np.abs(h) ** 2).reshape(w.shape)
    return gain


def _pad_length(sample_rate_hz: float, cutoff_rad_s: float, periods: float) -> int:
    """Samples spanning ``periods`` periods of the cutoff frequency."""
    return math.ceil(periods * sample_rate_hz * 2.0 * math.pi / cutoff_rad_s)


def lowpass(x: npt.ArrayLike, sample_rate_hz: float, cutoff_rad_s: float = PAPER_CUTOFF_RAD_S,
            order: int = DEFAULT_ORDER, *, periodic: bool = False) -> FloatArray:
    """Zero-phase Butterworth low-pass of evenly sampled signals along their last axis.

    Parameters
    ----------
    x : (..., n) array
        Signals, time along the last axis.
    sample_rate_hz : float
        Sampling rate [Hz].
    cutoff_rad_s : float
        −3 dB frequency of the complete (forward-backward) filter [rad/s]; default the paper's
        30 rad/s.
    order : int
        Butterworth order per pass (default 3).
    periodic : bool
        The n samples are exactly one period (first sample not repeated at the end): pad by
        wrapping around instead of odd reflection.

    Returns
    -------
    (..., n) array
    """
    data = np.asarray(x, dtype=float)
    if data.ndim < 1 or data.shape[-1] < 2 or not np.all(np.isfinite(data)):
        raise ParameterError("x", f"<array of shape {data.shape}>", "finite signals with >= 2 samples")
    sos = lowpass_sos(sample_rate_hz, cutoff_rad_s, order)
    n = data.shape[-1]
    if periodic:
        pad = max(n, _pad_length(float(sample_rate_hz), float(cutoff_rad_s), 20.0))
        widths = [(0, 0)] * (data.ndim - 1) + [(pad, pad)]
        extended = np.pad(data, widths, mode="wrap")
        out: FloatArray = _signal().sosfiltfilt(sos, extended, axis=-1, padtype=None)[..., pad:pad + n]
        return np.ascontiguousarray(out)
    padlen = min(n - 1, _pad_length(float(sample_rate_hz), float(cutoff_rad_s), 3.0))
    result: FloatArray = _signal().sosfiltfilt(sos, data, axis=-1, padtype="odd", padlen=padlen)
    return result


def _derivative(x: FloatArray, dt: float, periodic: bool) -> FloatArray:
    """Five-point central differences along the last axis (wrapped when periodic)."""
    if periodic:
        def at(k: int) -> FloatArray:
            return np.roll(x, -k, axis=-1)

        d: FloatArray = (at(-2) - 8.0 * at(-1) + 8.0 * at(1) - at(2)) / (12.0 * dt)
        return d
    d = np.gradient(x, dt, axis=-1, edge_order=2) if x.shape[-1] >= 3 else np.gradient(x, dt, axis=-1)
    if x.shape[-1] >= 5:
        d[..., 2:-2] = (x[..., :-4] - 8.0 * x[..., 1:-3] + 8.0 * x[..., 3:-1] - x[..., 4:]) / (12.0 * dt)
    return d


@dataclass(frozen=True)
class SmoothedTrajectory:
    """Filtered angles and their derivatives (paper §2.2.1, Figs. 9–11).

    Parameters
    ----------
    time_s : (n,) array
        Sample times [s].
    q, qd, qdd : (n_signals, n) arrays
        Filtered angles [rad], filtered velocities [rad/s], accelerations [rad/s²].
    cutoff_rad_s : float
        −3 dB frequency of the zero-phase filter [rad/s].
    order : int
        Butterworth order per pass.
    periodic : bool
        Whether the record was treated as one period.
    """

    time_s: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    cutoff_rad_s: float
    order: int
    periodic: bool


def smooth_trajectory(time_s: npt.ArrayLike, values: npt.ArrayLike,
                      cutoff_rad_s: float = PAPER_CUTOFF_RAD_S, order: int = DEFAULT_ORDER, *,
                      periodic: bool = False) -> SmoothedTrajectory:
    """The paper's smoothing: filter the angles, differentiate, filter the velocities, differentiate.

    Paper §2.2.1: "the low-pass filter cut-off frequency was 30 rad/s, for the joint trajectories
    and their first derivatives". q = F(q_recorded), q̇ = F(d q/dt), q̈ = d q̇/dt, with F the
    zero-phase filter of :func:`lowpass`. (q̇ has passed F twice, so it is the derivative of
    F(F(q_recorded)) rather than of q; the difference is the filter's own loss, < 0.1 % below
    10 rad/s.)

    Parameters
    ----------
    time_s : (n,) array
        Evenly spaced sample times [s] (within 10 %).
    values : (n_signals, n) or (n,) array
        Recorded angles [rad], signal × time.
    cutoff_rad_s, order, periodic
        As :func:`lowpass`. With ``periodic`` the n samples are one period.

    Returns
    -------
    SmoothedTrajectory
    """
    t = np.array(time_s, dtype=float)
    y = np.asarray(values, dtype=float)
    if y.ndim == 1:
        y = y[None, :]
    if t.ndim != 1 or t.size < 2 or y.ndim != 2 or y.shape[1] != t.size:
        raise ParameterError("time_s, values", f"<shapes {t.shape}, {np.shape(values)}>",
                             "times (n,) with n >= 2 and values (n_signals, n) or (n,)")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise ParameterError("time_s, values", "<NaN or inf>", "finite samples")
    steps = np.diff(t)
    dt = float((t[-1] - t[0]) / (t.size - 1))
    if dt <= 0 or np.max(np.abs(steps - dt)) > 0.1 * dt:
        raise ParameterError("time_s", f"<intervals {steps.min():g} … {steps.max():g} s>",
                             "evenly spaced, increasing times (resample first)")
    fs = 1.0 / dt
    q = lowpass(y, fs, cutoff_rad_s, order, periodic=periodic)
    qd = lowpass(_derivative(q, dt, periodic), fs, cutoff_rad_s, order, periodic=periodic)
    qdd = _derivative(qd, dt, periodic)
    for array in (t, q, qd, qdd):
        array.setflags(write=False)
    return SmoothedTrajectory(t, q, qd, qdd, float(cutoff_rad_s), int(order), bool(periodic))
