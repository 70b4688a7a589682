"""Energy and power balance of passive and driven motion (reduced model; full model in flight)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.integrate import solve_ivp

import sagittal as sg
from sagittal.params import JointFriction

TIGHT = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-11}
FRICTIONLESS = JointFriction(0.0, 0.0, 0.0, 0.0, 0.0)


def _simulate(model: sg.ReducedModel | sg.FullModel, q0: np.ndarray, v0: np.ndarray,
              tau: np.ndarray, duration: float = 5.0) -> tuple[np.ndarray, np.ndarray]:
    """Integrate [q, v, W] where W = ∫ (D τ)·q̇ − q̇ᵀ B q̇ dt (work in minus dissipation)."""
    n = model.nq
    gen = model.torque_distribution() @ tau
    B = model.friction_matrix()

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        q, v = x[:n], x[n:2 * n]
        a = model.forward_dynamics(q, v, tau)
        return np.concatenate([v, a, [gen @ v - v @ B @ v]])

    sol = solve_ivp(rhs, (0.0, duration), np.concatenate([q0, v0, [0.0]]), dense_output=False,
                    t_eval=np.linspace(0.0, duration, 501), **TIGHT)
    assert sol.success, sol.message
    energy = np.array([model.total_energy(x[:n], x[n:2 * n]) for x in sol.y.T])
    return energy, sol.y[-1]


def test_reduced_passive_frictionless_motion_conserves_energy() -> None:
    model = sg.ReducedModel(sg.presets.adult(70.0, 1.75, friction=FRICTIONLESS))
    q0 = np.array([0.1, -0.05, 0.2, -0.3, 0.05])
    energy, _ = _simulate(model, q0, np.zeros(5), np.zeros(5))
    drift = np.max(np.abs(energy - energy[0])) / abs(energy[0])
    print(f"reduced model, passive 5 s: relative energy drift {drift:.2e}")
    assert drift <= 1e-8


def test_full_model_in_flight_conserves_energy() -> None:
    model = sg.FullModel(sg.presets.winter_subject(friction=FRICTIONLESS))
    rng = np.random.default_rng(3)
    q0 = np.concatenate([[0.0, 1.0, 0.1], rng.uniform(-0.5, 0.5, 10)])
    v0 = np.concatenate([[1.0, 2.0, 0.5], rng.uniform(-3.0, 3.0, 10)])
    energy, _ = _simulate(model, q0, v0, np.zeros(10))
    drift = np.max(np.abs(energy - energy[0])) / abs(energy[0])
    print(f"full model in flight, 5 s: relative energy drift {drift:.2e}")
    assert drift <= 1e-8


def test_work_of_torques_minus_dissipation_equals_energy_change() -> None:
    """With friction and constant torques, E(T) − E(0) = ∫ τ·θ̇ dt − ∫ q̇ᵀ B q̇ dt."""
    friction = JointFriction(0.5, 0.3, 0.4, 0.2, 0.1)
    for model in (sg.ReducedModel(sg.presets.adult(70.0, 1.75, friction=friction)),
                  sg.FullModel(replace(sg.presets.winter_subject(), friction=friction))):
        rng = np.random.default_rng(4)
        q0 = rng.uniform(-0.3, 0.3, model.nq)
        tau = rng.uniform(-5.0, 5.0, model.nu)
        energy, last = _simulate(model, q0, np.zeros(model.nq), tau)
        gap = abs(energy[-1] - energy[0] - last[-1])
        print(f"{type(model).__name__}: ΔE {energy[-1] - energy[0]:.6f} J, work − dissipation "
              f"{last[-1]:.6f} J, difference {gap:.1e} J")
        assert gap <= 1e-6
