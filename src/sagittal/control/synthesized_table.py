"""The walk controller's table along a synthesized gait (:mod:`sagittal.synthesis`, rolling soles).

A gait from ``sagittal synthesize`` (or the shipped default,
:func:`~sagittal.synthesis.gait_folder.default_gait`) holds a half stride at its collocation
points: (q, q̇, q̈), the torques and each foot's floor force. :func:`synthesized_cycle_table`
tables one whole stride (the second half the left–right mirror of the first) at the control
period, on the controller's model, as the walk's :class:`~sagittal.control.cycle_table.CycleTable`:

* **The motion** is the gait's (its quintic Hermite interpolant, exact at the points) with q̈
  made consistent with the rolling contacts of its stance feet: the collocation enforces their
  position and velocity rows at its points, not J q̈ + J̇ q̇ = 0, and its q̈ implies contact-point
  accelerations of up to 38 m/s² in double support (1.6 m/s² in single support) for the shipped
  gait. The least change in the M-norm that removes them, ::

      q̈_c = q̈ − M⁻¹Jᵀ (J M⁻¹ Jᵀ)⁻¹ (J q̈ + J̇ q̇),

  is what a rigid rolling contact lets the body do; open loop from mid single support it halves
  the drift of the gait's own torques ten times over (0.33° against 2.66° after 50 ms on the
  honest contact plant, ``scripts/rolling_walk_probe.py``).
* **The nominal torques** are the constrained inverse dynamics of (q, q̇, q̈_c) on those contacts
  nearest (least squares in [τ; λ]) to the gait's own torques and forces, so they carry the
  gait's double-support split. On a model of another mass than the gait's body (a controller's
  model 10 % heavier) the gait's torques and forces are taken in proportion to the masses: the
  nearest to the unscaled ones would move the split towards them, where a uniformly heavier
  body carries the same split at its own scale. In single support the rolling stance is
  underactuated by one (12 unknowns for 13 equations) and q̈_c is not exactly reachable: the
  tabled accelerations are then the constrained forward dynamics of these torques, so that
  (q̈, τ) is exact on the contacts everywhere. **On either foot alone** (for a measured configuration that
  differs from the gait's: a late toe off, an early landing) the same with that foot's forces
  those the equations need. Their rates are the table's own inside each configuration; the
  contact events' velocity offsets are zero (the gait lands and lifts its feet softly: no
  impact, no jump in the held torques' effect).

:func:`with_synthesized_start` adds a synthesized start from standing
(:mod:`sagittal.synthesis.start`) to such a table as its planned start, tabled the same way.
"""

from __future__ import annotations

import math

import numpy as np

from sagittal.control.cycle_table import (
    CycleMotion,
    CycleTable,
    NominalTorques,
    PlannedStart,
    StartMotion,
    torque_rates,
)
from sagittal.conventions import Configuration, FloatArray, Phase, Side
from sagittal.model.contact import (
    FootContact,
    constrained_forward_dynamics,
    constraint_drift,
    constraint_jacobian,
)
from sagittal.model.planar import FullModel
from sagittal.synthesis.gait_folder import SynthesizedGait
from sagittal.synthesis.start_folder import StartGait
from sagittal.synthesis.symmetry import TORQUE_MIRROR

__all__ = ["GaitSampler", "consistent_torques", "synthesized_cycle_table", "with_synthesized_start"]


#: Relative singular-value cutoff of the least-squares torques (:func:`consistent_torques`): the
#: heel-strike gait's, on its own feet or either alone, are above 0.12 (400 times of its stride),
#: the start's after standing above 0.11; standing on both feet side by side, at most 1e-5.
RANK_CUTOFF = 1e-3


class GaitSampler:
    """A synthesized gait at any time of its stride, on a model: its stance feet, its torques and
    forces, and the contact-consistent state and torques (module docstring).

    Parameters
    ----------
    model : FullModel
        The controller's model (its dynamics make the torques consistent).
    gait : SynthesizedGait
    """

    def __init__(self, model: FullModel, gait: SynthesizedGait) -> None:
        self.model, self.gait = model, gait
        T, half = gait.period_s, 0.5 * gait.period_s
        # The stride's points as the gait's motion has them: a contact event's time twice, with
        # each side's torques and forces (np.interp reads a time between as its interval's).
        t, tau, forces = gait.time_s, gait.tau, gait.forces
        self._t = np.r_[t, t + half, T]
        self._tau = np.hstack([tau, tau[TORQUE_MIRROR], tau[:, :1]])
        self._forces = np.concatenate([forces, forces[::-1], forces[:, :, :1]], axis=2)
        self.double_support_s = float(gait.metadata["gait"]["double_support_s"])
        # The gait's torques and forces are its body's; a model of another mass (a controller's
        # model 10 % heavier) is given them in proportion, so that its double support keeps the
        # gait's split of the load and its single support the gait's torques, at its own scale.
        made_for = float(gait.metadata.get("model", {}).get("total_mass_kg", model.total_mass_kg))
        self.mass_ratio = model.total_mass_kg / made_for

    def feet(self, t: float) -> list[Side]:
        """The stance feet at time t [s], the leading one (the last to strike) first: the stored
        half stride starts at the right heel strike."""
        x = t % self.gait.period_s
        half = 0.5 * self.gait.period_s
        lead = Side.RIGHT if x < half else Side.LEFT
        return [lead, lead.other] if x % half < self.double_support_s else [lead]

    def gait_torques(self, t: float, feet: list[Side]) -> tuple[FloatArray, FloatArray]:
        """The gait's torques (10,) [N·m] and the ``feet``'s (Fx, Fy) stacked (2 per foot) [N] at t,
        interpolated linearly between its points, in proportion to the model's mass
        (:attr:`mass_ratio`: the model's total mass over the gait's body's)."""
        x = t % self.gait.period_s
        tau = np.array([np.interp(x, self._t, row) for row in self._tau])
        lam = [np.interp(x, self._t, self._forces[s.row, c]) for s in feet for c in (0, 1)]
        return self.mass_ratio * tau, self.mass_ratio * np.array(lam)

    def consistent(self, t: float, feet: list[Side] | None = None,
                   state: tuple[FloatArray, FloatArray, FloatArray] | None = None
                   ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(τ (10,), q, q̇, q̈_c (13,)) at t [s] on the gait's stance feet or on ``feet``, each
        rolling where it stands (module docstring); ``state`` the gait's (q, q̇, q̈) at t when
        the caller has it (default: ``gait.motion(t)``)."""
        q, v, a = self.gait.motion(t) if state is None else state
        stance = self.feet(t)
        tau, lam = self.gait_torques(t, stance)
        return consistent_torques(self.model, q, v, a, stance if feet is None else feet, tau,
                                  lam if feet is None or feet == stance else None)


def consistent_torques(model: FullModel, q: FloatArray, v: FloatArray, a: FloatArray, feet: list[Side],
                       tau: FloatArray, lam: FloatArray | None) -> tuple[FloatArray, FloatArray, FloatArray,
                                                                        FloatArray]:
    """(τ (10,), q, q̇, q̈_c (13,)): a planned (q, q̇, q̈) made exact on the rolling contacts of
    ``feet``, with the torques nearest the planned ``tau`` (10,) and forces ``lam`` (2 per foot;
    None: those the equations need with ``tau``) (module docstring)."""
    contacts = [FootContact.at(model, q, s, "rolling") for s in feet]
    J, drift = constraint_jacobian(model, q, contacts), constraint_drift(model, q, v, contacts)
    M = model.mass_matrix(q)
    MinvJt = np.linalg.solve(M, J.T)
    a_c = a - MinvJt @ np.linalg.solve(J @ MinvJt, J @ a + drift)
    generalized = M @ a_c + model.bias_forces(q, v) + model.friction(v)
    D = model.torque_distribution(q)
    if lam is None:  # another foot set than the plan's: its forces are what the equations need
        lam = np.linalg.lstsq(J.T, generalized - D @ tau, rcond=None)[0]
    A = np.hstack([D, J.T])
    y0 = np.r_[tau, lam]
    # Standing with the feet side by side, both contact points are one: the floor's forces there
    # have no moment about it beyond their own, and [D, Jᵀ] is rank deficient by one up to the
    # plan's round-off asymmetry (relative singular value ≤ 1e-5 there). That direction is unreachable,
    # as single support's underactuated one: dropped (relative cutoff RANK_CUTOFF), not answered
    # with torques of 10⁵ N·m; the accelerations below make the triple exact.
    tau_c = (y0 + np.linalg.lstsq(A, generalized - A @ y0, rcond=RANK_CUTOFF)[0])[:model.nu]
    # In single support the rolling stance is underactuated by one: no torques give q̈_c
    # exactly, and the triple is made exact by the accelerations these torques give.
    return tau_c, q, v, constrained_forward_dynamics(model, q, v, tau_c, contacts).acceleration


def synthesized_cycle_table(model: FullModel, gait: SynthesizedGait, dt: float) -> CycleTable:
    """One stride of ``gait`` at the control period ``dt`` [s] on ``model`` (the controller's),
    with its nominal torques (module docstring).

    The stride is sampled at ``round(T / dt)`` equal steps of its period T (within a step of dt).
    """
    sampler = GaitSampler(model, gait)
    T = gait.period_s
    samples = round(T / dt)
    times = np.arange(samples) * (T / samples)
    states = [gait.motion(float(t)) for t in times]  # once for all three tables
    columns = [sampler.consistent(float(t), state=x) for t, x in zip(times, states, strict=True)]
    phase, leading = [], []
    for t in times:
        feet = sampler.feet(float(t))
        phase.append(Phase.DOUBLE_SUPPORT.value if len(feet) == 2 else Phase.single(feet[0]).value)
        leading.append(feet[0].value)
    q, v, a = (np.column_stack([c[i] for c in columns]) for i in (1, 2, 3))
    motion = CycleMotion(q, v, a, tuple(phase), tuple(leading), period_s=T, stride_m=gait.stride_length_m)
    tau = np.column_stack([c[0] for c in columns])
    single = {Configuration.single(side).value:
              np.column_stack([sampler.consistent(float(t), [side], x)[0]
                               for t, x in zip(times, states, strict=True)])
              for side in (Side.RIGHT, Side.LEFT)}
    configurations = [motion.configuration(j) for j in range(samples)]
    rates = {key: torque_rates(x, configurations, T / samples)
             for key, x in (("nominal", tau), *single.items())}
    return CycleTable(motion, NominalTorques(tau, single, rates, np.zeros((model.nq, samples)), {}))


def with_synthesized_start(model: FullModel, table: CycleTable, start: StartGait, hold_s: float = 0.0
                           ) -> tuple[CycleTable, FloatArray]:
    """The table with a synthesized start from standing (:mod:`sagittal.synthesis.start`) on
    ``model`` (the controller's), and the standing state q (13,) on the gait's footprints.

    The start joins the table's gait at its right heel strike k T, the first one at least the
    start's duration D plus ``hold_s`` after the gait clock's 0. It begins with ``hold_s`` [s] of
    its standing state held (at rest, its first torques and forces: the pads weigh the body then,
    :mod:`~sagittal.control.mass_calibration`), then the start from k T − D, moved forward
    so that its right foot lands on the cycle's footprint there. It is tabled on samples the
    cycle's spacing apart from its standing (rest, exactly) to its last before the strike: its
    (q, q̇) and q̈ made exact on the contacts as planned, with the torques nearest the start's
    own and its planned forces (:func:`consistent_torques`), and its phases; and on either foot
    alone (:attr:`~sagittal.control.cycle_table.PlannedStart.single`), the forces those the
    equations need.
    """
    cycle = table.motion
    T, step = cycle.period_s, cycle.period_s / cycle.samples
    duration = start.duration_s
    hold = math.ceil(hold_s / step - 1e-9)  # samples held before the start's t = 0
    join = math.ceil((duration + hold * step) / T - 1e-9) * T
    begin = join - duration
    # The gait's right foot rolls on x₀ = 0 from t = 0, on k strides at k T; the start's lands a
    # half stride ahead of its left footprint.
    shift = cycle.stride_m * round(join / T) - (start.footprint_m + 0.5 * cycle.stride_m)
    # The start's clock (the hold's times < 0 read its standing state), last before the strike.
    times = np.arange(-hold, math.ceil(duration / step - 1e-9)) * step
    clock = np.maximum(times, 0.0)
    q, v, a = start.motion(clock)
    columns, phase, leading = [], [], []
    for j, t in enumerate(clock):
        feet = start.feet(float(t))
        tau, lam = start.torques_and_forces(float(t), feet)
        columns.append(consistent_torques(model, q[:, j], v[:, j], a[:, j], feet, tau, lam))
        phase.append(Phase.DOUBLE_SUPPORT.value if len(feet) == 2 else Phase.single(feet[0]).value)
        leading.append(feet[0].value)
    q_s, v_s, a_s = (np.column_stack([c[i] for c in columns]) for i in (1, 2, 3))
    # On either foot alone (a foot that lifts or lands off the plan): the forces the equations need.
    single = {Configuration.single(side).value:
              np.column_stack([consistent_torques(model, q_s[:, j], v_s[:, j], a_s[:, j], [side], c[0],
                                                  None)[0] for j, c in enumerate(columns)])
              for side in (Side.RIGHT, Side.LEFT)}
    q_s[0] += shift
    motion = StartMotion.of(begin + times, q_s, v_s, a_s, cycle.desired)
    torques = np.column_stack([c[0] for c in columns])
    planned = PlannedStart(motion, torques, tuple(phase), tuple(leading), single)
    return CycleTable(cycle, table.torques, planned), q_s[:, 0].copy()
