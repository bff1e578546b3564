"""State-space helpers of the radiation realisation.

The realisation itself is fitted in the frequency domain by
:mod:`mooredsim.hydro.vectorfit`; this module holds what it and the checks share:
the response of a realisation ``ż = A z + B u``, ``μ = C z + D u`` in time
(:func:`impulse_response`) and frequency (:func:`frequency_response`), R² of an
impulse response against K(t), the least-squares problem with linear inequality
constraints used by the passivity enforcement (Lawson & Hanson 1974,
*Solving Least Squares Problems*, ch. 23: LSI → LDP → NNLS, deterministic), and the
list of non-zero couplings of a kernel.
"""

from __future__ import annotations

import numpy as np


def impulse_response(A, B, C, t):
    """``C e^{At} B`` at times ``t`` (s)."""
    lam, V = np.linalg.eig(A)
    Vi = np.linalg.solve(V, B.astype(complex))
    cv = C.astype(complex) @ V
    return np.real(np.exp(np.outer(t, lam)) @ (cv * Vi))


def frequency_response(A, B, C, D, omega):
    """``C (iωI − A)⁻¹ B + D`` at ``omega`` (rad/s)."""
    n = A.shape[0]
    out = np.empty(len(omega), dtype=complex)
    for k, w in enumerate(omega):
        out[k] = C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D
    return out


def r_squared(K, Kfit) -> float:
    ss = np.sum((K - np.mean(K)) ** 2)
    return float(1 - np.sum((K - Kfit) ** 2) / ss) if ss > 0 else float("nan")


def least_squares_inequality(E, f, G, h):
    """``argmin ‖E x − f‖₂`` subject to ``G x ≥ h`` (E of full column rank).

    Lawson & Hanson (1974), *Solving Least Squares Problems*, ch. 23: the problem is
    reduced to least distance programming and solved by non-negative least squares
    (``scipy.optimize.nnls``).  Raises ``ValueError`` when the constraints are infeasible.
    """
    from scipy.optimize import nnls

    U, s, Vt = np.linalg.svd(E, full_matrices=False)
    if s[-1] <= 1e-14 * s[0]:
        raise ValueError("least_squares_inequality: E is rank deficient")
    x_ls = Vt.T @ ((U.T @ f) / s)
    if np.all(G @ x_ls >= h):
        return x_ls
    # x = V S⁻¹ (z + Uᵀ f): minimise ‖z‖ subject to Gt z ≥ ht
    Gt = (G @ Vt.T) / s[None, :]
    ht = h - G @ x_ls
    m, n = Gt.shape
    Mat = np.vstack([Gt.T, ht[None, :]])
    rhs = np.zeros(n + 1)
    rhs[-1] = 1.0
    u, _ = nnls(Mat, rhs, maxiter=50 * (m + n + 1))
    r = Mat @ u - rhs
    if np.linalg.norm(r) <= 1e-12:
        raise ValueError("least_squares_inequality: the constraints are infeasible")
    z = -r[:n] / r[n]
    return x_ls + Vt.T @ (z / s)


def symmetric_couplings(K: np.ndarray, dofs, *, rel_tol: float = 1e-3):
    """The (i, j) couplings with i ≤ j whose K is non-zero (max|K_ij| > rel_tol √(max|K_ii| max|K_jj|))."""
    out = []
    n = len(dofs)
    peak = np.max(np.abs(K), axis=0)
    for i in range(n):
        for j in range(i, n):
            ref = np.sqrt(peak[i, i] * peak[j, j])
            if ref > 0 and peak[i, j] > rel_tol * ref:
                out.append((i, j))
    return out
