"""Body parameters: validated dataclasses, presets and TOML input/output."""

from sagittal.params import presets
from sagittal.params.body import (
    Arm,
    BodyParameters,
    EllipseSole,
    Foot,
    JointFriction,
    Leg,
    Segment,
    Sole,
    TwoArcSole,
)
from sagittal.params.io import body_from_dict, body_to_dict, load_params, save_params

__all__ = [
    "Arm",
    "BodyParameters",
    "EllipseSole",
    "Foot",
    "JointFriction",
    "Leg",
    "Segment",
    "Sole",
    "TwoArcSole",
    "body_from_dict",
    "body_to_dict",
    "load_params",
    "presets",
    "save_params",
]
