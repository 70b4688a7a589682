"""Audit of the paper's printed equations against the machine-derived model."""
