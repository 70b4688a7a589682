"""Tests of ``sagittal audit``: the printed equations against the derived model."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest
import sympy as sp

from sagittal.audit import AuditReport, Discrepancy, run_audit
from sagittal.audit.audit import ERRATA_ITEMS, ERRATA_TABLE
from sagittal.audit.printed import PRINTED, PrintedEquation, parse, symbol_table

#: The errata, as the project keeps them (docs/ERRATA.md, a copy of ../shared/paper/ERRATA.md).
ERRATA_MD = Path(__file__).resolve().parents[2] / "docs" / "ERRATA.md"
SHARED_ERRATA_MD = Path(__file__).resolve().parents[3] / "shared" / "paper" / "ERRATA.md"


def errata_classes() -> dict[int, str]:
    """Item number → class column of the table in ERRATA.md §3."""
    classes = {}
    for line in ERRATA_MD.read_text(encoding="utf-8").splitlines():
        if not re.match(r"^\|\s*\d+\s*\|", line):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        classes[int(cells[0])] = cells[-1]
    return classes


@pytest.fixture(scope="module")
def report() -> AuditReport:
    return run_audit()


# --------------------------------------------------------------------------------------------
# the key test
# --------------------------------------------------------------------------------------------
def test_docs_errata_are_the_projects() -> None:
    """docs/ERRATA.md is the project's errata, where ../shared holds them."""
    if SHARED_ERRATA_MD.exists():
        assert ERRATA_MD.read_text(encoding="utf-8") == SHARED_ERRATA_MD.read_text(encoding="utf-8")
    assert "| 21 |" in ERRATA_MD.read_text(encoding="utf-8")


def test_found_items_are_exactly_the_errata_of_class_t_and_question_mark(report: AuditReport):
    classes = errata_classes()
    assert sorted(classes) == list(range(1, 22)), "ERRATA.md table should list items 1..21"
    expected = {k for k, c in classes.items() if re.search(r"\bT\b|\?", c)}
    assert set(report.errata_items) == expected
    # and the audit's own class table agrees with ERRATA.md
    for k, (cls, _) in ERRATA_ITEMS.items():
        assert cls in classes[k] or (cls == "–" and classes[k] in ("–", "-")), k


def test_every_discrepancy_is_explained(report: AuditReport):
    assert report.unexplained == ()
    assert all(isinstance(d, Discrepancy) for d in report.discrepancies)


def test_errata_table_only_names_known_items():
    assert set(ERRATA_TABLE.values()) <= set(ERRATA_ITEMS)
    assert all(ERRATA_ITEMS[k][0] in ("T", "?") for k in ERRATA_TABLE.values())


# --------------------------------------------------------------------------------------------
# what agrees
# --------------------------------------------------------------------------------------------
def test_printed_mass_matrix_agrees(report: AuditReport):
    assert not [d for d in report.discrepancies if d.equation == "(9)"]
    assert sum(c.startswith("(9): M") for c in report.checked) == 25


@pytest.mark.parametrize("label", ["(7)", "(8)", "(12)", "(A.2)", "(A.10)", "(A.26)", "(A.42)"])
def test_equations_errata_call_correct_agree(report: AuditReport, label: str):
    wrong = [d for d in report.discrepancies if d.equation == label]
    # (A.42) prints τ3 (ERRATA 15); everything else in it must agree.
    assert all(d.errata_item == 15 for d in wrong), wrong
    assert any(c.startswith(label + ":") for c in report.checked)


def test_model_kernels_agree_with_their_derivation(report: AuditReport):
    assert sum(c.startswith("model:") for c in report.checked) == 5


def test_sizes_of_key_discrepancies(report: AuditReport):
    by_key = {(d.equation, d.quantity): d for d in report.discrepancies}
    c12 = by_key[("(10)", "C12")]
    assert c12.errata_item == 5 and c12.max_abs_error > 1.0
    for i in range(1, 6):
        g = by_key[("(11)", f"G{i}")]
        assert "negative" in g.note
    assert by_key[("(A.11)", "G1: factor g")].errata_item == 9
    assert by_key[("(17)", "τ_knee")].max_abs_error > 100.0  # N·m


# --------------------------------------------------------------------------------------------
# the corrected equations pass the same comparison
# --------------------------------------------------------------------------------------------
def _sub(old: str, new: str) -> Callable[[str], str]:
    def f(text: str) -> str:
        return text.replace(old, new)
    f.old = old  # type: ignore[attr-defined]
    return f


def _apply(e: PrintedEquation, *fixes: Callable[[str], str]) -> PrintedEquation:
    def fix(text: str) -> str:
        for f in fixes:
            text = f(text)
        return text
    new = replace(e, expr=fix(e.expr), lhs=fix(e.lhs),
                  entries=tuple(tuple(fix(x) for x in row) for row in e.entries))
    for f in fixes:  # every substitution must hit something
        old = getattr(f, "old", None)
        if old is not None:
            texts = [e.expr, e.lhs] + [x for row in e.entries for x in row]
            assert any(old in t for t in texts), (e.label, old)
    return new


def _negate_g(e: PrintedEquation) -> PrintedEquation:
    return replace(e, expr=f"-g*({e.expr})")


def _renamed_22(text: str) -> str:
    """§2.2.2 in the notation of §2.1: l2 → l1 (shank), l3 → l2 (thigh), θ → −θ."""
    if not text:
        return text
    t = symbol_table()
    expr = parse(text).subs({t["l2"]: t["l1"], t["l3"]: t["l2"], t["theta"]: -t["theta"]},
                            simultaneous=True)
    return str(expr)


def corrected_equations() -> list[PrintedEquation]:
    """PRINTED with every ERRATA T/? item replaced by the correct form of ERRATA.md §2–§5."""
    thigh = _sub("(m3*l2d**2 + I3 + (2*m3 + m2p + m4)*l2**2)",
                 "(m3*l2d**2 + I3 + (m3 + m2p + m4)*l2**2)")
    c12 = _sub("-b2 + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*s21*dphi2",
               "-b2 - ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*s21*dphi2")
    c12_a = _sub("-b2 + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*sin(phi2 - phi1)*dphi2",
                 "-b2 - ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*sin(phi2 - phi1)*dphi2")
    c51 = _sub("(m3*l1*l2u + m2p*l2**2)", "(m3*l1*l2u + m2p*l1*l2)")
    tau4 = _sub("tau3", "tau4")
    fixes: dict[tuple[str, str], Callable[[PrintedEquation], PrintedEquation]] = {
        ("(6)", "kinetic_energy"): lambda e: _apply(
            e, thigh, _sub("c52*(m3*l1*l2u", "c52*(m3*l2*l2u")),
        ("(A.1)", "kinetic_energy"): lambda e: _apply(
            e, thigh, _sub("cos(phi5 - phi2)*(m3*l1*l2u", "cos(phi5 - phi2)*(m3*l2*l2u"),
            _sub("cos(phi1 - phi1)", "cos(phi6 - phi1)")),
        ("(10)", "coriolis_matrix"): lambda e: _apply(e, c12),
        ("(11)", "gravity_vector"): lambda e: replace(
            e, entries=tuple((f"-({row[0]})",) for row in e.entries)),
        ("(A.9)", "lagrange_equation"): lambda e: replace(
            _apply(e, _sub("Q_2", "Q_phi1")), subscript="phi1"),
        ("(A.11)", "coriolis_row"): lambda e: _apply(e, c12_a),
        ("(A.11)", "gravity_entry"): _negate_g,
        ("(A.17)", "generalized_force"): lambda e: _apply(e, tau4),
        ("(A.18)", "row_equation"): lambda e: _apply(
            e, tau4, _sub("cos(phi2) - tau2", "sin(phi2) - tau2")),
        ("(A.19)", "gravity_entry"): _negate_g,
        ("(A.27)", "gravity_entry"): _negate_g,
        ("A.4, before (A.28)", "segment_label"): lambda e: replace(
            e, expr="swing upper leg segment"),
        ("(A.28)", "dEK_dv"): lambda e: _apply(e, c51),
        ("(A.29)", "ddt_dEK_dv"): lambda e: _apply(e, c51),
        ("A.4, before (A.30)", "segment_label"): lambda e: replace(e, expr="upper swing leg"),
        ("(A.34)", "row_equation"): lambda e: _apply(
            e, c51, _sub("g*(m2p*l2 + m3*l2u)*sin(phi5)", "-g*(m2p*l2 + m3*l2u)*sin(phi5)")),
        ("(A.35)", "gravity_entry"): _negate_g,
        ("A.5, before (A.36)", "segment_label"): lambda e: replace(e, expr="trunk segment"),
        ("A.5, before (A.38)", "segment_label"): lambda e: replace(e, expr="trunk"),
        ("(A.39)", "dEP_dq"): lambda e: replace(e, expr="-g*m4*l3d*sin(phi6)"),
        ("(A.41)", "generalized_force"): lambda e: _apply(e, tau4),
        ("(A.42)", "row_equation"): lambda e: _apply(e, tau4),
        ("(A.43)", "coriolis_row"): lambda e: _apply(e, _sub("-2*b3", "2*b3")),
        ("(A.43)", "gravity_entry"): lambda e: replace(e, expr="-g*m4*l3d*sin(phi6)"),
    }
    used = set()
    corrected = []
    for e in PRINTED:
        key = (e.label, e.kind)
        if key in fixes:
            used.add(key)
            e = fixes[key](e)
        if e.kind == "nominal_torque" and e.lhs == "tau_knee":
            e = replace(e, expr="Fr*l3*sin(theta + phi2)")
        if e.kind in ("ik_equation", "ik_solution", "nominal_torque"):
            e = replace(e, lhs=_renamed_22(e.lhs), expr=_renamed_22(e.expr))
        corrected.append(e)
    assert used == set(fixes)
    return corrected


def test_corrected_equations_pass_the_same_comparison():
    corrected = run_audit(n_states=16, rng=3, equations=corrected_equations())
    assert corrected.discrepancies == (), corrected.to_text()
    printed = run_audit(n_states=16, rng=3)
    assert corrected.n_checked >= printed.n_checked + len(printed.discrepancies)


def test_corrected_errata_section2_rows_match_the_derived_model():
    """The simplified rows of ERRATA §2 ('Corrected scalar equations') as row equations."""
    rows = {
        "phi1": ("(m2*l1d**2 + I2 + (2*m3 + m2p + m4)*l1**2)*ddphi1"
                 " + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*(c21*ddphi2 - s21*dphi2**2)"
                 " - m2p*l1*l1u*(c41*ddphi4 - s41*dphi4**2)"
                 " - (m3*l1*l2u + m2p*l1*l2)*(c51*ddphi5 - s51*dphi5**2)"
                 " + m4*l1*l3d*(c61*ddphi6 - s61*dphi6**2)",
                 "g*(m2*l1d + (2*m3 + m4 + m2p)*l1)*s1 + tau1 + tau2 - b1*dphi1"
                 " + b2*(dphi2 - dphi1)"),
        "phi2": ("(m3*l2d**2 + I3 + (m3 + m2p + m4)*l2**2)*ddphi2"
                 " + ((m2p + m3 + m4)*l1*l2 + m3*l1*l2d)*(c21*ddphi1 + s21*dphi1**2)"
                 " - (m3*l2*l2u + m2p*l2**2)*(c52*ddphi5 - s52*dphi5**2)"
                 " - m2p*l2*l1u*(c42*ddphi4 - s42*dphi4**2)"
                 " + m4*l2*l3d*(c62*ddphi6 - s62*dphi6**2)",
                 "g*(m3*l2d + (m3 + m4 + m2p)*l2)*sin(phi2) - tau2 - tau4"
                 " - b2*(dphi2 - dphi1) - b3*(dphi2 - dphi6)"),
        "phi4": ("(m2p*l1u**2 + I2)*ddphi4 - m2p*l1*l1u*(c41*ddphi1 + s41*dphi1**2)"
                 " - m2p*l2*l1u*(c42*ddphi2 + s42*dphi2**2)"
                 " + m2p*l2*l1u*(c54*ddphi5 - s54*dphi5**2)",
                 "-g*m2p*l1u*s4 + tau5 + b2*(dphi5 - dphi4)"),
        "phi5": ("(m3*l2u**2 + I3 + m2p*l2**2)*ddphi5"
                 " - (m3*l1*l2u + m2p*l1*l2)*(c51*ddphi1 + s51*dphi1**2)"
                 " - (m3*l2*l2u + m2p*l2**2)*(c52*ddphi2 + s52*dphi2**2)"
                 " + m2p*l2*l1u*(c54*ddphi4 + s54*dphi4**2)",
                 "-g*(m3*l2u + m2p*l2)*s5 - tau5 - tau6 - b2*(dphi5 - dphi4)"
                 " - b3*(dphi5 - dphi6)"),
        "phi6": ("(m4*l3d**2 + I4)*ddphi6 + m4*l1*l3d*(c61*ddphi1 + s61*dphi1**2)"
                 " + m4*l2*l3d*(c62*ddphi2 + s62*dphi2**2)",
                 "g*m4*l3d*s6 + tau4 + tau6 + b3*(dphi2 - dphi6) + b3*(dphi5 - dphi6)"),
    }
    eqs = [PrintedEquation(f"ERRATA §2 ({c})", "row_equation", f"row {c}", (0, 0),
                           lhs=lhs, expr=rhs, coordinate=c) for c, (lhs, rhs) in rows.items()]
    result = run_audit(n_states=12, rng=5, equations=eqs)
    assert result.discrepancies == (), result.to_text()
    assert sum(c.startswith("ERRATA §2") for c in result.checked) == 5 * 7


# --------------------------------------------------------------------------------------------
# determinism, output, transcription
# --------------------------------------------------------------------------------------------
def test_audit_is_deterministic_for_a_seed():
    a = run_audit(n_states=6, rng=11).to_dict()
    b = run_audit(n_states=6, rng=11).to_dict()
    assert a == b
    assert run_audit(n_states=6, rng=12).to_dict()["errata_items"] == a["errata_items"]


def test_report_output(report: AuditReport):
    data = report.to_dict()
    text = json.dumps(data, allow_nan=False)
    assert json.loads(text)["errata_items"] == list(report.errata_items)
    assert data["n_checked"] == report.n_checked > 250
    out = report.to_text()
    assert "ERRATA items found" in out and "(A.34)" in out and "Extraction readings" in out


def test_transcription_parses_with_the_fixed_symbol_table():
    for e in PRINTED:
        texts = [e.lhs] + [x for row in e.entries for x in row]
        if e.kind not in ("segment_label", "torque_vector"):
            texts.append(e.expr)
        for text in filter(None, texts):
            assert isinstance(parse(text), sp.Expr)
        assert 1 <= e.lines[0] <= e.lines[1] <= 940, e.label
    with pytest.raises(ValueError, match="unknown symbol"):
        parse("m5*l1")


def test_x_readings_are_recorded():
    assert {e.errata_x for e in PRINTED if e.errata_x} == {4, 7, 17}
