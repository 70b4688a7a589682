"""Regenerate the committed numba kernels from the symbolic models (sagittal.model.codegen)."""

from __future__ import annotations

import time

from sagittal.model.codegen import write_module
from sagittal.model.systems import full_system, reduced_system

if __name__ == "__main__":
    for build in (reduced_system, full_system):
        start = time.perf_counter()
        path = write_module(build())
        print(f"wrote {path} in {time.perf_counter() - start:.1f} s")
