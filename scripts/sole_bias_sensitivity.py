"""Why a torque bias pitches a rolling foot, and why the ellipse sole suffers it more than the two arcs.

On a rigid rolling sole the centre of pressure is the contact point, and the contact point moves
by ρ = h + h″ per radian of foot pitch (ρ the sole's radius of curvature there; h the support
height of :mod:`sagittal.model.soles`; 0 on a heel or toe edge, which cannot move it). An ankle
torque off by δτ puts the centre of pressure δτ / F_y away from where the gait has it, so the foot
must pitch by about

    δθ = δτ / (F_y ρ)

before the moments balance again (quasi-static). The paper's scenario makes the controller's
model 10 % heavier: its nominal ankle torque is off by δτ ≈ 0.1 τ_ankle. For each shipped
heel-strike gait (two arcs, ellipse) this script takes the right foot's stance from the gait's
collocation points, and computes ρ at its contact and that predicted pitch. Beside it, the
measured foot-pitch error of the walk with that bias alone (``disturbances = "none"``,
``mass_mismatch = 0.1``): folded over the strides from the third cycle on the two arcs, the
first stance on the ellipse (whose walk falls in its first step)::

    .venv/bin/python scripts/sole_bias_sensitivity.py [-o docs/figures/sole_bias_sensitivity.png]
"""

from __future__ import annotations

import argparse
import io
from pathlib import Path
from typing import Any

import numpy as np

from sagittal.conventions import GRAVITY_M_S2, FullSegment
from sagittal.files import write_atomic
from sagittal.model.planar import FullModel
from sagittal.model.soles import sole_geometry
from sagittal.params.presets import winter_subject
from sagittal.sim.walk_record import WalkRecord
from sagittal.sim.walk_setup import WalkConfig, run_walk
from sagittal.synthesis.gait_folder import SynthesizedGait
from sagittal.synthesis.symmetry import MIRROR, TORQUE_MIRROR

#: The shipped heel-strike gaits compared: (label, the walk's gait name).
GAITS = (("two arcs", "heel_strike"), ("ellipse", "ellipse_heel_strike"))
#: The controller model's excess mass in the paper's scenario.
MISMATCH = 0.1


def stance_prediction(gait: SynthesizedGait, model: FullModel) -> dict[str, np.ndarray]:
    """Along the right foot's stance of ``gait``'s stride (its loaded collocation points): the
    time from its strike [s], the sole's ρ at the contact [m] and the pitch δθ [rad] that a
    :data:`MISMATCH` share of the ankle torque needs (module docstring); ``model`` the body the
    gait was made for."""
    sole = sole_geometry(model.body.leg("right").foot)  # type: ignore[union-attr]
    # The right foot's stance: its own points of the stored half stride (its strike at 0, then
    # its single support), then its pre-swing, the mirror of the left foot's half a period later.
    half = 0.5 * gait.period_s
    times = np.r_[gait.time_s, gait.time_s + half]
    q = np.hstack([gait.q, gait.q[MIRROR]])
    ankle = np.r_[gait.tau[2], gait.tau[TORQUE_MIRROR][2]]
    fy = np.r_[gait.forces[0, 1], gait.forces[1, 1]]
    loaded = fy > 1.0
    rho, pitch = np.full(times.size, np.nan), np.full(times.size, np.nan)
    for k in np.flatnonzero(loaded):
        theta = float(model.segment_angles(q[:, k])[FullSegment.RIGHT_FOOT])
        h, _, ddh, _, _ = sole.support(theta)
        rho[k] = h + ddh
        # On a heel or toe edge (ρ = 0) no pitch moves the centre of pressure.
        pitch[k] = MISMATCH * abs(ankle[k]) / (fy[k] * rho[k]) if rho[k] > 1e-9 else np.inf
    return {"t": times[loaded], "rho": rho[loaded], "pitch": pitch[loaded]}


def measured_pitch_error(record: WalkRecord, model: FullModel, first_stance_only: bool
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(time from the right foot's planned strike [s], its pitch error [rad]) over the samples
    where the right foot carries load: every stride from the third cycle, or the first stance."""
    def foot(q: np.ndarray) -> float:
        return float(model.segment_angles(q)[FullSegment.RIGHT_FOOT])

    pitch = np.array([foot(record.q[:, k]) - foot(record.q_desired[:, k]) for k in range(record.time_s.size)])
    period = record.period_s
    phase = np.mod(record.time_s, period)  # the right foot strikes at k T
    loaded = (record.foot_forces_N[0, 1] > 1.0) & (phase < 0.75 * period)
    keep = loaded & (record.time_s < period if first_stance_only else record.time_s >= 2 * period)
    return phase[keep], pitch[keep]


def compare(label: str, name: str, colour: str, top: Any, bottom: Any) -> None:
    """Draw one gait's ρ (``top``), predicted and measured pitch (``bottom``); print their medians."""
    config = WalkConfig(gait=name, disturbances="none", mass_mismatch=MISMATCH)
    gait = config.synthesized_gait()
    assert gait is not None
    model = FullModel(gait.body_for(winter_subject()), GRAVITY_M_S2)
    predicted = stance_prediction(gait, model)
    record = run_walk(config)
    t, error = measured_pitch_error(record, model, first_stance_only=record.status != "COMPLETED")
    top.plot(predicted["t"], 100 * predicted["rho"], "o-", color=colour, ms=3, label=label)
    bottom.plot(predicted["t"], np.degrees(predicted["pitch"]), "o-", color=colour, ms=3,
                label=f"{label}: predicted 0.1 τ_ankle / (F_y ρ)")
    bottom.plot(t, np.degrees(np.abs(error)), ".", color=colour, ms=1, alpha=0.3,
                label=f"{label}: measured |pitch error|, {record.status} at {record.time_s[-1]:.2f} s")
    mid = (predicted["t"] > 0.15) & (predicted["t"] < 0.35)
    late = (predicted["t"] >= 0.35) & np.isfinite(predicted["pitch"])
    rho, pitch = 100 * predicted["rho"], np.degrees(predicted["pitch"])
    print(f"{label:9s}: rho mid-stance {np.nanmedian(rho[mid]):5.1f} cm, late stance "
          f"{np.nanmedian(rho[late]):5.1f} cm; predicted pitch median {np.nanmedian(pitch[mid]):.2f} / "
          f"{np.nanmedian(pitch[late]):.2f} deg; walk {record.status} at {record.time_s[-1]:.2f} s, "
          f"measured |pitch error| median {np.degrees(np.median(np.abs(error))):.2f} deg")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-o", "--output", default="docs/figures/sole_bias_sensitivity.png")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for (label, name), colour in zip(GAITS, ("tab:blue", "tab:red"), strict=True):
        compare(label, name, colour, top, bottom)
    top.set_ylabel("sole's radius at the contact ρ [cm]")
    top.legend()
    bottom.set_ylabel("foot pitch [deg]")
    bottom.set_xlabel("time from the right heel strike [s]")
    bottom.set_ylim(0, 12)
    bottom.legend(fontsize=7)
    fig.suptitle("A 10 % torque bias on a rolling foot (mass mismatch alone)")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=120)
    write_atomic(Path(args.output), buffer.getvalue())
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
