"""Which constraint binds the paper's scenario: the ankle's tracking error against the loops' bandwidth.

The walk's LQR puts every joint's loop at one bandwidth (``bandwidth_hz``,
:func:`~sagittal.control.gain_design.bandwidth_weights`). The paper's scenario has four
disturbances; each is walked alone and together, at each bandwidth, 10 cycles, on the default
rolling walk, and the worse leg's ankle RMS from the third cycle on is plotted beside the issue's
0.5°:

* the 10 % heavier controller model alone (a torque bias of 10 % of the nominal torques, which
  the corrections answer in proportion to their gain);
* the 5 ms delay and the 0.1° noise alone (which bound the gain);
* the arms unmodelled in the feedback design alone (``arms``, their own servos at 8 Hz whatever
  the bandwidth: :mod:`~sagittal.control.arm_servo`);
* all four (the paper's scenario), over ``--seeds`` noise seeds;
* all four with the pads' mass calibration (``calibrate_mass``, beyond the paper).

A walk that does not complete its cycles is drawn as a cross at the top, with its status::

    .venv/bin/python scripts/bandwidth_limit.py [-o docs/figures/bandwidth_limit.png] [--seeds 3]
                                                [--bandwidths 6 8 10 12 14 16 18 20]
"""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import numpy as np

from sagittal.control.tracking import leg_joint_errors
from sagittal.files import write_atomic
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, run_walk

#: The scenarios: label → the WalkConfig settings over the default's (the paper's disturbances).
SCENARIOS = {
    "10 % heavier model alone": {"sensor_delay_ms": 0.0, "noise_deg": 0.0, "arms": "modelled"},
    "5 ms delay and 0.1° noise alone": {"mass_mismatch": 0.0, "arms": "modelled"},
    "arms unmodelled alone": {"disturbances": "none", "arms": "unmodelled"},
    "the paper's scenario (all four)": {},
    "all four, mass calibrated (beyond the paper)": {"calibrate_mass": True},
}
#: The scenarios whose noise draws differ between seeds (the others are walked once).
NOISY = {"5 ms delay and 0.1° noise alone", "the paper's scenario (all four)"}
#: The issue's bound on the ankle and knee RMS [deg].
TARGET_DEG = 0.5


def worse_ankle_rms_deg(record: WalkRecord, from_cycle: int = 3) -> float:
    """The worse leg's ankle RMS error [deg] from cycle ``from_cycle`` on; NaN if the walk ends first."""
    later = record.time_s >= record.time_s[0] + (from_cycle - 1) * record.period_s
    if not later.any():
        return float("nan")
    errors = np.degrees(leg_joint_errors(record.q, record.q_desired))[:, later]
    return float(np.sqrt(np.mean(errors[[0, 3]] ** 2, axis=1)).max())


def measure(bandwidths: list[float], seeds: int) -> dict[str, list[tuple[float, float, str]]]:
    """Per scenario, (bandwidth [Hz], worse ankle RMS [deg] or NaN, status) of each walk."""
    rows: dict[str, list[tuple[float, float, str]]] = {name: [] for name in SCENARIOS}
    for name, settings in SCENARIOS.items():
        for bandwidth in bandwidths:
            for seed in range(seeds if name in NOISY else 1):
                record = run_walk(WalkConfig(bandwidth_hz=bandwidth, seed=seed, **settings))  # type: ignore[arg-type]
                rms = worse_ankle_rms_deg(record) if record.status == "COMPLETED" else float("nan")
                rows[name].append((bandwidth, rms, record.status))
                end = f", worse ankle RMS {rms:.2f}°" if np.isfinite(rms) else f" at {record.time_s[-1]:.2f}s"
                print(f"{name}, {bandwidth:g} Hz, seed {seed}: {record.status}{end}", flush=True)
    return rows


def _figure(rows: dict[str, list[tuple[float, float, str]]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    finite = [r for runs in rows.values() for _, r, _ in runs if np.isfinite(r)]
    top = 1.15 * max([*finite, 2.0 * TARGET_DEG])
    colours = ("C0", "C1", "C4", "C3", "C2")
    for n, ((name, runs), colour) in enumerate(zip(rows.items(), colours, strict=True)):
        bw = np.array([b for b, _, _ in runs])
        rms = np.array([r for _, r, _ in runs])
        ok = np.isfinite(rms)
        means = sorted({b for b, r in zip(bw, rms, strict=True) if np.isfinite(r)})
        ax.plot(means, [np.max(rms[ok & (bw == b)]) for b in means], "-o", color=colour, label=name)
        failed = sorted(set(bw[~ok]))
        if failed:
            # each scenario's crosses a little lower than the last's, so that none hides another
            ax.plot(failed, [top * (1.0 - 0.035 * n)] * len(failed), "x", color=colour, markersize=10, mew=2)
    ax.axhline(TARGET_DEG, color="k", lw=1.0, ls="--", label="the issue's 0.5°")
    ax.plot([], [], "x", color="grey", markersize=10, mew=2, label="did not complete (fell or diverged)")
    ax.set_ylim(0.0, top * 1.08)
    ax.set_xlabel("loop bandwidth [Hz] (bandwidth_hz)")
    ax.set_ylabel("worse leg's ankle RMS error from cycle 3 [°]\n(worst over the noise seeds)")
    ax.set_title("The paper's scenario on the rolling walk: what bounds the tracking")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    write_atomic(path, buffer.getvalue())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=Path("out/bandwidth_limit.png"))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--bandwidths", type=float, nargs="+",
                        default=[6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0])
    args = parser.parse_args()
    _figure(measure(args.bandwidths, args.seeds), args.output)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
