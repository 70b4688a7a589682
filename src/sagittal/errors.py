"""Exceptions raised by sagittal. Each names what was wrong, where, and what was expected."""

from __future__ import annotations

__all__ = ["ContactError", "ParameterError", "SagittalError"]


class SagittalError(Exception):
    """Base class of every error that sagittal raises on purpose."""


class ParameterError(SagittalError, ValueError):
    """An invalid body or model parameter.

    Parameters
    ----------
    field : str
        Dotted path of the offending field, e.g. ``"right_leg.thigh.mass_kg"``.
    value : object
        The value that was given.
    expected : str
        What would have been accepted, e.g. ``"a finite number > 0 (kg)"``.
    source : str, optional
        The file the value came from, if any.
    """

    def __init__(self, field: str, value: object, expected: str, source: str | None = None):
        self.field = field
        self.value = value
        self.expected = expected
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{field} = {value!r}: expected {expected}")

    def within(self, prefix: str | None = None, source: str | None = None) -> ParameterError:
        """The same error with the field path prefixed and/or the source file named."""
        field = f"{prefix}.{self.field}" if prefix else self.field
        return ParameterError(field, self.value, self.expected, source or self.source)


class ContactError(SagittalError, RuntimeError):
    """A contact problem with no physically admissible solution (e.g. no force in the cone)."""
