"""Analysis: figures and series for the paper's figures (no model changes; plots never shown)."""
