"""The closed-loop walk: the compiled plant, the walk's events and its loop.

* :mod:`sagittal.sim.compiled_contact` — numba contact-constrained forward dynamics of the full
  model (flight, flat or rolling feet, single or double support), held equal to
  :func:`sagittal.model.contact.constrained_forward_dynamics`;
* :mod:`sagittal.sim.integrator` — the fixed-step compiled integrator of that plant, a compiled
  multi-step loop and the unilateral-contact checks;
* :mod:`sagittal.sim.sensor`, :mod:`sagittal.sim.support_switch`, :mod:`sagittal.sim.walk_events`,
  :mod:`sagittal.sim.walk_recorder` — the measurement, the support switch, the events (each a
  guard and a reset) and the record;
* :mod:`sagittal.sim.walk` — the loop; :mod:`sagittal.sim.walk_setup` — ``sagittal walk``'s
  configuration and wiring.
"""
