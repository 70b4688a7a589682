"""Generated CasADi modules (committed; see sagittal.synthesis.casadi_codegen)."""
