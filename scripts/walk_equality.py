"""Whether a change keeps the walk's trajectories bit for bit: save five walks, then compare.

A behaviour-preserving change to the walk (its loop, events, table or controllers) should leave
every record array, event, status, reason and metric as it was. Save on the unchanged code, then
compare after each step::

    python scripts/walk_equality.py save /tmp/walk-reference
    python scripts/walk_equality.py compare /tmp/walk-reference [scenario ...]

The scenarios, 2 cycles each, walking on past a contact violation (so that every sample of the
two cycles is compared; a run that stops there is a prefix of it): the default walk; the paper's
disturbances (the arms unmodelled, 10 % mass mismatch, 5 ms delay, 0.1° noise) from standing and
from single support; the PID and computed-torque baselines with them from standing, and the PID
from single support.
Wall and compile times are left out. Prints per scenario BIT-EQUAL or the largest difference of
each array that differs; exits 1 if any does.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from sagittal.sim.walk_setup import WalkConfig, run_walk

_PAPER: dict[str, Any] = {"mass_mismatch": 0.1, "sensor_delay_ms": 5.0, "noise_deg": 0.1}
SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    "paper_standing": {"start": "standing", **_PAPER},
    "paper_single": {**_PAPER},
    "pid_standing": {"controller": "pid", "start": "standing", **_PAPER},
    "ct_standing": {"controller": "computed_torque", "start": "standing", **_PAPER},
    "pid_single": {"controller": "pid", **_PAPER},
}
_VOLATILE = {"wall_time_s", "compile_time_s"}


def walk(name: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The record of one scenario: its arrays, and the rest as JSON-ready values."""
    record = run_walk(WalkConfig(cycles=2, on_contact_violation="continue", foot="flat", **SCENARIOS[name]))
    arrays: dict[str, np.ndarray] = {}
    rest: dict[str, Any] = {}
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if isinstance(value, np.ndarray):
            arrays[f.name] = value
        elif f.name == "events":
            rest["events"] = [dataclasses.asdict(e) for e in value]
        elif f.name == "metrics":
            rest["metrics"] = {k: x for k, x in value.items() if k not in _VOLATILE}
        elif f.name == "body":
            rest["body"] = repr(value)
        else:
            rest[f.name] = value
    return arrays, json.loads(json.dumps(rest, default=str))


def differences(folder: Path, name: str, arrays: dict[str, np.ndarray], rest: dict[str, Any]) -> list[str]:
    """What differs from the saved scenario (empty: bit-equal)."""
    saved = np.load(folder / f"{name}.npz")
    saved_rest = json.loads((folder / f"{name}.json").read_text(encoding="utf-8"))
    out = []
    for key in sorted(set(saved.files) | set(arrays)):
        if key not in saved.files or key not in arrays:
            out.append(f"{key}: only in one")
            continue
        a, b = saved[key], arrays[key]
        if a.shape != b.shape:
            out.append(f"{key}: shape {a.shape} against {b.shape}")
        elif not np.array_equal(a, b, equal_nan=True):
            out.append(f"{key}: max |difference| {np.nanmax(np.abs(a.astype(float) - b.astype(float))):.3e}")
    out += [f"{key} differs" for key in sorted(set(saved_rest) | set(rest))
            if saved_rest.get(key) != rest.get(key)]
    return out


def main(argv: list[str]) -> int:
    if len(argv) < 2 or argv[0] not in ("save", "compare") or any(n not in SCENARIOS for n in argv[2:]):
        print(f"usage: walk_equality.py save|compare FOLDER [{' '.join(SCENARIOS)}]", file=sys.stderr)
        return 2
    mode, folder = argv[0], Path(argv[1])
    folder.mkdir(parents=True, exist_ok=True)
    equal = True
    for name in argv[2:] or list(SCENARIOS):
        started = time.perf_counter()
        arrays, rest = walk(name)
        took = f"{time.perf_counter() - started:.0f} s"
        if mode == "save":
            np.savez(folder / f"{name}.npz", **arrays)  # type: ignore[arg-type]
            (folder / f"{name}.json").write_text(json.dumps(rest, indent=1), encoding="utf-8")
            print(f"{name}: saved, {len(arrays['time_s'])} samples, {rest['status']} ({took})", flush=True)
            continue
        found = differences(folder, name, arrays, rest)
        equal = equal and not found
        print(f"{name}: " + ("BIT-EQUAL" if not found else "DIFFERS: " + "; ".join(found)) + f" ({took})",
              flush=True)
    return 0 if equal else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
