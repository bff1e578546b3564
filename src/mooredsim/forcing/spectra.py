"""Wave spectra: JONSWAP, Pierson–Moskowitz, TMA, partitions and measured spectra.

Units: frequency ``f`` in Hz, one-sided variance density ``S(f)`` in m²/Hz, directional
density ``S(f, β)`` in m²/(Hz rad); ``Hm0 = 4 √m0`` (``docs/conventions.md``).
Directions: a partition's mean direction is given at input as nautical coming-from
``dm_deg``; inside, the propagation angle β (rad, anticlockwise from the berth x axis)
from :func:`mooredsim.conventions.nautical_to_beta`.

Sources
-------
* Hasselmann, K. et al. (1973), *Measurements of wind-wave growth and swell decay
  during the Joint North Sea Wave Project (JONSWAP)*, Dtsch. Hydrogr. Z. A8(12):
  the peak enhancement ``γ^r``, ``r = exp(−(f − fp)²/(2σ²fp²))``, σ = 0.07 (f ≤ fp),
  0.09 (f > fp).
* Pierson, W. J. & Moskowitz, L. (1964), J. Geophys. Res. 69(24): the fully developed
  spectrum, written in (Hm0, Tp) as ``S = (5/16) Hm0² fp⁴ f⁻⁵ exp(−5/4 (fp/f)⁴)``
  (exactly ``m0 = Hm0²/16``).
* IEC TS 62600-101/-2 and MHKiT ``mhkit.wave.resource.jonswap_spectrum``: the PM form
  times ``γ^r`` times the approximate normalisation ``1 − 0.287 ln γ`` (Goda 1988), so
  ``4 √m0`` differs from the nominal ``Hs`` by up to about 1 %.  :func:`jonswap_iec`
  reproduces it for comparison; :func:`jonswap` is scaled exactly.
* Bouws, E., Günther, H., Rosenthal, W. & Vincent, C. L. (1985), *Similarity of the
  wind wave spectrum in finite depth water*, J. Geophys. Res. 90(C1): the TMA
  transformation factor ``Φ(f, h) = k(f,h)⁻³ ∂k/∂ω / (k∞⁻³ ∂k∞/∂ω)``
  = ``tanh²(kh) / (1 + 2kh / sinh(2kh))``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import xarray as xr

from ..conventions import nautical_to_beta
from . import spreading as _spr

SHAPES = ("jonswap", "pierson_moskowitz", "tma", "jonswap_iec")
_SHAPE_ALIASES = {"pm": "pierson_moskowitz", "jonswap": "jonswap", "tma": "tma",
                  "pierson_moskowitz": "pierson_moskowitz", "jonswap_iec": "jonswap_iec",
                  "iec": "jonswap_iec"}


def wavenumber(omega, depth: float, g: float = 9.81):
    """Wavenumber k (rad/m) of the linear dispersion relation ω² = g k tanh(k h).

    ``depth`` in m (``np.inf`` for deep water); ``omega`` in rad/s (array).  Solved by
    Newton iteration from the Fenton & McKee (1990) explicit approximation; relative
    residual < 1e-12.  ω = 0 gives k = 0.
    """
    w = np.asarray(omega, dtype=float)
    if not np.isfinite(depth):
        return w**2 / g
    if depth <= 0:
        raise ValueError(f"wavenumber: water depth must be > 0 m, got {depth}")
    k0 = w**2 / g
    with np.errstate(divide="ignore", invalid="ignore"):
        k = k0 / np.tanh((k0 * depth) ** 0.75) ** (2.0 / 3.0)
    k = np.where(w > 0, k, 0.0)
    for _ in range(30):
        th = np.tanh(k * depth)
        fval = g * k * th - w**2
        dfk = g * th + g * k * depth * (1.0 - th**2)
        step = np.where(dfk > 0, fval / np.where(dfk > 0, dfk, 1.0), 0.0)
        k = k - step
        if np.all(np.abs(step) <= 1e-14 * np.maximum(k, 1e-30)):
            break
    return k


def group_velocity(omega, depth: float, g: float = 9.81):
    """Group velocity c_g = ∂ω/∂k (m/s) of linear waves in water of depth ``depth`` (m)."""
    w = np.asarray(omega, dtype=float)
    k = wavenumber(w, depth, g)
    with np.errstate(divide="ignore", invalid="ignore"):
        if np.isfinite(depth):
            kh = k * depth
            n = 0.5 * (1.0 + np.where(kh > 0, 2 * kh / np.sinh(np.minimum(2 * kh, 700.0)), 1.0))
            cg = n * np.where(k > 0, w / k, np.sqrt(g * depth))
        else:
            cg = np.where(k > 0, 0.5 * w / k, np.inf)
    return cg


def tma_factor(f, depth: float, g: float = 9.81):
    """TMA depth factor Φ(f, h) = tanh²(kh) / (1 + 2kh / sinh 2kh) (Bouws et al. 1985)."""
    if not np.isfinite(depth):
        return np.ones_like(np.asarray(f, dtype=float))
    k = wavenumber(2 * np.pi * np.asarray(f, dtype=float), depth, g)
    kh = k * depth
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = np.tanh(kh) ** 2 / (1.0 + np.where(kh > 0, 2 * kh / np.sinh(np.minimum(2 * kh, 700.0)), 1.0))
    return np.where(kh > 0, phi, 0.0)


def _check(hm0, tp, gamma=1.0):
    if not (np.isfinite(hm0) and hm0 >= 0):
        raise ValueError(f"spectrum: hm0_m must be finite and >= 0, got {hm0}")
    if not (np.isfinite(tp) and tp > 0):
        raise ValueError(f"spectrum: tp_s must be finite and > 0, got {tp}")
    if not (np.isfinite(gamma) and gamma >= 1.0):
        raise ValueError(f"spectrum: gamma must be >= 1, got {gamma}")


def _shape(x, gamma, sigma_a, sigma_b):
    """Dimensionless JONSWAP shape in x = f/fp: x⁻⁵ exp(−5/4 x⁻⁴) γ^r."""
    x = np.asarray(x, dtype=float)
    out = np.zeros_like(x)
    pos = x > 0
    xp = x[pos]
    sig = np.where(xp <= 1.0, sigma_a, sigma_b)
    r = np.exp(-((xp - 1.0) ** 2) / (2 * sig**2))
    with np.errstate(over="ignore"):
        out[pos] = xp**-5 * np.exp(-1.25 * xp**-4) * gamma**r
    return out


@lru_cache(maxsize=256)
def _shape_moment0(gamma: float, sigma_a: float, sigma_b: float) -> float:
    """∫₀^∞ shape(x) dx by adaptive quadrature (PM part exactly 1/5)."""
    from scipy import integrate  # here, not at import: a catalog job reads stored excitation (≈ 0.2 s CPU)

    val = 0.0
    for a, b in ((0.0, 0.6), (0.6, 1.0), (1.0, 1.6), (1.6, 4.0), (4.0, np.inf)):
        v, _ = integrate.quad(lambda x: _shape(np.array([x]), gamma, sigma_a, sigma_b)[0],
                              a, b, limit=200, epsabs=0, epsrel=1e-11)
        val += v
    return val


def jonswap(f, hm0: float, tp: float, gamma: float = 3.3, sigma_a: float = 0.07,
            sigma_b: float = 0.09):
    """JONSWAP spectrum S(f) (m²/Hz) scaled exactly so that 4 √m0 = ``hm0`` (m).

    ``tp`` peak period (s), ``gamma`` peak enhancement (1 → Pierson–Moskowitz).
    m0 is the integral over 0 < f < ∞ (adaptive quadrature of the dimensionless shape),
    independent of the grid ``f`` on which S is evaluated.
    """
    _check(hm0, tp, gamma)
    fp = 1.0 / tp
    x = np.asarray(f, dtype=float) / fp
    c = (hm0**2 / 16.0) / (fp * _shape_moment0(float(gamma), float(sigma_a), float(sigma_b)))
    return c * _shape(x, gamma, sigma_a, sigma_b)


def pierson_moskowitz(f, hm0: float, tp: float):
    """Pierson–Moskowitz spectrum (5/16) Hm0² fp⁴ f⁻⁵ exp(−5/4 (fp/f)⁴) in m²/Hz."""
    _check(hm0, tp)
    fp = 1.0 / tp
    f = np.asarray(f, dtype=float)
    return (5.0 / 16.0) * hm0**2 / fp * _shape(f / fp, 1.0, 0.07, 0.09)


def jonswap_iec(f, hs: float, tp: float, gamma: float = 3.3):
    """IEC TS 62600 / MHKiT JONSWAP: PM(Hs, Tp) × γ^r × (1 − 0.287 ln γ) in m²/Hz.

    Not exactly normalised: 4 √m0 ≠ ``hs`` by up to ~1 % (Goda's approximation).
    """
    _check(hs, tp, gamma)
    fp = 1.0 / tp
    return (1.0 - 0.287 * np.log(gamma)) * (5.0 / 16.0) * hs**2 / fp * _shape(
        np.asarray(f, dtype=float) / fp, gamma, 0.07, 0.09)


def tma(f, hm0: float, tp: float, depth: float, gamma: float = 3.3, g: float = 9.81):
    """TMA spectrum: JONSWAP × Φ(f, h) (Bouws et al. 1985), rescaled to 4 √m0 = ``hm0``."""
    _check(hm0, tp, gamma)
    fp = 1.0 / tp

    def raw(x):
        xx = np.atleast_1d(x)
        return _shape(xx, gamma, 0.07, 0.09) * tma_factor(xx * fp, depth, g)

    from scipy import integrate

    m = 0.0
    for a, b in ((1e-3, 0.6), (0.6, 1.0), (1.0, 1.6), (1.6, 4.0), (4.0, 60.0)):
        m += integrate.quad(lambda x: raw(x)[0], a, b, limit=200, epsrel=1e-10)[0]
    c = (hm0**2 / 16.0) / (fp * m)
    return c * raw(np.asarray(f, dtype=float) / fp)


def spectral_moment(f, s, n: int = 0) -> float:
    """m_n = ∫ fⁿ S(f) df by the trapezoidal rule (f in Hz, S in m²/Hz)."""
    f = np.asarray(f, dtype=float)
    return float(np.trapezoid(f**n * np.asarray(s, dtype=float), f))


# --------------------------------------------------------------------------------------
# Sea-state parts: a 1-D spectrum with its directional distribution
# --------------------------------------------------------------------------------------

@dataclass
class Partition:
    """One wave system (parametric or measured 1-D spectrum) with a spreading function.

    Attributes: ``beta_mean`` (rad, propagation), ``spread`` (rad, Kuik circular
    standard deviation; 0 = unidirectional), ``spreading`` (``"cos2s"`` or
    ``"wrapped_normal"``), and either a parametric spectrum (``hm0``, ``tp``, ``gamma``,
    ``shape``, ``depth``) or a measured one (``f_meas`` Hz, ``s_meas`` m²/Hz, linearly
    interpolated, zero outside its range).
    """

    beta_mean: float
    spread: float
    spreading: str = "cos2s"
    hm0: float = 0.0
    tp: float = 1.0
    gamma: float = 3.3
    shape: str = "jonswap"
    depth: float = np.inf
    g: float = 9.81
    f_meas: np.ndarray | None = None
    s_meas: np.ndarray | None = None

    def s1d(self, f):
        """Frequency spectrum S(f) in m²/Hz."""
        f = np.asarray(f, dtype=float)
        if self.f_meas is not None:
            return np.interp(f, self.f_meas, self.s_meas, left=0.0, right=0.0)
        if self.shape == "jonswap":
            return jonswap(f, self.hm0, self.tp, self.gamma)
        if self.shape == "pierson_moskowitz":
            return pierson_moskowitz(f, self.hm0, self.tp)
        if self.shape == "tma":
            return tma(f, self.hm0, self.tp, self.depth, self.gamma, self.g)
        if self.shape == "jonswap_iec":
            return jonswap_iec(f, self.hm0, self.tp, self.gamma)
        raise ValueError(f"partition shape {self.shape!r} unknown; expected one of {SHAPES}")

    def m0(self) -> float:
        """Total variance (m²) of the partition (∫ S df over 0 < f < ∞)."""
        if self.f_meas is not None:
            return spectral_moment(self.f_meas, self.s_meas)
        if self.shape == "jonswap_iec":
            fp = 1.0 / self.tp
            return (1.0 - 0.287 * np.log(self.gamma)) * (5.0 / 16.0) * self.hm0**2 / fp * fp * \
                _shape_moment0(float(self.gamma), 0.07, 0.09)
        return self.hm0**2 / 16.0

    def density(self, beta):
        """Directional distribution D(β) (1/rad), ∫ D dβ = 1 over 2π."""
        return _spr.spreading(beta, self.beta_mean, self.spread, self.spreading)

    def sample_directions(self, u):
        """Directions β (rad) for uniform deviates ``u`` by inverse CDF of D."""
        return _spr.sample(u, self.beta_mean, self.spread, self.spreading)


@dataclass
class Measured2D:
    """A measured directional spectrum S(f, β) (m²/(Hz rad)) on a grid.

    Built from a DataArray with dims ``f`` (Hz) and ``direction_deg`` (nautical
    coming-from) by :func:`measured_2d`.  ``beta`` is sorted ascending in [0, 2π).
    """

    f: np.ndarray
    beta: np.ndarray
    s: np.ndarray  # (f, beta) m²/(Hz rad)

    def _dbeta(self):
        b = np.concatenate([self.beta, [self.beta[0] + 2 * np.pi]])
        return np.diff(b)  # width of the cell starting at each grid direction

    def s1d(self, f):
        s1 = (self.s * self._dbeta()[None, :]).sum(axis=1)
        return np.interp(np.asarray(f, dtype=float), self.f, s1, left=0.0, right=0.0)

    def m0(self) -> float:
        return spectral_moment(self.f, (self.s * self._dbeta()[None, :]).sum(axis=1))

    def rows(self, f):
        """S(f_j, β) for frequencies ``f`` (linear in f), shape (len(f), n_beta)."""
        f = np.asarray(f, dtype=float)
        i = np.clip(np.searchsorted(self.f, f) - 1, 0, len(self.f) - 2)
        w = np.clip((f - self.f[i]) / (self.f[i + 1] - self.f[i]), 0.0, 1.0)
        out = (1 - w)[:, None] * self.s[i] + w[:, None] * self.s[i + 1]
        out[(f < self.f[0]) | (f > self.f[-1])] = 0.0
        return out

    def sample_directions(self, f, u):
        """β_j for components at f_j: inverse CDF of the cell-wise constant S(f_j, β)."""
        rows = self.rows(f) * self._dbeta()[None, :]
        cdf = np.cumsum(rows, axis=1)
        tot = cdf[:, -1:]
        tot = np.where(tot > 0, tot, 1.0)
        cdf = cdf / tot
        target = np.asarray(u)[:, None]
        idx = np.minimum((cdf < target).sum(axis=1), len(self.beta) - 1)
        lo = np.where(idx > 0, cdf[np.arange(len(idx)), idx - 1], 0.0)
        hi = cdf[np.arange(len(idx)), idx]
        frac = np.where(hi > lo, (np.asarray(u) - lo) / np.where(hi > lo, hi - lo, 1.0), 0.5)
        # cell idx spans [β_idx − Δβ/2, β_idx + Δβ/2]
        db = self._dbeta()
        return np.mod(self.beta[idx] + (frac - 0.5) * db[idx], 2 * np.pi)


def measured_2d(spec: xr.DataArray, orientation_deg: float = 0.0) -> Measured2D:
    """Accept a measured S(f, direction) DataArray (dims ``f`` Hz, ``direction_deg``).

    ``direction_deg`` is nautical coming-from; values in m²/(Hz deg) when the
    DataArray's ``units`` attribute contains ``deg``, else m²/(Hz rad).
    """
    if not isinstance(spec, xr.DataArray) or set(spec.dims) != {"f", "direction_deg"}:
        raise ValueError("hour.spectrum: a 2-D spectrum must be an xarray.DataArray with dims "
                         "('f', 'direction_deg')")
    spec = spec.transpose("f", "direction_deg").sortby("f")
    f = np.asarray(spec["f"].values, dtype=float)
    beta = nautical_to_beta(spec["direction_deg"].values, orientation_deg)
    s = np.asarray(spec.values, dtype=float)
    if np.any(~np.isfinite(s)) or np.any(s < 0):
        raise ValueError("hour.spectrum: values must be finite and >= 0")
    if "deg" in str(spec.attrs.get("units", "")):
        s = s * (180.0 / np.pi)
    order = np.argsort(beta)
    return Measured2D(f=f, beta=beta[order], s=s[:, order])


def _num(d, key, default=None):
    v = d.get(key, default)
    if v is None or (isinstance(v, float) and np.isnan(v)):
        return default
    return float(v)


def partition_from_dict(p: dict, orientation_deg: float = 0.0, depth: float = np.inf,
                        g: float = 9.81, spreading: str = "cos2s") -> Partition | None:
    """A :class:`Partition` from an hourly-forcing mapping (``hm0_m``, ``tp_s``,
    ``dm_deg``, ``spread_deg``, ``gamma``, ``shape``); None when hm0 is absent or 0."""
    hm0 = _num(p, "hm0_m", 0.0)
    if hm0 == 0.0:
        return None
    for key in ("tp_s", "dm_deg"):
        if _num(p, key) is None:
            raise ValueError(f"hour.partitions: partition with hm0_m={hm0} lacks {key!r}")
    shape = str(p.get("shape") or "jonswap").lower()
    if shape not in _SHAPE_ALIASES:
        raise ValueError(f"hour.partitions: shape {shape!r} unknown; expected one of {SHAPES}")
    shape = _SHAPE_ALIASES[shape]
    gamma = _num(p, "gamma", 3.3 if shape in ("jonswap", "tma", "jonswap_iec") else 1.0)
    spread = np.deg2rad(_num(p, "spread_deg", 0.0))
    return Partition(beta_mean=float(nautical_to_beta(_num(p, "dm_deg"), orientation_deg)),
                     spread=float(spread), spreading=spreading, hm0=hm0, tp=_num(p, "tp_s"),
                     gamma=gamma, shape=shape, depth=depth, g=g)


def sea_state(hour: dict, orientation_deg: float = 0.0, depth: float = np.inf, g: float = 9.81,
              spreading: str = "cos2s") -> list:
    """The parts of an hour's sea: parametric partitions or a measured spectrum.

    ``hour["spectrum"]``, when present, replaces the partitions: either an
    xarray.DataArray S(f, direction_deg) (see :func:`measured_2d`) or a mapping with
    ``f_hz``, ``s_m2_hz`` (1-D, m²/Hz), ``dm_deg`` and ``spread_deg``.
    """
    spec = hour.get("spectrum")
    if spec is not None:
        if isinstance(spec, xr.DataArray):
            return [measured_2d(spec, orientation_deg)]
        try:
            f = np.asarray(spec["f_hz"], dtype=float)
            s = np.asarray(spec["s_m2_hz"], dtype=float)
            dm = float(spec["dm_deg"])
        except KeyError as err:
            raise ValueError(f"hour.spectrum: 1-D spectrum lacks key {err}") from None
        if f.ndim != 1 or f.shape != s.shape or np.any(np.diff(f) <= 0) or np.any(s < 0):
            raise ValueError("hour.spectrum: f_hz must be increasing and s_m2_hz >= 0, same length")
        return [Partition(beta_mean=float(nautical_to_beta(dm, orientation_deg)),
                          spread=float(np.deg2rad(spec.get("spread_deg", 0.0) or 0.0)),
                          spreading=spreading, f_meas=f, s_meas=s, depth=depth, g=g)]
    parts = []
    for i, p in enumerate(hour.get("partitions") or []):
        try:
            part = partition_from_dict(p, orientation_deg, depth, g, spreading)
        except ValueError as err:
            raise ValueError(f"hour.partitions[{i}]: {err}") from None
        if part is not None:
            parts.append(part)
    return parts


def directional_spectrum(parts, f, beta) -> xr.DataArray:
    """S(f, wave_direction) (m²/(Hz rad)) of the sum of ``parts`` on a grid.

    ``f`` in Hz, ``beta`` in rad (propagation convention).  Unidirectional partitions
    (spread 0) cannot be represented on a grid and raise ValueError.
    """
    f = np.asarray(f, dtype=float)
    beta = np.asarray(beta, dtype=float)
    out = np.zeros((f.size, beta.size))
    for p in parts:
        if isinstance(p, Measured2D):
            rows = p.rows(f)
            # nearest grid direction of the measured spectrum, periodic
            d = np.angle(np.exp(1j * (beta[:, None] - p.beta[None, :])))
            out += rows[:, np.argmin(np.abs(d), axis=1)]
        else:
            if p.spread <= 0:
                raise ValueError("directional_spectrum: a unidirectional partition (spread 0) "
                                 "has no density on a direction grid")
            out += np.outer(p.s1d(f), p.density(beta))
    return xr.DataArray(out, dims=("f", "wave_direction"),
                        coords={"f": ("f", f, {"units": "Hz"}),
                                "wave_direction": ("wave_direction", beta, {"units": "rad"})},
                        attrs={"units": "m2 Hz-1 rad-1", "long_name": "directional wave spectrum"})
