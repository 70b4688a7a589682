"""Inverse plant of the biped (paper §2.2.2, eq. 13)."""
