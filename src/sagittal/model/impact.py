"""Impulsive events of the full model on the ground: plastic impacts and pushes.

An impulsive event changes the velocity in an instant with the stance feet held::

    M Δq̇ − Jᵀ Λ = p,        J Δq̇ = c,

with p the generalized impulse applied [N·s, N·m·s] and c the contacts' velocity change. A push is
p = J_hipᵀ P, c = 0; a perfectly plastic impact p = 0, c = −J q̇⁻ (every active contact stops).
The system is solved by least squares: a closed chain with straight knees makes the KKT matrix
singular, and the velocity jump is still unique (the impulses Λ are not; least-norm).
"""

from __future__ import annotations

import numpy as np

from sagittal.conventions import FloatArray, FullCoordinate
from sagittal.model.contact import FootContact, constraint_jacobian
from sagittal.model.planar import FullModel

__all__ = ["hip_push_jump", "impulsive_event", "plastic_impact", "plastic_impact_impulses", "velocity_jump"]


def impulsive_event(model: FullModel, q: FloatArray, contacts: list[FootContact],
                    generalized_impulse: FloatArray, contact_velocity_change: FloatArray | None = None
                    ) -> tuple[FloatArray, FloatArray]:
    """(Δq̇ (13,), Λ (rows,)) of an impulsive event (module docstring).

    Parameters
    ----------
    model : FullModel
    q : ndarray, shape (13,)
    contacts : list of FootContact
        The contacts held through the event (may be empty).
    generalized_impulse : ndarray, shape (13,)
        p [N·s, N·m·s].
    contact_velocity_change : ndarray, shape (rows,), optional
        c; default zero.

    Returns
    -------
    jump : ndarray, shape (13,)
        Δq̇.
    impulses : ndarray, shape (rows,)
        The contacts' impulses Λ [N·s, N·m·s], stacked in ``contacts``' order (least-norm where
        the closed chain leaves them not unique).
    """
    M = model.mass_matrix(q)
    J = constraint_jacobian(model, q, contacts) if contacts else np.zeros((0, model.nq))
    m = J.shape[0]
    kkt = np.block([[M, -J.T], [J, np.zeros((m, m))]])
    c = np.zeros(m) if contact_velocity_change is None else np.asarray(contact_velocity_change, dtype=float)
    rhs = np.concatenate([np.asarray(generalized_impulse, dtype=float), c])
    solution = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    return np.asarray(solution[:model.nq]), np.asarray(solution[model.nq:])


def velocity_jump(model: FullModel, q: FloatArray, contacts: list[FootContact],
                  generalized_impulse: FloatArray, contact_velocity_change: FloatArray | None = None
                  ) -> FloatArray:
    """Δq̇ (13,) of :func:`impulsive_event`."""
    return impulsive_event(model, q, contacts, generalized_impulse, contact_velocity_change)[0]


def plastic_impact_impulses(model: FullModel, q: FloatArray, v: FloatArray, contacts: list[FootContact]
                            ) -> tuple[FloatArray, FloatArray]:
    """(q̇⁺ (13,), the contacts' impulses Λ (rows,) [N·s, N·m·s]) of a perfectly plastic impact
    with every contact in ``contacts``: J q̇⁺ = 0."""
    J = constraint_jacobian(model, q, contacts)
    jump, impulses = impulsive_event(model, q, contacts, np.zeros(model.nq), -(J @ v))
    return v + jump, impulses


def plastic_impact(model: FullModel, q: FloatArray, v: FloatArray, contacts: list[FootContact]) -> FloatArray:
    """q̇⁺ (13,) of :func:`plastic_impact_impulses`' impact."""
    return plastic_impact_impulses(model, q, v, contacts)[0]


def hip_push_jump(model: FullModel, q: FloatArray, contacts: list[FootContact],
                  impulse: tuple[float, float]) -> FloatArray:
    """Δq̇ (13,) of an impulse (x, y) [N·s] at the hip with the stance held."""
    p = np.zeros(model.nq)
    p[FullCoordinate.HIP_X], p[FullCoordinate.HIP_Y] = impulse  # the hip point's Jacobian is unit
    return velocity_jump(model, q, contacts, p)
