"""A sweep on a real Dask LocalCluster: its rows are the walks run one by one, and a sweep killed
half-way (or interrupted) and run again walks only the rest.

Each walk is two gait cycles of the default (rolling) walk: about a second once a worker has
loaded the kernels; the PID baseline falls in its second cycle, so both outcomes are in the rows.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from sagittal.study.results import (
    JOINTS,
    RESULTS_DIR,
    VOLATILE_COLUMNS,
    part_files,
    read_results,
    record_row,
)
from sagittal.study.study_config import Study, study_from_text
from sagittal.study.sweep import LOCK_NAME, local_cluster, run_study, walk_row

pytestmark = pytest.mark.slow

STUDY = """
[base]
cycles = 2
[axes]
controller = ["scheduled", "pid"]
push_N_s = {pushes}
push_time_s = [1.0]
"""


def _study(pushes: str) -> Study:
    return study_from_text(STUDY.format(pushes=pushes), "test-study")


def _same(a: Any, b: Any) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))


def _steady(row: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row.items() if k not in VOLATILE_COLUMNS}


def _rows_by_id(folder: Path) -> dict[str, dict[str, Any]]:
    table = read_results(folder).to_pylist()
    ids = [r["point_id"] for r in table]
    assert len(ids) == len(set(ids)), "a point has two rows"
    return {r["point_id"]: r for r in table}


_ONE_BY_ONE = """
import json, sys
from sagittal.sim.walk_setup import run_walk
from sagittal.study.study_config import study_from_text
for point in study_from_text(sys.stdin.read(), "test-study").points:
    record = run_walk(point.config)
    print(json.dumps({"point_id": point.point_id, "status": record.status, "reason": record.reason,
                      "metrics": record.metrics}))
"""
#: What Dask's nanny gives its workers (distributed.nanny.pre-spawn-environ): one BLAS thread. The
#: walk's last digits depend on it (about 1e-13 relative), so the walks one by one run with it too.
ONE_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def _one_by_one(text: str) -> dict[str, SimpleNamespace]:
    """The study's walks run one after the other in a fresh process (as the workers: one BLAS
    thread): point id → (status, reason, metrics)."""
    out = subprocess.run([sys.executable, "-c", _ONE_BY_ONE], input=text, capture_output=True, text=True,
                         check=True, env={**os.environ, **ONE_THREAD})
    records = [json.loads(line) for line in out.stdout.splitlines()]
    return {r.pop("point_id"): SimpleNamespace(**r) for r in records}


def test_a_sweeps_rows_equal_the_same_walks_run_one_by_one(tmp_path: Path) -> None:
    study = _study("[0.0, 6.0]")
    result = run_study(study, tmp_path / "s", workers=2, outputs=False)
    assert (result.points, result.already_done, result.workers) == (4, 0, 2)
    assert sorted(result.ran) == sorted(p.point_id for p in study.points)
    rows = _rows_by_id(tmp_path / "s")
    workers = {r["worker"] for r in rows.values()}
    assert len(workers) == 2 and all(str(os.getpid()) not in w for w in workers)  # walked on the cluster
    alone = _one_by_one(study.text)
    assert set(alone) == set(rows)
    for point in study.points:
        record, row = alone[point.point_id], rows[point.point_id]
        assert row["status"] == record.status and row["reason"] == record.reason
        assert row["end_time_s"] == record.metrics["simulated_s"]
        assert row["heel_strikes"] == record.metrics["heel_strikes"]
        for j in JOINTS:
            assert row[f"rms_{j}_deg"] == record.metrics["rms_error_deg_from_cycle_2"][j]
            assert row[f"max_{j}_deg"] == record.metrics["max_error_deg_from_cycle_2"][j]
        assert [row["trunk_min_deg"], row["trunk_max_deg"]] == record.metrics["trunk_deg_range_from_cycle_2"]
        expected = _steady(record_row(record, point.point_id, point.index, point.settings))  # type: ignore[arg-type]
        assert all(_same(_steady(row)[k], v) for k, v in expected.items()), point.describe()
    # The grid holds walks that end both ways (the scheme completes; PID, under the paper's
    # disturbances, diverges), so the rows are compared on both.
    assert {r["status"] for r in rows.values()} == {"COMPLETED", "FAILED"}


def test_a_walk_that_raises_is_an_error_row(monkeypatch: pytest.MonkeyPatch) -> None:
    import sagittal.study.sweep as sweep

    def broken(config: object) -> None:
        raise RuntimeError("the plant exploded")

    monkeypatch.setattr(sweep, "run_walk", broken)
    point = _study("[0.0]").points[0]
    row = walk_row(point.settings, point.point_id, point.index)
    assert row["status"] == "ERROR" and row["reason"] == "RuntimeError: the plant exploded"
    assert row["point_id"] == point.point_id and "the plant exploded" in row["traceback"]


_KILLED_SWEEP = """
import sys
from sagittal.study.study_config import load_study
from sagittal.study.sweep import run_study
run_study(load_study(sys.argv[1]), sys.argv[2], workers=2, flush_s=0.0, outputs=False)
"""


def test_a_sweep_killed_half_way_and_run_again_walks_only_the_rest(tmp_path: Path) -> None:
    text = STUDY.format(pushes="[-3.0, 0.0, 3.0, 6.0]")
    (tmp_path / "study.toml").write_text(text, encoding="utf-8")
    study = study_from_text(text, "study.toml")
    folder = tmp_path / "s"
    sweep = subprocess.Popen([sys.executable, "-c", _KILLED_SWEEP, str(tmp_path / "study.toml"), str(folder)],
                             start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 240.0
        while len(part_files(folder)) < 2 and sweep.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        os.killpg(sweep.pid, signal.SIGKILL)  # the sweep and its workers, at once
        sweep.wait()
    before = _rows_by_id(folder)
    assert 2 <= len(before) < len(study.points), "the sweep was not killed half-way"
    assert (folder / LOCK_NAME).is_file()  # the killed sweep's lock, its process gone
    result = run_study(study, folder, workers=2, outputs=False)
    after = _rows_by_id(folder)
    assert result.already_done == len(before)
    assert set(result.ran) == set(after) - set(before) and not set(result.ran) & set(before)
    assert set(after) == {p.point_id for p in study.points}
    assert all(after[k] == before[k] for k in before)  # the done rows untouched
    assert not (folder / LOCK_NAME).exists()


@pytest.fixture(scope="module")
def scheduler() -> Iterator[str]:
    """A running two-worker LocalCluster, as an existing cluster a sweep is pointed at."""
    with local_cluster(2) as cluster:
        yield cluster.scheduler_address


def test_the_local_clusters_workers_keep_glibcs_dynamic_malloc_thresholds(scheduler: str) -> None:
    from dask.distributed import Client

    with Client(scheduler) as client:
        seen = client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
    assert len(seen) == 2 and set(seen.values()) == {None}
    assert os.environ.get("MALLOC_TRIM_THRESHOLD_") is None  # nor set in this process by the nannies


def test_an_interrupted_sweep_keeps_what_finished_and_a_rerun_on_a_cluster_finishes(
        tmp_path: Path, scheduler: str) -> None:
    study = _study("[-3.0, 0.0, 3.0]")
    seen: list[str] = []

    def interrupt_at_the_third(done: int, total: int, row: Mapping[str, Any]) -> None:
        seen.append(row["point_id"])
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, tmp_path / "s", scheduler=scheduler, progress=interrupt_at_the_third, flush_s=1e9)
    assert sorted(_rows_by_id(tmp_path / "s")) == sorted(seen) and len(seen) == 3  # flushed on the way out
    result = run_study(study, tmp_path / "s", scheduler=scheduler)
    assert result.already_done == 3 and len(result.ran) == 3 and not set(result.ran) & set(seen)
    assert set(_rows_by_id(tmp_path / "s")) == {p.point_id for p in study.points}
    assert sum(result.statuses.values()) == 6 and result.workers == 2
    assert (tmp_path / "s" / "report.html").is_file() and (tmp_path / "s" / "survival_map.png").is_file()
    assert not list((tmp_path / "s" / RESULTS_DIR).glob(".*"))
