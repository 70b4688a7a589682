"""Per-call cost of sagittal's rigid-body dynamics against Pinocchio, on the same body.

Run as ``python benchmarks/bench_dynamics.py [--quick] [--json PATH]``.

What is measured
----------------
For both models of the Winter subject -- the reduced 5-DOF single-support model and the
full 13-DOF flight model -- and in the same run:

1. **Per call from Python.** sagittal's public methods ``mass_matrix``, ``bias_forces``,
   ``mass_matrix`` followed by ``bias_forces``, ``inverse_dynamics`` and
   ``forward_dynamics`` (which call the generated C extension,
   :mod:`sagittal.model.codegen_c`), the fused private C kernel ``_ck.dynamics_terms`` (M and
   C q̇ + G in one pass), and the raw numba kernels called directly with the parameter vector
   (what the methods cost without the C extension, less the method wrapper). Against them:
   Pinocchio's
   ``crba``, ``nonLinearEffects``, ``crba`` followed by ``nonLinearEffects``, ``rnea`` and
   ``aba`` on the URDF that :func:`sagittal.model.export.urdf_string` writes, loaded with
   ``pinocchio.buildModelFromXML`` (one ``Data`` created once). Both sides get the same
   pre-generated random states as float64 C-contiguous arrays, Pinocchio's mapped to the
   exported coordinates (q_exp = T q, v_exp = T v, a_exp = T a, τ_exp = T⁻ᵀ D τ).
   Calls are driven by ``collections.deque(itertools.starmap(f, args), maxlen=0)`` so that
   the Python iteration itself costs ~10 ns per call and is the same for both libraries;
   a pair of calls goes through ``operator.call``. Each figure is the best of several
   repeats (default 7 × 20 000 calls, round-robin over the contenders so that clock drift
   hits them alike), with the garbage collector off, in ns per call.
2. **Per call inside a compiled loop.** An ``@numba.njit`` loop calls the same kernels
   over the same states and adds one randomly chosen entry of each result to a sum, so
   nothing can be optimised away; the figure is kernel compute plus allocation of the
   result inside numba, without any Python. Pinocchio has no compiled-loop API reachable
   from Python, so its only measurable figure is the per-call-from-Python one, which is
   printed beside it (and includes Boost.Python/eigenpy overhead).
3. **Where the time goes.** A few numba functions that do nothing (or only allocate the
   result) show the fixed cost of a call through numba's dispatcher: type dispatch per
   argument and, mostly, boxing a freshly allocated result array into a NumPy array. Two
   what-if variants built on the real kernels (no source change) show what an API that
   writes into a preallocated array would cost. The C extension's ``mass_matrix`` (bound
   method, then through the model method) shows what the C path costs instead.

Why
---
At 5 and 13 degrees of freedom the arithmetic is tens to a few hundred nanoseconds, while
crossing from Python into numba-compiled code costs a few hundred: **the Python-call overhead
dominates**, so the targets measure call overhead as much as dynamics. That is why the model
methods call a generated C extension (METH_FASTCALL, arguments read in place, one
``PyArray_SimpleNew`` per result), while compiled loops call the numba kernels. The
compiled-loop column is the numba kernel's own cost (compute plus allocation inside numba).

Targets (reported, never enforced: the script always exits 0)
------------------------------------------------------------
Per call from Python, sagittal / Pinocchio ≤ 0.5 for the reduced model and ≤ 1.0 for the
full model, for M + (C q̇ + G) (``mass_matrix`` + ``bias_forces`` against ``crba`` +
``nonLinearEffects``), inverse dynamics (against ``rnea``) and forward dynamics (against
``aba``).

Friction
--------
Pinocchio's ``rnea``/``aba`` ignore joint damping, so the body's joint friction is set to
zero (``JointFriction(0, 0, 0, 0, 0)``); sagittal's kernels still compute B q̇ (with B = 0,
the same work), and the script checks that both libraries give the same numbers on every
state before it times anything.
"""

from __future__ import annotations

import argparse
import gc
import json
import operator
import os
import platform
import sys
import tempfile
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from itertools import starmap
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np
import pinocchio as pin

import sagittal as sg
from sagittal.model.export import exported_jacobian, urdf_string
from sagittal.params import JointFriction

#: Distinct random states; calls cycle through them.
N_STATES = 256
SEED = 20240607
#: (Python calls per repeat, repeats, compiled-loop calls per repeat, compiled-loop repeats).
MODES = {"full": (20_000, 7, 256_000, 7), "quick": (2_000, 3, 25_600, 3)}
TARGETS = {"reduced": 0.5, "full": 1.0}
TARGET_ROWS = ("M + (Cq̇+G)", "inverse dynamics", "forward dynamics")


# --- the two sides ----------------------------------------------------------------------------
@dataclass
class Case:
    """One model, its Pinocchio twin and the pre-generated states (both coordinate sets)."""

    name: str
    model: sg.ReducedModel | sg.FullModel
    pmodel: Any
    pdata: Any
    T: np.ndarray
    Q: np.ndarray
    V: np.ndarray
    A: np.ndarray
    U: np.ndarray  # joint torques, (N_STATES, nu)
    QE: np.ndarray
    VE: np.ndarray
    AE: np.ndarray
    UE: np.ndarray  # exported generalized forces T⁻ᵀ D τ, (N_STATES, nq)
    agreement: dict[str, float] = field(default_factory=dict)
    c_vs_numba: dict[str, float] = field(default_factory=dict)

    @property
    def kernels(self) -> Any:
        return self.model.kernels

    @property
    def p(self) -> np.ndarray:
        return self.model.parameter_vector


def _rows(X: np.ndarray) -> list[np.ndarray]:
    """Each row as its own C-contiguous float64 array (what a caller would hold)."""
    return [np.ascontiguousarray(x, dtype=np.float64) for x in X]


def make_case(name: str, rng: np.random.Generator) -> Case:
    body = sg.presets.winter_subject(friction=JointFriction(0.0, 0.0, 0.0, 0.0, 0.0))
    model: sg.ReducedModel | sg.FullModel = sg.ReducedModel(body) if name == "reduced" \
        else sg.FullModel(body)
    pmodel = pin.buildModelFromXML(urdf_string(model))
    pmodel.gravity.linear = np.array([0.0, 0.0, -model.gravity_m_s2])
    n, nu = model.nq, model.nu
    T = exported_jacobian(model)
    Q = rng.uniform(-np.pi, np.pi, (N_STATES, n))
    if n == 13:
        Q[:, :2] = rng.uniform(-1.0, 1.0, (N_STATES, 2))
    V = rng.uniform(-5.0, 5.0, (N_STATES, n))
    A = rng.uniform(-20.0, 20.0, (N_STATES, n))
    U = rng.uniform(-50.0, 50.0, (N_STATES, nu))
    D = model.torque_distribution()
    UE = U @ (np.linalg.solve(T.T, D)).T
    c = np.ascontiguousarray
    return Case(name, model, pmodel, pmodel.createData(), T, c(Q), c(V), c(A), c(U),
                c(Q @ T.T), c(V @ T.T), c(A @ T.T), c(UE))


def check_agreement(case: Case) -> None:
    """Max relative difference sagittal vs Pinocchio over all states, per quantity."""
    m, pm, pd, T = case.model, case.pmodel, case.pdata, case.T
    Tinv = np.linalg.inv(T)
    Dinv = np.linalg.pinv(m.torque_distribution())
    worst: dict[str, float] = {}

    def rel(name: str, got: np.ndarray, ref: np.ndarray) -> None:
        e = float(np.max(np.abs(got - ref)) / max(float(np.max(np.abs(ref))), 1e-12))
        worst[name] = max(worst.get(name, 0.0), e)

    for i in range(N_STATES):
        q, v, a, u = case.Q[i], case.V[i], case.A[i], case.U[i]
        qe, ve, ae, ue = case.QE[i], case.VE[i], case.AE[i], case.UE[i]
        Me = pin.crba(pm, pd, qe)
        Me = np.triu(Me) + np.triu(Me, 1).T
        rel("mass_matrix/crba", m.mass_matrix(q), T.T @ Me @ T)
        rel("bias_forces/nonLinearEffects", m.bias_forces(q, v), T.T @ pin.nonLinearEffects(pm, pd, qe, ve))
        ref_id = T.T @ pin.rnea(pm, pd, qe, ve, ae)
        if case.name == "reduced":
            ref_id = Dinv @ ref_id
        rel("inverse_dynamics/rnea", m.inverse_dynamics(q, v, a), ref_id)
        rel("forward_dynamics/aba", m.forward_dynamics(q, v, u), Tinv @ pin.aba(pm, pd, qe, ve, ue))
    case.agreement = worst
    # The methods (C extension) against the numba kernels the compiled loops use.
    k, p = case.kernels, case.p
    worst = {}
    for i in range(N_STATES):
        q, v, a, u = case.Q[i], case.V[i], case.A[i], case.U[i]
        rel("mass_matrix", m.mass_matrix(q), k.mass_matrix(q, p))
        rel("bias_forces", m.bias_forces(q, v), k.bias_forces(q, v, p))
        rel("dynamics_terms", np.concatenate([x.ravel() for x in m._ck.dynamics_terms(q, v)]),
            np.concatenate([x.ravel() for x in k.dynamics_terms(q, v, p)]))
        rel("inverse_dynamics", m.generalized_inverse_dynamics(q, v, a),
            k.inverse_dynamics_generalized(q, v, a, p))
        rel("forward_dynamics", m.forward_dynamics(q, v, u), k.forward_dynamics(q, v, u, p))
    case.c_vs_numba = worst


# --- timing from Python -----------------------------------------------------------------------
@dataclass
class Job:
    """``fn`` applied to every tuple of ``items``; ``per_op`` items make one reported operation."""

    label: str
    fn: Callable[..., Any]
    items: list[tuple[Any, ...]]
    per_op: int = 1
    best_ns: float = float("inf")

    def run_once(self) -> float:
        items, fn = self.items, self.fn
        t0 = time.perf_counter()
        deque(starmap(fn, items), maxlen=0)
        t1 = time.perf_counter()
        return (t1 - t0) / (len(items) / self.per_op) * 1e9


def single(label: str, fn: Callable[..., Any], args: Sequence[tuple[Any, ...]], calls: int) -> Job:
    return Job(label, fn, [args[i % len(args)] for i in range(calls)])


def chained(label: str, calls: int, *parts: tuple[Callable[..., Any], Sequence[tuple[Any, ...]]]) -> Job:
    """Several calls per operation, one after the other (``operator.call`` per item)."""
    items = [(fn, *args[i % len(args)]) for i in range(calls) for fn, args in parts]
    return Job(label, operator.call, items, per_op=len(parts))


def time_jobs(jobs: list[Job], repeats: int) -> None:
    """Best of ``repeats``, round-robin over the jobs; warm-up first, garbage collector off."""
    for job in jobs:
        deque(starmap(job.fn, job.items[: 64 * job.per_op]), maxlen=0)
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            for job in jobs:
                job.best_ns = min(job.best_ns, job.run_once())
    finally:
        if enabled:
            gc.enable()


def python_jobs(case: Case, calls: int) -> dict[str, dict[str, Job]]:
    """Per quantity: {"method": ..., "kernel": ..., "pinocchio": ...} jobs."""
    m, k, p, pm, pd = case.model, case.kernels, case.p, case.pmodel, case.pdata
    q, v, a, u = _rows(case.Q), _rows(case.V), _rows(case.A), _rows(case.U)
    qe, ve, ae, ue = _rows(case.QE), _rows(case.VE), _rows(case.AE), _rows(case.UE)
    s_q = [(x,) for x in q]
    s_qv = list(zip(q, v, strict=True))
    s_qva = list(zip(q, v, a, strict=True))
    s_qvu = list(zip(q, v, u, strict=True))
    k_q = [(x, p) for x in q]
    k_qv = [(x, y, p) for x, y in s_qv]
    k_qva = [(x, y, z, p) for x, y, z in s_qva]
    k_qvu = [(x, y, z, p) for x, y, z in s_qvu]
    p_q = [(pm, pd, x) for x in qe]
    p_qv = [(pm, pd, x, y) for x, y in zip(qe, ve, strict=True)]
    p_qva = [(pm, pd, x, y, z) for x, y, z in zip(qe, ve, ae, strict=True)]
    p_qvu = [(pm, pd, x, y, z) for x, y, z in zip(qe, ve, ue, strict=True)]
    return {
        "M(q)": {
            "method": single("mass_matrix", m.mass_matrix, s_q, calls),
            "kernel": single("_kernels.mass_matrix", k.mass_matrix, k_q, calls),
            "pinocchio": single("crba", pin.crba, p_q, calls)},
        "Cq̇+G": {
            "method": single("bias_forces", m.bias_forces, s_qv, calls),
            "kernel": single("_kernels.bias_forces", k.bias_forces, k_qv, calls),
            "pinocchio": single("nonLinearEffects", pin.nonLinearEffects, p_qv, calls)},
        "M + (Cq̇+G)": {
            "method": chained("mass_matrix + bias_forces", calls,
                              (m.mass_matrix, s_q), (m.bias_forces, s_qv)),
            "kernel": chained("_kernels.mass_matrix + bias_forces", calls,
                              (k.mass_matrix, k_q), (k.bias_forces, k_qv)),
            "pinocchio": chained("crba + nonLinearEffects", calls,
                                 (pin.crba, p_q), (pin.nonLinearEffects, p_qv))},
        "M + (Cq̇+G) fused": {
            "method": single("_ck.dynamics_terms (C)", m._ck.dynamics_terms, s_qv, calls),
            "kernel": single("_kernels.dynamics_terms", k.dynamics_terms, k_qv, calls),
            "pinocchio": chained("crba + nonLinearEffects", calls,
                                 (pin.crba, p_q), (pin.nonLinearEffects, p_qv))},
        "inverse dynamics": {
            "method": single("inverse_dynamics", m.inverse_dynamics, s_qva, calls),
            "kernel": single("_kernels.inverse_dynamics_generalized",
                             k.inverse_dynamics_generalized, k_qva, calls),
            "pinocchio": single("rnea", pin.rnea, p_qva, calls)},
        "forward dynamics": {
            "method": single("forward_dynamics", m.forward_dynamics, s_qvu, calls),
            "kernel": single("_kernels.forward_dynamics", k.forward_dynamics, k_qvu, calls),
            "pinocchio": single("aba", pin.aba, p_qvu, calls)},
    }


# --- timing inside a compiled loop ------------------------------------------------------------
def compiled_loops(case: Case) -> dict[str, Callable[..., float]]:
    """njit loops over the states calling the kernels; each returns a sum of picked entries.

    Signature of every loop: (Q, V, A, U, p, row, col, reps) with row/col the (random) entry
    of each state's result that is added up; reps × N_STATES calls.
    """
    k = case.kernels
    mass_matrix, bias_forces, dynamics_terms = k.mass_matrix, k.bias_forces, k.dynamics_terms
    inverse_dynamics_generalized, forward_dynamics = k.inverse_dynamics_generalized, k.forward_dynamics
    joint_torques = case.name == "reduced"
    # Reduced inverse_dynamics returns D⁻¹ (M a + b + B v): do the same product in the loop.
    Dinv = np.ascontiguousarray(np.linalg.inv(case.model.torque_distribution()) if joint_torques
                                else np.eye(1))

    @nb.njit
    def loop_mass(Q, V, A, U, p, row, col, reps):
        s = 0.0
        for _ in range(reps):
            for i in range(Q.shape[0]):
                M = mass_matrix(Q[i], p)
                s += M[row[i], col[i]]
        return s

    @nb.njit
    def loop_bias(Q, V, A, U, p, row, col, reps):
        s = 0.0
        for _ in range(reps):
            for i in range(Q.shape[0]):
                b = bias_forces(Q[i], V[i], p)
                s += b[row[i]]
        return s

    @nb.njit
    def loop_pair(Q, V, A, U, p, row, col, reps):
        s = 0.0
        for _ in range(reps):
            for i in range(Q.shape[0]):
                M = mass_matrix(Q[i], p)
                b = bias_forces(Q[i], V[i], p)
                s += M[row[i], col[i]] + b[row[i]]
        return s

    @nb.njit
    def loop_fused(Q, V, A, U, p, row, col, reps):
        s = 0.0
        for _ in range(reps):
            for i in range(Q.shape[0]):
                M, b = dynamics_terms(Q[i], V[i], p)
                s += M[row[i], col[i]] + b[row[i]]
        return s

    @nb.njit
    def loop_inverse(Q, V, A, U, p, row, col, reps):
        s = 0.0
        n = Q.shape[1]
        for _ in range(reps):
            for i in range(Q.shape[0]):
                f = inverse_dynamics_generalized(Q[i], V[i], A[i], p)
                if joint_torques:
                    tau = np.empty(n)
                    for r in range(n):
                        t = 0.0
                        for c in range(n):
                            t += Dinv[r, c] * f[c]
                        tau[r] = t
                    s += tau[row[i]]
                else:
                    s += f[row[i]]
        return s

    @nb.njit
    def loop_forward(Q, V, A, U, p, row, col, reps):
        s = 0.0
        for _ in range(reps):
            for i in range(Q.shape[0]):
                acc = forward_dynamics(Q[i], V[i], U[i], p)
                s += acc[row[i]]
        return s

    return {"M(q)": loop_mass, "Cq̇+G": loop_bias, "M + (Cq̇+G)": loop_pair,
            "M + (Cq̇+G) fused": loop_fused, "inverse dynamics": loop_inverse,
            "forward dynamics": loop_forward}


def time_compiled(case: Case, calls: int, repeats: int, rng: np.random.Generator) -> dict[str, float]:
    loops = compiled_loops(case)
    n = case.model.nq
    row = rng.integers(0, n, N_STATES).astype(np.int64)
    col = rng.integers(0, n, N_STATES).astype(np.int64)
    reps = max(1, calls // N_STATES)
    args = (case.Q, case.V, case.A, case.U, case.p, row, col)
    for loop in loops.values():  # compile (excluded from the timing)
        loop(*args, 1)
    best = dict.fromkeys(loops, float("inf"))
    for _ in range(repeats):
        for name, loop in loops.items():
            t0 = time.perf_counter()
            loop(*args, reps)
            t1 = time.perf_counter()
            best[name] = min(best[name], (t1 - t0) / (reps * N_STATES) * 1e9)
    return best


# --- anatomy of one call through numba's dispatcher ---------------------------------------------
def anatomy_jobs(case: Case, calls: int) -> list[Job]:
    """What a Python → numba call costs before any dynamics, and two what-if APIs."""
    k, p, n = case.kernels, case.p, case.model.nq
    kernel = k.mass_matrix
    q = _rows(case.Q)
    out = np.empty((n, n))

    @nb.njit
    def noop_q(q):
        return 0.0

    @nb.njit
    def noop_qp(q, p):
        return 0.0

    @nb.njit
    def alloc_qp(q, p):
        return np.empty((n, n))

    @nb.njit
    def alloc_vector_qp(q, p):
        return np.empty(n)

    @nb.njit
    def mass_into(q, p, out):
        out[:, :] = kernel(q, p)

    frozen = np.array(p)  # a closure array is frozen into the compiled code as a constant

    @nb.njit
    def mass_into_bound(q, out):
        out[:, :] = kernel(q, frozen)

    sig = kernel.signatures[0] if kernel.signatures else None
    if sig is None:
        kernel(q[0], p)
        sig = kernel.signatures[0]
    entry = kernel.overloads[sig].entry_point
    return [
        single("njit no-op f(q) -> float", noop_q, [(x,) for x in q], calls),
        single("njit no-op f(q, p) -> float", noop_qp, [(x, p) for x in q], calls),
        single(f"njit f(q, p) -> np.empty(({n}, {n}))", alloc_qp, [(x, p) for x in q], calls),
        single(f"njit f(q, p) -> np.empty({n})", alloc_vector_qp, [(x, p) for x in q], calls),
        single("_kernels.mass_matrix(q, p)", kernel, [(x, p) for x in q], calls),
        single("  same, dispatcher bypassed (overloads[sig].entry_point)", entry,
               [(x, p) for x in q], calls),
        single("  what-if: into preallocated out, f(q, p, out) -> None", mass_into,
               [(x, p, out) for x in q], calls),
        single("  what-if: same with p frozen, f(q, out) -> None", mass_into_bound,
               [(x, out) for x in q], calls),
        single("C extension: model._ck.mass_matrix(q)", case.model._ck.mass_matrix,
               [(x,) for x in q], calls),
        single("model.mass_matrix(q) (method, C extension)", case.model.mass_matrix,
               [(x,) for x in q], calls),
    ]


# --- report -------------------------------------------------------------------------------------
def machine() -> dict[str, Any]:
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "cpus_usable": usable,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": nb.__version__,
        "pinocchio": pin.__version__,
        "sagittal": sg.__version__,
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
    }


def _ns(x: float | None) -> str:
    return "n/a" if x is None else f"{x:,.0f}"


def print_table(name: str, nq: int, rows: list[dict[str, Any]]) -> None:
    target = TARGETS[name]
    print(f"\n{name} model ({nq} DOF), ns per call; target: sagittal ≤ {target:g}× Pinocchio "
          "(Python) for the rows marked *")
    head = (f"{'quantity':<20} {'sagittal':>9} {'kernel':>9} {'compiled':>9} {'Pinocchio':>10} "
            f"{'ratio':>6}  status")
    sub = (f"{'':<20} {'(Python)':>9} {'(Python)':>9} {'loop':>9} {'(Python)':>10} "
           f"{'sag/pin':>6}")
    print(head)
    print(sub)
    print("-" * len(head) + "-" * 6)
    for r in rows:
        mark = "*" if r["target"] is not None else " "
        status = r["status"] or "-"
        print(f"{r['quantity'] + mark:<20} {_ns(r['sagittal_python_ns']):>9} "
              f"{_ns(r['sagittal_kernel_python_ns']):>9} {_ns(r['sagittal_compiled_loop_ns']):>9} "
              f"{_ns(r['pinocchio_python_ns']):>10} {r['ratio']:>6.2f}  {status}")
    for r in rows:
        print(f"  {r['quantity']}: sagittal {r['sagittal_call']}  |  Pinocchio {r['pinocchio_call']}")
    print("  'sagittal (Python)' = the public method, which calls the generated C extension; "
          "'kernel (Python)' = the raw numba kernel called with the parameter vector (no method "
          "wrapper)")
    if name == "reduced":
        print("  reduced inverse dynamics: the method returns joint torques D⁻¹(M a + C q̇ + G + B q̇) "
              "(the D⁻¹ product is in the C function); the kernel column is the numba "
              "generalized-force kernel alone; the compiled loop includes the D⁻¹ product.")
    print("  compiled loop: an @numba.njit loop over the same states; Pinocchio has no "
          "compiled-loop API from Python, so its per-call-from-Python figure (same row) is its "
          "only measurable peer.")


def atomic_write_json(path: Path, payload: dict[str, Any]) -> None:
    path = path.resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(payload, fh, indent=2, ensure_ascii=False)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer calls, for a smoke run (< 20 s)")
    parser.add_argument("--json", type=Path, metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    t_start = time.perf_counter()
    mode = "quick" if args.quick else "full"
    calls, repeats, loop_calls, loop_repeats = MODES[mode]

    info = machine()
    print("sagittal dynamics vs Pinocchio: per-call cost (same run, same exported body)")
    print(f"machine: {info['platform']} | {info['cpu']} | {info['cpu_count']} CPUs "
          f"({info['cpus_usable']} usable)")
    print(f"python {info['python']}, numpy {info['numpy']}, numba {info['numba']}, "
          f"pinocchio {info['pinocchio']}, sagittal {info['sagittal']}")
    coretype = info["OPENBLAS_CORETYPE"]
    print("OPENBLAS_CORETYPE: " + ("not set" if coretype is None else f"set to {coretype!r}"))
    print(f"mode: {mode}; from Python: best of {repeats} × {calls:,} calls; compiled loop: best of "
          f"{loop_repeats} × {max(1, loop_calls // N_STATES) * N_STATES:,} calls; "
          f"{N_STATES} random states")
    print("body: winter_subject with zero joint friction (Pinocchio's rnea/aba ignore damping; the "
          "kernels still compute B q̇, at the same cost)")

    rng = np.random.default_rng(SEED)
    results: dict[str, Any] = {}
    verdicts: list[dict[str, Any]] = []
    for name in ("reduced", "full"):
        case = make_case(name, rng)
        check_agreement(case)  # also warms up (compiles) every kernel the methods call
        jobs = python_jobs(case, calls)
        flat = [j for group in jobs.values() for j in group.values()]
        unique = list({id(j): j for j in flat}.values())
        time_jobs(unique, repeats)
        loops = time_compiled(case, loop_calls, loop_repeats, rng)
        anatomy = anatomy_jobs(case, calls)
        time_jobs(anatomy, repeats)

        rows = []
        for quantity, group in jobs.items():
            s, kk, pj = group["method"], group["kernel"], group["pinocchio"]
            ratio = s.best_ns / pj.best_ns
            is_target = quantity in TARGET_ROWS
            target = TARGETS[name] if is_target else None
            status = None if target is None else ("PASS" if ratio <= target else "FAIL")
            rows.append({
                "quantity": quantity, "sagittal_call": s.label, "pinocchio_call": pj.label,
                "sagittal_python_ns": s.best_ns, "sagittal_kernel_python_ns": kk.best_ns,
                "sagittal_compiled_loop_ns": loops[quantity], "pinocchio_python_ns": pj.best_ns,
                "ratio": ratio, "target": target, "status": status})
            if status is not None:
                verdicts.append({"model": name, "quantity": quantity, "ratio": ratio,
                                 "target": target, "status": status})

        print_table(name, case.model.nq, rows)
        print(f"  agreement with Pinocchio (max relative difference over {N_STATES} states): "
              + ", ".join(f"{k} {v:.1e}" for k, v in case.agreement.items()))
        print("  methods (C extension) vs numba kernels (max relative difference): "
              + ", ".join(f"{k} {v:.1e}" for k, v in case.c_vs_numba.items()))
        print(f"\n  where the time goes ({name}, n = {case.model.nq}), ns per call from Python:")
        for job in anatomy:
            print(f"    {job.label:<62} {_ns(job.best_ns):>7}")
        print(f"    {'_kernels.mass_matrix inside a compiled loop (compute + alloc)':<62} "
              f"{_ns(loops['M(q)']):>7}")
        results[name] = {
            "nq": case.model.nq, "nu": case.model.nu, "agreement": case.agreement,
            "c_vs_numba": case.c_vs_numba, "rows": rows,
            "anatomy_ns": {j.label.strip(): j.best_ns for j in anatomy}}

    print("\ntargets (per call from Python, sagittal / Pinocchio):")
    for v in verdicts:
        line = (f"  {v['status']}: {v['model']} {v['quantity']}: {v['ratio']:.2f}× "
                f"(target ≤ {v['target']:g}×)")
        if v["status"] == "FAIL":
            line += f"  <-- misses by {v['ratio'] / v['target']:.2f}× (needs that speed-up)"
        print(line)
    n_fail = sum(v["status"] == "FAIL" for v in verdicts)
    print(f"  {len(verdicts) - n_fail} PASS, {n_fail} FAIL (a report, not a test: exit status 0)")
    runtime = time.perf_counter() - t_start
    print(f"total runtime: {runtime:.1f} s")

    if args.json is not None:
        payload = {
            "benchmark": "bench_dynamics", "mode": mode, "machine": info,
            "config": {"python_calls": calls, "python_repeats": repeats,
                       "compiled_calls": max(1, loop_calls // N_STATES) * N_STATES,
                       "compiled_repeats": loop_repeats, "states": N_STATES, "seed": SEED,
                       "statistic": "min over repeats", "unit": "ns per call",
                       "friction": "zero (JointFriction(0, 0, 0, 0, 0)); kernels still compute B v"},
            "targets": TARGETS, "models": results, "verdicts": verdicts, "runtime_s": runtime}
        atomic_write_json(args.json, payload)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
