"""Gaits at speeds 0.8 … 1.8 m/s, warm-started in sequence from Winter's speed, tabulated.

Run as ``python scripts/synthesis_speeds.py [--sole two_arc|ellipse]``: the default problem
(two-arc sole) at 1.41 m/s from the cold guess, then up (1.6, 1.8) and down (1.2, 1.0, 0.8)
each from its neighbour; per speed the stride, IPOPT's status, iterations (and per solve),
solve time and the human-likeness figures of :func:`sagittal.synthesis.evaluation.human_likeness`.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

from sagittal.model.planar import FullModel
from sagittal.params.presets import winter_subject
from sagittal.synthesis.checks import consistency
from sagittal.synthesis.evaluation import human_likeness
from sagittal.synthesis.problem import GaitProblem, GaitSolution, solve_gait
from sagittal.synthesis.soles import SOLES, with_sole
from sagittal.synthesis.targets import gait_timing

SEQUENCE = ((1.41, None), (1.6, 1.41), (1.8, 1.6), (1.2, 1.41), (1.0, 1.2), (0.8, 1.0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sole", choices=SOLES, default="two_arc")
    args = parser.parse_args()
    model = FullModel(with_sole(winter_subject(), args.sole))
    done: dict[float, GaitSolution] = {}
    print(f"{'V m/s':>6}{'L m':>7}{'T s':>7} {'status':<28}{'iter':>6} {'passes':<14}{'solve s':>8}"
          f"{'EOM N':>9}  angles° h/k/a    GRF BW x/y (r)           moments N·m/kg h/k/a")
    for speed, start in SEQUENCE:
        problem = GaitProblem(model, gait_timing(speed))
        s = solve_gait(problem, warm_start=done.get(start) if start else None)
        done[speed] = s
        line = (f"{speed:>6.2f}{problem.timing.stride_length_m:>7.3f}{problem.timing.period_s:>7.3f} "
                f"{s.status:<28}{s.iterations:>6} {'+'.join(map(str, s.passes)):<14}{s.solve_s:>8.1f}")
        if s.success:
            h = human_likeness(s)
            a, g, r, m = h.angle_rms_deg, h.grf_rms_bw, h.grf_correlation, h.moment_rms_Nm_per_kg
            line += (f"{consistency(s).equation_of_motion_N:>9.1e}  "
                     f"{a['hip']:.2f}/{a['knee']:.2f}/{a['ankle']:.2f}  {g['horizontal']:.3f}/"
                     f"{g['vertical']:.3f} ({r['horizontal']:.3f}/{r['vertical']:.3f})"
                     f"  {m['hip']:.2f}/{m['knee']:.2f}/{m['ankle']:.2f}")
        print(line, flush=True)


if __name__ == "__main__":
    main()
