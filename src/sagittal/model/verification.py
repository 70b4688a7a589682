"""Live verification of the models for one body: the figures that ``sagittal check`` prints.

Everything is computed on the spot for the given body: agreement with Pinocchio (from the
exported URDF) and MuJoCo (from the exported MJCF) over random states, skew-symmetry of
Ṁ − 2C, the forward/inverse dynamics identity, and the energy drift of passive frictionless
motion. Pinocchio and MuJoCo are optional (the ``test`` extra); without them their rows say so.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from sagittal.model.planar import FullModel, PlanarModel, ReducedModel
from sagittal.params.body import BodyParameters, JointFriction

__all__ = ["ModelVerification", "VerificationReport", "verify_body"]


@dataclass(frozen=True)
class ModelVerification:
    """Figures for one model (largest over the random states; relative to the reference's
    largest entry). None where the oracle is not installed."""

    model: str
    states: int
    pinocchio_mass_matrix: float | None
    pinocchio_bias: float | None
    pinocchio_inverse_dynamics: float | None
    pinocchio_center_of_mass: float | None
    mujoco_mass_matrix: float | None
    mujoco_bias: float | None
    skew_symmetry_residual: float
    forward_inverse_identity: float
    passive_energy_drift: float
    passive_energy_seconds: float


@dataclass(frozen=True)
class VerificationReport:
    body: str
    total_mass_kg: float
    segments: list[dict[str, Any]]
    models: list[ModelVerification]
    wall_time_s: float
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


def _segments(body: BodyParameters) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    trunk = ("trunk", body.trunk)
    legs = [(f"{s}_{n}", getattr(getattr(body, f"{s}_leg"), n))
            for s in ("right", "left") for n in ("thigh", "shank")]
    arms = [(f"{s}_{n}", getattr(getattr(body, f"{s}_arm"), n))
            for s in ("right", "left") for n in ("upper_arm", "forearm_hand")]
    for name, seg in [trunk, *legs, *arms]:
        rows.append({"segment": name, "mass_kg": seg.mass_kg, "length_m": seg.length_m,
                     "com_from_proximal_m": seg.com_from_proximal_m,
                     "inertia_com_kg_m2": seg.inertia_com_kg_m2})
    for side in ("right", "left"):
        foot = getattr(body, f"{side}_leg").foot
        rows.append({"segment": f"{side}_foot", "mass_kg": foot.mass_kg, "length_m": foot.length_m,
                     "com_from_proximal_m": float(np.hypot(foot.com_forward_m, foot.com_below_ankle_m)),
                     "inertia_com_kg_m2": foot.inertia_com_kg_m2})
    return rows


def _states(model: PlanarModel, rng: np.random.Generator, n: int) -> np.ndarray:
    x = rng.uniform(-np.pi, np.pi, (n, 3, model.nq))
    x[:, 1] *= 5.0 / np.pi
    x[:, 2] *= 20.0 / np.pi
    if model.nq == 13:
        x[:, 0, :2] = rng.uniform(-1.0, 1.0, (n, 2))
    return x


def _pinocchio(model: PlanarModel, states: np.ndarray) -> tuple[float, float, float, float] | None:
    try:
        import pinocchio as pin
    except ImportError:
        return None
    from sagittal.model.export import exported_jacobian, urdf_string

    pm = pin.buildModelFromXML(urdf_string(model))
    data = pm.createData()
    T = exported_jacobian(model)
    errs = np.zeros(4)
    for q, v, a in states:
        qe, ve, ae = T @ q, T @ v, T @ a
        M = pin.crba(pm, data, qe)
        M = np.triu(M) + np.triu(M, 1).T
        errs[0] = max(errs[0], _rel(model.mass_matrix(q), T.T @ M @ T))
        errs[1] = max(errs[1], _rel(model.bias_forces(q, v), T.T @ pin.nonLinearEffects(pm, data, qe, ve)))
        tau = model.generalized_inverse_dynamics(q, v, a) - model.friction(v)
        errs[2] = max(errs[2], _rel(tau, T.T @ pin.rnea(pm, data, qe, ve, ae)))
        com = pin.centerOfMass(pm, data, qe)
        errs[3] = max(errs[3], _rel(model.center_of_mass(q), com[[0, 2]]))
    return float(errs[0]), float(errs[1]), float(errs[2]), float(errs[3])


def _mujoco(model: PlanarModel, states: np.ndarray) -> tuple[float, float] | None:
    try:
        import mujoco
    except ImportError:
        return None
    from sagittal.model.export import exported_jacobian, mjcf_string

    mm = mujoco.MjModel.from_xml_string(mjcf_string(model))
    data = mujoco.MjData(mm)
    T = exported_jacobian(model)
    M = np.zeros((mm.nv, mm.nv))
    err_m = err_b = 0.0
    for q, v, _ in states:
        data.qpos[:] = T @ q
        data.qvel[:] = T @ v
        mujoco.mj_forward(mm, data)
        mujoco.mj_fullM(mm, data, M)  # MuJoCo 4 API: (model, data, dst)
        err_m = max(err_m, _rel(model.mass_matrix(q), T.T @ M @ T))
        err_b = max(err_b, _rel(model.bias_forces(q, v), T.T @ data.qfrc_bias))
    return err_m, err_b


def _skew_and_identity(model: ReducedModel | FullModel, states: np.ndarray) -> tuple[float, float]:
    k, p = model.kernels, model.parameter_vector
    skew = ident = 0.0
    for q, v, a in states:
        mdot = np.einsum("kij,k->ij", k.mass_matrix_derivative(q, p), v)
        N = mdot - 2.0 * model.coriolis_matrix(q, v)
        skew = max(skew, float(np.max(np.abs(N + N.T))) / max(1.0, float(np.max(np.abs(N)))))
        acc = model.forward_dynamics(q, v, model.inverse_dynamics(q, v, a))
        ident = max(ident, float(np.max(np.abs(acc - a))) / max(1.0, float(np.max(np.abs(a)))))
    return skew, ident


def _energy_drift(model: PlanarModel, rng: np.random.Generator, seconds: float) -> float:
    """Relative drift of T + V over passive, frictionless motion (reduced: the chain falls about
    the ankle; full: in flight), DOP853 at rtol = atol = 1e-11."""
    n = model.nq
    q0 = rng.uniform(-0.3, 0.3, n)
    v0 = rng.uniform(-1.0, 1.0, n)
    zero = np.zeros(model.nu)

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[n:], model.forward_dynamics(x[:n], x[n:], zero)])

    sol = solve_ivp(rhs, (0.0, seconds), np.concatenate([q0, v0]), method="DOP853",
                    rtol=1e-11, atol=1e-11, t_eval=np.linspace(0.0, seconds, 101))
    energy = np.array([model.total_energy(x[:n], x[n:]) for x in sol.y.T])
    return float(np.max(np.abs(energy - energy[0])) / abs(energy[0]))


def verify_body(body: BodyParameters, states: int = 200, seed: int = 0,
                energy_seconds: float = 2.0) -> VerificationReport:
    """Verify both models of ``body``; see the module docstring.

    Parameters
    ----------
    body : BodyParameters
    states : int
        Random states per model and oracle.
    seed : int
        Seed of the random states.
    energy_seconds : float
        Length of the passive simulation for the energy drift [s].
    """
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    notes: list[str] = []
    frictionless = replace(body, friction=JointFriction(0.0, 0.0, 0.0, 0.0, 0.0))
    builds: list[tuple[str, type[ReducedModel] | type[FullModel]]] = [("reduced", ReducedModel),
                                                                      ("full", FullModel)]
    results = []
    for name, cls in builds:
        try:
            model = cls(body)
        except ValueError as err:  # e.g. asymmetric legs for the reduced model
            notes.append(f"{name} model skipped: {err}")
            continue
        x = _states(model, rng, states)
        pin_errs = _pinocchio(model, x)
        mj_errs = _mujoco(model, x)
        skew, ident = _skew_and_identity(model, x)
        drift = _energy_drift(cls(frictionless), rng, energy_seconds)
        results.append(ModelVerification(
            model=name, states=states,
            pinocchio_mass_matrix=pin_errs[0] if pin_errs else None,
            pinocchio_bias=pin_errs[1] if pin_errs else None,
            pinocchio_inverse_dynamics=pin_errs[2] if pin_errs else None,
            pinocchio_center_of_mass=pin_errs[3] if pin_errs else None,
            mujoco_mass_matrix=mj_errs[0] if mj_errs else None,
            mujoco_bias=mj_errs[1] if mj_errs else None,
            skew_symmetry_residual=skew, forward_inverse_identity=ident,
            passive_energy_drift=drift, passive_energy_seconds=energy_seconds))
        if pin_errs is None:
            notes.append("pinocchio is not installed: pip install 'sagittal[test]' for the oracle")
        if mj_errs is None:
            notes.append("mujoco is not installed: pip install 'sagittal[test]' for the oracle")
    return VerificationReport(body.name, body.total_mass_kg, _segments(body), results,
                              time.perf_counter() - start, sorted(set(notes)))
