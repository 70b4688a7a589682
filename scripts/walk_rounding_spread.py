"""How far the compiled walk parts from the Python walk, beside how far the Python walk parts from itself.

Why the second is the yardstick of the first: :mod:`sagittal.sim.engine_agreement`. This script
puts the two side by side for one walk:

* **compiled − Python**: the compiled walk against the Python walk from the same parts;
* **Python − Python perturbed**: the Python walk against itself started with every leg joint's
  angle moved by each of the ``--perturb`` offsets [rad] (default
  :data:`~sagittal.sim.engine_agreement.PROBES_RAD`, ±1e-15 and ±2e-15, about 20 and 40 rounding
  units of a 0.3 rad angle), the largest of them (``rounding_spread``).

For each gait cycle it prints the largest |Δq| of each up to that cycle [rad and m]. The engines
are as equal as the walk allows when the first stays within a small multiple of the second::

    .venv/bin/python scripts/walk_rounding_spread.py [--perturb 1e-15 -1e-15 ...] [KEY=VALUE ...]

KEY=VALUE are WalkConfig fields (Python literals), e.g. ``disturbances='none'``,
``trailing_release=0.2``; 10 cycles unless ``cycles=`` says.
"""

from __future__ import annotations

import argparse
import ast

import numpy as np

from sagittal.sim.compiled_walk import simulate_compiled_walk
from sagittal.sim.engine_agreement import PROBES_RAD, per_cycle_gap, python_walk, rounding_spread
from sagittal.sim.walk_setup import WalkConfig, walk_parts


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--perturb", type=float, nargs="+", default=list(PROBES_RAD),
                        help="the start's leg-angle offsets of the probes [rad]")
    parser.add_argument("settings", nargs="*", metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    settings = {"cycles": 10, **{k: ast.literal_eval(v) for k, v in (s.split("=", 1) for s in args.settings)}}
    config = WalkConfig(**settings)
    python = python_walk(config)
    compiled = simulate_compiled_walk(walk_parts(config), config.mu_rad_s, config.controller)
    print(f"{settings}: Python {python.status}, compiled {compiled.status}; "
          f"events equal: {compiled.events == python.events}; probes {args.perturb} rad")
    engines = np.maximum.accumulate(per_cycle_gap(compiled, python))
    itself = rounding_spread(config, python, tuple(args.perturb))
    print(f"{'cycle':>5} {'compiled − Python':>18} {'Python − perturbed':>19} {'ratio':>7}")
    for k, (e, s) in enumerate(zip(engines, itself, strict=False)):
        print(f"{k + 1:>5} {e:18.2e} {s:19.2e} {e / s if s > 0 else float('inf'):7.2f}")
    print(f"whole walk: compiled − Python {engines[-1]:.2e}, Python − perturbed {itself[-1]:.2e}")


if __name__ == "__main__":
    main()
