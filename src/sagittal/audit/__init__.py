"""Audit of the paper's printed equations against the machine-derived model.

:func:`run_audit` compares every equation transcribed in :mod:`sagittal.audit.printed`
(Kljuno & Williams 2010, eqs. 6–12, 14, 15, 17 and Appendix A) with the derived model and
attributes each discrepancy to an item of the paper's ERRATA.
"""

from sagittal.audit.audit import AuditReport, Discrepancy, run_audit

__all__ = ["AuditReport", "Discrepancy", "run_audit"]
