"""Test-wide fixtures."""

from __future__ import annotations

import os
import sys

import pytest

# Every test makes its walk's set-up afresh (a test may patch what the set-up calls), and the suite
# writes nothing into the user's cache; tests/sim/test_setup_cache.py points it at a folder of its own.
os.environ["SAGITTAL_SETUP_CACHE"] = "off"


@pytest.fixture(autouse=True)
def _close_figures():  # type: ignore[no-untyped-def]
    """Plot functions return open figures; close them after every test (workers run many)."""
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
