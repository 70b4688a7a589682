"""Regenerate the committed kernels from the symbolic models: the numba modules
(sagittal.model.codegen) and the C extension source (sagittal.model.codegen_c).

After regenerating, rebuild the extension: ``pip install -e . --no-deps`` (an isolated build,
which brings setuptools >= 77 and NumPy's headers).
"""

from __future__ import annotations

import time

from sagittal.model.codegen import write_module
from sagittal.model.codegen_c import write_c_source
from sagittal.model.symbolic import derive
from sagittal.model.systems import full_system, reduced_system

if __name__ == "__main__":
    models = []
    for build in (reduced_system, full_system):
        start = time.perf_counter()
        system = build()
        derivation = derive(system)
        path = write_module(system, derivation=derivation)
        models.append((system, derivation))
        print(f"wrote {path} in {time.perf_counter() - start:.1f} s")
    start = time.perf_counter()
    path = write_c_source(models)
    print(f"wrote {path} in {time.perf_counter() - start:.1f} s")
    print("now rebuild the C extension: pip install -e . --no-deps")
