"""Run a study's walks on Dask (``dask.distributed``) into its study folder, resumably.

:func:`run_study`:

1. opens the study folder (:func:`~sagittal.files.open_study_folder`: a new one is made whole,
   with its marker and the study's ``study.toml``; an existing one is resumed, its
   ``study.toml`` replaced by this study's) and takes its lock (one sweep at a time writes it);
2. reads the ids already in the table (:func:`~sagittal.study.results.done_ids`) and keeps the
   points not done;
3. submits each as a task calling :func:`walk_row` (one walk, one row; a walk that raises is a
   row with status ERROR) — by default on a ``LocalCluster`` of one single-threaded worker
   process per core, or on the scheduler at ``scheduler`` (whose workers need sagittal);
4. appends the rows as they finish (``as_completed``) to the table, a part file per batch
   (:func:`~sagittal.study.results.write_part`: whole or absent), also when interrupted, so a
   killed sweep loses at most the last batch (``flush_s`` seconds of walks) and a re-run
   finishes the rest without repeating a done point;
5. draws the maps and writes the report (:mod:`sagittal.study.report`) from the rows of this
   study's points.

A worker runs one walk at a time with one BLAS thread (Dask gives its worker processes
``OMP_NUM_THREADS=1``, ``OPENBLAS_NUM_THREADS=1``, ``MKL_NUM_THREADS=1``): its row equals, bit for
bit, the same walk run alone with those settings (``tests/study/test_sweep.py``). With more BLAS
threads the walk's numbers differ in their last digits (about 1e-13 relative, measured on the
default walk): the set-up's linear algebra sums in another order. :func:`local_cluster` unsets
the ``MALLOC_TRIM_THRESHOLD_`` Dask's nannies also give their workers (why: in its comment);
workers of a cluster started elsewhere walk about 20 % slower with it set (``dask worker`` reads
``distributed.nanny.pre-spawn-environ`` from its Dask config).
"""

from __future__ import annotations

import logging
import os
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from sagittal.errors import ClusterError, OutputError
from sagittal.files import open_study_folder, process_alive, write_atomic
from sagittal.sim.walk_setup import WalkConfig, run_walk
from sagittal.study.results import (
    ERROR,
    RESULTS_DIR,
    SURVIVED,
    done_ids,
    error_row,
    read_results,
    record_row,
    write_part,
)
from sagittal.study.study_config import Study, StudyPoint

__all__ = ["LOCK_NAME", "STUDY_FILE", "ProgressLine", "SweepResult", "available_cores", "local_cluster",
           "run_study", "walk_row"]

#: The study's settings as given, in the study folder.
STUDY_FILE = "study.toml"
#: The lock file of the sweep writing a study folder (its process id).
LOCK_NAME = ".sagittal-study.lock"
#: A function told of each finished walk: (walks finished in this run, walks to run, the row).
Progress = Callable[[int, int, Mapping[str, Any]], None]


def walk_row(settings: Mapping[str, Any], point_id: str, index: int) -> dict[str, Any]:
    """Walk one point and return its row (:mod:`sagittal.study.results`); the task each worker runs.

    Parameters
    ----------
    settings : mapping
        The point's resolved WalkConfig as a dict.
    point_id : str
    index : int

    Returns
    -------
    dict
        The row; a walk that raised (any exception) is a row with status ERROR and its message.
    """
    started = time.perf_counter()
    try:
        record = run_walk(WalkConfig(**settings))
    except Exception as exc:  # the study goes on: the error is the point's result
        return error_row(exc, point_id, index, settings, time.perf_counter() - started)
    return record_row(record, point_id, index, settings)


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_study` did.

    Attributes
    ----------
    folder : Path
    points : int
        The study's points.
    already_done : int
        Points found done in the folder, not run again.
    ran : tuple of str
        The ids of the points walked in this run, in the order they finished.
    statuses : Counter
        Status → rows, over the study's points done so far.
    wall_s : float
        This run's wall time [s] (cluster start and outputs included).
    workers : int
        Workers the walks ran on (0 if nothing ran).
    """

    folder: Path
    points: int
    already_done: int
    ran: tuple[str, ...]
    statuses: Counter[str] = field(default_factory=Counter)
    wall_s: float = 0.0
    workers: int = 0


def run_study(study: Study, folder: str | os.PathLike[str], workers: int | None = None,
              scheduler: str | None = None, progress: Progress | None = None,
              flush_s: float = 5.0, batch_rows: int = 64, outputs: bool = True) -> SweepResult:
    """Run the study's points not yet done into its study folder (module docstring).

    Parameters
    ----------
    study : Study
    folder : path-like
        The study folder (new, empty, or a study folder to resume).
    workers : int, optional
        LocalCluster workers (default: :func:`available_cores`; never more than the points to
        run). Not with ``scheduler``.
    scheduler : str, optional
        The address of a running Dask scheduler (e.g. ``tcp://10.0.0.5:8786``) to run on.
    progress : callable, optional
        Called after each finished walk (:data:`Progress`).
    flush_s, batch_rows : float, int
        A part is written once this many seconds passed since the last, or this many rows wait.
    outputs : bool
        Draw the maps and write the report at the end.

    Raises
    ------
    OutputError
        ``folder`` cannot hold a study, or another sweep is writing it.
    ClusterError
        The scheduler cannot be reached, or the cluster lost the walks.
    KeyboardInterrupt
        Interrupted: the rows finished until then are in the table.
    """
    started = time.perf_counter()
    target = open_study_folder(folder, {STUDY_FILE: study.text})
    with _study_lock(target):
        write_atomic(target / STUDY_FILE, study.text)
        done = done_ids(target)
        todo = [p for p in study.points if p.point_id not in done]
        ran: list[str] = []
        used = 0
        if todo:
            with _client(workers, scheduler, len(todo)) as (client, used):
                ran = _collect(client, todo, target, progress, flush_s, batch_rows)
        mine = read_results(target, (p.point_id for p in study.points))
        statuses = Counter(mine.column("status").to_pylist())
        if outputs:
            from sagittal.study.report import write_study_outputs

            write_study_outputs(study, target)
    return SweepResult(target, len(study.points), len(study.points) - len(todo), tuple(ran), statuses,
                       time.perf_counter() - started, used)


@contextmanager
def _study_lock(folder: Path) -> Iterator[None]:
    """Hold ``folder``'s lock (its file holds this process's id) for the block; a lock whose
    process is gone is taken over, and then what its writes left half-done is removed."""
    lock = folder / LOCK_NAME
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            break
        except FileExistsError:
            holder = _lock_holder(lock)
            if holder is not None and process_alive(holder):
                raise OutputError(str(folder), f"another sweep (process {holder}) is writing this study "
                                               "folder; let it finish, or name another folder") from None
            lock.unlink(missing_ok=True)
    else:  # pragma: no cover (two sweeps racing for a stale lock)
        raise OutputError(str(folder), "its lock could not be taken; try again")
    try:
        os.write(fd, f"{os.getpid()}\n".encode())
        os.close(fd)
        for stale in (folder / RESULTS_DIR).glob(".part-*.tmp"):  # unfinished writes of a killed sweep
            stale.unlink(missing_ok=True)
        yield
    finally:
        lock.unlink(missing_ok=True)


def _lock_holder(lock: Path) -> int | None:
    try:
        return int(lock.read_text(encoding="utf-8").strip())
    except (OSError, ValueError):
        return None



@contextmanager
def _client(workers: int | None, scheduler: str | None, n_todo: int) -> Iterator[tuple[Any, int]]:
    """A Dask client, and how many workers it has: on ``scheduler``, or on a new LocalCluster
    of ``workers`` single-threaded processes (closed after the block)."""
    from dask.distributed import Client

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=15)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ClusterError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        with client:
            yield client, len(client.scheduler_info().get("workers", {}))
        return
    n = max(1, min(workers or available_cores(), n_todo))
    with local_cluster(n) as cluster, Client(cluster) as client:
        yield client, n


def local_cluster(workers: int) -> Any:
    """A ``dask.distributed.LocalCluster`` as a sweep starts one: ``workers`` worker processes of
    one thread each, its logs quiet but for errors, its dashboard (if bokeh is installed) on a
    free local port. Use it as a context manager; a script that starts one needs the
    ``if __name__ == "__main__":`` guard (the workers are spawned processes)."""
    import dask
    from dask.distributed import LocalCluster

    # Dask's nannies give their workers MALLOC_TRIM_THRESHOLD_=65536, so that freed memory goes
    # back to the system at once. Setting it also fixes glibc's mmap threshold at 128 KiB, and
    # then every walk's record arrays (megabytes, made anew per walk) are fresh mmap pages:
    # ~11 000 page faults per 10-cycle walk, which made a worker's walk 20-25 % slower than
    # the same walk alone. Unset, glibc's dynamic thresholds reuse the freed heap.
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)


def _collect(client: Any, todo: list[StudyPoint], folder: Path, progress: Progress | None,
             flush_s: float, batch_rows: int) -> list[str]:
    """Submit ``todo``, append the rows as they finish; returns the ids walked, in that order."""
    from dask.distributed import as_completed

    futures = {client.submit(walk_row, p.settings, p.point_id, p.index, key=f"sagittal-walk-{p.point_id}",
                             pure=False): p for p in todo}
    pending: list[dict[str, Any]] = []
    ran: list[str] = []
    last = time.monotonic()
    try:
        for future in as_completed(futures):
            row = _row(future, futures[future])
            pending.append(row)
            ran.append(row["point_id"])
            if progress is not None:
                progress(len(ran), len(todo), row)
            if len(pending) >= batch_rows or time.monotonic() - last >= flush_s:
                write_part(folder, pending)
                pending, last = [], time.monotonic()
    finally:
        write_part(folder, pending)  # interrupted too: what finished is kept
        client.cancel(list(futures))
    return ran


def _row(future: Any, point: StudyPoint) -> dict[str, Any]:
    """The finished task's row; a task the cluster could not run (its worker died, say) is an
    ERROR row; a cancelled one (the scheduler gone) ends the sweep."""
    if future.status == "cancelled":
        raise ClusterError("the cluster cancelled the walks (its scheduler went away?); the walks finished "
                           "so far are saved, and a re-run goes on from there")
    if future.status == "error":
        return error_row(future.exception(), point.point_id, point.index, point.settings, 0.0)
    row: dict[str, Any] = future.result()
    return row


class ProgressLine:
    """A one-line progress bar on ``stream`` (:data:`Progress`): walks finished, how many did not
    survive or raised, walks per second and the time left."""

    def __init__(self, stream: IO[str] | None = None, width: int = 24):
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.started = time.monotonic()
        self.statuses: Counter[str] = Counter()

    def __call__(self, done: int, total: int, row: Mapping[str, Any]) -> None:
        self.statuses[str(row["status"])] += 1
        elapsed = max(time.monotonic() - self.started, 1e-9)
        rate = done / elapsed
        left = (total - done) / rate if rate > 0 else float("inf")
        bar = "#" * int(self.width * done / max(total, 1))
        fell = done - self.statuses[SURVIVED] - self.statuses[ERROR]
        errors = f", {self.statuses[ERROR]} errors" if self.statuses[ERROR] else ""
        print(f"\rsweep [{bar:<{self.width}}] {done}/{total} walks ({fell} did not survive{errors}), "
              f"{rate:.2f} walks/s, {_duration(left)} left ", end="", file=self.stream, flush=True)
        if done == total:
            print(file=self.stream, flush=True)


def _duration(seconds: float) -> str:
    if seconds == float("inf"):
        return "?"
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"
