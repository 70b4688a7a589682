"""``sagittal sweep`` on bad input: one line, exit status 2, before any walk and before any folder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from sagittal.cli import main
from sagittal.files import atomic_directory, open_study_folder

BAD_AXIS = "[base]\ncycles = 1\n[axes]\npush_Ns = [1.0, 2.0]\n"
BAD_VALUE = "[axes]\npush_N_s = [1.0, 2000.0]\n"


def _one_line(result: subprocess.CompletedProcess[str], *parts: str) -> str:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert all(p in lines[0] for p in parts), lines[0]
    return lines[0]


def _sweep(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sagittal.cli", "sweep", *args], capture_output=True,
                          text=True, check=False, cwd=cwd)


@pytest.mark.parametrize(("text", "parts"), [
    (BAD_AXIS, ("study.toml: axes.push_Ns = [1.0, 2.0]: expected a WalkConfig field",)),
    (BAD_VALUE, ("study.toml: axes.push_N_s = 2000.0: expected a number in [-1000, 1000]", "point 2 of 2")),
    ("[axes\n", ("study.toml: not valid TOML",)),
])
def test_a_bad_study_is_one_line_and_nothing_is_made(tmp_path: Path, text: str,
                                                     parts: tuple[str, ...]) -> None:
    study = tmp_path / "study.toml"
    study.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    line = _one_line(_sweep(str(study), "-o", str(out)), *parts)
    assert line.startswith("sagittal sweep: error: ")
    assert not out.exists()


def test_no_walk_runs_for_a_bad_point(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    import sagittal.study.sweep as sweep

    def no_walk(*args: object, **kwargs: object) -> None:
        raise AssertionError("a walk ran")

    monkeypatch.setattr(sweep, "run_study", no_walk)
    study = tmp_path / "s.toml"
    study.write_text("[axes]\npush_N_s = [1.0, 2.0]\nsensor_delay_ms = [0.0, 500.0]\n", encoding="utf-8")
    assert main(["sweep", str(study), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "axes.sensor_delay_ms = 500.0" in err and "point 2 of 4" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("args", "parts"), [
    ([], ("give one study: a STUDY.toml file or --example NAME",)),
    (["x.toml", "--example", "push"], ("give one study",)),
    (["--example", "nope"], ("--example: invalid choice: 'nope'",)),
    (["--example", "push", "--workers", "0"], ("--workers 0: expected an integer in 1 … 1024",)),
    (["--example", "push", "--workers", "2", "--scheduler", "tcp://x:1"], ("not allowed with argument",)),
    (["/no/such/study.toml"], ("/no/such/study.toml: not found",)),
])
def test_bad_arguments_are_one_line(tmp_path: Path, args: list[str], parts: tuple[str, ...]) -> None:
    _one_line(_sweep(*args, "-o", str(tmp_path / "out")), *parts)
    assert not (tmp_path / "out").exists()


def test_a_run_folder_or_a_users_folder_is_not_a_study_folder(tmp_path: Path) -> None:
    with atomic_directory(tmp_path / "walk"):
        pass
    _one_line(_sweep("--example", "push", "-o", str(tmp_path / "walk")), "is a sagittal run folder")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("mine")
    _one_line(_sweep("--example", "push", "-o", str(tmp_path / "mine")), "is not a sagittal study folder")


def test_sagittal_walk_refuses_a_study_folder(tmp_path: Path) -> None:
    folder = open_study_folder(tmp_path / "study", {"study.toml": "[axes]\nseed = [1]\n"})
    result = subprocess.run([sys.executable, "-m", "sagittal.cli", "walk", "--cycles", "1", "-o",
                             str(folder)], capture_output=True, text=True, check=False)
    _one_line(result, "is a sagittal study folder")
    assert sorted(p.name for p in folder.iterdir()) == [".sagittal-study", "study.toml"]
