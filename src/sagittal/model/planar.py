"""The model objects users hold: :class:`ReducedModel` and :class:`FullModel`.

A model is a body's parameters bound to the compiled kernels of one machine-derived system
(:mod:`sagittal.model.codegen`, :mod:`sagittal.model.codegen_c`). Methods are thin: each hot one
is a single call into compiled code. Arrays follow the generalized-coordinate order of
:class:`~sagittal.conventions.ReducedCoordinate` or :class:`~sagittal.conventions.FullCoordinate`;
the equation of motion is eq. (5) of the paper with friction as its own term::

    M(q) q̈ + C(q, q̇) q̇ + G(q) + B q̇ = D τ
"""

from __future__ import annotations

import importlib
import math
import warnings
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np

from sagittal.conventions import GRAVITY_M_S2, FloatArray
from sagittal.errors import ParameterError
from sagittal.model._generated import full as _full_kernels
from sagittal.model._generated import reduced as _reduced_kernels
from sagittal.model.parameters import (
    full_parameter_vector,
    reduced_parameter_dict,
)
from sagittal.params.body import BodyParameters

__all__ = ["FullModel", "Kinematics", "PlanarModel", "ReducedModel"]

# Why the hot dynamics methods call a C extension and not the numba kernels: called from Python at
# 5 and 13 degrees of freedom, numba's per-call dispatch (~200 ns + ~75 ns per array argument)
# and the boxing of each returned array (~375 ns) cost more than the arithmetic (~90-300 ns), so
# inverse dynamics of the reduced model could not get under ~450 ns (half of Pinocchio's rnea).
# The extension (sagittal.model.codegen_c: the same derivation and CSE, so the same results to
# rounding, bit for bit with GCC on x86-64) binds the parameter vector once and reads its
# arguments in place. Everything else (kinematics, derivatives, contact) and compiled loops use
# the numba kernels, ``model.kernels``.


def _load_ckernels() -> tuple[Any, str | None]:
    """The C extension module, or None and why not."""
    try:
        module = importlib.import_module("sagittal.model._generated._ckernels")
    except ImportError as exc:
        return None, f"it cannot be imported ({type(exc).__name__}: {exc})"
    if getattr(module, "SOURCE_HASH", None) != _reduced_kernels.SOURCE_HASH:
        return None, "it was built from other sources than the numba kernels (a stale build)"
    return module, None


_ckernels, _CKERNELS_PROBLEM = _load_ckernels()
if _ckernels is None:
    warnings.warn(
        "sagittal: the C dynamics extension sagittal.model._generated._ckernels is not used: "
        f"{_CKERNELS_PROBLEM}. The model methods fall back to the numba kernels (same results, "
        "but about 0.5-1 µs more per call from Python); reinstall with a C compiler available "
        "(pip install -e .) to build it.", RuntimeWarning, stacklevel=1)

#: The extension's type of each numba kernel module.
_C_TYPES = {_reduced_kernels.__name__: "ReducedKernels", _full_kernels.__name__: "FullKernels"}
_FULL_NQ = int(_full_kernels.NQ)


def _vector(x: Any) -> FloatArray:
    return np.ascontiguousarray(x, dtype=float)


class _NumbaKernels:
    """The C extension's interface (``ReducedKernels(p)``/``FullKernels(p)``) on the numba
    kernels: what the models use when the extension is unavailable."""

    def __init__(self, kernels: ModuleType, p: FloatArray):
        self._k, self._p = kernels, p
        D = np.array(kernels.TORQUE_DISTRIBUTION)
        self._D_inv = np.linalg.inv(D) if D.shape[0] == D.shape[1] else None

    def __reduce__(self) -> tuple[Any, ...]:
        return _numba_kernels, (self._k.__name__, self._p)

    @property
    def parameter_vector(self) -> FloatArray:
        return np.array(self._p)

    def mass_matrix(self, q: Any) -> FloatArray:
        return self._k.mass_matrix(_vector(q), self._p)

    def bias_forces(self, q: Any, v: Any) -> FloatArray:
        return self._k.bias_forces(_vector(q), _vector(v), self._p)

    def dynamics_terms(self, q: Any, v: Any) -> tuple[FloatArray, FloatArray]:
        return self._k.dynamics_terms(_vector(q), _vector(v), self._p)

    def coriolis_matrix(self, q: Any, v: Any) -> FloatArray:
        return self._k.coriolis_matrix(_vector(q), _vector(v), self._p)

    def gravity_forces(self, q: Any) -> FloatArray:
        return self._k.gravity_forces(_vector(q), self._p)

    def friction_matrix(self) -> FloatArray:
        return self._k.friction_matrix(self._p)

    def friction_forces(self, v: Any) -> FloatArray:
        return self._k.friction_forces(_vector(v), self._p)

    def generalized_forces(self, tau: Any) -> FloatArray:
        return self._k.generalized_forces(_vector(tau))

    def inverse_dynamics_generalized(self, q: Any, v: Any, a: Any) -> FloatArray:
        return self._k.inverse_dynamics_generalized(_vector(q), _vector(v), _vector(a), self._p)

    def inverse_dynamics(self, q: Any, v: Any, a: Any) -> FloatArray:
        f = self.inverse_dynamics_generalized(q, v, a)
        return f if self._D_inv is None else self._D_inv @ f

    def forward_dynamics_generalized(self, q: Any, v: Any, Q: Any) -> FloatArray:
        return self._k.forward_dynamics_generalized(_vector(q), _vector(v), _vector(Q), self._p)

    def forward_dynamics(self, q: Any, v: Any, tau: Any) -> FloatArray:
        return self._k.forward_dynamics(_vector(q), _vector(v), _vector(tau), self._p)


def _numba_kernels(module_name: str, p: FloatArray) -> _NumbaKernels:
    return _NumbaKernels(importlib.import_module(module_name), p)


def _bind_kernels(kernels: ModuleType, p: FloatArray) -> Any:
    """The hot dynamics kernels bound to the parameter vector p: the C extension's, else numba's."""
    if _ckernels is not None:
        return getattr(_ckernels, _C_TYPES[kernels.__name__])(p)
    return _NumbaKernels(kernels, p)


@dataclass(frozen=True)
class Kinematics:
    """Positions, velocities and accelerations of named points (eq. 2 and its derivatives).

    Attributes
    ----------
    names : tuple of str
    position, velocity, acceleration : ndarray, shape (npoints, 2)
        World x (forward) and y (up) [m, m/s, m/s²].
    """

    names: tuple[str, ...]
    position: FloatArray
    velocity: FloatArray
    acceleration: FloatArray

    def __getitem__(self, name: str) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(position, velocity, acceleration) of one named point, each (2,)."""
        i = self.names.index(name)
        return self.position[i], self.velocity[i], self.acceleration[i]


class PlanarModel:
    """Common interface of the reduced and the full model (not instantiated directly)."""

    _kernels: ModuleType

    def __init__(self, body: BodyParameters | None, parameters: FloatArray, gravity_m_s2: float):
        self.body = body
        self.gravity_m_s2 = float(gravity_m_s2)
        self._p = np.ascontiguousarray(parameters, dtype=float)
        self._p.setflags(write=False)
        self._ck = _bind_kernels(self._kernels, self._p)  # hot methods: one call each, p bound
        self._B = self._ck.friction_matrix()
        self._B.setflags(write=False)
        self._D = np.array(self._kernels.TORQUE_DISTRIBUTION)
        self._D.setflags(write=False)

    # --- sizes and names -------------------------------------------------------------------
    @property
    def kernels(self) -> ModuleType:
        """The generated kernel module: numba functions of ``(..., p)`` with p =
        :attr:`parameter_vector`, callable from other compiled code, and the model's constant
        maps (``SEGMENT_ANGLE_MAP``, ``TORQUE_DISTRIBUTION``)."""
        return self._kernels

    @property
    def nq(self) -> int:
        """Number of generalized coordinates."""
        return int(self._kernels.NQ)

    @property
    def nu(self) -> int:
        """Number of joint torques."""
        return int(self._kernels.NU)

    @property
    def parameter_vector(self) -> FloatArray:
        """The kernels' parameter vector (read-only), in :attr:`parameter_names` order."""
        return self._p

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(self._kernels.PARAMETER_NAMES)

    @property
    def point_names(self) -> tuple[str, ...]:
        """Names of the points whose kinematics :meth:`kinematics` returns."""
        return tuple(self._kernels.POINT_NAMES)

    @property
    def segment_names(self) -> tuple[str, ...]:
        return tuple(self._kernels.BODY_NAMES)

    @property
    def segment_masses(self) -> FloatArray:
        """Mass of each segment [kg], in :attr:`segment_names` order."""
        names = self.parameter_names
        return np.array([self._p[names.index(n)] for n in self.mass_parameter_names()])

    def mass_parameter_names(self) -> tuple[str, ...]:
        """Names in :attr:`parameter_names` of each segment's mass, in :attr:`segment_names` order
        (a name repeats where the model shares one mass between segments)."""
        raise NotImplementedError

    @property
    def total_mass_kg(self) -> float:
        return float(self.segment_masses.sum())

    # --- dynamics (eq. 5) --------------------------------------------------------------------
    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """M(q), (nq, nq), symmetric positive definite (eq. 9 for the reduced model)."""
        return self._ck.mass_matrix(q)

    def coriolis_matrix(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """C(q, q̇), (nq, nq), friction excluded, with Ṁ − 2C skew-symmetric (eq. 10 less B)."""
        return self._ck.coriolis_matrix(q, v)

    def gravity(self, q: FloatArray) -> FloatArray:
        """G(q) = ∂V/∂q, (nq,) [N·m or N] (eq. 11, with the sign corrected: ERRATA 8)."""
        return self._ck.gravity_forces(q)

    def bias_forces(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """C(q, q̇) q̇ + G(q), (nq,); Pinocchio's ``nonLinearEffects`` (friction excluded)."""
        return self._ck.bias_forces(q, v)

    def friction_matrix(self) -> FloatArray:
        """B = ∂²R/∂q̇² of the Rayleigh function (eq. 8), (nq, nq), constant."""
        return self._B

    def friction(self, v: FloatArray) -> FloatArray:
        """Viscous friction forces B q̇, (nq,)."""
        return self._ck.friction_forces(v)

    def torque_distribution(self, q: FloatArray | None = None) -> FloatArray:
        """D (eq. 12), (nq, nu): generalized forces = D τ. Constant for both models."""
        return self._D

    def forward_dynamics(self, q: FloatArray, v: FloatArray, tau: FloatArray) -> FloatArray:
        """q̈ = M⁻¹ (D τ − C q̇ − G − B q̇), (nq,), for joint torques τ (nu,)."""
        return self._ck.forward_dynamics(q, v, tau)

    def generalized_inverse_dynamics(self, q: FloatArray, v: FloatArray,
                                     a: FloatArray) -> FloatArray:
        """Generalized forces M q̈ + C q̇ + G + B q̇ that give acceleration a, (nq,)."""
        return self._ck.inverse_dynamics_generalized(q, v, a)

    # --- energy ------------------------------------------------------------------------------
    def kinetic_energy(self, q: FloatArray, v: FloatArray) -> float:
        """½ q̇ᵀ M(q) q̇ [J]."""
        v = np.asarray(v, dtype=float)
        return 0.5 * float(v @ self.mass_matrix(q) @ v)

    def potential_energy(self, q: FloatArray) -> float:
        """Σ m g y_com [J], zero at y = 0 (eq. 7 for the reduced model)."""
        return float(self._kernels.potential_energy(q, self._p))

    def total_energy(self, q: FloatArray, v: FloatArray) -> float:
        return self.kinetic_energy(q, v) + self.potential_energy(q)

    # --- kinematics (eq. 2) ---------------------------------------------------------------------
    def segment_angles(self, q: FloatArray) -> FloatArray:
        """Absolute segment angles (CCW from each segment's neutral direction), (nsegments,)."""
        return self._kernels.SEGMENT_ANGLE_MAP @ np.asarray(q, dtype=float)

    def point_positions(self, q: FloatArray) -> FloatArray:
        """Positions of :attr:`point_names`, (npoints, 2) [m]."""
        return self._kernels.point_positions(q, self._p)

    def point_jacobians(self, q: FloatArray) -> FloatArray:
        """∂x/∂q of :attr:`point_names`, (npoints, 2, nq)."""
        return self._kernels.point_jacobians(q, self._p)

    def kinematics(self, q: FloatArray, v: FloatArray | None = None,
                   a: FloatArray | None = None) -> Kinematics:
        """Joints, contact references and segment centres of mass with their derivatives.

        Points are :attr:`point_names` followed by ``com_<segment>`` for each segment and
        ``com`` for the whole body. Velocities and accelerations are zero where v or a is None.
        """
        q = np.ascontiguousarray(q, dtype=float)
        v = np.zeros(self.nq) if v is None else np.ascontiguousarray(v, dtype=float)
        a = np.zeros(self.nq) if a is None else np.ascontiguousarray(a, dtype=float)
        k, p = self._kernels, self._p
        pos = [k.point_positions(q, p), k.body_coms(q, p)]
        jac = [k.point_jacobians(q, p), k.body_com_jacobians(q, p)]
        drift = [k.point_drifts(q, v, p), k.body_com_drifts(q, v, p)]
        w = self.segment_masses / self.total_mass_kg
        pos.append((w @ pos[1])[None])
        jac.append(np.einsum("b,bij->ij", w, jac[1])[None])
        drift.append((w @ drift[1])[None])
        P, J, Jd = np.concatenate(pos), np.concatenate(jac), np.concatenate(drift)
        names = self.point_names + tuple(f"com_{s}" for s in self.segment_names) + ("com",)
        return Kinematics(names, P, J @ v, J @ a + Jd)

    def center_of_mass(self, q: FloatArray) -> FloatArray:
        """Whole-body centre of mass, (2,) [m]."""
        w = self.segment_masses / self.total_mass_kg
        return w @ self._kernels.body_coms(q, self._p)

    def center_of_mass_jacobian(self, q: FloatArray) -> FloatArray:
        """∂com/∂q, (2, nq)."""
        w = self.segment_masses / self.total_mass_kg
        return np.einsum("b,bij->ij", w, self._kernels.body_com_jacobians(q, self._p))

    def center_of_mass_velocity(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """Whole-body centre-of-mass velocity, (2,) [m/s]."""
        return self.center_of_mass_jacobian(q) @ np.asarray(v, dtype=float)

    def center_of_mass_acceleration(self, q: FloatArray, v: FloatArray,
                                    a: FloatArray) -> FloatArray:
        """Whole-body centre-of-mass acceleration, (2,) [m/s²]."""
        w = self.segment_masses / self.total_mass_kg
        drift = w @ self._kernels.body_com_drifts(q, v, self._p)
        return self.center_of_mass_jacobian(q) @ np.asarray(a, dtype=float) + drift

    # --- derivatives for linearisation (eqs. 20-24) --------------------------------------------
    def forward_dynamics_derivatives(self, q: FloatArray, v: FloatArray,
                                     tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Exact ∂q̈/∂q, ∂q̈/∂q̇ (each (nq, nq)) and ∂q̈/∂τ ((nq, nu)) of forward dynamics.

        From M q̈ + b(q, q̇) + B q̇ = D τ: ∂q̈/∂q = −M⁻¹ (∂(M a)/∂q |_{a=q̈} + ∂b/∂q),
        ∂q̈/∂q̇ = −M⁻¹ (∂(C q̇)/∂q̇ + B), ∂q̈/∂τ = M⁻¹ D.
        """
        q = np.ascontiguousarray(q, dtype=float)
        v = np.ascontiguousarray(v, dtype=float)
        k, p = self._kernels, self._p
        acc = k.forward_dynamics(q, v, np.ascontiguousarray(tau, dtype=float), p)
        M = k.mass_matrix(q, p)
        db_dq, db_dv = k.bias_jacobians(q, v, p)
        rhs = np.hstack([k.inertia_jacobian(q, acc, p) + db_dq, db_dv + self._B, -self._D])
        sol = -np.linalg.solve(M, rhs)
        n = self.nq
        return sol[:, :n], sol[:, n:2 * n], sol[:, 2 * n:]

    def input_matrix_derivative(self, q: FloatArray) -> FloatArray:
        """b_d of eq. (24): ∂(M⁻¹ D)/∂q_k stacked as (nq, nq, nu), index [k, i, j].

        ∂(M⁻¹ D)/∂q_k = −M⁻¹ (∂M/∂q_k) M⁻¹ D.
        """
        q = np.ascontiguousarray(q, dtype=float)
        M = self._kernels.mass_matrix(q, self._p)
        dM = self._kernels.mass_matrix_derivative(q, self._p)
        Minv_D = np.linalg.solve(M, self._D)
        return -np.linalg.solve(M, dM @ Minv_D)


def _check_gravity(gravity_m_s2: float) -> float:
    if isinstance(gravity_m_s2, bool) or not isinstance(gravity_m_s2, int | float) \
            or not math.isfinite(gravity_m_s2) or gravity_m_s2 < 0:
        raise ParameterError("gravity_m_s2", gravity_m_s2, "a finite number >= 0 (m/s^2)")
    return float(gravity_m_s2)


class ReducedModel(PlanarModel):
    """The paper's reduced single-support model (eqs. 5–12), corrected.

    q = φ = [φ1, φ2, φ4, φ5, φ6] (:class:`~sagittal.conventions.ReducedCoordinate`),
    τ = [τ1, τ2, τ4, τ5, τ6] (:class:`~sagittal.conventions.ReducedJoint`). The stance ankle is
    fixed at the origin; the swing foot is lumped into the swing shank and the arms into the
    trunk.

    Parameters
    ----------
    body : BodyParameters
    gravity_m_s2 : float, optional
    stance : {"right", "left"}
        Which leg stands; the paper's is the right.
    """

    _kernels = _reduced_kernels

    def __init__(self, body: BodyParameters, gravity_m_s2: float = GRAVITY_M_S2,
                 stance: str = "right"):
        g = _check_gravity(gravity_m_s2)
        if not isinstance(body, BodyParameters):
            raise ParameterError("body", body, "a sagittal.BodyParameters")
        self._paper = reduced_parameter_dict(body, g, stance)
        self.stance = stance
        super().__init__(body, np.array(list(self._paper.values())), g)
        self._D_inv = np.linalg.inv(self._D)

    @classmethod
    def from_paper_parameters(cls, values: dict[str, float]) -> ReducedModel:
        """A reduced model from the paper's symbols directly (``m2 … g``, see
        :meth:`paper_parameters`; ``I2p`` may be left out and is then I2, as in the paper).
        Its :attr:`body` is None."""
        values = dict(values)
        values.setdefault("I2p", values.get("I2", float("nan")))
        names = cls._kernels.PARAMETER_NAMES
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise ParameterError(unknown[0], values[unknown[0]], f"one of {', '.join(names)}")
        for name in names:
            if name not in values:
                raise ParameterError(name, "<missing>", "a value for every paper symbol")
            v = values[name]
            low = 0.0 if name.startswith(("b", "g")) else 1e-300
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                    or v < low:
                raise ParameterError(name, v, "a finite number " + (">= 0" if low == 0 else "> 0"))
        model = cls.__new__(cls)
        model._paper = {n: float(values[n]) for n in names}
        model.stance = "right"
        PlanarModel.__init__(model, None, np.array(list(model._paper.values())),
                             model._paper["g"])
        model._D_inv = np.linalg.inv(model._D)
        return model

    def mass_parameter_names(self) -> tuple[str, ...]:
        return ("m2", "m3", "m4", "m3", "m2p")

    def paper_parameters(self) -> dict[str, float]:
        """The parameters in the paper's symbols (eq. 6); ``m2p`` is m2', ``I2p`` the swing
        shank+foot's centroidal inertia (the paper reuses I2 there)."""
        return dict(self._paper)

    def inverse_dynamics(self, q: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """Joint torques τ (5,) that give acceleration a: τ = D⁻¹ (M a + C q̇ + G + B q̇)."""
        return self._ck.inverse_dynamics(q, v, a)


class FullModel(PlanarModel):
    """The full model: 11 segments, 13 coordinates (hip x, hip y, trunk angle, 10 joints).

    q follows :class:`~sagittal.conventions.FullCoordinate`; τ (10,) follows
    :class:`~sagittal.conventions.FullJoint` and drives q[3:]. Without contact the model is in
    flight; :mod:`sagittal.model.contact` adds the stance constraints.
    """

    _kernels = _full_kernels

    def __init__(self, body: BodyParameters, gravity_m_s2: float = GRAVITY_M_S2):
        g = _check_gravity(gravity_m_s2)
        if not isinstance(body, BodyParameters):
            raise ParameterError("body", body, "a sagittal.BodyParameters")
        super().__init__(body, full_parameter_vector(body, g), g)

    def mass_parameter_names(self) -> tuple[str, ...]:
        return tuple(f"m_{n}" if n == "trunk" else f"m_{n[2:]}_{n[0]}" for n in self.segment_names)

    def inverse_dynamics(self, q: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """Generalized forces (13,) that give acceleration a: Pinocchio's ``rnea`` plus friction B q̇.

        Rows 0–2 are the external force (x, y) [N] and moment [N·m] on the hip/trunk that the
        motion needs (zero for a motion possible in flight); rows 3–12 are the joint torques.
        With ground contact use :mod:`sagittal.model.contact`.
        """
        return self._ck.inverse_dynamics_generalized(q, v, a)

    def forward_dynamics(self, q: FloatArray, v: FloatArray, tau: FloatArray) -> FloatArray:
        """q̈ (13,) in flight under joint torques τ (10,) or generalized forces (13,)."""
        if len(tau) == _FULL_NQ:
            return self._ck.forward_dynamics_generalized(q, v, tau)
        return self._ck.forward_dynamics(q, v, tau)
