"""A study's settings: which walks a sweep runs, read strictly from TOML.

A study file has up to four tables::

    [study]                  # optional
    name = "push"            # the report's title (default: the file's name without .toml)
    description = "..."      # a line for the report
    mode = "grid"            # "grid" (default): every combination of the axes' values, the last
                             # axis fastest; "random": `samples` points drawn with `seed`
    samples = 100            # random mode: how many points
    seed = 0                 # random mode: the drawing's seed (a walk's noise seed is base.seed,
                             # or an axis)

    [base]                   # WalkConfig keys (sagittal walk's [walk] table), the same for every
    cycles = 3               # point; absent keys take their defaults

    [axes]                   # each a WalkConfig field not in [base]; at least one
    controller = ["scheduled", "pid"]                 # a list of values (random mode: one drawn)
    push_N_s = { range = [-6.0, 6.0], count = 5 }      # grid: count values evenly from lo to hi
    mass_mismatch = { range = [-0.2, 0.2] }            # random: drawn uniformly in [lo, hi]

    [maps]                   # optional: what the robustness maps show (sagittal.study.maps)
    survival = ["push_time_s", "push_N_s"]  # x and y of the survive/fall map (default: the
                                            # first two numeric axes; one name: a strip)
    rms = ["mass_mismatch", "sensor_delay_ms"]  # x and y of the tracking-error map (default:
                                                # survival's)
    by = "controller"        # maps side by side, one per value of this axis (default:
                             # "controller" when it is an axis; "" for none)

Every key is known, every axis a :class:`~sagittal.sim.walk_setup.WalkConfig` field, and every
point a valid WalkConfig: :func:`load_study` makes and checks them all before any walk runs, and
a bad one is a :class:`~sagittal.errors.ParameterError` naming the file, the field, the value
and what was expected. Each point's id is a hash of its resolved settings
(:func:`point_id`), so a re-run (of the same study, or of one grown by values or samples)
knows the walks already done: random points are drawn one after the other, so the first n of
a larger ``samples`` are the n of the smaller.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import tomllib
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sagittal.errors import DataFileError, ParameterError, shown
from sagittal.sim.walk_setup import WalkConfig

__all__ = ["MAX_POINTS", "MODES", "WALK_FIELDS", "WALK_INPUTS", "Axis", "MapSpec", "Study", "StudyPoint",
           "load_study", "point_id", "study_from_text"]

#: The ways a study's points are made from its axes.
MODES = ("grid", "random")
#: The largest study (points) accepted: more is a typing error more often than a plan.
MAX_POINTS = 100_000
_NUMERIC = (int, float)
_KINDS = (str, int, float, bool)


def _inputs(hint: Any) -> tuple[type, ...]:
    """The types a WalkConfig field's annotation accepts (a union's members: ``float | str`` for a
    setting that may be ``"auto"``)."""
    members = typing.get_args(hint) or (hint,)
    assert all(m in _KINDS for m in members), f"a WalkConfig field of type {hint}: not a study's"
    return tuple(members)


#: WalkConfig's fields and the types each accepts as given (str, int, float, bool, or a union of
#: them for an ``"auto"`` setting), in its order.
WALK_INPUTS: dict[str, tuple[type, ...]] = {name: _inputs(hint)
                                            for name, hint in typing.get_type_hints(WalkConfig).items()}
#: Each field's type once the configuration is made (its ``"auto"`` resolved): its annotation's, or
#: for a union the type of its resolved default. The table's columns have these types.
WALK_FIELDS: dict[str, type] = {n: k[0] if len(k) == 1 else type(getattr(WalkConfig(), n))
                                for n, k in WALK_INPUTS.items()}
_TABLES: dict[str, set[str] | None] = {"study": {"name", "description", "mode", "samples", "seed"},
                                        "base": None, "axes": None, "maps": {"survival", "rms", "by"}}
_KIND_TEXT = {float: "a finite number", int: "an integer", bool: "true or false", str: "a string"}


def point_id(settings: Mapping[str, Any]) -> str:
    """A point's stable id: 16 hex digits of the SHA-256 of its settings as canonical JSON.

    Parameters
    ----------
    settings : mapping
        A resolved WalkConfig as a dict (``dataclasses.asdict``).
    """
    text = json.dumps(dict(settings), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@dataclass(frozen=True)
class Axis:
    """One axis of a study.

    Attributes
    ----------
    name : str
        The WalkConfig field it varies.
    values : tuple, optional
        A list axis's values (in the field's type).
    range : tuple of two numbers, optional
        A range axis's (lo, hi), in the field's unit.
    count : int, optional
        Grid mode: how many values a range axis takes, evenly from lo to hi.
    """

    name: str
    values: tuple[Any, ...] | None = None
    range: tuple[float, float] | None = None
    count: int | None = None

    @property
    def kind(self) -> type:
        """The field's type (str, int, float or bool)."""
        return WALK_FIELDS[self.name]

    def grid_values(self) -> tuple[Any, ...]:
        """The axis's values in grid mode."""
        if self.values is not None:
            return self.values
        assert self.range is not None and self.count is not None
        points = np.linspace(self.range[0], self.range[1], self.count)
        if self.kind is int:
            return tuple(round(float(x)) for x in points)
        return tuple(float(x) for x in points)

    def draw(self, rng: np.random.Generator) -> Any:
        """One random-mode value: one of the values, or uniform over the range (ints inclusive)."""
        if self.values is not None:
            return self.values[int(rng.integers(len(self.values)))]
        assert self.range is not None
        lo, hi = self.range
        if self.kind is int:
            return int(rng.integers(int(lo), int(hi), endpoint=True))
        return float(rng.uniform(lo, hi))


@dataclass(frozen=True)
class StudyPoint:
    """One walk of a study.

    Attributes
    ----------
    index : int
        Its place in the study (0-based; grid order, or the order drawn).
    point_id : str
        :func:`point_id` of ``settings``.
    settings : dict
        The resolved WalkConfig as a dict (every field).
    axes : dict
        The axes' values at this point.
    """

    index: int
    point_id: str
    settings: dict[str, Any]
    axes: dict[str, Any]

    @property
    def config(self) -> WalkConfig:
        """The point's walk."""
        return WalkConfig(**self.settings)

    def describe(self) -> str:
        """``name = value, ...`` of its axes."""
        return ", ".join(f"{k} = {shown(v, 40)}" for k, v in self.axes.items())


@dataclass(frozen=True)
class MapSpec:
    """What the robustness maps show (module docstring, ``[maps]``).

    Attributes
    ----------
    survival, rms : tuple of str
        The axes across (x) and up (y) of each map; one name draws a strip; empty: no map.
    by : str
        The axis whose values are drawn side by side, or "" for none.
    """

    survival: tuple[str, ...]
    rms: tuple[str, ...]
    by: str


@dataclass(frozen=True)
class Study:
    """A study (module docstring), its points made and checked.

    Attributes
    ----------
    name, description : str
    mode : str
        One of :data:`MODES`.
    samples : int
        Random mode: the points drawn (0 in grid mode).
    seed : int
        Random mode: the drawing's seed.
    base : dict
        The fixed WalkConfig keys as given (values in their field's type).
    axes : tuple of Axis
    maps : MapSpec
    points : tuple of StudyPoint
        The walks, each once (a point drawn or listed again is run once: ``duplicates``).
    duplicates : int
        Points of the grid or the drawing that equalled an earlier one.
    source : str
        The file it was read from (or a label).
    text : str
        The file's text, copied into the study folder.
    """

    name: str
    description: str
    mode: str
    samples: int
    seed: int
    base: dict[str, Any]
    axes: tuple[Axis, ...]
    maps: MapSpec
    points: tuple[StudyPoint, ...]
    duplicates: int
    source: str
    text: str

    def axis(self, name: str) -> Axis:
        """The axis varying ``name``."""
        return next(a for a in self.axes if a.name == name)


def load_study(path: str | os.PathLike[str]) -> Study:
    """Read and check a study file (module docstring); every point is made and checked.

    Raises
    ------
    DataFileError
        The file is missing, not UTF-8 text or not TOML.
    ParameterError
        An unknown table or key, a bad value, an axis that is not a WalkConfig field, or a point
        that is not a valid WalkConfig; the message names the file and the field.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataFileError(str(path), "not found") from None
    except IsADirectoryError:
        raise DataFileError(str(path), "is a folder, not a study file") from None
    except UnicodeDecodeError:
        raise DataFileError(str(path), "not a TOML file (not UTF-8 text)") from None
    return study_from_text(text, str(path), default_name=path.stem)


def study_from_text(text: str, source: str, default_name: str = "study") -> Study:
    """:func:`load_study` of a study file's ``text``; ``source`` names it in errors.

    Raises
    ------
    DataFileError, ParameterError
        As :func:`load_study`.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(source, f"not valid TOML ({exc})") from None
    try:
        return _study(data, text, source, default_name)
    except ParameterError as err:
        raise err.within(source=source) from None


def _study(data: dict[str, Any], text: str, source: str, default_name: str) -> Study:
    """The study of a parsed file (errors without the file: the caller adds it)."""
    _check_tables(data)
    head = data.get("study", {})
    name = _string(head, "name", default_name, "study")
    description = _string(head, "description", "", "study")
    mode = head.get("mode", "grid")
    if mode not in MODES:
        raise ParameterError("study.mode", mode, f"one of {', '.join(map(repr, MODES))}")
    samples, seed = _sampling(head, mode)
    base = _base(data.get("base", {}))
    axes = _axes(data.get("axes"), base, mode)
    maps = _maps(data.get("maps", {}), axes)
    points, duplicates = _points(base, axes, mode, samples, seed)
    return Study(name, description, mode, samples, seed, base, axes, maps, points, duplicates, source, text)


def _check_tables(data: dict[str, Any]) -> None:
    """Only the known tables, each a table, with only its known keys."""
    for table, value in data.items():
        if table not in _TABLES:
            raise ParameterError(table, value, f"no such table; the tables are {', '.join(_TABLES)}")
        if not isinstance(value, dict):
            raise ParameterError(table, value, f"a [{table}] table")
        keys = _TABLES[table]
        if keys is None:
            continue
        for key in value:
            if key not in keys:
                raise ParameterError(f"{table}.{key}", value[key],
                                     f"no such key; the keys of [{table}] are {', '.join(sorted(keys))}")
    if "axes" not in data:
        raise ParameterError("axes", "<missing>", "an [axes] table with at least one axis")


def _string(table: dict[str, Any], key: str, default: str, where: str) -> str:
    value = table.get(key, default)
    if not isinstance(value, str) or (key == "name" and not value.strip()):
        raise ParameterError(f"{where}.{key}", value, "a non-empty string" if key == "name" else "a string")
    return value


def _integer(value: Any, field: str, lo: int, hi: int) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
        raise ParameterError(field, value, f"an integer in {lo} … {hi}")
    return value


def _sampling(head: dict[str, Any], mode: str) -> tuple[int, int]:
    """``samples`` and ``seed``: needed in random mode, refused in grid mode."""
    if mode == "grid":
        for key in ("samples", "seed"):
            if key in head:
                raise ParameterError(f"study.{key}", head[key], "no value in grid mode (it draws nothing; "
                                     "mode = 'random' draws `samples` points)")
        return 0, 0
    if "samples" not in head:
        raise ParameterError("study.samples", "<missing>", "the number of points to draw in random mode")
    return (_integer(head["samples"], "study.samples", 1, MAX_POINTS),
            _integer(head.get("seed", 0), "study.seed", 0, 2**63 - 1))


def _typed(value: Any, name: str, field: str, kinds: tuple[type, ...] | None = None) -> Any:
    """``value`` in a type WalkConfig field ``name`` accepts (``kinds``, default all it accepts;
    an integer for a float becomes a float); ``field`` names it in the error."""
    for kind in kinds or WALK_INPUTS[name]:
        if {float: isinstance(value, _NUMERIC) and not isinstance(value, bool) and math.isfinite(value),
                int: isinstance(value, int) and not isinstance(value, bool),
                bool: isinstance(value, bool), str: isinstance(value, str)}[kind]:
            return float(value) if kind is float else value
    expected = " or ".join(_KIND_TEXT[k] for k in kinds or WALK_INPUTS[name])
    raise ParameterError(field, value, f"{expected} (the type of WalkConfig.{name})")


def _field(name: str, value: Any, table: str) -> None:
    if name not in WALK_FIELDS:
        raise ParameterError(f"{table}.{name}", value,
                             f"a WalkConfig field; the fields are {', '.join(WALK_FIELDS)}")


def _base(table: dict[str, Any]) -> dict[str, Any]:
    """The fixed keys, each a WalkConfig field, in its type."""
    base = {}
    for name, value in table.items():
        _field(name, value, "base")
        base[name] = _typed(value, name, f"base.{name}")
    return base


def _axes(table: dict[str, Any] | None, base: dict[str, Any], mode: str) -> tuple[Axis, ...]:
    """The axes, in the file's order, each checked (module docstring)."""
    if not table:
        raise ParameterError("axes", table, "at least one axis (a WalkConfig field with its values)")
    axes = []
    for name, spec in table.items():
        _field(name, spec, "axes")
        if name in base:
            raise ParameterError(f"axes.{name}", spec, f"a field not also in [base] (base.{name} = "
                                 f"{shown(base[name])})")
        axes.append(_list_axis(name, spec) if isinstance(spec, list) else _range_axis(name, spec, mode))
    return tuple(axes)


def _list_axis(name: str, spec: list[Any]) -> Axis:
    field = f"axes.{name}"
    if not spec:
        raise ParameterError(field, spec, "a non-empty list of values")
    values = tuple(_typed(v, name, f"{field}[{k}]") for k, v in enumerate(spec))
    for k, v in enumerate(values):
        if v in values[:k]:
            raise ParameterError(f"{field}[{k}]", v, "a value not already on the axis")
    return Axis(name, values=values)


def _range_axis(name: str, spec: Any, mode: str) -> Axis:
    field = f"axes.{name}"
    numbers = tuple(k for k in WALK_INPUTS[name] if k in _NUMERIC)
    counted = mode == "grid"
    expected = ("a list of values, or { range = [lo, hi], count = n }" if counted
                else "a list of values, or { range = [lo, hi] }")
    keys = {"range", "count"} if counted else {"range"}
    if not isinstance(spec, dict) or set(spec) != keys:
        hint = "" if counted or not isinstance(spec, dict) or "count" not in spec else \
            " (random mode draws study.samples points; a range takes no count)"
        raise ParameterError(field, spec, expected + hint)
    if not numbers or WALK_FIELDS[name] not in _NUMERIC:
        raise ParameterError(field, spec, f"a list of values (WalkConfig.{name} is not a number)")
    bounds = spec["range"]
    if not (isinstance(bounds, list) and len(bounds) == 2):
        raise ParameterError(f"{field}.range", bounds, "[lo, hi]")
    lo, hi = (_typed(b, name, f"{field}.range", numbers) for b in bounds)
    if not lo < hi:
        raise ParameterError(f"{field}.range", bounds, "[lo, hi] with lo < hi")
    count = _integer(spec["count"], f"{field}.count", 2, MAX_POINTS) if counted else None
    axis = Axis(name, range=(lo, hi), count=count)
    if counted and len(set(axis.grid_values())) < len(axis.grid_values()):
        raise ParameterError(f"{field}.count", count,
                             f"at most {int(hi - lo) + 1} (the integers in {lo} … {hi})")
    return axis


def _maps(table: dict[str, Any], axes: tuple[Axis, ...]) -> MapSpec:
    """The maps' axes (module docstring, ``[maps]``), checked against the study's."""
    names = [a.name for a in axes]
    by = table.get("by", "controller" if "controller" in names else "")
    listed = [a.name for a in axes if a.values is not None]
    if not isinstance(by, str) or (by and by not in listed):
        raise ParameterError("maps.by", by, f"an axis of the study given as a list ({', '.join(listed)}) "
                             "or \"\" for none")
    numeric = [a.name for a in axes if a.kind in _NUMERIC and a.name != by]
    survival = _map_axes(table, "survival", tuple(numeric[:2]), names, by)
    rms = _map_axes(table, "rms", survival, names, by)
    return MapSpec(survival, rms, by)


def _map_axes(table: dict[str, Any], key: str, default: tuple[str, ...], names: list[str],
              by: str) -> tuple[str, ...]:
    if key not in table:
        return default
    value = table[key]
    field = f"maps.{key}"
    if not (isinstance(value, list) and 1 <= len(value) <= 2 and len(set(map(str, value))) == len(value)):
        raise ParameterError(field, value, "a list of one or two different axes: [x] or [x, y]")
    for name in value:
        if name not in names or name == by or WALK_FIELDS[name] not in _NUMERIC:
            raise ParameterError(field, value, f"numeric axes of the study other than maps.by "
                                 f"({by or 'none'}); the axes are {', '.join(names)}")
    return tuple(value)


def _points(base: dict[str, Any], axes: tuple[Axis, ...], mode: str, samples: int,
            seed: int) -> tuple[tuple[StudyPoint, ...], int]:
    """Every point, made a WalkConfig and checked, each once; and how many repeated one."""
    names = [a.name for a in axes]
    if mode == "grid":
        grids = [a.grid_values() for a in axes]
        total = math.prod(len(g) for g in grids)
        if total > MAX_POINTS:
            raise ParameterError("axes", f"{total} points", f"a grid of at most {MAX_POINTS} points")
        combos: Any = itertools.product(*grids)
    else:
        rng = np.random.default_rng(seed)
        total = samples
        combos = (tuple(a.draw(rng) for a in axes) for _ in range(samples))
    points: list[StudyPoint] = []
    seen: set[str] = set()
    for n, combo in enumerate(combos):
        values = dict(zip(names, combo, strict=True))
        settings = _settings(_walk(base, values, n, total), values, base)
        pid = point_id(settings)
        if pid not in seen:
            seen.add(pid)
            points.append(StudyPoint(len(points), pid, settings, values))
    return tuple(points), total - len(points)


def _settings(config: WalkConfig, values: dict[str, Any], base: dict[str, Any]) -> dict[str, Any]:
    """The made configuration as a dict, each value in its column's type (:data:`WALK_FIELDS`)."""
    settings = dataclasses.asdict(config)
    for name, value in settings.items():
        kind = WALK_FIELDS[name]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            settings[name] = float(value)
        elif not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            table = "axes" if name in values else "base" if name in base else "walk (default)"
            raise ParameterError(f"{table}.{name}", value, f"a value that resolves to {_KIND_TEXT[kind]} "
                                 "(the study's table has a column of that type for it)")
    return settings


def _walk(base: dict[str, Any], values: dict[str, Any], n: int, total: int) -> WalkConfig:
    """The point's WalkConfig; its error names the study field (axes.X or base.X) and the point."""
    try:
        return WalkConfig(**{**base, **values})
    except ParameterError as err:
        table = "axes" if err.field in values else "base" if err.field in base else "walk (default)"
        where = ", ".join(f"{k} = {shown(v, 40)}" for k, v in values.items())
        raise ParameterError(f"{table}.{err.field}", err.value,
                             f"{err.expected} (at point {n + 1} of {total}: {where})") from None
