"""A throwaway module with one cached compiled function, written and imported from a folder (the
numba-cache tests' probe)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

_SOURCE = '''import numba
{imports}

@numba.njit(cache=True)
def twice(x):
    return 2.0 * x
'''


def compiled_probe(folder: Path, name: str, imports: str = "") -> ModuleType:
    """The module ``name`` written into ``folder`` and imported (registered in ``sys.modules``):
    ``imports`` (source lines) then ``twice(x) = 2 x``, ``@numba.njit(cache=True)``."""
    path = folder / f"{name}.py"
    path.write_text(_SOURCE.format(imports=imports), encoding="utf-8")
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
