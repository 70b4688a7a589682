"""What the controller measures: the plant's state a whole number of control steps late, plus seeded noise."""

from __future__ import annotations

import numpy as np

from sagittal.conventions import FloatArray

__all__ = ["DelayLine", "Sensor"]


class DelayLine:
    """A ring buffer of the last ``steps + 1`` states (q, q̇), filled with the first.

    Parameters
    ----------
    q, v : ndarray, shape (n,)
        The state before the first step (what a delayed sensor reads until the delay has passed).
    steps : int
        The delay [control steps], ≥ 0.
    """

    def __init__(self, q: FloatArray, v: FloatArray, steps: int) -> None:
        self._q = np.tile(np.asarray(q, dtype=float), (steps + 1, 1))
        self._v = np.tile(np.asarray(v, dtype=float), (steps + 1, 1))
        self._next = 0

    def push(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Store the state now; the state ``steps`` pushes ago (views into the buffer, valid until
        the next push)."""
        self._q[self._next], self._v[self._next] = q, v
        self._next = (self._next + 1) % self._q.shape[0]
        return self._q[self._next], self._v[self._next]


class Sensor:
    """The measured state: the plant's ``delay_steps`` steps earlier (:class:`DelayLine`) plus
    Gaussian noise on every coordinate's angle (and the base position, in metres) and rate
    (seeded: the same seed gives the same run).

    Parameters
    ----------
    q, v : ndarray, shape (n,)
        The state before the first step.
    delay_steps : int
    angle_noise : float
        Standard deviation on the coordinates [rad, m].
    rate_noise : float
        Standard deviation on the rates [rad/s, m/s].
    seed : int
    """

    def __init__(self, q: FloatArray, v: FloatArray, delay_steps: int, angle_noise: float, rate_noise: float,
                 seed: int) -> None:
        self._line = DelayLine(q, v, delay_steps)
        self._angle_noise, self._rate_noise = angle_noise, rate_noise
        self._rng = np.random.default_rng(seed)

    def read(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Store the state now; the measurement (new arrays): the delayed state plus noise."""
        q_old, v_old = self._line.push(q, v)
        q_meas = q_old + self._angle_noise * self._rng.standard_normal(q_old.shape[0])
        v_meas = v_old + self._rate_noise * self._rng.standard_normal(v_old.shape[0])
        return q_meas, v_meas
