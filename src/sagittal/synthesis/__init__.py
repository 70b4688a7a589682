"""Trajectory optimisation of gaits on the full model (CasADi, IPOPT): `sagittal synthesize`."""
