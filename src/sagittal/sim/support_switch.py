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

    Parameters
    ----------
    configuration : Configuration
        At the start.
    on_N, off_N : float
        The thresholds [N], off_N < on_N.
    off_steps : int
    """

    def __init__(self, configuration: Configuration, on_N: float, off_N: float, off_steps: int) -> None:
        self.configuration = configuration
        self.on_N, self.off_N, self.off_steps = on_N, off_N, off_steps
        self._unloaded = {s: 0 for s in SIDES}

    @classmethod
    def on(cls, contacts: Mapping[Side, object | None], on_N: float, off_N: float, off_steps: int
           ) -> SupportSwitch:
        """Starting on the stance feet ``contacts`` (side → contact or None): double support with
        the right foot leading, or single support on the one foot."""
        if all(c is not None for c in contacts.values()):
            return cls(Configuration.DOUBLE_RIGHT_LEADING, on_N, off_N, off_steps)
        leading = Side.RIGHT if contacts[Side.RIGHT] is not None else Side.LEFT
        return cls(Configuration.single(leading), on_N, off_N, off_steps)

    def update(self, fy: Mapping[Side, float]) -> bool:
        """Read the pads' normal forces ``fy`` [N]; whether the configuration changed."""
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
