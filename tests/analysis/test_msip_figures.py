"""Figs. 4-5 of the MSIP and `sagittal msip`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from matplotlib.figure import Figure

from sagittal.analysis.msip_figures import plot_msip_energies, plot_msip_ground_force, samples_csv
from sagittal.cli import main
from sagittal.reference.msip import MSIPParameters
from sagittal.reference.msip_walk import find_periodic_gait
from tests.support import WINTER_DIR


def test_periodic_walk_figures_and_series() -> None:
    walk = find_periodic_gait(MSIPParameters(56.7, 15000.0, 1.0), 1.41, 0.707)
    samples = walk.stride.sample()
    assert isinstance(plot_msip_ground_force(samples=samples, body_weight_N=56.7 * 9.81), Figure)
    fig = plot_msip_energies(samples)
    total = next(line for line in fig.axes[0].get_lines() if line.get_label() == "total")
    assert max(abs(total.get_ydata())) < 1e-6  # b = τ = 0: the total is conserved
    assert samples_csv(samples).splitlines()[0].startswith("time_s,com_x_m")
    with pytest.raises(ValueError, match="needs a fit"):
        plot_msip_ground_force()


def test_cli_msip_fits_the_force_plate(tmp_path: Path) -> None:
    out = tmp_path / "msip"
    assert main(["msip", "-o", str(out), "--data", str(WINTER_DIR)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        ".sagittal-run", "fig04_msip_ground_force.png", "fig05_msip_energy.png", "msip_fit.csv",
        "msip_walk.csv", "summary.json"]
    fit = json.loads((out / "summary.json").read_text())["force_plate_fit"]
    assert fit["rms_vertical_bw"] <= 0.05 and fit["r_vertical"] >= 0.98
    assert fit["rms_horizontal_bw"] <= 0.07 and fit["r_horizontal"] >= 0.95


def test_cli_msip_without_data_shows_the_periodic_walk(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SAGITTAL_WINTER_DIR", str(tmp_path / "none"))
    out = tmp_path / "msip"
    assert main(["msip", "-o", str(out)]) == 0
    assert "force_plate_fit" not in json.loads((out / "summary.json").read_text())


def test_cli_msip_impossible_walk_is_one_line_error(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["msip", "-o", str(tmp_path / "m"), "--speed", "-1"]) == 2
    assert "speed" in capsys.readouterr().err
    assert not (tmp_path / "m").exists()
