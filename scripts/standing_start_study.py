"""The start from standing on rolling feet under the paper's scenario: the standing phase's
support (sagittal.synthesis.start.StartProblem's notes) against the walk from it.

``python scripts/standing_start_study.py solve FOLDER [--spread-mm S] [--margin-mm M]
[--tilt-deg T] [--stance-tilt-deg R] [--unload-s U] [--warm FROM]`` solves the start with the
feet rolled apart while standing (warm-started from FROM, default the shipped start; 5–10 min),
into FOLDER. ``python scripts/standing_start_study.py walk FOLDER [--disturbances paper|none]
[--cycles N] [--calibrate-mass]`` walks it (the Python loop) and prints the events and the
largest joint error in each half second from the start.

The walk's set-up reads the shipped start (:func:`~sagittal.synthesis.start_folder.rolling_start`);
this study swaps in FOLDER's for its own runs (with the set-up cache off, so that nothing it makes
is stored as the shipped start's).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
from unittest import mock

import numpy as np


def solve(args: argparse.Namespace) -> None:
    from sagittal.synthesis.start import default_start_problem, solve_start
    from sagittal.synthesis.start_folder import load_start, rolling_start, write_start_folder

    stance = None if args.stance_tilt_deg is None else math.radians(args.stance_tilt_deg)
    problem = dataclasses.replace(default_start_problem(), standing_tilt_rad=math.radians(args.tilt_deg),
                                  stance_tilt_rad=stance, standing_spread_m=args.spread_mm * 1e-3,
                                  standing_margin_m=args.margin_mm * 1e-3, unload_s=args.unload_s)
    warm = rolling_start() if args.warm is None else load_start(args.warm)
    solution = solve_start(problem, max_iterations=args.iterations, warm_start=warm)
    write_start_folder(solution, args.folder, {"status": solution.status, "iterations": solution.iterations,
                                               "objective": solution.objective})
    print(f"{solution.status}: {solution.iterations} iterations, objective {solution.objective:.4f}"
          f" -> {args.folder}")


def walk(args: argparse.Namespace) -> None:
    os.environ["SAGITTAL_SETUP_CACHE"] = "off"
    from sagittal.control.mass_calibration import REST_WEIGHING_S
    from sagittal.sim import walk_setup
    from sagittal.synthesis.start_folder import load_start

    plan = load_start(args.folder)
    config = walk_setup.WalkConfig(start="standing", disturbances=args.disturbances, cycles=args.cycles,
                                   calibrate_mass=args.calibrate_mass, engine="python")
    with mock.patch.object(walk_setup, "rolling_start", lambda: plan):
        record = walk_setup.run_walk(config)
    t0 = record.time_s[0]
    print(f"{record.status} {record.reason}")
    if "mass_calibration" in record.metrics:
        print("mass calibration:", record.metrics["mass_calibration"])
    print("events:", ", ".join(f"{e.kind} {e.side} {e.time_s - t0:.3f}" for e in record.events
                               if e.kind in ("toe_off", "heel_strike"))[:600])
    hold = REST_WEIGHING_S if args.calibrate_mass else 0.0  # (to a sample: with_synthesized_start)
    later = record.time_s >= t0 + hold + plan.duration_s + 2 * record.period_s  # the join's third cycle on
    if record.status == "COMPLETED" and later.any():
        signed = np.degrees(record.q[3:9] - record.q_desired[3:9])[:, later]
        rms = np.sqrt(np.mean(signed**2, axis=1))
        trunk = np.degrees(record.q[2] - record.q_desired[2])[later]
        print(f"from the join's third cycle: ankle RMS {rms[2]:.2f}/{rms[5]:.2f}°, knee"
              f" {rms[1]:.2f}/{rms[4]:.2f}° (right/left), trunk error"
              f" {trunk.min():+.2f} … {trunk.max():+.2f}°")
    errors = np.degrees(np.abs(record.q[3:9] - record.q_desired[3:9]))
    for start in np.arange(0.0, record.time_s[-1] - t0, 0.5):
        within = (record.time_s - t0 >= start) & (record.time_s - t0 < start + 0.5)
        print(f"  {start:4.1f}–{start + 0.5:4.1f} s: largest leg joint error {errors[:, within].max():7.2f}°")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solve")
    s.add_argument("folder")
    s.add_argument("--spread-mm", type=float, default=80.0)
    s.add_argument("--margin-mm", type=float, default=15.0)
    s.add_argument("--tilt-deg", type=float, default=20.0)
    s.add_argument("--stance-tilt-deg", type=float, default=None)
    s.add_argument("--unload-s", type=float, default=0.25)
    s.add_argument("--warm", default=None)
    s.add_argument("--iterations", type=int, default=1500)
    w = sub.add_parser("walk")
    w.add_argument("folder")
    w.add_argument("--disturbances", default="paper", choices=("paper", "none"))
    w.add_argument("--cycles", type=int, default=4)
    w.add_argument("--calibrate-mass", action="store_true")
    args = parser.parse_args()
    solve(args) if args.command == "solve" else walk(args)


if __name__ == "__main__":
    main()
