"""The walk's set-up cache: keyed by what the set-up reads, and a cached set-up walks the same walk."""

from __future__ import annotations

import gc
import pickle
from pathlib import Path

import numpy as np
import pytest

from sagittal.sim import setup_cache
from sagittal.sim.walk_setup import WalkConfig, run_walk, walk_parts


def test_the_key_follows_the_set_up_settings_and_not_the_loops() -> None:
    base = setup_cache.setup_key(WalkConfig(disturbances="none"))
    for loop_only in ({"cycles": 3}, {"seed": 4, "noise_deg": 0.1}, {"push_N_s": 5.0}, {"engine": "python"}):
        assert setup_cache.setup_key(WalkConfig(disturbances="none", **loop_only)) == base, loop_only
    for set_up in ({"mass_mismatch": 0.1}, {"sensor_delay_ms": 5.0}, {"bandwidth_hz": 7.0},
                   {"initial_error_deg": 1.0}, {"foot": "flat"}, {"calibrate_mass": True}):
        assert setup_cache.setup_key(WalkConfig(disturbances="none", **set_up)) != base, set_up


def test_the_cache_is_off_when_asked(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("SAGITTAL_SETUP_CACHE", "off")
    assert setup_cache.cache_folder() is None
    monkeypatch.setenv("SAGITTAL_SETUP_CACHE", str(tmp_path))
    assert setup_cache.cache_folder() == tmp_path


@pytest.mark.slow
def test_a_cached_set_up_walks_the_walk_a_fresh_one_walks(monkeypatch: pytest.MonkeyPatch,
                                                          tmp_path: Path) -> None:
    """The first run stores its set-up and the second loads it (not made: the maker is not called);
    both walk the same record. A broken file is made again."""
    monkeypatch.setenv("SAGITTAL_SETUP_CACHE", str(tmp_path))
    config = WalkConfig(cycles=1)
    fresh = run_walk(config)
    (stored,) = tmp_path.glob("*.pickle")

    def never() -> None:
        raise AssertionError("the set-up was made again")

    loaded = setup_cache.cached_setup(config, never)
    assert loaded[0].total_mass_kg == walk_parts(config).plant.total_mass_kg
    again = run_walk(config)
    np.testing.assert_array_equal(again.q, fresh.q)
    np.testing.assert_array_equal(again.tau_Nm, fresh.tau_Nm)
    assert again.events == fresh.events
    stored.write_bytes(b"not a pickle")
    np.testing.assert_array_equal(run_walk(config).q, fresh.q)
    assert stored.read_bytes() != b"not a pickle"


def _counting() -> tuple[list[int], object]:
    """A maker of small set-ups (a dict of the call's number) and its calls."""
    calls: list[int] = []

    def make() -> dict[str, int]:
        calls.append(len(calls))
        return {"made": len(calls)}

    return calls, make


def test_a_shared_set_up_is_loaded_once_while_its_file_stays(monkeypatch: pytest.MonkeyPatch,
                                                             tmp_path: Path) -> None:
    """Shared callers get the objects loaded first, until the file changes (then read again);
    other callers get objects of their own, read from the file each time."""
    monkeypatch.setenv("SAGITTAL_SETUP_CACHE", str(tmp_path))
    config, (calls, make) = WalkConfig(cycles=1, seed=101), _counting()
    assert setup_cache.cached_setup(config, make, shared=True) == {"made": 1}  # made and stored
    first = setup_cache.cached_setup(config, make, shared=True)  # read and kept
    assert setup_cache.cached_setup(config, make, shared=True) is first
    own = setup_cache.cached_setup(config, make)
    assert own == first and own is not first
    (stored,) = tmp_path.glob("*.pickle")
    stored.write_bytes(pickle.dumps({"made": "elsewhere", "longer": True}))
    again = setup_cache.cached_setup(config, make, shared=True)
    assert again == {"made": "elsewhere", "longer": True}
    assert setup_cache.cached_setup(config, make, shared=True) is again
    assert calls == [0]


def test_the_loaded_set_ups_are_bounded(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """Past KEEP_LOADED other set-ups, the first is read again."""
    monkeypatch.setenv("SAGITTAL_SETUP_CACHE", str(tmp_path))
    configs = [WalkConfig(cycles=1, bandwidth_hz=4.0 + k) for k in range(setup_cache.KEEP_LOADED + 1)]
    _, make = _counting()
    for config in configs:
        setup_cache.cached_setup(config, make)  # stored
    first = setup_cache.cached_setup(configs[0], make, shared=True)
    assert setup_cache.cached_setup(configs[0], make, shared=True) is first
    for config in configs[1:]:
        setup_cache.cached_setup(config, make, shared=True)
    again = setup_cache.cached_setup(configs[0], make, shared=True)
    assert again == first and again is not first


def test_with_the_cache_off_a_shared_set_up_is_made_every_time(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SAGITTAL_SETUP_CACHE", "off")
    calls, make = _counting()
    config = WalkConfig(cycles=1)
    assert setup_cache.cached_setup(config, make, shared=True) == {"made": 1}
    assert setup_cache.cached_setup(config, make, shared=True) == {"made": 2}
    assert calls == [0, 1]


class _Thing:
    """An object to derive from (weakly referable)."""


def _derive(a: _Thing, b: _Thing) -> list[int]:
    return [id(a), id(b)]


def test_a_derived_value_is_made_once_per_objects_and_goes_with_them() -> None:
    a, b = _Thing(), _Thing()
    value = setup_cache.derived(_derive, a, b)
    assert setup_cache.derived(_derive, a, b) is value
    assert setup_cache.derived(_derive, b, a) == [id(b), id(a)]  # other objects (their order), another value
    key = (id(_derive), id(a), id(b))
    assert key in setup_cache._derived
    del a
    gc.collect()
    assert key not in setup_cache._derived
