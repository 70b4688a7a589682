"""The committed winter_subject figures are the ones the derivation script computes from the data."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from sagittal.params.presets import WINTER_SUBJECT_FIGURES
from tests.support import WINTER_DIR

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "derive_winter_subject.py"


def test_committed_figures_match_the_derivation_from_winter_tables() -> None:
    spec = importlib.util.spec_from_file_location("derive_winter_subject", SCRIPT)
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    derived = module.derive(WINTER_DIR)
    for name, value in derived.items():
        assert WINTER_SUBJECT_FIGURES[name] == pytest.approx(value, abs=5e-7), name
