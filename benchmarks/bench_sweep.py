"""A study's walks through a Dask LocalCluster with 1 and 2 workers: walks/s, cycles/s, the speed-up.

Run as ``python benchmarks/bench_sweep.py [--walks N] [--cycles C] [--workers 1,2]``.

What is measured
----------------
For each worker count, a ``LocalCluster`` of that many single-threaded worker processes is
started and every worker warmed by one short walk (imports, numba's cache, the gait's set-up:
what a long study pays once per worker; timed apart). Then :func:`~sagittal.study.sweep.run_study`
walks a study of N distinct walks — the default walk (the paper's: rolling feet, contact plant)
for C gait cycles with 0.1° of angle noise, noise seeds 0 … N−1 — into a fresh study folder, its
Parquet parts included, the maps and the report not. Printed per count: walks/s, simulated gait
cycles/s (from each row's simulated time), the speed-up over the first count, and what a sweep of
10 000 cycles would take at that rate (issue 17's target: under 60 s on this two-core machine;
the walks run on WalkConfig.engine's default, the compiled walk where it runs). Beside them, the
machine's own ceilings, in a pool of processes without Dask: the speed-up from one process to as
many as the largest worker count of a CPU-bound pure-Python loop, before and after, and of the
walks themselves (floating-point-bound compiled code that two busy cores of this machine run
slower each than one); and the load average before the run (a busy machine's speed-up says little
about the sweep's). A report, not a test: it always exits 0.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path

from _timing import machine_line

from sagittal.sim.walk_setup import WalkConfig
from sagittal.study.results import read_results
from sagittal.study.study_config import study_from_text
from sagittal.study.sweep import available_cores, local_cluster, run_study

TARGET_CYCLES = 10_000
TARGET_S = 60.0


def _warm() -> float:
    """One short walk on a worker: its set-up paid before the timing [s]."""
    from sagittal.sim.walk_setup import WalkConfig, run_walk

    started = time.perf_counter()
    run_walk(WalkConfig(cycles=1))
    return time.perf_counter() - started


def _spin(_: int) -> float:
    """A CPU-bound loop [s of wall time]."""
    started = time.perf_counter()
    total = 0
    for i in range(3_000_000):
        total += i * i
    return time.perf_counter() - started


def _walks(_: int) -> float:
    """Three 3-cycle default walks in a row [s of wall time]."""
    from sagittal.sim.walk_setup import WalkConfig, run_walk

    started = time.perf_counter()
    for seed in range(3):
        run_walk(WalkConfig(cycles=3, seed=seed))
    return time.perf_counter() - started


def machine_ceiling(processes: int, task: Callable[[int], float] = _spin) -> float:
    """The speed-up of ``task`` from one process to ``processes`` (best of three), in a pool of
    spawned processes (each warmed by one run first) without Dask."""
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        pool.map(task, range(processes), chunksize=1)  # started and warmed
        best = {}
        for n in (1, processes):
            runs = []
            for _ in range(3):
                t0 = time.perf_counter()
                pool.map(task, range(n), chunksize=1)
                runs.append(time.perf_counter() - t0)
            best[n] = min(runs) / n
    return best[1] / best[processes]


def _study_text(walks: int, cycles: int) -> str:
    seeds = f"[{', '.join(str(s) for s in range(walks))}]"
    return f"[study]\nname = \"bench\"\n[base]\ncycles = {cycles}\nnoise_deg = 0.1\n[axes]\nseed = {seeds}\n"


def _run(workers: int, walks: int, cycles: int) -> tuple[float, float, float, str]:
    """(warm-up s, sweep s, simulated cycles, statuses) of the study on ``workers`` workers."""
    from dask.distributed import Client

    study = study_from_text(_study_text(walks, cycles), "bench")
    started = time.perf_counter()
    with local_cluster(workers) as cluster, Client(cluster) as client:
        client.run(_warm)
        warm = time.perf_counter() - started
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_study(study, Path(tmp) / "bench", scheduler=cluster.scheduler_address, outputs=False)
            elapsed = time.perf_counter() - t0
            rows = read_results(Path(tmp) / "bench").to_pylist()
    period = study.points[0].config.period_s
    simulated = sum(r["simulated_s"] or 0.0 for r in rows) / period
    counts = Counter(r["status"] for r in rows)
    statuses = ", ".join(f"{s} {n}" for s, n in sorted(counts.items()))
    return warm, elapsed, simulated, statuses


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--walks", type=int, default=20, help="walks per run (default 20)")
    parser.add_argument("--cycles", type=int, default=3, help="gait cycles per walk (default 3)")
    parser.add_argument("--workers", default="1,2", help="worker counts to compare (default 1,2)")
    args = parser.parse_args()
    counts = [int(n) for n in args.workers.split(",")]
    print(machine_line().replace("; one thread", f"; {available_cores()} cores for the workers"))
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    ceiling, walks = machine_ceiling(max(counts)), machine_ceiling(max(counts), _walks)
    print(f"load average before the run: {load}; the machine's ceilings for the speed-up, in "
          f"{max(counts)} processes without Dask: a CPU-bound Python loop {ceiling:.2f}× one, the "
          f"walks themselves {walks:.2f}× one")
    engine = WalkConfig(noise_deg=0.1).engine
    print(f"study: {args.walks} walks × {args.cycles} cycles of the default walk (0.1° noise, seeds "
          f"0 … {args.walks - 1}), the {engine} engine")
    first = None
    for n in counts:
        warm, elapsed, cycles, statuses = _run(n, args.walks, args.cycles)
        rate, cycle_rate = args.walks / elapsed, cycles / elapsed
        first = first or rate
        target = TARGET_CYCLES / cycle_rate
        print(f"{n} worker{'s' if n > 1 else ' '}: {elapsed:6.1f} s for {args.walks} walks ({statuses}): "
              f"{rate:5.2f} walks/s, {cycle_rate:5.2f} cycles/s, speed-up {rate / first:4.2f}× "
              f"(start and warm-up {warm:.1f} s apart); {TARGET_CYCLES} cycles would take "
              f"{target:.0f} s ({'PASS' if target < TARGET_S else 'FAIL'} against {TARGET_S:.0f} s)")
        sys.stdout.flush()
    after = machine_ceiling(max(counts))
    busy = " — the machine was busy: the speed-up says little" if min(after, ceiling) < 1.6 else ""
    print(f"the CPU-bound loop again after the run: {after:.2f}×{busy}; the walks alone "
          f"{machine_ceiling(max(counts), _walks):.2f}×")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
