"""Radiation retardation (memory) functions and the frequency-domain consistency check.

Cummins (1962) equation: the radiation force is ``−A∞ ẍ − ∫₀ᵗ K(t − τ) ẋ(τ) dτ``, with
Ogilvie's (1964) relations

    K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω,
    A(ω) = A∞ − (1/ω) ∫₀^∞ K(t) sin(ωt) dt.

Numerics:

- B(ω) is taken as piecewise linear between the database frequencies, with B(0) = 0
  (the damping of a floating body vanishes at zero frequency) and B = 0 beyond the last
  frequency; the cosine integral of each linear segment is evaluated exactly, so K(t)
  is not the periodic (aliased) trapezoidal sum, whose period would be 2π/Δω.
- K is then multiplied by a taper over the last 25 % of the memory ``memory_s``
  (``taper: cosine`` → half-cosine from 1 to 0; ``none`` → no taper).  Truncating K
  abruptly creates spurious negative damping (WEC-Sim issues #39, #238).
- The time step of K is ``dt_s`` (default 0.2 s, the solver step, so the convolution
  needs no interpolation).

All arrays are SI: B in kg/s (kg m/s, kg m²/s for rotations), K in kg/s² (…), t in s.
"""

from __future__ import annotations

import numpy as np
import xarray as xr


def _segment_cos_integral(w0, w1, b0, b1, t):
    """∫_{w0}^{w1} b(ω) cos(ωt) dω for b linear from b0 to b1 (vectorised; t ≥ 0)."""
    t = np.asarray(t, dtype=float)[:, None]
    dw = w1 - w0
    slope = (b1 - b0) / dw
    small = np.abs(t) < 1e-12
    ts = np.where(small, 1.0, t)
    # ∫ (b0 + s(ω−w0)) cos ωt dω = [ (b0 + s(ω−w0)) sin ωt / t + s cos ωt / t² ]
    f1 = (b1 * np.sin(w1 * ts) - b0 * np.sin(w0 * ts)) / ts + slope * (np.cos(w1 * ts) - np.cos(w0 * ts)) / ts ** 2
    f0 = 0.5 * (b0 + b1) * dw
    return np.where(small, f0, f1)


def taper_window(t: np.ndarray, memory_s: float, taper: str = "cosine") -> np.ndarray:
    """Taper of K(t): 1 up to 0.75 × memory, then a half-cosine to 0 at ``memory_s`` (``cosine``)."""
    t = np.asarray(t, dtype=float)
    if taper == "none":
        return np.ones_like(t)
    if taper != "cosine":
        raise ValueError(f"hydro.retardation.taper must be 'cosine' or 'none', got {taper!r}")
    t0 = 0.75 * memory_s
    w = np.ones_like(t)
    m = t > t0
    w[m] = 0.5 * (1 + np.cos(np.pi * (t[m] - t0) / (memory_s - t0)))
    return w


def frequency_window(omega, omega_cut: float) -> np.ndarray:
    """Roll-off of B(ω) before the cosine transform: 1 below 0.8 ω_c, half-cosine to 0 at ω_c, 0 above.

    ``omega_cut`` is the mesh's highest valid frequency (see :mod:`mooredsim.hydro.hull`):
    above it the panel solution is unresolved noise (measured with Capytaine 3.0 on a 1,000-panel hull), and a smooth
    roll-off avoids the Gibbs ringing of an abrupt cut in K(t).
    """
    omega = np.asarray(omega, dtype=float)
    w0 = 0.8 * omega_cut
    w = np.ones_like(omega)
    m = omega > w0
    w[m] = 0.5 * (1 + np.cos(np.pi * np.clip((omega[m] - w0) / (omega_cut - w0), 0, 1)))
    return w


def power_law_tail(omega, damping, omega_from: float):
    """B(ω) with its unresolved part replaced by a power-law tail (same units as ``damping``).

    Above ``omega_from`` (the mesh's highest resolved frequency, Capytaine's criterion
    λ ≥ 8 × the largest panel radius: ``omega_mesh_limit``) the panel damping is noise —
    isolated spikes of ±5–12 % of max B_ii and sign changes on the default mesh
    (docs/hydro.md) — yet the energy there matters: cutting B at the mesh limit raised
    the A–K inconsistency of the slowly decaying sway and yaw damping to 5–8 %, and the
    spikes set the fitted state-space models' R² (Surge–Heave 0.90, Heave–Pitch 0.98 on
    the default database).  Each element is continued from its last resolved value
    ``B_m`` at ``ω_m`` as ``B_m (ω_m/ω)^p``: an algebraic decay to 0 (B → 0 as ω → ∞ is
    what makes K(0) = (2/π)∫B dω finite, Ogilvie 1964), with the exponent p ∈ [0.5, 10]
    fitted by least squares to the unresolved values, so the tail keeps their mean level
    but none of their spikes.  The decay law is an assumption of this project (measured
    effect in docs/hydro.md); the stored ``radiation_damping`` is not changed.

    Returns ``(B_tail, p)``: ``B_tail`` of the shape of ``damping``, ``p`` of its trailing
    shape (NaN where nothing was replaced).
    """
    omega = np.asarray(omega, dtype=float)
    B = np.array(damping, dtype=float, copy=True)
    shape = B.shape[1:]
    flat = B.reshape(len(omega), -1)
    p_out = np.full(flat.shape[1], np.nan)
    above = omega > omega_from
    if not above.any() or above.all():
        return B, p_out.reshape(shape)
    im = int(np.nonzero(~above)[0][-1])
    ps = np.arange(0.5, 10.0 + 1e-9, 0.05)
    shape_p = (omega[im] / omega[above])[None, :] ** ps[:, None]  # (n_p, n_above)
    for c in range(flat.shape[1]):
        bm = flat[im, c]
        if bm == 0.0:
            continue
        err = np.sum((flat[above, c][None, :] - bm * shape_p) ** 2, axis=1)
        k = int(np.argmin(err))
        p_out[c] = ps[k]
        flat[above, c] = bm * shape_p[k]
    return flat.reshape(B.shape), p_out.reshape(shape)


def ogilvie_added_mass_inf(t, K, omega, added_mass, band):
    """A∞ consistent with A(ω) and K(t): the mean over ``band`` (rad/s, (lo, hi)) of
    Ogilvie's (1964) ``A(ω) + (1/ω)∫K(t) sin ωt dt`` (exactly A∞ at every ω for exact data),
    symmetrised (reciprocity).  ``K`` (n_t, 6, 6), ``added_mass`` (n_ω, 6, 6); units of A.

    Capytaine's ω = ∞ solution at finite depth is not consistent with its
    finite-frequency ones: measured on the coarse hull (docs/hydro.md), the Ogilvie value
    exceeds the panel A∞ by 7 % in heave at 22.9 m depth but agrees within 1.2 % in deep
    water (at finite depth the ω = ∞ Green function uses the python Prony decomposition —
    the fortran one refuses ω = ∞ — while the finite frequencies use the fortran one;
    Capytaine's own docstring says the two "do not always give the exact same result").
    The Cummins model needs the A∞ that, with its K(t), reproduces the panel model's
    A(ω) in the wave band.
    """
    omega = np.asarray(omega, float)
    sel = (omega >= band[0]) & (omega <= band[1])
    if sel.sum() < 2:
        raise ValueError(f"ogilvie_added_mass_inf: fewer than 2 frequencies in the band {band} rad/s")
    A = np.asarray(added_mass, float)[sel]
    AK0 = added_mass_from_kernel(t, K, omega[sel], np.zeros(A.shape[1:]))
    Ainf = np.mean(A - AK0, axis=0)
    return 0.5 * (Ainf + Ainf.T)


def retardation_kernel(omega, damping, *, memory_s: float, dt_s: float = 0.2, taper: str = "cosine",
                       omega_cut: float | None = None):
    """K(t) on ``t = 0, dt, …, memory_s`` from B(ω).

    Parameters
    ----------
    omega: (n,) rad/s, ascending, > 0.
    damping: (n, ...) radiation damping B(ω), trailing dims e.g. (radiating_dof, influenced_dof).
    omega_cut: B is rolled off by :func:`frequency_window` up to this frequency (rad/s);
        None → no roll-off (B used up to the last frequency).

    Returns ``(t, K)`` with K of shape (n_t, ...), units of B per second.
    """
    omega = np.asarray(omega, dtype=float)
    B = np.asarray(damping, dtype=float)
    if memory_s <= 0 or dt_s <= 0:
        raise ValueError(f"hydro.retardation.memory_s and the step must be > 0 (got {memory_s}, {dt_s})")
    n_t = int(round(memory_s / dt_s)) + 1
    t = np.arange(n_t) * dt_s
    w = np.concatenate([[0.0], omega])
    shape = B.shape[1:]
    if omega_cut is not None:
        B = B * frequency_window(omega, omega_cut).reshape((-1,) + (1,) * len(shape))
    Bf = np.concatenate([np.zeros((1,) + shape), B], axis=0).reshape(len(w), -1)
    K = np.zeros((n_t, Bf.shape[1]))
    for i in range(len(w) - 1):
        seg = _segment_cos_integral(w[i], w[i + 1], Bf[i][None, :], Bf[i + 1][None, :], t)
        K += seg
    K *= 2 / np.pi
    K *= taper_window(t, memory_s, taper)[:, None]
    return t, K.reshape((n_t,) + shape)


def added_mass_from_kernel(t, K, omega, added_mass_inf):
    """A(ω) rebuilt by Ogilvie: ``A∞ − (1/ω) ∫ K(t) sin(ωt) dt`` (trapezoidal in t)."""
    t = np.asarray(t, float)
    omega = np.asarray(omega, float)
    s = np.sin(omega[:, None] * t[None, :])  # (n_omega, n_t)
    Kf = np.asarray(K, float).reshape(len(t), -1)
    wts = np.full(len(t), t[1] - t[0])
    wts[0] = wts[-1] = 0.5 * (t[1] - t[0])
    integ = (s * wts[None, :]) @ Kf
    A = np.asarray(added_mass_inf, float).reshape(1, -1) - integ / omega[:, None]
    return A.reshape((len(omega),) + np.asarray(K).shape[1:])


def damping_from_kernel(t, K, omega):
    """B(ω) rebuilt as ``∫ K(t) cos(ωt) dt`` (trapezoidal in t)."""
    t = np.asarray(t, float)
    c = np.cos(np.asarray(omega, float)[:, None] * t[None, :])
    Kf = np.asarray(K, float).reshape(len(t), -1)
    wts = np.full(len(t), t[1] - t[0])
    wts[0] = wts[-1] = 0.5 * (t[1] - t[0])
    return ((c * wts[None, :]) @ Kf).reshape((len(omega),) + np.asarray(K).shape[1:])


def kernel_consistency(ds: xr.Dataset, *, period_range_s=(5.0, 30.0)) -> xr.DataArray:
    """Largest |A_K(ω) − A(ω)| / max|A(ω)| over the band, per diagonal dof (dimensionless).

    ``A_K`` is rebuilt from ``retardation_kernel`` and ``added_mass_inf``.  The band is
    ``period_range_s`` (wave periods, s).  Returns a DataArray over ``dof``.
    """
    om = ds["omega"].values
    sel = (om >= 2 * np.pi / period_range_s[1]) & (om <= 2 * np.pi / period_range_s[0])
    t = ds["time_lag"].values
    dofs = list(ds["radiating_dof"].values)
    out = []
    for d in dofs:
        K = ds["retardation_kernel"].sel(radiating_dof=d, influenced_dof=d).values
        A = ds["added_mass"].sel(radiating_dof=d, influenced_dof=d).values[sel]
        Ainf = float(ds["added_mass_inf"].sel(radiating_dof=d, influenced_dof=d))
        AK = added_mass_from_kernel(t, K, om[sel], Ainf)
        out.append(float(np.max(np.abs(AK - A)) / np.max(np.abs(A))))
    return xr.DataArray(out, dims=["dof"], coords={"dof": dofs}, attrs={"units": "1"})
