"""Regenerate the committed CasADi form of the full model (sagittal.synthesis.casadi_codegen)
from the sympy derivation: ``python scripts/regenerate_casadi_model.py``."""

from __future__ import annotations

import time

from sagittal.model.systems import full_system
from sagittal.synthesis.casadi_codegen import write_casadi_module

if __name__ == "__main__":
    start = time.perf_counter()
    path = write_casadi_module(full_system())
    print(f"wrote {path} in {time.perf_counter() - start:.1f} s")
