"""Smooth periodic joint trajectories: truncated Fourier series (paper §2.2.1, Figs. 9–11).

The controller needs the desired angles *and* their first two derivatives (Figs. 10, 11); the
paper low-pass filters the recorded angles at 30 rad/s for that (:mod:`sagittal.reference.filtering`).
A truncated Fourier series fitted to one stride does the same job with three advantages: it is
exactly periodic (q, q̇ and q̈ are continuous across heel strike, cycle after cycle), it can be
evaluated at any time, and its derivatives are exact. With H harmonics it keeps the frequencies
2πk/T, k ≤ H, and removes everything above — an ideal low-pass filter with cutoff between
2πH/T and 2π(H+1)/T (6.37 rad/s per harmonic for Winter's 0.9867 s stride, so the paper's
30 rad/s corresponds to H ≈ 4–5).

::

    q(t)  = a₀ + Σ_{k=1..H} [a_k cos(kωt) + b_k sin(kωt)],     ω = 2π/T
    q̇(t)  = Σ kω [−a_k sin(kωt) + b_k cos(kωt)]
    q̈(t)  = −Σ (kω)² [a_k cos(kωt) + b_k sin(kωt)]

How many harmonics Winter's stride needs is measured and justified in
:mod:`sagittal.reference.builtin` (9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError

__all__ = ["FourierSeries", "Trajectory"]


class Trajectory(NamedTuple):
    """Angles and their first two time derivatives, each ``(n_signals, *t.shape)``.

    Units: rad, rad/s, rad/s² for joint angles.
    """

    q: FloatArray
    qd: FloatArray
    qdd: FloatArray


def _coefficients(value: npt.ArrayLike, name: str, ndim: int) -> FloatArray:
    array = np.array(value, dtype=float)
    if array.ndim != ndim or not np.all(np.isfinite(array)):
        raise ParameterError(name, f"<array of shape {array.shape}>", f"a finite {ndim}-D array")
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class FourierSeries:
    """A truncated Fourier series for several periodic signals sharing one period.

    Parameters
    ----------
    period_s : float
        Period T [s], > 0.
    offset : (n_signals,) array
        Mean values a₀ (e.g. [rad]).
    cosine, sine : (n_harmonics, n_signals) arrays
        a_k and b_k for k = 1 … n_harmonics (row k − 1).
    names : tuple of str, optional
        A name per signal (empty, or n_signals names).

    Build it with :meth:`fit`; evaluate with :meth:`evaluate`.
    """

    period_s: float
    offset: FloatArray
    cosine: FloatArray
    sine: FloatArray
    names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.period_s, bool) or not isinstance(self.period_s, int | float) \
                or not math.isfinite(self.period_s) or self.period_s <= 0:
            raise ParameterError("period_s", self.period_s, "a period > 0 [s]")
        object.__setattr__(self, "period_s", float(self.period_s))
        offset = _coefficients(self.offset, "offset", 1)
        cosine = _coefficients(self.cosine, "cosine", 2)
        sine = _coefficients(self.sine, "sine", 2)
        if cosine.shape != sine.shape or cosine.shape[1] != offset.size:
            raise ParameterError("cosine, sine", f"<shapes {cosine.shape}, {sine.shape}>",
                                 f"two arrays of shape (n_harmonics, {offset.size})")
        names = tuple(self.names)
        if names and (len(names) != offset.size or not all(isinstance(n, str) for n in names)):
            raise ParameterError("names", self.names, f"{offset.size} strings, or none")
        object.__setattr__(self, "offset", offset)
        object.__setattr__(self, "cosine", cosine)
        object.__setattr__(self, "sine", sine)
        object.__setattr__(self, "names", names)

    @property
    def n_harmonics(self) -> int:
        """Number of harmonics H."""
        return int(self.cosine.shape[0])

    @property
    def n_signals(self) -> int:
        return int(self.offset.size)

    @property
    def fundamental_rad_s(self) -> float:
        """ω = 2π/T [rad/s]; harmonic k has frequency kω."""
        return 2.0 * math.pi / self.period_s

    @classmethod
    def fit(cls, time_s: npt.ArrayLike, values: npt.ArrayLike, period_s: float, harmonics: int,
            names: tuple[str, ...] = ()) -> FourierSeries:
        """Least-squares fit of H harmonics to samples of one or several signals.

        Parameters
        ----------
        time_s : (n,) array
            Sample times [s], any phase (they are taken modulo the period); for an unbiased fit of
            one cycle, cover it evenly and do not repeat its first sample at t₀ + T.
        values : (n_signals, n) or (n,) array
            Samples, signal × time.
        period_s : float
            The period T [s].
        harmonics : int
            H >= 0; the fit has 2H + 1 unknowns per signal, so needs n >= 2H + 1 samples that
            resolve them (for evenly spaced samples H <= (n − 1)/2).
        names : tuple of str, optional

        Returns
        -------
        FourierSeries
            The coefficients minimising Σ (q(t_i) − values_i)² for each signal.
        """
        t = np.asarray(time_s, dtype=float)
        y = np.asarray(values, dtype=float)
        if y.ndim == 1:
            y = y[None, :]
        if t.ndim != 1 or y.ndim != 2 or y.shape[1] != t.size:
            raise ParameterError("time_s, values", f"<shapes {t.shape}, {np.shape(values)}>",
                                 "times (n,) and values (n_signals, n) or (n,)")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
            raise ParameterError("time_s, values", "<NaN or inf>", "finite samples")
        if isinstance(harmonics, bool) or not isinstance(harmonics, int) or harmonics < 0:
            raise ParameterError("harmonics", harmonics, "an integer >= 0")
        if t.size < 2 * harmonics + 1:
            raise ParameterError("harmonics", harmonics, f"at most {(t.size - 1) // 2} for {t.size} samples "
                                 "(2H + 1 unknowns per signal)")
        probe = cls(period_s, np.zeros(1), np.zeros((harmonics, 1)), np.zeros((harmonics, 1)))
        cos, sin = probe._basis(t)
        design = np.hstack([np.ones((t.size, 1)), cos.T, sin.T])
        solution, _, rank, _ = np.linalg.lstsq(design, y.T, rcond=None)
        if rank < design.shape[1]:
            raise ParameterError("harmonics", harmonics, "fewer harmonics: these sample times do not "
                                 f"determine {design.shape[1]} coefficients (rank {rank})")
        h = harmonics
        return cls(float(period_s), solution[0], solution[1:h + 1], solution[h + 1:], names)

    def _basis(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """cos(kωt), sin(kωt), each (H, *t.shape), with t reduced modulo T first (so that the
        values repeat exactly from cycle to cycle and large times lose no precision)."""
        phase = (2.0 * math.pi / self.period_s) * np.mod(t, self.period_s)
        k = np.arange(1, self.n_harmonics + 1, dtype=float).reshape((-1,) + (1,) * t.ndim)
        return np.cos(k * phase), np.sin(k * phase)

    def evaluate(self, t: npt.ArrayLike) -> Trajectory:
        """q, q̇, q̈ at any time(s).

        Parameters
        ----------
        t : float or array
            Time(s) [s], any value (also negative or beyond one period).

        Returns
        -------
        Trajectory
            ``q, qd, qdd``, each ``(n_signals, *np.shape(t))``.
        """
        times = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(times)):
            raise ParameterError("t", "<NaN or inf>", "finite times [s]")
        cos, sin = self._basis(times)
        w = self.fundamental_rad_s * np.arange(1, self.n_harmonics + 1)
        a, b = self.cosine, self.sine
        q = self.offset.reshape((-1,) + (1,) * times.ndim) + np.tensordot(a, cos, (0, 0)) \
            + np.tensordot(b, sin, (0, 0))
        qd = np.tensordot(w[:, None] * b, cos, (0, 0)) - np.tensordot(w[:, None] * a, sin, (0, 0))
        w2 = (w * w)[:, None]
        qdd = -(np.tensordot(w2 * a, cos, (0, 0)) + np.tensordot(w2 * b, sin, (0, 0)))
        return Trajectory(q, qd, qdd)

    def scaled(self, gains: npt.ArrayLike) -> FourierSeries:
        """The series with harmonic k multiplied by ``gains[k − 1]`` (the mean is kept).

        A linear time-invariant filter with zero phase acts on a periodic signal exactly like
        this, with the filter's gain at each harmonic's frequency
        (:func:`sagittal.reference.filtering.zero_phase_gain`).

        Parameters
        ----------
        gains : (n_harmonics,) array
            Real gains.
        """
        g = np.asarray(gains, dtype=float)
        if g.shape != (self.n_harmonics,) or not np.all(np.isfinite(g)):
            raise ParameterError("gains", f"<array of shape {g.shape}>",
                                 f"{self.n_harmonics} finite gains, one per harmonic")
        return FourierSeries(self.period_s, self.offset, self.cosine * g[:, None], self.sine * g[:, None],
                             self.names)
