"""Numba building blocks of the Cummins time-domain model (pure, deterministic).

Equation of motion (Cummins 1962; the paper's Eq. 1), generalised coordinates
``q = (x_G, y_G, z_G, φ, θ, ψ)`` (CoG in the berth frame E and Tait–Bryan angles,
``R = Rz(ψ) Ry(θ) Rx(φ)``, docs/conventions.md)::

    (M + A∞) q̈ + μ(t) + C (q − q_ref) = F_exc(t) + F_lines + F_fenders + Σ F_state

* ``M + A∞`` and ``C`` are the linear (small-angle) matrices of the hydrodynamic
  database about the CoG; hydrostatics are linear about the free-floating rest
  position ``q_ref = (cog_rest_E, 0, 0, 0)`` at the hour's sea level.
* ``μ = ∫₀ᵗ K(t − τ) q̇(τ) dτ`` is the radiation memory, either by direct convolution
  (:func:`memory_convolution`, trapezoid over the stored kernel, evaluated afresh at
  every integrator stage — the stale-memory bug reported to WEC-Sim as its GitHub issue 1450) or by the
  state-space realisation of each coupling, in real modal form
  (:func:`memory_modal`; dense ones, if any, :func:`memory_state_space`), or, with
  the verlet integrator, by the exact one-step map of those realisations
  (:func:`memory_modes_step`, :func:`memory_dense_step`).
* The angular equations use the Euler angles as generalised coordinates with the linear
  inertia: moments of lines and fenders (earth axes) are projected on them with
  ``Tᵀ`` where ``ω = T(η) η̇`` (virtual work), see :func:`rotation_matrices`.  For small
  angles ``T → I`` and this is the usual identification of Euler rates with the angular
  velocity; for large angles the mooring forces stay exactly conservative.

Units SI throughout (m, rad, s, N, N·m).
"""

from __future__ import annotations

import numba
import numpy as np

from mooredsim.mooring.fenders import fenders_sum, fenders_sum_scalar
from mooredsim.mooring.lines import add_generalised, add_generalised_scalar, lines_sum, lines_sum_scalar


#: |angle| (rad) below which :func:`sincos` uses its Taylor polynomials
SINCOS_TAYLOR_MAX = 0.02


@numba.njit(cache=True, inline="always")
def sincos(x):
    """``(sin x, cos x)``; for ``|x| ≤ 0.02`` rad (the moored ship's angles) by the Taylor
    polynomials to x⁷ and x⁸, whose truncation errors (< x⁹/9! ≈ 1.4e-21, x¹⁰/10! ≈ 3e-24)
    are far below the rounding of a double: measured within 1 ulp of libm over
    [−0.02, 0.02] (max 2.2e-16 relative for sin, 1.1e-16 for cos), at a third of the
    cost of the two libm calls; libm beyond."""
    if abs(x) <= SINCOS_TAYLOR_MAX:
        x2 = x * x
        s = x * (1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0 - x2 * (1.0 / 5040.0))))
        c = 1.0 - x2 * (0.5 - x2 * (1.0 / 24.0 - x2 * (1.0 / 720.0 - x2 * (1.0 / 40320.0))))
        return s, c
    return np.sin(x), np.cos(x)


@numba.njit(cache=True, inline="always")
def rotation_from_sincos(sf, cf, st, ct, sp, cp):
    """:func:`rotation_scalars` from the sines and cosines of roll (``sf``, ``cf``),
    pitch (``st``, ``ct``) and yaw (``sp``, ``cp``)."""
    return (cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
            sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
            -st, ct * sf, ct * cf, sp, cp)


@numba.njit(cache=True, inline="always")
def rotation_scalars(phi, theta, psi):
    """``R = Rz(ψ)Ry(θ)Rx(φ)`` (body→earth) as the tuple ``(R00, R01, R02, R10, R11,
    R12, R20, R21, R22, sin ψ, cos ψ)``; angles in rad.

    The Euler-rate matrix ``Tm`` (``ω_E = Tm · (φ̇, θ̇, ψ̇)``, columns ``Rz Ry x̂``,
    ``Rz ŷ``, ``ẑ``) follows from these: its first column is R's first column, its
    second ``(−sin ψ, cos ψ, 0)``, its third ``ẑ`` (:func:`rotation_matrices`).  The
    generated kernel keeps them as local scalars (registers) rather than in work arrays.
    One :func:`sincos` per angle (:func:`rotation_from_sincos`).
    """
    sf, cf = sincos(phi)
    st, ct = sincos(theta)
    sp, cp = sincos(psi)
    return rotation_from_sincos(sf, cf, st, ct, sp, cp)


@numba.njit(cache=True, inline="always")
def rotation_matrices(phi, theta, psi, R, Tm):
    """Fill ``R = Rz(ψ)Ry(θ)Rx(φ)`` (body→earth) and the Euler-rate matrix ``Tm``.

    ``ω_E = Tm · (φ̇, θ̇, ψ̇)``: columns ``Rz Ry x̂``, ``Rz ŷ``, ``ẑ``; the entries of
    :func:`rotation_scalars`.
    """
    R00, R01, R02, R10, R11, R12, R20, R21, R22, sp, cp = rotation_scalars(phi, theta, psi)
    R[0, 0] = R00
    R[0, 1] = R01
    R[0, 2] = R02
    R[1, 0] = R10
    R[1, 1] = R11
    R[1, 2] = R12
    R[2, 0] = R20
    R[2, 1] = R21
    R[2, 2] = R22
    Tm[0, 0] = R00
    Tm[1, 0] = R10
    Tm[2, 0] = R20
    Tm[0, 1] = -sp
    Tm[1, 1] = cp
    Tm[2, 1] = 0.0
    Tm[0, 2] = 0.0
    Tm[1, 2] = 0.0
    Tm[2, 2] = 1.0


@numba.njit(cache=True, inline="always")
def mechanical_force(x, v, F_exc, row, Chs, x_ref,
                     fair_B, boll_E, L0, l_strain, l_tension, broken,
                     f_pos, half_beam, f_defl, f_reac, f_h, f_mu, v_reg,
                     R, Tm, tens, reac, f):
    """``f = F_exc[row] − C (x − x_ref) + F_lines + F_fenders`` (6,), N and N·m.

    The excitation row is indexed here rather than passed as a view (a view costs a
    reference-count update per stage).

    ``R``/``Tm`` are filled here (one rotation per stage, shared by lines and fenders);
    ``tens``/``reac`` receive line tensions and fender reactions.  The earth-axes
    moments of lines and fenders are summed first and projected with ``Tmᵀ`` once.
    """
    rotation_matrices(x[3], x[4], x[5], R, Tm)
    for i in range(6):
        acc = F_exc[row, i]
        for j in range(6):
            acc -= Chs[i, j] * (x[j] - x_ref[j])
        f[i] = acc
    lx, ly, lz, lmx, lmy, lmz = lines_sum(x, R, fair_B, boll_E, L0, l_strain, l_tension, broken, tens)
    fx, fy, fz, fmx, fmy, fmz = fenders_sum(x, v, R, Tm, f_pos, half_beam, f_defl, f_reac, f_h, f_mu, v_reg, reac)
    add_generalised(Tm, lx + fx, ly + fy, lz + fz, lmx + fmx, lmy + fmy, lmz + fmz, f)


@numba.njit(cache=True)
def is_block_pattern(M):
    """True when the 6×6 matrix ``M`` couples {surge, heave, pitch} only among themselves
    and {sway, roll, yaw} only among themselves (``M[i, j] == 0`` whenever ``i + j`` is
    odd): the pattern of ``(M + A∞)⁻¹``, the hydrostatic stiffness and the radiation
    feed-through of a port/starboard symmetric hull (Newman 1977, *Marine
    Hydrodynamics*, §6.16: the longitudinal and lateral modes decouple)."""
    for i in range(6):
        for j in range(6):
            if (i + j) % 2 == 1 and M[i, j] != 0.0:
                return False
    return True


@numba.njit(cache=True, inline="always")
def matvec_blocks(M, v, out):
    """``out = M v`` (6,) for ``M`` with the pattern of :func:`is_block_pattern`: the 18
    structural zeros skipped, the remaining terms summed from 0 in increasing column
    order as the dense ``Σ_j M[i, j] v[j]`` — a skipped term is an exact ±0, whose
    addition leaves the sum unchanged, so for finite operands the result is
    bit-identical to the dense product."""
    for i in range(0, 6, 2):
        out[i] = ((0.0 + M[i, 0] * v[0]) + M[i, 2] * v[2]) + M[i, 4] * v[4]
        out[i + 1] = ((0.0 + M[i + 1, 1] * v[1]) + M[i + 1, 3] * v[3]) + M[i + 1, 5] * v[5]


@numba.njit(cache=True, inline="always")
def matvec_dense(M, v, out):
    """``out = M v`` (6,), ``Σ_j M[i, j] v[j]`` summed from 0 in increasing j."""
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += M[i, j] * v[j]
        out[i] = acc


@numba.njit(cache=True, inline="always")
def hydrostatic_force(F_exc, row, Chs, x, x_ref, blocks, f):
    """``f = F_exc[row] − C (x − x_ref)`` (6,), N and N·m, subtracting the terms in
    increasing column order; ``blocks`` (:func:`is_block_pattern` of ``C``, decided
    once per run) skips the structural zeros (bit-identical for finite operands, see
    :func:`matvec_blocks`)."""
    if blocks:
        for i in range(0, 6, 2):
            f[i] = ((F_exc[row, i] - Chs[i, 0] * (x[0] - x_ref[0])) - Chs[i, 2] * (x[2] - x_ref[2])) \
                - Chs[i, 4] * (x[4] - x_ref[4])
            f[i + 1] = ((F_exc[row, i + 1] - Chs[i + 1, 1] * (x[1] - x_ref[1])) - Chs[i + 1, 3] * (x[3] - x_ref[3])) \
                - Chs[i + 1, 5] * (x[5] - x_ref[5])
    else:
        for i in range(6):
            acc = F_exc[row, i]
            for j in range(6):
                acc -= Chs[i, j] * (x[j] - x_ref[j])
            f[i] = acc


@numba.njit(cache=True, inline="always")
def mechanical_force_pre(x, v, fair_B, boll_E, l_inv, l_sq, l_strain, l_tension, l_slope, broken,
                         f_pos, half_beam, f_defl, f_reac, f_slope, f_h, f_mu, v_reg, tens, reac, f, l_work):
    """The integrator's form of :func:`mechanical_force`: **adds** the lines and fenders
    to ``f``, which holds ``F_exc[row] − C (x − x_ref)`` from :func:`hydrostatic_force`
    (the generated kernel calls both; same arithmetic as :func:`mechanical_force`, so the
    same result to the last bit), with the line constants of
    :func:`mooredsim.mooring.lines.line_tables` and the fender curve slopes
    (:func:`mooredsim.mooring.lines.curve_slopes`) precomputed; ``l_work`` the lines'
    scratch (≥ 7 per line, :func:`~mooredsim.mooring.lines.lines_sum_scalar`).

    Scalar replacement: the position, velocity, the rotation and ``ω = Tm η̇`` are read
    or formed once into local scalars (:func:`rotation_scalars`) and handed to
    :func:`~mooredsim.mooring.lines.lines_sum_scalar` /
    :func:`~mooredsim.mooring.fenders.fenders_sum_scalar` /
    :func:`~mooredsim.mooring.lines.add_generalised_scalar`, all inlined, so no rotation
    or Euler-rate matrix goes through memory; the products are those of the array form
    (``Tm``'s zero and unit entries multiplied as there), bit-identical.

    Returns the sines and cosines of the angles ``(sin φ, cos φ, sin θ, cos θ, sin ψ,
    cos ψ)`` (:func:`sincos`), which the integrators reuse for the sensor acceleration
    of the recorded step (:func:`sensor_point_acceleration`).

    The excitation and the stiffness are not arguments here: CPython compiles a call
    with more than 30 positional arguments as ``f(*args)`` (its stack-use guideline),
    which numba cannot inline ("Calling a closure with *args is unsupported"); the
    generated ``total_force_pre`` stays at 26.
    """
    x0 = x[0]
    y0 = x[1]
    z0 = x[2]
    sf, cf = sincos(x[3])
    st, ct = sincos(x[4])
    sp, cp = sincos(x[5])
    R00, R01, R02, R10, R11, R12, R20, R21, R22, sp, cp = rotation_from_sincos(sf, cf, st, ct, sp, cp)
    lx, ly, lz, lmx, lmy, lmz = lines_sum_scalar(x0, y0, z0, R00, R01, R02, R10, R11, R12, R20, R21, R22,
                                                 fair_B, boll_E, l_inv, l_sq, l_strain, l_tension, l_slope,
                                                 broken, tens, l_work)
    v3 = v[3]
    v4 = v[4]
    v5 = v[5]
    # ω = Tm η̇ with Tm = [[R00, −sψ, 0], [R10, cψ, 0], [R20, 0, 1]], products as in
    # fenders_sum_pre (the zero and unit entries kept: bit-identical without fast-math)
    wx = R00 * v3 + (-sp) * v4 + 0.0 * v5
    wy = R10 * v3 + cp * v4 + 0.0 * v5
    wz = R20 * v3 + 0.0 * v4 + 1.0 * v5
    fx, fy, fz, fmx, fmy, fmz = fenders_sum_scalar(x0, y0, z0, v[0], v[1], v[2], wx, wy, wz,
                                                   R00, R01, R02, R10, R11, R12, R20, R21, R22,
                                                   f_pos, half_beam, f_defl, f_reac, f_slope, f_h, f_mu, v_reg,
                                                   reac)
    add_generalised_scalar(R00, R10, R20, sp, cp, lx + fx, ly + fy, lz + fz, lmx + fmx, lmy + fmy, lmz + fmz, f)
    return sf, cf, st, ct, sp, cp


@numba.njit(cache=True, inline="always")
def memory_history(c, n, v_hist, G, hist):
    """History part of the trapezoidal memory convolution, ``hist`` (6,) in N / N·m.

    Stage ``c`` (0, 1, 2) is at ``t_n + c·dt/2``; ``G[c, j]`` (6×6, influenced ×
    radiating) multiplies the stored velocity ``v_hist[n − j]`` (weights from
    :func:`mooredsim.solver.radiation.convolution_weights`).  Velocities before t = 0 are
    zero (the run starts at rest in equilibrium).  The two mid-step RK4 stages share it.
    Dense 6×6 products, fully unrolled, summed in six register accumulators (no store in
    the lag loop, so the code does not depend on what the compiler can prove about
    aliasing in the surrounding kernel); summation order as ``Σ_j (Σ_k G v)``.
    """
    h0 = 0.0
    h1 = 0.0
    h2 = 0.0
    h3 = 0.0
    h4 = 0.0
    h5 = 0.0
    nk = G.shape[1]
    jmax = nk if n + 1 > nk else n + 1
    for j in range(jmax):
        row = n - j
        v0 = v_hist[row, 0]
        v1 = v_hist[row, 1]
        v2 = v_hist[row, 2]
        v3 = v_hist[row, 3]
        v4 = v_hist[row, 4]
        v5 = v_hist[row, 5]
        g = G[c, j]
        h0 += g[0, 0] * v0 + g[0, 1] * v1 + g[0, 2] * v2 + g[0, 3] * v3 + g[0, 4] * v4 + g[0, 5] * v5
        h1 += g[1, 0] * v0 + g[1, 1] * v1 + g[1, 2] * v2 + g[1, 3] * v3 + g[1, 4] * v4 + g[1, 5] * v5
        h2 += g[2, 0] * v0 + g[2, 1] * v1 + g[2, 2] * v2 + g[2, 3] * v3 + g[2, 4] * v4 + g[2, 5] * v5
        h3 += g[3, 0] * v0 + g[3, 1] * v1 + g[3, 2] * v2 + g[3, 3] * v3 + g[3, 4] * v4 + g[3, 5] * v5
        h4 += g[4, 0] * v0 + g[4, 1] * v1 + g[4, 2] * v2 + g[4, 3] * v3 + g[4, 4] * v4 + g[4, 5] * v5
        h5 += g[5, 0] * v0 + g[5, 1] * v1 + g[5, 2] * v2 + g[5, 3] * v3 + g[5, 4] * v4 + g[5, 5] * v5
    hist[0] = h0
    hist[1] = h1
    hist[2] = h2
    hist[3] = h3
    hist[4] = h4
    hist[5] = h5


@numba.njit(cache=True, inline="always")
def memory_convolution(c, v_stage, gs, hist, mu):
    """Memory force ``mu = hist + gs[c] · v_stage`` (the stage-velocity end of the trapezoid)."""
    for i in range(6):
        acc = hist[i]
        for k in range(6):
            acc += gs[c, i, k] * v_stage[k]
        mu[i] = acc


@numba.njit(cache=True, inline="always")
def memory_modal(z, v, md_f, md_io, mr_f, mr_io, md_D, mu, dz):
    """Radiation memory of the realisations in normalised real modal form.

    Complex pair ``b`` (``md_f[b] = σ ω c1 c2``, states ``z[2b]``, ``z[2b+1]``, input
    ``u = q̇[md_io[b, 0]]``): ``ż₁ = σ z₁ + ω z₂ + u``, ``ż₂ = −ω z₁ + σ z₂``, force
    ``c1 z₁ + c2 z₂`` on dof ``md_io[b, 1]``; real mode ``r`` (``mr_f[r] = λ c``, state
    ``z[2 n_p + r]``): ``ż = λ z + u``, force ``c z``; plus the feed-through ``md_D q̇``
    (rows absent when zero).  See :func:`mooredsim.solver.radiation.modal_blocks`.
    Sets ``mu`` (6,) (N, N·m) and ``dz[:2 n_p + n_r]``.  O(1) per state; the modes are
    sorted by influenced dof, so each dof's force is summed in a register.
    """
    for i in range(6):
        mu[i] = 0.0
    nb = md_f.shape[0]
    if nb > 0:
        cur = md_io[0, 1]
        acc = 0.0
        for b in range(nb):
            o = md_io[b, 1]
            if o != cur:
                mu[cur] += acc
                cur = o
                acc = 0.0
            u = v[md_io[b, 0]]
            w1 = z[2 * b]
            w2 = z[2 * b + 1]
            sg = md_f[b, 0]
            om = md_f[b, 1]
            dz[2 * b] = sg * w1 + om * w2 + u
            dz[2 * b + 1] = sg * w2 - om * w1
            acc += md_f[b, 2] * w1 + md_f[b, 3] * w2
        mu[cur] += acc
    nr = mr_f.shape[0]
    o2 = 2 * nb
    if nr > 0:
        cur = mr_io[0, 1]
        acc = 0.0
        for r in range(nr):
            o = mr_io[r, 1]
            if o != cur:
                mu[cur] += acc
                cur = o
                acc = 0.0
            w = z[o2 + r]
            dz[o2 + r] = mr_f[r, 0] * w + v[mr_io[r, 0]]
            acc += mr_f[r, 1] * w
        mu[cur] += acc
    for i in range(md_D.shape[0]):
        acc = 0.0
        for j in range(6):
            acc += md_D[i, j] * v[j]
        mu[i] += acc


@numba.njit(cache=True, inline="always")
def memory_state_space(z, v, A, B, C, D, order, rad, infl, off, mu, dz):
    """Radiation memory by state-space realisations, one per coupling.

    Coupling ``k`` maps the velocity of dof ``rad[k]`` to the force on dof ``infl[k]``:
    ``ż_k = A_k z_k + B_k q̇_rad``, ``μ_infl += C_k z_k + D_k q̇_rad``; its states are
    ``z[off[k]:off[k] + order[k]]``.  **Adds** to ``mu`` (6,) (after
    :func:`memory_modal`, for the couplings left dense) and writes ``dz``.
    """
    for k in range(order.shape[0]):
        r = order[k]
        o = off[k]
        u = v[rad[k]]
        acc = D[k] * u
        for a in range(r):
            s = B[k, a] * u
            for b in range(r):
                s += A[k, a, b] * z[o + b]
            dz[o + a] = s
            acc += C[k, a] * z[o + a]
        mu[infl[k]] += acc


@numba.njit(cache=True)
def pack_modes(cf, rad, seg):
    """Per-run work arrays of :func:`memory_modes_step` from the modes of
    :func:`mooredsim.solver.radiation.verlet_modes` (``vm_cf`` (n_m, 4) rows
    ``p q c̃1 c̃2``, ``vm_rad`` (n_m,), ``vm_seg`` (6, 2)): ``(w, rad_u, seg_u)`` with
    ``w`` (6 n_m,) one contiguous row ``p q c̃1 c̃2 s₁ s₂`` per mode, the states zero
    (the run starts at rest), and the indices as unsigned integers.

    Measured (47 study-case modes, 55,500 steps, one core): 8.5 → 6.0 ms against the
    separate coefficient (n_m, 4) and state (2 n_m,) arrays with signed indices —
    the flat row needs no stride multiplication, and unsigned indices spare numba's
    negative-index (wrap-around) fix-up on every access.
    """
    n = cf.shape[0]
    w = np.zeros(6 * n)
    rad_u = np.empty(n, np.uint64)
    for b in range(n):
        w[6 * b] = cf[b, 0]
        w[6 * b + 1] = cf[b, 1]
        w[6 * b + 2] = cf[b, 2]
        w[6 * b + 3] = cf[b, 3]
        rad_u[b] = rad[b]
    seg_u = np.empty((6, 2), np.uint64)
    for i in range(6):
        seg_u[i, 0] = seg[i, 0]
        seg_u[i, 1] = seg[i, 1]
    return w, rad_u, seg_u


@numba.njit(cache=True, inline="always")
def memory_modes_step(w, u, rad, seg, muz):
    """Advance the radiation modes of the verlet kernel over one step and set ``muz``
    (6,) to ``C s`` (N, N·m).

    Shifted, normalised form of :func:`mooredsim.solver.radiation.verlet_modes`, in the
    packed layout of :func:`pack_modes`: per mode (``w[6b:6b+6]`` = ``p q c̃1 c̃2 s₁ s₂``)
    ``s ← [[p, q], [−q, p]] s + (u, 0)`` with ``u = q̇_n[rad[b]]`` (the accepted
    velocity) and ``muz[i] += c̃1 s₁ + c̃2 s₂`` over the modes ``seg[i, 0]:seg[i, 1]``
    acting on dof i.  This is the exact first-order-hold step of each mode between
    ``q̇_n`` and the predicted ``q̇*_{n+1}`` (with the states corrected from ``q̇*_n`` to
    ``q̇_n`` first); the predicted velocity enters through the feed-through ``vm_H``
    (:func:`memory_feedthrough`).  11 floating-point operations per mode.
    """
    # unsigned loop variables throughout (a ``range`` over them is typed signed, and
    # numba then fixes up negative indices at every access): 5.7 → 5.4 ms in the
    # micro-benchmark of :func:`pack_modes`
    one = np.uint64(1)
    six = np.uint64(6)
    for i in range(6):
        acc = 0.0
        b = seg[i, 0]
        e = seg[i, 1]
        o = six * b
        while b < e:
            ua = u[rad[b]]
            p = w[o]
            q = w[o + one]
            c1 = w[o + np.uint64(2)]
            c2 = w[o + np.uint64(3)]
            w1 = w[o + np.uint64(4)]
            w2 = w[o + np.uint64(5)]
            n1 = p * w1 + q * w2 + ua
            n2 = p * w2 - q * w1
            w[o + np.uint64(4)] = n1
            w[o + np.uint64(5)] = n2
            acc += c1 * n1 + c2 * n2
            b += one
            o += six
        muz[i] = acc


@numba.njit(cache=True, inline="always")
def memory_dense_step(s, u, Phi, Gp, C, order, rad, infl, off, st, muz):
    """:func:`memory_modes_step` for the couplings left dense: ``s_k ← Φ_k s_k + Γ'_k u``
    (``st`` scratch of at least the largest order); **adds** ``C_k s_k`` to ``muz``."""
    for k in range(order.shape[0]):
        r = order[k]
        o = off[k]
        ua = u[rad[k]]
        for a in range(r):
            acc = Gp[k, a] * ua
            for b in range(r):
                acc += Phi[k, a, b] * s[o + b]
            st[a] = acc
        acc = 0.0
        for a in range(r):
            s[o + a] = st[a]
            acc += C[k, a] * st[a]
        muz[infl[k]] += acc


@numba.njit(cache=True, inline="always")
def memory_feedthrough(v, H, muz, mu):
    """``mu = muz + H q̇*`` (6,): the verlet kernel's memory force from the mode outputs
    ``muz`` (:func:`memory_modes_step`) and the feed-through ``H`` (6×6, N·s/m, the
    ``C Γ1`` of every mode plus the realisations' ``D``) on the predicted velocity."""
    for i in range(6):
        acc = muz[i]
        for j in range(6):
            acc += H[i, j] * v[j]
        mu[i] = acc


@numba.njit(cache=True, inline="always")
def memory_feedthrough_blocks(v, H, muz, mu):
    """:func:`memory_feedthrough` for ``H`` with the pattern of :func:`is_block_pattern`
    (structural zeros skipped, same order; bit-identical for finite operands)."""
    for i in range(0, 6, 2):
        mu[i] = ((muz[i] + H[i, 0] * v[0]) + H[i, 2] * v[2]) + H[i, 4] * v[4]
        mu[i + 1] = ((muz[i + 1] + H[i + 1, 1] * v[1]) + H[i + 1, 3] * v[3]) + H[i + 1, 5] * v[5]


@numba.njit(cache=True, inline="always")
def sensor_point_acceleration(sf, cf, st, ct, sp, cp, fd, td, pd, a0, a1, a2, a3, a4, a5, sx, sy, sz, out, row):
    """``out[row]`` (m/s², body axes): the acceleration ``Rᵀ(a_G + α × r + ω × (ω × r))``
    of the body point ``(sx, sy, sz)`` (m from the CoG) from the sines and cosines of roll
    (``sf``, ``cf``), pitch (``st``, ``ct``) and yaw (``sp``, ``cp``), the Euler-angle rates
    ``fd, td, pd`` (rad/s) and the CoG accelerations ``a0..a5`` (m/s², rad/s²) as scalars;
    the generated integrators call it at every recorded step
    (:func:`sensor_acceleration_body` for the formulas)."""
    R00 = cp * ct
    R01 = cp * st * sf - sp * cf
    R02 = cp * st * cf + sp * sf
    R10 = sp * ct
    R11 = sp * st * sf + cp * cf
    R12 = sp * st * cf - cp * sf
    R20 = -st
    R21 = ct * sf
    R22 = ct * cf
    # ω = c1 φ̇ + c2 θ̇ + c3 ψ̇
    c1x = cp * ct
    c1y = sp * ct
    c1z = -st
    c2x = -sp
    c2y = cp
    omx = c1x * fd + c2x * td
    omy = c1y * fd + c2y * td
    omz = c1z * fd + pd
    # ċ1 = ψ̇ ∂c1/∂ψ + θ̇ ∂c1/∂θ, ċ2 = ψ̇ ∂c2/∂ψ
    d1x = pd * (-sp * ct) + td * (-cp * st)
    d1y = pd * (cp * ct) + td * (-sp * st)
    d1z = td * (-ct)
    d2x = pd * (-cp)
    d2y = pd * (-sp)
    alx = c1x * a3 + c2x * a4 + d1x * fd + d2x * td
    aly = c1y * a3 + c2y * a4 + d1y * fd + d2y * td
    alz = c1z * a3 + a5 + d1z * fd
    rx = R00 * sx + R01 * sy + R02 * sz
    ry = R10 * sx + R11 * sy + R12 * sz
    rz = R20 * sx + R21 * sy + R22 * sz
    wrx = omy * rz - omz * ry
    wry = omz * rx - omx * rz
    wrz = omx * ry - omy * rx
    apx = a0 + (aly * rz - alz * ry) + (omy * wrz - omz * wry)
    apy = a1 + (alz * rx - alx * rz) + (omz * wrx - omx * wrz)
    apz = a2 + (alx * ry - aly * rx) + (omx * wry - omy * wrx)
    out[row, 0] = R00 * apx + R10 * apy + R20 * apz
    out[row, 1] = R01 * apx + R11 * apy + R21 * apz
    out[row, 2] = R02 * apx + R12 * apy + R22 * apz


@numba.njit(cache=True, inline="always")
def sensor_row_acceleration(sf, cf, st, ct, sp, cp, v, a, n, sx, sy, sz, out):
    """Row ``n`` of :func:`sensor_acceleration_body` from the sines and cosines of its
    roll (``sf``, ``cf``), pitch (``st``, ``ct``) and yaw (``sp``, ``cp``): ``out[n]``
    (m/s², body axes) for the body point ``(sx, sy, sz)`` (m from the CoG);
    :func:`sensor_point_acceleration` on row ``n`` of ``v`` and ``a``."""
    sensor_point_acceleration(sf, cf, st, ct, sp, cp, v[n, 3], v[n, 4], v[n, 5],
                              a[n, 0], a[n, 1], a[n, 2], a[n, 3], a[n, 4], a[n, 5], sx, sy, sz, out, n)


@numba.njit(cache=True)
def sensor_acceleration_body(x, v, a, sensor_B, out):
    """Kinematic acceleration of the body point ``sensor_B`` (m, from the CoG) in body
    axes, for every row of ``x``, ``v``, ``a`` (n, 6): ``out`` (n, 3) in m/s².

    ``a_P = a_G + α × r + ω × (ω × r)`` with ``r = R s_B``, ``ω = T η̇``,
    ``α = T η̈ + Ṫ η̇`` (``Ṫ`` from the columns ``Rz Ry x̂``, ``Rz ŷ`` of ``T``), returned
    as ``Rᵀ a_P``.  Rows with NaN give NaN.  Angles through :func:`sincos`.
    """
    sx = sensor_B[0]
    sy = sensor_B[1]
    sz = sensor_B[2]
    for n in range(x.shape[0]):
        sf, cf = sincos(x[n, 3])
        st, ct = sincos(x[n, 4])
        sp, cp = sincos(x[n, 5])
        sensor_row_acceleration(sf, cf, st, ct, sp, cp, v, a, n, sx, sy, sz, out)


@numba.njit(cache=True, inline="always")
def solve6(J, b, x):
    """Solve ``J x = b`` for a 6×6 ``J`` by Gaussian elimination with partial pivoting
    (``J`` and ``b`` are overwritten); False when a pivot is zero or not finite (singular
    or non-finite system), x then undefined."""
    n = 6
    for k in range(n):
        p = k
        big = abs(J[k, k])
        for i in range(k + 1, n):
            if abs(J[i, k]) > big:
                big = abs(J[i, k])
                p = i
        if not (big > 0.0 and big < np.inf):
            return False
        if p != k:
            for j in range(n):
                t = J[k, j]
                J[k, j] = J[p, j]
                J[p, j] = t
            t = b[k]
            b[k] = b[p]
            b[p] = t
        for i in range(k + 1, n):
            m = J[i, k] / J[k, k]
            if m != 0.0:
                for j in range(k, n):
                    J[i, j] -= m * J[k, j]
                b[i] -= m * b[k]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= J[i, j] * x[j]
        x[i] = acc / J[i, i]
        if not np.isfinite(x[i]):
            return False
    return True


@numba.njit(cache=True)
def column_mean(a, k0):
    """``a[k0:].mean(axis=0)`` of a C-contiguous (rows, columns) float64 array: per
    column the rows summed from 0 in increasing order, then divided by their number —
    the order of numpy's axis-0 reduction of such an array, so the same numbers to the
    last bit (tested against numpy), in one pass instead of one numpy inner loop of
    ``columns`` elements per row (2.4 → 0.4 ms on a 3-h excitation, one core)."""
    n, c = a.shape
    s = np.zeros(c)
    for i in range(k0, n):
        for j in range(c):
            s[j] += a[i, j]
    for j in range(c):
        s[j] = s[j] / (n - k0)
    return s


@numba.njit(cache=True)
def ramp_excitation(force, mean, half_dt, ramp_s, out):
    """``out = mean + r(t) (force − mean)`` on the grid ``t_k = k·half_dt`` (s), with the
    cosine ramp ``r = ½(1 − cos(π t / ramp_s))`` for ``t < ramp_s`` and 1 after (N, N·m)."""
    for k in range(force.shape[0]):
        t = k * half_dt
        r = 1.0
        if ramp_s > 0.0 and t < ramp_s:
            r = 0.5 * (1.0 - np.cos(np.pi * t / ramp_s))
        for i in range(force.shape[1]):
            out[k, i] = mean[i] + r * (force[k, i] - mean[i])
