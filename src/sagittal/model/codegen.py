"""Generate compiled kernels from the symbolic model: sympy CSE -> Python source -> numba.

The generated modules (``sagittal/model/_generated/{reduced,full}.py``) are committed, so that a
start pays no derivation cost; numba caches their machine code on disk (``cache=True``), so a
second start pays no compilation either. ``scripts/regenerate_kernels.py`` rewrites them, and a
test holds that they are current: each records a hash of the sources it was generated from.

Every kernel is an ``@njit`` function of plain float64 arrays ``(q, [v | a | tau], p)``, callable
from Python and from other compiled code (the closed-loop simulation compiles against them).
They return new arrays, except ``step_terms`` (models with contact points, e.g. the full model's
ankles): everything one contact-constrained step needs — M, C q̇ + G, the point positions and the
contact points' Jacobians and drifts — in one pass (one CSE over all of it, so each sine and
cosine is taken once), written into caller-owned arrays (every entry, zeros included), because
in a compiled loop allocating and zeroing the five arrays cost about as much as the arithmetic.
"""

from __future__ import annotations

import hashlib
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from sagittal.model.symbolic import Derivation, PlanarSystem, derive

__all__ = ["GENERATED_DIR", "KernelOutput", "flat_entries", "generate_module", "source_hash",
           "write_module"]

GENERATED_DIR = Path(__file__).resolve().parent / "_generated"
_SOURCES = ("symbolic.py", "systems.py", "codegen.py", "codegen_c.py")


def source_hash() -> str:
    """SHA-256 of the files the kernels are generated from (and the sympy version).

    One hash for the numba modules and the C extension source (:mod:`sagittal.model.codegen_c`),
    so that a stale file of either kind, or a C extension built from other sources than the numba
    kernels, shows.
    """
    h = hashlib.sha256(sp.__version__.encode())
    here = Path(__file__).resolve().parent
    for name in _SOURCES:
        h.update((here / name).read_bytes())
    return h.hexdigest()


class _Printer(PythonCodePrinter):
    """Plain ``math`` calls, which numba compiles to intrinsics."""

    def _print_Symbol(self, expr: sp.Symbol) -> str:
        return str(expr.name)


@dataclass
class KernelOutput:
    """One output array of a generated kernel (numba or C, :mod:`sagittal.model.codegen_c`): its
    name in the generated code, its shape and its entries' expressions, flat in C order."""

    name: str
    shape: tuple[int, ...]
    exprs: list[sp.Expr]  # flat, C order


def flat_entries(m: sp.Matrix | Sequence[sp.Matrix]) -> list[sp.Expr]:
    """The entries of a matrix, or of a sequence of matrices one after the other, flat in C order
    (the order of :attr:`KernelOutput.exprs`)."""
    if isinstance(m, sp.MatrixBase):
        return list(m)
    return [e for mat in m for e in mat]


def _kernel(name: str, args: list[tuple[str, list[sp.Symbol]]], outputs: list[KernelOutput],
            doc: str, into: bool = False) -> str:
    """The source of one kernel; ``into``: the outputs are arguments after the inputs, every entry
    written (their shapes checked), nothing returned."""
    printer = _Printer({"fully_qualified_modules": True, "standard": "python3"})
    exprs = [e for out in outputs for e in out.exprs]
    subexprs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t"), order="none")
    used = set().union(*(e.free_symbols for e in exprs)) if exprs else set()
    lines = [f'"""{doc}"""']
    for arg, symbols in args:
        lines.append(f"if {arg}.shape[0] != {len(symbols)}:")
        lines.append(f'    raise ValueError("{name}: {arg} must have {len(symbols)} entries")')
        for i, s in enumerate(symbols):
            if s in used:
                lines.append(f"{s.name} = {arg}[{i}]")
    for sym, sub in subexprs:
        lines.append(f"{sym} = {printer.doprint(sub)}")
    if into:
        checks = []
        for out in outputs:
            bad = " or ".join(f"{out.name}.shape[{i}] != {k}" for i, k in enumerate(out.shape))
            message = f"{name}: {out.name} must have shape {out.shape}"
            checks += [f"if {bad}:", f'    raise ValueError("{message}")']
        lines[1:1] = checks
    pos = 0
    results = []
    for out in outputs:
        size = len(out.exprs)
        values = reduced[pos:pos + size]
        pos += size
        if into:
            for idx, value in zip(_indices(out.shape), values, strict=True):
                lines.append(f"{out.name}[{', '.join(map(str, idx))}] = {printer.doprint(value)}")
            continue
        if out.shape == ():
            lines.append(f"{out.name} = {printer.doprint(values[0])}")
        else:
            lines.append(f"{out.name} = np.zeros({out.shape})")
            index = list(_indices(out.shape))
            for idx, value in zip(index, values, strict=True):
                if value != 0:
                    lines.append(f"{out.name}[{', '.join(map(str, idx))}] = {printer.doprint(value)}")
        results.append(out.name)
    if results:
        lines.append(f"return {', '.join(results)}")
    signature = ", ".join([arg for arg, _ in args] + ([out.name for out in outputs] if into else []))
    body = textwrap.indent("\n".join(lines), "    ")
    return f"@nb.njit(cache=True)\ndef {name}({signature}):\n{body}\n"


def _indices(shape: tuple[int, ...]) -> list[tuple[int, ...]]:
    if not shape:
        return [()]
    return [(i, *rest) for i in range(shape[0]) for rest in _indices(shape[1:])]


def _array_literal(m: sp.Matrix) -> str:
    rows = [", ".join(repr(float(m[i, j])) for j in range(m.cols)) for i in range(m.rows)]
    return "np.array([\n" + "".join(f"    [{r}],\n" for r in rows) + "])"


def generate_module(system: PlanarSystem, derivation: Derivation | None = None) -> str:
    """Python source of the kernel module of one model."""
    d = derivation or derive(system)
    kernels = _term_kernels(system, d)
    if system.contact_points:
        kernels.append(_step_terms_kernel(system, d))
    return _module_header(system, d) + "\n\n".join(kernels) + "\n\n" + _DYNAMICS


def _arguments(system: PlanarSystem) -> tuple[tuple[str, list[sp.Symbol]], ...]:
    """The kernels' array arguments (q, v, a, p), each with the symbols of its entries; the
    torques enter only through the constant D."""
    return ("q", system.q), ("v", system.v), ("a", system.a), ("p", system.params)


def _term_kernels(system: PlanarSystem, d: Derivation) -> list[str]:
    """The source of the kernel of each term of the model (M, C q̇ + G, C, G, B, V, the points'
    and bodies' kinematics, the derivatives), in the module's order."""
    n = len(system.q)
    npts, nb = len(d.point_names), len(system.bodies)
    Q, V, A, P = _arguments(system)
    return [
        _kernel("mass_matrix", [Q, P], [KernelOutput("M", (n, n), flat_entries(d.mass_matrix))],
                "Mass matrix M(q), (n, n) [kg, kg·m, kg·m²]."),
        _kernel("bias_forces", [Q, V, P], [KernelOutput("b", (n,), flat_entries(d.bias))],
                "Coriolis, centrifugal and gravity forces C(q, v) v + G(q), (n,); no friction."),
        _kernel("dynamics_terms", [Q, V, P],
                [KernelOutput("M", (n, n), flat_entries(d.mass_matrix)),
                 KernelOutput("b", (n,), flat_entries(d.bias))],
                "M(q) and C(q, v) v + G(q) in one pass (shared subexpressions)."),
        _kernel("coriolis_matrix", [Q, V, P], [KernelOutput("C", (n, n), flat_entries(d.coriolis_matrix))],
                "Coriolis/centrifugal matrix C(q, v), (n, n), with M' - 2C skew-symmetric."),
        _kernel("gravity_forces", [Q, P], [KernelOutput("G", (n,), flat_entries(d.gravity))],
                "Gravity vector G(q) = dV/dq, (n,)."),
        _kernel("friction_matrix", [P], [KernelOutput("B", (n, n), flat_entries(d.friction_matrix))],
                "Viscous friction matrix B = d²R/dv² (constant in q), (n, n)."),
        _kernel("potential_energy", [Q, P], [KernelOutput("V", (), [d.potential_energy])],
                "Gravitational potential energy V(q) [J]."),
        _kernel("point_positions", [Q, P], [KernelOutput("x", (npts, 2), flat_entries(d.point_positions))],
                "World positions of the named points, (npts, 2) [m]."),
        _kernel("point_jacobians", [Q, P], [KernelOutput("J", (npts, 2, n), flat_entries(d.point_jacobians))],
                "Jacobians of the named points, (npts, 2, n)."),
        _kernel("point_drifts", [Q, V, P], [KernelOutput("Jdv", (npts, 2), flat_entries(d.point_drifts))],
                "Point accelerations at zero q-acceleration, J'(q, v) v, (npts, 2) [m/s²]."),
        _kernel("body_coms", [Q, P], [KernelOutput("x", (nb, 2), flat_entries(d.body_com))],
                "Segment centre-of-mass positions, (nbodies, 2) [m]."),
        _kernel("body_com_jacobians", [Q, P],
                [KernelOutput("J", (nb, 2, n), flat_entries(d.body_com_jacobians))],
                "Segment centre-of-mass Jacobians, (nbodies, 2, n)."),
        _kernel("body_com_drifts", [Q, V, P], [KernelOutput("Jdv", (nb, 2), flat_entries(d.body_com_drifts))],
                "Segment centre-of-mass accelerations at zero q-acceleration, (nbodies, 2)."),
        _kernel("mass_matrix_derivative", [Q, P],
                [KernelOutput("dM", (n, n, n), flat_entries(d.mass_matrix_derivative))],
                "dM[k, i, j] = dM_ij/dq_k, (n, n, n)."),
        _kernel("bias_jacobians", [Q, V, P],
                [KernelOutput("db_dq", (n, n), flat_entries(d.bias_jacobian_q)),
                 KernelOutput("db_dv", (n, n), flat_entries(d.bias_jacobian_v))],
                "d(C v + G)/dq and d(C v)/dv, each (n, n)."),
        _kernel("inertia_jacobian", [Q, A, P],
                [KernelOutput("dMa_dq", (n, n), flat_entries(d.inertia_jacobian_q))],
                "d(M(q) a)/dq, (n, n)."),
    ]


def _step_terms_kernel(system: PlanarSystem, d: Derivation) -> str:
    """``step_terms``: what one contact-constrained step needs, in one pass, written into
    caller-owned arrays (module docstring)."""
    n = len(system.q)
    npts = len(d.point_names)
    Q, V, _, P = _arguments(system)
    rows = [d.point_names.index(name) for name in system.contact_points]
    return _kernel(
        "step_terms", [Q, V, P],
        [KernelOutput("M", (n, n), flat_entries(d.mass_matrix)),
         KernelOutput("b", (n,), flat_entries(d.bias)),
         KernelOutput("x", (npts, 2), flat_entries(d.point_positions)),
         KernelOutput("J", (2 * len(rows), n), flat_entries([d.point_jacobians[i] for i in rows])),
         KernelOutput("Jdv", (len(rows), 2), [d.point_drifts[i, c] for i in rows for c in range(2)])],
        "Into M (n, n), b = C(q, v) v + G (n,), the point positions x (npts, 2) [m], the "
        "CONTACT_POINTS' Jacobians J (2 ncontact, n) (rows 2i, 2i + 1: x and y of point i) "
        "and drifts Jdv = J'(q, v) v (ncontact, 2) [m/s²], in one pass.", into=True)


def _module_header(system: PlanarSystem, d: Derivation) -> str:
    """The generated module's docstring, imports and constants, up to its first kernel."""
    p = system.params
    n, m = len(system.q), d.torque_distribution.cols
    return f'''"""Kernels of the {system.name} model. GENERATED by sagittal.model.codegen: do not edit.

Regenerate with ``python scripts/regenerate_kernels.py``.
"""
# ruff: noqa
# fmt: off
import math

import numba as nb
import numpy as np

from sagittal.model._linalg import cholesky_solve

SOURCE_HASH = "{source_hash()}"
NQ = {n}
NU = {m}
PARAMETER_NAMES = {tuple(s.name for s in p)!r}
POINT_NAMES = {tuple(d.point_names)!r}
#: The points whose Jacobians and drifts ``step_terms`` writes (none: no such kernel).
CONTACT_POINTS = {tuple(system.contact_points)!r}
BODY_NAMES = {tuple(b.name for b in system.bodies)!r}
#: Generalized forces = TORQUE_DISTRIBUTION @ tau (eq. 12), (NQ, NU).
TORQUE_DISTRIBUTION = {_array_literal(d.torque_distribution)}
#: Absolute segment angles = SEGMENT_ANGLE_MAP @ q, (nbodies, NQ).
SEGMENT_ANGLE_MAP = {_array_literal(d.segment_angle_map)}

'''


#: Dynamics built on the generated terms; the same text for every model.
_DYNAMICS = '''@nb.njit(cache=True)
def generalized_forces(tau):
    """Generalized forces D tau of the joint torques (eq. 12), (NQ,)."""
    if tau.shape[0] != NU:
        raise ValueError("tau must have NU entries")
    Q = np.zeros(NQ)
    for i in range(NQ):
        for j in range(NU):
            Q[i] += TORQUE_DISTRIBUTION[i, j] * tau[j]
    return Q


@nb.njit(cache=True)
def friction_forces(v, p):
    """Viscous joint friction forces B v, (NQ,)."""
    B = friction_matrix(p)
    f = np.zeros(NQ)
    for i in range(NQ):
        for j in range(NQ):
            f[i] += B[i, j] * v[j]
    return f


@nb.njit(cache=True)
def inverse_dynamics_generalized(q, v, a, p):
    """Generalized forces M a + C v + G + B v that produce acceleration a, (NQ,)."""
    if a.shape[0] != NQ:
        raise ValueError("a must have NQ entries")
    M, b = dynamics_terms(q, v, p)
    f = friction_forces(v, p)
    for i in range(NQ):
        s = b[i] + f[i]
        for j in range(NQ):
            s += M[i, j] * a[j]
        b[i] = s
    return b


@nb.njit(cache=True)
def forward_dynamics_generalized(q, v, Q, p):
    """Acceleration M^-1 (Q - C v - G - B v) under generalized forces Q, (NQ,)."""
    if Q.shape[0] != NQ:
        raise ValueError("Q must have NQ entries")
    M, b = dynamics_terms(q, v, p)
    f = friction_forces(v, p)
    rhs = np.empty(NQ)
    for i in range(NQ):
        rhs[i] = Q[i] - b[i] - f[i]
    return cholesky_solve(M, rhs)


@nb.njit(cache=True)
def forward_dynamics(q, v, tau, p):
    """Acceleration under joint torques tau, (NQ,)."""
    return forward_dynamics_generalized(q, v, generalized_forces(tau), p)
'''


def write_module(system: PlanarSystem, directory: Path = GENERATED_DIR,
                 derivation: Derivation | None = None) -> Path:
    """Generate and write ``<directory>/<system.name>.py``; returns the path."""
    path = directory / f"{system.name}.py"
    source = generate_module(system, derivation)
    tmp = path.with_suffix(".py.tmp")
    tmp.write_text(source, encoding="utf-8")
    tmp.replace(path)
    return path
