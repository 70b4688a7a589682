"""The walk's configuration (TOML round trip, strict loading, checked values) and the default
walk it runs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.tracking import leg_joint_errors
from sagittal.conventions import Configuration, FullCoordinate
from sagittal.sim.walk_record import PHASE_NAMES, tracking_by_phase
from sagittal.sim.walk_setup import (
    WalkConfig,
    heel_strike_errors,
    load_walk_config,
    run_walk,
    walk_config_toml,
    walk_metrics,
    walk_parts,
)
from sagittal.synthesis.start_folder import ROLLING_START_GAIT, rolling_start


def test_toml_round_trip(tmp_path: Path) -> None:
    config = WalkConfig(cycles=3, controller="pid", mass_mismatch=0.1, sensor_delay_ms=5.0, noise_deg=0.1,
                        foot="flat")
    path = tmp_path / "config.toml"
    path.write_text(walk_config_toml(config), encoding="utf-8")
    assert load_walk_config(path) == config


@pytest.mark.parametrize("edit, match", [
    (lambda d: d.update(cycels=3), "walk.cycels"),
    (lambda d: d.update(seed=-1), "walk.seed"),
    (lambda d: d.update(dt_ms=10.0), "walk.dt_ms"),
    (lambda d: d.update(controller="mpc"), "controller"),
    (lambda d: d.update(noise_deg=-1.0), "noise_deg"),
    (lambda d: d.update(cycles=2.5), "cycles"),
])
def test_bad_files_name_the_file_and_the_key(tmp_path: Path, edit, match) -> None:  # type: ignore[no-untyped-def]
    import tomli_w

    data = dataclasses.asdict(WalkConfig())
    edit(data)
    path = tmp_path / "config.toml"
    path.write_text(tomli_w.dumps({"walk": data}), encoding="utf-8")
    with pytest.raises(sg.errors.ParameterError, match=match) as info:
        load_walk_config(path)
    assert "config.toml" in str(info.value)


def test_a_partial_file_takes_the_defaults_and_is_written_back_whole(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text("[walk]\ncycles = 3\nnoise_deg = 0.1\n", encoding="utf-8")
    config = load_walk_config(path)
    assert config == WalkConfig(cycles=3, noise_deg=0.1)
    import tomllib

    written = tomllib.loads(walk_config_toml(config))["walk"]
    assert set(written) == {f.name for f in dataclasses.fields(WalkConfig)}


def test_the_adult_preset_is_the_command_lines() -> None:
    from sagittal.cli import PRESETS
    from sagittal.sim.walk_setup import PRESETS as WALK_PRESETS

    assert WALK_PRESETS is PRESETS
    assert PRESETS["adult"]().total_mass_kg == pytest.approx(70.0)


def test_missing_and_broken_files(tmp_path: Path) -> None:
    with pytest.raises(sg.errors.DataFileError, match="not found"):
        load_walk_config(tmp_path / "nope.toml")
    (tmp_path / "bad.toml").write_text("[walk\n", encoding="utf-8")
    with pytest.raises(sg.errors.DataFileError, match="not valid TOML"):
        load_walk_config(tmp_path / "bad.toml")


@pytest.fixture(scope="module")
def default_walk():  # type: ignore[no-untyped-def]
    """Two cycles of the default walk (flat feet, scheduled controller, no disturbance), walked on
    past the samples where the welded plant does what no real foot can."""
    return run_walk(WalkConfig(cycles=2, on_contact_violation="continue", foot="flat", disturbances="none"))


def test_the_default_walk_is_on_time_and_tracks(default_walk) -> None:
    """No disturbance, controller model = plant: every heel strike within 2 ms of the designed
    one, leg-joint RMS error from the second cycle below 0.3° (measured ≤ 0.18°), trunk within
    ±0.3° (measured −0.21 … +0.16° over 10 cycles), the ZMP inside the support polygon on every
    sample where it is defined (the support limit, :mod:`sagittal.control.support_limits`;
    without it, 99.55 % over 10 cycles)."""
    r = default_walk
    T = r.period_s
    strikes = [e for e in r.events if e.kind == "heel_strike"]
    assert len(strikes) == 4
    for e in strikes:  # right strikes at k T, left ones at k T + T/2 (Winter's symmetric events)
        designed = round((e.time_s - (0.5 * T if e.side == "left" else 0.0)) / T) * T + (
            0.5 * T if e.side == "left" else 0.0)
        assert abs(e.time_s - designed) < 2e-3
    assert max(r.metrics["rms_error_deg_from_cycle_2"].values()) < 0.3
    lo, hi = r.metrics["trunk_deg_range_from_cycle_2"]
    assert -0.3 < lo <= hi < 0.3
    assert _zmp_outside(r) == 0


def test_the_default_walk_puts_a_toe_through_the_floor_in_pre_swing(default_walk) -> None:
    """The flat-footed walk's trailing foot rolls on its rolling profile's toe arc in pre-swing
    while the flat sole's toe corner lies outside that arc: the welded plant lets the corner go
    into the floor (measured: 1.14 mm at 0.517 s, 39 mm at its deepest), so the run is not
    COMPLETED but CONTACT_VIOLATED, from the first pre-swing on, and says which foot and point."""
    r = default_walk
    assert r.status == "CONTACT_VIOLATED" and "toe is" in r.reason and "below the floor" in r.reason
    first = next(e for e in r.events if e.kind == "contact_violation")
    strike = next(e for e in r.events if e.kind == "heel_strike")
    lift = next(e for e in r.events if e.kind == "toe_off")
    assert strike.time_s <= first.time_s <= lift.time_s and first.side != strike.side
    assert r.body is not None
    model = sg.FullModel(r.body)
    toe = model.point_names.index(f"{first.side[0]}_toe")
    depth = [-model.point_positions(np.ascontiguousarray(r.q[:, i]))[toe, 1] for i in range(len(r))]
    assert max(depth) > 0.01


def _zmp_outside(record) -> int:  # type: ignore[no-untyped-def]
    defined = np.isfinite(record.zmp_x_m)
    inside = (record.zmp_x_m >= record.support_min_m - 1e-9) & (record.zmp_x_m <= record.support_max_m + 1e-9)
    return int((defined & ~inside).sum())


def test_without_the_support_limit_a_landing_foot_pulls() -> None:
    """The same walk without the double-support projection: right after the first heel strike the
    new foot pulls (the corrections answer the impact's velocity jump), a force no real foot
    carries: the run ends there, CONTACT_VIOLATED, with the foot and the force."""
    r = run_walk(WalkConfig(cycles=1, support_limit=False, foot="flat", disturbances="none"))
    assert r.status == "CONTACT_VIOLATED"
    strike = next(e for e in r.events if e.kind == "heel_strike")
    assert strike.time_s <= r.time_s[-1] < strike.time_s + 0.05
    assert r.events[-1].kind == "contact_violation" and "pulls" in r.reason
    assert r.foot_forces_N[:, 1, -1].min() < 0.0


def test_heel_strike_errors_report_each_strike_and_its_decay(default_walk) -> None:
    """heel_strike_errors: one entry per strike; after the reported decay the error stays below
    0.1° until the next strike, and just before it, it was not."""
    r = default_walk
    entries = r.metrics["heel_strike_errors"]
    strikes = [e for e in r.events if e.kind == "heel_strike"]
    assert [x["time_s"] for x in entries] == [e.time_s for e in strikes]
    errors = np.degrees(np.abs(leg_joint_errors(r.q, r.q_desired))).max(axis=0)
    for n, x in enumerate(entries):
        end = entries[n + 1]["time_s"] if n + 1 < len(entries) else np.inf
        window = (r.time_s >= x["time_s"]) & (r.time_s < end)
        assert x["peak_error_deg"] == pytest.approx(errors[window].max())
        if x["decay_s"] is not None and x["decay_s"] > 0:
            settled = window & (r.time_s >= x["time_s"] + x["decay_s"] - 1e-12)
            assert errors[settled].max() < 0.1
            before = window & (r.time_s < x["time_s"] + x["decay_s"] - 1e-12)
            assert errors[before][-1] >= 0.1


def test_the_metrics_are_their_direct_formulas_to_the_bit(default_walk) -> None:
    """walk_metrics shares its intermediate arrays (one errors array, the window's squares and
    sums, a C-ordered copy for the largest error, bisected strike windows): each figure is still
    the one its direct formula gives, bit for bit."""
    r = default_walk
    errors = np.degrees(leg_joint_errors(r.q, r.q_desired))
    later = r.time_s >= r.time_s[0] + r.period_s
    m = walk_metrics(r, 0.0)
    rms = np.sqrt(np.mean(errors[:, later] ** 2, axis=1))
    assert list(m["rms_error_deg_from_cycle_2"].values()) == rms.tolist()
    assert list(m["max_error_deg_from_cycle_2"].values()) == np.abs(errors[:, later]).max(axis=1).tolist()
    by_phase = m["tracking_by_phase_from_cycle_2"]
    assert by_phase == tracking_by_phase(errors, r.phase, later)
    squared, codes = errors[:, later] ** 2, r.phase[later]
    for name, entry in by_phase.items():
        here = squared[:, codes == PHASE_NAMES.index(name)]
        assert list(entry["rms_error_deg"].values()) == np.sqrt(here.mean(axis=1)).tolist()
    assert m["phases_visited"] == sorted({PHASE_NAMES[p] for p in r.phase.tolist()})
    assert m["heel_strike_errors"] == heel_strike_errors(r)
    largest = np.degrees(np.abs(leg_joint_errors(r.q, r.q_desired))).max(axis=0)
    for n, x in enumerate(m["heel_strike_errors"]):
        end = m["heel_strike_errors"][n + 1]["time_s"] if n + 1 < len(m["heel_strike_errors"]) else np.inf
        window = (r.time_s >= x["time_s"] - 1e-12) & (r.time_s < end - 1e-12)
        assert x["peak_error_deg"] == largest[window].max()


def test_the_default_is_the_rolling_walk_and_flat_feet_take_their_own_defaults(tmp_path: Path) -> None:
    rolling = WalkConfig()
    assert (rolling.foot, rolling.gait, rolling.plant, rolling.stance_design) == (
        "rolling", "heel_strike", "contact", "time_varying")
    flat = WalkConfig(foot="flat")
    assert (flat.gait, flat.plant, flat.stance_design) == ("winter", "welded", "reduced")
    # Winter's gait on rolling feet keeps the welded plant and the paper's reduced design.
    assert (WalkConfig(gait="winter").plant, WalkConfig(gait="winter").stance_design) == ("welded", "reduced")
    # A file's keys and the command line's are merged before the defaults resolve.
    path = tmp_path / "few.toml"
    path.write_text("[walk]\ncycles = 2\n", encoding="utf-8")
    assert load_walk_config(path, {"foot": "flat"}) == WalkConfig(cycles=2, foot="flat")
    # The configuration written names what ran, and reads back the same.
    again = tmp_path / "again.toml"
    again.write_text(walk_config_toml(rolling), encoding="utf-8")
    assert load_walk_config(again) == rolling


def test_a_start_from_standing_on_rolling_feet_into_another_gait_is_refused_when_the_config_is_made(
        ) -> None:
    """Before any set-up (a sweep checks its points by making their configurations): the shipped
    start joins the heel-strike gait only."""
    with pytest.raises(sg.errors.ParameterError, match=r"start = 'standing'.*joins gait = 'heel_strike'"):
        WalkConfig(start="standing", foot="rolling", gait="winter")
    assert WalkConfig(start="standing", foot="flat").start == "standing"
    assert WalkConfig(start="standing").gait == ROLLING_START_GAIT == rolling_start().joined_gait


def test_the_landing_height_weight_reaches_the_design_and_a_bad_one_is_refused() -> None:
    with pytest.raises(sg.errors.ParameterError, match="landing_height_mm"):
        WalkConfig(landing_height_mm=-1.0)
    assert WalkConfig(landing_height_mm=3.0).landing_height_mm == 3.0


def test_the_trunk_weight_reaches_the_single_supports_alone_and_a_bad_one_is_refused(tmp_path: Path) -> None:
    """``trunk_weight`` (default 10) re-weighs the time-varying single supports' trunk, so their
    gains on the trunk's error grow with it, and leaves the double supports' designs as they are;
    a weight outside [0.1, 1000] is refused naming the field, and a config file's is read back."""
    assert WalkConfig().trunk_weight == 10.0
    for bad in (0.0, -1.0, 2000.0, float("nan"), "heavy"):
        with pytest.raises(sg.errors.ParameterError, match="trunk_weight"):
            WalkConfig(trunk_weight=bad)  # type: ignore[arg-type]
    path = tmp_path / "config.toml"
    path.write_text(walk_config_toml(WalkConfig(trunk_weight=20.0)))
    assert load_walk_config(path).trunk_weight == 20.0
    light, heavy = (walk_parts(WalkConfig(cycles=1, disturbances="none", trunk_weight=w)).controller
                    for w in (10.0, 20.0))
    for name, channels in light.channels.items():  # type: ignore[attr-defined]
        others = heavy.channels[name]  # type: ignore[attr-defined]
        if Configuration(name).is_double:
            assert all(np.array_equal(a.gains, b.gains) for a, b in zip(channels, others, strict=True))
        else:
            (a,), (b,) = channels, others
            trunk = list(a.output[:, FullCoordinate.TRUNK]).index(1.0)  # the trunk's error column
            assert np.abs(b.gains[:, :, trunk]).max() > 1.2 * np.abs(a.gains[:, :, trunk]).max()


@pytest.mark.parametrize(("field", "bad_word", "set_to"), [("integral_fraction", "high", 0.05),
                                                           ("trailing_release", "late", 0.4)])
def test_the_design_fractions_are_off_by_default_and_a_bad_one_is_refused(
        tmp_path: Path, field: str, bad_word: str, set_to: float) -> None:
    """``integral_fraction`` (the designs without integral action) and ``trailing_release`` (the
    trailing leg's swing design throughout) are 0 by default; a value outside [0, 1] is refused
    naming the field, and a config file's value is read back."""
    assert getattr(WalkConfig(), field) == 0.0
    for bad in (-0.1, 1.5, float("nan"), bad_word):
        with pytest.raises(sg.errors.ParameterError, match=field):
            WalkConfig(**{field: bad})  # type: ignore[arg-type]
    path = tmp_path / "config.toml"
    path.write_text(walk_config_toml(WalkConfig(**{field: set_to})))  # type: ignore[arg-type]
    assert getattr(load_walk_config(path), field) == set_to


def test_the_paper_disturbances_are_the_default_and_none_turns_them_off(tmp_path: Path) -> None:
    from sagittal.sim.walk_setup import DISTURBANCES, walk_disturbances

    paper = WalkConfig()
    applied = (paper.mass_mismatch, paper.sensor_delay_ms, paper.noise_deg)
    assert applied == DISTURBANCES["paper"] == (0.1, 5.0, 0.1)
    none = WalkConfig(disturbances="none")
    assert (none.mass_mismatch, none.sensor_delay_ms, none.noise_deg) == (0.0, 0.0, 0.0)
    # A value given is kept over its set's, and the record then says the set is not what ran.
    mine = WalkConfig(disturbances="none", sensor_delay_ms=2.0)
    assert (mine.mass_mismatch, mine.sensor_delay_ms, mine.noise_deg) == (0.0, 2.0, 0.0)
    assert walk_disturbances(mine)["name"] == "custom" and walk_disturbances(none)["name"] == "none"
    assert walk_disturbances(paper)["name"] == "paper" and walk_disturbances(paper)["push_N_s"] is None
    # The delay as applied: whole control periods (4.6 ms at 1 ms is 5 ms).
    assert walk_disturbances(WalkConfig(sensor_delay_ms=4.6))["sensor_delay_ms"] == 5.0
    # The written configuration holds the values that ran, so it reruns the same walk.
    path = tmp_path / "w.toml"
    path.write_text(walk_config_toml(mine), encoding="utf-8")
    assert load_walk_config(path) == mine
    for bad in ("paper's", 3, ["paper"]):
        with pytest.raises(sg.errors.ParameterError, match="disturbances"):
            WalkConfig(disturbances=bad)  # type: ignore[arg-type]


def test_the_paper_scenario_leaves_the_arms_out_of_the_controller_design() -> None:
    """``arms`` follows ``disturbances`` (unmodelled in the paper's scenario, modelled without
    disturbances or with a baseline); a value given over its set makes the set "custom"."""
    from sagittal.sim.walk_setup import walk_disturbances

    assert WalkConfig().arms == "unmodelled" and walk_disturbances(WalkConfig())["arms"] == "unmodelled"
    assert WalkConfig(disturbances="none").arms == "modelled"
    assert WalkConfig(controller="pid").arms == "modelled"
    assert walk_disturbances(WalkConfig(controller="pid"))["name"] == "paper"
    assert walk_disturbances(WalkConfig(arms="modelled"))["name"] == "custom"
    assert walk_disturbances(WalkConfig(disturbances="none", arms="unmodelled"))["name"] == "custom"
    with pytest.raises(sg.errors.ParameterError, match="arms"):
        WalkConfig(arms="floppy")
    with pytest.raises(sg.errors.ParameterError, match=r"arms = 'unmodelled'.*baseline"):
        WalkConfig(controller="pid", arms="unmodelled")


def test_the_engine_is_the_compiled_walk_where_it_runs_and_a_refusal_names_the_field() -> None:
    assert WalkConfig().engine == "compiled"
    assert WalkConfig(mass_mismatch=0.1, sensor_delay_ms=5.0, noise_deg=0.1).engine == "compiled"
    for settings in ({"foot": "flat"}, {"filter_hz": 5.0}, {"controller": "pid"}, {"calibrate_mass": True}):
        assert WalkConfig(**settings).engine == "python"
    with pytest.raises(sg.errors.ParameterError, match=r"filter_hz = 5.0.*engine = 'compiled'"):
        WalkConfig(engine="compiled", filter_hz=5.0)
    with pytest.raises(sg.errors.ParameterError, match="engine"):
        WalkConfig(engine="fast")


@pytest.mark.slow
def test_both_engines_walk_the_same_walk() -> None:
    """run_walk through either engine: the same record (tests/sim/test_compiled_walk.py compares
    every series), the metrics from it the same."""
    compiled, python = (run_walk(WalkConfig(cycles=2, engine=engine)) for engine in ("compiled", "python"))
    np.testing.assert_allclose(compiled.q, python.q, rtol=0.0, atol=1e-12)
    assert compiled.events == python.events
    for key in ("rms_error_deg_from_cycle_2", "max_error_deg_from_cycle_2"):
        assert compiled.metrics[key] == pytest.approx(python.metrics[key], abs=1e-9)
    peaks = [[x["peak_error_deg"] for x in r.metrics["heel_strike_errors"]] for r in (compiled, python)]
    assert peaks[0] == pytest.approx(peaks[1], abs=1e-9)


def test_dropping_the_rate_errors_after_a_sensed_strike_holds_a_pushed_landing() -> None:
    """impact_rate_errors = "dropped": the paper's scenario pushed 3 N·s backward at 1.25 s,
    which the projected rate errors fail (their hip correction unloads the just-landed right
    foot: the landing bounces), completes and bounces no landing. A setting without an impact
    window to act in is refused."""
    push = {"cycles": 3, "push_N_s": -3.0, "push_time_s": 1.25}
    projected = run_walk(WalkConfig(**push))
    assert projected.status != "COMPLETED" and projected.metrics["bounced_landings"]
    dropped = run_walk(WalkConfig(**push, impact_rate_errors="dropped"))
    assert dropped.status == "COMPLETED" and dropped.metrics["bounced_landings"] == []
    with pytest.raises(sg.errors.ParameterError) as refused:
        WalkConfig(impact_rate_errors="dropped", impact_window_ms=0.0)
    assert refused.value.field == "impact_rate_errors"
    with pytest.raises(sg.errors.ParameterError, match="impact_rate_errors"):
        WalkConfig(impact_rate_errors="off")
