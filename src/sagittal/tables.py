"""Reading numeric CSV tables with errors that name the file, the column and the row.

One reader for every data file the project loads (Winter's tables, users' joint angles), so
that a bad cell is reported the same way wherever it is.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sagittal.conventions import FloatArray
from sagittal.errors import DataFileError

__all__ = ["numeric_columns", "parse_number", "read_csv"]

_MISSING = ("", "nan", "+nan", "-nan", "na", "n/a")


def read_csv(path: Path, not_found_hint: str = "") -> tuple[list[str], list[list[str]], list[str]]:
    """(header, data rows, comment lines) of a comma-separated file; ``#`` lines are comments.

    Blank lines before the header and at the end are skipped. ``not_found_hint`` is appended to
    the "file not found" message (e.g. how to point at the data folder).
    """
    if not path.is_file():
        raise DataFileError(str(path), "file not found" + (f" ({not_found_hint})" if not_found_hint else ""))
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFileError(str(path), f"cannot be read as UTF-8 text ({exc})") from None
    comments: list[str] = []
    lines: list[str] = []
    for line in text.splitlines():
        if line.lstrip().startswith("#"):
            comments.append(line.lstrip()[1:].strip())
        elif line.strip() or lines:
            lines.append(line)
    while lines and not lines[-1].strip():
        lines.pop()
    rows = list(csv.reader(lines))
    if not rows:
        raise DataFileError(str(path), "no header line (the file is empty)")
    return [name.strip() for name in rows[0]], rows[1:], comments


def parse_number(path: Path, cell: str, column: str, row: int) -> float:
    """One finite number from a table cell; empty, NaN, text or infinity is a DataFileError."""
    text = cell.strip()
    if text.lower() in _MISSING:
        raise DataFileError(str(path), f"missing or NaN value ({cell!r})", column=column, row=row)
    try:
        value = float(text)
    except ValueError:
        raise DataFileError(str(path), f"not a number: {cell!r}", column=column, row=row) from None
    if not math.isfinite(value):
        raise DataFileError(str(path), f"not a finite number: {cell!r}", column=column, row=row)
    return value


def numeric_columns(path: Path, header: Sequence[str], rows: Sequence[Sequence[str]],
                    names: Sequence[str], exact_width: bool = True) -> dict[str, FloatArray]:
    """The named columns as float arrays; a missing column, a short row, text or NaN is an error.

    With ``exact_width`` every row must have as many fields as the header; otherwise at least as
    many.
    """
    index: dict[str, int] = {}
    for name in names:
        if name not in header:
            raise DataFileError(str(path), f"missing column (the header has: {', '.join(header)})",
                                column=name)
        index[name] = list(header).index(name)
    out: dict[str, FloatArray] = {name: np.empty(len(rows)) for name in names}
    for r, row in enumerate(rows, start=1):
        if len(row) < len(header) or (exact_width and len(row) != len(header)):
            raise DataFileError(str(path), f"has {len(row)} fields; the header has {len(header)}", row=r)
        for name, i in index.items():
            out[name][r - 1] = parse_number(path, row[i], name, r)
    return out
