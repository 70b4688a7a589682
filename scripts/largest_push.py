"""The largest push at the hip the walk survives, forward and backward (bisection).

Each trial walks ``--cycles`` cycles of the default scenario (the paper's disturbances, or
none with ``--disturbances none``) with one impulse at the hip ``--at`` seconds after the start (by
default 2.02 s: the start is at 0.25 s of the gait clock, so the push comes at 0.30 s of the
third cycle, in right single support). It survives when it ends COMPLETED *and*, in single
support from :data:`SETTLE_S` after the push to the next heel strike, the stance foot neither
pulls on the ground nor has its centre of pressure off its sole: the plant holds a flat foot
welded, so a push it "survives" only by a glued foot or a moment no sole can carry is a fall.
Survival need not be monotone in the impulse's size, so the impulse is raised in steps of
``--step`` N·s to the first fall and bisected inside that step to ``--resolution`` N·s: every push
up to the one reported was survived at the scan's points.

    .venv/bin/python scripts/largest_push.py [--foot flat|rolling] [--disturbances paper|none]
                                             [--cycles 4] [--at 2.02] [--step 2] [--resolution 0.5]
                                             [--trailing-release F]
                                             [--impact-rate-errors projected|dropped]

``--foot rolling`` walks the default rolling walk on the contact plant, whose feet can only do
what real ones can (the stance checks then never fire); ``flat`` (default here) the flat-footed
walk on the welded plant.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from sagittal.model.planar import FullModel
from sagittal.params.presets import winter_subject
from sagittal.sim.integrator import COP_OFF_SOLE, PULLS
from sagittal.sim.walk_record import PHASE_NAMES
from sagittal.sim.walk_setup import WalkConfig, run_walk

#: How long after the push the stance foot's checks start [s].
SETTLE_S = 0.005


def survives(config: WalkConfig, impulse: float) -> bool:
    """Whether the walk survives a push of ``impulse`` N·s (forward > 0) (module docstring)."""
    record = run_walk(dataclasses.replace(config, push_N_s=impulse))
    if record.status != "COMPLETED":
        return False
    push = record.time_s[0] + config.push_time_s
    strikes = [e.time_s for e in record.events if e.kind == "heel_strike" and e.time_s > push]
    # The push's own instant and the next steps carry its reaction impulse through the stance foot
    # (an impulsive contact force no step's force can show): the check starts SETTLE_S after it.
    window = (record.time_s >= push + SETTLE_S) & (record.time_s < (strikes[0] if strikes else np.inf))
    for side, phase in enumerate(("right_support", "left_support")):
        stance = window & (record.phase == PHASE_NAMES.index(phase))
        if np.any(record.flags[side, stance] & (PULLS | COP_OFF_SOLE)):
            return False
    return True


def largest(config: WalkConfig, sign: float, high: float, step: float, resolution: float
            ) -> tuple[float, float]:
    """(largest survived, smallest fallen) impulse magnitude [N·s] in the direction ``sign``: the
    first fall of a scan upward in ``step``, then bisection inside that step. Survival need not be
    monotone in the impulse (a larger push may carry the body into a step a smaller one does
    not), so a bisection over the whole range could report a push above one that fells it."""
    low = 0.0
    while low < high:
        trial = min(low + step, high)
        if not survives(config, sign * trial):
            break
        low = trial
    else:
        return high, float("inf")
    top = trial
    while top - low > resolution:
        mid = 0.5 * (low + top)
        if survives(config, sign * mid):
            low = mid
        else:
            top = mid
    return low, top


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--disturbances", choices=["paper", "none"], default="paper",
                        help="the walk's (default: the paper's, the arms unmodelled, 10 %% mass mismatch, "
                             "5 ms sensor delay and 0.1° noise)")
    parser.add_argument("--cycles", type=int, default=4)
    parser.add_argument("--at", type=float, default=2.02, help="push time after the start [s]")
    parser.add_argument("--step", type=float, default=2.0, help="the upward scan's step [N·s]")
    parser.add_argument("--resolution", type=float, default=0.5, help="[N·s]")
    parser.add_argument("--max", type=float, default=80.0, help="largest impulse tried [N·s]")
    parser.add_argument("--foot", choices=["flat", "rolling"], default="flat")
    parser.add_argument("--trailing-release", type=float, default=0.0,
                        help="the walk's trailing_release (rolling feet; default 0: off)")
    parser.add_argument("--impact-rate-errors", choices=["projected", "dropped"], default="projected",
                        help="the walk's impact_rate_errors (rolling feet)")
    args = parser.parse_args()
    config = WalkConfig(cycles=args.cycles, push_time_s=args.at, foot=args.foot,
                        disturbances=args.disturbances, trailing_release=args.trailing_release,
                        impact_rate_errors=args.impact_rate_errors)
    mass = FullModel(winter_subject()).total_mass_kg
    for name, sign in (("forward", 1.0), ("backward", -1.0)):
        ok, fell = largest(config, sign, args.max, args.step, args.resolution)
        print(f"{name}: survives {ok:.1f} N·s (the whole body's Δv {ok / mass:.3f} m/s), "
              f"falls at {fell:.1f} N·s")


if __name__ == "__main__":
    main()
