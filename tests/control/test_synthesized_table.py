"""The controller's table along a synthesized gait: contact-consistent motion and torques."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import sagittal as sg
from sagittal.control.cycle_table import CycleTable
from sagittal.control.synthesized_table import GaitSampler, synthesized_cycle_table
from sagittal.conventions import Side
from sagittal.model.contact import FootContact, constraint_drift, constraint_jacobian
from sagittal.sim.walk_setup import WalkConfig
from sagittal.synthesis.gait_folder import default_gait
from sagittal.synthesis.symmetry import MIRROR, TORQUE_MIRROR

DT = default_gait().period_s / 400  # an even number of samples: the halves on the same times


@cache
def _model() -> sg.FullModel:
    return sg.FullModel(sg.presets.winter_subject())


@cache
def _table() -> CycleTable:
    return synthesized_cycle_table(_model(), default_gait(), DT)


def _stance(table: CycleTable, j: int) -> list[Side]:
    config = table.motion.configuration(j)
    lead = config.stance
    return [lead, lead.other] if config.is_double else [lead]


def test_the_tabled_motion_is_consistent_with_its_rolling_contacts() -> None:
    """J q̈ + J̇ q̇ = 0 on the stance feet at every sample (the gait's own q̈ is not: up to tens of
    m/s² in double support), and the torques with some contact forces satisfy the equations of
    motion there."""
    model, table = _model(), _table()
    gait_worst = table_worst = eom_worst = 0.0
    for j in range(0, table.motion.samples, 7):
        q, v, a = table.motion.q[:, j], table.motion.qd[:, j], table.motion.qdd[:, j]
        contacts = [FootContact.at(model, q, s, "rolling") for s in _stance(table, j)]
        J, drift = constraint_jacobian(model, q, contacts), constraint_drift(model, q, v, contacts)
        table_worst = max(table_worst, float(np.abs(J @ a + drift).max()))
        t = j * table.motion.period_s / table.motion.samples
        gait_worst = max(gait_worst, float(np.abs(J @ default_gait().motion(t)[2] + drift).max()))
        generalized = model.mass_matrix(q) @ a + model.bias_forces(q, v) + model.friction(v)
        rest = generalized - model.torque_distribution(q) @ table.torques.tau[:, j]
        lam = np.linalg.lstsq(J.T, rest, rcond=None)[0]
        eom_worst = max(eom_worst, float(np.abs(J.T @ lam - rest).max()))
    assert table_worst < 1e-9
    assert gait_worst > 1.0  # what the projection removes
    assert eom_worst < 1e-6


def test_the_second_half_is_the_mirror_of_the_first() -> None:
    table = _table()
    n = table.motion.samples
    assert n % 2 == 0
    half = n // 2
    q = table.motion.q
    np.testing.assert_allclose(q[MIRROR][2:, :half], q[2:, half:], atol=1e-9)
    tau = table.torques.tau
    np.testing.assert_allclose(tau[TORQUE_MIRROR, :half], tau[:, half:], atol=1e-6)


def test_the_nominal_torques_are_the_gaits_where_it_is_consistent() -> None:
    """In single support the gait's q̈ is nearly consistent (≤ 1.6 m/s² at the contact): there the
    nominal torques stay within 10 % RMS of its own, leg joint by leg joint (measured ≤ 6 %)."""
    table, sampler = _table(), GaitSampler(_model(), default_gait())
    single = [j for j in range(table.motion.samples) if not table.motion.configuration(j).is_double]
    times = [j * table.motion.period_s / table.motion.samples for j in single]
    own = np.column_stack([sampler.gait_torques(t, sampler.feet(t))[0] for t in times])
    change = table.torques.tau[:, single] - own
    legs = slice(0, 6)
    rms = np.sqrt((change[legs] ** 2).mean(axis=1)) / np.sqrt((own[legs] ** 2).mean(axis=1))
    assert rms.max() < 0.10, rms


def test_a_synthesized_gait_is_named_and_checked_in_the_walk_config(tmp_path) -> None:  # type: ignore[no-untyped-def]
    config = WalkConfig(gait="synthesized", foot="rolling")
    assert config.period_s == pytest.approx(default_gait().period_s)
    assert config.scenario().duration_s == pytest.approx(10 * default_gait().period_s)
    with pytest.raises(sg.errors.ParameterError, match="foot"):
        WalkConfig(gait="synthesized", foot="flat")
    with pytest.raises(sg.errors.ParameterError, match="start"):
        WalkConfig(gait="synthesized", foot="rolling", start="standing")
    with pytest.raises(sg.errors.SagittalError, match="nowhere"):
        WalkConfig(gait=str(tmp_path / "nowhere"), foot="rolling")


def _gait_copy(tmp_path, **model) -> str:  # type: ignore[no-untyped-def]
    """The shipped gait folder copied, its [model] table updated."""
    import shutil
    import tomllib

    import tomli_w

    from sagittal.synthesis.gait_folder import DEFAULT_GAIT_DIR

    folder = tmp_path / "gait"
    shutil.copytree(DEFAULT_GAIT_DIR, folder)
    meta = tomllib.loads((folder / "gait.toml").read_text(encoding="utf-8"))
    meta["model"].update(model)
    (folder / "gait.toml").write_text(tomli_w.dumps(meta), encoding="utf-8")
    return str(folder)


def test_the_walk_stands_on_the_gaits_soles_and_body(tmp_path) -> None:  # type: ignore[no-untyped-def]
    shipped = WalkConfig(gait="synthesized", foot="rolling").body()
    assert shipped == sg.presets.winter_subject()  # the shipped gait's two arcs are the preset's
    fitted = {"semi_axis_forward_m": 0.12, "semi_axis_vertical_m": 0.05, "center_forward_m": 0.05}
    folder = _gait_copy(tmp_path, sole="ellipse", sole_parameters_m=fitted)
    body = WalkConfig(gait=folder, foot="rolling").body()
    for side in ("right", "left"):
        sole = body.leg(side).foot.sole
        assert sole.kind == "ellipse"
        assert {k: getattr(sole, k) for k in fitted} == fitted
    with pytest.raises(sg.errors.ParameterError, match="gait"):
        WalkConfig(gait="synthesized", foot="rolling", preset="adult")


def test_a_uniformly_heavier_model_gets_the_gaits_table_at_its_own_scale() -> None:
    """A controller's model 10 % heavier in every segment (the paper's mismatch), without joint
    friction (which does not scale with mass): the same motion and 1.1 × the torques, so the double
    support's split of the load is the gait's (nearest to the gait's unscaled torques and forces it
    was not: the split moved towards them)."""
    import dataclasses

    light = sg.presets.winter_subject()
    light = dataclasses.replace(light, friction=sg.params.body.JointFriction(0.0, 0.0, 0.0, 0.0, 0.0))
    gait, dt = default_gait(), default_gait().period_s / 100
    true = synthesized_cycle_table(sg.FullModel(light), gait, dt)
    heavy = synthesized_cycle_table(sg.FullModel(light.with_masses_scaled(1.1)), gait, dt)
    assert GaitSampler(sg.FullModel(light.with_masses_scaled(1.1)), gait).mass_ratio == pytest.approx(1.1)
    np.testing.assert_allclose(heavy.motion.qdd, true.motion.qdd, rtol=0, atol=1e-8)
    scale = np.abs(true.torques.tau).max()
    np.testing.assert_allclose(heavy.torques.tau, 1.1 * true.torques.tau, rtol=0, atol=1e-9 * scale)
