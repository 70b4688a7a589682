"""Regenerate the shipped synthesized gaits (sagittal.synthesis.gait_folder's DEFAULT_GAIT_DIR,
HEEL_STRIKE_GAIT_DIR and ELLIPSE_HEEL_STRIKE_GAIT_DIR) and the start from standing
(sagittal.synthesis.start_folder's ROLLING_START_DIR).

``python scripts/regenerate_default_gait.py [default|heel_strike|ellipse_heel_strike|start]`` (all
without an argument, in that order): solves the default problem (Winter's subject and speed, the
two-arc sole, default weights; :func:`sagittal.synthesis.problem.default_problem`) with its soft
touchdown, the same problem landing in a plastic heel strike at ``HEEL_STRIKE_M_S``, and that heel
strike on the ellipse soles (:func:`sagittal.synthesis.problem.heel_strike_problem`), and writes
each gait folder (CSV, TOML, summary; no figures) as package data; ``start`` solves the start from
standing into the shipped heel-strike gait (:func:`sagittal.synthesis.start.default_start_problem`;
regenerate it after ``heel_strike``). IPOPT's path depends on the BLAS threads' rounding: the
shipped start was solved with ``OMP_NUM_THREADS=2 python scripts/regenerate_default_gait.py
start`` (1404 iterations); with one thread (this script's default) the same problem stops at its
iteration limit.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")

from sagittal.synthesis.checks import consistency
from sagittal.synthesis.evaluation import human_likeness
from sagittal.synthesis.gait_folder import (
    DEFAULT_GAIT_DIR,
    ELLIPSE_HEEL_STRIKE_GAIT_DIR,
    HEEL_STRIKE_GAIT_DIR,
    write_gait_folder,
)
from sagittal.synthesis.problem import GaitProblem, default_problem, heel_strike_problem, solve_gait
from sagittal.synthesis.start import solve_start
from sagittal.synthesis.start_folder import ROLLING_START_DIR, write_start_folder

GAITS = {"default": (DEFAULT_GAIT_DIR, default_problem, "two_arc"),
         "heel_strike": (HEEL_STRIKE_GAIT_DIR, lambda: heel_strike_problem("two_arc"), "two_arc"),
         "ellipse_heel_strike": (ELLIPSE_HEEL_STRIKE_GAIT_DIR, lambda: heel_strike_problem("ellipse"),
                                 "ellipse")}


def regenerate_start() -> None:
    solution = solve_start()
    if not solution.success:
        raise SystemExit(f"start: not converged: {solution.status}")
    summary = {"status": solution.status, "iterations": solution.iterations,
               "schedule_passes": list(solution.passes), "solve_s": solution.solve_s,
               "objective": solution.objective, "objective_terms": solution.objective_terms,
               "first_step_m": solution.first_step_m, "consistency": consistency(solution).as_dict()}
    path = write_start_folder(solution, ROLLING_START_DIR, summary)
    print(f"wrote {path} ({solution.iterations} iterations, {solution.solve_s:.1f} s)")


def regenerate(name: str) -> None:
    if name == "start":
        regenerate_start()
        return
    folder, make_problem, sole = GAITS[name]
    problem: GaitProblem = make_problem()
    solution = solve_gait(problem)
    if not solution.success:
        raise SystemExit(f"{name}: not converged: {solution.status}")
    summary = {"status": solution.status, "iterations": solution.iterations,
               "schedule_passes": list(solution.passes), "objective": solution.objective,
               "objective_terms": solution.objective_terms, "consistency": consistency(solution).as_dict(),
               "human_likeness": human_likeness(solution).as_dict(), "sole": sole,
               "heel_strike_m_s": problem.heel_strike_m_s}
    if problem.heel_approach_m_s != float("inf"):
        summary["heel_approach_m_s"] = problem.heel_approach_m_s
    path = write_gait_folder(solution, folder, summary, {"sole": sole}, figures=False)
    print(f"wrote {path} ({solution.iterations} iterations, {solution.solve_s:.1f} s)")


if __name__ == "__main__":
    known = [*GAITS, "start"]
    names = sys.argv[1:] or known
    unknown = [n for n in names if n not in known]
    if unknown:
        raise SystemExit(f"unknown gait {unknown[0]!r}: expected one of {', '.join(known)}")
    for n in names:
        regenerate(n)
