"""Random-phase wave synthesis and first-order wave excitation by inverse FFT.

Single-summation method: one direction per frequency component, drawn from the
directional distribution at that frequency (Miles & Funke 1989, *A comparison of
methods for synthesis of directional seas*, J. Offshore Mech. Arct. Eng. 111;
Jefferys 1987, Appl. Ocean Res. 9(4)), so the record is ergodic and the directional
spectrum is reproduced by the components' ensemble.

Components sit on the FFT grid ``f_j = j Δf`` with ``Δf = 1 / (n_fft dt)`` and
``n_fft ≥ len(time)``: the synthesised record's period ``n_fft dt`` is at least the
record length (ramp + duration), so a 3-h record does not repeat (Δf ≤ 1/10 800 Hz).
Amplitudes are deterministic, ``a_j = √(2 S(f_j) Δf)`` (m), phases ε_j uniform on
[0, 2π); complex amplitudes ``A_j = a_j e^{iε_j}`` and, per ``docs/conventions.md``,

    η(t) = Re Σ_j A_j e^{−iω_j t},     F_k(t) = Re Σ_j A_j X_k(ω_j, β_j) e^{−iω_j t},

with ``X`` the database's ``excitation_force`` (N or N·m per m of wave amplitude,
e^{−iωt}, referenced at the CoG's horizontal position), interpolated bilinearly in ω
and β (β periodic).  No component above the database's largest ω is synthesised (a
warning gives the variance fraction dropped).  Below its smallest ω, X follows the
long-wave limit ``X(ω, β) = X(ω_min, β) (min(k, k_min)/k_min)^{n_k}`` with
``n = (1, 1, 0, 1, 1, 2)`` for (Surge, Sway, Heave, Roll, Pitch, Yaw): the horizontal
Froude–Krylov + inertia force and the wave-slope moments grow with k, the heave force
tends to ρ g A_wp a, the yaw moment to O(k²) (Newman 1977, *Marine Hydrodynamics*,
§6.17, long-wavelength limit).

The solver applies the linear ramp-up over ``simulation.ramp_s``; these series are
unramped.  Random numbers come from ``ctx.rng(STREAM_WAVES)`` (stream 1), so a wave
field is reproducible from (seed, hour) alone.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..conventions import DOFS
from . import spectra as _sp

STREAM_WAVES = 1
STREAM_WIND = 2
STREAM_FREE_LONG_WAVES = 3

#: exponent of k in the long-wave limit of the excitation, per DoF (see module doc)
LONG_WAVE_EXPONENT = {"Surge": 1, "Sway": 1, "Heave": 0, "Roll": 1, "Pitch": 1, "Yaw": 2}
#: variance fraction above the database's ω range that triggers a warning
DROPPED_VARIANCE_WARN = 0.01


@dataclass
class WaveField:
    """The wave components of one (hour, seed) on the FFT grid of ``ctx.time``.

    Attributes: ``t0`` (s) and ``dt`` (s) of the time grid, ``n_time`` samples,
    ``n_fft`` FFT length, ``index`` (FFT bin j of each component), ``omega`` (rad/s),
    ``amplitude`` a_j (m), ``phase`` ε_j (rad), ``beta`` β_j (rad, propagation),
    ``depth`` (m) and ``g`` (m/s²); ``cache`` holds derived arrays.
    """

    t0: float
    dt: float
    n_time: int
    n_fft: int
    index: np.ndarray
    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    beta: np.ndarray
    depth: float
    g: float
    m0_target: float = 0.0
    cache: dict = field(default_factory=dict, repr=False)

    @property
    def df(self) -> float:
        """Component spacing Δf (Hz)."""
        return 1.0 / (self.n_fft * self.dt)

    @property
    def f(self) -> np.ndarray:
        return self.omega / (2 * np.pi)

    @property
    def complex_amplitude(self) -> np.ndarray:
        """A_j = a_j e^{iε_j} (m)."""
        return self.amplitude * np.exp(1j * self.phase)

    @property
    def time(self) -> np.ndarray:
        return self.t0 + self.dt * np.arange(self.n_time)

    def _shift(self, coeff):
        c = np.asarray(coeff, dtype=complex)
        if self.t0 != 0.0:
            ph = np.exp(-1j * self.omega * self.t0)
            c = c * (ph if c.ndim == 1 else ph[:, None])
        return c

    def real_series(self, coeff) -> np.ndarray:
        """Re Σ_j c_j e^{−iω_j t} on the time grid; ``coeff`` (n_comp,) or (n_comp, m)."""
        import scipy.fft  # lazy: a catalog job imports no scipy
        c = self._shift(coeff)
        shape = (self.n_fft // 2 + 1,) + c.shape[1:]
        y = np.zeros(shape, dtype=complex)
        y[self.index] = np.conj(c) * (self.n_fft / 2.0)
        return scipy.fft.irfft(y, n=self.n_fft, axis=0)[: self.n_time]

    def complex_series(self, coeff) -> np.ndarray:
        """Σ_j c_j e^{−iω_j t} (complex) on the time grid; ``coeff`` (n_comp,) or (n_comp, m)."""
        import scipy.fft  # lazy: a catalog job imports no scipy
        c = self._shift(coeff)
        y = np.zeros((self.n_fft,) + c.shape[1:], dtype=complex)
        y[self.index] = c
        return scipy.fft.fft(y, axis=0)[: self.n_time]

    def elevation(self) -> np.ndarray:
        """Incident wave elevation η(t) (m) at the CoG's horizontal position."""
        if "elevation" not in self.cache:
            self.cache["elevation"] = self.real_series(self.complex_amplitude)
        return self.cache["elevation"]


def time_grid(time) -> tuple[float, float, int]:
    """(t0, dt, n) of a uniform time vector; ValueError when it is not uniform."""
    t = np.asarray(time, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError("ctx.time: need a 1-D time vector of at least 2 samples")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if dt <= 0 or np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise ValueError("ctx.time: the excitation time grid must be uniform and increasing")
    return float(t[0]), float(dt), int(t.size)


def build_wave_field(parts, time, rng: np.random.Generator, *, f_max_hz: float,
                     f_min_hz: float = 0.0, depth: float = np.inf, g: float = 9.81,
                     band_m0: float | None = None, label: str = "waves") -> WaveField:
    """Draw the wave components of ``parts`` (see :func:`spectra.sea_state`).

    Components with ``f_min_hz < f_j ≤ f_max_hz``.  ``band_m0`` (m²), when given,
    rescales the amplitudes so that Σ a_j²/2 = band_m0 (a band-limited Hm0).  Draw
    order from ``rng``: phases, partition choice, direction deviates.
    """
    import scipy.fft  # lazy: a catalog job imports no scipy
    t0, dt, n_time = time_grid(time)
    n_fft = scipy.fft.next_fast_len(n_time, real=True)
    if n_fft % 2:
        n_fft = scipy.fft.next_fast_len(n_fft + 1, real=True)
    df = 1.0 / (n_fft * dt)
    j_max = min(int(np.floor(f_max_hz / df + 1e-9)), n_fft // 2 - 1)
    j_min = int(np.floor(f_min_hz / df + 1e-9)) + 1
    j = np.arange(j_min, max(j_max, j_min - 1) + 1)
    f = j * df
    if not parts or j.size == 0:
        empty = np.zeros(0)
        return WaveField(t0, dt, n_time, n_fft, j[:0], empty, empty, empty, empty, depth, g)
    s_parts = np.array([p.s1d(f) for p in parts])  # (n_parts, n_comp)
    s_tot = s_parts.sum(axis=0)
    m0_total = float(sum(p.m0() for p in parts))
    keep = s_tot > 1e-14 * max(s_tot.max(), 1e-300)
    j, f, s_parts, s_tot = j[keep], f[keep], s_parts[:, keep], s_tot[keep]
    n = j.size
    amp = np.sqrt(2.0 * s_tot * df)
    m0_synth = 0.5 * float(np.sum(amp**2))
    if band_m0 is not None:
        amp = amp * np.sqrt(band_m0 / m0_synth) if m0_synth > 0 else amp
        m0_target = float(band_m0)
    else:
        m0_target = m0_total
        if m0_total > 0 and (1.0 - m0_synth / m0_total) > DROPPED_VARIANCE_WARN:
            warnings.warn(
                f"{label}: {100 * (1 - m0_synth / m0_total):.1f} % of the spectrum's variance "
                f"lies outside the synthesised band {f_min_hz:.4g}–{f_max_hz:.4g} Hz "
                "(the hydrodynamic database's omega range); it is not synthesised",
                RuntimeWarning, stacklevel=2)
    phase = rng.uniform(0.0, 2 * np.pi, n)
    u_part = rng.random(n)
    u_dir = rng.random(n)
    cum = np.cumsum(s_parts, axis=0) / s_tot[None, :]
    choice = np.minimum((cum < u_part[None, :]).sum(axis=0), len(parts) - 1)
    beta = np.zeros(n)
    for ip, p in enumerate(parts):
        sel = choice == ip
        if not np.any(sel):
            continue
        if isinstance(p, _sp.Measured2D):
            beta[sel] = p.sample_directions(f[sel], u_dir[sel])
        else:
            beta[sel] = p.sample_directions(u_dir[sel])
    return WaveField(t0, dt, n_time, n_fft, j, 2 * np.pi * f, amp, phase, beta, depth, g,
                     m0_target=m0_target)


# --------------------------------------------------------------------------------------
# Transfer functions from the hydrodynamic database
# --------------------------------------------------------------------------------------

class TransferFunction:
    """Bilinear interpolation of a database variable (omega, wave_direction, influenced_dof).

    ``low`` selects the extension below the smallest ω: ``"long_wave"`` (the k-power
    limit of the module doc, for ``excitation_force``) or ``"zero"`` (for
    ``mean_drift_force``).  Above the largest ω it raises.  β is periodic: the grid
    must cover the full circle with uniform or non-uniform steps (the last-to-first
    interval wraps through 2π).
    """

    def __init__(self, hydro, var: str, dofs=DOFS, low: str = "long_wave"):
        if var not in hydro:
            raise KeyError(f"hydrodynamic database: variable {var!r} missing "
                           f"(have {sorted(hydro.data_vars)})")
        da = hydro[var]
        for dim in ("omega", "wave_direction", "influenced_dof"):
            if dim not in da.dims:
                raise ValueError(f"hydrodynamic database: {var} lacks dimension {dim!r} "
                                 f"(dims {da.dims})")
        extra = [d for d in da.dims if d not in ("omega", "wave_direction", "influenced_dof")]
        for d in extra:
            if da.sizes[d] != 1:
                raise ValueError(f"hydrodynamic database: {var} has extra dimension {d!r} "
                                 f"of size {da.sizes[d]}")
            da = da.isel({d: 0})
        om = np.asarray(da["omega"].values, dtype=float)
        ok = np.isfinite(om) & (om > 0)
        da = da.isel(omega=np.flatnonzero(ok)).sortby("omega")
        have = [str(x) for x in da["influenced_dof"].values]
        self.dofs = tuple(dofs)
        self.present = np.array([d in have for d in self.dofs])
        sel = [d for d in self.dofs if d in have]
        da = da.sel(influenced_dof=sel).transpose("omega", "wave_direction", "influenced_dof")
        beta = np.mod(np.asarray(da["wave_direction"].values, dtype=float), 2 * np.pi)
        order = np.argsort(beta)
        beta = beta[order]
        if np.any(np.diff(beta) <= 1e-12):
            raise ValueError(f"hydrodynamic database: {var} has duplicate wave directions")
        steps = np.diff(np.concatenate([beta, [beta[0] + 2 * np.pi]]))
        if steps.max() > 2.0 * np.median(steps) + 1e-9 or beta.size < 3:
            raise ValueError(
                f"hydrodynamic database: {var}.wave_direction must cover the full circle "
                f"(largest gap {np.rad2deg(steps.max()):.1f}°, median step "
                f"{np.rad2deg(np.median(steps)):.1f}°)")
        vals = np.asarray(da.values)[:, order, :]
        if np.any(~np.isfinite(vals)):
            bad = np.argwhere(~np.isfinite(vals))[0]
            raise ValueError(f"hydrodynamic database: {var} is not finite at omega="
                             f"{da['omega'].values[bad[0]]:.4g} rad/s, "
                             f"wave_direction={beta[bad[1]]:.4g} rad, dof={sel[bad[2]]}")
        self.omega = np.asarray(da["omega"].values, dtype=float)
        self.beta = np.concatenate([beta, [beta[0] + 2 * np.pi]])
        self.values = np.concatenate([vals, vals[:, :1, :]], axis=1)
        self.low = low
        self.var = var
        self.depth = float(hydro.attrs.get("water_depth", np.inf))
        self.g = float(hydro.attrs.get("g", 9.81))
        self.exponent = np.array([LONG_WAVE_EXPONENT[d] for d in sel], dtype=float)

    @property
    def omega_max(self) -> float:
        return float(self.omega[-1])

    @property
    def omega_min(self) -> float:
        return float(self.omega[0])

    def __call__(self, omega, beta, k=None) -> np.ndarray:
        """Values at (ω_j, β_j), shape (n, len(dofs)); absent DoFs are 0.

        ``k`` (rad/m), optional, the wavenumber to use in the long-wave extension
        (default: the free-wave k(ω) in the database's depth).
        """
        om = np.asarray(omega, dtype=float)
        b = np.mod(np.asarray(beta, dtype=float), 2 * np.pi)
        if om.size and om.max() > self.omega_max * (1 + 1e-9):
            raise ValueError(f"{self.var}: omega {om.max():.4g} rad/s above the database's "
                             f"range (max {self.omega_max:.4g} rad/s)")
        oc = np.clip(om, self.omega[0], self.omega[-1])
        i = np.clip(np.searchsorted(self.omega, oc) - 1, 0, len(self.omega) - 2)
        wo = (oc - self.omega[i]) / (self.omega[i + 1] - self.omega[i])
        jb = np.clip(np.searchsorted(self.beta, b, side="right") - 1, 0, len(self.beta) - 2)
        wb = (b - self.beta[jb]) / (self.beta[jb + 1] - self.beta[jb])
        v = self.values
        out = ((1 - wo) * (1 - wb))[:, None] * v[i, jb] + ((1 - wo) * wb)[:, None] * v[i, jb + 1] \
            + (wo * (1 - wb))[:, None] * v[i + 1, jb] + (wo * wb)[:, None] * v[i + 1, jb + 1]
        below = om < self.omega[0]
        if np.any(below):
            if self.low == "zero":
                out[below] = 0.0
            else:
                kk = (_sp.wavenumber(om[below], self.depth, self.g) if k is None
                      else np.asarray(k, dtype=float)[below])
                k0 = _sp.wavenumber(np.array([self.omega[0]]), self.depth, self.g)[0]
                # the power law holds for k L << 1 only: k above k(omega_min) is held there
                out[below] = out[below] * (np.minimum(kk, k0)[:, None] / k0) ** self.exponent[None, :]
        full = np.zeros((om.size, len(self.dofs)), dtype=out.dtype)
        full[:, self.present] = out
        return full


def transfer(ctx, var: str, low: str) -> TransferFunction:
    """The :class:`TransferFunction` of ``var``, built once per context (``ctx.cache``)."""
    key = f"transfer:{var}"
    if key not in ctx.cache:
        ctx.cache[key] = TransferFunction(ctx.hydro, var, low=low)
    return ctx.cache[key]


# --------------------------------------------------------------------------------------
# Context helpers
# --------------------------------------------------------------------------------------

def constants(ctx) -> tuple[float, float]:
    """(ρ kg/m³, g m/s²) from ``config.constants``, else the database attrs."""
    c = (ctx.config or {}).get("constants", {}) or {}
    attrs = getattr(ctx.hydro, "attrs", {}) if ctx.hydro is not None else {}
    rho = float(c.get("rho_kg_m3", attrs.get("rho", 1025.0)))
    g = float(c.get("g_m_s2", attrs.get("g", 9.81)))
    return rho, g


def orientation_deg(ctx) -> float:
    return float(((ctx.config or {}).get("berth", {}) or {}).get("orientation_deg", 0.0))


def hour_depth(ctx) -> float:
    """Water depth (m) of the hour: ``berth.depth_lwl_m`` + ``hour.sea_level_m``;
    else the database's ``water_depth`` attribute."""
    berth = (ctx.config or {}).get("berth", {}) or {}
    sl = ctx.hour.get("sea_level_m")
    if berth.get("depth_lwl_m") is not None and sl is not None and np.isfinite(float(sl)):
        return float(berth["depth_lwl_m"]) + float(sl)
    attrs = getattr(ctx.hydro, "attrs", {}) if ctx.hydro is not None else {}
    if "water_depth" in attrs:
        return float(attrs["water_depth"])
    raise KeyError("water depth: need config berth.depth_lwl_m and hour.sea_level_m, "
                   "or the database attribute water_depth")


def wave_field(ctx, spreading: str = "cos2s") -> WaveField:
    """The first-order wave field of (hour, seed), cached in ``ctx.cache["wave_field"]``.

    Band: 0 < f ≤ the database's largest ω / 2π.  Random stream :data:`STREAM_WAVES`.
    """
    if "wave_field" in ctx.cache:
        return ctx.cache["wave_field"]
    _, g = constants(ctx)
    depth = hour_depth(ctx)
    parts = _sp.sea_state(ctx.hour, orientation_deg(ctx), depth, g, spreading)
    tf = transfer(ctx, "excitation_force", "long_wave")
    wf = build_wave_field(parts, ctx.time, ctx.rng(STREAM_WAVES), f_max_hz=tf.omega_max / (2 * np.pi),
                          depth=depth, g=g, label="first-order waves")
    ctx.cache["wave_field"] = wf
    return wf


def excitation_from_field(wf: WaveField, tf: TransferFunction, k=None) -> np.ndarray:
    """F(t) = Re Σ A_j X(ω_j, β_j) e^{−iω_j t}, shape (n_time, 6) in N / N·m."""
    if wf.omega.size == 0:
        return np.zeros((wf.n_time, len(tf.dofs)))
    x = tf(wf.omega, wf.beta, k=k)
    return wf.real_series(wf.complex_amplitude[:, None] * x)


def first_order_excitation(ctx) -> np.ndarray:
    """First-order wave excitation (n_time, 6) for the context's hour and seed."""
    wf = wave_field(ctx)
    return excitation_from_field(wf, transfer(ctx, "excitation_force", "long_wave"))
