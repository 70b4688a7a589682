"""Exceptions raised by sagittal. Each names what was wrong, where, and what was expected."""

from __future__ import annotations

__all__ = ["ClusterError", "ContactError", "DataFileError", "OutputError", "ParameterError", "SagittalError",
           "shown"]

#: An error line quotes at most this many characters of a bad value.
SHOWN_CHARACTERS = 80


def shown(value: object, limit: int = SHOWN_CHARACTERS) -> str:
    """``repr(value)``, cut to ``limit`` characters (with "…") so that an error stays one line."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 1] + "…"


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
        super().__init__(f"{where}{field} = {shown(value)}: expected {expected}")

    def within(self, prefix: str | None = None, source: str | None = None) -> ParameterError:
        """The same error with the field path prefixed and/or the source file named."""
        field = f"{prefix}.{self.field}" if prefix else self.field
        return ParameterError(field, self.value, self.expected, source or self.source)


class ContactError(SagittalError, RuntimeError):
    """A contact problem with no physically admissible solution (e.g. no force in the cone)."""


class DataFileError(SagittalError, ValueError):
    """A data file (gait angles, force plate) that cannot be used as it is.

    Parameters
    ----------
    path : str
        The file.
    problem : str
        What is wrong and what was expected, e.g. ``"time is not increasing (0.52 after 0.53)"``.
    column : str, optional
        The column concerned.
    row : int, optional
        The 1-based data row concerned (the first row after the header is 1).
    """

    def __init__(self, path: str, problem: str, column: str | None = None, row: int | None = None):
        self.path = path
        self.problem = problem
        self.column = column
        self.row = row
        where = "".join([f", column {column!r}" if column is not None else "",
                         f", row {row}" if row is not None else ""])
        super().__init__(f"{path}{where}: {problem}")


class OutputError(SagittalError, OSError):
    """An output path that cannot be written, or must not be: it would replace what is not ours.

    Parameters
    ----------
    path : str
        The output path as given.
    problem : str
        What is wrong and what to do, e.g. ``"is a file, not a folder; ..."``.
    """

    def __init__(self, path: str, problem: str):
        self.path = path
        self.problem = problem
        SagittalError.__init__(self, f"{path}: {problem}")

    def __str__(self) -> str:
        return f"{self.path}: {self.problem}"


class ClusterError(SagittalError, RuntimeError):
    """A compute cluster that cannot be reached or used (``sagittal sweep --scheduler``), or that
    lost the work it was given."""
