"""The generated kernel modules, for compiled code that calls them directly.

``full`` and ``reduced`` are the committed numba modules of :mod:`sagittal.model._generated`
(:mod:`sagittal.model.codegen`): functions of ``(q, [v|a|tau], p)`` with p a model's
:attr:`~sagittal.model.planar.PlanarModel.parameter_vector`, and the models' constants (``NQ``,
``NU``, ``SEGMENT_ANGLE_MAP``, ``TORQUE_DISTRIBUTION``, the point names). A numba function reads
them as globals at compile time; Python code holding a model reads the same module as
:attr:`~sagittal.model.planar.PlanarModel.kernels`.
"""

from sagittal.model._generated import full, reduced

__all__ = ["full", "reduced"]
