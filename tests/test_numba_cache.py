"""The compiled functions' cache stamps: every compiled sagittal module, not the function's file alone."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from numba.core import caching

from sagittal import _numba_cache
from sagittal._numba_cache import compiled_code_stamp, compiled_modules
from sagittal.sim import compiled_walk
from tests.support.probe_module import compiled_probe


def test_the_compiled_modules_are_those_that_use_numba() -> None:
    package = Path(_numba_cache.__file__).parent
    found = {str(p.relative_to(package)) for p in compiled_modules()}
    assert {"sim/compiled_walk.py", "sim/compiled_controller.py", "sim/contact_plant.py", "sim/lcp.py",
            "sim/compiled_contact.py", "model/_generated/full.py"} <= found
    assert "analysis/walk_report.py" not in found and "params/body.py" not in found


def test_the_walk_loop_is_stale_when_the_controller_it_calls_changes() -> None:
    """The loop's cache stamp holds the stamp of every compiled module (the controller's step
    among them, which its machine code carries), beside numba's own of its file."""
    assert _numba_cache.install()
    locator = compiled_walk.walk_loop._cache._impl._locator
    assert type(locator).__name__ == "SagittalInTreeCacheLocator"
    own, widened = locator.get_source_stamp()
    assert widened == compiled_code_stamp()
    assert own == caching.InTreeCacheLocator.get_source_stamp(locator)


def test_the_stamp_follows_any_compiled_module_and_no_other(tmp_path: Path) -> None:
    (tmp_path / "kernels.py").write_text("import numba\n")
    (tmp_path / "report.py").write_text("x = 1  # numba named, not imported\n")
    before = compiled_code_stamp.__wrapped__(tmp_path)
    (tmp_path / "report.py").write_text("x = 2  # numba named, not imported\n")
    assert compiled_code_stamp.__wrapped__(tmp_path) == before
    (tmp_path / "kernels.py").write_text("import numba  # edited\n")
    assert compiled_code_stamp.__wrapped__(tmp_path) != before


@pytest.mark.parametrize(("imports", "locator"), [("import sagittal", "SagittalInTreeCacheLocator"),
                                                  ("import math", "InTreeCacheLocator")])
def test_other_code_keeps_numbas_stamp_unless_it_imports_sagittal(tmp_path: Path, imports: str,
                                                                  locator: str) -> None:
    name = f"numba_cache_probe_{'sagittal' if 'sagittal' in imports else 'other'}"
    try:
        module = compiled_probe(tmp_path, name, imports)
        assert module.twice(2.0) == 4.0
        assert type(module.twice._cache._impl._locator).__name__ == locator
    finally:
        sys.modules.pop(name, None)
