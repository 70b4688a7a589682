"""numba's on-disk cache of the walk's compiled kernels: is it warm, and how long compiling took.

The compiled kernels (``@numba.njit(cache=True)``) are compiled on their first call on a
machine (about a minute and a half for the Python walk's, three minutes with the compiled walk's
loop), and loaded from numba's cache after that. A command says so before it starts
(:func:`walk_kernels_cold`), and a run's wall time counts compiling apart (:func:`compile_seconds`).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from numba.core import event

from sagittal.sim import contact_plant, integrator

__all__ = ["compile_seconds", "kernels_cold", "walk_kernels_cold"]


def kernels_cold(dispatchers: tuple[Any, ...]) -> bool:
    """Whether any of ``dispatchers`` (numba functions compiled with ``cache=True``) has no
    current entry in numba's cache, so that its first call will compile it.

    numba keeps no public query for this: the cache's index is read as numba itself reads it
    (an index whose source stamp is stale counts as empty). If that ever fails, the answer is
    False: the question only decides whether a note is printed.
    """
    try:
        return any(not d._cache._cache_file._load_index() for d in dispatchers)
    except Exception:  # a private numba interface that changed: no note, no failure
        return False


def walk_kernels_cold(plant: str = "contact", engine: str = "python") -> bool:
    """:func:`kernels_cold` of the kernels a walk on ``plant`` calls: the honest contact plant's
    step (``"contact"``), or the welded plant's step and its contact checks (``"welded"``); the
    step takes most of the compile time. With ``engine="compiled"`` the compiled walk's loop
    (:func:`~sagittal.sim.compiled_walk.walk_loop`) too."""
    if engine == "compiled":
        from sagittal.sim.compiled_walk import walk_loop

        return kernels_cold((contact_plant.contact_step_into, walk_loop))
    if plant == "contact":
        return kernels_cold((contact_plant.contact_step_into,))
    return kernels_cold((integrator.step, integrator.contact_flags))


@contextmanager
def compile_seconds() -> Iterator[list[float]]:
    """Measure the time numba spends compiling (or loading from its cache) inside the block.

    Yields a one-element list whose value is the seconds spent, filled in when the block ends
    (nested compilations counted once: numba's own timing listener).
    """
    spent = [0.0]
    with event.install_timer("numba:compile", lambda seconds: spent.__setitem__(0, seconds)):
        yield spent
