"""Wind: mean speed plus gusts, and wind loads on a RoPax ferry (surge, sway, yaw).

Gust spectra (one-sided, m²/s² per Hz, longitudinal component, U10 the 10-min/1-h mean
speed at 10 m):

* Davenport (1961), *The spectrum of horizontal gustiness near the ground in high
  winds*, Q. J. R. Meteorol. Soc. 87:  ``f S(f) / (κ U10²) = 4 x² / (1 + x²)^{4/3}``,
  ``x = 1200 f / U10``; total variance ``σ_u² = 6 κ U10²`` (∫ x (1+x²)^{−4/3} dx = 3/2).
  κ is the surface drag coefficient; κ = 0.003 by default (turbulence intensity
  √(6κ) ≈ 13 %, a sheltered sea/harbour surface; assumption, Simiu & Scanlan 1996 give
  0.001–0.005 from open sea to rough terrain).
* NPD / Frøya (DNV-RP-C205 (2019) §2.3.5, ISO 19901-1):
  ``S(f) = 320 (U0/10)² (z/10)^{0.45} / (1 + f̃ⁿ)^{5/(3n)}``,
  ``f̃ = 172 f (z/10)^{2/3} (U0/10)^{−3/4}``, n = 0.468, U0 the 1-h mean at 10 m.

Gusts are synthesised as ``u(t) = Σ_j √(2 S(f_j) Δf) cos(2π f_j t − ε_j)`` by inverse FFT
on ``ctx.time`` (Δf = 1/(n_fft dt), random stream 2), a single point, longitudinal
gusts only (no lateral component, no spatial coherence).

Wind loads (Blendermann 1994, *Parameter identification of wind loads on ships*,
J. Wind Eng. Ind. Aerodyn. 51, 339–351; as tabulated in Fossen 2021, *Handbook of
Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Table 10.1), with γ the angle
of the direction the wind comes *from*, relative to the bow, positive towards port
(anticlockwise seen from above), q = ½ ρ_air (U + u)²:

    den = 1 − (δ/2)(1 − C_Dl/C_Dt) sin² 2γ,   C_Dl = C_DlAF A_F / A_L,
    C_X = −C_DlAF cos γ / den,   C_Y = C_Dt sin γ / den,
    C_N = (s_L/L − 0.18 (|γ| − π/2)) C_Y,
    F_x = q A_F C_X,   F_y = −q A_L C_Y,   M_z = −q A_L L C_N − x_G F_y,

(body axes x forward, y port, z up: a wind from port, γ = π/2, pushes to −y; a wind on
the port bow turns the bow to starboard, M_z < 0).  C_DlAF takes its bow value for
|γ| ≤ π/2 and its stern value otherwise.  L = Loa, s_L the longitudinal position of the
lateral-area centroid ahead of midship, x_G the CoG ahead of midship; M_z is about the CoG.
The roll moment of the wind (Blendermann's C_K) is not included.

Linearisation: γ is computed with the ship at its rest heading (x_B ∥ x_E); the yaw of a
moored ship (≪ 0.1 rad) changes γ negligibly, and the ship's velocity (≪ U) is ignored.
"""

from __future__ import annotations

import numpy as np

from ..conventions import nautical_to_beta

#: Blendermann (1994) parameters (C_Dt, C_DlAF bow, C_DlAF stern, δ, κ), Fossen 2021 Table 10.1
BLENDERMANN = {
    "car_carrier": (0.95, 0.55, 0.60, 0.80, 1.2),
    "cargo_loaded": (0.85, 0.65, 0.55, 0.40, 1.7),
    "cargo_container_on_deck": (0.85, 0.55, 0.50, 0.40, 1.4),
    "container_loaded": (0.90, 0.55, 0.55, 0.40, 1.4),
    "destroyer": (0.85, 0.60, 0.65, 0.65, 1.1),
    "diving_support": (0.90, 0.60, 0.80, 0.55, 1.7),
    "drilling": (1.00, 0.85, 0.925, 0.10, 1.7),
    "ferry": (0.90, 0.45, 0.50, 0.80, 1.1),
    "fishing": (0.95, 0.70, 0.70, 0.40, 1.1),
    "lng_tanker": (0.70, 0.60, 0.65, 0.50, 1.1),
    "offshore_supply": (0.90, 0.55, 0.80, 0.55, 1.2),
    "passenger_liner": (0.90, 0.40, 0.40, 0.80, 1.2),
    "research": (0.85, 0.55, 0.65, 0.60, 1.4),
    "speed_boat": (0.90, 0.55, 0.60, 0.60, 1.1),
    "tanker_loaded": (0.70, 0.90, 0.55, 0.40, 3.1),
    "tanker_ballast": (0.70, 0.75, 0.55, 0.40, 2.2),
    "tender": (0.85, 0.55, 0.55, 0.65, 1.1),
}
SPECTRA = ("davenport", "npd")


def davenport_spectrum(f, u10: float, kappa: float = 0.003):
    """Davenport gust spectrum S(f) (m²/s²/Hz) for mean speed ``u10`` (m/s)."""
    f = np.asarray(f, dtype=float)
    if u10 <= 0:
        return np.zeros_like(f)
    x = 1200.0 * f / u10
    with np.errstate(divide="ignore", invalid="ignore"):
        s = 4.0 * kappa * u10**2 * x**2 / (f * (1.0 + x**2) ** (4.0 / 3.0))
    return np.where(f > 0, s, 0.0)


def npd_spectrum(f, u10: float, z: float = 10.0):
    """NPD (Frøya) gust spectrum S(f) (m²/s²/Hz), DNV-RP-C205 §2.3.5; ``u10`` 1-h mean at 10 m."""
    f = np.asarray(f, dtype=float)
    if u10 <= 0:
        return np.zeros_like(f)
    n = 0.468
    ft = 172.0 * f * (z / 10.0) ** (2.0 / 3.0) * (u10 / 10.0) ** -0.75
    s = 320.0 * (u10 / 10.0) ** 2 * (z / 10.0) ** 0.45 / (1.0 + ft**n) ** (5.0 / (3.0 * n))
    return np.where(f > 0, s, 0.0)


def gust_spectrum(f, u10: float, spectrum: str = "davenport", kappa: float = 0.003):
    if spectrum == "davenport":
        return davenport_spectrum(f, u10, kappa)
    if spectrum == "npd":
        return npd_spectrum(f, u10)
    raise ValueError(f"wind.spectrum: {spectrum!r} unknown; expected one of {SPECTRA}")


def gust_series(time, u10: float, rng: np.random.Generator, spectrum: str = "davenport",
                kappa: float = 0.003, f_max_hz: float | None = None) -> np.ndarray:
    """Gust velocity u(t) (m/s, zero mean) on the uniform grid ``time`` by inverse FFT.

    Components f_j = j/(n_fft dt), 1 ≤ j < n_fft/2 (and f_j ≤ ``f_max_hz`` if given),
    amplitudes √(2 S Δf), uniform random phases from ``rng``.
    """
    import scipy.fft  # lazy: a catalog job imports no scipy
    from .synthesis import time_grid
    t0, dt, n = time_grid(time)
    n_fft = scipy.fft.next_fast_len(n, real=True)
    if n_fft % 2:
        n_fft = scipy.fft.next_fast_len(n_fft + 1, real=True)
    df = 1.0 / (n_fft * dt)
    j = np.arange(1, n_fft // 2)
    if f_max_hz is not None:
        j = j[j * df <= f_max_hz]
    f = j * df
    amp = np.sqrt(2.0 * gust_spectrum(f, u10, spectrum, kappa) * df)
    phase = rng.uniform(0.0, 2 * np.pi, j.size)
    c = amp * np.exp(1j * (phase - 2 * np.pi * f * t0))
    y = np.zeros(n_fft // 2 + 1, dtype=complex)
    y[j] = np.conj(c) * (n_fft / 2.0)
    return scipy.fft.irfft(y, n=n_fft)[:n]


def relative_wind_angle(wind_dir_deg: float, orientation_deg: float = 0.0,
                        heading: float = 0.0) -> float:
    """γ (rad, in (−π, π]): coming-from direction of the wind relative to the bow,
    positive towards port, for a ship at heading ``heading`` (rad, anticlockwise from x_E)."""
    beta_to = float(nautical_to_beta(wind_dir_deg, orientation_deg))
    return float(np.angle(np.exp(1j * (beta_to + np.pi - heading))))


def blendermann_coefficients(gamma, a_front: float, a_lat: float, loa: float,
                             s_l: float = 0.0, ship_type: str = "ferry"):
    """Blendermann (1994) (C_X, C_Y, C_N) at relative angles ``gamma`` (rad)."""
    try:
        cdt, cdl_bow, cdl_stern, delta, _kappa = BLENDERMANN[ship_type]
    except KeyError:
        raise ValueError(f"wind.ship_type: {ship_type!r} unknown; expected one of "
                         f"{sorted(BLENDERMANN)}") from None
    g = np.asarray(gamma, dtype=float)
    ag = np.abs(np.angle(np.exp(1j * g)))
    cdlaf = np.where(ag <= np.pi / 2, cdl_bow, cdl_stern)
    cdl = cdlaf * a_front / a_lat
    den = 1.0 - 0.5 * delta * (1.0 - cdl / cdt) * np.sin(2 * g) ** 2
    cx = -cdlaf * np.cos(g) / den
    cy = cdt * np.sin(g) / den
    cn = (s_l / loa - 0.18 * (ag - np.pi / 2)) * cy
    return cx, cy, cn


def wind_loads(speed, gamma: float, *, a_front: float, a_lat: float, loa: float,
               s_l: float = 0.0, x_g: float = 0.0, rho_air: float = 1.225,
               ship_type: str = "ferry") -> np.ndarray:
    """Wind force (n, 6) in N / N·m (surge, sway, yaw about the CoG) for speeds ``speed`` (m/s)."""
    u = np.asarray(speed, dtype=float)
    cx, cy, cn = blendermann_coefficients(gamma, a_front, a_lat, loa, s_l, ship_type)
    q = 0.5 * rho_air * u * np.abs(u)
    out = np.zeros((u.size, 6))
    out[:, 0] = q * a_front * cx
    out[:, 1] = -q * a_lat * cy
    out[:, 5] = -q * a_lat * loa * cn - x_g * out[:, 1]
    return out


def windage(config: dict, hydro=None) -> dict:
    """Areas and lengths: a_front, a_lat (m²), loa, s_l, x_g (m).

    From ``config.ship``: ``windage.frontal_area_m2``, ``windage.lateral_area_m2``,
    ``loa_m``, optional ``windage.lateral_centroid_x_m`` (s_L, ahead of midship, default 0).
    x_G (CoG ahead of midship) from the database attribute ``cog_ship_frame`` (x, y, z in
    the ship frame, x from midship) when ``hydro`` has it, else ``ship.cog.x_m``, else 0.
    """
    ship = (config or {}).get("ship", {}) or {}
    w = ship.get("windage") or {}
    try:
        a_front = float(w["frontal_area_m2"])
        a_lat = float(w["lateral_area_m2"])
        loa = float(ship["loa_m"])
    except KeyError as err:
        raise KeyError(f"wind: config ship.windage / ship lacks {err}") from None
    if a_front <= 0 or a_lat <= 0 or loa <= 0:
        raise ValueError("wind: ship.windage areas and ship.loa_m must be > 0")
    attrs = getattr(hydro, "attrs", {}) if hydro is not None else {}
    if "cog_ship_frame" in attrs:
        x_g = float(np.asarray(attrs["cog_ship_frame"], dtype=float).ravel()[0])
    else:
        cog = ship.get("cog") or {}
        x_g = cog.get("x_m", cog.get("x", 0.0)) if isinstance(cog, dict) else 0.0
    return dict(a_front=a_front, a_lat=a_lat, loa=loa,
                s_l=float(w.get("lateral_centroid_x_m", 0.0) or 0.0), x_g=float(x_g or 0.0))


def wind_excitation(ctx, params: dict) -> np.ndarray:
    """Mean wind + gusts → (n_time, 6) loads for the context's hour (random stream 2)."""
    from .synthesis import STREAM_WIND, orientation_deg
    u10 = ctx.hour.get("wind_speed_ms")
    d = ctx.hour.get("wind_dir_deg")
    n = len(ctx.time)
    if u10 is None or d is None or not np.isfinite(float(u10)) or float(u10) == 0.0:
        return np.zeros((n, 6))
    u10 = float(u10)
    if u10 < 0:
        raise ValueError(f"hour.wind_speed_ms must be >= 0, got {u10}")
    gust = np.zeros(n)
    if params.get("gusts", True):
        gust = gust_series(ctx.time, u10, ctx.rng(STREAM_WIND), params.get("spectrum", "davenport"),
                           float(params.get("kappa", 0.003)))
    gamma = relative_wind_angle(float(d), orientation_deg(ctx))
    rho_air = float(params.get("rho_air_kg_m3", 1.225))
    return wind_loads(u10 + gust, gamma, rho_air=rho_air, ship_type=params.get("ship_type", "ferry"),
                      **windage(ctx.config, ctx.hydro))
