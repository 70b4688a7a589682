"""A study folder is recognisable, appended to and resumed, and never confused with a run folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from sagittal.errors import OutputError
from sagittal.files import (
    RUN_MARKER,
    STUDY_MARKER,
    atomic_directory,
    check_output_folder,
    check_study_folder,
    open_study_folder,
)


def test_a_new_study_folder_is_made_whole_with_its_marker(tmp_path: Path) -> None:
    target = tmp_path / "deep" / "study"
    assert open_study_folder(target, {"study.toml": "[axes]\n"}) == target
    assert sorted(p.name for p in target.iterdir()) == [STUDY_MARKER, "study.toml"]
    assert [p.name for p in (tmp_path / "deep").iterdir()] == ["study"]  # no partial sibling left


def test_an_existing_study_folder_is_returned_as_it_is(tmp_path: Path) -> None:
    target = open_study_folder(tmp_path / "s", {"study.toml": "first"})
    (target / "results").mkdir()
    (target / "results" / "part-1.parquet").write_bytes(b"rows")
    assert open_study_folder(target, {"study.toml": "second"}) == target
    assert (target / "study.toml").read_text() == "first"
    assert (target / "results" / "part-1.parquet").read_bytes() == b"rows"


def test_an_empty_folder_becomes_a_study_folder(tmp_path: Path) -> None:
    (tmp_path / "e").mkdir()
    open_study_folder(tmp_path / "e", {"study.toml": "x"})
    assert (tmp_path / "e" / STUDY_MARKER).is_file() and (tmp_path / "e" / "study.toml").read_text() == "x"


def test_a_run_folder_a_users_folder_and_a_file_are_refused(tmp_path: Path) -> None:
    with atomic_directory(tmp_path / "run"):
        pass
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.tex").write_text("precious")
    (tmp_path / "file").write_text("x")
    for name, problem in (("run", "is a sagittal run folder"), ("mine", "is not a sagittal study folder"),
                          ("file", "is a file")):
        with pytest.raises(OutputError, match=problem):
            check_study_folder(tmp_path / name)
    assert (tmp_path / "mine" / "thesis.tex").read_text() == "precious"
    assert (tmp_path / "run" / RUN_MARKER).is_file()


def test_a_run_command_does_not_replace_a_study_folder(tmp_path: Path) -> None:
    target = open_study_folder(tmp_path / "s", {"study.toml": "x"})
    with pytest.raises(OutputError, match="is a sagittal study folder"):
        check_output_folder(target)
    with pytest.raises(OutputError, match="is a sagittal study folder"), atomic_directory(target):
        pass
    assert (target / "study.toml").read_text() == "x"


def test_the_current_folder_is_refused(tmp_path: Path) -> None:
    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(OutputError, match="is the current folder"):
            check_study_folder(".")
    finally:
        os.chdir(here)
