"""Infragravity (long) waves: bound set-down under wave groups, and free long waves.

Bound long waves (Longuet-Higgins & Stewart 1962, *Radiation stress and mass
transport in gravity waves, with application to 'surf beats'*, J. Fluid Mech. 13;
1964, Deep-Sea Res. 11): under a group of local energy E = ½ ρ g |B|² (B the complex
envelope of the first-order elevation η = Re[B e^{−iω t}]) the mean level is set down by

    η_b = −S_xx / (ρ (g h − c_g²)),   S_xx = E (2n − ½),   n = c_g / c,

i.e. ``η_b = −g (2n − ½) |B|² / (2 (g h − c_g²))``.  With frequency-dependent
coefficients w_j = g (2n_j − ½) / (2 (g h − c_{g,j}²)) (m⁻¹) the envelope square is
evaluated, like Newman's drift, as one FFT:

    η_b(t) = −|Σ_j A_j √w_j e^{−iω_j t}|²  − (its time mean),

so the pair (i, j) carries √(w_i w_j), which tends to the LHS value for a narrow band.
The time-mean set-down is removed (it is a constant offset absorbed in the hour's sea
level).  This is the unidirectional envelope form: every component contributes as if
travelling with the group; the directional reduction of Sand (1982, *Long wave problems
in laboratory models*, J. Waterway Port Coastal Ocean Div. ASCE 108) is not included,
so the set-down is an upper estimate for spread seas.

Forces: the set-down's Fourier components at Ω_m (difference frequencies, 0 < f ≤
``f_max_hz``) travel with the mean wave direction β̄ (energy-weighted vector mean of the
components) at the bound wavenumber K = Ω / c_g(ω_p).  The force of a bound component is
taken as that of a free wave of the same wavenumber and direction, X(ω_eq(K), β̄) with
ω_eq = √(g K tanh K h) (the hull feels the pressure pattern's wavelength; the
dynamic part of the pressure of a bound wave differs, an approximation), and below the
database's smallest ω the long-wave limit of :mod:`mooredsim.forcing.synthesis` in K.

Directional double sum (``method="sand"``): Sand (1982) evaluates the bound long wave
of every pair of components (ω_i < ω_j, directions θ_i, θ_j) with Hasselmann's (1962,
*On the non-linear energy transfer in a gravity-wave spectrum*, J. Fluid Mech. 12,
Eqs. 4.2–4.4) second-order interaction coefficient; in the form used by SWASH
(Rijnsdorp et al.) with ω₁ = ω_j, ω₂ = −ω_i, k₁ = k_j, k₂ = k_i,
cos Δ = cos(θ_j − θ_i + π), k₃ = |k_j − k_i| (vector), Ω = ω₁ + ω₂:

    D_p = Ω ((ω₁ω₂)²/g² − k₁k₂ cos Δ) − ½ (ω₁ k₂²/cosh²(k₂h) + ω₂ k₁²/cosh²(k₁h)),
    T₁ = D_p g Ω / (ω₁ω₂) / (g k₃ tanh(k₃h) − Ω²),
    T₂ = −g k₁k₂ cos Δ / (2ω₁ω₂) + ½ (ω₁² + ω₁ω₂ + ω₂²) / g,
    η_b = Re Σ_{i<j} (T₁ + T₂) A_j A_i* e^{−iΩ t},

each pair travelling in the direction of k_j − k_i with wavenumber k₃ and forced like a
free wave of that wavenumber, X(ω_eq(k₃), θ₃).  For θ_i = θ_j and Ω → 0 it tends to the LHS coefficient
(checked to 1e-5 in the tests); directional spreading reduces it strongly.  Only the
components holding ``keep_variance`` of the variance enter the double sum.

Free long waves: a separate wave system with its own JONSWAP spectrum restricted to
the long-wave band (its Hm0 is the band's 4 √m0), direction and spreading, random
stream 3, forced exactly like first-order waves.
"""

from __future__ import annotations

import numba
import numpy as np

from ..conventions import nautical_to_beta
from . import spectra as _sp
from . import synthesis as _syn


def lhs_coefficient(omega, depth: float, g: float = 9.81):
    """w(ω) = g (2n − ½) / (2 (g h − c_g²)) in 1/m (0 in deep water)."""
    om = np.asarray(omega, dtype=float)
    if not np.isfinite(depth):
        return np.zeros_like(om)
    k = _sp.wavenumber(om, depth, g)
    cg = _sp.group_velocity(om, depth, g)
    with np.errstate(divide="ignore", invalid="ignore"):
        n = np.where(k > 0, cg * k / om, 1.0)
    return g * (2.0 * n - 0.5) / (2.0 * (g * depth - cg**2))


def _bound_coefficients(wf: "_syn.WaveField", f_max_hz: float):
    """(bins m, complex coefficients c_m) with η_b(t) = Re Σ c_m e^{−iΩ_m t}."""
    import scipy.fft  # lazy: a catalog job imports no scipy
    w = lhs_coefficient(wf.omega, wf.depth, wf.g)
    c = wf._shift(wf.complex_amplitude * np.sqrt(w))
    y = np.zeros(wf.n_fft, dtype=complex)
    y[wf.index] = c
    z = scipy.fft.fft(y)  # full period n_fft: |z|² is exactly periodic
    p = -np.abs(z) ** 2
    spec = scipy.fft.rfft(p)
    m_max = min(int(np.floor(f_max_hz / wf.df + 1e-9)), wf.n_fft // 2 - 1)
    m = np.arange(1, m_max + 1)
    return m, 2.0 * np.conj(spec[m]) / wf.n_fft


def _series(m, coeff, n_fft: int, n_time: int):
    import scipy.fft  # lazy: a catalog job imports no scipy
    coeff = np.asarray(coeff)
    y = np.zeros((n_fft // 2 + 1,) + coeff.shape[1:], dtype=complex)
    y[m] = np.conj(coeff) * (n_fft / 2.0)
    return scipy.fft.irfft(y, n=n_fft, axis=0)[:n_time]


def bound_elevation(wf: "_syn.WaveField", f_max_hz: float = 1.0 / 25.0) -> np.ndarray:
    """Bound long-wave elevation η_b(t) (m, zero mean) at the CoG, band 0 < f ≤ ``f_max_hz``."""
    if wf.omega.size == 0:
        return np.zeros(wf.n_time)
    m, c = _bound_coefficients(wf, f_max_hz)
    return _series(m, c, wf.n_fft, wf.n_time)


def equivalent_omega(k, depth: float, g: float = 9.81):
    """ω (rad/s) of the free wave of wavenumber ``k`` (rad/m): √(g k tanh k h)."""
    k = np.asarray(k, dtype=float)
    return np.sqrt(g * k * (np.tanh(k * depth) if np.isfinite(depth) else 1.0))


def mean_direction(wf: "_syn.WaveField") -> float:
    """Energy-weighted vector-mean propagation direction β̄ (rad) of the components."""
    z = np.sum(wf.amplitude**2 * np.exp(1j * wf.beta))
    return float(np.mod(np.angle(z), 2 * np.pi))


def peak_omega(wf: "_syn.WaveField") -> float:
    """ω (rad/s) of the largest component amplitude."""
    return float(wf.omega[np.argmax(wf.amplitude)])


def bound_long_wave_excitation(wf: "_syn.WaveField", tf: "_syn.TransferFunction",
                               f_max_hz: float = 1.0 / 25.0) -> np.ndarray:
    """Force (n_time, 6) of the bound long waves of ``wf`` (N, N·m)."""
    if wf.omega.size == 0:
        return np.zeros((wf.n_time, len(tf.dofs)))
    m, c = _bound_coefficients(wf, f_max_hz)
    om = 2 * np.pi * m * wf.df
    beta = np.full(m.size, mean_direction(wf))
    k_bound = om / float(_sp.group_velocity(np.array([peak_omega(wf)]), wf.depth, wf.g)[0])
    x = tf(equivalent_omega(k_bound, wf.depth, wf.g), beta, k=k_bound)
    return _series(m, c[:, None] * x, wf.n_fft, wf.n_time)


def free_long_wave_field(ctx, params: dict) -> "_syn.WaveField":
    """The free long-wave components (random stream 3), cached in ``ctx.cache``."""
    key = "free_long_wave_field"
    if key in ctx.cache:
        return ctx.cache[key]
    _, g = _syn.constants(ctx)
    depth = _syn.hour_depth(ctx)
    dm = params.get("dm_deg")
    if dm is None:
        parts = [p for p in (ctx.hour.get("partitions") or []) if (p.get("hm0_m") or 0) > 0]
        if not parts:
            raise ValueError("free_long_waves.dm_deg: not given and the hour has no wave "
                             "partition to take the direction from")
        dm = parts[0]["dm_deg"]
    f_min, f_max = float(params["f_min_hz"]), float(params["f_max_hz"])
    if not 0 <= f_min < f_max:
        raise ValueError(f"free_long_waves: need 0 <= f_min_hz < f_max_hz, got {f_min}, {f_max}")
    part = _sp.Partition(beta_mean=float(nautical_to_beta(float(dm), _syn.orientation_deg(ctx))),
                         spread=float(np.deg2rad(params["spread_deg"])), hm0=float(params["hm0_m"]),
                         tp=float(params["tp_s"]), gamma=float(params["gamma"]), shape="jonswap",
                         depth=depth, g=g)
    wf = _syn.build_wave_field([part], ctx.time, ctx.rng(_syn.STREAM_FREE_LONG_WAVES),
                               f_max_hz=f_max, f_min_hz=f_min, depth=depth, g=g,
                               band_m0=float(params["hm0_m"]) ** 2 / 16.0, label="free long waves")
    ctx.cache[key] = wf
    return wf


def hasselmann_difference(w_lo, w_hi, th_lo, th_hi, depth: float, g: float = 9.81):
    """Difference-frequency elevation coefficient (1/m), bound direction (rad), k₃ (rad/m).

    For pairs of components ω_lo < ω_hi (rad/s) travelling to θ_lo, θ_hi (rad) in water
    of depth ``depth`` (m): η_b = Re[D A_hi A_lo* e^{−i(ω_hi − ω_lo)t}] (Hasselmann 1962,
    Eqs. 4.2–4.4; see the module doc).
    """
    if not np.isfinite(depth):
        raise ValueError("bound long waves (sand): a finite water depth is required")
    w_lo, w_hi = np.asarray(w_lo, float), np.asarray(w_hi, float)
    k_lo = _sp.wavenumber(w_lo, depth, g)
    k_hi = _sp.wavenumber(w_hi, depth, g)
    o1, o2 = w_hi, -w_lo
    cosd = np.cos(th_hi - th_lo + np.pi)
    kx = k_hi * np.cos(th_hi) - k_lo * np.cos(th_lo)
    ky = k_hi * np.sin(th_hi) - k_lo * np.sin(th_lo)
    k3 = np.hypot(kx, ky)
    om = o1 + o2
    dp = om * ((o1 * o2) ** 2 / g**2 - k_hi * k_lo * cosd) - 0.5 * (
        o1 * k_lo**2 / np.cosh(np.minimum(k_lo * depth, 700.0)) ** 2
        + o2 * k_hi**2 / np.cosh(np.minimum(k_hi * depth, 700.0)) ** 2)
    t1 = dp * g * om / (o1 * o2) / (g * k3 * np.tanh(k3 * depth) - om**2)
    t2 = -g * k_hi * k_lo * cosd / (2 * o1 * o2) + 0.5 * (o1**2 + o1 * o2 + o2**2) / g
    return t1 + t2, np.arctan2(ky, kx), k3


@numba.njit(cache=True)
def _sand_kernel(bins, omega, k, beta, amp, keep, m_max, depth, g, om_grid, b_grid, vals, expo, k0,
                 with_force, out_eta, out_f):
    """Accumulate Hasselmann pair terms per difference bin (pure; see :func:`sand_bound`)."""
    n = keep.size
    nw = om_grid.size
    nb = b_grid.size
    nd = vals.shape[2]
    two_pi = 2.0 * np.pi
    cb = np.cos(beta)
    sb = np.sin(beta)
    sech2 = np.empty(omega.size)
    for q in range(omega.size):
        sech2[q] = 1.0 / np.cosh(min(k[q] * depth, 700.0)) ** 2
    for ii in range(n):
        i = keep[ii]
        for jj in range(ii + 1, n):
            j = keep[jj]
            m = bins[j] - bins[i]
            if m > m_max:
                break
            o1 = omega[j]
            o2 = -omega[i]
            cosd = -(cb[j] * cb[i] + sb[j] * sb[i])
            kx = k[j] * cb[j] - k[i] * cb[i]
            ky = k[j] * sb[j] - k[i] * sb[i]
            k3 = np.sqrt(kx * kx + ky * ky)
            om = o1 + o2
            dp = om * ((o1 * o2) ** 2 / g**2 - k[j] * k[i] * cosd) - 0.5 * (
                o1 * k[i] ** 2 * sech2[i] + o2 * k[j] ** 2 * sech2[j])
            t1 = dp * g * om / (o1 * o2) / (g * k3 * np.tanh(k3 * depth) - om * om)
            t2 = -g * k[j] * k[i] * cosd / (2.0 * o1 * o2) + 0.5 * (o1 * o1 + o1 * o2 + o2 * o2) / g
            c = (t1 + t2) * amp[j] * np.conj(amp[i])
            out_eta[m] += c
            if not with_force:
                continue
            th = np.arctan2(ky, kx) % two_pi
            om_eq = np.sqrt(g * k3 * np.tanh(k3 * depth))  # free wave of the same wavenumber
            oc = min(max(om_eq, om_grid[0]), om_grid[nw - 1])
            a = min(max(np.searchsorted(om_grid, oc) - 1, 0), nw - 2)
            wo = (oc - om_grid[a]) / (om_grid[a + 1] - om_grid[a])
            b = min(max(np.searchsorted(b_grid, th, side="right") - 1, 0), nb - 2)
            wb = (th - b_grid[b]) / (b_grid[b + 1] - b_grid[b])
            below = om_eq < om_grid[0]
            scale_k = min(k3, k0) / k0
            w00 = (1 - wo) * (1 - wb)
            w01 = (1 - wo) * wb
            w10 = wo * (1 - wb)
            w11 = wo * wb
            for q in range(nd):
                x = w00 * vals[a, b, q] + w01 * vals[a, b + 1, q] + w10 * vals[a + 1, b, q] \
                    + w11 * vals[a + 1, b + 1, q]
                if below:
                    x = x * scale_k ** expo[q]
                out_f[m, q] += c * x


def sand_bound(wf: "_syn.WaveField", tf: "_syn.TransferFunction | None", f_max_hz: float = 1.0 / 25.0,
               keep_variance: float = 0.999):
    """Directional bound long waves: (η_b (n_time,) m, F (n_time, 6) N/N·m or None).

    Components are kept, largest first, until they hold ``keep_variance`` of the variance.
    """
    m_max = min(int(np.floor(f_max_hz / wf.df + 1e-9)), wf.n_fft // 2 - 1)
    nd = 6 if tf is None else len(tf.dofs)
    if wf.omega.size < 2:
        return np.zeros(wf.n_time), (None if tf is None else np.zeros((wf.n_time, nd)))
    if not np.isfinite(wf.depth):
        raise ValueError("bound long waves (sand): a finite water depth is required")
    e = wf.amplitude**2
    order = np.argsort(e)[::-1]
    n_keep = int(np.searchsorted(np.cumsum(e[order]) / e.sum(), keep_variance) + 1)
    keep = np.sort(order[: min(n_keep, e.size)]).astype(np.int64)
    k = _sp.wavenumber(wf.omega, wf.depth, wf.g)
    a = wf._shift(wf.complex_amplitude).astype(np.complex128)
    out_eta = np.zeros(m_max + 1, dtype=np.complex128)
    if tf is None:
        grids = (np.array([1.0, 2.0]), np.array([0.0, 2 * np.pi]), np.zeros((2, 2, 1), np.complex128),
                 np.zeros(1), 1.0)
    else:
        k0 = float(_sp.wavenumber(np.array([tf.omega_min]), tf.depth, tf.g)[0])
        grids = (tf.omega, tf.beta, np.ascontiguousarray(tf.values, dtype=np.complex128),
                 np.ascontiguousarray(tf.exponent, dtype=float), k0)
    out_f = np.zeros((m_max + 1, grids[2].shape[2]), dtype=np.complex128)
    _sand_kernel(wf.index.astype(np.int64), wf.omega, k, wf.beta, a, keep, m_max, float(wf.depth),
                 float(wf.g), grids[0], grids[1], grids[2], grids[3], grids[4], tf is not None,
                 out_eta, out_f)
    mm = np.arange(1, m_max + 1)
    eta = _series(mm, out_eta[1:], wf.n_fft, wf.n_time)
    if tf is None:
        return eta, None
    force = np.zeros((wf.n_time, nd))
    force[:, tf.present] = _series(mm, out_f[1:], wf.n_fft, wf.n_time)
    return eta, force
