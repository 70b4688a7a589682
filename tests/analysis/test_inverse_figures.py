"""Figs. 14, 15 and 18 and the `sagittal torques` / `sagittal zmp` folders."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import sagittal as sg
from sagittal.analysis.inverse_figures import (
    plot_ground_force,
    plot_nominal_torques,
    plot_zmp,
    torques_csv,
    zmp_trace,
)
from sagittal.cli import main
from sagittal.inverse.inverse_plant import full_inverse_plant
from sagittal.inverse.nominal_motion import nominal_motion
from sagittal.reference.builtin import builtin_gait

MODEL = sg.FullModel(sg.presets.winter_subject())
GAIT = builtin_gait()
MOTION = nominal_motion(MODEL, GAIT, np.linspace(0.0, GAIT.period_s, 40, endpoint=False))
PLANT = full_inverse_plant(MODEL, MOTION)


def test_torque_and_force_figures() -> None:
    assert isinstance(plot_nominal_torques(PLANT), Figure)
    fig = plot_ground_force(PLANT)
    assert any(line.get_label() == "model, right foot, vertical" for line in fig.axes[0].get_lines())


def test_torques_csv_has_one_row_per_sample() -> None:
    rows = list(csv.DictReader(io.StringIO(torques_csv(PLANT))))
    assert len(rows) == 40
    assert float(rows[5]["tau_right_ankle_Nm"]) == pytest.approx(PLANT.tau_Nm[2, 5], rel=1e-5)


def test_zmp_trace_margin_and_figure() -> None:
    trace = zmp_trace(MODEL, MOTION)
    assert trace.zmp_x_m.shape == (40,)
    defined = np.isfinite(trace.support_min_m)
    np.testing.assert_allclose(trace.margin_m[defined], np.minimum(
        trace.zmp_x_m - trace.support_min_m, trace.support_max_m - trace.zmp_x_m)[defined])
    assert isinstance(plot_zmp(trace), Figure)


@pytest.mark.parametrize(("command", "files"), [
    ("torques", [".sagittal-run", "fig15_nominal_torques.png", "fig18_ground_force.png", "summary.json",
                 "torques.csv"]),
    ("zmp", [".sagittal-run", "fig14_zmp.png", "zmp.csv"]),
])
def test_cli_writes_a_complete_folder(tmp_path: Path, command: str, files: list[str]) -> None:
    out = tmp_path / command
    assert main([command, "-o", str(out), "--samples", "20"]) == 0
    assert sorted(p.name for p in out.iterdir()) == files
    if command == "torques":
        summary = json.loads((out / "summary.json").read_text())
        assert 0.0 <= summary["admissible_fraction"] <= 1.0


def test_cli_rejects_too_few_samples(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["zmp", "-o", str(tmp_path / "z"), "--samples", "3"]) == 2
    assert "--samples 3" in capsys.readouterr().err
    assert not (tmp_path / "z").exists()
