"""The controller's model scaled to the body's weight as the pressure pads read it (beyond the paper).

A controller whose model is heavier than the body by a factor c (the paper's scenario: every
segment 10 % heavier) asks c times the torques the body needs, and its corrections answer that
bias at their finite, delay-limited gain. Measured on the rolling walk, 10 cycles, the paper's
scenario, noise seeds 0–9, RMS from cycle 3: uncalibrated, right ankle 1.34–1.39°, left
1.38–1.41°, trunk error within −0.53 … +0.47°, against 0.29° of ankle RMS with the delay, the
noise and the unmodelled arms alone; the bandwidth the delay allows bounds it (README, "The
paper's scenario"). Calibrated: right ankle 0.40–0.47°, left 0.37–0.43°, knees 0.17–0.20°, trunk
error within −0.39 … +0.10°; over the seeds 0–29 the worst ankle is 0.50°, the worst knee 0.22°.

The body's weight is what the pads carry on average: over a whole gait cycle the vertical ground
force's mean is m g (the centre of mass's vertical momentum returns). Over any window of T
seconds it is m g + m Δv_y / T, Δv_y the change of the centre of mass's vertical velocity.
:class:`PadWeighing` keeps the mean over the last cycle, and the scale ŝ = mean / (model mass ·
(g + Δv_y / T)) is the body's mass over the model's; with v_y given (from the measured state on
the model, whose centre of mass a uniform error leaves where it is) it is exact whatever the
motion, without it Δv_y is taken as 0. For a uniform error the model scaled by ŝ is the body:
its inverse dynamics, contact forces and torque weights all scale with the masses, so its LQR
gains do too (the gains of a Bryson-weighted design on masses × ŝ are ŝ × the model's), and the
impact map does not change. :class:`MassCalibrated` therefore runs the controller as it is, in
its model's units — the pads it reads divided by ŝ, its torques multiplied by ŝ — which is the
same controller designed on the calibrated model, without designing it again. An error that is
not uniform is corrected in its total only.

Before a whole cycle has been read ŝ = 1 (the model as given), unless the walk starts from
standing at rest: ŝ is then read the same way from the first :data:`REST_WEIGHING_S` of the
start, until a whole cycle has been read. ŝ is held within [:data:`SCALE_RANGE`]: a body that
falls puts no weight on its pads, and its walk has ended.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagittal.conventions import Configuration, FloatArray
from sagittal.errors import ParameterError
from sagittal.model.planar import PlanarModel

__all__ = ["REST_WEIGHING_S", "SCALE_RANGE", "MassCalibrated", "PadWeighing"]

#: The body's mass over the model's, as estimated, is held within this range (a controller's model
#: 0.5 … 2 times the body; WalkConfig.mass_mismatch spans −0.5 … +1).
SCALE_RANGE = (0.5, 2.0)
#: The weighing at rest of a start from standing [s] (on rolling feet a hold before the start).
#: Measured on scripts/data/spread_start under the paper's scenario, the body 1/1.1 = 0.9091 of
#: the model: ŝ = 0.9129 after the hold, 0.9095 over the later cycles; without the hold the
#: first 0.3 s run on the heavy model and the first strike lands 105 ms late.
REST_WEIGHING_S = 0.3


@dataclass
class PadWeighing:
    """The body's mass over the model's from the pads' vertical forces (module docstring).

    Parameters
    ----------
    model_weight_N : float
        The controller's model's weight, total mass × g [N].
    window_steps : int
        One gait cycle in control steps: the mean is over the last this many steps.
    rest_steps : int
        A walk from rest: once this many steps are read (at most ``window_steps``), ŝ is read
        from them until a whole window is read (module docstring); 0: no weighing at rest.
    step_s : float
        The control step [s], which the momentum correction needs (:meth:`update`'s ``com_vy``).
    gravity_m_s2 : float
    """

    model_weight_N: float
    window_steps: int
    rest_steps: int = 0
    step_s: float = 1e-3
    gravity_m_s2: float = 9.81
    scale: float = field(init=False, default=1.0)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.model_weight_N) and self.model_weight_N > 0.0):
            raise ParameterError("model_weight_N", self.model_weight_N, "a weight > 0 N")
        if not (isinstance(self.window_steps, int) and self.window_steps >= 1):
            raise ParameterError("window_steps", self.window_steps, "a whole number of steps >= 1")
        for name in ("step_s", "gravity_m_s2"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise ParameterError(name, getattr(self, name), "a number > 0")
        if not (isinstance(self.rest_steps, int) and 0 <= self.rest_steps <= self.window_steps):
            raise ParameterError("rest_steps", self.rest_steps,
                                 f"a whole number of steps in 0 … window_steps ({self.window_steps})")
        self.reset()

    def reset(self) -> None:
        """Forget what was read: ŝ = 1 until a whole window has been read again."""
        self._loads = np.zeros(self.window_steps)
        self._vy = np.zeros(self.window_steps)
        self._read = 0
        self.scale = 1.0

    def update(self, pads: FloatArray, com_vy: float | None = None) -> float:
        """Read the step's pads, (right, left) × (Fx, Fy) (2, 2) [N], and optionally the centre
        of mass's vertical velocity ``com_vy`` [m/s] at the same time, for the momentum
        correction (module docstring: Δv_y from the window's oldest read to its newest, exact to
        a step; None: the mean load alone); ŝ after it."""
        newest = self._read % self.window_steps
        self._loads[newest] = float(pads[0, 1] + pads[1, 1])
        self._vy[newest] = 0.0 if com_vy is None else float(com_vy)
        self._read += 1
        if self._read >= self.window_steps:
            read, change = self._loads, self._vy[newest] - self._vy[self._read % self.window_steps]
        elif self._read == self.rest_steps > 0:
            read, change = self._loads[:self.rest_steps], self._vy[newest] - self._vy[0]
        else:
            return self.scale
        weight = self.model_weight_N * (1.0 + change / (self.gravity_m_s2 * read.size * self.step_s))
        self.scale = float(np.clip(float(read.mean()) / weight, *SCALE_RANGE))
        return self.scale


@dataclass
class MassCalibrated:
    """A walk controller run on its model scaled by :class:`PadWeighing`'s ŝ (module docstring):
    it reads the pads / ŝ, and its (τ, τ_nom) are multiplied by ŝ.

    Parameters
    ----------
    controller : callable
        ``controller(t, q, v, configuration, pads) -> (τ, τ_nom)`` (a
        :data:`~sagittal.sim.walk.WalkControllerFn` with a model, e.g. the scheduled
        :class:`~sagittal.control.walk_controller.WalkController`).
    weighing : PadWeighing
    model : PlanarModel, optional
        The controller's model: the weighing's momentum correction reads the centre of mass's
        vertical velocity on it at the state the controller is given (None: the mean load alone).
    """

    controller: Any
    weighing: PadWeighing
    model: PlanarModel | None = None

    @property
    def phase_offset_s(self) -> float:
        """The wrapped controller's reference clock offset [s] (0 if it has none)."""
        return float(getattr(self.controller, "phase_offset_s", 0.0))

    @property
    def scale(self) -> float:
        """ŝ now: the body's mass over the model's."""
        return self.weighing.scale

    def reset(self) -> None:
        """Reset the wrapped controller and the weighing."""
        reset = getattr(self.controller, "reset", None)
        if reset is not None:
            reset()
        self.weighing.reset()

    def __call__(self, t: float, q: FloatArray, v: FloatArray, configuration: str | Configuration,
                 pads: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """(τ, τ_nom) (10,) [N·m] at t, as the wrapped controller's on its scaled model."""
        if pads is None:
            s = self.weighing.scale
        else:
            vy = None if self.model is None else float(self.model.center_of_mass_velocity(q, v)[1])
            s = self.weighing.update(pads, vy)
        tau, tau_nom = self.controller(t, q, v, configuration, None if pads is None else pads / s)
        return s * tau, s * tau_nom
