"""The ``sagittal`` command line: thin shells over library calls.

Every expected failure (bad parameters, missing file, unwritable output) ends with one line on
stderr and exit status 2, found before any long work where it can be: the output destination
is checked first, then the settings. Outputs are written atomically, and only over a file the
user names or a folder an earlier run wrote (:mod:`sagittal.files`). An interrupt (Ctrl-C,
SIGTERM) ends with one line and exit status 130, leaving nothing half-written.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from sagittal.errors import SagittalError, shown
from sagittal.files import check_output_file, check_output_folder, check_study_folder, write_atomic
from sagittal.params import BodyParameters, load_params, presets, save_params

__all__ = ["main"]

PRESETS = presets.PRESETS


class _UsageError(SagittalError):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors as one line (and exit status 2), as every other error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _body(args: argparse.Namespace) -> BodyParameters:
    if args.params is not None:
        return load_params(args.params)
    if args.preset not in PRESETS:
        raise _UsageError(f"--preset {shown(args.preset)}: expected one of {', '.join(PRESETS)}")
    return PRESETS[args.preset]()


def _add_body_options(p: argparse.ArgumentParser) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("--preset", default="winter_subject",
                       help=f"built-in body: {', '.join(PRESETS)} (adult = {presets.ADULT_MASS_KG:g} kg, "
                            f"{presets.ADULT_HEIGHT_M:g} m); "
                            "default winter_subject")
    group.add_argument("--params", type=Path, metavar="FILE", help="body parameters (TOML)")


def _fmt(x: float | None) -> str:
    return "not installed" if x is None else f"{x:.1e}"


def _check_text(report: Any) -> str:
    lines = [f"sagittal check: body '{report.body}', total mass {report.total_mass_kg:.3f} kg", "",
             f"{'segment':<20}{'mass kg':>9}{'length m':>10}{'com m':>9}{'I kg m2':>10}"]
    for s in report.segments:
        lines.append(f"{s['segment']:<20}{s['mass_kg']:>9.4f}{s['length_m']:>10.4f}"
                     f"{s['com_from_proximal_m']:>9.4f}{s['inertia_com_kg_m2']:>10.5f}")
    lines += ["", "verification (largest relative difference over random states; computed now)"]
    rows = [("vs Pinocchio: mass matrix", "pinocchio_mass_matrix"),
            ("vs Pinocchio: C v + G", "pinocchio_bias"),
            ("vs Pinocchio: inverse dynamics", "pinocchio_inverse_dynamics"),
            ("vs Pinocchio: centre of mass", "pinocchio_center_of_mass"),
            ("vs MuJoCo: mass matrix", "mujoco_mass_matrix"),
            ("vs MuJoCo: bias forces", "mujoco_bias"),
            ("skew-symmetry of M' - 2C", "skew_symmetry_residual"),
            ("forward(inverse(a)) - a", "forward_inverse_identity"),
            ("passive energy drift", "passive_energy_drift")]
    header = f"{'':<34}" + "".join(f"{m.model + f' ({m.states})':>16}" for m in report.models)
    lines.append(header)
    for label, key in rows:
        lines.append(f"{label:<34}" + "".join(f"{_fmt(getattr(m, key)):>16}" for m in report.models))
    if report.models:
        lines.append(f"(energy drift over {report.models[0].passive_energy_seconds:g} s of passive, "
                     "frictionless motion: reduced model falling about the ankle, full model in flight)")
    lines += [f"note: {n}" for n in report.notes]
    lines.append(f"wall time {report.wall_time_s:.1f} s")
    return "\n".join(lines)


def _cmd_check(args: argparse.Namespace) -> int:
    from sagittal.model.verification import verify_body

    if not 1 <= args.states <= 100_000:
        raise _UsageError(f"--states {args.states}: expected an integer in 1 … 100000")
    report = verify_body(_body(args), states=args.states, seed=args.seed)
    print(json.dumps(report.to_dict(), indent=2) if args.json else _check_text(report))
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from sagittal.model import FullModel, ReducedModel
    from sagittal.model.export import mjcf_string, urdf_string

    body = _body(args)
    model = FullModel(body) if args.model == "full" else ReducedModel(body)
    text = urdf_string(model) if args.format == "urdf" else mjcf_string(model)
    if args.output is None:
        sys.stdout.write(text)
    else:
        write_atomic(args.output, text)
        print(f"wrote {args.output}")
    return 0


def _cmd_params(args: argparse.Namespace) -> int:
    body = _body(args)
    if args.output is None:
        import tomli_w

        from sagittal.params.io import body_to_dict

        sys.stdout.write(tomli_w.dumps(body_to_dict(body)))
    else:
        save_params(body, args.output)
        print(f"wrote {args.output}")
    return 0


def _winter_data(args: argparse.Namespace) -> Path | None:
    """Winter's tables to use: ``--data`` if given (its absence is then an error downstream),
    else the default folder (the packaged copy, or ``$SAGITTAL_WINTER_DIR``) if it exists, else
    None (the command runs on built-in data)."""
    from sagittal.reference.gait import default_winter_dir

    if args.data is not None:
        return Path(args.data)
    folder = default_winter_dir()
    return folder if folder.is_dir() else None


def _cmd_reference(args: argparse.Namespace) -> int:
    from sagittal.analysis.reference_figures import (
        plot_joint_accelerations,
        plot_joint_angles,
        plot_joint_velocities,
        reference_series,
    )
    from sagittal.files import atomic_directory
    from sagittal.reference.builtin import builtin_gait
    from sagittal.reference.gait import load_winter_angles

    gait = builtin_gait()
    data_dir = _winter_data(args)
    winter = load_winter_angles(data_dir) if data_dir is not None else None
    series = reference_series(gait, args.side)
    with atomic_directory(args.output) as out:
        (out / "reference_series.csv").write_text(series.to_csv(), encoding="utf-8")
        for name, plot in (("fig09_joint_angles", plot_joint_angles),
                           ("fig10_joint_velocities", plot_joint_velocities),
                           ("fig11_joint_accelerations", plot_joint_accelerations)):
            plot(series, winter).savefig(out / f"{name}.png", dpi=120)
    source = f"with Winter's Table A.4 from {data_dir}" if winter else "built-in fit only (no data)"
    print(f"wrote {args.output}: Figs. 9-11 and reference_series.csv ({source})")
    return 0


def _cmd_msip(args: argparse.Namespace) -> int:
    from sagittal.analysis.msip_figures import (
        fit_series_csv,
        plot_msip_energies,
        plot_msip_ground_force,
        samples_csv,
    )
    from sagittal.conventions import GRAVITY_M_S2
    from sagittal.files import atomic_directory
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.reference.msip import MSIPParameters
    from sagittal.reference.msip_walk import find_periodic_gait, fit_force_plate

    mass = _body(args).total_mass_kg
    walk = find_periodic_gait(MSIPParameters(mass, args.stiffness, 1.0), args.speed, args.step_length)
    walk_samples = walk.stride.sample()
    data_dir = _winter_data(args)
    fit = None
    if data_dir is not None:
        fit = fit_force_plate(load_winter_force_plate(data_dir), two_springs=not args.single_spring,
                              left_weight=args.left_weight)
    summary: dict[str, Any] = {
        "periodic_walk": {
            "mass_kg": mass, "speed_m_s": walk.speed_m_s, "step_length_m": walk.step_length_m,
            "step_time_s": walk.step_time_s, "stiffness_N_per_m": walk.params.stiffness_N_per_m,
            "rest_length_m": walk.params.rest_length_m, "angle_of_attack_rad": walk.angle_of_attack_rad,
            "double_support_s": walk.double_support_s,
            "stride_periodicity_error": walk.stride_periodicity_error},
    }
    if fit is not None:
        summary["force_plate_fit"] = {
            "two_springs": fit.two_springs, "left_weight": fit.left_weight,
            "rms_vertical_bw": fit.rms_vertical_bw, "r_vertical": fit.r_vertical,
            "rms_horizontal_bw": fit.rms_horizontal_bw, "r_horizontal": fit.r_horizontal,
            "parameters": fit.values, "at_bound": list(fit.at_bound),
            "rest_length_over_standing_com_height": fit.rest_length_ratio,
            "both_springs_in_double_support": fit.both_springs_in_double_support,
            "mean_speed_m_s": fit.mean_speed_m_s}
    with atomic_directory(args.output) as out:
        if fit is not None:
            plot_msip_ground_force(fit).savefig(out / "fig04_msip_ground_force.png", dpi=120)
            (out / "msip_fit.csv").write_text(fit_series_csv(fit), encoding="utf-8")
        else:
            plot_msip_ground_force(samples=walk_samples, body_weight_N=mass * GRAVITY_M_S2).savefig(
                out / "fig04_msip_ground_force.png", dpi=120)
        plot_msip_energies(walk_samples).savefig(out / "fig05_msip_energy.png", dpi=120)
        (out / "msip_walk.csv").write_text(samples_csv(walk_samples), encoding="utf-8")
        (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float), encoding="utf-8")
    print(f"periodic MSIP walk: {walk.speed_m_s:.3f} m/s, step {walk.step_length_m:.3f} m, "
          f"l0 {walk.params.rest_length_m:.4f} m, angle of attack "
          f"{np.degrees(walk.angle_of_attack_rad):.2f} deg, periodicity error "
          f"{walk.stride_periodicity_error:.1e}")
    print(fit.summary() if fit is not None else "no force plate data: Fig. 4 shows the periodic walk")
    print(f"wrote {args.output}")
    return 0


def _desired_motion(args: argparse.Namespace) -> tuple[Any, Any]:
    from sagittal.inverse.nominal_motion import nominal_motion
    from sagittal.model import FullModel
    from sagittal.reference.segment_reference import builtin_segment_reference

    if not 10 <= args.samples <= 100_000:
        raise _UsageError(f"--samples {args.samples}: expected an integer in 10 … 100000")
    model = FullModel(_body(args))
    gait = builtin_segment_reference()  # absolute segment angles: the physical base motion
    t = np.linspace(0.0, gait.period_s, args.samples, endpoint=False)
    return model, nominal_motion(model, gait, t, base=args.base)


def _cmd_torques(args: argparse.Namespace) -> int:
    from sagittal.analysis.inverse_figures import plot_ground_force, plot_nominal_torques, torques_csv
    from sagittal.conventions import FullJoint
    from sagittal.files import atomic_directory
    from sagittal.inverse.inverse_plant import compare_with_force_plate, full_inverse_plant
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.reference.segment_reference import builtin_segment_reference as motion_gait

    model, motion = _desired_motion(args)
    plant = full_inverse_plant(model, motion)
    data_dir = _winter_data(args)
    plate = load_winter_force_plate(data_dir) if data_dir is not None else None
    summary: dict[str, Any] = {
        "samples": len(motion), "foot_model": plant.foot_model,
        "admissible_fraction": float(np.mean(plant.admissible)),
        "peaks_bw_ll": {j.name.lower(): {"max": plant.peak(j, 1.0), "min": plant.peak(j, -1.0)}
                        for j in (FullJoint.RIGHT_HIP, FullJoint.RIGHT_KNEE, FullJoint.RIGHT_ANKLE)}}
    if plate is not None:
        from sagittal.inverse.nominal_motion import nominal_motion

        stance_t = plate.time_s[plate.stance_mask()] - plate.stance_window()[0]
        at_plate = full_inverse_plant(model, nominal_motion(model, motion_gait(), stance_t, base=args.base))
        for source in ("right_foot", "com", "transfer", "total"):
            c = compare_with_force_plate(model, at_plate, plate, source=source)
            summary[f"grf_vs_plate_{source}"] = {
                "correlation_horizontal_vertical": list(c.correlation), "rms_bw": list(c.rms_bw),
                "single_support_correlation": list(c.single_correlation),
                "single_support_rms_bw": list(c.single_rms_bw)}
        from sagittal.inverse.human import winter_joint_moments
        from sagittal.inverse.human_comparison import compare_with_human
        from sagittal.reference.gait import WINTER_FRAME_INTERVAL_S as frame_s

        frames_t = np.arange(69) * frame_s
        at_frames = full_inverse_plant(model, nominal_motion(model, motion_gait(), frames_t, base=args.base))
        human = compare_with_human(at_frames, winter_joint_moments(data_dir), 28, frame_s,  # HCR frame 28
                                   model.total_mass_kg)
        summary["vs_human_bottom_up_single_support"] = human.as_dict()
    with atomic_directory(args.output) as out:
        plot_nominal_torques(plant).savefig(out / "fig15_nominal_torques.png", dpi=120)
        plot_ground_force(plant, plate).savefig(out / "fig18_ground_force.png", dpi=120)
        (out / "torques.csv").write_text(torques_csv(plant), encoding="utf-8")
        (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float), encoding="utf-8")
    print(json.dumps(summary, indent=2, default=float))
    print(f"wrote {args.output}")
    return 0


def _cmd_zmp(args: argparse.Namespace) -> int:
    from sagittal.analysis.inverse_figures import plot_zmp, zmp_trace
    from sagittal.files import atomic_directory

    model, motion = _desired_motion(args)
    trace = zmp_trace(model, motion)
    defined = np.isfinite(trace.margin_m)
    inside = float(np.mean(trace.margin_m[defined] >= 0.0)) if defined.any() else float("nan")
    with atomic_directory(args.output) as out:
        plot_zmp(trace).savefig(out / "fig14_zmp.png", dpi=120)
        rows = ["gait_cycle_pct,zmp_x_m,support_min_m,support_max_m,margin_m"]
        rows += [f"{c:.3f},{z:.6g},{lo:.6g},{hi:.6g},{m:.6g}" for c, z, lo, hi, m in zip(
            trace.cycle_percent, trace.zmp_x_m, trace.support_min_m, trace.support_max_m, trace.margin_m,
            strict=True)]
        (out / "zmp.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    print(f"ZMP inside the support polygon in {100 * inside:.1f} % of the {int(defined.sum())} of "
          f"{len(motion)} samples where it is defined; smallest margin "
          f"{float(np.nanmin(trace.margin_m)):.4f} m")
    print(f"wrote {args.output}")
    return 0


def _bounced(landings: list[dict[str, Any]]) -> str:
    """" (N bounced)" for the landings after which the foot left the floor again, else ""."""
    return f" ({len(landings)} bounced)" if landings else ""


def _cmd_walk(args: argparse.Namespace) -> int:
    from sagittal.analysis.walk_report import disturbance_sentence, write_run_folder
    from sagittal.reference.force_plate import load_winter_force_plate
    from sagittal.sim.kernel_cache import walk_kernels_cold
    from sagittal.sim.walk_setup import WalkConfig, load_walk_config, run_walk, walk_config_toml

    overrides: dict[str, Any] = {}
    for option, key in (("cycles", "cycles"), ("controller", "controller"), ("start", "start"),
                        ("initial_error_deg", "initial_error_deg"), ("disturbances", "disturbances"),
                        ("mass_mismatch", "mass_mismatch"),
                        ("delay_ms", "sensor_delay_ms"), ("noise_deg", "noise_deg"), ("seed", "seed"),
                        ("foot", "foot"), ("plant", "plant"), ("gait", "gait"),
                        ("stance_design", "stance_design"), ("phase_reset_ms", "phase_reset_ms"),
                        ("landing_extension_ms", "landing_extension_ms"),
                        ("impact_window_ms", "impact_window_ms"),
                        ("impact_rate_errors", "impact_rate_errors"), ("nominal", "nominal"),
                        ("engine", "engine"), ("arms", "arms"), ("bandwidth_hz", "bandwidth_hz"),
                        ("integral_fraction", "integral_fraction"),
                        ("trailing_release", "trailing_release"), ("trunk_weight", "trunk_weight")):
        if getattr(args, option) is not None:
            overrides[key] = getattr(args, option)
    if args.no_impacts:
        overrides["impacts"] = False
    if args.calibrate_mass:
        overrides["calibrate_mass"] = True
    if args.push is not None:
        try:
            when, impulse = (float(x) for x in args.push.split(":"))
        except ValueError:
            raise _UsageError(f"--push {shown(args.push)}: expected TIME:IMPULSE, e.g. 2.0:20") from None
        overrides.update(push_time_s=when, push_N_s=impulse)
    config = (load_walk_config(args.config, overrides) if args.config is not None
              else WalkConfig(**overrides))
    data_dir = _winter_data(args)
    plate = load_winter_force_plate(data_dir) if data_dir is not None else None
    if walk_kernels_cold(config.plant, config.engine):
        # Measured on this project's 2-core machine: ~65 s for the compiled walk idle, ~3 min loaded.
        how_long = "one to three minutes" if config.engine == "compiled" else "about a minute and a half"
        print(f"sagittal walk: compiling the numba kernels for this machine (first run only, {how_long}) ...",
              file=sys.stderr, flush=True)

    def progress(fraction: float) -> None:
        bar = "#" * int(30 * fraction)
        print(f"\rwalking [{bar:<30}] {100 * fraction:5.1f} %", end="", file=sys.stderr, flush=True)

    record = run_walk(config, progress)
    print(file=sys.stderr)
    folder = write_run_folder(record, args.output, walk_config_toml(config), plate)
    rms = record.metrics["rms_error_deg_from_cycle_2"]
    print(disturbance_sentence(record.metrics["disturbances"]))
    print(f"{record.status}{': ' + record.reason if record.reason else ''}; "
          f"{record.metrics['simulated_s']:.2f} s walked, {record.metrics['heel_strikes']} heel strikes"
          f"{_bounced(record.metrics['bounced_landings'])}, "
          f"RMS ankle {rms['right_ankle']:.2f}/{rms['left_ankle']:.2f}°, knee "
          f"{rms['right_knee']:.2f}/{rms['left_knee']:.2f}° (right/left, from cycle 2)")
    print(f"wrote {folder}")
    return 0 if record.status == "COMPLETED" else 1


def _cmd_sweep(args: argparse.Namespace) -> int:
    import importlib.util

    missing = [m for m in ("distributed", "pyarrow") if importlib.util.find_spec(m) is None]
    if missing:
        raise _UsageError(f"needs {' and '.join(missing)}: pip install 'sagittal[study]'")
    from sagittal.sim.kernel_cache import walk_kernels_cold
    from sagittal.study import example_text
    from sagittal.study.results import ERROR, done_ids
    from sagittal.study.study_config import load_study, study_from_text
    from sagittal.study.sweep import ProgressLine, available_cores, run_study

    if (args.study is None) == (args.example is None):
        raise _UsageError("give one study: a STUDY.toml file or --example NAME")
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise _UsageError(f"--workers {args.workers}: expected an integer in 1 … 1024")
    out = args.output if args.output is not None else Path("out/sweep") / (args.example or args.study.stem)
    check_study_folder(out)
    study = (load_study(args.study) if args.study is not None
             else study_from_text(example_text(args.example), f"example {args.example}", args.example))
    done = len({p.point_id for p in study.points} & (done_ids(out) if out.is_dir() else set()))
    todo = len(study.points) - done
    where = (f"the cluster at {args.scheduler}" if args.scheduler is not None
             else f"{min(args.workers or available_cores(), todo)} local workers")
    print(f"sagittal sweep: study {study.name!r}: {len(study.points)} walks, {done} done in {out}"
          + (f"; walking {todo} on {where}" if todo else ""), file=sys.stderr, flush=True)
    if todo and args.scheduler is None and walk_kernels_cold():
        print("sagittal sweep: the workers compile the numba kernels for this machine first (first run only, "
              "about a minute and a half) ...", file=sys.stderr, flush=True)
    try:
        result = run_study(study, out, workers=args.workers, scheduler=args.scheduler,
                           progress=None if args.no_progress else ProgressLine())
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"the walks finished so far are saved in {out}; run the same command "
                                "again to walk the rest") from None
    counts = ", ".join(f"{s} {n}" for s, n in result.statuses.most_common())
    rate = (f" ({len(result.ran) / result.wall_s:.2f} walks/s on {result.workers} workers)"
            if result.ran else "")
    print(f"{len(result.ran)} walks in {result.wall_s:.0f} s{rate}; {sum(result.statuses.values())} of "
          f"{result.points} done: {counts}")
    print(f"wrote {out / 'report.html'}")
    return 1 if result.statuses[ERROR] else 0


def _cmd_audit(args: argparse.Namespace) -> int:
    from sagittal.audit import run_audit

    report = run_audit()
    print(json.dumps(report.to_dict(), indent=2) if args.json else report.to_text())
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sagittal",
        description="Planar biped dynamics after Kljuno & Williams (2010), derived and checked.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in (_add_check_command, _add_export_command, _add_params_command, _add_reference_command,
                _add_msip_command, _add_desired_command, _add_walk_command, _add_sweep_command,
                _add_synthesize_command, _add_audit_command):
        add(sub)
    return parser


def _add_check_command(sub: Any) -> None:
    """``sagittal check``: body summary and live verification."""
    p = sub.add_parser("check", help="body summary and live verification of both models")
    _add_body_options(p)
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--states", type=int, default=200, help="random states per model (default 200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random states (default 0)")
    p.set_defaults(run=_cmd_check)


def _add_export_command(sub: Any) -> None:
    """``sagittal export``: URDF or MJCF."""
    p = sub.add_parser("export", help="write the model as URDF or MJCF")
    p.add_argument("format", choices=["urdf", "mjcf"])
    _add_body_options(p)
    p.add_argument("--model", choices=["full", "reduced"], default="full")
    p.add_argument("-o", "--output", type=Path, metavar="FILE", help="output file (default stdout)")
    p.set_defaults(run=_cmd_export)


def _add_params_command(sub: Any) -> None:
    """``sagittal params``: body parameters as TOML."""
    p = sub.add_parser("params", help="write body parameters as TOML, to edit and load with --params")
    _add_body_options(p)
    p.add_argument("-o", "--output", type=Path, metavar="FILE", help="output file (default stdout)")
    p.set_defaults(run=_cmd_params)


def _add_reference_command(sub: Any) -> None:
    """``sagittal reference``: the reference gait's figures and series."""
    p = sub.add_parser("reference", help="the reference gait: Figs. 9-11 (PNG) and the series (CSV)")
    p.add_argument("-o", "--output", type=Path, default=Path("out/reference"),
                   help="output folder (default out/reference)")
    p.add_argument("--data", type=Path, metavar="DIR",
                   help="Winter's tables to overlay (default: the packaged copy)")
    p.add_argument("--side", choices=["right", "left"], default="right")
    p.set_defaults(run=_cmd_reference, writes="folder")


def _add_msip_command(sub: Any) -> None:
    """``sagittal msip``: the MSIP reference model."""
    p = sub.add_parser("msip", help="the MSIP reference model: Figs. 4-5 (PNG), series (CSV), fit summary")
    _add_body_options(p)
    p.add_argument("-o", "--output", type=Path, default=Path("out/msip"),
                   help="output folder (default out/msip)")
    p.add_argument("--data", type=Path, metavar="DIR",
                   help="Winter's tables to fit (default: the packaged copy)")
    p.add_argument("--speed", type=float, default=1.41, help="periodic walk speed [m/s] (default 1.41)")
    p.add_argument("--step-length", type=float, default=0.707, help="step length [m] (default 0.707)")
    p.add_argument("--stiffness", type=float, default=15000.0, help="leg stiffness [N/m] (default 15000)")
    p.add_argument("--single-spring", action="store_true", help="fit one spring (Fig. 1a) instead of two")
    p.add_argument("--left-weight", type=float, default=0.0,
                   help="weight of the half-stride-shifted plate on the left spring in the fit (default 0)")
    p.set_defaults(run=_cmd_msip, writes="folder")


def _add_desired_command(sub: Any) -> None:
    """``sagittal torques`` and ``sagittal zmp``: the desired motion's nominal torques and ZMP."""
    for name, helptext, run, default in (
            ("torques", "nominal torques of the desired motion: Figs. 15, 18 (PNG), CSV, summary",
             _cmd_torques, "out/torques"),
            ("zmp", "ZMP of the desired motion against the support polygon: Fig. 14, CSV", _cmd_zmp,
             "out/zmp")):
        p = sub.add_parser(name, help=helptext)
        _add_body_options(p)
        p.add_argument("-o", "--output", type=Path, default=Path(default),
                       help=f"output folder (default {default})")
        p.add_argument("--samples", type=int, default=200, help="samples over one cycle (default 200)")
        p.add_argument("--base", choices=["winter_zmp", "winter_body_com", "rolling_foot", "winter_hat_com"],
                       default="winter_zmp",
                       help="how the desired motion's hip moves: Winter's COM height with the ZMP on his "
                            "centre-of-pressure progression (default), on Winter's whole-body COM path, "
                            "from the rolling stance foot, or on Winter's HAT COM path")
        if name == "torques":
            p.add_argument("--data", type=Path, metavar="DIR",
                           help="Winter's tables to compare with (default: the packaged "
                                "copy)")
        p.set_defaults(run=run, writes="folder")


def _add_walk_command(sub: Any) -> None:
    """``sagittal walk``: the closed-loop walk into a run folder."""
    p = sub.add_parser("walk", help="the main job: the closed-loop walk (10 cycles on built-in defaults) "
                                    "into a run folder: config, series, summary, Figs. 15-19, GIF and report")
    p.add_argument("--config", type=Path, metavar="FILE",
                   help="a config.toml of an earlier run (its [walk] table); options below override it")
    p.add_argument("-o", "--output", type=Path, default=Path("out/walk"),
                   help="run folder (default out/walk)")
    p.add_argument("--cycles", type=int, help="gait cycles (default 10)")
    p.add_argument("--controller", choices=["scheduled", "pid", "computed_torque"],
                   help="the paper's gain-scheduled scheme (default) or a baseline")
    p.add_argument("--start", choices=["single_support", "standing"], help="initial state")
    p.add_argument("--foot", choices=["flat", "rolling"],
                   help="rolling soles (default: the heel-strike gait on the contact plant, the time-varying "
                        "single support) or flat ones (default: Winter's flat-footed motion, welded plant)")
    p.add_argument("--gait", metavar="winter|synthesized|heel_strike|ellipse_heel_strike|FOLDER",
                   help="the desired gait: Winter's (flat feet's default), the shipped synthesized ones "
                        "(soft touchdown; heel_strike, rolling feet's default: landing at 0.2 m/s; "
                        "ellipse_heel_strike: the same on the ellipse soles) or a gait folder of "
                        "`sagittal synthesize` (these on --foot rolling)")
    _add_walk_design_options(p)
    p.add_argument("--plant", choices=["welded", "contact"],
                   help="the stance feet welded to the floor by the walk's events (Winter's gait's default), "
                        "or the honest contact plant where the floor decides each step what every foot "
                        "does (a synthesized gait's default)")
    p.add_argument("--nominal", metavar="exact|causal|msip",
                   help="the nominal torques: the inverse plant tabled along the gait (exact, default), the "
                        "causal inverse plant online (causal) or the MSIP's stance torques, Fig. 3 (msip)")
    p.add_argument("--engine", choices=["auto", "python", "compiled"],
                   help="the loop: the Python walk (the readable reference) or the same walk compiled "
                        "(numba; the scheduled controller on the contact plant with rolling feet); default "
                        "auto, compiled where it runs")
    p.add_argument("--initial-error-deg", type=float, help="error added to every leg joint at the start")
    _add_disturbance_options(p)
    p.add_argument("--push", type=str, metavar="TIME:IMPULSE",
                   help="an impulse at the hip: time [s] and forward impulse [N·s], e.g. 2.0:20")
    p.add_argument("--no-impacts", action="store_true", help="switch heel-strike impacts off")
    p.add_argument("--calibrate-mass", action="store_true",
                   help="beyond the paper: scale the controller's model to the body's weight as the pads "
                        "read it over the last gait cycle")
    p.add_argument("--data", type=Path, metavar="DIR",
                   help="Winter's tables for Fig. 18 (default: the packaged copy)")
    p.set_defaults(run=_cmd_walk, writes="folder")


def _add_walk_design_options(p: Any) -> None:
    """``sagittal walk``'s options of the scheduled controller's design and its event handling."""
    p.add_argument("--stance-design", choices=["reduced", "constrained", "time_varying"],
                   help="single support designed on the reduced or the constrained model, or the whole "
                        "body's time-varying LQR over each single support (default along a synthesized gait)")
    p.add_argument("--bandwidth-hz", type=float, metavar="HZ",
                   help="the scheduled controller's loop bandwidth, every joint's LQR weights set for it "
                        "(default 12)")
    p.add_argument("--integral-fraction", type=float, metavar="F",
                   help="integral action within a stride, its corner at F times the bandwidth (default 0: "
                        "the single supports without integrators)")
    p.add_argument("--trailing-release", type=float, metavar="F",
                   help="each double support's trailing leg designed as a stance leg on its toe, its gains "
                        "released to the swing design's over F of the phase (default 0: the swing design "
                        "throughout; every value measured against it in the README)")
    p.add_argument("--trunk-weight", type=float, metavar="W",
                   help="the time-varying single supports' trunk angle weight over a joint angle's "
                        "(default 10)")
    p.add_argument("--phase-reset-ms", type=float, metavar="MS",
                   help="a foot landing or lifting off up to MS ms before the gait does sets the "
                        "reference clock on to it (default 0: off)")
    p.add_argument("--landing-extension-ms", type=float, metavar="MS",
                   help="a swing foot not down at its planned strike keeps the single support's "
                        "reference, extended at its strike rates, for up to MS ms (default 60; 0: off)")
    p.add_argument("--impact-window-ms", type=float, metavar="MS",
                   help="rolling feet: for MS ms after a planned or a sensed heel strike the rate errors are "
                        "fed back impact-invariantly (default 10; 0: off)")
    p.add_argument("--impact-rate-errors", choices=("projected", "dropped"),
                   help="within the impact window after a sensed heel strike the rate errors fed back "
                        "projected (default) or not at all (dropped: of the paper scenario's 20 pushes of "
                        "`sagittal sweep --example push` 16 survive, against 12)")


def _add_sweep_command(sub: Any) -> None:
    """``sagittal sweep``: a study of many walks on Dask into a study folder."""
    from sagittal.study import EXAMPLES

    p = sub.add_parser("sweep", help="a study over walk settings (grid or random), each point a walk, on "
                                     "Dask: a resumable study folder with the table (Parquet), maps, report")
    p.add_argument("study", nargs="?", type=Path, metavar="STUDY.toml",
                   help="the study: [study] mode, [base] walk settings, [axes] the settings varied, [maps]")
    p.add_argument("--example", choices=EXAMPLES,
                   help="run a built-in example study instead (its settings are copied to the study folder)")
    p.add_argument("-o", "--out", dest="output", type=Path, metavar="FOLDER",
                   help="the study folder (default out/sweep/<the study file's name>); a re-run into it "
                        "resumes")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (its workers need "
                            "sagittal)")
    p.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    p.set_defaults(run=_cmd_sweep, writes="study")


def _add_synthesize_command(sub: Any) -> None:
    """``sagittal synthesize`` (its parser and runner in :mod:`sagittal.synthesis.command`)."""
    # `sagittal synthesize` lives in sagittal.synthesis.command (CasADi is imported only when it runs).
    from sagittal.synthesis import command as synthesize

    synthesize.add_parser(sub, _add_body_options).set_defaults(
        run=lambda args: synthesize.run(args, _body(args)), writes="folder")


def _add_disturbance_options(p: Any) -> None:
    """``sagittal walk``'s disturbances: the paper's set or none, and each of its four."""
    p.add_argument("--disturbances", choices=["paper", "none"],
                   help="the defaults of --arms and the next three: the paper's scenario (default: arms "
                        "unmodelled, mismatch 0.1, delay 5 ms, noise 0.1°) or none (the ideal model and "
                        "measurement)")
    p.add_argument("--arms", choices=["modelled", "unmodelled"],
                   help="the arms in the scheduled controller's feedback design, or left out of it and held "
                        "to the gait by their own servos (the paper's scenario)")
    p.add_argument("--mass-mismatch", type=float, help="controller model masses × (1 + this)")
    p.add_argument("--delay-ms", type=float, help="sensor delay [ms]")
    p.add_argument("--noise-deg", type=float, help="angle measurement noise (standard deviation) [deg]")
    p.add_argument("--seed", type=int, help="noise seed")


def _add_audit_command(sub: Any) -> None:
    """``sagittal audit``: the paper's printed equations against the derivation."""
    p = sub.add_parser("audit", help="check the paper's printed equations against the derivation")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(run=_cmd_audit)


def _interrupted(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sagittal`` console script; returns the exit status."""
    args = _parser().parse_args(argv)
    # SIGINT too: a process started with it ignored (as a background job's children are) would
    # not stop on it otherwise.
    previous = {s: signal.signal(s, _interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        output = getattr(args, "output", None)
        checks = {"folder": check_output_folder, "study": check_study_folder}
        if output is not None:
            checks.get(getattr(args, "writes", ""), check_output_file)(output)
        status: int = args.run(args)
    except KeyboardInterrupt as exc:  # a command that keeps what it finished says so in the exception
        print(f"\nsagittal {args.command}: interrupted; {str(exc) or 'nothing was written'}", file=sys.stderr)
        return 130
    except SagittalError as err:
        print(f"sagittal {args.command}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # a file or folder that cannot be read or written
        where = f"{err.filename}: " if err.filename else ""
        print(f"sagittal {args.command}: error: {where}{err.strerror or err}", file=sys.stderr)
        return 2
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
