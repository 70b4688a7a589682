"""How far the compiled walk parts from the Python walk, beside how far the Python walk parts from itself.

Why the second is the yardstick of the first: :mod:`sagittal.sim.engine_agreement`. This script
puts the two side by side for one walk:

* **compiled − Python**: the compiled walk against the Python walk from the same parts;
* **Python − Python perturbed**: the Python walk against itself started with every leg joint's
  angle moved by ``--perturb`` rad (default 1e-15, about 20 rounding units of a 0.3 rad angle).

For each gait cycle it prints the largest |Δq| of each over the cycle [rad and m]. The engines
are as equal as the walk allows when the first stays within a small multiple of the second::

    .venv/bin/python scripts/walk_rounding_spread.py [--perturb 1e-15] [KEY=VALUE ...]

KEY=VALUE are WalkConfig fields (Python literals), e.g. ``disturbances='none'``,
``trailing_release=0.2``; 10 cycles unless ``cycles=`` says.
"""

from __future__ import annotations

import argparse
import ast

from sagittal.sim.compiled_walk import simulate_compiled_walk
from sagittal.sim.engine_agreement import per_cycle_gap, python_walk
from sagittal.sim.walk_setup import WalkConfig, walk_parts


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--perturb", type=float, default=1e-15, help="the start's leg-angle offset [rad]")
    parser.add_argument("settings", nargs="*", metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    settings = {"cycles": 10, **{k: ast.literal_eval(v) for k, v in (s.split("=", 1) for s in args.settings)}}
    config = WalkConfig(**settings)
    python, perturbed = python_walk(config), python_walk(config, args.perturb)
    compiled = simulate_compiled_walk(walk_parts(config), config.mu_rad_s, config.controller)
    print(f"{settings}: Python {python.status}, perturbed {perturbed.status}, compiled {compiled.status}; "
          f"events equal: compiled {compiled.events == python.events}, "
          f"perturbed {perturbed.events == python.events}")
    engines = per_cycle_gap(compiled, python)
    itself = per_cycle_gap(perturbed, python)
    print(f"{'cycle':>5} {'compiled − Python':>18} {'Python − perturbed':>19} {'ratio':>7}")
    for k, (e, s) in enumerate(zip(engines, itself, strict=False)):
        print(f"{k + 1:>5} {e:18.2e} {s:19.2e} {e / s if s > 0 else float('inf'):7.2f}")
    print(f"whole walk: compiled − Python {max(engines):.2e}, Python − perturbed {max(itself):.2e}")


if __name__ == "__main__":
    main()
