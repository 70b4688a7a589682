"""Regenerate the shipped default gait (sagittal.synthesis.gait_folder.DEFAULT_GAIT_DIR).

``python scripts/regenerate_default_gait.py``: solves the default problem (Winter's subject and
speed, the two-arc sole, default weights; :func:`sagittal.synthesis.problem.default_problem`)
and writes its gait folder (CSV, TOML, summary; no figures) as package data.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

from sagittal.synthesis.checks import consistency
from sagittal.synthesis.evaluation import human_likeness
from sagittal.synthesis.gait_folder import DEFAULT_GAIT_DIR, write_gait_folder
from sagittal.synthesis.problem import default_problem, solve_gait

if __name__ == "__main__":
    solution = solve_gait(default_problem())
    if not solution.success:
        raise SystemExit(f"not converged: {solution.status}")
    summary = {"status": solution.status, "iterations": solution.iterations,
               "schedule_passes": list(solution.passes), "objective": solution.objective,
               "objective_terms": solution.objective_terms, "consistency": consistency(solution).as_dict(),
               "human_likeness": human_likeness(solution).as_dict(), "sole": "two_arc"}
    path = write_gait_folder(solution, DEFAULT_GAIT_DIR, summary, {"sole": "two_arc"}, figures=False)
    print(f"wrote {path} ({solution.iterations} iterations, {solution.solve_s:.1f} s)")
