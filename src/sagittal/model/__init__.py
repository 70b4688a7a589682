"""Machine-derived planar dynamics: the reduced 5-DOF and the full 13-DOF model."""

from sagittal.model.planar import FullModel, Kinematics, PlanarModel, ReducedModel

__all__ = ["FullModel", "Kinematics", "PlanarModel", "ReducedModel"]
