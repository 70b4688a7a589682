"""Left–right symmetry of the full model's coordinates and torques (no CasADi needed).

The half-stride gait is periodic through the mirror: exchanging left and right maps the state
at left heel strike to the state at right heel strike, half a stride back.
"""

from __future__ import annotations

import numpy as np

from sagittal.conventions import FloatArray

__all__ = ["MIRROR", "TORQUE_MIRROR", "mirror"]

#: Left ↔ right of q: coordinates 3–5 ↔ 6–8 (legs), 9–10 ↔ 11–12 (arms).
MIRROR = np.array([0, 1, 2, 6, 7, 8, 3, 4, 5, 11, 12, 9, 10])
#: Left ↔ right of τ (FullJoint order): legs 0–2 ↔ 3–5, arms 6–7 ↔ 8–9.
TORQUE_MIRROR = np.array([3, 4, 5, 0, 1, 2, 8, 9, 6, 7])


def mirror(q: FloatArray) -> FloatArray:
    """Left and right exchanged, (13,) or (13, n)."""
    return np.asarray(q)[MIRROR]
