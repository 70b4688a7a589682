"""The command line as a new user meets it: nothing of theirs is lost, bad destinations and bad
settings fail in the first second with one line, interrupts leave nothing half-written."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sagittal.files import RUN_MARKER

#: Commands that write a run folder, with options that keep them short.
FOLDER_COMMANDS = (["walk", "--cycles", "1"], ["reference"], ["msip"], ["torques", "--samples", "20"],
                   ["zmp", "--samples", "20"])


def _run(*args: str, cwd: Path | None = None, timeout: float = 600.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sagittal.cli", *args], capture_output=True, text=True,
                          check=False, cwd=cwd, timeout=timeout)


def _one_error_line(result: subprocess.CompletedProcess[str], *fragments: str) -> str:
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


# --- 1. never destroy what is not ours -----------------------------------------------------------
@pytest.mark.parametrize("command", FOLDER_COMMANDS, ids=lambda c: c[0])
def test_a_folder_holding_a_users_file_is_left_untouched(tmp_path: Path, command: list[str]) -> None:
    folder = tmp_path / "results"
    folder.mkdir()
    (folder / "thesis.tex").write_text("three years of work", encoding="utf-8")
    started = time.perf_counter()
    result = _run(*command, "-o", str(folder))
    _one_error_line(result, str(folder), "not a sagittal run folder")
    assert time.perf_counter() - started < 60.0  # refused before any work (the import is most of it)
    assert [p.name for p in folder.iterdir()] == ["thesis.tex"]
    assert (folder / "thesis.tex").read_text(encoding="utf-8") == "three years of work"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # no partial folder either


@pytest.mark.parametrize("command", FOLDER_COMMANDS, ids=lambda c: c[0])
def test_a_file_is_not_turned_into_a_folder(tmp_path: Path, command: list[str]) -> None:
    path = tmp_path / "notes.txt"
    path.write_text("mine", encoding="utf-8")
    _one_error_line(_run(*command, "-o", str(path)), "is a file, not a folder")
    assert path.read_text(encoding="utf-8") == "mine"


def test_a_run_folder_is_marked_and_replaced_whole(tmp_path: Path) -> None:
    out = tmp_path / "ref"
    assert _run("reference", "-o", str(out)).returncode == 0
    assert (out / RUN_MARKER).is_file()
    (out / "stale.png").write_bytes(b"from an older run")
    assert _run("reference", "-o", str(out)).returncode == 0
    assert not (out / "stale.png").exists() and (out / "fig09_joint_angles.png").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref"]


def test_an_empty_folder_is_used(tmp_path: Path) -> None:
    out = tmp_path / "empty"
    out.mkdir()
    assert _run("zmp", "--samples", "20", "-o", str(out)).returncode == 0
    assert (out / "zmp.csv").is_file() and (out / RUN_MARKER).is_file()


def test_single_file_commands_replace_a_file_but_not_a_folder(tmp_path: Path) -> None:
    target = tmp_path / "me.toml"
    target.write_text("old", encoding="utf-8")
    assert _run("params", "-o", str(target)).returncode == 0
    assert "[trunk]" in target.read_text(encoding="utf-8")
    folder = tmp_path / "models"
    folder.mkdir()
    (folder / "keep.xml").write_text("mine", encoding="utf-8")
    for command in (["params"], ["export", "urdf"]):
        _one_error_line(_run(*command, "-o", str(folder)), "is a folder, not a file")
    assert [p.name for p in folder.iterdir()] == ["keep.xml"]
    blocker = tmp_path / "plain"
    blocker.write_text("x", encoding="utf-8")
    _one_error_line(_run("export", "mjcf", "-o", str(blocker / "body.xml")), "is a file")


# --- 2. the destination is checked before the work -----------------------------------------------
@pytest.mark.parametrize("destination", [".", "..", "/proc/sagittal/out"])
def test_impossible_destinations_fail_at_once(tmp_path: Path, destination: str) -> None:
    (tmp_path / "data.csv").write_text("mine", encoding="utf-8")
    started = time.perf_counter()
    line = _one_error_line(_run("walk", "-o", destination, cwd=tmp_path), destination)
    assert time.perf_counter() - started < 60.0, line
    assert (tmp_path / "data.csv").read_text(encoding="utf-8") == "mine"


def test_a_killed_runs_partial_folder_is_cleaned_up_by_the_next(tmp_path: Path) -> None:
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    stale = tmp_path / f".zmp.{int(dead.stdout)}-abc123.partial"
    stale.mkdir()
    (stale / "zmp.csv").write_text("half", encoding="utf-8")
    live = tmp_path / f".zmp.{os.getpid()}-def456.partial"  # a run still going: left alone
    live.mkdir()
    assert _run("zmp", "--samples", "20", "-o", str(tmp_path / "zmp")).returncode == 0
    assert not stale.exists() and live.is_dir()


# --- 3. every input validated before any set-up --------------------------------------------------
def test_a_negative_seed_is_refused_before_the_walk(tmp_path: Path) -> None:
    _one_error_line(_run("walk", "--seed", "-1", "-o", str(tmp_path / "w")), "seed = -1")
    assert not (tmp_path / "w").exists()


def test_a_control_period_the_schedule_cannot_use_names_the_file_and_field(tmp_path: Path) -> None:
    config = tmp_path / "coarse.toml"
    config.write_text("[walk]\ndt_ms = 10.0\n", encoding="utf-8")
    started = time.perf_counter()
    _one_error_line(_run("walk", "--config", str(config), "-o", str(tmp_path / "w")), str(config),
                    "walk.dt_ms = 10.0", "at most about")
    assert time.perf_counter() - started < 60.0


def test_a_binary_params_file_is_one_line(tmp_path: Path) -> None:
    blob = tmp_path / "body.toml"
    blob.write_bytes(bytes(range(256)) * 4)
    _one_error_line(_run("check", "--params", str(blob)), str(blob), "not UTF-8")
    _one_error_line(_run("walk", "--config", str(blob), "-o", str(tmp_path / "w")), str(blob), "not UTF-8")


def _winter_copy(tmp_path: Path) -> Path:
    from sagittal.reference.gait import PACKAGED_WINTER_DIR

    folder = tmp_path / "winter"
    folder.mkdir()
    for p in PACKAGED_WINTER_DIR.iterdir():
        (folder / p.name).write_bytes(p.read_bytes())
    return folder


def _edit_cell(path: Path, column: str, data_row: int, value: str) -> None:
    lines = path.read_text(encoding="utf-8").splitlines()
    header_at = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    header = lines[header_at].split(",")
    cells = lines[header_at + data_row].split(",")
    cells[header.index(column)] = value
    lines[header_at + data_row] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


@pytest.mark.parametrize(("file", "column", "value", "command", "expected"), [
    ("winter2009_A4_joint_angles.csv", "knee_flexion_deg", "400", ["reference"], "±360 deg"),
    ("winter2009_A4_joint_angles.csv", "hip_flexion_deg", "1e300", ["reference"], "±360 deg"),
    ("winter2009_A5_grf_cop.csv", "grf_vertical_N", "-100", ["msip"], "body weights"),
    ("winter2009_A5_grf_cop.csv", "grf_vertical_N", "6000", ["msip"], "body weights"),
    ("winter2009_A5_grf_cop.csv", "grf_horizontal_N", "1e300", ["msip"], "±100000 N"),
])
def test_absurd_data_values_name_file_column_row_and_range(tmp_path: Path, file: str, column: str, value: str,
                                                           command: list[str], expected: str) -> None:
    folder = _winter_copy(tmp_path)
    _edit_cell(folder / file, column, 40, value)
    out = tmp_path / "out"
    _one_error_line(_run(*command, "--data", str(folder), "-o", str(out)), file, f"column '{column}'",
                    "row 40", expected)
    assert not out.exists()


def test_a_long_bad_value_is_quoted_short(tmp_path: Path) -> None:
    folder = _winter_copy(tmp_path)
    _edit_cell(folder / "winter2009_A4_joint_angles.csv", "knee_flexion_deg", 3, "x" * 5000)
    result = _run("reference", "--data", str(folder), "-o", str(tmp_path / "o"))
    line = _one_error_line(result, "not a number")
    assert line.count("x") < 100
    config = tmp_path / "c.toml"
    config.write_text(f'[walk]\ncontroller = "{"y" * 5000}"\n', encoding="utf-8")
    result = _run("walk", "--config", str(config), "-o", str(tmp_path / "w"))
    line = _one_error_line(result, "walk.controller")
    assert line.count("y") < 100


def test_argument_errors_are_one_line() -> None:
    _one_error_line(_run("walk", "--cycles", "many"), "--cycles", "invalid int value")


# --- interrupts --------------------------------------------------------------------------------
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_walk_exits_130_and_leaves_nothing(tmp_path: Path, signum: int) -> None:
    out = tmp_path / "walk"
    # Long enough to be still walking a second after its first output on a warm cache (3 cycles
    # take about a second: the signal came after the walk had ended).
    command = [sys.executable, "-m", "sagittal.cli", "walk", "--cycles", "100", "-o", str(out)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # The first character on stderr (the compile note or the progress bar) comes from inside
    # cli.main, after its handlers are installed: a signal sent during the imports would meet the
    # parent's dispositions (ignored in some test runners' workers) and prove nothing.
    assert process.stderr is not None
    first = process.stderr.read(1)
    time.sleep(1.0)  # inside the set-up, the compile or the walk
    process.send_signal(signum)
    _, err = process.communicate(timeout=120)
    err = first + err
    assert process.returncode == 130, err
    assert "Traceback" not in err and "interrupted; nothing was written" in err
    assert list(tmp_path.iterdir()) == []


# --- 4. a run is COMPLETED only if it was physically possible ------------------------------------
def test_a_walk_whose_feet_carry_impossible_forces_says_so(tmp_path: Path) -> None:
    """30° off on every leg joint at the start: the welded stance foot would have to pull."""
    out = tmp_path / "off"
    result = _run("walk", "--foot", "flat", "--cycles", "1", "--initial-error-deg", "30", "-o", str(out))
    assert result.returncode == 1, result.stderr
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["status"] == "CONTACT_VIOLATED"
    first = summary["first_contact_violation"]
    assert first["sample"] == 0 and first["foot"] == "right" and "pulls" in first["kinds"]
    assert "right foot pulls" in summary["reason"]
    assert "CONTACT_VIOLATED" in result.stdout
    assert "CONTACT_VIOLATED" in (out / "report.html").read_text(encoding="utf-8")
