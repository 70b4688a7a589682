"""Quintic Hermite interpolation, shared by the desired motions and the controller's tables.

Between two samples the quintic p(τ) = Σ_k c_k τᵏ, τ ∈ [0, 1], that takes (p, p′, p″) at
τ = 0 and at τ = 1: the interpolant of a motion tabled with its velocity and acceleration, exact
to O(Δ⁶) where the motion is smooth. :mod:`sagittal.inverse` builds desired motions with it and
:mod:`sagittal.control` reads its tables with it; neither layer imports the other, so it lives
here.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FloatArray

__all__ = ["QUINTIC_HERMITE", "quintic_hermite"]

#: c = QUINTIC_HERMITE @ (p(0), p′(0), p″(0), p(1), p′(1), p″(1)): the coefficients of Σ c_k τᵏ.
QUINTIC_HERMITE = np.linalg.inv(np.array([[1, 0, 0, 0, 0, 0],
                                          [0, 1, 0, 0, 0, 0],
                                          [0, 0, 2, 0, 0, 0],
                                          [1, 1, 1, 1, 1, 1],
                                          [0, 1, 2, 3, 4, 5],
                                          [0, 0, 2, 6, 12, 20]], dtype=float))


def quintic_hermite(boundary: npt.ArrayLike, tau: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """p(τ), p′(τ), p″(τ) of the quintic Hermite (derivatives in τ).

    Parameters
    ----------
    boundary : array, shape (6,) or (6, n)
        (p, p′, p″) at τ = 0, then at τ = 1 (of n curves at once).
    tau : array_like
        Where, in [0, 1].

    Returns
    -------
    p, dp, ddp : ndarray, shape tau.shape (+ (n,))
    """
    c = QUINTIC_HERMITE @ np.asarray(boundary, dtype=float)
    powers = np.asarray(tau, dtype=float)[..., None] ** np.arange(6)
    k = np.arange(6).reshape((6,) + (1,) * (c.ndim - 1))
    return powers @ c, powers[..., :5] @ (k[1:] * c[1:]), powers[..., :4] @ (k[2:] * (k[2:] - 1) * c[2:])
