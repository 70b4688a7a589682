"""Check the paper's printed equations against the machine-derived model.

:func:`run_audit` evaluates every equation transcribed in :mod:`sagittal.audit.printed` at
random states and random valid paper parameters and compares it with the derived model:

* energies (6), (7), (8) and (A.1), (A.2) with the model's E_K, E_P and ½ q̇ᵀ B q̇; E_K term by
  term, through its Hessian in φ̇ (the coefficient of φ̇ᵢφ̇ⱼ is M_ij);
* M (9), C (10), G (11), D (12) and the Appendix row lists (A.11)–(A.43) entry by entry with
  :class:`~sagittal.ReducedModel` (the paper's C is the model's Coriolis matrix plus B);
* the partial derivatives (A.3)–(A.7), … with sympy derivatives of the derived energies
  (:func:`sagittal.model.symbolic.derive`) or the model's M q̇, G and B q̇;
* the scalar equations of motion (A.10), (A.18), (A.26), (A.34), (A.42) group by group: the
  printed lhs − rhs splits into inertia terms (linear in φ̈), torque terms (linear in τ),
  gravity terms (q̇ = φ̈ = τ = 0), Coriolis/centrifugal terms (even in φ̇) and friction terms
  (odd in φ̇), each compared with M q̈, −D τ, G, C q̇ and B q̇ of the derived row; the whole
  residual is then evaluated on states where (q, q̇, q̈, τ) satisfy the derived dynamics;
* dimensions (the factor g of every gravity term) and labels: torque names (τ3 does not exist),
  generalized-force subscripts, and the segment each sentence of Appendix A names, against the
  model's metadata (:mod:`sagittal.conventions`, the segments of
  :func:`sagittal.model.systems.reduced_system`);
* for §2.2.2: that (15) solves (14) (l_P = 0), the nominal torques (17) against a quasi-static
  massless-leg derivation with the ground force along P→COM (ERRATA §5), and the roles of the
  symbols of (14) against §2.1 and the model.

Every failed comparison is a :class:`Discrepancy`, attributed to an ERRATA item through
:data:`ERRATA_TABLE`; everything that agrees is listed in :attr:`AuditReport.checked`.
"""

from __future__ import annotations

import math
import re
import textwrap
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass
from functools import cache, partial
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt
import sympy as sp
from sympy.simplify.fu import TR8

from sagittal.audit.printed import (
    COORDINATES,
    KINDS,
    PRINTED,
    PrintedEquation,
    parse,
    symbol_table,
)
from sagittal.conventions import ReducedCoordinate, ReducedJoint
from sagittal.model.planar import ReducedModel
from sagittal.model.symbolic import derive
from sagittal.model.systems import reduced_system

__all__ = [
    "DEFAULT_SEED",
    "ERRATA_ITEMS",
    "ERRATA_TABLE",
    "MODEL_TORQUE_LABELS",
    "RTOL",
    "AuditReport",
    "Discrepancy",
    "random_paper_parameters",
    "run_audit",
]

Array = npt.NDArray[np.float64]

#: Relative tolerance of every numerical comparison (relative to the size of the quantity).
RTOL = 1e-9
#: Seed used when :func:`run_audit` is given no generator.
DEFAULT_SEED = 2010

#: The paper's number of each coordinate position (φ1, φ2, φ4, φ5, φ6).
_NUMBER = {name: name[3:] for name in COORDINATES}
_POSITION = {name: i for i, name in enumerate(COORDINATES)}

#: The paper's τ label of each joint of the model (the order of ReducedJoint, eq. 12).
MODEL_TORQUE_LABELS: dict[ReducedJoint, str] = {
    ReducedJoint.STANCE_ANKLE: "tau1",
    ReducedJoint.STANCE_KNEE: "tau2",
    ReducedJoint.STANCE_HIP: "tau4",
    ReducedJoint.SWING_KNEE: "tau5",
    ReducedJoint.SWING_HIP: "tau6",
}
#: How an undefined printed torque is read for the numerical checks (ERRATA 15).
_TORQUE_READING = {"tau3": "tau4"}

_GROUPS = ("inertia terms", "Coriolis/centrifugal terms", "gravity terms", "friction terms",
           "torque terms")


# --------------------------------------------------------------------------------------------
# names of the checks (shared by the checks and by ERRATA_TABLE)
# --------------------------------------------------------------------------------------------
def _n(i: int) -> str:
    return _NUMBER[COORDINATES[i]]


def q_kinetic(i: int, j: int) -> str:
    """Quantity name of the E_K coefficient of φ̇ᵢφ̇ⱼ (positions 0–4)."""
    if i == j:
        return f"∂²E_K/∂φ̇{_n(i)}²"
    return f"∂²E_K/∂φ̇{_n(i)}∂φ̇{_n(j)}"


def q_entry(matrix: str, i: int, j: int | None = None) -> str:
    """Quantity name of a matrix entry in the paper's 1-based numbering, e.g. ``C12``, ``G3``."""
    return f"{matrix}{i + 1}" if j is None else f"{matrix}{i + 1}{j + 1}"


def q_factor_g(quantity: str) -> str:
    """Quantity name of the dimension check of a gravity term."""
    return f"{quantity}: factor g"


def q_derivative(kind: str, coordinate: str) -> str:
    """Quantity name of a partial derivative of an Appendix section."""
    n = _NUMBER[coordinate]
    return {"dEK_dv": f"∂E_K/∂φ̇{n}", "ddt_dEK_dv": f"d/dt ∂E_K/∂φ̇{n}",
            "dEK_dq": f"∂E_K/∂φ{n}", "dEP_dq": f"∂E_P/∂φ{n}", "dR_dv": f"∂R/∂φ̇{n}"}[kind]


def q_row(coordinate: str, group: str) -> str:
    """Quantity name of one term group of the equation of motion of ``coordinate``."""
    return f"row φ{_NUMBER[coordinate]}: {group}"


Q_TORQUE_LABELS = "torque labels"
Q_SUBSCRIPT = "Q^nc subscript"
Q_KNEE = "τ_knee"
Q_ANKLE = "τ_ankle"
Q_LENGTH_SYMBOLS = "segment-length symbols"
Q_THETA_SENSE = "positive sense of θ"


def q_segment(coordinate: str) -> str:
    """Quantity name of the segment a sentence names for ``coordinate``."""
    return f"segment named for φ{_NUMBER[coordinate]}"


# --------------------------------------------------------------------------------------------
# ERRATA
# --------------------------------------------------------------------------------------------
#: ERRATA.md items: number → (class, summary). Class X and – items have no check that fails.
ERRATA_ITEMS: dict[int, tuple[str, str]] = {
    1: ("T", "(6), (A.1): φ̇2² coefficient has (2m3+m2'+m4) l2², correct (m3+m2'+m4) l2²"),
    2: ("T", "(6), (A.1): φ̇2φ̇5 c52 term has m3 l1 l2u, correct m3 l2 l2u"),
    3: ("?", "(A.1): φ̇1φ̇6 term has cos(φ1 − φ1), correct cos(φ6 − φ1)"),
    4: ("X", "(9): M(:,3:5) rows jumbled by the text extraction"),
    5: ("T", "(10), (A.11): C12 = −b2 + a12 s21 φ̇2, correct −b2 − a12 s21 φ̇2"),
    6: ("T", "(A.43): C55 = −2b3, correct +2b3"),
    7: ("X", "(10): garbled tokens, duplicated C(:,2), stray block"),
    8: ("T", "(11) and G1…G4 of (A.11)–(A.35): G has the wrong sign (−∂E_P/∂q)"),
    9: ("T", "(A.11)–(A.35): G1…G4 lack the factor g"),
    10: ("T", "(A.43): G5 = g m4 l3d sin(φ6 − φ2) φ̇2, correct −g m4 l3d sin φ6"),
    11: ("T", "(A.18): gravity term with cos φ2, correct sin φ2"),
    12: ("T", "(A.28), (A.29), (A.34): c51 coefficient m2' l2², correct m2' l1 l2"),
    13: ("?", "(A.34): gravity term +g(m2' l2 + m3 l2u) sin φ5, correct −g(…)"),
    14: ("?", "(A.39): ∂E_P/∂φ6 = +g m4 l3d sin φ6, correct −g m4 l3d sin φ6"),
    15: ("T", "(A.17), (A.18), (A.41), (A.42): τ3, correct τ4 (stance hip)"),
    16: ("?", "(A.9): Q_2^nc in the equation of φ1, correct Q_φ1^nc"),
    17: ("X", "(A.8), (A.17), (A.33), (A.41): subscripts ω1, m2, α5, ω6 are φ misread"),
    18: ("T", "A.4 (φ5) and A.5 (φ6) say 'swing lower leg': swing thigh and trunk"),
    19: ("–", "(A.34), (A.42) not simplified (not an error)"),
    20: ("T", "(17): τ_knee = F_r l3 sin(θ + φ1 + φ2) with absolute angles; correct "
              "F_r l3 sin(θ + φ2)"),
    21: ("T", "(14)/(15) notation: l2, l3 are shank, thigh (l1, l2 in §2.1); θ has the "
              "opposite positive sense to φ"),
}


def _errata_table() -> dict[tuple[str, str], int]:
    phi2, phi5, phi1, phi6 = 1, 3, 0, 4
    table: dict[tuple[str, str], int] = {}
    for label in ("(6)", "(A.1)"):
        table[(label, q_kinetic(phi2, phi2))] = 1
        table[(label, q_kinetic(phi2, phi5))] = 2
    table[("(A.1)", q_kinetic(phi1, phi6))] = 3
    table[("(10)", q_entry("C", 0, 1))] = 5
    table[("(A.11)", q_entry("C", 0, 1))] = 5
    table[("(A.43)", q_entry("C", 4, 4))] = 6
    for i in range(5):
        table[("(11)", q_entry("G", i))] = 8
    for i, label in enumerate(("(A.11)", "(A.19)", "(A.27)", "(A.35)")):
        table[(label, q_entry("G", i))] = 8
        table[(label, q_factor_g(q_entry("G", i)))] = 9
    table[("(A.43)", q_entry("G", 4))] = 10
    table[("(A.18)", q_row("phi2", "gravity terms"))] = 11
    table[("(A.28)", q_derivative("dEK_dv", "phi5"))] = 12
    table[("(A.29)", q_derivative("ddt_dEK_dv", "phi5"))] = 12
    table[("(A.34)", q_row("phi5", "inertia terms"))] = 12
    table[("(A.34)", q_row("phi5", "Coriolis/centrifugal terms"))] = 12
    table[("(A.34)", q_row("phi5", "gravity terms"))] = 13
    table[("(A.39)", q_derivative("dEP_dq", "phi6"))] = 14
    for label in ("(A.17)", "(A.18)", "(A.41)", "(A.42)"):
        table[(label, Q_TORQUE_LABELS)] = 15
    table[("(A.9)", Q_SUBSCRIPT)] = 16
    for label, coordinate in (("A.4, before (A.28)", "phi5"), ("A.4, before (A.30)", "phi5"),
                              ("A.5, before (A.36)", "phi6"), ("A.5, before (A.38)", "phi6")):
        table[(label, q_segment(coordinate))] = 18
    table[("(17)", Q_KNEE)] = 20
    table[("(14)", Q_LENGTH_SYMBOLS)] = 21
    table[("(14)", Q_THETA_SENSE)] = 21
    return table


#: Which ERRATA item a failing check (equation label, quantity) belongs to.
ERRATA_TABLE: dict[tuple[str, str], int] = _errata_table()


# --------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Discrepancy:
    """A printed equation (or label) that disagrees with the derived model.

    Attributes
    ----------
    equation : str
        The printed equation's label, e.g. ``"(A.34)"``.
    quantity : str
        What was compared, e.g. ``"C12"``, ``"row φ5: gravity terms"``.
    printed : str
        The printed expression (sympy syntax, :mod:`sagittal.audit.printed` symbols).
    derived : str
        The derived expression, in the same symbols.
    max_abs_error : float
        Largest |printed − derived| over the sampled states, in SI units; NaN for labels.
    errata_item : int or None
        The ERRATA.md item this is, or None if unexplained.
    note : str
    """

    equation: str
    quantity: str
    printed: str
    derived: str
    max_abs_error: float
    errata_item: int | None
    note: str


@dataclass(frozen=True)
class AuditReport:
    """Outcome of :func:`run_audit`.

    Attributes
    ----------
    discrepancies : tuple of Discrepancy
        In the order of the paper.
    checked : tuple of str
        ``"<equation>: <quantity>"`` of every comparison that agrees.
    readings : tuple of str
        How garbled extractions (ERRATA class X) were read in the transcription.
    n_states : int
        Number of random states (each with its own random parameters).
    seed : int or None
        The seed, when one was given (or the default).
    rtol : float
    """

    discrepancies: tuple[Discrepancy, ...]
    checked: tuple[str, ...]
    readings: tuple[str, ...]
    n_states: int
    seed: int | None
    rtol: float = RTOL

    @property
    def errata_items(self) -> tuple[int, ...]:
        """Sorted ERRATA item numbers of the discrepancies."""
        return tuple(sorted({d.errata_item for d in self.discrepancies
                             if d.errata_item is not None}))

    @property
    def unexplained(self) -> tuple[Discrepancy, ...]:
        """Discrepancies that no ERRATA item explains."""
        return tuple(d for d in self.discrepancies if d.errata_item is None)

    @property
    def n_checked(self) -> int:
        """Number of comparisons that agree."""
        return len(self.checked)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form (NaN errors become None)."""
        discrepancies = []
        for d in self.discrepancies:
            row = asdict(d)
            if not math.isfinite(row["max_abs_error"]):
                row["max_abs_error"] = None
            discrepancies.append(row)
        return {
            "n_states": self.n_states,
            "seed": self.seed,
            "rtol": self.rtol,
            "errata_items": list(self.errata_items),
            "n_discrepancies": len(self.discrepancies),
            "n_checked": self.n_checked,
            "discrepancies": discrepancies,
            "checked": list(self.checked),
            "readings": list(self.readings),
        }

    def to_text(self) -> str:
        """Human-readable report for the command line."""
        out = [
            "sagittal audit: Kljuno & Williams (2010), printed equations vs the derived model",
            f"{self.n_states} random states and parameter sets (seed {self.seed}), "
            f"relative tolerance {self.rtol:g}",
            "",
            f"Discrepancies: {len(self.discrepancies)}, ERRATA items "
            + (", ".join(map(str, self.errata_items)) or "none"),
        ]
        for d in self.discrepancies:
            item = "item ?" if d.errata_item is None else f"item {d.errata_item}"
            size = "label" if not math.isfinite(d.max_abs_error) \
                else f"max |error| {d.max_abs_error:.3g}"
            out.append(f"  [{item:>7}] {d.equation} {d.quantity}  ({size})")
            out += _wrap("printed: ", d.printed) + _wrap("derived: ", d.derived)
            if d.note:
                out += _wrap("note:    ", d.note)
        if self.errata_items:
            out += ["", "ERRATA items found:"]
            for k in self.errata_items:
                cls, text = ERRATA_ITEMS.get(k, ("", ""))
                out.append(f"  {k:>2} [{cls}] {text}")
        out += ["", f"Agreeing checks: {self.n_checked}"]
        counts: dict[str, int] = {}
        for c in self.checked:
            label = c.split(": ", 1)[0]
            counts[label] = counts.get(label, 0) + 1
        line = "  "
        for label, count in counts.items():
            piece = f"{label} ×{count}; "
            if len(line) + len(piece) > 98:
                out.append(line.rstrip())
                line = "  "
            line += piece
        out.append(line.rstrip("; "))
        if self.readings:
            out += ["", "Extraction readings (not the paper's errors):"]
            for r in self.readings:
                out += textwrap.wrap(r, width=100, initial_indent="  ",
                                     subsequent_indent="      ")
        return "\n".join(out) + "\n"


def _wrap(prefix: str, text: str) -> list[str]:
    return textwrap.wrap(text, width=100, initial_indent="      " + prefix,
                         subsequent_indent="      " + " " * len(prefix)) or [f"      {prefix}"]


@dataclass
class _Result:
    equation: str
    quantity: str
    printed: str
    derived: str | Callable[[], str]
    error: float
    ok: bool
    note: str


class _Collector:
    """Collects comparisons in order."""

    def __init__(self, rtol: float):
        self.rtol = rtol
        self.results: list[_Result] = []

    def compare(self, equation: str, quantity: str, printed: str,
                derived: str | Callable[[], str], p: Array, d: Array, scale: Array | float,
                note: str = "") -> bool:
        p = np.asarray(p, dtype=float)
        d = np.asarray(d, dtype=float)
        err = float(np.max(np.abs(p - d))) if p.size else 0.0
        tol = self.rtol * max(1.0, float(np.max(scale)))
        ok = math.isfinite(err) and err <= tol
        if not ok:
            note = "; ".join(x for x in (note, _diagnose(p, d, tol)) if x)
        self.results.append(_Result(equation, quantity, printed, derived, err, ok, note))
        return ok

    def label(self, equation: str, quantity: str, printed: str, derived: str, ok: bool,
              note: str = "") -> None:
        self.results.append(_Result(equation, quantity, printed, derived, math.nan, ok, note))


def _diagnose(p: Array, d: Array, tol: float) -> str:
    if float(np.max(np.abs(p + d))) <= tol and float(np.max(np.abs(d))) > tol:
        return "the printed value is exactly the negative of the derived one"
    if float(np.max(np.abs(p))) <= tol:
        return "the printed value is zero where the derived one is not"
    return ""


# --------------------------------------------------------------------------------------------
# the derived model, symbolically (paper symbols)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Derived:
    kinetic: sp.Expr
    potential: sp.Expr
    mass: sp.Matrix
    coriolis: sp.Matrix
    friction: sp.Matrix
    gravity: sp.Matrix
    distribution: sp.Matrix
    dEK_dv: tuple[sp.Expr, ...]
    ddt_dEK_dv: tuple[sp.Expr, ...]
    dEK_dq: tuple[sp.Expr, ...]
    body_of: dict[str, str]  # coordinate → model body whose angle it is


@cache
def _derived() -> _Derived:
    """The model's derivation (:func:`derive` of :func:`reduced_system`) in paper symbols."""
    system = reduced_system()
    d = derive(system)
    t = symbol_table()
    subs: dict[sp.Basic, sp.Basic] = {}
    for i, name in enumerate(COORDINATES):
        subs[system.q[i]] = t[name]
        subs[system.v[i]] = t["d" + name]
        subs[system.a[i]] = t["dd" + name]
    params = {str(p): p for p in system.params}
    for name, p in params.items():
        if name in t and t[name] != p:
            raise RuntimeError(f"parameter symbol {name} of the model differs from the table")
    subs[params["I2p"]] = t["I2"]  # the paper reuses I2 for the swing shank+foot
    kinetic = d.kinetic_energy.subs(subs)
    q = [t[c] for c in COORDINATES]
    v = [t["d" + c] for c in COORDINATES]
    a = [t["dd" + c] for c in COORDINATES]
    dEK_dv = tuple(sp.diff(kinetic, x) for x in v)
    ddt = tuple(sum((sp.diff(p, q[j]) * v[j] + sp.diff(p, v[j]) * a[j] for j in range(5)),
                    sp.Integer(0)) for p in dEK_dv)
    angle_map = d.segment_angle_map
    body_of = {}
    for i, name in enumerate(COORDINATES):
        unit = [1 if j == i else 0 for j in range(5)]
        for k, body in enumerate(system.bodies):
            if list(angle_map[k, :]) == unit:
                body_of[name] = body.name
    return _Derived(
        kinetic=kinetic, potential=d.potential_energy.subs(subs),
        mass=d.mass_matrix.subs(subs), coriolis=d.coriolis_matrix.subs(subs),
        friction=d.friction_matrix.subs(subs), gravity=d.gravity.subs(subs),
        distribution=d.torque_distribution, dEK_dv=dEK_dv, ddt_dEK_dv=ddt,
        dEK_dq=tuple(sp.diff(kinetic, x) for x in q), body_of=body_of)


@cache
def _pretty(expr: sp.Expr) -> str:
    """Readable form: products of sines and cosines to sums (fu's TR8), collected by them."""
    expr = sp.expand(TR8(sp.expand(expr)))
    trig = sorted(expr.atoms(sp.sin, sp.cos), key=str)
    return str(sp.collect(expr, trig, func=sp.factor))


def _pretty_entry(matrix: sp.Matrix, i: int, j: int) -> str:
    return _pretty(matrix[i, j])


def _pretty_call(f: Callable[[], sp.Expr]) -> str:
    return _pretty(f())


def _simplified(expr: sp.Expr) -> str:
    return str(sp.simplify(sp.expand_trig(expr)))


# --------------------------------------------------------------------------------------------
# samples
# --------------------------------------------------------------------------------------------
def random_paper_parameters(rng: np.random.Generator, n: int) -> dict[str, Array]:
    """``n`` random valid parameter sets in the paper's symbols, around a 60–90 kg adult.

    Lengths l1 and l2 are drawn independently (so that l1 ≠ l2: ERRATA 2 and 12 would hide
    behind l1 = l2); COM distances lie inside their segments, with l2u + l2d = l2 for the
    thigh; inertias follow radii of gyration of 0.25–0.4 segment lengths.
    """
    u = rng.uniform
    l1, l2 = u(0.35, 0.55, n), u(0.35, 0.55, n)
    l2u = l2 * u(0.3, 0.7, n)
    m2, m2p, m3, m4 = u(2.0, 6.0, n), u(2.5, 7.0, n), u(5.0, 12.0, n), u(30.0, 60.0, n)
    l3d = u(0.2, 0.45, n)
    return {
        "m2": m2, "m2p": m2p, "m3": m3, "m4": m4, "l1": l1, "l2": l2,
        "l1u": l1 * u(0.3, 0.8, n), "l1d": l1 * u(0.3, 0.7, n), "l2u": l2u, "l2d": l2 - l2u,
        "l3d": l3d,
        "I2": m2 * (l1 * u(0.25, 0.4, n)) ** 2, "I3": m3 * (l2 * u(0.25, 0.4, n)) ** 2,
        "I4": m4 * (2.0 * l3d * u(0.25, 0.4, n)) ** 2,
        "b1": u(0.1, 2.0, n), "b2": u(0.1, 2.0, n), "b3": u(0.1, 2.0, n), "g": u(5.0, 15.0, n),
    }


@dataclass
class _Samples:
    n: int
    params: dict[str, Array]
    q: Array
    v: Array
    a: Array
    tau: Array
    tau_dynamic: Array  # τ with which (q, v, a) satisfies the derived dynamics
    M: Array
    C: Array  # Coriolis/centrifugal, friction excluded
    B: Array
    G: Array
    D: Array
    kinetic: Array
    potential: Array
    scale: Array  # size of the generalized forces at each state

    def env(self, v: bool = True, a: bool = True, tau: str = "random",
            g_factor: float = 1.0) -> dict[str, Array]:
        """Values of the table's symbols (q always; v, a, τ optionally zero)."""
        zero = np.zeros((self.n, 5))
        env = {k: (x * g_factor if k == "g" else x) for k, x in self.params.items()}
        vv = self.v if v else zero
        aa = self.a if a else zero
        tt = {"random": self.tau, "dynamic": self.tau_dynamic, "zero": zero}[tau]
        for i, name in enumerate(COORDINATES):
            env[name] = self.q[:, i]
            env["d" + name] = vv[:, i]
            env["dd" + name] = aa[:, i]
        for j, label in enumerate(MODEL_TORQUE_LABELS.values()):
            env[label] = tt[:, j]
        for label, reading in _TORQUE_READING.items():
            env[label] = env[reading]
        return env


def _sample(n: int, rng: np.random.Generator) -> _Samples:
    params = random_paper_parameters(rng, n)
    q = rng.uniform(-np.pi, np.pi, (n, 5))
    v = rng.uniform(-5.0, 5.0, (n, 5))
    a = rng.uniform(-20.0, 20.0, (n, 5))
    tau = rng.uniform(-50.0, 50.0, (n, 5))
    M, C, B, G = (np.empty((n, 5, 5)), np.empty((n, 5, 5)), np.empty((n, 5, 5)),
                  np.empty((n, 5)))
    tau_dyn, kinetic, potential = np.empty((n, 5)), np.empty(n), np.empty(n)
    D = np.zeros((5, 5))
    for k in range(n):
        model = ReducedModel.from_paper_parameters({p: float(x[k]) for p, x in params.items()})
        M[k] = model.mass_matrix(q[k])
        C[k] = model.coriolis_matrix(q[k], v[k])
        B[k] = model.friction_matrix()
        G[k] = model.gravity(q[k])
        D = np.array(model.torque_distribution(), dtype=float)
        tau_dyn[k] = model.inverse_dynamics(q[k], v[k], a[k])
        kinetic[k] = model.kinetic_energy(q[k], v[k])
        potential[k] = model.potential_energy(q[k])
    terms = (np.abs(np.einsum("kij,kj->ki", M, a)) + np.abs(np.einsum("kij,kj->ki", C, v))
             + np.abs(G) + np.abs(np.einsum("kij,kj->ki", B, v))
             + np.abs(np.einsum("ij,kj->ki", D, tau)) + np.abs(np.einsum("kij,kj->ki", M, v)))
    return _Samples(n, params, q, v, a, tau, tau_dyn, M, C, B, G, D, kinetic, potential,
                    terms.max(axis=1))


class _Evaluator:
    """Vectorised numerical evaluation of sympy expressions in the table's symbols."""

    #: Compiled expressions, shared by all audits of a process.
    _cache: ClassVar[dict[sp.Expr, tuple[list[str], Callable[..., Any]]]] = {}

    def __call__(self, expr: sp.Expr, env: dict[str, Array], n: int) -> Array:
        expr = sp.sympify(expr)
        if expr not in self._cache:
            symbols = sorted(expr.free_symbols, key=str)
            self._cache[expr] = ([str(s) for s in symbols],
                                 sp.lambdify(symbols, expr, modules="numpy"))
        names, f = self._cache[expr]
        value = f(*[env[name] for name in names])
        return np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()


def _g_degree(ev: _Evaluator, expr: sp.Expr, s: _Samples) -> float:
    """Degree of homogeneity of ``expr`` in g, measured at g and 2g (NaN if ``expr`` ≡ 0)."""
    p1 = ev(expr, s.env(), s.n)
    p2 = ev(expr, s.env(g_factor=2.0), s.n)
    big = np.abs(p1) > 1e-9 * max(1.0, float(np.max(np.abs(p1))))
    if not np.any(big):
        return math.nan
    return float(np.log2(np.median(p2[big] / p1[big])))


# --------------------------------------------------------------------------------------------
# checks of the reduced model
# --------------------------------------------------------------------------------------------
class _ReducedChecks:
    def __init__(self, s: _Samples, out: _Collector):
        self.s, self.out, self.ev = s, out, _Evaluator()
        self.d = _derived()
        self.t = symbol_table()
        self.v = sp.Matrix([self.t["d" + c] for c in COORDINATES])
        self.a = sp.Matrix([self.t["dd" + c] for c in COORDINATES])
        self.env = s.env()
        n = s.n
        self.Mv = np.einsum("kij,kj->ki", s.M, s.v)
        self.Ma = np.einsum("kij,kj->ki", s.M, s.a)
        self.Cv = np.einsum("kij,kj->ki", s.C, s.v)
        self.Bv = np.einsum("kij,kj->ki", s.B, s.v)
        self.Dtau = np.einsum("ij,kj->ki", s.D, s.tau)
        self.Dtau_dyn = np.einsum("ij,kj->ki", s.D, s.tau_dynamic)
        self.Mscale = np.abs(s.M).reshape(n, -1).max(axis=1)
        self.Cscale = np.abs(s.C + s.B).reshape(n, -1).max(axis=1)
        self.Gscale = np.abs(s.G).max(axis=1)

    def __call__(self, e: PrintedEquation) -> None:
        if e.kind not in KINDS:
            raise ValueError(f"{e.label}: unknown kind {e.kind!r}")
        getattr(self, "_" + e.kind)(e)

    def value(self, expr: sp.Expr, env: dict[str, Array] | None = None) -> Array:
        return self.ev(expr, self.env if env is None else env, self.s.n)

    # --- labels ----------------------------------------------------------------------------
    def torque_labels(self, e: PrintedEquation, expr: sp.Expr) -> None:
        used = sorted(str(x) for x in expr.free_symbols if str(x).startswith("tau"))
        declared = list(MODEL_TORQUE_LABELS.values())
        unknown = [x for x in used if x not in declared]
        note = ""
        if unknown:
            note = (f"{', '.join(unknown)} is no joint torque of the model; the numerical "
                    "checks read " + ", ".join(f"{k} as {_TORQUE_READING.get(k, '?')}"
                                               for k in unknown) + " (stance hip)")
        self.out.label(e.label, Q_TORQUE_LABELS, ", ".join(used),
                       "τ = [" + ", ".join(declared) + "] (ReducedJoint)", not unknown, note)

    # --- energies --------------------------------------------------------------------------
    def _kinetic_energy(self, e: PrintedEquation) -> None:
        ek = parse(e.expr)
        hessian = sp.hessian(ek, list(self.v))
        rest = sp.expand(ek - (self.v.T * hessian * self.v)[0] / 2)
        self.out.label(e.label, "E_K: quadratic form in φ̇", e.expr, "½ φ̇ᵀ M φ̇", rest == 0)
        for i in range(5):
            for j in range(i, 5):
                terms = _literal_terms(e.expr, i, j)
                printed = f"{' '.join(terms)} → {hessian[i, j]}" if terms else "0"
                self.out.compare(
                    e.label, q_kinetic(i, j), printed,
                    partial(_pretty_entry, self.d.mass, i, j),
                    self.value(hessian[i, j]), self.s.M[:, i, j], self.Mscale)

    def _potential_energy_over_g(self, e: PrintedEquation) -> None:
        ep = parse(e.expr)
        degree = _g_degree(self.ev, ep, self.s)
        self.out.label(e.label, q_factor_g("E_P/g"), e.expr, "degree 0 in g",
                       math.isclose(degree, 0.0, abs_tol=1e-6))
        g = self.s.params["g"]
        self.out.compare(e.label, "E_P", f"g*({e.expr})", lambda: _pretty(self.d.potential),
                         self.value(ep) * g, self.s.potential,
                         np.abs(self.s.potential) + self.Gscale)

    def _rayleigh(self, e: PrintedEquation) -> None:
        derived = np.einsum("ki,kij,kj->k", self.s.v, self.s.B, self.s.v) / 2
        self.out.compare(e.label, "R", e.expr,
                         lambda: _pretty((self.v.T * self.d.friction * self.v)[0] / 2),
                         self.value(parse(e.expr)), derived, np.abs(derived))

    # --- matrices --------------------------------------------------------------------------
    def _matrix(self, e: PrintedEquation, name: str, rows: Sequence[int], derived: Array,
                symbolic: sp.Matrix, scale: Array) -> None:
        for r, i in enumerate(rows):
            for j in range(5):
                text = e.entries[r][j]
                self.out.compare(e.label, q_entry(name, i, j), text,
                                 partial(_pretty_entry, symbolic, i, j),
                                 self.value(parse(text)), derived[:, i, j], scale)

    def _mass_matrix(self, e: PrintedEquation) -> None:
        self._matrix(e, "M", range(5), self.s.M, self.d.mass, self.Mscale)

    def _coriolis_matrix(self, e: PrintedEquation) -> None:
        self._matrix(e, "C", range(5), self.s.C + self.s.B, self.d.coriolis + self.d.friction,
                     self.Cscale)

    def _torque_distribution(self, e: PrintedEquation) -> None:
        D = np.broadcast_to(self.s.D, (self.s.n, 5, 5))
        self._matrix(e, "D", range(5), D, self.d.distribution, np.ones(self.s.n))

    def _mass_row(self, e: PrintedEquation) -> None:
        self._matrix(e, "M", [_POSITION[e.coordinate]], self.s.M, self.d.mass, self.Mscale)

    def _coriolis_row(self, e: PrintedEquation) -> None:
        self._matrix(e, "C", [_POSITION[e.coordinate]], self.s.C + self.s.B,
                     self.d.coriolis + self.d.friction, self.Cscale)

    def _distribution_row(self, e: PrintedEquation) -> None:
        D = np.broadcast_to(self.s.D, (self.s.n, 5, 5))
        self._matrix(e, "D", [_POSITION[e.coordinate]], D, self.d.distribution,
                     np.ones(self.s.n))

    def _gravity(self, e: PrintedEquation, i: int, text: str) -> None:
        expr = parse(text)
        quantity = q_entry("G", i)
        degree = _g_degree(self.ev, expr, self.s)
        has_g = math.isclose(degree, 1.0, abs_tol=1e-6)
        self.out.label(e.label, q_factor_g(quantity), text, "g × (…): degree 1 in g", has_g,
                       "" if has_g else "no factor g: the entry has units kg·m, not N·m")
        value = self.value(expr)
        note = ""
        if not has_g and math.isclose(degree, 0.0, abs_tol=1e-6):
            value = value * self.s.params["g"]
            note = "compared after supplying the missing factor g"
        rates = sorted(str(x) for x in expr.free_symbols if str(x).startswith("d"))
        if rates:
            note = f"depends on {', '.join(rates)}: not a gravity term"
        self.out.compare(e.label, quantity, text, lambda: _pretty(self.d.gravity[i]),
                         value, self.s.G[:, i], self.Gscale, note)

    def _gravity_vector(self, e: PrintedEquation) -> None:
        for i in range(5):
            self._gravity(e, i, e.entries[i][0])

    def _gravity_entry(self, e: PrintedEquation) -> None:
        self._gravity(e, _POSITION[e.coordinate], e.expr)

    # --- partial derivatives (Appendix A) --------------------------------------------------
    def _derivative(self, e: PrintedEquation) -> None:
        i = _POSITION[e.coordinate]
        d, s = self.d, self.s
        symbolic: sp.Expr
        if e.kind == "dEK_dv":
            derived, symbolic = self.Mv[:, i], d.dEK_dv[i]
        elif e.kind == "ddt_dEK_dv":
            symbolic = d.ddt_dEK_dv[i]
            derived = self.value(symbolic)
        elif e.kind == "dEK_dq":
            symbolic = d.dEK_dq[i]
            derived = self.value(symbolic)
        elif e.kind == "dEP_dq":
            derived, symbolic = s.G[:, i], d.gravity[i]
        else:
            derived, symbolic = self.Bv[:, i], (d.friction[i, :] * self.v)[0]
        expr, factor = parse(e.expr), parse(e.factor)
        quantity = q_derivative(e.kind, e.coordinate)
        if e.kind == "dEP_dq":
            expected = 1.0 + _g_degree(self.ev, factor, s) if factor.has(self.t["g"]) else 1.0
            degree = _g_degree(self.ev, expr, s)
            self.out.label(e.label, q_factor_g(quantity), e.expr, f"degree {expected:g} in g",
                           math.isclose(degree, expected, abs_tol=1e-6))
        self.out.compare(e.label, quantity, f"{e.claim} = {e.expr}",
                         lambda: f"{e.claim} = {_pretty(factor * symbolic)}",
                         self.value(expr), self.value(factor) * derived, s.scale)

    _dEK_dv = _ddt_dEK_dv = _dEK_dq = _dEP_dq = _dR_dv = _derivative

    def _generalized_force(self, e: PrintedEquation) -> None:
        i = _POSITION[e.coordinate]
        expr = parse(e.expr)
        self.out.label(e.label, Q_SUBSCRIPT, f"Q_{e.subscript}", f"Q_{e.coordinate}",
                       e.subscript == e.coordinate)
        self.torque_labels(e, expr)
        self.out.compare(e.label, f"Q^nc_φ{_NUMBER[e.coordinate]}", e.expr,
                         lambda: str((self.d.distribution[i, :] * sp.Matrix(
                             [self.t[x] for x in MODEL_TORQUE_LABELS.values()]))[0]),
                         self.value(expr), self.Dtau[:, i], self.s.scale)

    def _lagrange_equation(self, e: PrintedEquation) -> None:
        i = _POSITION[e.coordinate]
        self.out.label(e.label, Q_SUBSCRIPT, f"Q_{e.subscript}", f"Q_{e.coordinate}",
                       e.subscript == e.coordinate,
                       "" if e.subscript == e.coordinate else
                       f"the equation belongs to {e.coordinate}")
        residual = parse(e.lhs) - parse(e.expr)
        env = self.s.env(tau="dynamic")
        env["ddt_dEK_dv"] = self.value(self.d.ddt_dEK_dv[i])
        env["dEK_dq"] = self.value(self.d.dEK_dq[i])
        env["dEP_dq"] = self.s.G[:, i]
        env["dR_dv"] = self.Bv[:, i]
        for x in residual.free_symbols:
            if str(x).startswith("Q_"):
                env[str(x)] = self.Dtau_dyn[:, i]
        self.out.compare(e.label, f"Lagrange equation of φ{_NUMBER[e.coordinate]}",
                         f"{e.lhs} = {e.expr}",
                         "d/dt ∂E_K/∂φ̇ − ∂E_K/∂φ + ∂E_P/∂φ + ∂R/∂φ̇ = Q^nc (eq. 3)",
                         self.value(residual, env), np.zeros(self.s.n), self.s.scale)

    # --- scalar equations of motion --------------------------------------------------------
    def _row_equation(self, e: PrintedEquation) -> None:
        i = _POSITION[e.coordinate]
        t, d = self.t, self.d
        residual = sp.expand(parse(e.lhs) - parse(e.expr))
        self.torque_labels(e, residual)
        zero_a = {x: 0 for x in self.a}
        zero_v = {x: 0 for x in self.v}
        flip_v = {x: -x for x in self.v}
        taus = [x for x in residual.free_symbols if str(x).startswith("tau")]
        inertia = sum((sp.diff(residual, x) * x for x in self.a), sp.Integer(0))
        torque = sum((sp.diff(residual, x) * x for x in taus), sp.Integer(0))
        rest = residual.subs(zero_a).subs({x: 0 for x in taus})
        gravity = rest.subs(zero_v)
        even = sp.expand((rest + rest.subs(flip_v, simultaneous=True)) / 2 - gravity)
        odd = sp.expand((rest - rest.subs(flip_v, simultaneous=True)) / 2)
        tau_vector = sp.Matrix([t[x] for x in MODEL_TORQUE_LABELS.values()])
        printed = dict(zip(_GROUPS, (inertia, even, gravity, odd, torque), strict=True))
        derived: dict[str, tuple[Array, Callable[[], sp.Expr]]] = {
            "inertia terms": (self.Ma[:, i], lambda: (d.mass[i, :] * self.a)[0]),
            "Coriolis/centrifugal terms": (self.Cv[:, i], lambda: (d.coriolis[i, :] * self.v)[0]),
            "gravity terms": (self.s.G[:, i], lambda: d.gravity[i]),
            "friction terms": (self.Bv[:, i], lambda: (d.friction[i, :] * self.v)[0]),
            "torque terms": (-self.Dtau[:, i], lambda: -(d.distribution[i, :] * tau_vector)[0]),
        }
        failed = False
        for group in _GROUPS:
            value, symbolic = derived[group]
            note = ""
            if group == "gravity terms":
                degree = _g_degree(self.ev, gravity, self.s)
                if not math.isclose(degree, 1.0, abs_tol=1e-6):
                    note = f"degree {degree:g} in g"
            ok = self.out.compare(e.label, q_row(e.coordinate, group), _pretty(printed[group]),
                                  partial(_pretty_call, symbolic),
                                  self.value(printed[group]), value, self.s.scale, note)
            failed = failed or not ok
        # The whole row, on states that satisfy the derived dynamics.
        value = self.value(residual, self.s.env(tau="dynamic"))
        tol = self.out.rtol * max(1.0, float(self.s.scale.max()))
        err = float(np.max(np.abs(value)))
        quantity = q_row(e.coordinate, "residual on derived motions")
        if err <= tol or not failed:
            self.out.compare(e.label, quantity, f"{e.lhs} - ({e.expr})", "0", value,
                             np.zeros(self.s.n), self.s.scale,
                             "" if err <= tol else "unexplained by the term groups")

    # --- labels and metadata ---------------------------------------------------------------
    def _segment_label(self, e: PrintedEquation) -> None:
        expected = self.d.body_of[e.coordinate]
        named = _segments_named(e.expr)
        self.out.label(e.label, q_segment(e.coordinate), e.expr,
                       f"{expected} (the model's body with angle {e.coordinate})",
                       expected in named,
                       "" if expected in named else f"the phrase names {' or '.join(named)}")

    def _coordinate_vector(self, e: PrintedEquation) -> None:
        model = tuple(c.name.lower() for c in ReducedCoordinate)
        self.out.label(e.label, "coordinate names", ", ".join(e.entries[0]), ", ".join(model),
                       tuple(e.entries[0]) == model)

    def _torque_vector(self, e: PrintedEquation) -> None:
        model = tuple(MODEL_TORQUE_LABELS.values())
        self.out.label(e.label, "torque names", ", ".join(e.entries[0]), ", ".join(model),
                       tuple(e.entries[0]) == model)
        if e.expr:
            joints = tuple(_joint_named(x) for x in e.expr.split(", "))
            expected = tuple(j.name for j in ReducedJoint)
            self.out.label(e.label, "torque joints", e.expr, ", ".join(expected),
                           joints == expected)

    def consistency(self) -> None:
        """The compiled kernels against the symbolic derivation (internal consistency)."""
        s, d, n = self.s, self.d, self.s.n
        pairs = [("M", s.M, d.mass, self.Mscale), ("C (Coriolis)", s.C, d.coriolis, self.Cscale)]
        for name, numeric, symbolic, scale in pairs:
            values = np.stack([np.stack([self.value(symbolic[i, j]) for j in range(5)], -1)
                               for i in range(5)], -2)
            self.out.compare("model", f"kernels = derivation: {name}", "kernels", "derive()",
                             values.reshape(n, -1), numeric.reshape(n, -1), scale[:, None])
        values = np.stack([self.value(d.gravity[i]) for i in range(5)], -1)
        self.out.compare("model", "kernels = derivation: G", "kernels", "derive()", values, s.G,
                         self.Gscale[:, None])
        for name, expr, numeric in (("E_K", d.kinetic, s.kinetic),
                                    ("E_P", d.potential, s.potential)):
            self.out.compare("model", f"kernels = derivation: {name}", "kernels", "derive()",
                             self.value(expr), numeric, np.abs(numeric) + self.Gscale)


def _literal_terms(text: str, i: int, j: int) -> list[str]:
    """The top-level terms of a printed E_K string that hold φ̇ᵢφ̇ⱼ (positions 0–4)."""
    terms, depth, start = [], 0, 0
    for k, ch in enumerate(text):
        depth += (ch == "(") - (ch == ")")
        if depth == 0 and k > start and text.startswith((" + ", " - "), k):
            terms.append(text[start:k].strip())
            start = k + 1
    terms.append(text[start:].strip())
    a, b = f"d{COORDINATES[i]}", f"d{COORDINATES[j]}"
    if i == j:
        return [x for x in terms if f"{a}**2" in x]
    return [x for x in terms if re.search(rf"\b{a}\b", x) and re.search(rf"\b{b}\b", x)]


def _segments_named(phrase: str) -> list[str]:
    """Model body names a phrase of Appendix A can mean ('supporting lower leg', 'trunk')."""
    words = phrase.lower().replace("-", " ").split()
    if "trunk" in words:
        return ["trunk"]
    part = "shank" if "lower" in words else "thigh" if "upper" in words else ""
    sides = ["stance"] if ("supporting" in words or "stance" in words) else \
        ["swing"] if "swing" in words else ["stance", "swing"]
    return [f"{side}_{part}" for side in sides] if part else []


def _joint_named(text: str) -> str:
    """ReducedJoint name of 'right ankle' etc.; the paper's stance leg is the right one."""
    side, joint = text.strip().lower().split()
    return f"{'STANCE' if side == 'right' else 'SWING'}_{joint.upper()}"


# --------------------------------------------------------------------------------------------
# §2.2.2: (14), (15), (17)
# --------------------------------------------------------------------------------------------
def _cross(a: Sequence[sp.Expr], b: Sequence[sp.Expr]) -> sp.Expr:
    return a[0] * b[1] - a[1] * b[0]


def _part(expr: sp.Expr, symbol: sp.Symbol) -> sp.Expr:
    """The terms of a sum that contain ``symbol``."""
    return sp.Add(*[x for x in sp.Add.make_args(sp.expand(expr)) if x.has(symbol)])


@dataclass(frozen=True)
class _Chain:
    """The stance leg of (14): P at the origin, ankle A, knee K, COM C (= hip), all (x, y)."""

    ankle: tuple[sp.Expr, sp.Expr]
    knee: tuple[sp.Expr, sp.Expr]
    com: tuple[sp.Expr, sp.Expr]
    com_chain: tuple[sp.Expr, sp.Expr]  # the COM reached through the chain (rhs of 14)
    lengths: tuple[sp.Expr, sp.Expr]  # coefficients of cos φ1, cos φ2


def _chain(eqs: Sequence[PrintedEquation]) -> _Chain | None:
    t = symbol_table()
    theta, phi1, phi2 = t["theta"], t["phi1"], t["phi2"]
    vertical = [e for e in eqs if parse(e.lhs).has(sp.cos(theta))]
    horizontal = [e for e in eqs if parse(e.lhs).has(sp.sin(theta))]
    if len(vertical) != 1 or len(horizontal) != 1:
        return None
    x_rhs, y_rhs = parse(horizontal[0].expr), parse(vertical[0].expr)
    x1, x2, y1, y2 = _part(x_rhs, phi1), _part(x_rhs, phi2), _part(y_rhs, phi1), _part(y_rhs, phi2)
    ankle = (sp.expand(x_rhs - x1 - x2), sp.expand(y_rhs - y1 - y2))
    return _Chain(ankle=ankle, knee=(ankle[0] + x1, ankle[1] + y1),
                  com=(parse(horizontal[0].lhs), parse(vertical[0].lhs)), com_chain=(x_rhs, y_rhs),
                  lengths=(sp.simplify(y1 / sp.cos(phi1)), sp.simplify(y2 / sp.cos(phi2))))


def _check_concentrated_mass(eqs: Sequence[PrintedEquation], rng: np.random.Generator,
                             out: _Collector, n: int = 256) -> None:
    """(15) against (14), and (17) against a quasi-static, massless-leg derivation.

    The ground reaction F = F_r·(C − P)/|C − P| acts at P along P→COM; the leg is massless
    and at rest. The moment balance of the foot about the ankle A gives the ankle torque
    (τ1 acts + on the shank, − on the foot: τ_ankle = ((P − A) × F)_z), that of foot and
    shank about the knee K the knee torque (+ on the shank: τ_knee = −((P − K) × F)_z). The
    chain P → A → K → C is read off (14) itself.
    """
    ik = [e for e in eqs if e.kind == "ik_equation"]
    chain = _chain(ik)
    if chain is None:
        return
    ev = _Evaluator()
    _check_notation(ik[0].label, chain, out)
    env = _random_geometry(chain, rng, n)
    _check_ik_solution(eqs, chain, env, rng, n, ev, out)
    _check_nominal_torques(eqs, chain, env, rng, n, ev, out)


def _random_geometry(chain: _Chain, rng: np.random.Generator, n: int) -> dict[str, Array]:
    """n random leg geometries, leg lengths r, angles θ and forces F_r of (14), with l_P = 0
    (where (15) applies)."""
    lengths = chain.lengths
    L = [rng.uniform(0.35, 0.5, n) for _ in lengths]
    lo, hi = np.abs(L[0] - L[1]), L[0] + L[1]
    env: dict[str, Array] = {str(s): x for length, x in zip(lengths, L, strict=True)
                             for s in length.free_symbols}
    env |= {"r": lo + (hi - lo) * rng.uniform(0.1, 0.95, n), "theta": rng.uniform(-0.7, 0.7, n),
            "Fr": rng.uniform(100.0, 1200.0, n), "lP": np.zeros(n)}
    return env


def _check_ik_solution(eqs: Sequence[PrintedEquation], chain: _Chain, env: dict[str, Array],
                       rng: np.random.Generator, n: int, ev: _Evaluator, out: _Collector) -> None:
    """(15) against (14); the angles φ1, φ2 it gives (random ones without it) added to ``env``."""
    t = symbol_table()
    phi1, phi2 = t["phi1"], t["phi2"]
    solutions = {str(parse(e.lhs)): e for e in eqs if e.kind == "ik_solution"}
    cos_keys = (str(sp.cos(phi1)), str(sp.cos(phi2)))
    if all(k in solutions for k in cos_keys):
        c = [np.clip(ev(parse(solutions[k].expr), env, n), -1.0, 1.0) for k in cos_keys]
        best, best_res = None, np.full(n, np.inf)
        for s1 in (1.0, -1.0):
            for s2 in (1.0, -1.0):
                trial = dict(env)
                trial["phi1"] = np.arctan2(s1 * np.sqrt(1 - c[0] ** 2), c[0])
                trial["phi2"] = np.arctan2(s2 * np.sqrt(1 - c[1] ** 2), c[1])
                res = np.abs(ev(chain.com[0] - chain.com_chain[0], trial, n))
                take = res < best_res
                best_res = np.where(take, res, best_res)
                if best is None:
                    best = {k: trial[k].copy() for k in ("phi1", "phi2")}
                for k in ("phi1", "phi2"):
                    best[k] = np.where(take, trial[k], best[k])
        assert best is not None
        env |= best
        residual = np.maximum(np.abs(ev(chain.com[0] - chain.com_chain[0], env, n)),
                              np.abs(ev(chain.com[1] - chain.com_chain[1], env, n)))
        out.compare(solutions[cos_keys[0]].label, "solves (14) for l_P = 0",
                    " ; ".join(f"{k} = {solutions[k].expr}" for k in cos_keys),
                    "(14) satisfied, signs of sin φ1, sin φ2 chosen by its second line",
                    residual, np.zeros(n), 1.0,
                    "(15) gives cos φ only; the signs of sin φ come from the second line of (14)")
    else:
        env |= {"phi1": rng.uniform(-0.5, 0.5, n), "phi2": rng.uniform(-0.5, 0.5, n)}


def _check_nominal_torques(eqs: Sequence[PrintedEquation], chain: _Chain, env: dict[str, Array],
                           rng: np.random.Generator, n: int, ev: _Evaluator, out: _Collector) -> None:
    """(17) against the quasi-static, massless-leg derivation (:func:`_check_concentrated_mass`)."""
    t = symbol_table()
    r, Fr, phi1, phi2 = (t[x] for x in ("r", "Fr", "phi1", "phi2"))
    force = tuple(Fr * x / r for x in chain.com)
    p_minus_a = tuple(-x for x in chain.ankle)
    p_minus_k = tuple(-x for x in chain.knee)
    derived = {"tau_ankle": _cross(p_minus_a, force), "tau_knee": -_cross(p_minus_k, force)}
    for e in eqs:
        if e.kind != "nominal_torque":
            continue
        name = str(parse(e.lhs))
        expr, symbolic = parse(e.expr), derived[name]
        trial = dict(env)
        if name == "tau_ankle":
            trial["lP"] = rng.uniform(-0.05, 0.15, n)
        p, d = ev(expr, trial, n), ev(symbolic, trial, n)
        note = ""
        if name == "tau_knee":
            relative = ev(expr.subs(phi2, phi2 - phi1), trial, n)
            if float(np.max(np.abs(relative - d))) <= out.rtol * float(np.max(np.abs(d))):
                note = ("agrees with the derivation only if φ2 in (17) is the relative knee "
                        "angle φ2 − φ1, not the absolute angle of (14)/(15); "
                        f"F_r up to {float(np.max(trial['Fr'])):.0f} N")
        out.compare(e.label, Q_KNEE if name == "tau_knee" else Q_ANKLE, e.expr,
                    partial(_simplified, symbolic),
                    p, d, np.abs(d) + 1.0, note)


def _check_notation(label: str, chain: _Chain, out: _Collector) -> None:
    """Roles of the symbols of (14) against §2.1 (the model): lengths and positive senses."""
    t = symbol_table()
    theta, r = t["theta"], t["r"]
    system = reduced_system()
    q0, q1 = system.q[0], system.q[1]
    ankle, knee, hip = (system.points[k] for k in ("stance_ankle", "stance_knee", "hip"))
    links = (knee - ankle, hip - knee)
    body_of = _derived().body_of
    names = (body_of["phi1"].replace("_", " "), body_of["phi2"].replace("_", " "))
    model_lengths = tuple(sp.simplify(link[1] / sp.cos(q)) for link, q in zip(links, (q0, q1),
                                                                              strict=True))
    printed = ", ".join(f"{n} {x}" for n, x in zip(names, chain.lengths, strict=True))
    derived = ", ".join(f"{n} {x}" for n, x in zip(names, model_lengths, strict=True))
    same = tuple(map(str, chain.lengths)) == tuple(map(str, model_lengths))
    out.label(label, Q_LENGTH_SYMBOLS, f"(14): {printed}", f"(6)–(12), model: {derived}", same,
              "" if same else "the same symbols name other segments in §2.1 (l2 is the thigh "
              "there, and l3 exists only as l3d of the trunk)")
    # Positive senses: ∂x/∂angle at 0 of an up-pointing vector, per unit length.
    model_sense = sp.sign(sp.simplify(sp.diff(links[0][0], q0).subs(q0, 0) / model_lengths[0]))
    phi = (t["phi1"], t["phi2"])
    senses = [sp.sign(sp.simplify(sp.diff(_part(chain.com_chain[0], a), a).subs(a, 0) / L))
              for a, L in zip(phi, chain.lengths, strict=True)]
    theta_sense = sp.sign(sp.simplify(sp.diff(chain.com[0], theta).subs(theta, 0) / r))
    word = {1: "clockwise (x = +l sin)", -1: "counter-clockwise (x = −l sin)"}
    model_word = word.get(int(model_sense), "?")
    out.label(label, "positive sense of φ1, φ2",
              ", ".join(word.get(int(x), "?") for x in senses), model_word,
              all(x == model_sense for x in senses))
    out.label(label, Q_THETA_SENSE, f"θ: {word.get(int(theta_sense), '?')}",
              f"as every angle of the model: {model_word}", theta_sense == model_sense,
              "" if theta_sense == model_sense else
              "θ and φ have opposite positive senses in (14)")


# --------------------------------------------------------------------------------------------
# entry point
# --------------------------------------------------------------------------------------------
def run_audit(n_states: int = 48, rng: np.random.Generator | int | None = None,
              equations: Iterable[PrintedEquation] | None = None,
              rtol: float = RTOL) -> AuditReport:
    """Compare the printed equations with the derived model at random states.

    Parameters
    ----------
    n_states : int
        Number of random states; each has its own random valid parameter set
        (:func:`random_paper_parameters`), angles in [−π, π], rates in [−5, 5] rad/s,
        accelerations in [−20, 20] rad/s², torques in [−50, 50] N·m.
    rng : numpy.random.Generator or int or None
        Generator or seed; None uses :data:`DEFAULT_SEED`. The report is a deterministic
        function of the seed.
    equations : iterable of PrintedEquation, optional
        What to audit; defaults to :data:`sagittal.audit.printed.PRINTED`.
    rtol : float
        Relative tolerance of the comparisons.

    Returns
    -------
    AuditReport
    """
    if n_states < 1:
        raise ValueError("n_states must be >= 1")
    seed: int | None = DEFAULT_SEED if rng is None else rng if isinstance(rng, int) else None
    generator = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(seed)
    eqs = tuple(PRINTED if equations is None else equations)
    out = _Collector(rtol)
    samples = _sample(n_states, generator)
    checks = _ReducedChecks(samples, out)
    checks.consistency()
    concentrated = ("ik_equation", "ik_solution", "nominal_torque")
    for e in eqs:
        if e.kind not in concentrated:
            checks(e)
    _check_concentrated_mass([e for e in eqs if e.kind in concentrated], generator, out)

    discrepancies, checked = [], []
    for res in out.results:
        if res.ok:
            checked.append(f"{res.equation}: {res.quantity}")
            continue
        derived = res.derived if isinstance(res.derived, str) else res.derived()
        discrepancies.append(Discrepancy(
            res.equation, res.quantity, res.printed, derived, res.error,
            ERRATA_TABLE.get((res.equation, res.quantity)), res.note))
    readings = tuple(f"{e.label}{f' (ERRATA {e.errata_x})' if e.errata_x else ''}: {e.reading}"
                     for e in eqs if e.reading)
    return AuditReport(tuple(discrepancies), tuple(checked), readings, n_states, seed, rtol)
