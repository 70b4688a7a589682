"""Generate the C extension of the dynamics kernels: sympy CSE -> C source -> CPython module.

Why a second back end: at 5 and 13 degrees of freedom the arithmetic of M(q), C q̇ + G or a
forward-dynamics solve takes 90-300 ns, while a call from Python into a numba kernel costs
~200 ns of dispatch, ~75 ns per array argument and ~375 ns to box each returned array. A
METH_FASTCALL function that reads its arguments in place and returns arrays from
``PyArray_SimpleNew`` pays a fraction of that, so the model methods called from Python go
through this extension, while compiled loops keep calling the numba kernels of
:mod:`sagittal.model.codegen`.

The one file written here, ``sagittal/model/_generated/_ckernels.c``, is committed (so that a
build needs no sympy) and compiled by ``setup.py`` into ``sagittal.model._generated._ckernels``.
It is generated from the same :class:`~sagittal.model.symbolic.Derivation`, with the same
common-subexpression elimination and the same operation order as the numba kernels, so the two
agree to rounding (~1e-16 relative). It records :func:`sagittal.model.codegen.source_hash`, which
covers this file too.

For each model the extension defines a type, ``ReducedKernels(p)`` or ``FullKernels(p)``, that
binds one parameter vector and has the methods ``mass_matrix(q)``, ``bias_forces(q, v)``,
``dynamics_terms(q, v)``, ``coriolis_matrix(q, v)``, ``gravity_forces(q)``,
``friction_matrix()``, ``friction_forces(v)``, ``generalized_forces(tau)``,
``inverse_dynamics_generalized(q, v, a)``, ``inverse_dynamics(q, v, a)`` (joint torques
D⁻¹(M a + C v + G + B v) for the reduced model; the generalized forces for the full model),
``forward_dynamics_generalized(q, v, Q)`` and ``forward_dynamics(q, v, tau)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

from sagittal.model.codegen import GENERATED_DIR, KernelOutput, flat_entries, source_hash
from sagittal.model.symbolic import Derivation, PlanarSystem, derive

__all__ = ["C_SOURCE_NAME", "generate_c_source", "write_c_source"]

C_SOURCE_NAME = "_ckernels.c"
_TYPE_NAMES = {"reduced": "ReducedKernels", "full": "FullKernels"}


class _CPrinter(C99CodePrinter):
    """Plain symbol names; squares as products, grouped as Python's ``x**2`` (what numba does)."""

    def _print_Symbol(self, expr: sp.Symbol) -> str:
        return str(expr.name)

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        if expr.exp == 2:
            base = self.parenthesize(expr.base, PRECEDENCE["Mul"], strict=False)
            return f"({base}*{base})"
        return str(super()._print_Pow(expr, rational))


def _c_function(name: str, args: list[tuple[str, list[sp.Symbol]]], outputs: list[KernelOutput],
                doc: str) -> str:
    """A static C function ``void name(const double *arg..., double *out...)``.

    The same CSE as the numba kernels' (:func:`sagittal.model.codegen.generate_module`), so the
    same operations in the same order; every output entry is written (zeros included).
    """
    printer = _CPrinter()
    exprs = [e for out in outputs for e in out.exprs]
    subexprs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t"), order="none")
    used = set().union(*(e.free_symbols for e in exprs)) if exprs else set()
    lines = []
    for arg, symbols in args:
        for i, s in enumerate(symbols):
            if s in used:
                lines.append(f"const double {s.name} = {arg}[{i}];")
    for sym, sub in subexprs:
        lines.append(f"const double {sym} = {printer.doprint(sub)};")
    pos = 0
    for out in outputs:
        size = len(out.exprs)
        values = reduced[pos:pos + size]
        pos += size
        for k, value in enumerate(values):
            lines.append(f"{out.name}[{k}] = {printer.doprint(value)};")
    params = [f"const double *restrict {arg}" for arg, _ in args]
    params += [f"double *restrict {out.name}" for out in outputs]
    body = "".join(f"    {line}\n" for line in lines)
    return f"/* {doc} */\nstatic void\n{name}({', '.join(params)})\n{{\n{body}}}\n"


def _linear_rows(name: str, out: str, arg: str, matrix: sp.Matrix) -> str:
    """``out[i] = sum_j matrix[i, j] * arg[j]`` with the constant matrix's zeros left out."""
    lines = []
    for i in range(matrix.rows):
        terms = []
        for j in range(matrix.cols):
            c = matrix[i, j]
            if c == 0:
                continue
            x = f"{arg}[{j}]"
            if c == 1:
                term = x
            elif c == -1:
                term = f"-{x}"
            else:
                term = f"{float(c)!r}*{x}"
            terms.append(term)
        rhs = " + ".join(terms).replace("+ -", "- ") if terms else "0.0"
        lines.append(f"    {out}[{i}] = {rhs};")
    return (f"static void\n{name}(const double *restrict {arg}, double *restrict {out})\n{{\n"
            + "\n".join(lines) + "\n}\n")


def _friction_forces(prefix: str, B: sp.Matrix) -> str:
    """f = B v, B from the bound object; structural zeros of B left out, j in order (as numba's
    ``f[i] += B[i, j] * v[j]`` loop from zero)."""
    n = B.rows
    lines = []
    for i in range(n):
        terms = [f"B[{i * n + j}]*v[{j}]" for j in range(n) if B[i, j] != 0]
        lines.append(f"    f[{i}] = {' + '.join(terms) if terms else '0.0'};")
    return (f"/* Viscous friction forces B v, (NQ,). */\nstatic void\n{prefix}_friction_forces("
            "const double *restrict B, const double *restrict v, double *restrict f)\n{\n"
            + "\n".join(lines) + "\n}\n")


def _model_block(system: PlanarSystem, d: Derivation) -> str:
    q, v, p = system.q, system.v, system.params
    n, m = len(q), d.torque_distribution.cols
    prefix = system.name
    Q, V, P = ("q", q), ("v", v), ("p", p)
    parts = [
        f"/* ==== {system.name} model: NQ = {n}, NU = {m}, {len(p)} parameters "
        + "=" * 40 + " */\n",
        _c_function(f"{prefix}_mass_matrix", [Q, P],
                    [KernelOutput("M", (n, n), flat_entries(d.mass_matrix))],
                    "Mass matrix M(q), (n, n), row-major."),
        _c_function(f"{prefix}_bias_forces", [Q, V, P], [KernelOutput("b", (n,), flat_entries(d.bias))],
                    "Coriolis, centrifugal and gravity forces C(q, v) v + G(q), (n,)."),
        _c_function(f"{prefix}_dynamics_terms", [Q, V, P],
                    [KernelOutput("M", (n, n), flat_entries(d.mass_matrix)),
                     KernelOutput("b", (n,), flat_entries(d.bias))],
                    "M(q) and C(q, v) v + G(q) in one pass (shared subexpressions)."),
        _c_function(f"{prefix}_coriolis_matrix", [Q, V, P],
                    [KernelOutput("C", (n, n), flat_entries(d.coriolis_matrix))],
                    "Coriolis/centrifugal matrix C(q, v), (n, n)."),
        _c_function(f"{prefix}_gravity_forces", [Q, P],
                    [KernelOutput("G", (n,), flat_entries(d.gravity))],
                    "Gravity vector G(q), (n,)."),
        _c_function(f"{prefix}_friction_matrix", [P],
                    [KernelOutput("B", (n, n), flat_entries(d.friction_matrix))],
                    "Viscous friction matrix B, (n, n)."),
        _friction_forces(prefix, d.friction_matrix),
        "/* Generalized forces D tau of the joint torques, (NQ,); D as constants. */\n"
        + _linear_rows(f"{prefix}_generalized_forces", "Q", "tau", d.torque_distribution),
    ]
    template = _DYNAMICS_TEMPLATE
    if d.torque_distribution.is_square:
        D_inv = d.torque_distribution.inv()  # exact (rational) inverse
        parts.append("/* Joint torques D^-1 Q of generalized forces Q, (NU,); D^-1 as constants. */\n"
                     + _linear_rows(f"{prefix}_joint_torques", "tau", "Q", D_inv))
        template += _JOINT_TORQUES_TEMPLATE
    else:
        template += _GENERALIZED_INVERSE_TEMPLATE
    template += "\n" + _TYPE_TEMPLATE
    names = {"@P@": prefix, "@NQ@": str(n), "@NU@": str(m), "@NP@": str(len(p)),
             "@TYPE@": _TYPE_NAMES[prefix]}
    for key, value in names.items():
        template = template.replace(key, value)
    return "\n".join(parts) + "\n" + template


def generate_c_source(models: Sequence[tuple[PlanarSystem, Derivation | None]]) -> str:
    """C source of the extension module holding the dynamics kernels of ``models``."""
    blocks = []
    types = []
    for system, derivation in models:
        blocks.append(_model_block(system, derivation or derive(system)))
        types.append((system.name, _TYPE_NAMES[system.name]))
    ready = "".join(f"    if (PyType_Ready(&{name}_Type) < 0) {{\n        return NULL;\n    }}\n"
                    for name, _ in types)
    add = "".join(f'    if (PyModule_AddObjectRef(module, "{tname}", (PyObject *)&{name}_Type) < 0) {{\n'
                  "        goto error;\n    }\n" for name, tname in types)
    header = _HEADER.replace("@HASH@", source_hash()).replace(
        "@MODELS@", ", ".join(s.name for s, _ in models))
    init = _INIT.replace("@READY@", ready).replace("@ADD@", add)
    return header + "\n".join(blocks) + "\n" + init


def write_c_source(models: Sequence[tuple[PlanarSystem, Derivation | None]],
                   directory: Path = GENERATED_DIR) -> Path:
    """Generate and write ``<directory>/_ckernels.c``; returns the path."""
    path = directory / C_SOURCE_NAME
    source = generate_c_source(models)
    tmp = path.with_suffix(".c.tmp")
    tmp.write_text(source, encoding="utf-8")
    tmp.replace(path)
    return path


_HEADER = r"""/*
 * Dynamics kernels of the @MODELS@ models as a CPython extension,
 * sagittal.model._generated._ckernels.
 *
 * GENERATED by sagittal.model.codegen_c: do not edit.
 * Regenerate with `python scripts/regenerate_kernels.py`; built by setup.py.
 *
 * Why C: numba's per-call dispatch (~200 ns + ~75 ns per array argument) and boxing of each
 * returned array (~375 ns) dominate calls from Python at this size; the arithmetic is
 * 90-300 ns. Compiled loops keep using the numba kernels (sagittal/model/_generated/),
 * which these functions match to rounding.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <math.h>
#include <string.h>

#define SOURCE_HASH "@HASH@"

static PyObject *LinAlgError = NULL; /* numpy.linalg.LinAlgError */

/* A float64 argument: its data, and the converted copy to release (NULL if used in place). */
typedef struct {
    const double *data;
    PyObject *owned;
} Vec;

/* Read a 1-D argument of n entries: in place when it is a float64 C-contiguous aligned
   native-order array, else converted as numpy.asarray(x, dtype=float) would (lists work). */
static int
vec_get(Vec *vec, PyObject *obj, npy_intp n, const char *fn, const char *arg)
{
    PyArrayObject *arr;
    vec->data = NULL;
    vec->owned = NULL;
    if (PyArray_Check(obj)) {
        arr = (PyArrayObject *)obj;
        if (PyArray_NDIM(arr) == 1 && PyArray_TYPE(arr) == NPY_DOUBLE
                && PyArray_IS_C_CONTIGUOUS(arr) && PyArray_ISBEHAVED_RO(arr)) {
            if (PyArray_DIM(arr, 0) != n) {
                PyErr_Format(PyExc_ValueError, "%s: %s must have %zd entries", fn, arg, (Py_ssize_t)n);
                return 0;
            }
            vec->data = (const double *)PyArray_DATA(arr);
            return 1;
        }
    }
    arr = (PyArrayObject *)PyArray_FROMANY(obj, NPY_DOUBLE, 0, 0, NPY_ARRAY_CARRAY_RO);
    if (arr == NULL) {
        return 0;
    }
    if (PyArray_NDIM(arr) != 1) {
        PyErr_Format(PyExc_ValueError, "%s: %s must be 1-D with %zd entries, got %d dimensions",
                     fn, arg, (Py_ssize_t)n, PyArray_NDIM(arr));
        Py_DECREF(arr);
        return 0;
    }
    if (PyArray_DIM(arr, 0) != n) {
        PyErr_Format(PyExc_ValueError, "%s: %s must have %zd entries", fn, arg, (Py_ssize_t)n);
        Py_DECREF(arr);
        return 0;
    }
    vec->data = (const double *)PyArray_DATA(arr);
    vec->owned = (PyObject *)arr;
    return 1;
}

static int
check_nargs(const char *fn, Py_ssize_t nargs, Py_ssize_t expected)
{
    if (nargs != expected) {
        PyErr_Format(PyExc_TypeError, "%s() takes exactly %zd argument%s (%zd given)", fn,
                     expected, expected == 1 ? "" : "s", nargs);
        return 0;
    }
    return 1;
}

/* A new float64 array (uninitialised: every caller writes all of it). */
static PyObject *
new_array(int nd, npy_intp rows, npy_intp cols)
{
    npy_intp dims[2];
    dims[0] = rows;
    dims[1] = cols;
    return PyArray_SimpleNew(nd, dims, NPY_DOUBLE);
}

#define ARRAY_DATA(obj) ((double *)PyArray_DATA((PyArrayObject *)(obj)))

/* Solve A x = b for symmetric positive-definite A (n, n), row-major, by Cholesky, with the
   operations of sagittal.model._linalg.cholesky_solve. Returns -1 with LinAlgError set. */
static int
cholesky_solve(int n, const double *restrict A, const double *restrict b, double *restrict x,
               double *restrict L, double *restrict y)
{
    int i, j, k;
    double s, d;
    for (j = 0; j < n; j++) {
        s = A[j * n + j];
        for (k = 0; k < j; k++) {
            s -= L[j * n + k] * L[j * n + k];
        }
        if (s <= 0.0) {
            PyErr_SetString(LinAlgError, "matrix is not positive definite");
            return -1;
        }
        d = sqrt(s);
        L[j * n + j] = d;
        for (i = j + 1; i < n; i++) {
            s = A[i * n + j];
            for (k = 0; k < j; k++) {
                s -= L[i * n + k] * L[j * n + k];
            }
            L[i * n + j] = s / d;
        }
    }
    for (i = 0; i < n; i++) {
        s = b[i];
        for (k = 0; k < i; k++) {
            s -= L[i * n + k] * y[k];
        }
        y[i] = s / L[i * n + i];
    }
    for (i = n - 1; i >= 0; i--) {
        s = y[i];
        for (k = i + 1; k < n; k++) {
            s -= L[k * n + i] * x[k];
        }
        x[i] = s / L[i * n + i];
    }
    return 0;
}

"""

#: Per-model dynamics on the generated terms; @P@ etc. are substituted.
_DYNAMICS_TEMPLATE = r"""/* Generalized forces M a + C v + G + B v that produce acceleration a, (NQ,). */
static void
@P@_inverse_dynamics_generalized(const double *q, const double *v, const double *a,
                                 const double *p, const double *B, double *restrict out)
{
    double M[@NQ@ * @NQ@], b[@NQ@], f[@NQ@], s;
    int i, j;
    @P@_dynamics_terms(q, v, p, M, b);
    @P@_friction_forces(B, v, f);
    for (i = 0; i < @NQ@; i++) {
        s = b[i] + f[i];
        for (j = 0; j < @NQ@; j++) {
            s += M[i * @NQ@ + j] * a[j];
        }
        out[i] = s;
    }
}

/* Acceleration M^-1 (Q - C v - G - B v) under generalized forces Q, (NQ,). */
static int
@P@_forward_dynamics_generalized(const double *q, const double *v, const double *Q,
                                 const double *p, const double *B, double *restrict out)
{
    double M[@NQ@ * @NQ@], b[@NQ@], f[@NQ@], rhs[@NQ@], L[@NQ@ * @NQ@], y[@NQ@];
    int i;
    @P@_dynamics_terms(q, v, p, M, b);
    @P@_friction_forces(B, v, f);
    for (i = 0; i < @NQ@; i++) {
        rhs[i] = Q[i] - b[i] - f[i];
    }
    return cholesky_solve(@NQ@, M, rhs, out, L, y);
}

/* Acceleration under joint torques tau, (NQ,). */
static int
@P@_forward_dynamics(const double *q, const double *v, const double *tau, const double *p,
                     const double *B, double *restrict out)
{
    double Q[@NQ@];
    @P@_generalized_forces(tau, Q);
    return @P@_forward_dynamics_generalized(q, v, Q, p, B, out);
}

"""

#: The Python type of one model; @P@ etc. are substituted.
_TYPE_TEMPLATE = r"""/* ---- the Python type @TYPE@(p): the kernels bound to one parameter vector ---- */
typedef struct {
    PyObject_HEAD
    double p[@NP@];
    double B[@NQ@ * @NQ@]; /* friction matrix, constant */
} @P@_Object;

static PyTypeObject @P@_Type;

static PyObject *
@P@_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"p", NULL};
    PyObject *arg;
    Vec p;
    @P@_Object *self;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O:@TYPE@", kwlist, &arg)) {
        return NULL;
    }
    if (!vec_get(&p, arg, @NP@, "@TYPE@", "p")) {
        return NULL;
    }
    self = (@P@_Object *)type->tp_alloc(type, 0);
    if (self != NULL) {
        memcpy(self->p, p.data, sizeof(self->p));
        @P@_friction_matrix(self->p, self->B);
    }
    Py_XDECREF(p.owned);
    return (PyObject *)self;
}

#define @P@_SELF ((@P@_Object *)self)

static PyObject *
@P@_py_mass_matrix(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Vec q;
    PyObject *out;
    if (!check_nargs("mass_matrix", nargs, 1) || !vec_get(&q, args[0], @NQ@, "mass_matrix", "q")) {
        return NULL;
    }
    out = new_array(2, @NQ@, @NQ@);
    if (out != NULL) {
        @P@_mass_matrix(q.data, @P@_SELF->p, ARRAY_DATA(out));
    }
    Py_XDECREF(q.owned);
    return out;
}

static PyObject *
@P@_py_gravity_forces(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Vec q;
    PyObject *out;
    if (!check_nargs("gravity_forces", nargs, 1)
            || !vec_get(&q, args[0], @NQ@, "gravity_forces", "q")) {
        return NULL;
    }
    out = new_array(1, @NQ@, 0);
    if (out != NULL) {
        @P@_gravity_forces(q.data, @P@_SELF->p, ARRAY_DATA(out));
    }
    Py_XDECREF(q.owned);
    return out;
}

static PyObject *
@P@_py_bias_forces(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Vec q, v = {NULL, NULL};
    PyObject *out = NULL;
    if (!check_nargs("bias_forces", nargs, 2) || !vec_get(&q, args[0], @NQ@, "bias_forces", "q")) {
        return NULL;
    }
    if (vec_get(&v, args[1], @NQ@, "bias_forces", "v")) {
        out = new_array(1, @NQ@, 0);
        if (out != NULL) {
            @P@_bias_forces(q.data, v.data, @P@_SELF->p, ARRAY_DATA(out));
        }
    }
    Py_XDECREF(q.owned);
    Py_XDECREF(v.owned);
    return out;
}

static PyObject *
@P@_py_coriolis_matrix(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Vec q, v = {NULL, NULL};
    PyObject *out = NULL;
    if (!check_nargs("coriolis_matrix", nargs, 2)
            || !vec_get(&q, args[0], @NQ@, "coriolis_matrix", "q")) {
        return NULL;
    }
    if (vec_get(&v, args[1], @NQ@, "coriolis_matrix", "v")) {
        out = new_array(2, @NQ@, @NQ@);
        if (out != NULL) {
            @P@_coriolis_matrix(q.data, v.data, @P@_SELF->p, ARRAY_DATA(out));
        }
    }
    Py_XDECREF(q.owned);
    Py_XDECREF(v.owned);
    return out;
}

static PyObject *
@P@_py_dynamics_terms(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Vec q, v = {NULL, NULL};
    PyObject *M = NULL, *b = NULL, *out = NULL;
    if (!check_nargs("dynamics_terms", nargs, 2)
            || !vec_get(&q, args[0], @NQ@, "dynamics_terms", "q")) {
        return NULL;
    }
    if (vec_get(&v, args[1], @NQ@, "dynamics_terms", "v")) {
        M = new_array(2, @NQ@, @NQ@);
        b = M == NULL ? NULL : new_array(1, @NQ@, 0);
        if (b != NULL) {
            @P@_dynamics_terms(q.data, v.data, @P@_SELF->p, ARRAY_DATA(M), ARRAY_DATA(b));
            out = PyTuple_Pack(2, M, b);
        }
        Py_XDECREF(M);
        Py_XDECREF(b);
    }
    Py_XDECREF(q.owned);
    Py_XDECREF(v.owned);
    return out;
}

static PyObject *
@P@_py_friction_matrix(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    PyObject *out;
    (void)args;
    if (!check_nargs("friction_matrix", nargs, 0)) {
        return NULL;
    }
    out = new_array(2, @NQ@, @NQ@);
    if (out != NULL) {
        memcpy(ARRAY_DATA(out), @P@_SELF->B, sizeof(@P@_SELF->B));
    }
    return out;
}

static PyObject *
@P@_py_friction_forces(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Vec v;
    PyObject *out;
    if (!check_nargs("friction_forces", nargs, 1)
            || !vec_get(&v, args[0], @NQ@, "friction_forces", "v")) {
        return NULL;
    }
    out = new_array(1, @NQ@, 0);
    if (out != NULL) {
        @P@_friction_forces(@P@_SELF->B, v.data, ARRAY_DATA(out));
    }
    Py_XDECREF(v.owned);
    return out;
}

static PyObject *
@P@_py_generalized_forces(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Vec tau;
    PyObject *out;
    (void)self;
    if (!check_nargs("generalized_forces", nargs, 1)
            || !vec_get(&tau, args[0], @NU@, "generalized_forces", "tau")) {
        return NULL;
    }
    out = new_array(1, @NQ@, 0);
    if (out != NULL) {
        @P@_generalized_forces(tau.data, ARRAY_DATA(out));
    }
    Py_XDECREF(tau.owned);
    return out;
}

/* Shared argument handling of the (q, v, x) -> (NQ,) dynamics methods. */
static PyObject *
@P@_qvx(PyObject *self, PyObject *const *args, Py_ssize_t nargs, const char *fn,
        const char *xname, npy_intp nx, npy_intp nout, int kind)
{
    Vec q, v = {NULL, NULL}, x = {NULL, NULL};
    PyObject *out = NULL;
    double *o;
    const double *p = @P@_SELF->p, *B = @P@_SELF->B;
    int status = 0;
    if (!check_nargs(fn, nargs, 3) || !vec_get(&q, args[0], @NQ@, fn, "q")) {
        return NULL;
    }
    if (!vec_get(&v, args[1], @NQ@, fn, "v") || !vec_get(&x, args[2], nx, fn, xname)) {
        goto done;
    }
    out = new_array(1, nout, 0);
    if (out == NULL) {
        goto done;
    }
    o = ARRAY_DATA(out);
    switch (kind) {
    case 0:
        @P@_inverse_dynamics_generalized(q.data, v.data, x.data, p, B, o);
        break;
    case 1:
        status = @P@_forward_dynamics_generalized(q.data, v.data, x.data, p, B, o);
        break;
    case 2:
        status = @P@_forward_dynamics(q.data, v.data, x.data, p, B, o);
        break;
    default:
        status = @P@_inverse_dynamics(q.data, v.data, x.data, p, B, o);
        break;
    }
    if (status < 0) {
        Py_CLEAR(out);
    }
done:
    Py_XDECREF(q.owned);
    Py_XDECREF(v.owned);
    Py_XDECREF(x.owned);
    return out;
}

static PyObject *
@P@_py_inverse_dynamics_generalized(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    return @P@_qvx(self, args, nargs, "inverse_dynamics_generalized", "a", @NQ@, @NQ@, 0);
}

static PyObject *
@P@_py_forward_dynamics_generalized(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    return @P@_qvx(self, args, nargs, "forward_dynamics_generalized", "Q", @NQ@, @NQ@, 1);
}

static PyObject *
@P@_py_forward_dynamics(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    return @P@_qvx(self, args, nargs, "forward_dynamics", "tau", @NU@, @NQ@, 2);
}

static PyObject *
@P@_py_inverse_dynamics(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    return @P@_qvx(self, args, nargs, "inverse_dynamics", "a", @NQ@, @P@_INVERSE_DYNAMICS_SIZE, 3);
}

static PyObject *
@P@_py_parameter_vector(PyObject *self, void *closure)
{
    PyObject *out = new_array(1, @NP@, 0);
    (void)closure;
    if (out != NULL) {
        memcpy(ARRAY_DATA(out), @P@_SELF->p, sizeof(@P@_SELF->p));
    }
    return out;
}

static PyObject *
@P@_py_reduce(PyObject *self, PyObject *unused)
{
    PyObject *p = @P@_py_parameter_vector(self, NULL), *out;
    (void)unused;
    if (p == NULL) {
        return NULL;
    }
    out = Py_BuildValue("O(N)", (PyObject *)Py_TYPE(self), p);
    return out;
}

static PyMethodDef @P@_methods[] = {
    {"mass_matrix", (PyCFunction)(void (*)(void))@P@_py_mass_matrix, METH_FASTCALL,
     "mass_matrix(q) -> M(q), (NQ, NQ)."},
    {"bias_forces", (PyCFunction)(void (*)(void))@P@_py_bias_forces, METH_FASTCALL,
     "bias_forces(q, v) -> C(q, v) v + G(q), (NQ,); no friction."},
    {"dynamics_terms", (PyCFunction)(void (*)(void))@P@_py_dynamics_terms, METH_FASTCALL,
     "dynamics_terms(q, v) -> (M, C v + G) in one pass."},
    {"coriolis_matrix", (PyCFunction)(void (*)(void))@P@_py_coriolis_matrix, METH_FASTCALL,
     "coriolis_matrix(q, v) -> C(q, v), (NQ, NQ)."},
    {"gravity_forces", (PyCFunction)(void (*)(void))@P@_py_gravity_forces, METH_FASTCALL,
     "gravity_forces(q) -> G(q), (NQ,)."},
    {"friction_matrix", (PyCFunction)(void (*)(void))@P@_py_friction_matrix, METH_FASTCALL,
     "friction_matrix() -> B, (NQ, NQ) (a new copy)."},
    {"friction_forces", (PyCFunction)(void (*)(void))@P@_py_friction_forces, METH_FASTCALL,
     "friction_forces(v) -> B v, (NQ,)."},
    {"generalized_forces", (PyCFunction)(void (*)(void))@P@_py_generalized_forces, METH_FASTCALL,
     "generalized_forces(tau) -> D tau, (NQ,)."},
    {"inverse_dynamics_generalized", (PyCFunction)(void (*)(void))@P@_py_inverse_dynamics_generalized,
     METH_FASTCALL, "inverse_dynamics_generalized(q, v, a) -> M a + C v + G + B v, (NQ,)."},
    {"inverse_dynamics", (PyCFunction)(void (*)(void))@P@_py_inverse_dynamics, METH_FASTCALL,
     @P@_INVERSE_DYNAMICS_DOC},
    {"forward_dynamics_generalized", (PyCFunction)(void (*)(void))@P@_py_forward_dynamics_generalized,
     METH_FASTCALL, "forward_dynamics_generalized(q, v, Q) -> M^-1 (Q - C v - G - B v), (NQ,)."},
    {"forward_dynamics", (PyCFunction)(void (*)(void))@P@_py_forward_dynamics, METH_FASTCALL,
     "forward_dynamics(q, v, tau) -> M^-1 (D tau - C v - G - B v), (NQ,), tau (NU,)."},
    {"__reduce__", (PyCFunction)@P@_py_reduce, METH_NOARGS, NULL},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef @P@_getset[] = {
    {"parameter_vector", (getter)@P@_py_parameter_vector, NULL,
     "The bound parameter vector (a new copy).", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject @P@_Type = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "sagittal.model._generated._ckernels.@TYPE@",
    .tp_basicsize = sizeof(@P@_Object),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "@TYPE@(p): the @P@ model's dynamics kernels bound to the parameter vector p "
              "(@NP@,). NQ = @NQ@, NU = @NU@.",
    .tp_methods = @P@_methods,
    .tp_getset = @P@_getset,
    .tp_new = @P@_new,
};
"""

#: Square D (the reduced model): inverse dynamics returns joint torques D^-1 (M a + b + B v).
_JOINT_TORQUES_TEMPLATE = r"""
#define @P@_INVERSE_DYNAMICS_SIZE @NU@
#define @P@_INVERSE_DYNAMICS_DOC \
    "inverse_dynamics(q, v, a) -> joint torques D^-1 (M a + C v + G + B v), (NU,)."

static int
@P@_inverse_dynamics(const double *q, const double *v, const double *a, const double *p,
                     const double *B, double *restrict out)
{
    double Q[@NQ@];
    @P@_inverse_dynamics_generalized(q, v, a, p, B, Q);
    @P@_joint_torques(Q, out);
    return 0;
}
"""

#: Non-square D (the full model): inverse dynamics returns the generalized forces.
_GENERALIZED_INVERSE_TEMPLATE = r"""
#define @P@_INVERSE_DYNAMICS_SIZE @NQ@
#define @P@_INVERSE_DYNAMICS_DOC \
    "inverse_dynamics(q, v, a) -> M a + C v + G + B v, (NQ,) (as inverse_dynamics_generalized)."

static int
@P@_inverse_dynamics(const double *q, const double *v, const double *a, const double *p,
                     const double *B, double *restrict out)
{
    @P@_inverse_dynamics_generalized(q, v, a, p, B, out);
    return 0;
}
"""

_INIT = r"""
static struct PyModuleDef ckernels_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "sagittal.model._generated._ckernels",
    .m_doc = "Generated C dynamics kernels (see sagittal.model.codegen_c).",
    .m_size = -1,
};

PyMODINIT_FUNC
PyInit__ckernels(void)
{
    PyObject *module, *linalg;
    import_array();
    if (LinAlgError == NULL) {
        linalg = PyImport_ImportModule("numpy.linalg");
        if (linalg == NULL) {
            return NULL;
        }
        LinAlgError = PyObject_GetAttrString(linalg, "LinAlgError");
        Py_DECREF(linalg);
        if (LinAlgError == NULL) {
            return NULL;
        }
    }
@READY@    module = PyModule_Create(&ckernels_module);
    if (module == NULL) {
        return NULL;
    }
    if (PyModule_AddStringConstant(module, "SOURCE_HASH", SOURCE_HASH) < 0) {
        goto error;
    }
@ADD@    return module;
error:
    Py_DECREF(module);
    return NULL;
}
"""
