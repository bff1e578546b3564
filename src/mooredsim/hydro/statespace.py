"""Low-order state-space realisations of the retardation functions.

Each non-zero coupling K_ij(t) is realised as ``ż = A z + B u``, ``μ = C z + D u`` with
``u = ẋ_i`` (velocity of the radiating dof) and ``μ = ∫ K_ij ẋ_i`` (memory force of the
influenced dof), D = 0 (K is the impulse response of a strictly proper system), in three
steps:

1. **Poles** by the Hankel singular-value decomposition of the sampled impulse response
   (Kung 1978, "A new identification and model reduction algorithm via singular value
   decompositions", Proc. 12th Asilomar Conf.; as used for ship radiation by Kristiansen,
   Hjulstad & Egeland 2005, *Modeling, Identification and Control* 26(4), and in WEC-Sim's
   ``ssCalc``): ``K(kΔ) = C Ad^k B`` gives ``Ad``, the continuous matrix is
   ``A = log(Ad)/Δ``.  An eigenvalue in the right half-plane is reflected into the left
   one (λ → −|Re λ| + i Im λ, "pole flipping", Gustavsen & Semlyen 1999, IEEE Trans. Power
   Delivery 14(3) 1052–1061), so every order gives a stable candidate.
2. **Residues** (the output vector C, in which the impulse response ``C e^{At} B`` is
   linear) by least squares against K(t) over the memory.  Kung's balanced C is not the
   least-squares one; the refit is what brings the low orders to R² ≥ 0.99.
3. **Passivity** of the diagonal couplings, ``Re Ĥ(iω) ≥ 0`` with
   ``Ĥ(iω) = C (iωI − A)⁻¹ B`` the fitted counterpart of ``B(ω) + iω(A(ω) − A∞)``
   (a radiating body only absorbs energy: B_ii ≥ 0), is enforced by constraining the
   same least squares with ``Re[(iω_k I − A)⁻¹ B]·C ≥ 0`` on a dense frequency grid
   (including ω = 0): the residue-perturbation idea of Gustavsen & Semlyen 2001, "Enforcing
   passivity for admittance matrices approximated by rational functions", IEEE Trans.
   Power Systems 16(1) 97–104, which for a scalar response is exact (the constraint is
   linear in the residues).  Solved as a least-squares problem with linear inequality
   constraints (LSI → LDP → NNLS, Lawson & Hanson 1974, *Solving Least Squares Problems*,
   ch. 23): deterministic, no tuning parameter.

The order grows from 2 to ``max_order``; the lowest order reaching ``R² ≥ r2_min`` is kept
(else the best).  Quality reported per coupling: ``R² = 1 − Σ(K − K̂)² / Σ(K − K̄)²`` over
the memory; stability (max Re λ(A) < 0); passivity checked in
:mod:`mooredsim.hydro.checks` with the tolerance :data:`PASSIVITY_TOLERANCE`.
"""

from __future__ import annotations

import numpy as np

#: fraction of max B_ii(ω) by which Re Ĥ(iω) may dip below zero (fit noise where B ≈ 0)
PASSIVITY_TOLERANCE = 0.01


def _hankel_poles(K: np.ndarray, dt: float, order: int, n_hankel: int):
    """Continuous state matrix A (real, order × order) and input vector B of Kung's
    realisation of order ``order``; right-half-plane eigenvalues reflected.  None if Ad is singular."""
    H = np.empty((n_hankel, n_hankel))
    for i in range(n_hankel):
        H[i] = K[i:i + n_hankel]
    U, s, Vt = np.linalg.svd(H)
    sq = np.sqrt(s[:order])
    O = U[:, :order] * sq
    G = sq[:, None] * Vt[:order]
    Bd = G[:, 0]
    Ad = np.linalg.lstsq(O[:-1], O[1:], rcond=None)[0]
    lam, V = np.linalg.eig(Ad)
    if np.any(np.abs(lam) < 1e-12):
        return None
    mu = np.log(lam.astype(complex)) / dt
    mu = np.where(mu.real >= 0, -np.abs(mu.real) - 1e-9 / dt + 1j * mu.imag, mu)
    A = V @ np.diag(mu) @ np.linalg.inv(V)
    if np.max(np.abs(A.imag)) > 1e-6 * max(np.max(np.abs(A.real)), 1e-30):
        return None
    return A.real, Bd.real


def impulse_response(A, B, C, t):
    """``C e^{At} B`` at times ``t`` (s)."""
    lam, V = np.linalg.eig(A)
    Vi = np.linalg.solve(V, B.astype(complex))
    cv = C.astype(complex) @ V
    return np.real(np.exp(np.outer(t, lam)) @ (cv * Vi))


def _state_responses(A, B, t):
    """(n_t, n) matrix of the state impulse responses ``e^{At} B`` (real): K̂(t) = Φ(t) C."""
    lam, V = np.linalg.eig(A)
    Vi = np.linalg.solve(V, B.astype(complex))
    return np.real((np.exp(np.outer(t, lam)) * Vi[None, :]) @ V.T)


def _real_frequency_rows(A, B, omega):
    """(n_ω, n) rows r with Re Ĥ(iω) = r·C (real)."""
    n = A.shape[0]
    out = np.empty((len(omega), n))
    for k, w in enumerate(omega):
        out[k] = np.linalg.solve(1j * w * np.eye(n) - A, B).real
    return out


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


def passivity_grid(omega_max: float, n: int = 400) -> np.ndarray:
    """Frequencies (rad/s) at which passivity is enforced: 0 and a geometric grid from
    1e-3 ω_max to 4 ω_max (the fitted response's poles all lie inside it)."""
    return np.concatenate([[0.0], np.geomspace(1e-3 * omega_max, 4.0 * omega_max, n - 1)])


def pole_frequencies(A) -> np.ndarray:
    """Frequencies (rad/s, ≥ 0) around each lightly damped pole λ of A: |Im λ| + k |Re λ|,
    k = −2…2 — where Re Ĥ(iω) varies fastest, so passivity is enforced and checked there too."""
    lam = np.linalg.eigvals(A)
    lam = lam[np.abs(lam.imag) > 0]
    if not len(lam):
        return np.zeros(0)
    w = np.abs(lam.imag)[:, None] + np.array([-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0])[None, :] * np.abs(lam.real)[:, None]
    return np.unique(w[w >= 0])


def fit_coupling(t, K, *, max_order: int = 10, r2_min: float = 0.95, passive: bool = False,
                 omega_max: float | None = None):
    """Fit one K(t) (sampled at uniform ``t`` from 0).  Returns a dict with A, B, C, D, order, r2, stable.

    ``passive``: constrain ``Re Ĥ(iω) ≥ 0`` on :func:`passivity_grid` (``omega_max``, rad/s,
    the database's highest frequency; default π/Δt) — for diagonal couplings.  The
    lowest order reaching ``r2_min`` is returned; if none does, the fit of highest R²
    (``r2 < r2_min`` tells the caller).  Every returned fit is stable.
    """
    t = np.asarray(t, float)
    K = np.asarray(K, float)
    dt = t[1] - t[0]
    n_hankel = min((len(K) + 1) // 2, 150)
    scale = float(np.max(np.abs(K)))
    if not scale > 0:
        raise ValueError("fit_coupling: K(t) is identically zero")
    k = K / scale
    wgrid = passivity_grid(omega_max if omega_max else np.pi / dt) if passive else None
    best = None
    for order in range(2, max_order + 1):
        poles = _hankel_poles(k, dt, order, n_hankel)
        if poles is None:
            continue
        A, B = poles
        if passive:
            wc = np.concatenate([wgrid, pole_frequencies(A)])
        Phi = _state_responses(A, B, t)
        norms = np.linalg.norm(Phi, axis=0)
        if np.any(norms <= 0):
            continue
        try:
            if passive:
                G = _real_frequency_rows(A, B, wc) / norms[None, :]
                y = least_squares_inequality(Phi / norms[None, :], k, G, np.zeros(len(wc)))
            else:
                y = np.linalg.lstsq(Phi / norms[None, :], k, rcond=None)[0]
        except (ValueError, np.linalg.LinAlgError):
            continue
        C = y / norms * scale
        Kfit = Phi @ C
        r2 = r_squared(K, Kfit)
        stable = bool(np.max(np.linalg.eigvals(A).real) < 0)
        cand = dict(A=A, B=B, C=C, D=0.0, order=order, r2=r2, stable=stable)
        if stable and (best is None or r2 > best["r2"]):
            best = cand
        if stable and r2 >= r2_min:
            return cand
    if best is None:
        raise RuntimeError("no state-space realisation could be formed (singular Hankel matrix)")
    return best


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
