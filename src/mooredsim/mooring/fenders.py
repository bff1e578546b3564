"""Compression-only fenders with hysteresis and face friction: numba force functions.

Geometry (docs/conventions.md): the fender face of fender ``j`` is the plane
``y_E = y_face`` through the point ``fender_pos_E[j] = (x_f, y_face, z_f)``; the ship's
starboard hull side is the body plane ``y_B = −half_beam``.  The contact point is the
point of the hull side plane at the fender's position: with ``p = Rᵀ (P_f − r_G)`` the
fender centre in body coordinates, ``c_B = (p_x, −half_beam, p_z)`` and
``c_E = r_G + R c_B``.  The deflection is the penetration of the hull side through the
fender face, ``δ = y_face − c_E,y`` (positive in compression).  The fender's z position
(``z_f``) therefore sets the lever arm of its reaction in roll, and ``x_f`` in yaw.

Reaction (positive in compression, pushing the ship in ``+y_E``):

* loading curve ``R₀(δ)`` from the deflection→reaction table (linear between points,
  linear beyond the last point: the steep end of an SPC/cylindrical curve stands for
  bottoming out); ``R = 0`` for ``δ ≤ 0`` (no tension);
* hysteresis: on unloading the reaction is ``(1 − h) R₀`` (no standard
  model exists), switched on the sign of the deflection rate ``δ̇`` and regularised so the
  right-hand side stays continuous:
  ``R = R₀ [1 − h · ½(1 − tanh(δ̇ / v_reg))]`` — loading (δ̇ ≫ v_reg) gives ``R₀``,
  unloading ``(1 − h) R₀``, and a fender at rest sits halfway, ``(1 − h/2) R₀``;
* friction on the face, regularised Coulomb (AQWA's ``F = μR`` without stiction,
  smoothed, as in AQWA's F = μR with a tanh sign), vector form on the tangential velocity
  ``v_t = (v_c,x, v_c,z)`` of the contact point:
  ``F_t = −μ R tanh(|v_t| / v_reg) v_t / |v_t|``.

The contact velocity is ``v_c = ṙ_G + ω × (c_E − r_G)`` with ``ω = T η̇`` (Euler-rate
matrix).  Force ``F = (F_t,x, R, F_t,z)`` at ``c_E``; generalised moments ``Tᵀ (c − r_G) × F``
as for the lines.  Units: m, m/s, N.
"""

from __future__ import annotations

import numba
import numpy as np

from .lines import add_generalised, curve_eval, curve_slopes


#: 2^k, k = 0..63, for the scaling step of :func:`tanh_inline` (exact powers of two)
_POW2 = np.array([2.0 ** k for k in range(64)])
# ln 2 split for the Cody–Waite reduction (fdlibm's e_exp.c / s_expm1.c constants: the
# high part has 32 trailing zero bits, so k·LN2_HI is exact for the k used here)
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e+00
_ROUND = 6755399441055744.0  # 1.5 · 2⁵²
# Taylor coefficients 1/(m+2)!, m = 0..11, of (expm1(r) − r)/r²
_E0, _E1, _E2, _E3, _E4, _E5, _E6, _E7, _E8, _E9, _E10, _E11 = (
    1.0 / 2.0, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0, 1.0 / 720.0, 1.0 / 5040.0, 1.0 / 40320.0, 1.0 / 362880.0,
    1.0 / 3628800.0, 1.0 / 39916800.0, 1.0 / 479001600.0, 1.0 / 6227020800.0)


@numba.njit(cache=True, inline="always")
def tanh_inline(x):
    """``tanh(x)`` in plain arithmetic (no libm call): within 3 ulp of ``numpy.tanh``
    (measured max relative difference 4.4e-16 over [−20, 20] and |x| ≤ 1e-3,
    ``tests/test_mooring_forces.py``); odd (``tanh(−x) = −tanh(x)``, ``tanh(±0) = +0``);
    ±1 for ``|x| > 19.1``, where tanh rounds to ±1 in double precision
    (1 − tanh(19.1) ≈ 5e-17 < ulp/2).

    ``tanh a = E / (E + 2)`` with ``E = expm1(2a)``, ``a = |x|`` (no cancellation for
    small a, as E is computed with a small relative error); ``expm1`` by the
    Cody–Waite reduction ``2a = k ln2 + r``, ``|r| ≤ ln2/2`` (Cody & Waite 1980,
    *Software Manual for the Elementary Functions*, ch. 6; ``ln2`` split as in fdlibm),
    ``expm1(r)`` by its Taylor polynomial to r¹³ (truncation < r¹⁴/14! ≈ 4e-18 at
    |r| = ln2/2, in Estrin's scheme to shorten the dependency chain; Muller 2006,
    *Elementary Functions*, §5.1) and ``expm1(2a) = 2ᵏ expm1(r) + (2ᵏ − 1)``.

    Why: the two libm ``tanh`` calls of a fender in contact were ≈ 5 ms of a 37-ms
    3-h run (the calls also force the live floating-point registers to be saved, all
    being caller-saved); this form costs 39 ns per dependent call against 72 ns (micro-benchmark, one core).
    """
    a = abs(x)
    if a > 19.1:
        return 1.0 if x > 0.0 else -1.0
    y = a + a
    # k = nearest integer to y / ln2 by the 1.5·2⁵² rounding constant (two additions,
    # shorter than a float→int→float round trip; exact for y / ln2 < 2⁵¹)
    fk = (y * _INV_LN2 + _ROUND) - _ROUND
    k = int(fk)
    r = (y - fk * _LN2_HI) - fk * _LN2_LO
    r2 = r * r
    r4 = r2 * r2
    q0 = (_E0 + _E1 * r) + (_E2 + _E3 * r) * r2
    q1 = (_E4 + _E5 * r) + (_E6 + _E7 * r) * r2
    q2 = (_E8 + _E9 * r) + (_E10 + _E11 * r) * r2
    em1r = (r + r2 * q0) + (r2 * r4) * (q1 + r4 * q2)
    pk = _POW2[k]
    em1 = pk * em1r + (pk - 1.0)
    t = em1 / (em1 + 2.0)
    return -t if x < 0.0 else t


@numba.njit(cache=True, inline="always")
def fenders_sum(pos, vel, R, Tm, fpos_E, half_beam, defl, reac, hyst, mu, v_reg, reac_out):
    """:func:`fenders_sum_pre` with the curve slopes computed here (allocates; for the
    equilibrium solver and tests — the integrator computes them once per run)."""
    return fenders_sum_pre(pos, vel, R, Tm, fpos_E, half_beam, defl, reac, curve_slopes(defl, reac), hyst, mu,
                           v_reg, reac_out)


@numba.njit(cache=True, inline="always")
def fenders_sum_pre(pos, vel, R, Tm, fpos_E, half_beam, defl, reac, slope, hyst, mu, v_reg, reac_out):
    """Resultant of all fenders: ``(fx, fy, fz, mx, my, mz)``, force (N) and moment about
    G in earth axes (N·m); writes the reactions to ``reac_out`` (N).  ``slope`` the
    segment slopes of the curves (:func:`mooredsim.mooring.lines.curve_slopes`); the
    other arguments as :func:`fenders_force`.  :func:`fenders_sum_scalar` with the
    position, ``R`` and the angular velocity ``ω = Tm η̇`` formed from the arrays.
    """
    wx = Tm[0, 0] * vel[3] + Tm[0, 1] * vel[4] + Tm[0, 2] * vel[5]
    wy = Tm[1, 0] * vel[3] + Tm[1, 1] * vel[4] + Tm[1, 2] * vel[5]
    wz = Tm[2, 0] * vel[3] + Tm[2, 1] * vel[4] + Tm[2, 2] * vel[5]
    return fenders_sum_scalar(pos[0], pos[1], pos[2], vel[0], vel[1], vel[2], wx, wy, wz,
                              R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2], R[2, 0], R[2, 1], R[2, 2],
                              fpos_E, half_beam, defl, reac, slope, hyst, mu, v_reg, reac_out)


@numba.njit(cache=True, inline="always")
def fenders_sum_scalar(x0, y0, z0, vx0, vy0, vz0, wx, wy, wz, R00, R01, R02, R10, R11, R12, R20, R21, R22,
                       fpos_E, half_beam, defl, reac, slope, hyst, mu, v_reg, reac_out):
    """:func:`fenders_sum_pre` with scalars for the CoG position ``(x0, y0, z0)`` (m,
    earth frame E), its velocity ``(vx0, vy0, vz0)`` (m/s), the angular velocity
    ``ω = (wx, wy, wz)`` (rad/s, earth axes) and the rotation ``R`` (body→earth, entries
    ``Rij``), which the generated kernel keeps in registers
    (:func:`mooredsim.solver.kernel.rotation_scalars`).

    A fender out of contact (δ ≤ 0) is left after its deflection alone (two dot
    products); the contact velocity, curve, hysteresis and friction are evaluated only
    in contact.  Sums are kept in local scalars.
    """
    n = fpos_E.shape[0]
    sfx = 0.0
    sfy = 0.0
    sfz = 0.0
    smx = 0.0
    smy = 0.0
    smz = 0.0
    cby = -half_beam
    inv_vreg = 1.0 / v_reg
    for j in range(n):
        dxg = fpos_E[j, 0] - x0
        dyg = fpos_E[j, 1] - y0
        dzg = fpos_E[j, 2] - z0
        # body coordinates of the fender centre (Rᵀ d); hull-side point below it
        pbx = R00 * dxg + R10 * dyg + R20 * dzg
        pbz = R02 * dxg + R12 * dyg + R22 * dzg
        ry = R10 * pbx + R11 * cby + R12 * pbz
        delta = fpos_E[j, 1] - (y0 + ry)
        if delta <= 0.0:
            reac_out[j] = 0.0
            continue
        rx = R00 * pbx + R01 * cby + R02 * pbz
        rz = R20 * pbx + R21 * cby + R22 * pbz
        vcx = vx0 + wy * rz - wz * ry
        vcy = vy0 + wz * rx - wx * rz
        vcz = vz0 + wx * ry - wy * rx
        r0 = curve_eval(delta, j, defl, reac, slope)
        if r0 < 0.0:
            r0 = 0.0
        ddot = -vcy
        rn = r0
        if hyst[j] != 0.0:
            rn = r0 * (1.0 - hyst[j] * 0.5 * (1.0 - tanh_inline(ddot * inv_vreg)))
        reac_out[j] = rn
        if mu[j] == 0.0:
            g = 0.0
        else:
            vt = np.sqrt(vcx * vcx + vcz * vcz)
            if vt > 1e-12 * v_reg:
                g = mu[j] * rn * tanh_inline(vt * inv_vreg) / vt
            else:
                g = mu[j] * rn * inv_vreg
        fx = -g * vcx
        fy = rn
        fz = -g * vcz
        sfx += fx
        sfy += fy
        sfz += fz
        smx += ry * fz - rz * fy
        smy += rz * fx - rx * fz
        smz += rx * fy - ry * fx
    return sfx, sfy, sfz, smx, smy, smz


@numba.njit(cache=True, inline="always")
def fenders_force(pos, vel, R, Tm, fpos_E, half_beam, defl, reac, hyst, mu, v_reg, reac_out, f_out):
    """Add the generalised force of all fenders to ``f_out`` (6,); write reactions (N).

    ``pos``/``vel`` (6,) state; ``R``, ``Tm`` rotation and Euler-rate matrices;
    ``fpos_E`` (n, 3); ``defl``/``reac`` (n, q) tables; ``hyst``/``mu`` (n,); ``v_reg`` m/s.
    """
    fx, fy, fz, mx, my, mz = fenders_sum(pos, vel, R, Tm, fpos_E, half_beam, defl, reac, hyst, mu, v_reg, reac_out)
    add_generalised(Tm, fx, fy, fz, mx, my, mz, f_out)


def check_fenders(system) -> None:
    """Raise ``ValueError`` naming the fender when its data are unusable."""
    from .lines import check_curves

    check_curves(system.fender_names, system.fender_deflection, system.fender_reaction, "fender", monotone=False)
    for j, name in enumerate(system.fender_names):
        h = float(system.fender_hysteresis[j])
        if not 0.0 <= h < 1.0:
            raise ValueError(f"fender {name!r}: hysteresis must be in [0, 1), got {h}")
        if not system.fender_mu[j] >= 0.0:
            raise ValueError(f"fender {name!r}: friction coefficient must be ≥ 0, got {system.fender_mu[j]}")
    if not system.fender_v_reg > 0.0:
        raise ValueError(f"fender_v_reg must be > 0 m/s, got {system.fender_v_reg}")
    if not system.half_beam > 0.0:
        raise ValueError(f"half_beam must be > 0 m, got {system.half_beam}")
