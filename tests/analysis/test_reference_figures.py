"""Figures 9-11 and the reference series; `sagittal reference` writes a complete folder or none."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from sagittal.analysis.reference_figures import (
    plot_joint_accelerations,
    plot_joint_angles,
    plot_joint_velocities,
    reference_series,
)
from sagittal.cli import main
from sagittal.reference.builtin import builtin_gait

GAIT = builtin_gait()


def test_series_samples_the_gait_and_round_trips_through_csv() -> None:
    series = reference_series(GAIT, "left", points=51)
    q, qd, _ = GAIT.clinical(series.time_s, "left")
    np.testing.assert_array_equal(series.q, q)
    rows = list(csv.DictReader(io.StringIO(series.to_csv())))
    assert len(rows) == 51
    assert float(rows[10]["knee_rad_s"]) == pytest.approx(qd[1, 10], rel=1e-8)
    assert float(rows[-1]["gait_cycle_pct"]) == 100.0
    assert series.toe_off_percent == pytest.approx(100 * GAIT.toe_off_s("left") / GAIT.period_s)


@pytest.mark.parametrize("plot", [plot_joint_angles, plot_joint_velocities, plot_joint_accelerations])
def test_plots_return_a_figure_with_one_line_per_joint(plot) -> None:  # type: ignore[no-untyped-def]
    fig = plot(reference_series(GAIT))
    assert isinstance(fig, Figure)
    assert len([line for line in fig.axes[0].get_lines() if line.get_label() in
                ("hip flexion", "knee flexion", "ankle dorsiflexion")]) == 3


def test_angles_figure_is_in_degrees() -> None:
    fig = plot_joint_angles(reference_series(GAIT))
    knee = next(line for line in fig.axes[0].get_lines() if line.get_label() == "knee flexion")
    assert 60.0 < float(np.max(knee.get_ydata())) < 70.0  # Winter's swing knee flexion 66.6°


def test_cli_reference_writes_figures_and_series(tmp_path: Path) -> None:
    out = tmp_path / "ref"
    assert main(["reference", "-o", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        ".sagittal-run", "fig09_joint_angles.png", "fig10_joint_velocities.png",
        "fig11_joint_accelerations.png", "reference_series.csv"]


def test_cli_reference_failure_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "ref"
    assert main(["reference", "-o", str(out), "--data", str(tmp_path / "missing")]) == 2
    assert list(tmp_path.iterdir()) == []
