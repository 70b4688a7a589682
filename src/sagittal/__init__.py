"""sagittal: planar bipedal walking robots, after Kljuno & Williams (2010), derived and checked."""

from sagittal import (
    _numba_cache,  # noqa: F401  (first: before any compiled function is defined)
    presets,
)
from sagittal.errors import ContactError, ParameterError, SagittalError
from sagittal.model import FullModel, ReducedModel
from sagittal.params import BodyParameters, load_params, save_params

__all__ = [
    "BodyParameters",
    "ContactError",
    "FullModel",
    "ParameterError",
    "ReducedModel",
    "SagittalError",
    "load_params",
    "presets",
    "save_params",
]
__version__ = "0.1.0"
