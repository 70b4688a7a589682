"""The committed kernels are current: generated from today's sources, and identical to them."""

from __future__ import annotations

import pytest

from sagittal.model import codegen
from sagittal.model._generated import full, reduced
from sagittal.model.systems import full_system, reduced_system


@pytest.mark.parametrize("module", [reduced, full], ids=["reduced", "full"])
def test_generated_kernels_record_the_current_source_hash(module) -> None:  # type: ignore[no-untyped-def]
    assert module.SOURCE_HASH == codegen.source_hash(), (
        "kernels are stale: run `python scripts/regenerate_kernels.py` and commit the result")


@pytest.mark.parametrize("build", [reduced_system, full_system], ids=["reduced", "full"])
def test_regenerating_reproduces_the_committed_module_exactly(build) -> None:  # type: ignore[no-untyped-def]
    system = build()
    committed = (codegen.GENERATED_DIR / f"{system.name}.py").read_text(encoding="utf-8")
    assert codegen.generate_module(system) == committed
