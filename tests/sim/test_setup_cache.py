"""The walk's set-up cache: keyed by what the set-up reads, and a cached set-up walks the same walk."""

from __future__ import annotations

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
