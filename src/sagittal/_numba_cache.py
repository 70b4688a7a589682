"""numba's on-disk cache of compiled functions, made stale by any edit to the compiled code they call.

numba keys a cached function (``@numba.njit(cache=True)``) by the contents of its own source file
only, while its machine code holds the compiled functions it calls from other modules: the walk's
loop (``sim/compiled_walk.py``) carries the controller's and the contact plant's steps. An edit to
``sim/compiled_controller.py`` alone therefore left the cached loop running the old controller,
silently. Here every cached function of sagittal, and of any file that imports sagittal's compiled
code (its tests' and benchmarks' compiled helpers), has a source stamp that also hashes every
sagittal module that uses numba, so that an edit to any of them compiles them all afresh.

It is a cache locator, numba's extension point for where a function's cache lives and when it is
stale (``numba.core.caching.CacheImpl._locator_classes``, not a documented interface): numba's own
three for source files (``NUMBA_CACHE_DIR``; the ``__pycache__`` beside the file; the user-wide
cache, where an install's folder is read-only), in numba's order, with the stamp widened, put
ahead of numba's. Should numba's internals change, :func:`install` leaves numba's
own locators alone (functions are then cached as numba caches them). Installed on import, which
``sagittal/__init__.py`` does before anything that defines a compiled function.
"""

from __future__ import annotations

import functools
import hashlib
import re
from pathlib import Path
from typing import Any

__all__ = ["compiled_code_stamp", "compiled_modules", "install"]

_PACKAGE = Path(__file__).resolve().parent
#: A line that imports numba (a module that may define compiled functions).
_NUMBA_IMPORT = re.compile(rb"^\s*(?:import|from)\s+numba\b", re.MULTILINE)
#: Text by which a file's compiled functions may call sagittal's (an import of the package).
_IMPORTS = ("from sagittal", "import sagittal")


def _compiled_sources(package: Path) -> list[tuple[Path, bytes]]:
    """(path, text) of the modules under ``package`` that import numba, sorted: one read each."""
    found = []
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if _NUMBA_IMPORT.search(text):
            found.append((path, text))
    return found


def compiled_modules(package: Path = _PACKAGE) -> list[Path]:
    """The modules under ``package`` that import numba, sorted."""
    return [path for path, _ in _compiled_sources(package)]


@functools.cache
def compiled_code_stamp(package: Path = _PACKAGE) -> bytes:
    """sha256 over the paths (relative to ``package``) and contents of :func:`compiled_modules`
    (read once per process)."""
    digest = hashlib.sha256()
    for path, text in _compiled_sources(package):
        digest.update(str(path.relative_to(package)).encode())
        digest.update(text)
    return digest.digest()


@functools.cache
def _calls_sagittal(py_file: str) -> bool:
    """Whether functions of ``py_file`` may call sagittal's compiled code: it is in the package, or
    it imports the package."""
    path = Path(py_file).resolve()
    if _PACKAGE in path.parents:
        return True
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return False
    return any(token in text for token in _IMPORTS)


def _widened(base: Any) -> Any:
    """``base`` (a numba locator class) for sagittal's functions only, its stamp widened."""

    class Locator(base):
        def get_source_stamp(self) -> Any:
            return (super().get_source_stamp(), compiled_code_stamp())

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            if not _calls_sagittal(py_file):
                return None
            return super().from_function(py_func, py_file)

    Locator.__name__ = Locator.__qualname__ = f"Sagittal{base.__name__}"
    return Locator


@functools.cache
def install() -> bool:
    """Put the widened locators ahead of numba's (once per process); False if numba's caching
    internals are not those this module knows."""
    try:
        from numba.core import caching

        impl: Any = caching.CacheImpl
        bases = (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator, caching.UserWideCacheLocator)
        impl._locator_classes = [_widened(b) for b in bases] + list(impl._locator_classes)
    except (ImportError, AttributeError, TypeError):  # another numba: its own locators, unchanged
        return False
    return True


install()
