"""numba's cache of the compiled kernels: cold before the first call, warm after; compile time
measured apart."""

from __future__ import annotations

from pathlib import Path

import pytest

from sagittal.cli import main
from sagittal.sim import kernel_cache
from tests.support.probe_module import compiled_probe


def test_a_kernel_is_cold_until_compiled_and_its_compile_time_is_measured(tmp_path: Path) -> None:
    module = compiled_probe(tmp_path, "sagittal_cache_probe")
    assert kernel_cache.kernels_cold((module.twice,))
    with kernel_cache.compile_seconds() as spent:
        assert module.twice(2.0) == 4.0
    assert spent[0] > 0.0
    assert not kernel_cache.kernels_cold((module.twice,))
    with kernel_cache.compile_seconds() as again:
        module.twice(3.0)
    assert again[0] == 0.0  # no compilation on a second call


def test_the_walk_says_it_is_compiling_before_it_starts(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(kernel_cache, "walk_kernels_cold", lambda plant="contact", engine="python": True)

    def stop(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt  # the note has been printed by now: no need to walk

    monkeypatch.setattr("sagittal.sim.walk_setup.run_walk", stop)
    assert main(["walk", "-o", str(tmp_path / "w")]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith("sagittal walk: compiling the numba kernels")


def test_a_walk_warms_the_kernels_its_plant_calls() -> None:
    """After a walk on the contact plant its step is in numba's cache: the note is not printed
    again (it was checked on kernels no walk calls any more, and printed on every run)."""
    from sagittal.sim.walk_setup import WalkConfig, run_walk

    config = WalkConfig(cycles=1)
    run_walk(config)
    assert not kernel_cache.walk_kernels_cold("contact")
    assert config.engine == "compiled" and not kernel_cache.walk_kernels_cold("contact", config.engine)
