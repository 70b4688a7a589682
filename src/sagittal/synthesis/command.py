"""``sagittal synthesize``: its argument parser and its runner.

:func:`add_parser` registers the subcommand on the CLI's subparsers; :func:`run` executes it.
CasADi (the optional ``synthesis`` extra) is imported only here, when the command runs, so that
the rest of the CLI never needs it. A solve that does not converge prints IPOPT's status and the
last iterate's residuals and returns 1, writing nothing; bad input is a
:class:`~sagittal.errors.SagittalError` (the CLI's one line, exit 2) raised before the solve.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

from sagittal.errors import ParameterError, SagittalError
from sagittal.synthesis.soles import SOLES
from sagittal.synthesis.targets import TRUNK_SETTINGS

__all__ = ["INSTALL_HINT", "add_parser", "parse_weights", "run"]

INSTALL_HINT = "CasADi is not installed: pip install 'sagittal[synthesis]' (or pip install casadi)"


class MissingDependency(SagittalError):
    """An optional dependency the command needs is not installed."""


def add_parser(sub: Any, add_body_options: Any) -> argparse.ArgumentParser:
    """Register ``synthesize`` on the CLI's subparsers (``add_body_options`` adds --preset/--params)."""
    p: argparse.ArgumentParser = sub.add_parser(
        "synthesize", help="a human gait on the rolling feet by direct collocation (CasADi/IPOPT) into a "
                           "gait folder: CSV + TOML, summary, figures against Winter")
    add_body_options(p)
    p.add_argument("--speed", type=float, help="mean speed [m/s] (default Winter's, 1.433); stride and "
                                               "cadence scale with its square root")
    p.add_argument("--sole", choices=SOLES, default="two_arc", help="sole of both feet (default two_arc)")
    p.add_argument("--optimise-sole", action="store_true",
                   help="fit the sole's three shape parameters (both feet alike, within stated bounds) too")
    p.add_argument("--trunk", choices=TRUNK_SETTINGS, default="upright",
                   help="the trunk tracked: upright (the paper's controller) or Winter's ½HAT angle "
                        "(its half-stride-periodic part); the hips follow it (default upright)")
    p.add_argument("--friction", type=float, default=0.6, help="friction coefficient μ (default 0.6)")
    p.add_argument("--heel-strike", type=float, default=0.0, metavar="M_S",
                   help="land in a plastic heel strike, the heel coming down at M_S m/s (default 0: a soft, "
                        "tangential touchdown)")
    p.add_argument("--heel-approach", type=float, default=math.inf, metavar="M_S",
                   help="with --heel-strike: the heel's horizontal speed at most M_S m/s over the last "
                        "15 %% of the swing too, so that an early strike lands on a heel nearly at rest "
                        "(default: bounded only at the strike; the shipped ellipse gait uses 0.5)")
    p.add_argument("--start", choices=("guess", "touchdown"), default="guess",
                   help="with --heel-strike, where the solve starts: Winter's angles (guess, default) or the "
                        "same problem's soft-touchdown gait, solved first (touchdown: on the two-arc sole a "
                        "better local minimum, objective 5.45 against 13.36)")
    p.add_argument("--weights", type=str, metavar="NAME=VALUE,...",
                   help="objective weights, e.g. angles=1,forces=1,moments=1,trunk=1,torque=1e-3 "
                        "(names of sagittal.synthesis.problem.Weights)")
    p.add_argument("--max-iterations", type=int, default=1000, help="IPOPT's iteration limit (default 1000)")
    p.add_argument("--quiet", action="store_true", help="no IPOPT iteration table")
    p.add_argument("-o", "--output", type=Path, default=Path("out/gait"),
                   help="gait folder (default out/gait)")
    return p


def parse_weights(text: str | None) -> dict[str, float]:
    """``"angles=1,forces=2"`` → {"angles": 1.0, "forces": 2.0}; names are checked by Weights.

    Raises
    ------
    ParameterError
        A malformed item or value.
    """
    from dataclasses import fields

    from sagittal.synthesis.problem import Weights

    known = {f.name for f in fields(Weights)}
    out: dict[str, float] = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in known:
            raise ParameterError("--weights", item, f"NAME=VALUE with NAME one of {', '.join(sorted(known))}")
        try:
            out[name] = float(value)
        except ValueError:
            raise ParameterError(f"weights.{name}", value, "a number >= 0") from None
    return out


def _sole_parameters(solution: Any) -> dict[str, float]:
    """The soles' shape parameters of the solution's model (fitted or given) [m]."""
    sole = solution.problem.model.body.right_leg.foot.sole
    return {k: float(v) for k, v in sole.__dict__.items()}


def run(args: argparse.Namespace, body: Any) -> int:
    """Solve and write the gait folder; 0 converged, 1 not (nothing written). The output folder
    is checked by the command line before this runs (:func:`sagittal.files.check_output_folder`)."""
    if importlib.util.find_spec("casadi") is None:
        raise MissingDependency(INSTALL_HINT)
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # single-threaded linear algebra
    from sagittal.model.planar import FullModel
    from sagittal.synthesis.checks import consistency
    from sagittal.synthesis.evaluation import human_likeness
    from sagittal.synthesis.gait_folder import write_gait_folder
    from sagittal.synthesis.problem import GaitProblem, Limits, Weights, solve_gait
    from sagittal.synthesis.soles import with_sole
    from sagittal.synthesis.targets import gait_timing

    weights = Weights(**parse_weights(args.weights))
    limits = Limits(friction_coefficient=args.friction)
    timing = gait_timing(args.speed)
    if isinstance(args.max_iterations, bool) or args.max_iterations < 1:
        raise ParameterError("--max-iterations", args.max_iterations, "a whole number >= 1")
    model = FullModel(with_sole(body, args.sole))
    problem = GaitProblem(model, timing, weights, limits, optimise_sole=args.optimise_sole, trunk=args.trunk,
                          heel_strike_m_s=args.heel_strike, heel_approach_m_s=args.heel_approach)
    solution = solve_gait(problem, max_iterations=args.max_iterations, print_level=0 if args.quiet else 5,
                          start=args.start)
    checks = consistency(solution)
    per_iteration_ms = 1e3 * solution.solve_s / max(1, solution.iterations)
    print(f"sagittal synthesize: {solution.status} after {solution.iterations} iterations "
          f"(per solve {'+'.join(map(str, solution.passes))}), "
          f"{solution.solve_s:.1f} s ({per_iteration_ms:.0f} ms/iteration)")
    if not solution.success:
        print("last iterate: " + json.dumps({"objective": solution.objective, **checks.as_dict()}),
              file=sys.stderr)
        print(f"sagittal synthesize: not converged ({solution.status}); nothing written", file=sys.stderr)
        return 1
    likeness = human_likeness(solution)
    summary = {"status": solution.status, "success": True, "iterations": solution.iterations,
               "schedule_passes": list(solution.passes),
               "solve_s": solution.solve_s, "build_s": solution.build_s, "objective": solution.objective,
               "objective_terms": solution.objective_terms, "consistency": checks.as_dict(),
               "human_likeness": likeness.as_dict(),
               "timing": timing.__dict__, "sole": args.sole, "trunk": args.trunk,
               "heel_strike_m_s": args.heel_strike, "start": args.start,
               "heel_approach_m_s": args.heel_approach if math.isfinite(args.heel_approach) else None,
               "friction_coefficient": args.friction,
               "sole_parameters_m": _sole_parameters(solution), "sole_optimised": args.optimise_sole}
    folder = write_gait_folder(solution, args.output, summary,
                               {"sole": args.sole, "sole_optimised": args.optimise_sole,
                                "sole_parameters_m": _sole_parameters(solution)})
    _print_result(solution, checks, likeness)
    print(f"wrote {folder}")
    return 0


def _print_result(solution: Any, checks: Any, h: Any) -> None:
    """The converged solution's fitted sole, human likeness and consistency, on the terminal."""
    if solution.fitted_sole is not None:
        print("  fitted sole: " + ", ".join(f"{k} {v:.4f}" for k, v in solution.fitted_sole.items()))
    print(f"  angles RMS hip/knee/ankle {h.angle_rms_deg['hip']:.2f}/{h.angle_rms_deg['knee']:.2f}/"
          f"{h.angle_rms_deg['ankle']:.2f} deg; GRF RMS x/y {h.grf_rms_bw['horizontal']:.3f}/"
          f"{h.grf_rms_bw['vertical']:.3f} BW (r {h.grf_correlation['horizontal']:.3f}/"
          f"{h.grf_correlation['vertical']:.3f}); moments RMS {h.moment_rms_Nm_per_kg['hip']:.2f}/"
          f"{h.moment_rms_Nm_per_kg['knee']:.2f}/{h.moment_rms_Nm_per_kg['ankle']:.2f} N·m/kg")
    print(f"  defects {max(checks.defect_position, checks.defect_velocity):.1e}, "
          f"EOM {checks.equation_of_motion_N:.1e} N, ID torque {checks.id_torque_Nm:.1e} N·m, "
          f"force {checks.id_force_N:.1e} N")
