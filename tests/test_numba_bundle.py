"""A NamedTuple as one reference for compiled code (sagittal._numba_bundle)."""

from __future__ import annotations

import gc
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import NamedTuple

import numba as nb
import numpy as np
import pytest

from sagittal._numba_bundle import Bundle, bundle, item


class Inner(NamedTuple):
    scale: float
    values: np.ndarray


class Outer(NamedTuple):
    count: int
    inner: Inner
    rows: np.ndarray
    items: tuple[np.ndarray, ...]
    mixed: tuple[np.ndarray, np.ndarray]


def _outer() -> Outer:
    return Outer(3, Inner(2.5, np.arange(4.0)), np.ones((2, 3)),
                 tuple(np.full(k + 1, float(k)) for k in range(4)), (np.zeros(2), np.arange(6).reshape(2, 3)))


@nb.njit
def _read(o, k):  # type: ignore[no-untyped-def]
    """What compiled code reads of an Outer, as a tuple or a bundle."""
    return (o.count, o.inner.scale * o.inner.values[k], o.rows.sum(), item(o.items, k).sum(),
            item(o.items, k).size)


@nb.njit
def _write(o, k, x):  # type: ignore[no-untyped-def]
    o.inner.values[k] = x
    o.rows[1, 2] = -x


@nb.njit(inline="always")
def _passed_on(o, k):  # type: ignore[no-untyped-def]
    return item(o.items, k)[0]


@nb.njit
def _nested_calls(o):  # type: ignore[no-untyped-def]
    total = 0.0
    for k in range(4):
        total += _passed_on(o, k)
    return total


def test_a_bundle_reads_as_its_namedtuple() -> None:
    value = _outer()
    packed = bundle(value)
    assert isinstance(packed, Bundle)
    for k in range(4):
        plain, bundled = _read(value, k), _read(packed, k)
        assert plain == bundled
        assert plain[3] == k * (k + 1) and plain[4] == k + 1
    assert _nested_calls(packed) == _nested_calls(value) == 0.0 + 1.0 + 2.0 + 3.0


def test_a_bundle_holds_the_namedtuples_arrays() -> None:
    value = _outer()
    packed = bundle(value)
    _write(packed, 2, 7.0)
    assert value.inner.values[2] == 7.0 and value.rows[1, 2] == -7.0


def test_a_bundle_keeps_the_arrays_it_borrows_alive() -> None:
    """The bundle's arrays are views without numba's reference count: the bundle holds their
    NamedTuple, so that they outlive every other reference to it."""
    expected = [_read(_outer(), k) for k in range(4)]
    packed = bundle(_outer())  # the only reference to this NamedTuple is the bundle's
    for _ in range(3):
        gc.collect()
        [np.full(64, -1.0) for _ in range(1000)]  # memory a freed array's would be reused for
    assert [_read(packed, k) for k in range(4)] == expected
    assert isinstance(packed.owner, Outer)


@nb.njit
def _item_of(items, c):  # type: ignore[no-untyped-def]
    return item(items, c)[0]


@pytest.mark.parametrize("c", range(4))
def test_item_reads_the_entry_at_a_run_time_index(c: int) -> None:
    items = tuple(np.array([10.0 * k]) for k in range(4))
    assert _item_of(items, c) == 10.0 * c


def test_a_cached_function_of_a_bundle_loads_from_the_cache(tmp_path: Path) -> None:
    """numba's StructRef types are keyed by their fields, so that a cached function of a bundle is
    found again by another process (not compiled again)."""
    module = tmp_path / "bundled_probe.py"
    module.write_text(textwrap.dedent('''
        from typing import NamedTuple
        import numba, numpy as np
        from sagittal._numba_bundle import bundle

        class Pair(NamedTuple):
            a: np.ndarray
            b: float

        @numba.njit(cache=True)
        def total(p):
            return p.a.sum() + p.b

        def run():
            value = bundle(Pair(np.arange(3.0), 0.5))
            assert total(value) == 3.5
            return sum(total.stats.cache_hits.values()), sum(total.stats.cache_misses.values())
    '''), encoding="utf-8")
    script = (f"import sys; sys.path.insert(0, {str(tmp_path)!r}); import bundled_probe; "
              "print(*bundled_probe.run())")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    runs = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                           env=env).stdout.split() for _ in range(2)]
    assert runs[0] == ["0", "1"]  # compiled and saved
    assert runs[1] == ["1", "0"]  # loaded



def test_only_sagittals_namedtuples_reach_the_cached_constructor() -> None:
    """A NamedTuple other processes cannot import (this test's) is bundled by the per-process
    constructor, so that the on-disk index of the cached one stays loadable everywhere."""
    from sagittal._numba_bundle import _MAKERS
    from sagittal.sim.compiled_controller import controller_state

    bundle(_outer())
    bundle(controller_state(2))
    cached = [str(sig) for sig in _MAKERS[True].signatures]
    assert any("ControllerState" in sig for sig in cached)
    assert not any("Outer" in sig for sig in cached)
    assert any("Outer" in str(sig) for sig in _MAKERS[False].signatures)
