"""Radiation memory inputs for the kernel, and a closed-form reference database.

:func:`build_radiation` turns the hydrodynamic database (docs/hydro-database.md:
``retardation_kernel (time_lag, radiating_dof, influenced_dof)`` and the state-space
arrays ``ss_*``) into the arrays consumed by :mod:`mooredsim.solver.kernel`.

Direct convolution (trapezoid rule, breakpoints at the stage time and at the stored
step velocities ``t_n, t_{n−1}, …``); for a stage at ``t_n + c·dt/2``::

    c = 0:  μ = Σ_j w_j K(j dt) q̇_{n−j}                        w_0 = dt/2, w_j = dt
    c = 1:  μ = dt/4 K(0) q̇_s + 3dt/4 K(dt/2) q̇_n + Σ_{j≥1} dt K((j+½)dt) q̇_{n−j}
    c = 2:  μ = dt/2 K(0) q̇_s + Σ_{j≥0} dt K((j+1)dt) q̇_{n−j}

with half weight on the last lag (end of the memory).  The kernel is linearly
interpolated from the database's ``time_lag`` grid onto these lags.

State space: coupling ``k`` maps the velocity of dof ``ss_radiating[k]`` to the memory
force on ``ss_influenced[k]``.  An off-diagonal coupling stored in one direction only
(the hydro database stores i ≤ j) is applied in both, by reciprocity ``K_ij = K_ji``.
For the kernel each realisation is brought once to its **real modal form** by
:func:`modal_blocks` (eigendecomposition ``A = V Λ V⁻¹``, complex pairs turned into real
2×2 blocks ``[[σ, ω], [−ω, σ]]`` as by ``scipy.linalg.cdf2rdf``, each mode's input
normalised to 1; the similarity transform ``z = T w`` leaves the impulse response
``C e^{At} B`` unchanged, e.g. Antsaklis & Michel, *Linear Systems*, 2006, §3.4), so
that a right-hand-side evaluation costs O(order) instead of O(order²).  A realisation
whose eigenvector matrix is ill-conditioned (near-defective ``A``) keeps its dense form.

:func:`closed_form_database` builds a database whose kernels are sums of damped
cosines, ``K(t) = Σ_m P_m a_m e^{−α_m t} cos β_m t``; then ``B(ω)``, ``A(ω)`` follow in
closed form (Ogilvie 1964: ``B = ∫K cos ωt dt``, ``A = A∞ − ω⁻¹∫K sin ωt dt``) and
each coupling has an exact state-space realisation of order 2 per term.  It is the
reference for the solver's golden tests (free decay, RAO, state-space vs convolution)
independently of a panel code, and stands in for the database in the benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import xarray as xr

DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


def dof_matrix(da: xr.DataArray, name: str) -> np.ndarray:
    """A (influenced_dof × radiating_dof) database matrix as a 6×6 array in DOFS order."""
    missing = [d for d in ("influenced_dof", "radiating_dof") if d not in da.dims]
    if missing:
        raise ValueError(f"hydro database: {name} lacks dims {missing}")
    m = da.sel(influenced_dof=list(DOFS), radiating_dof=list(DOFS)).transpose("influenced_dof", "radiating_dof")
    out = np.asarray(m.values, dtype=float)
    if not np.all(np.isfinite(out)):
        raise ValueError(f"hydro database: {name} contains NaN or inf")
    return out


@dataclass
class Radiation:
    """Arrays for the kernel.  ``mode`` 0 state-space, 1 convolution, 2 none."""

    mode: int
    G: np.ndarray  # (3, n_lag, 6, 6) convolution weights × kernel (influenced, radiating)
    gs: np.ndarray  # (3, 6, 6) stage-velocity weights
    ss_A: np.ndarray  # (n_c, r, r)
    ss_B: np.ndarray  # (n_c, r)
    ss_C: np.ndarray  # (n_c, r)
    ss_D: np.ndarray  # (n_c,)
    ss_order: np.ndarray  # (n_c,) int64
    ss_rad: np.ndarray  # (n_c,) int64
    ss_infl: np.ndarray  # (n_c,) int64
    ss_off: np.ndarray  # (n_c,) int64, offsets in the concatenated states of the ss_* realisations
    n_z: int  # states of the ss_* realisations
    # kernel form (modal_blocks): complex-pair blocks, real modes, feed-through, then the
    # dense couplings left over; states: 2 per pair, 1 per real mode, then the dense ones
    md_f: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))  # (n_p, 4) σ ω c1 c2
    md_io: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))  # (n_p, 2) radiating, influenced
    mr_f: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (n_r, 2) λ c
    mr_io: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))  # (n_r, 2)
    md_D: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))  # (6, 6) or (0, 6) feed-through
    dn_A: np.ndarray = field(default_factory=lambda: np.zeros((0, 1, 1)))
    dn_B: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))
    dn_C: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))
    dn_D: np.ndarray = field(default_factory=lambda: np.zeros(0))
    dn_order: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    dn_rad: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    dn_infl: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    dn_off: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # offsets after the modal states
    nz_kernel: int = 0  # 2 n_p + n_r + Σ dn_order
    # exact one-step discretisation for the verlet integrator (:func:`step_discretisation`),
    # first-order hold of the input over one step dt
    md_e: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))  # (n_p, 6) p q g0₁ g0₂ g1₁ g1₂
    mr_e: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (n_r, 3) φ γ0 γ1
    dn_Phi: np.ndarray = field(default_factory=lambda: np.zeros((0, 1, 1)))  # (n_d, r, r) e^{A dt}
    dn_G0: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))  # (n_d, r)
    dn_G1: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))  # (n_d, r)
    # the same modes in the verlet kernel's shifted, normalised form (:func:`verlet_modes`):
    # one row per mode, real modes as blocks with ω = 0 and an idle second state, grouped
    # by influenced dof; states 2 per row, then the dense
    vm_cf: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))  # (n_m, 4) p q c̃1 c̃2
    vm_rad: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # (n_m,) radiating dof
    vm_seg: np.ndarray = field(default_factory=lambda: np.zeros((6, 2), np.int64))  # (6, 2) lo hi per influenced dof
    vm_H: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))  # feed-through of v* (Σ C Γ1 + D)
    dn_Gp: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))  # (n_d, r) Γ' of the dense couplings
    vm_dn_off: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # dense offsets, verlet layout
    nz_verlet: int = 0  # 2 n_m + Σ dn_order


#: eigenvector-matrix condition number above which a realisation stays dense
MODAL_COND_MAX = 1.0e6
#: relative tolerance on the Markov parameters C Aʲ B of the modal form
MODAL_RTOL = 1.0e-9


def _modal_coupling(A, b, c):
    """Normalised real modal form of one realisation: ``(pairs, reals)`` or ``None`` when
    ``A`` is (near) defective.

    ``pairs``: ``(σ, ω, c1, c2)`` per complex pair ``λ = σ ± iω``, the 2-state block
    ``ẇ₁ = σ w₁ + ω w₂ + u``, ``ẇ₂ = −ω w₁ + σ w₂``, output ``c1 w₁ + c2 w₂``;
    ``reals``: ``(λ, c)`` per real mode, ``ẇ = λ w + u``, output ``c w``.  The input
    vector is normalised to (1, 0) / 1 by a transform that commutes with the block
    (``[[p, q], [−q, p]]``, a complex scaling of the mode), so a block needs 4 (2)
    coefficients; a mode with zero input never leaves zero and is dropped.  The form is
    accepted when its Markov parameters ``C Aʲ B`` (j < 2r) match the original within
    :data:`MODAL_RTOL` of ``‖C‖‖A‖ʲ‖B‖``.
    """
    r = A.shape[0]
    w, V = np.linalg.eig(A)
    if not np.all(np.isfinite(w)) or np.linalg.cond(V) > MODAL_COND_MAX:
        return None
    # real basis: for a pair λ = σ ± iω with eigenvector u ± iv, columns (u, v) give
    # A (u, v) = (u, v) [[σ, ω], [−ω, σ]]
    cols, blocks2, reals1 = [], [], []
    i = 0
    while i < r:
        if abs(w[i].imag) > 0.0:
            j = i + 1
            if j >= r or not np.isclose(w[j], np.conj(w[i]), rtol=1e-12, atol=0.0):
                return None
            lam = w[i] if w[i].imag > 0 else w[j]
            vec = V[:, i] if w[i].imag > 0 else V[:, j]
            blocks2.append((len(cols), lam.real, lam.imag))
            cols += [vec.real, vec.imag]
            i += 2
        else:
            reals1.append((len(cols), w[i].real))
            cols.append(V[:, i].real)
            i += 1
    T = np.stack(cols, axis=1)
    if np.linalg.cond(T) > MODAL_COND_MAX:
        return None
    bm = np.linalg.solve(T, b)
    cm = c @ T
    pairs, reals = [], []
    for k, sig, om in blocks2:
        b1, b2 = bm[k], bm[k + 1]
        if b1 == 0.0 and b2 == 0.0:
            continue
        # w = P w', P = [[b1, −b2], [b2, b1]]: P (1, 0) = (b1, b2); c' = Pᵀ c
        pairs.append((sig, om, b1 * cm[k] + b2 * cm[k + 1], -b2 * cm[k] + b1 * cm[k + 1]))
    for k, lam in reals1:
        if bm[k] != 0.0:
            reals.append((lam, bm[k] * cm[k]))
    # Markov parameters of the normalised form against the original
    nA = max(np.linalg.norm(A, 2), 1e-300)
    scale = np.linalg.norm(b) * np.linalg.norm(c)
    x = b.copy()
    xp = [np.array([1.0, 0.0]) for _ in pairs]
    xr = [1.0 for _ in reals]
    for j in range(2 * r):
        mk = sum(p[2] * v[0] + p[3] * v[1] for p, v in zip(pairs, xp)) + sum(q[1] * v for q, v in zip(reals, xr))
        if abs(c @ x - mk) > MODAL_RTOL * scale * nA ** j:
            return None
        x = A @ x
        xp = [np.array([p[0] * v[0] + p[1] * v[1], -p[1] * v[0] + p[0] * v[1]]) for p, v in zip(pairs, xp)]
        xr = [q[0] * v for q, v in zip(reals, xr)]
    return pairs, reals


def modal_blocks(A, B, C, D, order, rad, infl):
    """Kernel form of the realisations ``(A, B, C, D, order, rad, infl)`` (see the module
    docstring and :func:`_modal_coupling`).

    Returns ``(md_f, md_io, mr_f, mr_io, md_D, dense)``: ``md_f`` (n_p, 4) rows
    ``σ ω c1 c2`` of the complex-pair blocks (1/s, 1/s, N·s/m per state), ``mr_f``
    (n_r, 2) rows ``λ c`` of the real modes, ``md_io`` / ``mr_io`` their radiating and
    influenced dof, each sorted by influenced dof (the kernel sums a dof's force in a
    register); ``md_D`` the feed-through (influenced × radiating, N·s/m), (6, 6) or
    (0, 6) when all ``D`` are zero; ``dense`` (n_c,) bool, the couplings left in dense
    form.
    """
    pf, pio, rf, rio = [], [], [], []
    Dm = np.zeros((6, 6))
    dense = np.zeros(len(order), np.bool_)
    for k in range(len(order)):
        r = int(order[k])
        form = ([], []) if r == 0 else _modal_coupling(A[k, :r, :r], B[k, :r], C[k, :r])
        if form is None:
            dense[k] = True
            continue
        Dm[int(infl[k]), int(rad[k])] += float(D[k])
        for blk in form[0]:
            pf.append(blk)
            pio.append((int(rad[k]), int(infl[k])))
        for blk in form[1]:
            rf.append(blk)
            rio.append((int(rad[k]), int(infl[k])))

    def sort(f, io, width):
        f = np.array(f, float).reshape(-1, width)
        io = np.array(io, np.int64).reshape(-1, 2)
        o = np.argsort(io[:, 1], kind="stable")
        return np.ascontiguousarray(f[o]), np.ascontiguousarray(io[o])

    md_f, md_io = sort(pf, pio, 4)
    mr_f, mr_io = sort(rf, rio, 2)
    md_D = Dm if np.any(Dm != 0.0) else np.zeros((0, 6))
    return md_f, md_io, mr_f, mr_io, md_D, dense


def foh_discretisation(A, B, dt: float):
    """Exact one-step map of ``ż = A z + B u`` for an input linear over the step
    (first-order hold): ``z(t + dt) = Φ z(t) + Γ0 u(t) + Γ1 u(t + dt)``.

    ``A`` (..., r, r) 1/s, ``B`` (..., r); returns ``Φ = e^{A dt}`` (..., r, r) and
    ``Γ0``, ``Γ1`` (..., r) (s per unit input).  With ``P0 = ∫₀^dt e^{Aτ} dτ B`` and
    ``P1 = ∫₀^dt τ e^{Aτ} dτ B``: ``Γ1 = P0 − P1/dt``, ``Γ0 = P1/dt``, both read off the
    exponential of the augmented matrix ``[[A, B, 0], [0, 0, 1], [0, 0, 0]]·dt`` (Van
    Loan 1978, *IEEE Trans. Automat. Control* 23(3), 395–404; Franklin, Powell &
    Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998, §6.3.2 "triangle hold").
    The map is exact for that input whatever ``|λ| dt`` (no stability limit: ``|e^{λ dt}|
    < 1`` for every stable mode).
    """
    from scipy.linalg import expm

    A = np.asarray(A, float)
    B = np.asarray(B, float)
    r = A.shape[-1]
    M = np.zeros(A.shape[:-2] + (r + 2, r + 2))
    M[..., :r, :r] = A * dt
    M[..., :r, r] = B * dt
    M[..., r, r + 1] = 1.0
    # in the step-normalised time s = t/dt: column r is the response to u = 1 (P0),
    # column r + 1 to the ramp u = s (Γ1)
    E = expm(M)
    Phi = E[..., :r, :r]
    P0 = E[..., :r, r]
    G1 = E[..., :r, r + 1]
    G0 = P0 - G1
    return np.ascontiguousarray(Phi), np.ascontiguousarray(G0), np.ascontiguousarray(G1)


def step_discretisation(md_f, mr_f, dn_A, dn_B, dn_order, dt: float):
    """:func:`foh_discretisation` of the kernel form (verlet integrator): ``md_e`` (n_p, 6)
    rows ``p q g0₁ g0₂ g1₁ g1₂`` with ``Φ = [[p, q], [−q, p]] = e^{σ dt}[[cos ω dt,
    sin ω dt], [−sin ω dt, cos ω dt]]`` for the block ``[[σ, ω], [−ω, σ]]`` with input
    (1, 0); ``mr_e`` (n_r, 3) rows ``φ γ0 γ1``; ``dn_Phi, dn_G0, dn_G1`` of the dense
    couplings (zero-padded to the stored size)."""
    n_p = md_f.shape[0]
    md_e = np.zeros((n_p, 6))
    if n_p:
        A = np.zeros((n_p, 2, 2))
        A[:, 0, 0] = A[:, 1, 1] = md_f[:, 0]
        A[:, 0, 1] = md_f[:, 1]
        A[:, 1, 0] = -md_f[:, 1]
        B = np.zeros((n_p, 2))
        B[:, 0] = 1.0
        Phi, G0, G1 = foh_discretisation(A, B, dt)
        md_e[:, 0] = np.exp(md_f[:, 0] * dt) * np.cos(md_f[:, 1] * dt)
        md_e[:, 1] = np.exp(md_f[:, 0] * dt) * np.sin(md_f[:, 1] * dt)
        md_e[:, 2:4] = G0
        md_e[:, 4:6] = G1
    n_r = mr_f.shape[0]
    mr_e = np.zeros((n_r, 3))
    if n_r:
        Phi, G0, G1 = foh_discretisation(mr_f[:, 0].reshape(n_r, 1, 1), np.ones((n_r, 1)), dt)
        mr_e[:, 0] = np.exp(mr_f[:, 0] * dt)
        mr_e[:, 1] = G0[:, 0]
        mr_e[:, 2] = G1[:, 0]
    n_d = len(dn_order)
    if n_d == 0:
        return md_e, mr_e, np.zeros((0, 1, 1)), np.zeros((0, 1)), np.zeros((0, 1))
    rmax = dn_A.shape[1]
    Phi = np.zeros((n_d, rmax, rmax))
    G0 = np.zeros((n_d, rmax))
    G1 = np.zeros((n_d, rmax))
    for k in range(n_d):
        r = int(dn_order[k])
        if r:
            Phi[k, :r, :r], G0[k, :r], G1[k, :r] = foh_discretisation(dn_A[k, :r, :r], dn_B[k, :r], dt)
    return md_e, mr_e, Phi, G0, G1


def verlet_modes(md_f, md_io, md_e, mr_f, mr_io, mr_e, md_D, dn_Phi, dn_G0, dn_G1, dn_C, dn_D, dn_order, dn_rad,
                 dn_infl):
    """Radiation arrays of the verlet kernel (:func:`mooredsim.solver.kernel.memory_modes_step`).

    The kernel advances ``z_{n+1} = Φ (z_n + Γ1 (v_n − v*_n)) + Γ0 v_n + Γ1 v*_{n+1}``
    (first-order hold between the accepted velocity ``v_n`` and the predicted
    ``v*_{n+1}``, the states corrected from ``v*_n`` to ``v_n`` first).  In the shifted
    state ``s = z − Γ1 v*`` this is exactly::

        s_{n+1} = Φ s_n + Γ' v_n,   Γ' = Φ Γ1 + Γ0,   C z_{n+1} = C s_{n+1} + (C Γ1) v*_{n+1}

    one input per mode (the accepted velocity), the predicted velocity entering only
    through the 6×6 matrix ``H = Σ C Γ1 + D`` (a feed-through).  Each mode is scaled so
    that ``Γ' = (1, 0)`` (a rotation-scaling, which commutes with its block
    ``Φ = [[p, q], [−q, p]]``), so a mode costs 11 floating-point operations per step.

    Returns ``(vm_cf, vm_rad, vm_seg, vm_H, dn_Gp)``: ``vm_cf`` (n_m, 4) rows
    ``p q c̃1 c̃2`` (real modes ``φ 0 c̃ 0``, the second state idle), sorted by
    (influenced, radiating) dof; ``vm_rad`` (n_m,) each mode's radiating dof; ``vm_seg``
    (6, 2) rows ``lo hi``: the modes acting on influenced dof i (its force is summed in a
    register; measured faster than segments per (influenced, radiating) pair, 8.2 vs
    9.5 ms per 3-h run for the 47 modes of the study-case database); ``vm_H`` (6, 6)
    influenced × radiating, N·s/m; ``dn_Gp`` (n_d, r) ``Γ'`` of the dense couplings.
    """
    H = np.zeros((6, 6))
    if md_D.shape[0]:
        H += md_D
    rows, io = [], []
    for b in range(md_f.shape[0]):
        p, q, g01, g02, g11, g12 = md_e[b]
        c1, c2 = md_f[b, 2], md_f[b, 3]
        r, i = int(md_io[b, 0]), int(md_io[b, 1])
        H[i, r] += c1 * g11 + c2 * g12
        a1 = p * g11 + q * g12 + g01
        a2 = -q * g11 + p * g12 + g02
        if a1 == 0.0 and a2 == 0.0:
            continue
        # s = P s̃ with P = [[a1, −a2], [a2, a1]] (P (1, 0) = Γ'); output c̃ = Pᵀ c
        rows.append((p, q, a1 * c1 + a2 * c2, -a2 * c1 + a1 * c2))
        io.append((r, i))
    for k in range(mr_f.shape[0]):
        phi, g0, g1 = mr_e[k]
        c = mr_f[k, 1]
        r, i = int(mr_io[k, 0]), int(mr_io[k, 1])
        H[i, r] += c * g1
        a = phi * g1 + g0
        if a == 0.0:
            continue
        rows.append((phi, 0.0, c * a, 0.0))
        io.append((r, i))
    n_d = len(dn_order)
    rmax = dn_Phi.shape[1] if n_d else 1
    dn_Gp = np.zeros((n_d, rmax))
    for k in range(n_d):
        r = int(dn_order[k])
        dn_Gp[k, :r] = dn_Phi[k, :r, :r] @ dn_G1[k, :r] + dn_G0[k, :r]
        H[int(dn_infl[k]), int(dn_rad[k])] += float(dn_C[k, :r] @ dn_G1[k, :r]) + float(dn_D[k])
    cf = np.array(rows, float).reshape(-1, 4)
    io = np.array(io, np.int64).reshape(-1, 2)
    o = np.lexsort((io[:, 0], io[:, 1]))
    cf, io = cf[o], io[o]
    seg = np.stack([np.searchsorted(io[:, 1], np.arange(6), "left"),
                    np.searchsorted(io[:, 1], np.arange(6), "right")], axis=1).astype(np.int64)
    return np.ascontiguousarray(cf), np.ascontiguousarray(io[:, 0]), seg, H, dn_Gp


def convolution_weights(kernel_at, dt: float, memory_s: float):
    """``(G, gs)`` of the module docstring; ``kernel_at(tau) -> (len(tau), 6, 6)`` (infl, rad)."""
    n_lag = int(np.floor(memory_s / dt + 1e-9)) + 1
    j = np.arange(n_lag)
    w = np.full(n_lag, dt)
    w[-1] = 0.5 * dt
    G = np.zeros((3, n_lag, 6, 6))
    K0 = kernel_at(np.array([0.0]))[0]
    # c = 0
    G[0] = w[:, None, None] * kernel_at(j * dt)
    G[0, 0] = 0.5 * dt * K0
    # c = 1
    G[1] = w[:, None, None] * kernel_at((j + 0.5) * dt)
    G[1, 0] *= 0.75
    # c = 2
    G[2] = w[:, None, None] * kernel_at((j + 1.0) * dt)
    gs = np.zeros((3, 6, 6))
    gs[1] = 0.25 * dt * K0
    gs[2] = 0.5 * dt * K0
    return G, gs


def _empty_ss():
    return (np.zeros((0, 1, 1)), np.zeros((0, 1)), np.zeros((0, 1)), np.zeros(0),
            np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64), 0)


def build_radiation(hydro: xr.Dataset, dt: float, method: str, memory_s: float | None = None) -> Radiation:
    """Radiation arrays from the database for ``method`` ∈ {"state_space", "convolution", "none"}.

    ``memory_s`` truncates the convolution (default: the whole stored kernel).
    """
    if method not in ("state_space", "convolution", "none"):
        raise ValueError(f"simulation.radiation: expected 'state_space', 'convolution' or 'none', got {method!r}")
    G = np.zeros((3, 0, 6, 6))
    gs = np.zeros((3, 6, 6))
    ss = _empty_ss()
    if method == "convolution":
        if "retardation_kernel" not in hydro:
            raise ValueError("hydro database: retardation_kernel missing (needed by simulation.radiation: convolution)")
        K = hydro["retardation_kernel"].sel(radiating_dof=list(DOFS), influenced_dof=list(DOFS))
        K = K.transpose("time_lag", "influenced_dof", "radiating_dof")
        tl = np.asarray(K["time_lag"].values, float)
        Kv = np.asarray(K.values, float)
        if not np.all(np.isfinite(Kv)):
            bad = np.argwhere(~np.isfinite(Kv))[0]
            raise ValueError(f"hydro database: retardation_kernel is not finite at time_lag={tl[bad[0]]} s, "
                             f"coupling {DOFS[bad[2]]}->{DOFS[bad[1]]}")
        mem = float(tl[-1]) if memory_s is None else min(float(memory_s), float(tl[-1]))
        flat = Kv.reshape(len(tl), 36)

        def kernel_at(tau):
            out = np.empty((len(tau), 36))
            for c in range(36):
                out[:, c] = np.interp(tau, tl, flat[:, c], right=0.0)
            return out.reshape(len(tau), 6, 6)

        G, gs = convolution_weights(kernel_at, dt, mem)
        mode = 1
    elif method == "state_space":
        for v in ("ss_A", "ss_B", "ss_C", "ss_D", "ss_order", "ss_radiating", "ss_influenced"):
            if v not in hydro:
                raise ValueError(f"hydro database: {v} missing (needed by simulation.radiation: state_space)")
        A = np.asarray(hydro["ss_A"].transpose("coupling", "ss_row", "ss_col").values, float)
        B = np.asarray(hydro["ss_B"].transpose("coupling", "ss_row").values, float)
        C = np.asarray(hydro["ss_C"].transpose("coupling", "ss_row").values, float)
        D = np.asarray(hydro["ss_D"].values, float)
        order = np.asarray(hydro["ss_order"].values, np.int64)
        rad = np.asarray(hydro["ss_radiating"].values, np.int64)
        infl = np.asarray(hydro["ss_influenced"].values, np.int64)
        for k in range(len(order)):
            r = order[k]
            if r > A.shape[1] or r < 0:
                raise ValueError(f"hydro database: ss_order[{k}] = {r} exceeds the stored state size {A.shape[1]}")
            blk = A[k, :r, :r]
            if not (np.all(np.isfinite(blk)) and np.all(np.isfinite(B[k, :r])) and np.all(np.isfinite(C[k, :r]))):
                raise ValueError(f"hydro database: state-space coupling {DOFS[rad[k]]}->{DOFS[infl[k]]} is not finite")
            if r and np.max(np.linalg.eigvals(blk).real) >= 0.0:
                raise ValueError(f"hydro database: state-space coupling {DOFS[rad[k]]}->{DOFS[infl[k]]} is unstable")
        # reciprocity K_ij = K_ji (Newman 1977, §6.18): a database may store each
        # off-diagonal coupling once (i ≤ j); the missing direction reuses its realisation
        have = set(zip(rad.tolist(), infl.tolist()))
        extra = [k for k in range(len(order)) if rad[k] != infl[k] and (infl[k], rad[k]) not in have]
        if extra:
            A = np.concatenate([A, A[extra]])
            B = np.concatenate([B, B[extra]])
            C = np.concatenate([C, C[extra]])
            D = np.concatenate([D, D[extra]])
            order = np.concatenate([order, order[extra]])
            rad, infl = np.concatenate([rad, infl[extra]]), np.concatenate([infl, rad[extra]])
        off = np.concatenate([[0], np.cumsum(order)[:-1]]).astype(np.int64) if len(order) else np.zeros(0, np.int64)
        ss = (np.ascontiguousarray(A), np.ascontiguousarray(B), np.ascontiguousarray(C), D, order, rad, infl, off,
              int(order.sum()))
        md_f, md_io, mr_f, mr_io, md_D, dense = modal_blocks(A, B, C, D, order, rad, infl)
        dn_order = order[dense]
        nb2 = 2 * md_f.shape[0] + mr_f.shape[0]
        dn_off = (nb2 + np.concatenate([[0], np.cumsum(dn_order)[:-1]])).astype(np.int64) if dense.any() \
            else np.zeros(0, np.int64)
        kern = dict(md_f=md_f, md_io=md_io, mr_f=mr_f, mr_io=mr_io, md_D=md_D, dn_A=np.ascontiguousarray(A[dense]), dn_B=np.ascontiguousarray(B[dense]),
                    dn_C=np.ascontiguousarray(C[dense]), dn_D=np.ascontiguousarray(D[dense]), dn_order=dn_order,
                    dn_rad=rad[dense], dn_infl=infl[dense], dn_off=dn_off, nz_kernel=int(nb2 + dn_order.sum()))
        if not dense.any():
            kern.update(dn_A=np.zeros((0, 1, 1)), dn_B=np.zeros((0, 1)), dn_C=np.zeros((0, 1)))
        md_e, mr_e, dn_Phi, dn_G0, dn_G1 = step_discretisation(md_f, mr_f, kern["dn_A"], kern["dn_B"], dn_order, dt)
        kern.update(md_e=md_e, mr_e=mr_e, dn_Phi=dn_Phi, dn_G0=dn_G0, dn_G1=dn_G1)
        vm_cf, vm_rad, vm_seg, vm_H, dn_Gp = verlet_modes(md_f, md_io, md_e, mr_f, mr_io, mr_e, md_D, dn_Phi, dn_G0, dn_G1,
                                                  kern["dn_C"], kern["dn_D"], dn_order, kern["dn_rad"],
                                                  kern["dn_infl"])
        n2 = 2 * vm_cf.shape[0]
        vm_dn_off = (n2 + np.concatenate([[0], np.cumsum(dn_order)[:-1]])).astype(np.int64) if dense.any() \
            else np.zeros(0, np.int64)
        kern.update(vm_cf=vm_cf, vm_rad=vm_rad, vm_seg=vm_seg, vm_H=vm_H, dn_Gp=dn_Gp, vm_dn_off=vm_dn_off,
                    nz_verlet=int(n2 + dn_order.sum()))
        return Radiation(0, np.ascontiguousarray(G), gs, *ss, **kern)
    else:
        mode = 2
    return Radiation(mode, np.ascontiguousarray(G), gs, *ss)


def state_space_fit_error(hydro: xr.Dataset) -> xr.DataArray:
    """Relative RMS error of each state-space coupling's impulse response against the
    stored kernel: ``‖C e^{At} B − K‖₂ / ‖K‖₂`` over the time lags (dimensionless).

    The impulse response is stepped exactly with ``e^{AΔt}`` on the (uniform) time-lag
    grid.  Large values mean the state-space and convolution radiation models differ.
    """
    from scipy.linalg import expm

    K = hydro["retardation_kernel"].transpose("time_lag", "radiating_dof", "influenced_dof").values
    tl = np.asarray(hydro["time_lag"].values, float)
    dt = float(tl[1] - tl[0])
    if not np.allclose(np.diff(tl), dt, rtol=1e-6):
        raise ValueError("hydro database: time_lag grid is not uniform")
    order = np.asarray(hydro["ss_order"].values, int)
    out = np.empty(order.size)
    labels = []
    for k, r in enumerate(order):
        i = int(hydro["ss_radiating"].values[k])
        j = int(hydro["ss_influenced"].values[k])
        A = np.asarray(hydro["ss_A"].values[k, :r, :r], float)
        b = np.asarray(hydro["ss_B"].values[k, :r], float)
        c = np.asarray(hydro["ss_C"].values[k, :r], float)
        Ad = expm(A * dt)
        z = b.copy()
        fit = np.empty(tl.size)
        for n in range(tl.size):
            fit[n] = c @ z
            z = Ad @ z
        ref = K[:, i, j]
        out[k] = np.sqrt(np.sum((fit - ref) ** 2) / max(np.sum(ref ** 2), 1e-300))
        labels.append(f"{DOFS[i]}->{DOFS[j]}")
    return xr.DataArray(out, dims=("coupling",), coords={"coupling_name": ("coupling", labels)},
                        attrs={"units": "1", "long_name": "relative RMS error of the state-space impulse response"})


# ---------------------------------------------------------------------------------
# closed-form database
# ---------------------------------------------------------------------------------

def _term_transform(omega, a, alpha, beta):
    """∫₀^∞ a e^{−αt} cos(βt) e^{iωt} dt (complex), ω array."""
    return 0.5 * a * (1.0 / (alpha - 1j * (omega + beta)) + 1.0 / (alpha - 1j * (omega - beta)))


def closed_form_database(*, mass: float = 2.0e7, radii=(10.0, 39.75, 41.3),
                         stiffness=(0.0, 0.0, 3.4e7, 3.9e8, 5.9e10, 0.0),
                         added_inf=(0.05, 0.4, 1.0, 0.2, 0.9, 0.3),
                         peak_damping=(2.0e5, 3.0e6, 5.0e6, 2.0e7, 1.5e10, 2.0e9),
                         terms=((0.3, 0.6, 0.5), (0.5, 1.0, 0.35), (0.8, 1.6, 0.15)),
                         coupling: float = 0.0,
                         omega=None, wave_direction=None, time_lag_step: float = 0.1,
                         memory_s: float = 60.0, excitation_scale: float = 1.0) -> xr.Dataset:
    """A self-consistent database with closed-form radiation (see module docstring).

    ``mass`` kg; ``radii`` roll/pitch/yaw radii of gyration about the CoG, m; ``stiffness``
    diagonal hydrostatics (N/m, N·m/rad); ``added_inf`` A∞ as fractions of the rigid
    inertia; ``peak_damping`` the diagonal B(ω) near its maximum (N·s/m, N·m·s/rad);
    ``terms`` (α rad/s, β rad/s, weight) of the damped cosines; ``coupling`` the
    correlation of the surge–pitch, sway–roll, sway–yaw, heave–pitch and roll–yaw
    kernels (B stays positive semi-definite for |coupling| ≤ 0.4).  The excitation
    ``X(ω, β)`` is a smooth, documented synthetic transfer function (magnitudes of the
    order of ρ g A_wp for heave, scaled by ``excitation_scale``), not a diffraction
    result: the tests need a consistent linear system, not a particular hull.  A
    synthetic ``mean_drift_force`` (documented in the code) lets the drift effect run.
    """
    omega = np.linspace(0.05, 2.5, 50) if omega is None else np.asarray(omega, float)
    beta_w = np.deg2rad(np.arange(0, 360, 45.0)) if wave_direction is None else np.asarray(wave_direction, float)
    rig = np.array([mass, mass, mass, mass * radii[0] ** 2, mass * radii[1] ** 2, mass * radii[2] ** 2])
    M = np.diag(rig)
    Ainf = np.diag(rig * np.asarray(added_inf))
    Chs = np.diag(np.asarray(stiffness, float))
    corr = np.eye(6)
    for i, j in ((0, 4), (1, 3), (1, 5), (2, 4), (3, 5)):
        corr[i, j] = corr[j, i] = coupling
    if np.min(np.linalg.eigvalsh(corr)) < 0:
        raise ValueError(f"closed_form_database: coupling {coupling} makes the damping matrix indefinite")
    # a_m per dof so that the sum of terms peaks near peak_damping: B_m(β_m) ≈ a_m / (2 α_m)
    scale = np.sqrt(np.asarray(peak_damping, float))
    P = corr * np.outer(scale, scale)  # PSD
    tl = np.arange(0.0, memory_s + 1e-9, time_lag_step)
    K = np.zeros((len(tl), 6, 6))
    Bw = np.zeros((len(omega), 6, 6))
    Aw = np.zeros((len(omega), 6, 6))
    for alpha, beta, wgt in terms:
        a = 2.0 * alpha * wgt
        K += P[None] * (a * np.exp(-alpha * tl) * np.cos(beta * tl))[:, None, None]
        tr = _term_transform(omega, a, alpha, beta)
        Bw += P[None] * tr.real[:, None, None]
        Aw += P[None] * (-tr.imag / omega)[:, None, None]
    Aw += Ainf[None]
    # state space: coupling (infl i, rad j) nonzero -> order 2 per term
    rows = []
    for i in range(6):
        for j in range(6):
            if P[i, j] != 0.0:
                rows.append((j, i))
    nt = len(terms)
    r = 2 * nt
    ssA = np.zeros((len(rows), r, r))
    ssB = np.zeros((len(rows), r))
    ssC = np.zeros((len(rows), r))
    for k, (j, i) in enumerate(rows):
        for m, (alpha, beta, wgt) in enumerate(terms):
            a = 2.0 * alpha * wgt
            s = slice(2 * m, 2 * m + 2)
            ssA[k, s, s] = [[-alpha, beta], [-beta, -alpha]]
            ssB[k, 2 * m] = 1.0
            ssC[k, 2 * m] = a * P[i, j]
    # synthetic excitation (Capytaine convention: F = Re[X a e^{-iωt}])
    rho_g_awp = 1025.0 * 9.81 * 159.0 * 26.4 * 0.8
    lever = np.array([1.0, 1.0, 1.0, 6.0, 25.0, 25.0])
    env = np.exp(-(omega / 1.2) ** 2)
    W, Bt = np.meshgrid(omega, beta_w, indexing="ij")
    dirf = np.stack([0.3 * np.cos(Bt), 0.8 * np.sin(Bt), np.ones_like(Bt), 0.5 * np.sin(Bt),
                     0.6 * np.cos(Bt), 0.3 * np.sin(2 * Bt)], axis=-1)
    X = excitation_scale * rho_g_awp * lever * env[:, None, None] * dirf * np.exp(1j * (0.7 * W[..., None] + np.arange(6) * 0.4))
    # synthetic mean drift (N/m²): ½ρgL·R(ω)² toward the propagation direction, with a
    # reflection-like R² = ω⁴/(ω⁴ + 0.8⁴) (beam-sea sway drift tends to ½ρgL at short waves)
    R2 = omega ** 4 / (omega ** 4 + 0.8 ** 4)
    half_rho_g_L = 0.5 * 1025.0 * 9.81 * 159.0
    drift = np.zeros((omega.size, beta_w.size, 6))
    drift[..., 0] = 0.15 * half_rho_g_L * R2[:, None] * np.cos(beta_w)[None, :]
    drift[..., 1] = half_rho_g_L * R2[:, None] * np.sin(beta_w)[None, :]
    drift[..., 5] = 0.05 * 159.0 * half_rho_g_L * R2[:, None] * np.sin(2 * beta_w)[None, :]
    dofs = list(DOFS)
    coords = {"omega": omega, "wave_direction": beta_w, "radiating_dof": dofs, "influenced_dof": dofs,
              "time_lag": tl}
    mat = ("influenced_dof", "radiating_dof")
    ds = xr.Dataset(
        {
            "inertia_matrix": (mat, M, {"units": "kg, kg m2"}),
            "hydrostatic_stiffness": (mat, Chs, {"units": "N/m, N m/rad"}),
            "added_mass_inf": (mat, Ainf, {"units": "kg, kg m2"}),
            "added_mass": (("omega",) + mat, Aw, {"units": "kg, kg m2"}),
            "radiation_damping": (("omega",) + mat, Bw, {"units": "N s/m, N m s/rad"}),
            # stored (time_lag, radiating_dof, influenced_dof) as the database contract says
            "retardation_kernel": (("time_lag", "radiating_dof", "influenced_dof"), K.transpose(0, 2, 1),
                                   {"units": "N/m, N m/rad (per s)"}),
            "excitation_force": (("omega", "wave_direction", "influenced_dof"), X, {"units": "N/m, N m/m"}),
            "mean_drift_force": (("omega", "wave_direction", "influenced_dof"), drift, {"units": "N/m2, N m/m2"}),
            "ss_A": (("coupling", "ss_row", "ss_col"), ssA, {"units": "1/s"}),
            "ss_B": (("coupling", "ss_row"), ssB, {"units": "1"}),
            "ss_C": (("coupling", "ss_row"), ssC, {"units": "N s/m per state"}),
            "ss_D": (("coupling",), np.zeros(len(rows)), {"units": "N s/m"}),
            "ss_order": (("coupling",), np.full(len(rows), r, np.int64)),
            "ss_radiating": (("coupling",), np.array([j for j, _ in rows], np.int64)),
            "ss_influenced": (("coupling",), np.array([i for _, i in rows], np.int64)),
        },
        coords=coords,
        attrs={"source": "mooredsim.solver.radiation.closed_form_database", "rho": 1025.0, "g": 9.81},
    )
    return ds
