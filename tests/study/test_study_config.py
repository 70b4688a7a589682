"""A study's settings: points made from the axes, stable ids, and every bad setting one clear error."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pytest

from sagittal.errors import DataFileError, ParameterError
from sagittal.sim.walk_setup import WalkConfig
from sagittal.study import EXAMPLES, example_text
from sagittal.study.results import schema
from sagittal.study.study_config import (
    MAX_POINTS,
    WALK_FIELDS,
    WALK_INPUTS,
    load_study,
    point_id,
    study_from_text,
)

GRID = """
[base]
cycles = 2
[axes]
controller = ["scheduled", "pid"]
push_N_s = [-3, 0.5, 6]
push_time_s = { range = [1.0, 1.5], count = 3 }
"""


def test_a_grid_is_every_combination_the_last_axis_fastest() -> None:
    study = study_from_text(GRID, "grid.toml")
    times = np.linspace(1.0, 1.5, 3).tolist()
    expected = list(itertools.product(["scheduled", "pid"], [-3.0, 0.5, 6.0], times))
    assert [tuple(p.axes.values()) for p in study.points] == expected
    assert [p.index for p in study.points] == list(range(len(expected)))
    for p in study.points:
        config = WalkConfig(cycles=2, controller=p.axes["controller"], push_N_s=p.axes["push_N_s"],
                            push_time_s=p.axes["push_time_s"])
        assert p.settings == dataclasses.asdict(config)
        assert p.config == config
        assert isinstance(p.settings["push_N_s"], float)  # an integer in the file is the field's float
    assert len({p.point_id for p in study.points}) == len(expected)
    assert study.maps.by == "controller" and study.maps.survival == ("push_N_s", "push_time_s")


def test_a_points_id_is_the_hash_of_its_resolved_settings() -> None:
    study = study_from_text(GRID, "grid.toml")
    again = study_from_text(GRID.replace("[-3, 0.5, 6]", "[-3.0, 0.5, 6.0]"), "other.toml")
    assert [p.point_id for p in study.points] == [p.point_id for p in again.points]
    assert all(p.point_id == point_id(p.settings) for p in study.points)
    # "auto" resolved: naming the default gait changes nothing; another base setting changes every id
    named = study_from_text(GRID.replace("cycles = 2", 'cycles = 2\ngait = "heel_strike"'), "named.toml")
    assert [p.point_id for p in named.points] == [p.point_id for p in study.points]
    longer = study_from_text(GRID.replace("cycles = 2", "cycles = 3"), "longer.toml")
    assert not {p.point_id for p in longer.points} & {p.point_id for p in study.points}


RANDOM = """
[study]
mode = "random"
samples = {samples}
seed = {seed}
[axes]
push_N_s = {{ range = [-8.0, 10.0] }}
seed = {{ range = [0, 5] }}
controller = ["scheduled", "pid", "computed_torque"]
"""


def test_random_points_are_seeded_in_range_and_a_larger_study_keeps_the_first() -> None:
    study = study_from_text(RANDOM.format(samples=40, seed=3), "r.toml")
    assert len(study.points) + study.duplicates == 40
    values = [p.axes for p in study.points]
    assert all(-8.0 <= v["push_N_s"] <= 10.0 and isinstance(v["push_N_s"], float) for v in values)
    assert {v["seed"] for v in values} <= set(range(6)) and all(isinstance(v["seed"], int) for v in values)
    assert {v["controller"] for v in values} == {"scheduled", "pid", "computed_torque"}
    again = study_from_text(RANDOM.format(samples=40, seed=3), "r.toml")
    assert [p.point_id for p in again.points] == [p.point_id for p in study.points]
    fewer = study_from_text(RANDOM.format(samples=10, seed=3), "r.toml")
    assert [p.point_id for p in fewer.points] == [p.point_id for p in study.points[:10]]
    other = study_from_text(RANDOM.format(samples=10, seed=4), "r.toml")
    assert not {p.point_id for p in other.points} & {p.point_id for p in fewer.points}


def test_a_repeated_point_is_walked_once() -> None:
    text = '[study]\nmode = "random"\nsamples = 20\n[axes]\ncontroller = ["scheduled", "pid"]\n'
    study = study_from_text(text, "r.toml")
    assert len(study.points) == 2 and study.duplicates == 18


@pytest.mark.parametrize("name", EXAMPLES)
def test_the_examples_are_valid_studies(name: str) -> None:
    study = study_from_text(example_text(name), name, name)
    assert study.points and study.maps.survival


@pytest.mark.parametrize(("text", "field", "expected"), [
    ("[axes]\npush_N_s = [1.0]\n[sweep]\nx = 1\n", "sweep", "no such table"),
    ("[study]\nworkers = 2\n[axes]\npush_N_s = [1.0]\n", "study.workers", "no such key"),
    ("[base]\n", "axes", "an [axes] table"),
    ("[axes]\n", "axes", "at least one axis"),
    ("[axes]\npush_Ns = [1.0, 2.0]\n", "axes.push_Ns", "a WalkConfig field; the fields are preset"),
    ("[base]\npush_Ns = 1.0\n[axes]\nseed = [1]\n", "base.push_Ns", "a WalkConfig field"),
    ("[base]\nseed = 1\n[axes]\nseed = [1, 2]\n", "axes.seed", "not also in [base]"),
    ("[axes]\npush_N_s = []\n", "axes.push_N_s", "a non-empty list"),
    ("[axes]\npush_N_s = [1.0, 1]\n", "axes.push_N_s[1]", "not already on the axis"),
    ('[axes]\npush_N_s = [1.0, "2"]\n', "axes.push_N_s[1]", "a finite number"),
    ("[axes]\ncycles = [1, 2.5]\n", "axes.cycles[1]", "an integer"),
    ("[axes]\nimpacts = [1]\n", "axes.impacts[0]", "true or false"),
    ("[axes]\npush_N_s = { range = [1.0, 2.0] }\n", "axes.push_N_s", "count = n"),
    ('[study]\nmode = "random"\nsamples = 3\n[axes]\npush_N_s = { range = [1.0, 2.0], count = 3 }\n',
     "axes.push_N_s", "a range takes no count"),
    ('[axes]\ncontroller = { range = [1, 2], count = 2 }\n', "axes.controller", "is not a number"),
    ("[axes]\npush_N_s = { range = [2.0, 1.0], count = 3 }\n", "axes.push_N_s.range", "lo < hi"),
    ("[axes]\nseed = { range = [0, 2], count = 5 }\n", "axes.seed.count", "at most 3"),
    ('[study]\nmode = "sobol"\n[axes]\nseed = [1]\n', "study.mode", "'grid', 'random'"),
    ("[study]\nsamples = 5\n[axes]\nseed = [1]\n", "study.samples", "no value in grid mode"),
    ('[study]\nmode = "random"\n[axes]\nseed = [1]\n', "study.samples", "the number of points"),
    ('[study]\nmode = "random"\nsamples = 0\n[axes]\nseed = [1]\n', "study.samples", "an integer in 1"),
    ("[axes]\npush_N_s = [1.0, 2000.0]\n", "axes.push_N_s", "a number in [-1000, 1000] (at point 2 of 2"),
    ('[base]\nfoot = "flat"\n[axes]\nstance_design = ["reduced", "time_varying"]\n', "base.foot",
     "(at point 2 of 2: stance_design = 'time_varying')"),
    ('[axes]\nseed = [1, 2]\n[maps]\nsurvival = ["push_N_s"]\n', "maps.survival",
     "numeric axes of the study"),
    ('[axes]\ncontroller = ["pid"]\nseed = [1]\n[maps]\nsurvival = ["controller"]\n', "maps.survival",
     "numeric axes"),
    ('[axes]\nseed = [1, 2]\npush_N_s = [1.0]\n[maps]\nby = "seed"\nsurvival = ["seed"]\n',
     "maps.survival", "other than maps.by"),
    ("[axes]\nseed = { range = [0, 3], count = 2 }\n[maps]\nby = \"seed\"\n", "maps.by", "given as a list"),
    (f"[axes]\nseed = {{ range = [0, {MAX_POINTS}], count = {MAX_POINTS} }}\npush_N_s = [1.0, 2.0]\n", "axes",
     f"at most {MAX_POINTS} points"),
])
def test_a_bad_setting_is_one_error_naming_file_field_and_value(text: str, field: str, expected: str) -> None:
    with pytest.raises(ParameterError) as caught:
        study_from_text(text, "my_study.toml")
    message = str(caught.value)
    assert caught.value.field == field, message
    assert message.startswith(f"my_study.toml: {field} = ") and expected in message and "\n" not in message


def test_a_file_that_cannot_be_read_is_a_data_file_error(tmp_path: Path) -> None:
    with pytest.raises(DataFileError, match="not found"):
        load_study(tmp_path / "missing.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("[axes\n", encoding="utf-8")
    with pytest.raises(DataFileError, match=r"broken\.toml: not valid TOML"):
        load_study(broken)
    binary = tmp_path / "blob.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(DataFileError, match="not UTF-8"):
        load_study(binary)


def test_a_study_file_is_read_with_its_name(tmp_path: Path) -> None:
    path = tmp_path / "pushes.toml"
    path.write_text(GRID, encoding="utf-8")
    study = load_study(path)
    assert study.name == "pushes" and study.text == GRID and study.source == str(path)
    assert len(study.points) == 18


def test_an_auto_setting_is_a_point_by_what_it_resolves_to() -> None:
    unions = [n for n, kinds in WALK_INPUTS.items() if len(kinds) > 1]
    if not unions:
        pytest.skip("WalkConfig has no setting that may be 'auto'")
    name = unions[0]
    resolved = getattr(WalkConfig(), name)
    study = study_from_text(f'[axes]\n{name} = ["auto", {resolved!r}]\n', "auto.toml")
    assert len(study.points) == 1 and study.duplicates == 1
    assert type(study.points[0].settings[name]) is WALK_FIELDS[name] is type(resolved)
    schema_type = {f.name: f.type for f in schema()}[name]
    assert str(schema_type) == {float: "double", int: "int64", str: "string", bool: "bool"}[WALK_FIELDS[name]]
