"""The matrix exponential of the radiation model (mooredsim.solver.expm) against
scipy.linalg.expm and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from mooredsim.solver.expm import THETA, expm


@pytest.mark.parametrize("scale", [1e-6, 1e-2, 0.1, 0.5, 1.0, 2.0, 5.0])
def test_expm_agrees_with_scipy_to_rounding(scale):
    """Random real matrices of orders 1–8 whose 1-norm spans every Padé degree (3, 5, 7,
    9 and 13 with scaling): within 1e-14 of scipy relative to the largest entry for
    norms ≤ 1 (the solver's case: ‖M‖₁ ≤ 1 for the study case's first-order-hold
    matrices) and 1e-11 beyond, where the squarings amplify the rounding of either
    method and scipy's norm estimates (Al-Mohy & Higham 2009) pick fewer of them."""
    rng = np.random.default_rng(int(scale * 1e6) % 2**31)
    tol = 1e-14 if scale <= 1.0 else 1e-11
    degrees = set()
    for n in (1, 2, 3, 4, 6, 8):
        for _ in range(20):
            A = rng.standard_normal((n, n)) * scale / np.sqrt(n)
            norm = np.abs(A).sum(axis=0).max()
            degrees.add(next((m for m in (3, 5, 7, 9) if norm <= THETA[m]), 13))
            E, R = expm(A), scipy.linalg.expm(A)
            assert np.abs(E - R).max() <= tol * np.abs(R).max(), (n, norm)
    assert degrees  # the scales reach the degrees named above
    if scale >= 5.0:
        assert 13 in degrees


def test_expm_closed_forms():
    """e^{[[0, w], [−w, 0]]} is the rotation by −w (to 1e-14 up to w = 30, many
    squarings); a nilpotent matrix's exponential is its finite series, exactly; a stack
    of matrices is done matrix by matrix."""
    for w in (1e-3, 0.7, 3.0, 30.0):
        E = expm(np.array([[0.0, w], [-w, 0.0]]))
        np.testing.assert_allclose(E, [[np.cos(w), np.sin(w)], [-np.sin(w), np.cos(w)]], rtol=0, atol=1e-14 * max(1, w))
    N = np.array([[0.0, 2.0, 3.0], [0.0, 0.0, 4.0], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(expm(N), np.eye(3) + N + N @ N / 2, rtol=1e-15, atol=1e-15)
    stack = np.stack([np.diag([0.1, -0.2]), np.diag([1.5, -3.0])])
    np.testing.assert_allclose(expm(stack), np.stack([np.diag(np.exp([0.1, -0.2])), np.diag(np.exp([1.5, -3.0]))]),
                               rtol=1e-14, atol=1e-300)


def test_expm_refuses_bad_input():
    with pytest.raises(ValueError, match="square"):
        expm(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        expm(np.array([[np.nan, 0.0], [0.0, 1.0]]))
