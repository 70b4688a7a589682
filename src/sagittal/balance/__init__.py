"""Balance criteria on the planar models: the zero moment point (eqs. 18-19), the support polygon
and its margin, and Goswami's foot-rotation indicator."""

from sagittal.balance.zmp import (
    InertialWrenches,
    SupportPolygon,
    ZeroMomentPoint,
    foot_rotation_indicator,
    segment_inertial_wrenches,
    support_polygon,
    zero_moment_point,
    zmp_margin,
)

__all__ = [
    "InertialWrenches",
    "SupportPolygon",
    "ZeroMomentPoint",
    "foot_rotation_indicator",
    "segment_inertial_wrenches",
    "support_polygon",
    "zero_moment_point",
    "zmp_margin",
]
