"""Gain-scheduled tracking control (paper §2.2.4, eqs. 20–28).

* :mod:`~sagittal.control.error_dynamics` — the exact linearised error dynamics A, b and the
  tensor b_d (eqs. 20–24), whole system and per leg, along a nominal trajectory;
* :mod:`~sagittal.control.gain_design` — integral augmentation (eq. 25) and LQR gains;
* :mod:`~sagittal.control.schedule` — the gain schedule on the nominal joint angles (eqs. 26–27),
  single- and double-support schedules, and the frozen-time rate bound (eq. 28);
* :mod:`~sagittal.control.tracking` — the channels of Fig. 13 and the baselines' torque laws;
* :mod:`~sagittal.control.cycle_table`, :mod:`~sagittal.control.walk_table` — the walk
  controller's table of the desired motion and nominal torques, and how it is built;
* :mod:`~sagittal.control.walk_controller` — the scheme over the whole gait, and the baselines.
"""
