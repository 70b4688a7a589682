"""What the plant and closed-loop benchmarks share: best-of timing and the machine line.

A sibling module of the benchmark scripts (they run as ``python benchmarks/bench_*.py``, which
puts this folder on ``sys.path``).
"""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable


def best_time(run: Callable[[], None], repeats: int) -> float:
    """The fastest of ``repeats`` timed calls of ``run`` [s], after one untimed warm-up call
    (compilation, caches)."""
    run()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - t0)
    return best


def machine_line() -> str:
    """``machine: <platform> | <processor> | <n> CPUs (<m> usable); one thread``."""
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        usable = os.cpu_count() or 1
    return (f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
            f"{os.cpu_count()} CPUs ({usable} usable); one thread")
