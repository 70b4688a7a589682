"""Reference motions: the mass-spring inverted pendulum (eq. 1) and what follows from it (§2.2.2)."""
