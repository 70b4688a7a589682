"""Load body parameters from TOML and save them to TOML.

The file mirrors :class:`~sagittal.params.body.BodyParameters`: one table per segment
(``[trunk]``, ``[right_leg.thigh]``, ``[right_leg.foot]``, ``[right_leg.foot.sole]`` with a
``kind`` of ``"two_arcs"`` or ``"ellipse"``, ...) and ``[friction]``. Every key is required and
no other key is accepted, so a typo cannot silently fall back to a default.
"""

from __future__ import annotations

import os
import tomllib
import types
import typing
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import tomli_w

from sagittal.errors import ParameterError
from sagittal.files import write_atomic
from sagittal.params.body import BodyParameters, EllipseSole, TwoArcSole

__all__ = ["body_from_dict", "body_to_dict", "load_params", "save_params"]

_SOLES: dict[str, type] = {TwoArcSole.kind: TwoArcSole, EllipseSole.kind: EllipseSole}


def body_to_dict(body: BodyParameters) -> dict[str, Any]:
    """Nested plain dictionary of a body, as written to TOML."""

    def convert(obj: Any) -> Any:
        if is_dataclass(obj) and not isinstance(obj, type):
            out = {f.name: convert(getattr(obj, f.name)) for f in fields(obj)}
            if isinstance(obj, TwoArcSole | EllipseSole):
                out = {"kind": obj.kind, **out}
            return out
        return obj

    result: dict[str, Any] = convert(body)
    return result


def _build(cls: type, data: Any, path: str) -> Any:
    if not isinstance(data, dict):
        raise ParameterError(path or "<file>", data, f"a table of {cls.__name__} fields")
    if cls in _SOLES.values():
        data = dict(data)
        kind = data.pop("kind", None)
        if kind not in _SOLES:
            raise ParameterError(f"{path}.kind", kind, f"one of {sorted(_SOLES)}")
        cls = _SOLES[kind]
    hints = typing.get_type_hints(cls)
    names = [f.name for f in fields(cls)]
    for key in data:
        if key not in names:
            raise ParameterError(_join(path, key), data[key],
                                 f"no such key; {cls.__name__} has {', '.join(names)}")
    kwargs = {}
    for name in names:
        if name not in data:
            raise ParameterError(_join(path, name), "<missing>", f"a value for {cls.__name__}.{name}")
        kind = hints[name]
        value = data[name]
        nested = _dataclass_of(kind)
        kwargs[name] = _build(nested, value, _join(path, name)) if nested else value
    try:
        return cls(**kwargs)
    except ParameterError as err:
        # Nested tables were built (and checked) above, so this error is about cls's own fields.
        raise err.within(path or None) from None


def _dataclass_of(kind: Any) -> type | None:
    """The dataclass a field holds (the first of a union of soles), or None for plain values."""
    if isinstance(kind, types.UnionType):
        kind = typing.get_args(kind)[0]
    return kind if isinstance(kind, type) and is_dataclass(kind) else None


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def body_from_dict(data: dict[str, Any], source: str | None = None) -> BodyParameters:
    """Build and validate a body from a nested dictionary (the TOML layout)."""
    try:
        body: BodyParameters = _build(BodyParameters, data, "")
    except ParameterError as err:
        raise err.within(source=source) from None
    return body


def load_params(path: str | os.PathLike[str]) -> BodyParameters:
    """Read body parameters from a TOML file.

    Raises
    ------
    ParameterError
        On a missing file, invalid TOML, a missing or unknown key or an invalid value; the
        message names the file, the field, the value and what was expected.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as err:
        raise ParameterError("file", p.name, f"a readable TOML file ({err.strerror})",
                             source=str(p)) from None
    except UnicodeDecodeError:
        raise ParameterError("file", p.name, "a TOML text file (this one is not UTF-8 text)",
                             source=str(p)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ParameterError("toml", p.name, f"valid TOML ({err})", source=str(p)) from None
    return body_from_dict(data, source=str(p))


def save_params(body: BodyParameters, path: str | os.PathLike[str]) -> Path:
    """Write body parameters to a TOML file atomically (write to a temporary file, then rename)."""
    return write_atomic(path, tomli_w.dumps(body_to_dict(body)))
