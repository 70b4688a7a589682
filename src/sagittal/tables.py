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
from sagittal.errors import DataFileError, shown

__all__ = ["check_plausible", "numeric_columns", "parse_number", "plausible_range", "read_csv"]

_MISSING = ("", "nan", "+nan", "-nan", "na", "n/a")

#: The largest magnitude a value may have, by the unit its column's name ends in: what a
#: walking human or robot can produce, with room to spare. A value past it is a unit mix-up or a
#: corrupt file, not a measurement. The longest suffix that matches decides. (Radians get 360:
#: degrees under a radian header are caught by the angle loaders' own unit check, which says so.)
_PLAUSIBLE_BY_SUFFIX = {
    "_deg": (360.0, "deg"), "_rad": (360.0, "rad"), "_rad_s": (1e3, "rad/s"),
    "_rad_s2": (1e5, "rad/s²"), "_m": (1e3, "m"), "_m_s": (1e2, "m/s"), "_m_s2": (1e4, "m/s²"),
    "_N": (1e5, "N"), "_Nm": (1e4, "N·m"), "_BW": (10.0, "body weights"), "_s": (1e5, "s"),
    "_kg": (1e4, "kg"), "_kg_m2": (1e3, "kg·m²"), "_J": (1e6, "J"), "_pct": (1e3, "%"),
    "_pct_HCR": (1e3, "%"), "_fraction": (1e3, ""),
}
#: Any other number: beyond this it is no measurement of a body (e.g. 1e300).
_PLAUSIBLE_DEFAULT = 1e9


def plausible_range(column: str) -> tuple[float, str]:
    """(largest magnitude, unit) a value of ``column`` may have, by its name's unit suffix
    (``hip_flexion_deg`` → 360 deg); :data:`_PLAUSIBLE_DEFAULT` for a name without one."""
    matches = [suffix for suffix in _PLAUSIBLE_BY_SUFFIX if column.endswith(suffix)]
    if not matches:
        return _PLAUSIBLE_DEFAULT, ""
    return _PLAUSIBLE_BY_SUFFIX[max(matches, key=len)]


def check_plausible(path: Path, value: float, column: str, row: int, limit: float | None = None,
                    unit: str | None = None) -> float:
    """``value`` if its magnitude is at most ``limit`` (default :func:`plausible_range` of the
    column), else a DataFileError naming file, column, row, value and the range expected."""
    default_limit, default_unit = plausible_range(column)
    limit = default_limit if limit is None else limit
    unit = default_unit if unit is None else unit
    if abs(value) > limit:
        raise DataFileError(str(path), f"{value:.6g} is not a plausible value: expected one within ±{limit:g}"
                            + (f" {unit}" if unit else ""), column=column, row=row)
    return value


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
    """One finite, plausible number from a table cell (:func:`check_plausible`); empty, NaN, text,
    infinity or an absurd magnitude is a DataFileError."""
    text = cell.strip()
    if text.lower() in _MISSING:
        raise DataFileError(str(path), f"missing or NaN value ({shown(cell)})", column=column, row=row)
    try:
        value = float(text)
    except ValueError:
        raise DataFileError(str(path), f"not a number: {shown(cell)}", column=column, row=row) from None
    if not math.isfinite(value):
        raise DataFileError(str(path), f"not a finite number: {shown(cell)}", column=column, row=row)
    return check_plausible(path, value, column, row)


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
