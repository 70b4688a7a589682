"""The command line: reports, exports, and one-line errors with exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from sagittal.cli import main


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sagittal.cli", *args], capture_output=True,
                          text=True, check=False)


def test_check_json_reports_live_verification(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--json", "--states", "20"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["total_mass_kg"] == pytest.approx(56.7, abs=1e-3)
    assert {m["model"] for m in report["models"]} == {"reduced", "full"}
    for m in report["models"]:
        assert m["skew_symmetry_residual"] < 1e-10
        assert m["passive_energy_drift"] < 1e-8
        if m["pinocchio_mass_matrix"] is not None:
            assert m["pinocchio_mass_matrix"] < 1e-9


def test_check_text_lists_segments(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--preset", "adult", "--states", "5"]) == 0
    out = capsys.readouterr().out
    assert "total mass 70.000 kg" in out and "right_foot" in out and "vs Pinocchio" in out


@pytest.mark.parametrize("fmt", ["urdf", "mjcf"])
def test_export_writes_a_file(tmp_path: Path, fmt: str, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / f"body.{fmt}"
    assert main(["export", fmt, "--model", "reduced", "-o", str(out)]) == 0
    assert out.read_text().lstrip().startswith("<")
    assert [p.name for p in tmp_path.iterdir()] == [out.name]


def test_params_then_check_with_the_edited_file(tmp_path: Path) -> None:
    path = tmp_path / "me.toml"
    assert main(["params", "--preset", "adult", "-o", str(path)]) == 0
    text = path.read_text().replace('name = "adult_70kg_1.75m"', 'name = "me"')
    path.write_text(text)
    assert main(["check", "--params", str(path), "--states", "3"]) == 0


@pytest.mark.parametrize(("args", "pattern"), [
    (["check", "--preset", "giant"], "--preset 'giant': expected one of"),
    (["check", "--params", "/no/such/file.toml"], "file.toml"),
    (["check", "--states", "0"], "--states 0: expected an integer in 1 … 100000"),
    (["torques", "--samples", "1000000000"], "--samples 1000000000: expected an integer in 10 … 100000"),
    (["msip", "--stiffness", "1e300"], "stiffness_N_per_m = 1e+300"),
    (["msip", "--left-weight", "2"], "left_weight = 2.0"),
])
def test_errors_are_one_line_and_exit_2(args: list[str], pattern: str) -> None:
    result = _run(*args)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and pattern in lines[0] and "Traceback" not in result.stderr


def test_negative_mass_in_file_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "b.toml"
    assert main(["params", "-o", str(path)]) == 0
    path.write_text(path.read_text().replace("mass_kg = 5.67", "mass_kg = -5.67", 1))
    result = _run("check", "--params", str(path))
    assert result.returncode == 2
    assert result.stderr.strip() == (f"sagittal check: error: {path}: right_leg.thigh.mass_kg = -5.67: "
                                     "expected a finite number > 0 (kg)")


def test_audit_lists_the_errata(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["audit", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert {1, 5, 8}.issubset(set(report["errata_items"]))


def test_walk_writes_a_complete_run_folder_and_reruns_from_its_config(tmp_path: Path) -> None:
    out = tmp_path / "walk"
    config = tmp_path / "few.toml"
    # The keys a user changes; the rest default.
    config.write_text('[walk]\ncycles = 1\nfoot = "flat"\ndisturbances = "none"\n', encoding="utf-8")
    # The flat-footed walk on welded feet puts a trailing toe through the floor in its
    # first pre-swing (tests/sim/test_walk_setup.py): the run ends CONTACT_VIOLATED, exit 1, and
    # its folder is complete all the same.
    assert main(["walk", "--config", str(config), "-o", str(out)]) == 1
    names = {p.name for p in out.iterdir()}
    assert {"config.toml", "timeseries.csv", "summary.json", "report.html", "walk.gif",
            "fig16_ankle_tracking.png", "fig19_trunk_angle.png", ".sagittal-run"} <= names
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "CONTACT_VIOLATED" and summary["controller"] == "scheduled"
    assert summary["metrics"]["compile_time_s"] >= 0.0 and summary["wall_time_s"] > 0.0
    assert "dt_ms = 1.0" in (out / "config.toml").read_text()  # written whole
    # The written configuration runs the same walk again.
    again = tmp_path / "again"
    assert main(["walk", "--config", str(out / "config.toml"), "-o", str(again)]) == 1
    assert (again / "timeseries.csv").read_text() == (out / "timeseries.csv").read_text()


def test_walk_that_falls_still_writes_its_report_and_exits_1(tmp_path: Path) -> None:
    out = tmp_path / "fell"
    # Independent-joint PID started 5° off on every leg joint falls in its first cycle (measured:
    # at 1.004 s, the trunk at 30°; with a 5 ms delay instead its loop diverges: FAILED), walked on
    # past the samples where its feet carry forces a real foot cannot.
    config = tmp_path / "on.toml"
    config.write_text('[walk]\non_contact_violation = "continue"\nfoot = "flat"\ndisturbances = "none"\n',
                      encoding="utf-8")
    assert main(["walk", "--config", str(config), "--cycles", "1", "--controller", "pid",
                 "--initial-error-deg", "5", "-o", str(out)]) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "FALLEN"
    assert summary["first_contact_violation"] is not None  # before it fell
    assert "FALLEN" in (out / "report.html").read_text()[:2000]


def test_walk_bad_config_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "config.toml"
    path.write_text("[walk]\ncycles = 3\nstart_time_s = -1.0\n", encoding="utf-8")
    result = _run("walk", "--config", str(path), "-o", str(tmp_path / "x"))
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "walk." in result.stderr and "config.toml" in result.stderr
    assert not (tmp_path / "x").exists()
