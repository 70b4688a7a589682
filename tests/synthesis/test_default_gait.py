"""The shipped default gait: read without CasADi, consistent with the model, current."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

import sagittal as sg
from sagittal.model.contact import FootContact, constraint_jacobian
from sagittal.synthesis.gait_folder import default_gait as shipped_gait
from sagittal.synthesis.targets import gait_timing


def test_loads_without_casadi() -> None:
    code = ("import sys; sys.modules['casadi'] = None\n"
            "from sagittal.synthesis.gait_folder import default_gait\n"
            "g = default_gait()\n"
            "print(g.q.shape[0], sys.modules['casadi'] is not None)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["13", "False"]


def test_is_winters_stride_and_satisfies_the_projects_equation_of_motion() -> None:
    gait = shipped_gait()
    timing = gait_timing()
    assert np.isclose(gait.period_s, timing.period_s) and gait.stride_length_m == timing.stride_length_m
    model = sg.FullModel(sg.presets.winter_subject())
    refs = gait.metadata["contact"]["reference_x_m"]
    D = model.torque_distribution()
    worst = 0.0
    for j, phase in enumerate(gait.phase):
        feet = ("right", "left") if phase == "double" else ("right",)
        contacts = [FootContact(s, "rolling", (refs[s], 0.0)) for s in feet]  # type: ignore[arg-type]
        lam = np.concatenate([gait.forces[0 if s == "right" else 1, :, j] for s in feet])
        q, v, a = gait.q[:, j], gait.v[:, j], gait.a[:, j]
        r = model.generalized_inverse_dynamics(q, v, a) - D @ gait.tau[:, j] - constraint_jacobian(
            model, q, contacts).T @ lam
        worst = max(worst, float(np.abs(r).max()))
    assert worst <= 1e-6


def test_is_what_the_default_problem_solves_to(default_gait) -> None:  # type: ignore[no-untyped-def]
    shipped = shipped_gait()
    fresh = np.hstack([p.q for p in default_gait.phases])
    assert shipped.q.shape == fresh.shape, "regenerate: python scripts/regenerate_default_gait.py"
    np.testing.assert_allclose(shipped.q, fresh, atol=1e-5,
                               err_msg="the shipped gait is stale: python scripts/regenerate_default_gait.py")
