"""The two-arc heel strike from Winter's angles and from its soft-touchdown gait, and the walk on each.

Run as ``python scripts/heel_strike_starts.py [--walk]``.

For each gait — the heel-strike problem (:func:`sagittal.synthesis.problem.heel_strike_problem`)
solved from the guess (the shipped gait), from its soft-touchdown gait (``start="touchdown"``), and
from the touchdown gait with the heel's horizontal approach bounded at 0.5 m/s as on the ellipse —
prints the objective, the iterations and solve time, the leg angles' and moments' RMS from
Winter's (:func:`sagittal.synthesis.evaluation.human_likeness`) and the landing sole's height
above the floor before the strike (how early a few millimetres of error land it). With ``--walk``
each gait is written to a temporary gait folder and walked (10 cycles, noise seed 0): undisturbed,
the paper's scenario, and the heavier model and the delay each alone; per walk the status, its end
and the worse leg's ankle RMS from the third cycle.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from sagittal.control.tracking import leg_joint_errors
from sagittal.model.contact import lowest_sole_point
from sagittal.synthesis.evaluation import human_likeness
from sagittal.synthesis.gait_folder import load_gait, write_gait_folder
from sagittal.synthesis.problem import GaitProblem, GaitSolution, heel_strike_problem, solve_gait

#: Label → (the problem's change, the start).
GAITS = {"guess (shipped)": ({}, "guess"), "touchdown": ({}, "touchdown"),
         "touchdown, approach 0.5": ({"heel_approach_m_s": 0.5}, "touchdown")}
#: Before the strike [s], where the landing sole's height is printed.
BEFORE_S = (0.02, 0.05)
#: Walk label → WalkConfig fields.
WALKS = {"undisturbed": {"disturbances": "none"}, "paper": {},
         "heavier model alone": {"disturbances": "none", "mass_mismatch": 0.1},
         "5 ms delay alone": {"disturbances": "none", "sensor_delay_ms": 5.0}}


def _sole_heights_mm(solution: GaitSolution, folder: Path) -> list[float]:
    """The left (landing) sole's lowest point above the floor at BEFORE_S before the strike [mm]."""
    gait = load_gait(folder)
    model = solution.problem.model
    strike = 0.5 * gait.period_s
    return [1e3 * float(lowest_sole_point(model, gait.motion(strike - dt)[0], "left")[0][1])
            for dt in BEFORE_S]


def _walk(folder: Path, fields: dict[str, object]) -> str:
    from sagittal.sim.walk_setup import WalkConfig, run_walk

    record = run_walk(WalkConfig(gait=str(folder), cycles=10, seed=0, **fields))  # type: ignore[arg-type]
    late = record.time_s >= 2.0 * record.period_s
    if record.status != "COMPLETED" or not late.any():
        return f"{record.status} at {record.time_s[-1]:.2f} s"
    errors = np.degrees(leg_joint_errors(record.q[:, late], record.q_desired[:, late]))
    ankle = np.sqrt(np.mean(errors[[0, 3]] ** 2, axis=1)).max()
    return f"{record.status}, ankle {ankle:.2f} deg"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--walk", action="store_true", help="walk each gait too (a few minutes each)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, (change, start)) in enumerate(GAITS.items()):
            problem: GaitProblem = replace(heel_strike_problem("two_arc"), **change)
            s = solve_gait(problem, start=start)
            if not s.success:
                print(f"{label}: not converged ({s.status})")
                continue
            folder = write_gait_folder(s, Path(tmp) / f"gait{i}", {"objective": s.objective},
                                       {"sole": "two_arc"}, figures=False)
            h = human_likeness(s)
            a, m = h.angle_rms_deg, h.moment_rms_Nm_per_kg
            heights = ", ".join(f"{mm:.1f} mm at {1e3 * dt:.0f} ms" for mm, dt in
                                zip(_sole_heights_mm(s, folder), BEFORE_S, strict=True))
            print(f"{label}: objective {s.objective:.2f}, {s.iterations} iterations "
                  f"({'+'.join(map(str, s.passes))}), {s.solve_s:.0f} s; angles hip/knee/ankle "
                  f"{a['hip']:.2f}/{a['knee']:.2f}/{a['ankle']:.2f} deg, moments "
                  f"{m['hip']:.2f}/{m['knee']:.2f}/{m['ankle']:.2f} N.m/kg; landing sole {heights} "
                  "before the strike", flush=True)
            if args.walk:
                for name, fields in WALKS.items():
                    print(f"  walk, {name}: {_walk(folder, fields)}", flush=True)


if __name__ == "__main__":
    main()
