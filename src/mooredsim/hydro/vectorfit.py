"""Passive rational realisation of the radiation impedance, fitted in the frequency domain.

The memory force of the Cummins equation is ``μ_i = Σ_j ∫ K_ij(t − τ) ẋ_j(τ) dτ``; its
transfer function (e^{-iωt} convention, velocity in, force out) is the radiation
impedance without its inertial part,

    H_ij(iω) = B_ij(ω) + iω (A_ij(ω) − A∞_ij)        (Ogilvie 1964),

so a realisation whose ``H`` matches the database reproduces A(ω) and B(ω) in every
coupling.  Each coupling ``i ≤ j`` is fitted as a strictly proper rational function

    Ĥ_ij(s) = Σ_m r_m / (s − p_m)

of the Laplace variable: ``K̂(s) = ∫ K e^{−st} dt`` at ``s = iω`` is exactly
``B + iω(A − A∞)`` (Perez & Fossen 2008), so ``C (sI − A)⁻¹ B`` of the stored
realisation is ``Ĥ``.  Three steps:

1. **Vector fitting** (Gustavsen & Semlyen 1999, "Rational approximation of frequency
   domain responses by vector fitting", IEEE Trans. Power Delivery 14(3) 1052–1061):
   starting poles spread over the band, pole relocation by the linearised σ-function
   iteration, unstable poles flipped to the left half-plane, residues by weighted least
   squares constrained to ``Ĥ(0) = 0`` (B(0) = 0, no static memory force: a residual
   ``Ĥ_13(0)`` turns a heave decay into a steady surge drift of a free ship).  The weights make the least-squares error the error that matters (next point).
2. **Order by an error criterion.**  For coupling (i, j), at each fitted frequency,

       e_Z(ω) = ω |Ĥ_ij − H_ij| / √(Z^e_i(ω) Z^e_j(ω)),   Z^e_i = 1 / |[Z⁻¹]_ii|,
       Z(ω) = −ω² (M + A(ω)) − iω B(ω) + C          (total 6×6 impedance, free floating),

   is the error of the realisation relative to the total impedance: an error δZ changes
   the response G = Z⁻¹ by δG_kk / G_kk = −Σ G_ka δZ_ab G_bk / G_kk, bounded by
   |δZ_ab| / √(Z^e_a Z^e_b) for |G_ab|² ≤ |G_aa G_bb|.  Z^e_i is the impedance of dof i
   with the other dofs free (for roll the coupled sway–roll–yaw system), smallest near
   its natural frequency, where the RAO is most sensitive; and

       e_B(ω) = |Re Ĥ_ij − B_ij| / √(max B_ii · max B_jj)

   the damping error on the scale of the coupling's own damping (which matters where B is
   small, roll).  The number of pole pairs grows until ``max e_Z ≤ impedance_error_max``
   and ``max e_B ≤ damping_error_max`` over the fitted band, up to ``max_order`` states.
3. **Passivity of the 6×6 system**, ``Re Ĥ(iω)`` (its symmetric part, the realised
   damping matrix) positive semidefinite at every ω ≥ 0: a radiating body only absorbs
   energy.  ``Re Ĥ(iω)`` is linear in the residues whatever the poles, so the violation
   is removed by perturbing the residues (Gustavsen 2008, "Fast passivity enforcement for
   pole-residue models by perturbation of residue matrix eigenvalues", IEEE Trans. Power
   Delivery 23(4) 2278–2285, in its constrained least-squares form): at each frequency
   where the smallest eigenvalue λ of ``S Re Ĥ S`` (``S = diag(1/√max B_ii)``, the dofs
   made comparable) is below ``margin``, with eigenvector v, the linear constraint
   ``vᵀ S Re Ĥ(iω) S v ≥ margin`` (``margin`` falling as (ω_max/ω)² above the highest
   fitted frequency ω_max, as Re Ĥ does) is added to the weighted least-squares problem of all
   residues (solved by :func:`mooredsim.hydro.statespace.least_squares_inequality`), and
   the check is repeated on a dense grid (0, a geometric grid 10⁻⁴…10³ ω_max, and the
   frequencies around every pole) until no violation remains.

The result is stored per coupling in the state-space form of the database
(``ss_A, ss_B, ss_C``): a real 2×2 block ``[[σ, ω], [−ω, σ]]`` with input ``(2, 0)``
and output ``(Re r, Im r)`` per complex pair ``p = σ + iω``, a 1×1 block per real pole.
"""

from __future__ import annotations

import numpy as np

#: margin of the enforced smallest scaled eigenvalue of Re Ĥ (keeps the check's 0 clear of round-off)
PASSIVITY_MARGIN = 1.0e-6
#: weight of the kernel-transform points beyond the database range, relative to the damping weight
TAIL_WEIGHT = 0.3
#: weight of the database frequencies above the judged band, relative to the damping weight
ABOVE_WEIGHT = 0.03


# ---------------------------------------------------------------------------------
# pole-residue algebra
# ---------------------------------------------------------------------------------

def _split(poles):
    """Poles as (complex poles with Im > 0, real poles)."""
    poles = np.asarray(poles, complex)
    cplx = poles[poles.imag > 1e-12 * np.maximum(np.abs(poles), 1e-300)]
    real = poles[np.abs(poles.imag) <= 1e-12 * np.maximum(np.abs(poles), 1e-300)].real
    return cplx, real


def basis(s, poles):
    """(n_s, n_par) complex basis of a real-valued strictly proper rational function with
    ``poles`` (complex ones listed once, Im > 0, their conjugates implied): per pair
    ``1/(s−p) + 1/(s−p̄)`` and ``i/(s−p) − i/(s−p̄)`` (coefficients Re r, Im r), per real
    pole ``1/(s−p)``."""
    cplx, real = _split(poles)
    s = np.asarray(s, complex)[:, None]
    cols = []
    if len(cplx):
        a = 1.0 / (s - cplx[None, :])
        b = 1.0 / (s - np.conj(cplx)[None, :])
        cols += [a + b, 1j * a - 1j * b]
    out = np.concatenate(cols, axis=1) if cols else np.zeros((s.shape[0], 0), complex)
    if len(cplx):
        # interleave: (pair0 re, pair0 im, pair1 re, ...)
        n = len(cplx)
        out = out[:, np.ravel(np.column_stack([np.arange(n), n + np.arange(n)]))]
    if len(real):
        out = np.concatenate([out, 1.0 / (s - real[None, :])], axis=1)
    return out


def _sigma_matrix(poles):
    """Real (A, b) whose eigenvalues are ``poles`` (pairs as 2×2 blocks), b such that
    ``c̃ᵀ(sI − A)⁻¹ b`` equals ``basis(s, poles) @ c̃``."""
    cplx, real = _split(poles)
    n = 2 * len(cplx) + len(real)
    A = np.zeros((n, n))
    b = np.zeros(n)
    k = 0
    for p in cplx:
        A[k:k + 2, k:k + 2] = [[p.real, p.imag], [-p.imag, p.real]]
        b[k] = 2.0
        k += 2
    for p in real:
        A[k, k] = p
        b[k] = 1.0
        k += 1
    return A, b


def to_state_space(poles, coef):
    """(A, B, C) of ``Σ r/(s − p)`` in the real block form of :func:`_sigma_matrix`."""
    A, b = _sigma_matrix(poles)
    return A, b, np.asarray(coef, float).copy()


def _flip(poles):
    p = np.asarray(poles, complex)
    return np.where(p.real > 0, -p.real + 1j * p.imag, p)


def _real_ls(E, f):
    """Least squares of a complex system with real unknowns (columns scaled)."""
    Er = np.vstack([E.real, E.imag])
    fr = np.concatenate([f.real, f.imag])
    nrm = np.linalg.norm(Er, axis=0)
    nrm[nrm == 0] = 1.0
    x = np.linalg.lstsq(Er / nrm, fr, rcond=None)[0]
    return x / nrm


def vector_fit(s, f, weight, n_pairs: int, *, n_iter: int = 12, omega_span=None):
    """Poles of a strictly proper real rational fit of ``f(s)`` (``s = iω``) with
    ``n_pairs`` complex pole pairs to start (Gustavsen & Semlyen 1999).  ``weight`` (n_s,)
    real weights of the least-squares error.  Returns the stable poles (complex ones
    once, Im > 0, then the real ones)."""
    w = np.abs(np.asarray(s).imag)
    lo, hi = omega_span if omega_span is not None else (max(w[w > 0].min(), 1e-3), w.max())
    beta = np.linspace(lo, hi, n_pairs) if n_pairs > 1 else np.array([0.5 * (lo + hi)])
    poles = -beta / 50.0 + 1j * beta
    W = np.asarray(weight, float)[:, None]
    for _ in range(n_iter):
        Phi = basis(s, poles)
        E = np.concatenate([W * Phi, -W * f[:, None] * Phi], axis=1)
        x = _real_ls(E, W[:, 0] * f)
        ct = x[Phi.shape[1]:]
        A, b = _sigma_matrix(poles)
        z = np.linalg.eigvals(A - np.outer(b, ct))
        z = _flip(z)
        z = z[z.imag >= -1e-12 * np.maximum(np.abs(z), 1e-300)]
        # a real-axis pole pair that split keeps both members; a zero pole is pushed left
        z = np.where(np.abs(z) < 1e-6 * hi, -1e-3 * hi, z)
        cplx = z[z.imag > 1e-12 * np.abs(z)]
        real = z[np.abs(z.imag) <= 1e-12 * np.abs(z)].real
        poles = np.concatenate([cplx, real.astype(complex)])
    return poles


def dc_null_space(poles):
    """(n_par, n_par − 1) orthonormal basis of the coefficients with Ĥ(0) = 0."""
    g = basis(np.zeros(1), poles).real[0]
    if not np.any(g):
        return np.eye(len(g))
    _, _, Vt = np.linalg.svd(g[None, :])
    return Vt[1:].T


def residues(s, f, weight, poles, zero_dc: bool = True):
    """Weighted least-squares real coefficients of ``basis(s, poles)`` for ``f``; with
    ``zero_dc`` constrained to ``Ĥ(0) = Σ −r/p = 0`` exactly (B(0) = 0: no static memory
    force, ∫K dt = 0 — the zero at s = 0 of Perez & Fossen 2008)."""
    Phi = basis(s, poles)
    W = np.asarray(weight, float)[:, None]
    if not zero_dc or Phi.shape[1] < 2:
        return _real_ls(W * Phi, W[:, 0] * f)
    N = dc_null_space(poles)
    return N @ _real_ls(W * Phi @ N, W[:, 0] * f)


def evaluate(s, poles, coef):
    return basis(s, poles) @ np.asarray(coef, float)


# ---------------------------------------------------------------------------------
# the 6×6 radiation fit
# ---------------------------------------------------------------------------------

def impedance(omega, M, A, B, C):
    """Total impedance ``Z(ω) = −ω²(M + A(ω)) − iωB(ω) + C`` (n_ω, 6, 6)."""
    w = np.asarray(omega, float)[:, None, None]
    return -w ** 2 * (M[None] + A) - 1j * w * B + C[None]


def effective_impedance(Z):
    """|1 / [Z⁻¹]_ii| (n_ω, 6): the impedance of dof i with the other dofs free, smallest
    at the natural frequencies of the coupled system (∞ where Z is singular, ω = 0)."""
    out = np.full(Z.shape[:2], np.inf)
    for k in range(Z.shape[0]):
        if np.linalg.cond(Z[k]) < 1e14:
            out[k] = 1.0 / np.abs(np.diag(np.linalg.inv(Z[k])))
    return out


def coupling_errors(omega, H, Hfit, Z, Bmax, i, j, ze=None):
    """(e_Z, e_B) per frequency for coupling (i, j) (see the module docstring); ``ze``
    the :func:`effective_impedance` of ``Z`` if already known."""
    ze = effective_impedance(Z) if ze is None else ze
    zi = np.sqrt(ze[:, i] * ze[:, j])
    eZ = omega * np.abs(Hfit - H) / np.maximum(zi, 1e-300)
    eB = np.abs(Hfit.real - H.real) / np.sqrt(Bmax[i] * Bmax[j])
    return eZ, eB


def passivity_frequencies(omega_max, poles_list, n: int = 4000):
    """Dense check grid (rad/s): 0, geometric 10⁻⁴…10³ ω_max, and |Im p| + k |Re p| around each pole."""
    g = [np.zeros(1), np.geomspace(1e-4 * omega_max, 1e3 * omega_max, n)]
    for poles in poles_list:
        p = np.asarray(poles, complex)
        p = p[np.abs(p.imag) > 0]
        if len(p):
            k = np.linspace(-3.0, 3.0, 25)
            w = np.abs(p.imag)[:, None] + k[None, :] * np.abs(p.real)[:, None]
            g.append(w[w >= 0].ravel())
    return np.unique(np.concatenate(g))


def realised_damping(omega, pairs, fits):
    """Re Ĥ(iω) (n_ω, 6, 6) of the fits ``{(i, j): (poles, coef)}`` (symmetric)."""
    out = np.zeros((len(omega), 6, 6))
    s = 1j * np.asarray(omega, float)
    for (i, j) in pairs:
        poles, coef = fits[(i, j)]
        h = evaluate(s, poles, coef)
        out[:, i, j] = out[:, j, i] = h.real
    return out


def smallest_scaled_eigenvalue(Bre, Bmax):
    """Smallest eigenvalue of ``S Bre S`` per frequency, ``S = diag(1/√max B_ii)``, and its eigenvector."""
    S = 1.0 / np.sqrt(Bmax)
    P = Bre * S[None, :, None] * S[None, None, :]
    lam, V = np.linalg.eigh(P)
    return lam[:, 0], V[:, :, 0]


def _laplace_data(omega, H):
    """Laplace-variable data: s = iω, f = H = K̂(iω) (see the module docstring)."""
    return 1j * np.asarray(omega, float), np.asarray(H, complex)


def fit_radiation(omega, H, Z, Bmax, pairs, *, max_order: int, impedance_error_max: float,
                  damping_error_max: float, band=None, omega_tail=None, H_tail=None, passivity: bool = True,
                  log=None):
    """Fit every coupling of ``pairs`` ((i, j), i ≤ j) and enforce passivity.

    ``omega`` (n,) rad/s fitted frequencies (ω = 0 allowed); ``H`` (n, 6, 6) target
    ``B + iω(A − A∞)``; ``Z`` (n, 6, 6) total impedance; ``Bmax`` (6,) max B_ii; ``band``
    (n,) bool, the frequencies where the error criteria are judged (default all).
    ``omega_tail``, ``H_tail``: frequencies beyond the database's valid range and the
    target there (the transform of the stored kernel), fitted with the damping weight
    only, so that the realisation does not wander where no criterion looks.  The number
    of pole pairs of a coupling grows until both criteria hold after passivity enforcement
    (or ``max_order`` is reached).  Returns ``dict(fits={(i, j): (poles, coef)},
    order={...}, eZ={...}, eB={...}, constraints, min_eig, omega_min_eig)``.
    """
    w = np.asarray(omega, float)
    band = np.ones(len(w), bool) if band is None else np.asarray(band, bool)
    wt_all, s_all, F_all = {}, None, None
    if omega_tail is not None and len(omega_tail):
        s_all = 1j * np.concatenate([w, omega_tail])
        F_all = np.concatenate([np.asarray(H, complex), np.asarray(H_tail, complex)])
    else:
        s_all, F_all = 1j * w, np.asarray(H, complex)
    n_d = len(w)
    span = (max(w[w > 0].min(), 1e-3), w.max())
    ze = effective_impedance(Z)
    for (i, j) in pairs:
        zi = np.sqrt(ze[:, i] * ze[:, j])
        wb = 1.0 / np.sqrt(Bmax[i] * Bmax[j]) / damping_error_max
        # least-squares weight: the larger of the two error measures' scalings
        wt = np.maximum(w / np.maximum(zi, 1e-300) / impedance_error_max, wb)
        # above the judged band (short waves, where panel data carry the lid switch and
        # irregular-frequency residue) the data only guide the fit, like the tail
        above = w > w[band].max() if band.any() else np.zeros(len(w), bool)
        wt = np.where(above, ABOVE_WEIGHT * wb, wt)
        wt_all[(i, j)] = np.concatenate([wt, np.full(len(s_all) - n_d, TAIL_WEIGHT * wb)])

    def errors(fits):
        eZ, eB = {}, {}
        for (i, j) in pairs:
            poles, coef = fits[(i, j)]
            ez, eb = coupling_errors(w, H[:, i, j], evaluate(1j * w, poles, coef), Z, Bmax, i, j, ze)
            eZ[(i, j)], eB[(i, j)] = np.where(band, ez, 0.0), np.where(band, eb, 0.0)
        return eZ, eB

    def score(eZ, eB, p):
        return max(eZ[p].max() / impedance_error_max, eB[p].max() / damping_error_max)

    def fit_one(p, n_pairs):
        f = F_all[:, p[0], p[1]]
        poles = vector_fit(s_all, f, wt_all[p], n_pairs, omega_span=span)
        return poles, residues(s_all, f, wt_all[p], poles)

    def order_of(poles):
        c, r = _split(poles)
        return 2 * len(c) + len(r)

    # lowest number of pairs meeting the criteria before enforcement
    n_pairs, fits = {}, {}
    for p in pairs:
        best = None
        for n in range(1, max(max_order // 2, 1) + 1):
            cand = fit_one(p, n)
            if order_of(cand[0]) > max_order:
                break
            eZ, eB = errors({p: cand} | {q: cand for q in pairs if q != p})
            sc = score(eZ, eB, p)
            if best is None or sc < best[0]:
                best = (sc, n, cand)
            if sc <= 1.0:
                break
        n_pairs[p], fits[p] = best[1], best[2]
    n_con, result = 0, fits
    for _round in range(max_order):
        result, n_con = enforce_passivity(s_all, F_all, wt_all, fits, pairs, Bmax, log=log) if passivity \
            else (fits, 0)
        eZ, eB = errors(result)
        failing = [p for p in pairs if score(eZ, eB, p) > 1.0 and 2 * (n_pairs[p] + 1) <= max_order]
        if not failing:
            break
        for p in failing:
            n_pairs[p] += 1
            fits[p] = fit_one(p, n_pairs[p])
            if log:
                log.info("coupling %s: %d pole pairs (criteria not met after passivity enforcement)", p, n_pairs[p])
    eZ, eB = errors(result)
    grid = passivity_frequencies(float(np.abs(s_all).max()), [result[p][0] for p in pairs])
    lam, _ = smallest_scaled_eigenvalue(realised_damping(grid, pairs, result), Bmax)
    return dict(fits=result, order={p: order_of(result[p][0]) for p in pairs}, eZ=eZ, eB=eB, constraints=n_con,
                min_eig=float(lam.min()), omega_min_eig=float(grid[int(np.argmin(lam))]))


def enforce_passivity(s, F, weights, fits, pairs, Bmax, *, margin: float = PASSIVITY_MARGIN,
                      max_iter: int = 80, log=None):
    """Residue perturbation (module docstring, step 3) on the data ``F`` at ``s = iω``
    with the least-squares ``weights`` of the fit.  Returns (fits, number of constraints)."""
    from mooredsim.hydro.statespace import least_squares_inequality

    omega_max = float(np.max(np.abs(s)))
    idx, blocks, rhs, nulls = {}, [], [], []
    n = 0
    for (i, j) in pairs:
        poles, coef = fits[(i, j)]
        wt = weights[(i, j)][:, None]
        Phi = basis(s, poles) * wt
        blocks.append(np.vstack([Phi.real, Phi.imag]))
        rhs.append(np.concatenate([(wt[:, 0] * F[:, i, j]).real, (wt[:, 0] * F[:, i, j]).imag]))
        nulls.append(dc_null_space(poles) if len(coef) >= 2 else np.eye(len(coef)))
        idx[(i, j)] = slice(n, n + len(coef))
        n += len(coef)
    from scipy.linalg import block_diag

    # coefficients x = N z keep Ĥ(0) = 0 in every coupling
    N = block_diag(*nulls)
    E = block_diag(*blocks) @ N
    f = np.concatenate(rhs)
    x = np.concatenate([fits[p][1] for p in pairs])
    cn = np.linalg.norm(E, axis=0)
    cn[cn == 0] = 1.0
    # ‖E x − f‖ = ‖R x − Qᵀ f‖ + const (E = Q R): the iterations work on the small R
    Q, Rq = np.linalg.qr(E / cn[None, :])
    fq = Q.T @ f
    Sg = 1.0 / np.sqrt(Bmax)
    grid = passivity_frequencies(omega_max, [fits[p][0] for p in pairs])
    # Re Ĥ(iω) rows per coupling on the grid
    rows = {p: basis(1j * grid, fits[p][0]).real for p in pairs}
    G, h = np.zeros((0, n)), np.zeros(0)
    # required margin: ``margin`` in the band, falling as ω⁻² beyond it like Re Ĥ itself
    # and as ω² below the lowest fitted frequency ω_1 (Re Ĥ(0) = 0 exactly)
    w1 = float(np.min(np.abs(s)[np.abs(s) > 0]))
    hgrid = margin * np.where(grid > omega_max, (omega_max / np.maximum(grid, omega_max)) ** 2,
                              np.minimum(1.0, (grid / w1) ** 2))

    def realised(xv):
        R = np.zeros((len(grid), 6, 6))
        for (i, j) in pairs:
            v = rows[(i, j)] @ xv[idx[(i, j)]]
            R[:, i, j] = R[:, j, i] = v
        return R

    for it in range(max_iter):
        lam, V = smallest_scaled_eigenvalue(realised(x), Bmax)
        bad = lam < 0.5 * hgrid - 1e-12
        if not bad.any():
            break
        # local minima of λ among the violating frequencies (and the worst one)
        k = np.nonzero(bad)[0]
        loc = [q for q in k if (q == 0 or lam[q] <= lam[q - 1]) and (q == len(lam) - 1 or lam[q] <= lam[q + 1])]
        loc = sorted(set(loc) | {int(k[np.argmin(lam[k])])})
        newG = np.zeros((len(loc), n))
        for r, q in enumerate(loc):
            v = V[q] * Sg
            for (i, j) in pairs:
                fac = v[i] * v[j] * (1.0 if i == j else 2.0)
                newG[r, idx[(i, j)]] += fac * rows[(i, j)][q]
        # constraint in scaled eigenvalue units: vᵀ S Re Ĥ S v ≥ margin
        G = np.vstack([G, newG])
        h = np.concatenate([h, hgrid[loc]])
        if log:
            log.info("passivity enforcement iteration %d: min scaled eigenvalue %.3g at %.4f rad/s, %d constraints",
                     it + 1, lam.min(), grid[np.argmin(lam)], len(h))
        # unknowns scaled by their column norms (residues of different dofs differ by 10¹⁰)
        y = least_squares_inequality(Rq, fq, (G @ N) / cn[None, :], h)
        x = N @ (y / cn)
    out = {p: (fits[p][0], x[idx[p]]) for p in pairs}
    return out, len(h)
