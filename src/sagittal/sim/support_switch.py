"""The controller's support configuration, switched on the pressure pads' normal forces with hysteresis."""

from __future__ import annotations

from collections.abc import Mapping

from sagittal.conventions import SIDES, Configuration, Side

__all__ = ["SupportSwitch"]


class SupportSwitch:
    """The paper's pressure-pad switch between single and double support.

    Single support on a foot becomes double support, the other foot leading, once the other foot
    carries more than ``on_N``; double support becomes single support on the leading foot once the
    trailing one is unloaded, or on the trailing one once the leading one is unloaded and the
    trailing one loaded. A foot on the ground counts as unloaded once its force has stayed below
    ``off_N`` for ``off_steps`` steps (a just-landed foot carries little load, and its force
    flickers after the impact); a foot in the air (its pad reads exactly 0) at once.

    Two debounces, off by default, for a plant whose contacts nothing else holds (the contact
    plant: :mod:`sagittal.sim.contact_walk`): for ``min_swing_steps`` steps after a foot left, its
    pad's force is not a landing (a trailing toe touching again is no heel strike); for
    ``min_double_steps`` steps after a landing, the new foot is not unloaded (a bouncing rigid
    sole is no lift-off).

    Parameters
    ----------
    configuration : Configuration
        At the start.
    on_N, off_N : float
        The thresholds [N], off_N < on_N.
    off_steps : int
    min_swing_steps, min_double_steps : int
    """

    def __init__(self, configuration: Configuration, on_N: float, off_N: float, off_steps: int,
                 min_swing_steps: int = 0, min_double_steps: int = 0) -> None:
        self.configuration = configuration
        self.on_N, self.off_N, self.off_steps = on_N, off_N, off_steps
        self.min_swing_steps, self.min_double_steps = min_swing_steps, min_double_steps
        self._unloaded = {s: 0 for s in SIDES}
        self._since = min_swing_steps + min_double_steps  # steps since the last switch

    @classmethod
    def on(cls, contacts: Mapping[Side, object | None], on_N: float, off_N: float, off_steps: int,
           min_swing_steps: int = 0, min_double_steps: int = 0) -> SupportSwitch:
        """Starting on the stance feet ``contacts`` (side → contact or None): double support with
        the right foot leading, or single support on the one foot."""
        if all(c is not None for c in contacts.values()):
            return cls(Configuration.DOUBLE_RIGHT_LEADING, on_N, off_N, off_steps, min_swing_steps,
                       min_double_steps)
        leading = Side.RIGHT if contacts[Side.RIGHT] is not None else Side.LEFT
        return cls(Configuration.single(leading), on_N, off_N, off_steps, min_swing_steps, min_double_steps)

    def update(self, fy: Mapping[Side, float]) -> bool:
        """Read the pads' normal forces ``fy`` [N]; whether the configuration changed."""
        self._since += 1
        if self.min_swing_steps or self.min_double_steps:
            fy = self._debounced(fy)
        changed = self._switch(fy)
        if changed:
            self._since = 0
        return changed

    def _debounced(self, fy: Mapping[Side, float]) -> dict[Side, float]:
        """The forces the switch reads with the debounces (class docstring)."""
        read = dict(fy)
        current = self.configuration
        if not current.is_double and self._since < self.min_swing_steps:
            read[current.stance.other] = 0.0
        if current.is_double and self._since < self.min_double_steps:
            read[current.stance] = max(read[current.stance], 2.0 * self.on_N)
        return read

    def _switch(self, fy: Mapping[Side, float]) -> bool:
        """The hysteresis on the forces read."""
        on = {s: fy[s] > self.on_N for s in SIDES}
        for s in SIDES:
            self._unloaded[s] = self._unloaded[s] + 1 if fy[s] < self.off_N else 0
        off = {s: self._unloaded[s] >= self.off_steps or fy[s] == 0.0 for s in SIDES}
        new = current = self.configuration
        if not current.is_double:
            if on[current.stance.other]:
                new = Configuration.double(current.stance.other)
        else:
            lead, trail = current.stance, current.stance.other
            if off[trail]:
                new = Configuration.single(lead)
            elif off[lead] and on[trail]:
                new = Configuration.single(trail)
        self.configuration = new
        return new != current
