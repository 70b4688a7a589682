"""Draw docs/figures/conventions.png: the models' coordinates and positive senses.

Both panels are drawn from the models' own forward kinematics, so the figure cannot drift from
the code. Run: ``python scripts/draw_conventions.py``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Arc, FancyArrowPatch

import sagittal as sg
from sagittal.conventions import FullCoordinate as F

OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "conventions.png"


def _angle_arc(ax, centre, start_deg, sweep_deg, radius, label, colour) -> None:  # type: ignore[no-untyped-def]
    """An arc from start to start + sweep (CCW if sweep > 0) with an arrow head and a label."""
    lo, hi = sorted((start_deg, start_deg + sweep_deg))
    ax.add_patch(Arc(centre, 2 * radius, 2 * radius, theta1=lo, theta2=hi, color=colour, lw=1.2))
    end = np.radians(start_deg + sweep_deg)
    tip = np.array(centre) + radius * np.array([np.cos(end), np.sin(end)])
    tangent = np.sign(sweep_deg) * np.array([-np.sin(end), np.cos(end)])
    ax.add_patch(FancyArrowPatch(tuple(tip - 0.02 * tangent), tuple(tip), arrowstyle="-|>",
                                 mutation_scale=9, color=colour))
    mid = np.radians(start_deg + sweep_deg / 2)
    ax.text(*(np.array(centre) + 1.45 * radius * np.array([np.cos(mid), np.sin(mid)])), label,
            color=colour, fontsize=8, ha="center", va="center")


def _full_panel(ax) -> None:  # type: ignore[no-untyped-def]
    body = sg.presets.winter_subject()
    model = sg.FullModel(body)
    q = np.zeros(13)
    q[F.TRUNK] = 0.25
    q[F.RIGHT_HIP], q[F.RIGHT_KNEE], q[F.RIGHT_ANKLE] = 0.7, -0.8, 0.45
    q[F.LEFT_HIP], q[F.LEFT_KNEE], q[F.LEFT_ANKLE] = -0.5, -0.1, 0.35
    q[F.RIGHT_SHOULDER], q[F.RIGHT_ELBOW] = -0.4, 0.5
    q[F.LEFT_SHOULDER], q[F.LEFT_ELBOW] = 0.4, 0.7
    q[F.HIP_Y] = -model.point_positions(q)[model.point_names.index("l_heel"), 1]
    P = dict(zip(model.point_names, model.point_positions(q), strict=True))
    chains = [("hip", "shoulder"), ("r_knee", "hip", "l_knee"), ("r_knee", "r_ankle"),
              ("l_knee", "l_ankle"), ("r_heel", "r_ankle", "r_toe", "r_heel"),
              ("l_heel", "l_ankle", "l_toe", "l_heel"), ("shoulder", "r_elbow", "r_hand"),
              ("shoulder", "l_elbow", "l_hand")]
    for chain in chains:
        pts = np.array([P[n] for n in chain])
        right = any(n.startswith("r_") for n in chain)
        ax.plot(pts[:, 0], pts[:, 1], "-o", color="tab:blue" if right else "tab:gray", ms=3, lw=2)
    angles = model.segment_angles(q)
    _angle_arc(ax, P["hip"], 90, np.degrees(angles[0]), 0.16, "q2 trunk\n(+ = lean back)", "k")
    _angle_arc(ax, P["hip"], -90 + np.degrees(angles[0]), np.degrees(q[F.RIGHT_HIP]), 0.22,
               "q3 right hip\n(+ = flexion)", "tab:blue")
    _angle_arc(ax, P["r_knee"], -90 + np.degrees(angles[1]), np.degrees(q[F.RIGHT_KNEE]), 0.14,
               "q4 right knee\n(− = flexion)", "tab:blue")
    _angle_arc(ax, P["r_ankle"], np.degrees(angles[2]), np.degrees(q[F.RIGHT_ANKLE]), 0.12,
               "q5 right ankle\n(+ = dorsiflexion)", "tab:blue")
    for name in ("r_knee", "r_ankle"):  # dotted: the parent segment's direction
        parent = angles[1] if name == "r_knee" else angles[2]
        d = np.array([np.sin(parent), -np.cos(parent)]) if name == "r_knee" else np.array(
            [np.cos(parent), np.sin(parent)])
        ax.plot(*np.column_stack([P[name], P[name] + 0.2 * d]), ":", color="0.5", lw=0.8)
    ax.annotate("", xy=(0.35, 0.02), xytext=(-0.05, 0.02),
                arrowprops={"arrowstyle": "-|>", "color": "k"})
    ax.annotate("", xy=(-0.05, 0.42), xytext=(-0.05, 0.02),
                arrowprops={"arrowstyle": "-|>", "color": "k"})
    ax.text(0.36, 0.02, "x (walking)", fontsize=8, va="center")
    ax.text(-0.05, 0.44, "y", fontsize=8, ha="center")
    ax.text(P["hip"][0] + 0.03, P["hip"][1] - 0.03, "(q0, q1) = hip", fontsize=8)
    ax.set_title("Full model: q = [x, y, trunk, hipR, kneeR, ankleR,\n"
                 "hipL, kneeL, ankleL, shoulderR, elbowR, shoulderL, elbowL]", fontsize=9)


def _reduced_panel(ax) -> None:  # type: ignore[no-untyped-def]
    model = sg.ReducedModel(sg.presets.winter_subject())
    phi = np.array([0.35, 0.15, -0.5, -0.45, 0.2])
    P = dict(zip(model.point_names, model.point_positions(phi), strict=True))
    for chain, colour in ((("stance_ankle", "stance_knee", "hip"), "tab:blue"),
                          (("hip", "swing_knee", "swing_ankle"), "tab:gray")):
        pts = np.array([P[n] for n in chain])
        ax.plot(pts[:, 0], pts[:, 1], "-o", color=colour, ms=3, lw=2)
    hip = P["hip"]
    top = hip + 0.45 * np.array([-np.sin(phi[4]), np.cos(phi[4])])
    ax.plot([hip[0], top[0]], [hip[1], top[1]], "-", color="k", lw=2)
    for centre, up, angle, label in ((P["stance_ankle"], True, phi[0], "φ1"),
                                     (P["stance_knee"], True, phi[1], "φ2"),
                                     (hip, True, phi[4], "φ6"), (hip, False, phi[3], "φ5"),
                                     (P["swing_knee"], False, phi[2], "φ4")):
        base = 90 if up else -90
        ref = np.radians(base)
        ax.plot([centre[0], centre[0] + 0.18 * np.cos(ref)], [centre[1], centre[1] + 0.18 * np.sin(ref)],
                ":", color="0.5", lw=0.8)
        _angle_arc(ax, centre, base, np.degrees(angle), 0.16, label, "tab:red")
    ax.set_title("Reduced model: φ = [φ1, φ2, φ4, φ5, φ6], absolute,\n"
                 "from the upward (φ1, φ2, φ6) or downward (φ4, φ5) vertical", fontsize=9)


def main() -> Path:
    fig, axes = plt.subplots(1, 2, figsize=(10, 6.2))
    _full_panel(axes[0])
    _reduced_panel(axes[1])
    for ax in axes:
        ax.set_aspect("equal")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    fig.suptitle("sagittal conventions: x forward, y up, every angle positive counter-clockwise",
                 fontsize=11)
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=110)
    return OUT


if __name__ == "__main__":
    print(f"wrote {main()}")
