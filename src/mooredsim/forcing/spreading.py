"""Directional spreading functions D(β) (1/rad) parameterised by the circular spread σ.

The spread σ (``spread_deg`` at input) is the *circular standard deviation* of Kuik,
van Vledder & Holthuijsen (1988), *A method for the routine analysis of pitch-and-roll
buoy wave data*, J. Phys. Oceanogr. 18: ``σ = √(2 (1 − R))`` with ``R = |∫ D e^{iβ} dβ|``
the mean resultant length (the directional spread reported by buoys, SWAN and WW3).

cos-2s (Longuet-Higgins, Cartwright & Smith 1963):
    ``D(β) = C(s) cos^{2s}((β − β̄)/2)``, ``C(s) = Γ(s+1) / (2 √π Γ(s+½))``;
    ``R = s/(s+1)`` so ``σ² = 2/(s+1)``, i.e. ``s = 2/σ² − 1`` (σ in rad, σ ≤ √2 rad ≈ 81°).
Wrapped normal (Mardia & Jupp 2000, §3.5):
    ``D(β) = Σ_m N(β − β̄ + 2πm; 0, σ_w²)``; ``R = exp(−σ_w²/2)`` so
    ``σ_w² = −2 ln(1 − σ²/2)`` (σ_w ≈ σ for narrow spreads).

σ = 0 is a unidirectional sea: :func:`sample` returns β̄ and :func:`spreading` raises.
"""

from __future__ import annotations

import numpy as np

KINDS = ("cos2s", "wrapped_normal")
_SIGMA_MAX = np.sqrt(2.0)


def _check(spread, kind):
    if kind not in KINDS:
        raise ValueError(f"spreading: kind {kind!r} unknown; expected one of {KINDS}")
    if not (np.isfinite(spread) and 0.0 <= spread < _SIGMA_MAX):
        raise ValueError(f"spreading: spread must be in [0, √2) rad (0–81°), got "
                         f"{np.rad2deg(spread):.3g}°")


def s_from_spread(spread: float) -> float:
    """cos-2s exponent s for a Kuik circular spread σ (rad): s = 2/σ² − 1."""
    _check(spread, "cos2s")
    if spread == 0:
        return np.inf
    return 2.0 / spread**2 - 1.0


def spread_from_s(s: float) -> float:
    """Kuik circular spread σ (rad) of a cos-2s distribution: σ = √(2/(s+1))."""
    return float(np.sqrt(2.0 / (s + 1.0)))


def wrapped_normal_sigma(spread: float) -> float:
    """σ_w (rad) of the wrapped normal whose Kuik spread is ``spread``."""
    _check(spread, "wrapped_normal")
    return float(np.sqrt(-2.0 * np.log(1.0 - spread**2 / 2.0)))


def spreading(beta, beta_mean: float, spread: float, kind: str = "cos2s"):
    """Directional density D(β) in 1/rad (∫₀^{2π} D dβ = 1); β, β̄, σ in rad."""
    from scipy.special import gammaln  # lazy: a catalog job imports no scipy
    _check(spread, kind)
    if spread == 0:
        raise ValueError("spreading: spread 0 (unidirectional) has no density")
    d = np.angle(np.exp(1j * (np.asarray(beta, dtype=float) - beta_mean)))
    if kind == "cos2s":
        s = s_from_spread(spread)
        logc = gammaln(s + 1.0) - gammaln(s + 0.5) - np.log(2.0 * np.sqrt(np.pi))
        c = np.abs(np.cos(d / 2.0))
        with np.errstate(divide="ignore"):
            return np.exp(logc + 2.0 * s * np.log(c))
    sw = wrapped_normal_sigma(spread)
    d1 = np.atleast_1d(d)
    x = d1.ravel()[None, :] + 2 * np.pi * np.arange(-6, 7)[:, None]
    out = np.sum(np.exp(-0.5 * (x / sw) ** 2), axis=0) / (sw * np.sqrt(2 * np.pi))
    return out.reshape(np.shape(d))


def circular_spread(beta, density) -> tuple[float, float]:
    """(mean direction, Kuik spread σ) in rad of a density sampled on a uniform grid."""
    beta = np.asarray(beta, dtype=float)
    w = np.asarray(density, dtype=float)
    z = np.sum(w * np.exp(1j * beta)) / np.sum(w)
    return float(np.mod(np.angle(z), 2 * np.pi)), float(np.sqrt(2.0 * (1.0 - np.abs(z))))


def sample(u, beta_mean: float, spread: float, kind: str = "cos2s"):
    """Directions β (rad, in [0, 2π)) for uniform deviates ``u`` ∈ (0, 1) by inverse CDF."""
    from scipy.special import ndtri  # lazy: a catalog job imports no scipy
    _check(spread, kind)
    u = np.asarray(u, dtype=float)
    if spread == 0:
        return np.full(u.shape, np.mod(beta_mean, 2 * np.pi))
    if kind == "wrapped_normal":
        dev = wrapped_normal_sigma(spread) * ndtri(np.clip(u, 1e-300, 1 - 1e-16))
    else:
        half = min(np.pi, 12.0 * spread)
        x = np.linspace(-half, half, 8193)
        pdf = spreading(x + beta_mean, beta_mean, spread, kind)
        cdf = np.concatenate([[0.0], np.cumsum(0.5 * (pdf[1:] + pdf[:-1]) * np.diff(x))])
        cdf /= cdf[-1]
        dev = np.interp(u, cdf, x)
    return np.mod(beta_mean + dev, 2 * np.pi)
