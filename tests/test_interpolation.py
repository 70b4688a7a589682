"""The shared quintic Hermite."""

from __future__ import annotations

import numpy as np

from sagittal.interpolation import quintic_hermite


def test_quintic_hermite_meets_its_ends_and_reproduces_a_quintic() -> None:
    rng = np.random.default_rng(0)
    c = rng.normal(size=(6, 3))  # three quintics Σ c_k τᵏ
    k = np.arange(6)

    def curve(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        powers = t ** k
        return (powers @ c, (k[1:] * t ** k[:5]) @ c[1:],
                (k[2:] * (k[2:] - 1) * t ** k[:4]) @ c[2:])

    boundary = np.vstack([*curve(0.0), *curve(1.0)])
    for t in (0.0, 0.3, 0.75, 1.0):
        for got, want in zip(quintic_hermite(boundary, t), curve(t), strict=True):
            np.testing.assert_allclose(got, want, atol=1e-12)
    # One curve over many τ: τ's shape.
    p, dp, ddp = quintic_hermite(boundary[:, 0], np.linspace(0.0, 1.0, 7))
    assert p.shape == dp.shape == ddp.shape == (7,)
    np.testing.assert_allclose(p[-1], curve(1.0)[0][0], atol=1e-12)
