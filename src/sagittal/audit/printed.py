"""The paper's printed equations, transcribed once, as printed.

Kljuno & Williams (2010): the reduced-model equations (6)–(12) of §2.1, the rows A.1–A.43 of
Appendix A, and the concentrated-mass equations (14), (15) and (17) of §2.2.2. Every entry is a
:class:`PrintedEquation` whose expressions are strings that :func:`parse` turns into sympy with
the fixed symbol table of :func:`symbol_table`; ``lines`` points into the text extraction
``/work/shared/paper/kljuno_williams_2010_humanoid_walking_robot.txt``.

Rules of the transcription
--------------------------
* What the paper prints stays as printed, errors included (the ERRATA items of class T and ?):
  the sign of C12, ``−2b3`` in (A.43), ``τ3``, ``Q_2``, the missing factor g, ``cos(φ1 − φ1)``…
  :mod:`sagittal.audit.audit` has to find them.
* Where the PDF text extraction garbled a token (ERRATA class X: items 4, 7 and 17), the entry
  holds what the paper evidently printed, and :attr:`PrintedEquation.reading` says how the
  extracted text was read. Those are not the paper's errors.
* Bracket pairs that a display line break split (e.g. in (A.28), (A.37), (15)) are closed where
  the printed expression closes them; :attr:`PrintedEquation.reading` notes each such case.

Symbols (all real; ``r`` is positive)
-------------------------------------
``phi1 phi2 phi4 phi5 phi6`` the absolute angles φ, ``dphi*`` their rates φ̇, ``ddphi*`` the
accelerations φ̈; ``tau1`` … ``tau6`` joint torques (``tau3`` exists only because the paper
prints it); the parameters ``m2 m2p m3 m4 l1 l2 l1u l1d l2u l2d l3d I2 I3 I4 b1 b2 b3 g``
(``m2p`` is m2'); the shorthands ``s21 = sin(φ2 − φ1)``, ``c21 = cos(φ2 − φ1)`` (every ordered
pair) and ``s1 = sin φ1``, ``c1 = cos φ1`` (eqs. 6, 10, 11). For (A.9) the operator symbols
``ddt_dEK_dv`` (d/dt ∂E_K/∂φ̇ᵢ), ``dEK_dq``, ``dEP_dq``, ``dR_dv`` of the section's coordinate;
generalized forces are ``Q_<subscript>`` as printed. For §2.2.2: ``r theta lP l3 Fr tau_ankle
tau_knee`` (there φ1, φ2 are again ``phi1``, ``phi2``, and l2, l3 are the shank and thigh).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import sympy as sp

__all__ = [
    "COORDINATES",
    "KINDS",
    "PAPER_TEXT",
    "PRINTED",
    "PrintedEquation",
    "parse",
    "symbol_table",
]

#: The text extraction the line numbers refer to.
PAPER_TEXT = Path("/work/shared/paper/kljuno_williams_2010_humanoid_walking_robot.txt")

#: The paper's generalized coordinates φ = [φ1 φ2 φ4 φ5 φ6] (eq. 5), as symbol names.
COORDINATES = ("phi1", "phi2", "phi4", "phi5", "phi6")

#: What an entry can claim to be (``PrintedEquation.kind``):
KINDS = {
    "kinetic_energy": "E_K (expr)",
    "potential_energy_over_g": "E_P/g (expr)",
    "rayleigh": "Rayleigh function R (expr)",
    "mass_matrix": "M (entries, 5×5)",
    "coriolis_matrix": "the paper's C, friction included (entries, 5×5)",
    "gravity_vector": "G (entries, 5×1)",
    "torque_distribution": "D (entries, 5×5)",
    "dEK_dv": "factor·∂E_K/∂φ̇ᵢ (expr)",
    "ddt_dEK_dv": "factor·d/dt ∂E_K/∂φ̇ᵢ (expr)",
    "dEK_dq": "factor·∂E_K/∂φᵢ (expr)",
    "dEP_dq": "factor·∂E_P/∂φᵢ (expr)",
    "dR_dv": "factor·∂R/∂φ̇ᵢ (expr)",
    "generalized_force": "Q^nc of the coordinate (expr), printed subscript",
    "lagrange_equation": "the Lagrange equation of a coordinate, operator form (lhs = expr)",
    "row_equation": "the scalar equation of motion of a coordinate (lhs = expr)",
    "mass_row": "row i of M (entries, 1×5)",
    "coriolis_row": "row i of C (entries, 1×5)",
    "gravity_entry": "G_i (expr)",
    "distribution_row": "row i of D (entries, 1×5)",
    "segment_label": "the segment a sentence names for a coordinate (expr: the phrase)",
    "coordinate_vector": "φ (entries, 1×5)",
    "torque_vector": "τ (entries, 1×5); expr: the joints named in the text, if any",
    "ik_equation": "eq. (14), one line (lhs = expr)",
    "ik_solution": "eq. (15), one line (lhs = expr)",
    "nominal_torque": "eq. (17), one line (lhs = expr)",
}


@dataclass(frozen=True)
class PrintedEquation:
    """One printed equation (or one printed list of matrix entries, or one printed label).

    Attributes
    ----------
    label : str
        Equation number as printed, e.g. ``"(6)"``, ``"(A.11)"``; for prose, the section and
        the equation the sentence introduces, e.g. ``"A.4, before (A.28)"``.
    kind : str
        What the paper claims it is; one of :data:`KINDS`.
    claim : str
        The claim in the paper's words/notation, for reports.
    lines : tuple of int
        First and last line in :data:`PAPER_TEXT`.
    expr : str
        The expression (the right-hand side for equations), or the phrase of a label.
    lhs : str
        Left-hand side, for kinds that are equations between two expressions.
    entries : tuple of tuple of str
        Matrix, row or vector entries, row-major.
    coordinate : str
        The coordinate (``"phi1"`` …) an Appendix entry belongs to, by its section heading.
    factor : str
        For derivative kinds: the printed left-hand side is ``factor`` times the quantity,
        e.g. ``"-1"`` for −∂E_K/∂φ₄ (A.22) or ``"1/g"`` for (1/g) ∂E_P/∂φ₁ (A.6).
    subscript : str
        The printed subscript of a generalized force Q^nc (after reading class-X garbling).
    reading : str
        How a garbled extraction was read (empty if the text was clean).
    errata_x : int or None
        The ERRATA item (class X) the reading resolves, if any.
    """

    label: str
    kind: str
    claim: str
    lines: tuple[int, int]
    expr: str = ""
    lhs: str = ""
    entries: tuple[tuple[str, ...], ...] = ()
    coordinate: str = ""
    factor: str = "1"
    subscript: str = ""
    reading: str = ""
    errata_x: int | None = None


# --------------------------------------------------------------------------------------------
# symbols
# --------------------------------------------------------------------------------------------
_PARAMETERS = ("m2", "m2p", "m3", "m4", "l1", "l2", "l1u", "l1d", "l2u", "l2d", "l3d",
               "I2", "I3", "I4", "b1", "b2", "b3", "g")
_OPERATORS = ("ddt_dEK_dv", "dEK_dq", "dEP_dq", "dR_dv")
_SECTION_222 = ("theta", "lP", "l3", "Fr", "tau_ankle", "tau_knee")


@cache
def symbol_table() -> dict[str, sp.Expr]:
    """Names usable in the transcribed strings, mapped to sympy symbols or shorthands."""
    table: dict[str, sp.Expr] = {}
    names = (list(COORDINATES) + [f"d{c}" for c in COORDINATES] + [f"dd{c}" for c in COORDINATES]
             + [f"tau{k}" for k in range(1, 7)] + list(_PARAMETERS) + list(_OPERATORS)
             + list(_SECTION_222))
    for name in names:
        table[name] = sp.Symbol(name, real=True)
    table["r"] = sp.Symbol("r", positive=True)
    phi = {c[3:]: table[c] for c in COORDINATES}
    for i, a in phi.items():
        table[f"s{i}"] = sp.sin(a)
        table[f"c{i}"] = sp.cos(a)
        for j, b in phi.items():
            if i != j:
                table[f"s{i}{j}"] = sp.sin(a - b)
                table[f"c{i}{j}"] = sp.cos(a - b)
    return table


def parse(text: str) -> sp.Expr:
    """Parse one transcribed string with :func:`symbol_table`.

    Raises
    ------
    ValueError
        If the string uses a name outside the table (generalized forces ``Q_<subscript>``
        excepted), so that a transcription typo cannot silently create a new symbol.
    """
    table = symbol_table()
    expr = sp.sympify(text, locals=dict(table))
    known = {s for s in table.values() if isinstance(s, sp.Symbol)}
    unknown = sorted(str(s) for s in expr.free_symbols
                     if s not in known and not str(s).startswith("Q_"))
    if unknown:
        raise ValueError(f"unknown symbol(s) {', '.join(unknown)} in {text!r}")
    return sp.sympify(expr)


def _columns(*columns: tuple[str, ...]) -> tuple[tuple[str, ...], ...]:
    """Row-major entries from a matrix printed column by column."""
    return tuple(tuple(col[i] for col in columns) for i in range(len(columns[0])))


# --------------------------------------------------------------------------------------------
# §2.1: eqs. (5)–(12)
# --------------------------------------------------------------------------------------------
_MAIN = [
    PrintedEquation(
        "(5)", "coordinate_vector", "φ = [φ1 φ2 φ4 φ5 φ6]ᵀ", (186, 186),
        entries=(("phi1", "phi2", "phi4", "phi5", "phi6"),)),
    PrintedEquation(
        "(6)", "kinetic_energy", "E_K", (192, 193),
        expr=("1/2*dphi1**2*(m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2)"
              " + 1/2*dphi2**2*(m3*l2d**2 + I3 + (2*m3 + m2p + m4)*l2**2)"
              " + 1/2*dphi4**2*(m2p*l1u**2 + I2) + 1/2*dphi5**2*(m3*l2u**2 + I3 + m2p*l2**2)"
              " + dphi1*dphi2*c21*((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)"
              " - dphi1*dphi5*c51*(m3*l1*l2u + m2p*l1*l2)"
              " - dphi2*dphi5*c52*(m3*l1*l2u + m2p*l2**2)"
              " - dphi1*dphi4*c41*m2p*l1*l1u - dphi2*dphi4*c42*m2p*l2*l1u"
              " + dphi4*dphi5*c54*m2p*l2*l1u + dphi1*dphi6*c61*m4*l1*l3d"
              " + dphi2*dphi6*c62*m4*l2*l3d + 1/2*dphi6**2*(m4*l3d**2 + I4)")),
    PrintedEquation(
        "(7)", "potential_energy_over_g", "E_P/g", (199, 202),
        expr=("(m2*l1d + (2*m3 + m4 + m2p)*l1)*c1 + (m3*l2d + (m3 + m4 + m2p)*l2)*c2"
              " - m2p*l1u*c4 - (m3*l2u + m2p*l2)*c5 + m4*l3d*c6")),
    PrintedEquation(
        "(8)", "rayleigh", "R", (206, 207),
        expr=("1/2*(b1*dphi1**2 + b2*(dphi2 - dphi1)**2 + b3*(dphi6 - dphi2)**2)"
              " + 1/2*(b2*(dphi5 - dphi4)**2 + b3*(dphi6 - dphi5)**2)")),
    PrintedEquation(
        "(9)", "mass_matrix", "M(φ), printed as M(:,1), M(:,2), M(:,3:5)", (215, 225),
        entries=_columns(
            ("m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2",
             "((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*c21",
             "-m2p*l1*l1u*c41",
             "-(m3*l1*l2u + m2p*l1*l2)*c51",
             "m4*l1*l3d*c61"),
            ("((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*c21",
             "m3*l2d**2 + I3 + (m3 + m2p + m4)*l2**2",
             "-m2p*l2*l1u*c42",
             "-(m3*l2*l2u + m2p*l2**2)*c52",
             "m4*l2*l3d*c62"),
            ("-m2p*l1*l1u*c41", "-m2p*l2*l1u*c42", "m2p*l1u**2 + I2", "m2p*l2*l1u*c54", "0"),
            ("-(m3*l1*l2u + m2p*l1*l2)*c51", "-(m3*l2*l2u + m2p*l2**2)*c52",
             "m2p*l2*l1u*c54", "m3*l2u**2 + I3 + m2p*l2**2", "0"),
            ("m4*l1*l3d*c61", "m4*l2*l3d*c62", "0", "0", "I4 + m4*l3d**2")),
        # ERRATA 4 (X): the extraction of M(:,3:5) has rows 1-2 with 3 entries and rows 3-4 with
        # 4 ("… & 0 & 0", "… & 0 & I4 + m4 l3d²"): row 5 [0, 0, I4 + m4 l3d²] was merged into
        # the ends of rows 3 and 4. Read as rows 3-5 = [a44, a45 c54, 0], [a45 c54, a55, 0],
        # [0, 0, a66], which is what the symmetric matrix, (A.27), (A.35) and (A.43) print.
        reading=("M(:,3:5) extracted as 4 misaligned rows; row 5 [0, 0, I4 + m4 l3d²] read out "
                 "of the trailing entries of rows 3 and 4"),
        errata_x=4),
    PrintedEquation(
        "(10)", "coriolis_matrix", "C(φ, φ̇), printed as C(:,1), C(:,2), C(:,3), C(:,4:5)",
        (229, 240),
        entries=_columns(
            ("b1 + b2",
             "-b2 + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*s21*dphi1",
             "-m2p*l1*l1u*s41*dphi1",
             "-(m2p*l1*l2 + m3*l1*l2u)*s51*dphi1",
             "m4*l1*l3d*s61*dphi1"),
            # C12 keeps the printed "+": ERRATA 5 (T).
            ("-b2 + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*s21*dphi2",
             "b2 + b3",
             "-m2p*l2*l1u*s42*dphi2",
             "-(m2p*l2**2 + m3*l2*l2u)*s52*dphi2",
             "-b3 + m4*l2*l3d*s62*dphi2"),
            ("m2p*l1*l1u*s41*dphi4", "m2p*l2*l1u*s42*dphi4", "b2",
             "-b2 + m2p*l2*l1u*s54*dphi4", "0"),
            ("(m2p*l1*l2 + m3*l1*l2u)*s51*dphi5", "(m2p*l2**2 + m3*l2*l2u)*s52*dphi5",
             "-b2 - m2p*l2*l1u*s54*dphi5", "b2 + b3", "-b3"),
            ("-m4*l1*l3d*s61*dphi6", "-b3 - m4*l2*l3d*s62*dphi6", "0", "-b3", "2*b3")),
        # ERRATA 7 (X): tokens "l_1u_5a_1", "l_3d_5a_1" (C(:,1)) and "l_1u_5a_2", "l_3d_5a_2"
        # (first copy of C(:,2)) are read l1u s41, l3d s61, l1u s42, l3d s62; C(:,2) is printed
        # twice in the extraction (the copies agree once read so) and is taken once; the stray
        # two-entry block "[(m2'l1l2 + m3l1l2u)s51φ̇5; −m4 l2 l3 s4 φ̇4]" before C(:,4:5) is a
        # fragment of the layout and is ignored.
        reading=("C(:,1)/C(:,2) tokens 'l_1u_5a_1', 'l_3d_5a_1', 'l_1u_5a_2', 'l_3d_5a_2' read "
                 "as l1u s41, l3d s61, l1u s42, l3d s62; duplicated C(:,2) taken once; stray "
                 "block '[(m2'l1l2+m3l1l2u)s51φ̇5; −m4 l2 l3 s4 φ̇4]' ignored"),
        errata_x=7),
    PrintedEquation(
        "(11)", "gravity_vector", "G(φ) = [ … ] g", (246, 246),
        entries=(("(m2*l1d + (2*m3 + m4 + m2p)*l1)*s1*g",),
                 ("(m3*l2d + (m3 + m4 + m2p)*l2)*s2*g",),
                 ("-m2p*l1u*s4*g",),
                 ("-(m3*l2u + m2p*l2)*s5*g",),
                 ("m4*l3d*s6*g",))),
    PrintedEquation(
        "(12)", "torque_distribution", "D", (252, 252),
        entries=(("1", "1", "0", "0", "0"),
                 ("0", "-1", "-1", "0", "0"),
                 ("0", "0", "0", "1", "0"),
                 ("0", "0", "0", "-1", "-1"),
                 ("0", "0", "1", "0", "1"))),
    PrintedEquation(
        "(12), text", "torque_vector", "τ = [τ1 τ2 τ4 τ5 τ6]ᵀ: right ankle, right knee, "
        "right hip, left knee, left hip", (254, 254),
        entries=(("tau1", "tau2", "tau4", "tau5", "tau6"),),
        expr="right ankle, right knee, right hip, left knee, left hip"),
]

# --------------------------------------------------------------------------------------------
# Appendix A
# --------------------------------------------------------------------------------------------
_TAU_ROW = (("tau1", "tau2", "tau4", "tau5", "tau6"),)

_A1 = [
    PrintedEquation(
        "(A.1)", "kinetic_energy", "E_K", (580, 580), coordinate="phi1",
        # The φ̇1φ̇6 term keeps the printed cos(φ1 − φ1) (ERRATA 3, class ?).
        expr=("1/2*dphi1**2*(m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2)"
              " + 1/2*dphi2**2*(m3*l2d**2 + I3 + (2*m3 + m2p + m4)*l2**2)"
              " + 1/2*dphi4**2*(m2p*l1u**2 + I2) + 1/2*dphi5**2*(m3*l2u**2 + I3 + m2p*l2**2)"
              " + dphi1*dphi2*cos(phi2 - phi1)*((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)"
              " - dphi1*dphi5*cos(phi5 - phi1)*(m3*l1*l2u + m2p*l1*l2)"
              " - dphi2*dphi5*cos(phi5 - phi2)*(m3*l1*l2u + m2p*l2**2)"
              " - dphi1*dphi4*cos(phi4 - phi1)*m2p*l1*l1u"
              " - dphi2*dphi4*cos(phi4 - phi2)*m2p*l2*l1u"
              " + dphi4*dphi5*cos(phi4 - phi5)*m2p*l2*l1u"
              " + dphi1*dphi6*cos(phi1 - phi1)*m4*l1*l3d"
              " + dphi2*dphi6*cos(phi6 - phi2)*m4*l2*l3d + 1/2*dphi6**2*(m4*l3d**2 + I4)")),
    PrintedEquation(
        "(A.2)", "potential_energy_over_g", "E_P/g", (584, 588), coordinate="phi1",
        expr=("(m2*l1d + (2*m3 + m4 + m2p)*l1)*cos(phi1) + (m3*l2d + (m3 + m4 + m2p)*l2)*cos(phi2)"
              " - m2p*l1u*cos(phi4) - (m3*l2u + m2p*l2)*cos(phi5) + m4*l3d*cos(phi6)")),
    PrintedEquation(
        "A.1, before (A.3)", "segment_label",
        "'the angular speed of the supporting lower leg segment φ̇1'", (590, 590),
        expr="supporting lower leg segment", coordinate="phi1"),
    PrintedEquation(
        "(A.3)", "dEK_dv", "∂E_k/∂φ̇1", (592, 592), coordinate="phi1",
        expr=("dphi1*(m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2)"
              " + dphi2*cos(phi2 - phi1)*((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)"
              " + dphi6*cos(phi6 - phi1)*m4*l1*l3d - dphi4*cos(phi4 - phi1)*m2p*l1*l1u"
              " - dphi5*cos(phi5 - phi1)*(m3*l1*l2u + m2p*l1*l2)")),
    PrintedEquation(
        "A.1, before (A.4)", "segment_label", "'the angular speed of the lower leg'",
        (594, 594), expr="lower leg", coordinate="phi1"),
    PrintedEquation(
        "(A.4)", "ddt_dEK_dv", "d/dt ∂E_k/∂φ̇1", (596, 596), coordinate="phi1",
        expr=("ddphi1*(m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2)"
              " + (ddphi2*cos(phi2 - phi1) - dphi2*(dphi2 - dphi1)*sin(phi2 - phi1))"
              "*((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)"
              " - (ddphi4*cos(phi4 - phi1) - dphi4*(dphi4 - dphi1)*sin(phi4 - phi1))*m2p*l1*l1u"
              " - (ddphi5*cos(phi5 - phi1) - dphi5*(dphi5 - dphi1)*sin(phi5 - phi1))"
              "*(m3*l1*l2u + m2p*l1*l2)"
              " + (ddphi6*cos(phi6 - phi1) - dphi6*(dphi6 - dphi1)*sin(phi6 - phi1))*m4*l1*l3d")),
    PrintedEquation(
        "(A.5)", "dEK_dq", "∂E_k/∂φ1", (600, 605), coordinate="phi1",
        expr=("dphi1*dphi2*sin(phi2 - phi1)*((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)"
              " - dphi1*dphi4*sin(phi4 - phi1)*m2p*l1*l1u"
              " - dphi1*dphi5*sin(phi5 - phi1)*(m2p*l1*l2 + m3*l1*l2u)"
              " + dphi1*dphi6*sin(phi6 - phi1)*m4*l1*l3d")),
    PrintedEquation(
        "(A.6)", "dEP_dq", "(1/g) ∂E_P/∂φ1", (609, 610), coordinate="phi1", factor="1/g",
        expr="-(m2*l1d + (2*m3 + m4 + m2p)*l1)*sin(phi1)"),
    PrintedEquation(
        "A.1, before (A.7)", "segment_label", "'(rotation of the lower leg segment)'",
        (612, 612), expr="lower leg segment", coordinate="phi1"),
    PrintedEquation(
        "(A.7)", "dR_dv", "−∂R/∂φ̇1", (614, 614), coordinate="phi1", factor="-1",
        expr="-b1*dphi1 + b2*(dphi2 - dphi1)"),
    PrintedEquation(
        "(A.8)", "generalized_force", "Q^nc_φ1", (618, 619), coordinate="phi1",
        subscript="phi1", expr="tau1 + tau2",
        # ERRATA 17 (X): extracted "Q_{\omega_1}", the φ misread as ω.
        reading="subscript extracted as 'ω_1', read φ1", errata_x=17),
    PrintedEquation(
        "(A.9)", "lagrange_equation",
        "d/dt ∂E_K/∂φ̇1 − ∂E_K/∂φ1 = −∂E_P/∂φ1 − ∂R/∂φ̇1 + Q_2^nc", (623, 623),
        coordinate="phi1", subscript="2",
        # The subscript "2" stays as printed (ERRATA 16, class ?).
        lhs="ddt_dEK_dv - dEK_dq", expr="-dEP_dq - dR_dv + Q_2"),
    PrintedEquation(
        "A.1, before (A.10)", "segment_label",
        "'the equation of motion related to the rotation of the lower leg segment'",
        (621, 621), expr="lower leg segment", coordinate="phi1"),
    PrintedEquation(
        "(A.10)", "row_equation", "equation of motion of φ1", (627, 634), coordinate="phi1",
        lhs=("ddphi1*(m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2)"
             " + (ddphi2*cos(phi2 - phi1) - dphi2**2*sin(phi2 - phi1))"
             "*((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)"
             " - (ddphi4*cos(phi4 - phi1) - dphi4**2*sin(phi4 - phi1))*m2p*l1*l1u"
             " - (ddphi5*cos(phi5 - phi1) - dphi5**2*sin(phi5 - phi1))*(m3*l1*l2u + m2p*l1*l2)"
             " + (ddphi6*cos(phi6 - phi1) - dphi6**2*sin(phi6 - phi1))*m4*l1*l3d"),
        expr=("g*(m2*l1d + (2*m3 + m4 + m2p)*l1)*sin(phi1)"
              " + tau1 + tau2 - b1*dphi1 + b2*(dphi2 - dphi1)")),
    PrintedEquation(
        "(A.11)", "mass_row", "[M11 … M15]", (642, 642), coordinate="phi1",
        entries=(("m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2",
                  "((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*cos(phi2 - phi1)",
                  "-m2p*l1*l1u*cos(phi4 - phi1)",
                  "-(m3*l1*l2u + m2p*l1*l2)*cos(phi5 - phi1)",
                  "m4*l1*l3d*cos(phi6 - phi1)"),)),
    PrintedEquation(
        "(A.11)", "coriolis_row", "[C11 … C15]", (642, 642), coordinate="phi1",
        entries=(("b1 + b2",
                  "-b2 + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*sin(phi2 - phi1)*dphi2",
                  "m2p*l1*l1u*sin(phi4 - phi1)*dphi4",
                  "(m2p*l1*l2 + m3*l1*l2u)*sin(phi5 - phi1)*dphi5",
                  "-m4*l1*l3d*sin(phi6 - phi1)*dphi6"),)),
    PrintedEquation(
        "(A.11)", "gravity_entry", "G1", (642, 642), coordinate="phi1",
        expr="(m2*l1d + (2*m3 + m4 + m2p)*l1)*sin(phi1)"),
    PrintedEquation(
        "(A.11)", "distribution_row", "[D11 … D15]", (642, 642), coordinate="phi1",
        entries=(("1", "1", "0", "0", "0"),)),
    PrintedEquation(
        "(A.11)", "torque_vector", "[τ1 τ2 τ4 τ5 τ6]ᵀ", (640, 640), coordinate="phi1",
        entries=_TAU_ROW),
]

_A2 = [
    PrintedEquation(
        "A.2, before (A.12)", "segment_label",
        "'the angular speed of the supporting upper leg segment'", (646, 646),
        expr="supporting upper leg segment", coordinate="phi2"),
    PrintedEquation(
        "(A.12)", "dEK_dv", "∂E_K/∂φ̇2", (648, 649), coordinate="phi2",
        expr=("(m3*l2d**2 + I3 + (m3 + m2p + m4)*l2**2)*dphi2"
              " + ((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)*dphi1*cos(phi2 - phi1)"
              " - (m3*l2*l2u + m2p*l2**2)*dphi5*cos(phi5 - phi2)"
              " - m2p*l2*l1u*dphi4*cos(phi4 - phi2) + m4*l2*l3d*dphi6*cos(phi6 - phi2)")),
    PrintedEquation(
        "(A.13)", "ddt_dEK_dv", "d/dt ∂E_K/∂φ̇2", (653, 660), coordinate="phi2",
        expr=("(m3*l2d**2 + I3 + (m3 + m2p + m4)*l2**2)*ddphi2"
              " + ((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)"
              "*(ddphi1*cos(phi2 - phi1) - dphi1*(dphi2 - dphi1)*sin(phi2 - phi1))"
              " - (m3*l2*l2u + m2p*l2**2)"
              "*(ddphi5*cos(phi5 - phi2) - dphi5*(dphi5 - dphi2)*sin(phi5 - phi2))"
              " - m2p*l2*l1u*(ddphi4*cos(phi4 - phi2) - dphi4*(dphi4 - dphi2)*sin(phi4 - phi2))"
              " + m4*l2*l3d*(ddphi6*cos(phi6 - phi2) - dphi6*(dphi6 - dphi2)*sin(phi6 - phi2))"),
        reading="the \\left/\\right pair split over lines 658-659 closes after sin(φ4 − φ2)"),
    PrintedEquation(
        "A.2, before (A.14)", "segment_label", "'the angle of the upper supporting leg'",
        (662, 662), expr="upper supporting leg", coordinate="phi2"),
    PrintedEquation(
        "(A.14)", "dEK_dq", "−∂E_K/∂φ2", (664, 671), coordinate="phi2", factor="-1",
        expr=("((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)*dphi1*dphi2*sin(phi2 - phi1)"
              " + (m3*l2*l2u + m2p*l2**2)*dphi2*dphi5*sin(phi5 - phi2)"
              " + m2p*l2*l1u*dphi2*dphi4*sin(phi4 - phi2)"
              " - m4*l2*l3d*dphi2*dphi6*sin(phi6 - phi2)")),
    PrintedEquation(
        "(A.15)", "dEP_dq", "(1/g) ∂E_P/∂φ2", (675, 676), coordinate="phi2", factor="1/g",
        expr="-(m3*l2d + (m3 + m4 + m2p)*l2)*sin(phi2)"),
    PrintedEquation(
        "(A.16)", "dR_dv", "−∂R/∂φ̇2", (680, 680), coordinate="phi2", factor="-1",
        expr="-b2*(dphi2 - dphi1) - b3*(dphi2 - dphi6)"),
    PrintedEquation(
        "(A.17)", "generalized_force", "Q^nc_φ2", (684, 684), coordinate="phi2",
        subscript="phi2", expr="-tau2 - tau3",
        # ERRATA 17 (X): extracted "Q_{m_2}". τ3 stays as printed (ERRATA 15, T).
        reading="subscript extracted as 'm_2', read φ2", errata_x=17),
    PrintedEquation(
        "(A.18)", "row_equation", "equation of motion of φ2", (688, 705), coordinate="phi2",
        lhs=("(m3*l2d**2 + I3 + (m3 + m2p + m4)*l2**2)*ddphi2"
             " + ((m3 + m2p + m4)*l1*l2 + m3*l1*l2d)"
             "*(ddphi1*cos(phi2 - phi1) + dphi1**2*sin(phi2 - phi1))"
             " - (m3*l2*l2u + m2p*l2**2)*(ddphi5*cos(phi5 - phi2) - dphi5**2*sin(phi5 - phi2))"
             " - m2p*l2*l1u*(ddphi4*cos(phi4 - phi2) - dphi4**2*sin(phi4 - phi2))"
             " + m4*l2*l3d*(ddphi6*cos(phi6 - phi2) - dphi6**2*sin(phi6 - phi2))"),
        # cos φ2 (ERRATA 11) and τ3 (ERRATA 15) as printed.
        expr=("g*(m3*l2d + (m3 + m4 + m2p)*l2)*cos(phi2) - tau2"
              " - b2*(dphi2 - dphi1) - tau3 - b3*(dphi2 - dphi6)")),
    PrintedEquation(
        "(A.19)", "mass_row", "[M21 … M25]", (713, 713), coordinate="phi2",
        entries=(("((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*cos(phi2 - phi1)",
                  "m3*l2d**2 + I3 + (m3 + m2p + m4)*l2**2",
                  "-m2p*l2*l1u*cos(phi4 - phi2)",
                  "-(m3*l2*l2u + m2p*l2**2)*cos(phi5 - phi2)",
                  "m4*l2*l3d*cos(phi6 - phi2)"),)),
    PrintedEquation(
        "(A.19)", "coriolis_row", "[C21 … C25]", (713, 713), coordinate="phi2",
        entries=(("-b2 + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*sin(phi2 - phi1)*dphi1",
                  "b2 + b3",
                  "m2p*l2*l1u*sin(phi4 - phi2)*dphi4",
                  "(m2p*l2**2 + m3*l2*l2u)*sin(phi5 - phi2)*dphi5",
                  "-b3 - m4*l2*l3d*sin(phi6 - phi2)*dphi6"),)),
    PrintedEquation(
        "(A.19)", "gravity_entry", "G2", (713, 713), coordinate="phi2",
        expr="(m3*l2d + (m3 + m4 + m2p)*l2)*sin(phi2)"),
    PrintedEquation(
        "(A.19)", "distribution_row", "[D21 … D25]", (713, 713), coordinate="phi2",
        entries=(("0", "-1", "-1", "0", "0"),)),
    PrintedEquation(
        "(A.19)", "torque_vector", "[τ1 τ2 τ4 τ5 τ6]ᵀ", (711, 711), coordinate="phi2",
        entries=_TAU_ROW),
]

_A3 = [
    PrintedEquation(
        "A.3, before (A.20)", "segment_label",
        "'the angular speed of the swing lower leg segment'", (715, 715),
        expr="swing lower leg segment", coordinate="phi4"),
    PrintedEquation(
        "(A.20)", "dEK_dv", "∂E_K/∂φ̇4", (717, 719), coordinate="phi4",
        expr=("(m2p*l1u**2 + I2)*dphi4 - m2p*l1*l1u*cos(phi4 - phi1)*dphi1"
              " - m2p*l2*l1u*(cos(phi4 - phi2)*dphi2 - cos(phi5 - phi4)*dphi5)"),
        reading="the equation number is extracted as '(A 20)'"),
    PrintedEquation(
        "(A.21)", "ddt_dEK_dv", "d/dt ∂E_K/∂φ̇4", (723, 729), coordinate="phi4",
        expr=("(m2p*l1u**2 + I2)*ddphi4"
              " - m2p*l1*l1u*(cos(phi4 - phi1)*ddphi1 - dphi1*(dphi4 - dphi1)*sin(phi4 - phi1))"
              " - m2p*l2*l1u*((cos(phi4 - phi2)*ddphi2 - dphi2*(dphi4 - dphi2)*sin(phi4 - phi2))"
              " - (cos(phi5 - phi4)*ddphi5 - dphi5*(dphi5 - dphi4)*sin(phi5 - phi4)))")),
    PrintedEquation(
        "A.3, before (A.22)", "segment_label", "'the angle of the lower swing leg'",
        (731, 731), expr="lower swing leg", coordinate="phi4"),
    PrintedEquation(
        "(A.22)", "dEK_dq", "−∂E_K/∂φ4", (733, 738), coordinate="phi4", factor="-1",
        expr=("-m2p*l1*l1u*dphi1*dphi4*sin(phi4 - phi1)"
              " - m2p*l2*l1u*dphi2*dphi4*sin(phi4 - phi2)"
              " - m2p*l2*l1u*dphi4*dphi5*sin(phi5 - phi4)")),
    PrintedEquation(
        "(A.23)", "dEP_dq", "∂E_P/∂φ4", (742, 742), coordinate="phi4",
        expr="g*m2p*l1u*sin(phi4)"),
    PrintedEquation(
        "(A.24)", "dR_dv", "−∂R/∂φ̇4", (746, 746), coordinate="phi4", factor="-1",
        expr="b2*(dphi5 - dphi4)"),
    PrintedEquation(
        "(A.25)", "generalized_force", "Q^nc_φ4", (750, 750), coordinate="phi4",
        subscript="phi4", expr="tau5"),
    PrintedEquation(
        "(A.26)", "row_equation", "equation of motion of φ4", (754, 761), coordinate="phi4",
        lhs=("(m2p*l1u**2 + I2)*ddphi4"
             " - m2p*l1*l1u*(cos(phi4 - phi1)*ddphi1 + dphi1**2*sin(phi4 - phi1))"
             " - m2p*l2*l1u*((cos(phi4 - phi2)*ddphi2 + dphi2**2*sin(phi4 - phi2))"
             " - (cos(phi5 - phi4)*ddphi5 - dphi5**2*sin(phi5 - phi4)))"),
        expr="-g*m2p*l1u*sin(phi4) + b2*(dphi5 - dphi4) + tau5"),
    PrintedEquation(
        "(A.27)", "mass_row", "[M31 … M35]", (769, 769), coordinate="phi4",
        entries=(("-m2p*l1*l1u*cos(phi4 - phi1)", "-m2p*l2*l1u*cos(phi4 - phi2)",
                  "(m2p*l1u**2 + I2)", "m2p*l2*l1u*cos(phi5 - phi4)", "0"),)),
    PrintedEquation(
        "(A.27)", "coriolis_row", "[C31 … C35]", (769, 769), coordinate="phi4",
        entries=(("-m2p*l1*l1u*sin(phi4 - phi1)*dphi1", "-m2p*l2*l1u*sin(phi4 - phi2)*dphi2",
                  "b2", "-b2 - m2p*l2*l1u*sin(phi5 - phi4)*dphi5", "0"),)),
    PrintedEquation(
        "(A.27)", "gravity_entry", "G3", (769, 769), coordinate="phi4",
        expr="-m2p*l1u*sin(phi4)"),
    PrintedEquation(
        "(A.27)", "distribution_row", "[D31 … D35]", (769, 769), coordinate="phi4",
        entries=(("0", "0", "0", "1", "0"),)),
    PrintedEquation(
        "(A.27)", "torque_vector", "[τ1 τ2 τ4 τ5 τ6]ᵀ", (767, 767), coordinate="phi4",
        entries=_TAU_ROW),
]

_A4 = [
    PrintedEquation(
        "A.4, before (A.28)", "segment_label",
        "'the angular speed of the swing lower leg segment'", (771, 773),
        expr="swing lower leg segment", coordinate="phi5"),
    PrintedEquation(
        "(A.28)", "dEK_dv", "∂E_K/∂φ̇5", (775, 779), coordinate="phi5",
        # (m3 l1 l2u + m2' l2²) c51 as printed (ERRATA 12).
        expr=("(m3*l2u**2 + I3 + m2p*l2**2)*dphi5"
              " - (m3*l1*l2u + m2p*l2**2)*cos(phi5 - phi1)*dphi1"
              " - (m3*l2*l2u + m2p*l2**2)*cos(phi5 - phi2)*dphi2"
              " + m2p*l2*l1u*cos(phi5 - phi4)*dphi4"),
        reading="the unclosed '(' before cos(φ5 − φ4) in the last term is dropped"),
    PrintedEquation(
        "(A.29)", "ddt_dEK_dv", "d/dt ∂E_K/∂φ̇5", (783, 788), coordinate="phi5",
        expr=("(m3*l2u**2 + I3 + m2p*l2**2)*ddphi5 - (m3*l1*l2u + m2p*l2**2)"
              "*(cos(phi5 - phi1)*ddphi1 - dphi1*(dphi5 - dphi1)*sin(phi5 - phi1))"
              " - (m3*l2*l2u + m2p*l2**2)"
              "*(cos(phi5 - phi2)*ddphi2 - dphi2*(dphi5 - dphi2)*sin(phi5 - phi2))"
              " + m2p*l2*l1u*(cos(phi5 - phi4)*ddphi4 - dphi4*(dphi5 - dphi4)*sin(phi5 - phi4))")),
    PrintedEquation(
        "A.4, before (A.30)", "segment_label", "'the angle of the lower swing leg'",
        (790, 790), expr="lower swing leg", coordinate="phi5"),
    PrintedEquation(
        "(A.30)", "dEK_dq", "−∂E_K/∂φ5", (792, 797), coordinate="phi5", factor="-1",
        expr=("-(m2p*l1*l2 + m3*l1*l2u)*dphi1*dphi5*sin(phi5 - phi1)"
              " - (m2p*l2**2 + m3*l2*l2u)*dphi2*dphi5*sin(phi5 - phi2)"
              " + m2p*l2*l1u*dphi4*dphi5*sin(phi5 - phi4)")),
    PrintedEquation(
        "(A.31)", "dEP_dq", "∂E_P/∂φ5", (801, 801), coordinate="phi5",
        expr="g*(m2p*l2 + m3*l2u)*sin(phi5)"),
    PrintedEquation(
        "(A.32)", "dR_dv", "−∂R/∂φ̇5", (805, 805), coordinate="phi5", factor="-1",
        expr="-b2*(dphi5 - dphi4) - b3*(dphi5 - dphi6)"),
    PrintedEquation(
        "(A.33)", "generalized_force", "Q^nc_φ5", (809, 810), coordinate="phi5",
        subscript="phi5", expr="-tau5 - tau6",
        reading="subscript extracted as 'α_5', read φ5", errata_x=17),
    PrintedEquation(
        "(A.34)", "row_equation", "equation of motion of φ5", (814, 833), coordinate="phi5",
        # Written as d/dt ∂T/∂q̇ plus −∂T/∂q, not simplified (ERRATA 19, not an error); the
        # c51 coefficient (ERRATA 12) and +g (ERRATA 13) as printed.
        lhs=("(m3*l2u**2 + I3 + m2p*l2**2)*ddphi5 - (m3*l1*l2u + m2p*l2**2)"
             "*(cos(phi5 - phi1)*ddphi1 - dphi1*(dphi5 - dphi1)*sin(phi5 - phi1))"
             " - (m3*l2*l2u + m2p*l2**2)"
             "*(cos(phi5 - phi2)*ddphi2 - dphi2*(dphi5 - dphi2)*sin(phi5 - phi2))"
             " + m2p*l2*l1u*(cos(phi5 - phi4)*ddphi4 - dphi4*(dphi5 - dphi4)*sin(phi5 - phi4))"
             " - (m2p*l1*l2 + m3*l1*l2u)*dphi1*dphi5*sin(phi5 - phi1)"
             " - (m2p*l2**2 + m3*l2*l2u)*dphi2*dphi5*sin(phi5 - phi2)"
             " + m2p*l2*l1u*dphi4*dphi5*sin(phi5 - phi4)"),
        expr=("g*(m2p*l2 + m3*l2u)*sin(phi5) - b2*(dphi5 - dphi4)"
              " - b3*(dphi5 - dphi6) - tau5 - tau6")),
    PrintedEquation(
        "(A.35)", "mass_row", "[M41 … M45]", (844, 844), coordinate="phi5",
        entries=(("-(m3*l1*l2u + m2p*l1*l2)*cos(phi5 - phi1)",
                  "-(m3*l2*l2u + m2p*l2**2)*cos(phi5 - phi2)",
                  "m2p*l2*l1u*cos(phi5 - phi4)", "m3*l2u**2 + I3 + m2p*l2**2", "0"),)),
    PrintedEquation(
        "(A.35)", "coriolis_row", "[C41 … C45]", (844, 844), coordinate="phi5",
        entries=(("-(m2p*l1*l2 + m3*l1*l2u)*sin(phi5 - phi1)*dphi1",
                  "-(m2p*l2**2 + m3*l2*l2u)*sin(phi5 - phi2)*dphi2",
                  "-b2 + m2p*l2*l1u*sin(phi5 - phi4)*dphi4", "b2 + b3", "-b3"),)),
    PrintedEquation(
        "(A.35)", "gravity_entry", "G4", (844, 844), coordinate="phi5",
        expr="-(m3*l2u + m2p*l2)*sin(phi5)"),
    PrintedEquation(
        "(A.35)", "distribution_row", "[D41 … D45]", (844, 844), coordinate="phi5",
        entries=(("0", "0", "0", "-1", "-1"),)),
    PrintedEquation(
        "(A.35)", "torque_vector", "[τ1 τ2 τ4 τ5 τ6]ᵀ", (841, 841), coordinate="phi5",
        entries=_TAU_ROW),
]

_A5 = [
    PrintedEquation(
        "A.5, before (A.36)", "segment_label",
        "'the angular speed of the swing lower leg segment'", (846, 846),
        expr="swing lower leg segment", coordinate="phi6"),
    PrintedEquation(
        "(A.36)", "dEK_dv", "∂E_K/∂φ̇6", (848, 850), coordinate="phi6",
        expr=("(m4*l3d**2 + I4)*dphi6 + m4*l1*l3d*cos(phi6 - phi1)*dphi1"
              " + m4*l2*l3d*cos(phi6 - phi2)*dphi2")),
    PrintedEquation(
        "(A.37)", "ddt_dEK_dv", "d/dt ∂E_K/∂φ̇6", (854, 858), coordinate="phi6",
        expr=("(m4*l3d**2 + I4)*ddphi6"
              " + m4*l1*l3d*(cos(phi6 - phi1)*ddphi1 - dphi1*(dphi6 - dphi1)*sin(phi6 - phi1))"
              " + m4*l2*l3d*(cos(phi6 - phi2)*ddphi2 - dphi2*(dphi6 - dphi2)*sin(phi6 - phi2))"),
        reading=("the extraction closes the \\left(…\\right) of the m4 l1 l3d group after "
                 "cos(φ6 − φ1) φ̈1 at the line break (line 855); the group is read to end after "
                 "sin(φ6 − φ1), as in (A.4), (A.13), (A.29) and (A.42)")),
    PrintedEquation(
        "A.5, before (A.38)", "segment_label", "'the angle of the lower swing leg'",
        (860, 860), expr="lower swing leg", coordinate="phi6"),
    PrintedEquation(
        "(A.38)", "dEK_dq", "−∂E_K/∂φ6", (862, 865), coordinate="phi6", factor="-1",
        expr=("m4*l1*l3d*dphi1*dphi6*sin(phi6 - phi1)"
              " + m4*l2*l3d*dphi2*dphi6*sin(phi6 - phi2)")),
    PrintedEquation(
        "(A.39)", "dEP_dq", "∂E_P/∂φ6", (869, 869), coordinate="phi6",
        expr="g*m4*l3d*sin(phi6)"),
    PrintedEquation(
        "(A.40)", "dR_dv", "−∂R/∂φ̇6", (873, 873), coordinate="phi6", factor="-1",
        expr="b3*(dphi2 - dphi6) + b3*(dphi5 - dphi6)"),
    PrintedEquation(
        "(A.41)", "generalized_force", "Q^nc_φ6", (877, 877), coordinate="phi6",
        subscript="phi6", expr="tau3 + tau6",
        reading="subscript extracted as 'ω_6', read φ6", errata_x=17),
    PrintedEquation(
        "(A.42)", "row_equation", "equation of motion of φ6", (881, 890), coordinate="phi6",
        # Not simplified (ERRATA 19, not an error); τ3 as printed (ERRATA 15).
        lhs=("(m4*l3d**2 + I4)*ddphi6"
             " + m4*l1*l3d*(cos(phi6 - phi1)*ddphi1 - dphi1*(dphi6 - dphi1)*sin(phi6 - phi1))"
             " + m4*l2*l3d*(cos(phi6 - phi2)*ddphi2 - dphi2*(dphi6 - dphi2)*sin(phi6 - phi2))"
             " + m4*l1*l3d*dphi1*dphi6*sin(phi6 - phi1)"
             " + m4*l2*l3d*dphi2*dphi6*sin(phi6 - phi2)"),
        expr="g*m4*l3d*sin(phi6) + b3*(dphi2 - dphi6) + b3*(dphi5 - dphi6) + tau3 + tau6"),
    PrintedEquation(
        "(A.43)", "mass_row", "[M51 … M55]", (898, 898), coordinate="phi6",
        entries=(("m4*l1*l3d*cos(phi6 - phi1)", "m4*l2*l3d*cos(phi6 - phi2)", "0", "0",
                  "I4 + m4*l3d**2"),)),
    PrintedEquation(
        "(A.43)", "coriolis_row", "[C51 … C55]", (898, 898), coordinate="phi6",
        # C55 = −2b3 as printed (ERRATA 6).
        entries=(("m4*l1*l3d*sin(phi6 - phi1)*dphi1",
                  "-b3 + m4*l2*l3d*sin(phi6 - phi2)*dphi2", "0", "-b3", "-2*b3"),)),
    PrintedEquation(
        "(A.43)", "gravity_entry", "G5", (898, 898), coordinate="phi6",
        # As printed (ERRATA 10): velocity dependent.
        expr="g*m4*l3d*sin(phi6 - phi2)*dphi2"),
    PrintedEquation(
        "(A.43)", "distribution_row", "[D51 … D55]", (898, 898), coordinate="phi6",
        entries=(("0", "0", "1", "0", "1"),)),
    PrintedEquation(
        "(A.43)", "torque_vector", "[τ1 τ2 τ4 τ5 τ6]ᵀ", (896, 896), coordinate="phi6",
        entries=_TAU_ROW),
]

# --------------------------------------------------------------------------------------------
# §2.2.2: eqs. (14), (15), (17) (notation of that section: l2 shank, l3 thigh)
# --------------------------------------------------------------------------------------------
_DISCRIMINANT = "(-l2**4 + 2*l2**2*l3**2 - l3**4 + 2*(l2**2 + l3**2)*r**2 - r**4)"
_CONCENTRATED = [
    PrintedEquation(
        "(14)", "ik_equation", "r cos θ = l2 cos φ1 + l3 cos φ2", (309, 312),
        lhs="r*cos(theta)", expr="l2*cos(phi1) + l3*cos(phi2)"),
    PrintedEquation(
        "(14)", "ik_equation", "r sin θ = −l_P − l2 sin φ1 − l3 sin φ2", (311, 312),
        lhs="r*sin(theta)", expr="-lP - l2*sin(phi1) - l3*sin(phi2)"),
    PrintedEquation(
        "(15)", "ik_solution", "cos φ1 = …", (318, 322), lhs="cos(phi1)",
        expr=(f"1/(2*l2)*(r*cos(theta) + 1/r*(sin(theta)*sqrt{_DISCRIMINANT}"
              " + (l2**2 - l3**2)*cos(theta)))"),
        reading=("the extracted '\\right]' after 1/r closes a display line only; the bracket "
                 "[r cos θ + (1/r)(…)] ends after the last cos θ")),
    PrintedEquation(
        "(15)", "ik_solution", "cos φ2 = …", (324, 330), lhs="cos(phi2)",
        expr=(f"1/(2*l3)*(r*cos(theta) - 1/r*(sin(theta)*sqrt{_DISCRIMINANT}"
              " + (l2**2 - l3**2)*cos(theta)))"),
        reading=("the extracted '\\right.' after 1/r closes a display line only; the bracket "
                 "[r cos θ − (1/r)(…)] ends after the last cos θ")),
    PrintedEquation(
        "(17)", "nominal_torque", "τ_ankle = F_r l_P cos θ", (347, 350),
        lhs="tau_ankle", expr="Fr*lP*cos(theta)"),
    PrintedEquation(
        "(17)", "nominal_torque", "τ_knee = F_r l3 sin(θ + φ1 + φ2), φ1 and φ2 from (15)",
        (349, 352), lhs="tau_knee", expr="Fr*l3*sin(theta + phi1 + phi2)"),
]

#: Every transcribed equation, in the order of the paper.
PRINTED: tuple[PrintedEquation, ...] = tuple(_MAIN + _A1 + _A2 + _A3 + _A4 + _A5 + _CONCENTRATED)
