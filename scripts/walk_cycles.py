"""A walk's tracking cycle by cycle: RMS leg-joint errors, trunk range and the ZMP inside the support.

The run summary aggregates from the second cycle on; this prints every cycle (cycles counted
from the start, as the summary does), to see where a start settles or a disturbance bites.
Any :class:`~sagittal.sim.walk_setup.WalkConfig` field as ``key=value`` (Python literals)::

    python scripts/walk_cycles.py disturbances="'none'" mass_mismatch=0.1
"""

from __future__ import annotations

import ast
import sys

import numpy as np

from sagittal.sim.walk_setup import WalkConfig, run_walk

_JOINTS = ("r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle")


def main(argv: list[str]) -> int:
    settings = {}
    for arg in argv:
        key, sep, value = arg.partition("=")
        if not sep:
            print(f"walk_cycles: {arg!r}: expected key=value", file=sys.stderr)
            return 2
        settings[key] = ast.literal_eval(value)
    record = run_walk(WalkConfig(**settings))
    print(f"{record.status} {record.reason}".strip())
    errors = np.degrees(record.q[3:9] - record.q_desired[3:9])
    trunk = np.degrees(record.q[2])
    t0, T = record.time_s[0], record.period_s
    print("cycle  from [s]  RMS " + " ".join(f"{j:>7s}" for j in _JOINTS) + "   trunk [deg]       ZMP inside")
    for c in range(int((record.time_s[-1] - t0) / T) + 1):
        window = (record.time_s >= t0 + c * T) & (record.time_s < t0 + (c + 1) * T)
        if window.sum() < 10:
            continue
        rms = np.sqrt(np.mean(errors[:, window] ** 2, axis=1))
        zmp, lo, hi = record.zmp_x_m[window], record.support_min_m[window], record.support_max_m[window]
        defined = np.isfinite(zmp)
        inside = (float(np.mean((zmp[defined] >= lo[defined]) & (zmp[defined] <= hi[defined])))
                  if defined.any() else 0.0)
        print(f"{c + 1:5d}  {t0 + c * T:8.3f}      " + " ".join(f"{x:7.3f}" for x in rms)
              + f"   {trunk[window].min():+.3f} … {trunk[window].max():+.3f}   {100 * inside:6.2f} %")
    return 0 if record.status == "COMPLETED" else 1


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
