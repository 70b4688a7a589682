"""The walk under each nominal-torque source: status, ankle/knee RMS per leg and trunk range over cycles 3–10.

``nominal = exact | causal | msip`` (:mod:`sagittal.control.nominal_sources`) on the default walk
and on the paper's scenario (10 % mass mismatch, 5 ms delay, 0.1° noise), 10 cycles each::

    python scripts/nominal_sources.py [default|paper] [exact|causal|msip] ...

Cycles are counted from the start, as the run summary does; the window is cycles 3 to the last.
The walks go on past a contact violation (``on_contact_violation="continue"``: the welded plant
carries the force a real foot could not, and the run still ends CONTACT_VIOLATED, never
COMPLETED): on this branch's base the default walk's first violation is at 0.517 s and the
paper scenario's at 0.252 s with every source, so stopping there would leave no cycle 3. The
line gives the status and the first violation's reason.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np

from sagittal.control.tracking import leg_joint_errors
from sagittal.sim.walk_record import LEG_JOINT_NAMES
from sagittal.sim.walk_setup import WalkConfig, run_walk

SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    "paper": {"mass_mismatch": 0.1, "sensor_delay_ms": 5.0, "noise_deg": 0.1},
}
SOURCES = ("exact", "causal", "msip")
#: In leg_joint_errors' order.
_NAMES = LEG_JOINT_NAMES


def measure(scenario: str, nominal: str) -> str:
    """One line: the walk's status and its errors over cycles 3 on."""
    started = time.perf_counter()
    record = run_walk(WalkConfig(nominal=nominal, on_contact_violation="continue", foot="flat",
                                   **SCENARIOS[scenario]))
    errors = np.degrees(leg_joint_errors(record.q, record.q_desired))
    window = record.time_s >= record.time_s[0] + 2.0 * record.period_s
    if window.sum() < 10:
        return (f"{scenario:8s} {nominal:7s} {record.status} {record.reason} at "
                f"{record.time_s[-1]:.3f} s (no cycle 3)")
    rms = dict(zip(_NAMES, np.sqrt(np.mean(errors[:, window] ** 2, axis=1)), strict=True))
    trunk = np.degrees(record.q[2, window])
    return (f"{scenario:8s} {nominal:7s} {record.status} {record.reason or ''} "
            f"{record.time_s[-1] - record.time_s[0]:.2f} s walked; cycles 3-: RMS ankle "
            f"{rms['right_ankle']:.3f}/{rms['left_ankle']:.3f}°, knee {rms['right_knee']:.3f}/"
            f"{rms['left_knee']:.3f}° (right/left), hip {rms['right_hip']:.3f}/{rms['left_hip']:.3f}°; trunk "
            f"{trunk.min():+.3f} … {trunk.max():+.3f}°; {time.perf_counter() - started:.0f} s")


def main(argv: list[str]) -> int:
    scenarios = [a for a in argv if a in SCENARIOS] or list(SCENARIOS)
    sources = [a for a in argv if a in SOURCES] or list(SOURCES)
    unknown = [a for a in argv if a not in SCENARIOS and a not in SOURCES]
    if unknown:
        print(f"nominal_sources: unknown {unknown}; expected {list(SCENARIOS)} and/or {list(SOURCES)}",
              file=sys.stderr)
        return 2
    for scenario in scenarios:
        for nominal in sources:
            print(measure(scenario, nominal), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
