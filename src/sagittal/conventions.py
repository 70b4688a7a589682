"""Project-wide conventions: coordinate, joint and segment orders, units, constants.

Everything inside the package is SI (m, kg, s, N, N·m) and radians. The sagittal plane is
spanned by x (forward, the walking direction) and y (up); z points out of the page, towards a
viewer who sees the walker from its right side moving left to right. Every angle is positive
counter-clockwise (CCW) about z. ``docs/conventions.md`` explains the same with a figure.
"""

from __future__ import annotations

from enum import IntEnum, StrEnum
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "GRAVITY_M_S2",
    "LEG_COORDINATES",
    "SIDES",
    "Configuration",
    "FloatArray",
    "FullCoordinate",
    "FullJoint",
    "FullSegment",
    "Phase",
    "ReducedCoordinate",
    "ReducedJoint",
    "ReducedSegment",
    "Side",
]

#: Arrays of floats (float64 throughout; typed loosely because numpy's linalg returns floating).
FloatArray = npt.NDArray[np.floating[Any]]

#: Gravitational acceleration [m/s²]. Winter (2009) normalises by body weight with 9.81, and the
#: project follows him so that figures in body weights compare one to one.
GRAVITY_M_S2 = 9.81


class FullCoordinate(IntEnum):
    """Generalized coordinates of the full 13-DOF model, in order.

    The first three are external (floating base at the hip joint); the other ten are relative
    joint angles, child segment minus parent segment, CCW positive.
    """

    HIP_X = 0  #: hip joint position, forward [m]
    HIP_Y = 1  #: hip joint position, up [m]
    TRUNK = 2  #: trunk (head/neck/trunk) angle from the upward vertical [rad]
    RIGHT_HIP = 3  #: right thigh relative to trunk; + = flexion
    RIGHT_KNEE = 4  #: right shank relative to thigh; − = flexion
    RIGHT_ANKLE = 5  #: right foot relative to shank; + = dorsiflexion
    LEFT_HIP = 6
    LEFT_KNEE = 7
    LEFT_ANKLE = 8
    RIGHT_SHOULDER = 9  #: right upper arm relative to trunk; + = flexion (arm forward)
    RIGHT_ELBOW = 10  #: right forearm+hand relative to upper arm; + = flexion
    LEFT_SHOULDER = 11
    LEFT_ELBOW = 12


class FullJoint(IntEnum):
    """The ten actuated joints of the full model; joint ``j`` drives coordinate ``j + 3``."""

    RIGHT_HIP = 0
    RIGHT_KNEE = 1
    RIGHT_ANKLE = 2
    LEFT_HIP = 3
    LEFT_KNEE = 4
    LEFT_ANKLE = 5
    RIGHT_SHOULDER = 6
    RIGHT_ELBOW = 7
    LEFT_SHOULDER = 8
    LEFT_ELBOW = 9


class FullSegment(IntEnum):
    """The 11 rigid segments of the full model."""

    TRUNK = 0  #: head, neck and trunk
    RIGHT_THIGH = 1
    RIGHT_SHANK = 2
    RIGHT_FOOT = 3
    LEFT_THIGH = 4
    LEFT_SHANK = 5
    LEFT_FOOT = 6
    RIGHT_UPPER_ARM = 7
    RIGHT_FOREARM = 8  #: forearm and hand
    LEFT_UPPER_ARM = 9
    LEFT_FOREARM = 10


class ReducedCoordinate(IntEnum):
    """The paper's absolute angles φ = [φ1, φ2, φ4, φ5, φ6] (eq. 5), CCW positive.

    φ1, φ2 and φ6 are measured from the upward vertical, φ4 and φ5 from the downward vertical.
    """

    PHI1 = 0  #: stance shank
    PHI2 = 1  #: stance thigh
    PHI4 = 2  #: swing shank (with the swing foot lumped into it)
    PHI5 = 3  #: swing thigh
    PHI6 = 4  #: trunk (head, arms and trunk lumped)


class ReducedJoint(IntEnum):
    """Joint torques of the reduced model, τ = [τ1, τ2, τ4, τ5, τ6] (paper's order, eq. 12)."""

    STANCE_ANKLE = 0  #: τ1, acts + on the stance shank (reaction on the foot)
    STANCE_KNEE = 1  #: τ2, + on the stance shank, − on the stance thigh
    STANCE_HIP = 2  #: τ4, + on the trunk, − on the stance thigh
    SWING_KNEE = 3  #: τ5, + on the swing shank, − on the swing thigh
    SWING_HIP = 4  #: τ6, + on the trunk, − on the swing thigh


class ReducedSegment(IntEnum):
    """The five rigid bodies of the reduced model."""

    STANCE_SHANK = 0
    STANCE_THIGH = 1
    TRUNK = 2  #: head, arms and trunk (HAT)
    SWING_THIGH = 3
    SWING_SHANK = 4  #: swing shank and foot


class Side(StrEnum):
    """A leg, or anything of one (its foot, its pad). The values are the names files and records
    use; arrays of both sides are ordered (right, left): :attr:`row`."""

    RIGHT = "right"
    LEFT = "left"

    @property
    def other(self) -> Side:
        """The other leg."""
        return Side.LEFT if self is Side.RIGHT else Side.RIGHT

    @property
    def row(self) -> int:
        """This side's row in arrays ordered (right, left): 0 or 1."""
        return 0 if self is Side.RIGHT else 1

    @property
    def ankle_joint(self) -> FullJoint:
        """The ankle's joint (its torque's row)."""
        return FullJoint.RIGHT_ANKLE if self is Side.RIGHT else FullJoint.LEFT_ANKLE


#: Both sides in array order.
SIDES: tuple[Side, Side] = (Side.RIGHT, Side.LEFT)

#: The six leg coordinates, right hip to left ankle (q[3:9]).
LEG_COORDINATES = slice(int(FullCoordinate.RIGHT_HIP), int(FullCoordinate.LEFT_ANKLE) + 1)


class Phase(StrEnum):
    """A support phase: which feet carry the body. The order is the recorded code
    (:attr:`code`, ``WalkRecord.phase``)."""

    FLIGHT = "flight"
    RIGHT_SUPPORT = "right_support"
    LEFT_SUPPORT = "left_support"
    DOUBLE_SUPPORT = "double_support"

    @property
    def code(self) -> int:
        """The phase's recorded code, its place in the definition order."""
        return _PHASE_CODES[self]

    @classmethod
    def single(cls, stance: Side) -> Phase:
        """Single support on ``stance``."""
        return cls.RIGHT_SUPPORT if stance is Side.RIGHT else cls.LEFT_SUPPORT


_PHASE_CODES = {phase: code for code, phase in enumerate(Phase)}


class Configuration(StrEnum):
    """A support configuration of the walk's controller (§2.2.4): single support on one foot,
    or double support with the foot that struck last leading."""

    RIGHT_SUPPORT = "right_support"
    LEFT_SUPPORT = "left_support"
    DOUBLE_RIGHT_LEADING = "double_right_leading"
    DOUBLE_LEFT_LEADING = "double_left_leading"

    @classmethod
    def single(cls, stance: Side) -> Configuration:
        """Single support on ``stance``."""
        return cls.RIGHT_SUPPORT if stance is Side.RIGHT else cls.LEFT_SUPPORT

    @classmethod
    def double(cls, leading: Side) -> Configuration:
        """Double support with ``leading`` in front."""
        return cls.DOUBLE_RIGHT_LEADING if leading is Side.RIGHT else cls.DOUBLE_LEFT_LEADING

    @classmethod
    def of(cls, phase: str, leading: str) -> Configuration:
        """The configuration of a support ``phase`` (a :class:`Phase` value) with ``leading`` the
        leading foot in double support."""
        if phase == Phase.DOUBLE_SUPPORT:
            return cls.double(Side(leading))
        return cls(phase)

    @property
    def is_double(self) -> bool:
        return self is Configuration.DOUBLE_RIGHT_LEADING or self is Configuration.DOUBLE_LEFT_LEADING

    @property
    def stance(self) -> Side:
        """The foot that stands flat: single support's stance foot, double support's leading one."""
        right = self is Configuration.RIGHT_SUPPORT or self is Configuration.DOUBLE_RIGHT_LEADING
        return Side.RIGHT if right else Side.LEFT

    @property
    def phase(self) -> Phase:
        """The support phase (double support whichever foot leads)."""
        return Phase.DOUBLE_SUPPORT if self.is_double else Phase.single(self.stance)
