"""Where the rolling walk's tracking error comes from: each heel strike's and toe off's timing
against the gait's, beside the double support's joint errors that follow.

For each walk (the default, under the paper's disturbances, and the undisturbed one) every
heel strike and toe off after the first cycle is paired with the gait's planned event of that
foot nearest it (the synthesized gait's right heel strike at 0 of its clock, the left at half a
period, each toe off one double support later), and each double support — from a sensed strike
to the sensed toe off of the other foot — gives the RMS of the leg joints' errors over it. A
figure plots the double supports' ankle error against their strike's timing error, and the
timing errors along the walk::

    .venv/bin/python scripts/strike_timing.py [-o out/strike_timing.png] [--cycles 10]
"""

from __future__ import annotations

import argparse
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sagittal.control.tracking import leg_joint_errors
from sagittal.files import write_atomic
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, run_walk

#: The leg-joint error rows of :func:`leg_joint_errors`: right ankle, knee, hip, left ankle, knee, hip.
_ANKLES, _KNEES = (0, 3), (1, 4)


@dataclass(frozen=True)
class DoubleSupport:
    """One sensed double support: its strike's and its toe off's timing errors [s] (sensed −
    planned) and the RMS leg-joint errors over it [deg]."""

    strike_s: float
    strike_error_s: float
    toe_off_error_s: float
    ankle_rms_deg: float
    knee_rms_deg: float


def _planned(config: WalkConfig, kind: str, side: str, t: float) -> float:
    """The gait's planned ``kind`` event of ``side`` nearest t [s]."""
    gait = config.synthesized_gait()
    if gait is None:
        raise SystemExit("strike_timing: the walk's gait is not a synthesized one")
    period = gait.period_s
    double = float(gait.metadata["gait"]["double_support_s"])
    strike = 0.0 if side == "right" else 0.5 * period
    phase = strike if kind == "heel_strike" else strike + 0.5 * period + double  # the foot's own toe off
    return phase + period * round((t - phase) / period)


def double_supports(config: WalkConfig, record: WalkRecord) -> list[DoubleSupport]:
    """The record's double supports after its first cycle (module docstring)."""
    errors = np.degrees(leg_joint_errors(record.q, record.q_desired))
    events = [e for e in record.events if e.kind in ("heel_strike", "toe_off")]
    out = []
    for n, strike in enumerate(events):
        if strike.kind != "heel_strike" or strike.time_s < record.time_s[0] + record.period_s:
            continue
        off = next((e for e in events[n + 1:] if e.kind == "toe_off" and e.side != strike.side), None)
        if off is None:
            break
        inside = (record.time_s >= strike.time_s) & (record.time_s < off.time_s)
        out.append(DoubleSupport(
            strike.time_s, strike.time_s - _planned(config, "heel_strike", strike.side, strike.time_s),
            off.time_s - _planned(config, "toe_off", off.side, off.time_s),
            float(np.sqrt(np.mean(errors[list(_ANKLES)][:, inside] ** 2))),
            float(np.sqrt(np.mean(errors[list(_KNEES)][:, inside] ** 2)))))
    return out


def _figure(runs: dict[str, list[DoubleSupport]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for (name, ds), marker in zip(runs.items(), ("o", "s"), strict=False):
        strike = 1e3 * np.array([d.strike_error_s for d in ds])
        off = 1e3 * np.array([d.toe_off_error_s for d in ds])
        left.plot(strike, [d.ankle_rms_deg for d in ds], marker, label=name, alpha=0.8)
        times = [d.strike_s for d in ds]
        right.plot(times, strike, marker + "-", label=f"{name}: heel strike", alpha=0.8)
        right.plot(times, off, marker + "--", label=f"{name}: toe off", alpha=0.8, mfc="none")
    left.set(xlabel="heel strike, sensed − planned [ms]",
             ylabel="ankle error over its double support, RMS [deg]",
             title="Each double support's ankle error and its strike's timing")
    right.axhline(0.0, color="grey", lw=0.8)
    right.set(xlabel="time [s]", ylabel="sensed − planned [ms]", title="Event timing along the walk")
    left.legend()
    right.legend(fontsize=8)
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=120, format="png")
    plt.close(fig)
    write_atomic(path, buffer.getvalue())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=Path("out/strike_timing.png"))
    parser.add_argument("--cycles", type=int, default=10)
    args = parser.parse_args()
    runs = {}
    for disturbances in ("none", "paper"):
        config = WalkConfig(cycles=args.cycles, disturbances=disturbances)
        record = run_walk(config)
        ds = double_supports(config, record)
        runs[f"disturbances {disturbances}"] = ds
        strike = 1e3 * np.array([d.strike_error_s for d in ds])
        off = 1e3 * np.array([d.toe_off_error_s for d in ds])
        ankle = np.array([d.ankle_rms_deg for d in ds])
        print(f"disturbances = {disturbances}: {record.status}; {len(ds)} double supports; heel strikes "
              f"{strike.min():+.0f} … {strike.max():+.0f} ms (mean {strike.mean():+.1f}), toe offs "
              f"{off.min():+.0f} … {off.max():+.0f} ms (mean {off.mean():+.1f}); ankle RMS over them "
              f"{ankle.min():.2f} … {ankle.max():.2f}° ; correlation of |strike error| with it "
              f"{np.corrcoef(np.abs(strike), ankle)[0, 1]:.2f}")
    _figure(runs, args.output)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
