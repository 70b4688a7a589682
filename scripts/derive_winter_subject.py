"""Derive the `winter_subject` preset's figures from Winter's (2009) published tables.

Reads ``../shared/data/winter2009`` (or the folder given as the first argument) and prints the
values that ``src/sagittal/params/presets.py`` commits, so that the preset works on a machine
without the data. ``tests/params/test_presets.py`` runs this derivation and holds the committed
values to it.

Sources: Winter DA (2009), Biomechanics and Motor Control of Human Movement, 4th ed., Wiley:
Appendix A (one subject, 56.7 kg, right side) and Table 4.1 (segment fractions).
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np

BODY_MASS_KG = 56.7  # Winter (2009) App. A; see PROVENANCE.md §3 for the three checks
#: Frames of the right foot's flat phase (HCR at 28, heel off near frame 56): the foot frame is
#: then the ground frame, so marker offsets from the malleolus are foot-frame coordinates.
FOOT_FLAT_FRAMES = range(36, 53)


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def derive(data_dir: Path) -> dict[str, float]:
    """Return the subject-specific figures, SI units, keyed by name."""
    seg = {r["segment"]: r for r in _rows(data_dir / "winter2009_subject_segment_parameters.csv")}
    table41 = {r["segment"]: r for r in _rows(data_dir / "winter_anthropometrics_table4_1.csv")}
    markers = _rows(data_dir / "winter2009_A1_raw_markers.csv")
    kin = _rows(data_dir / "winter2009_A3_segment_kinematics.csv")

    def col(rows: list[dict[str, str]], name: str, frames: range | None = None) -> np.ndarray:
        sel = rows if frames is None else [r for r in rows if int(r["frame"]) in frames]
        return np.array([float(r[name]) for r in sel])

    flat = FOOT_FLAT_FRAMES
    ankle_x = col(markers, "ankle_lateral_malleolus_x_m", flat)
    ankle_y = col(markers, "ankle_lateral_malleolus_y_m", flat)
    out: dict[str, float] = {}
    out["foot_ankle_height_m"] = float(ankle_y.mean())
    out["foot_heel_m"] = float((ankle_x - col(markers, "heel_x_m", flat)).mean())
    out["foot_toe_m"] = float((col(markers, "toe_x_m", flat) - ankle_x).mean())
    # Winter's foot COM is the malleolus-MT5 midpoint (PROVENANCE.md §4).
    out["foot_com_forward_m"] = float(0.5 * (col(markers, "mt5_x_m", flat) - ankle_x).mean())
    out["foot_com_below_ankle_m"] = float(0.5 * (ankle_y - col(markers, "mt5_y_m", flat)).mean())

    # Trunk length GTR-SJC: the tabulated 1/2 HAT COM sits at 0.626 of it from the trochanter.
    stride = [r for r in markers if float(r["in_stride_HCR28_HCR97"]) == 1.0]
    frames = range(int(stride[0]["frame"]), int(stride[-1]["frame"]) + 1)
    hat_com = np.stack([col(kin, "half_hat_com_x_m", frames), col(kin, "half_hat_com_y_m", frames)])
    hip = np.stack([col(markers, "hip_greater_trochanter_x_m", frames),
                    col(markers, "hip_greater_trochanter_y_m", frames)])
    hat_com_fraction = float(table41["HAT"]["com_fraction_from_proximal"])
    out["trunk_length_m"] = float(np.linalg.norm(hat_com - hip, axis=0).mean() / hat_com_fraction)

    for name, key in (("thigh", "thigh"), ("shank", "leg")):
        out[f"{name}_mass_kg"] = float(seg[key]["mass_kg"])
        out[f"{name}_length_m"] = float(seg[key]["length_mean_m"])
        out[f"{name}_inertia_com_kg_m2"] = float(seg[key]["inertia_com_from_mean_length_kg_m2"])
    out["foot_mass_kg"] = float(seg["foot"]["mass_kg"])
    out["foot_inertia_com_kg_m2"] = float(seg["foot"]["inertia_com_from_mean_length_kg_m2"])
    return out


if __name__ == "__main__":
    here = Path(__file__).resolve().parent
    default = here.parent.parent / "shared" / "data" / "winter2009"
    data = Path(sys.argv[1]) if len(sys.argv) > 1 else default
    print(json.dumps({k: round(v, 6) for k, v in derive(data).items()}, indent=2))
