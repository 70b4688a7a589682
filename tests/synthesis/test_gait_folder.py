"""The gait folder: complete, read back exactly, a reference motion with exact rates."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from sagittal.errors import DataFileError
from sagittal.synthesis.gait_folder import load_gait, write_gait_folder


@pytest.fixture(scope="module")
def folder(default_gait, tmp_path_factory):  # type: ignore[no-untyped-def]
    return write_gait_folder(default_gait, tmp_path_factory.mktemp("g") / "gait", {"status": "x"})


def test_folder_holds_what_the_summary_lists(folder) -> None:  # type: ignore[no-untyped-def]
    summary = json.loads((folder / "summary.json").read_text())
    assert sorted(summary["files"]) == sorted(p.name for p in folder.iterdir())
    meta = tomllib.loads((folder / "gait.toml").read_text())
    assert [p["name"] for p in meta["phases"]] == ["double", "single"]


def test_read_back_is_exact_and_the_motion_interpolates_the_points(default_gait, folder) -> None:  # type: ignore[no-untyped-def]
    gait = load_gait(folder)
    q = np.hstack([p.q for p in default_gait.phases])
    assert np.array_equal(gait.q, q)
    assert np.array_equal(gait.tau, np.hstack([p.tau for p in default_gait.phases]))
    ss = default_gait.phases[1]
    qm, vm, am = gait.motion(ss.time_s[1:-1])
    np.testing.assert_allclose(qm, ss.q[:, 1:-1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(vm, ss.v[:, 1:-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(am, ss.a[:, 1:-1], rtol=0, atol=1e-7)
    # Rates are the derivatives of the interpolant (central differences between the points).
    t = np.linspace(0.01, 0.97, 37)
    d = 1e-6
    qp, _, _ = gait.motion(t + d)
    qn, _, _ = gait.motion(t - d)
    _, v, _ = gait.motion(t)
    np.testing.assert_allclose((qp - qn) / (2 * d), v, atol=1e-6)
    # Periodic: one stride later the same, moved forward by the stride.
    q1, _, _ = gait.motion(t + gait.period_s)
    q1[0] -= gait.stride_length_m
    np.testing.assert_allclose(q1, gait.motion(t)[0], atol=1e-12)


def test_a_folder_that_is_not_a_gait_is_named(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(DataFileError, match=r"gait\.toml"):
        load_gait(tmp_path)
