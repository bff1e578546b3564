"""One Capytaine frequency–direction sweep of the ship (radiation, diffraction, Kochin).

Capytaine 3.0 (Ancellin & Dias 2019, JOSS 4(36) 1341) solves the linear potential-flow
boundary-value problems with the Delhommeau (Nemoh) Green function.  Choices, measured
on this machine (Capytaine 3.0, 2-core machine):

- finite depth with ``Delhommeau(finite_depth_prony_decomposition_method="fortran")``,
  the only setting that works at the long periods (T up to ~300 s at 23 m depth); it
  kills the interpreter at ω = 0, so every ω is checked to be > 0 and finite first, and
  every expected output variable is checked to exist afterwards;
- an interior lid (``body.lid_mesh``) removes the irregular frequencies (extended
  boundary-integral method, Capytaine's ``lid_mesh``);
- the infinite-frequency added mass is solved separately with ω = ∞, **without** the lid
  (the lid halves heave A∞ there), with a deterministic Prony decomposition of the
  finite-depth Green function (:mod:`mooredsim.hydro.green`; Capytaine's is random);
- Kochin functions on ``theta`` ∈ [−Δθ, 2π + Δθ] for the far-field (Maruo 1960; Newman
  1967) mean drift, done in :mod:`mooredsim.hydro.database`.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import xarray as xr

from mooredsim import _env  # noqa: F401
from mooredsim.io.logs import Progress
from mooredsim._env import blas_single_thread

LOG = logging.getLogger("mooredsim.hydro.sweep")

REQUIRED = ("added_mass", "radiation_damping", "diffraction_force", "Froude_Krylov_force", "excitation_force")


def kochin_theta(step_deg: float = 5.0) -> np.ndarray:
    """Angles (rad) of the Kochin functions: [−Δθ, 2π + Δθ] so that every β ∈ [0, 2π) is strictly inside."""
    d = np.deg2rad(step_deg)
    n = int(round(2 * np.pi / d))
    return np.linspace(-d, 2 * np.pi + d, n + 3)


def check_omega(omega) -> np.ndarray:
    """Frequencies as a float array, ascending, each > 0 and finite (ω = 0 kills the Fortran core)."""
    omega = np.asarray(omega, dtype=float)
    bad = ~np.isfinite(omega) | (omega <= 0)
    if bad.any():
        raise ValueError(f"every omega must be > 0 and finite (the fortran Prony method dies at 0); "
                         f"bad values: {omega[bad][:5]} rad/s")
    if np.any(np.diff(omega) <= 0):
        raise ValueError("omega must be strictly ascending")
    return omega


def finite_depth_wavenumber(omega, depth: float, g: float) -> np.ndarray:
    """Wavenumber k (rad/m) of ω² = g k tanh(k h) (Newton; deep water ω²/g when h = ∞)."""
    omega = np.asarray(omega, dtype=float)
    k = omega ** 2 / g
    if not np.isfinite(depth):
        return k
    k = np.maximum(k, omega / np.sqrt(g * depth))
    for _ in range(60):
        th = np.tanh(k * depth)
        f = g * k * th - omega ** 2
        df = g * th + g * k * depth * (1 - th ** 2)
        step = f / df
        k = k - step
        if np.all(np.abs(step) <= 1e-13 * k):
            break
    return k


def first_irregular_frequency(length: float, beam: float, draught: float, g: float) -> float:
    """Estimate (rad/s) of the lowest irregular frequency of a hull of waterplane L × B and draught T.

    The irregular frequencies of the free-surface BEM are the eigenfrequencies of the
    interior Dirichlet problem of the body (John 1950, Comm. Pure Appl. Math. 3; Ohmatsu
    1975, Papers Ship Res. Inst. 48).  For a rectangular box the lowest mode is
    sin(πx/L) sin(πy/B) sinh(k(z + T)) with k = π √(1/L² + 1/B²) and ω² = g k coth(k T).
    The fine ends of a ship shorten its waterplane, which raises this frequency: the box
    value is a lower bound.  Coarse hull of docs/hydro.md: 1.36 rad/s estimated, first
    spike measured at 1.35 rad/s.
    """
    k = np.pi * np.sqrt(1.0 / length ** 2 + 1.0 / beam ** 2)
    return float(np.sqrt(g * k / np.tanh(k * draught)))


def frequency_regimes(omega, *, water_depth: float, g: float, omega_lid: float = 0.0,
                      deep_water_kh: float = np.inf) -> list[dict]:
    """Split ``omega`` into runs of equal Green function (finite / infinite depth) and lid use.

    The lid is used at ω ≥ ``omega_lid``; the infinite-depth Green function where the
    finite-depth wavenumber gives k h ≥ ``deep_water_kh``.  Returns a list of dicts
    ``{"omega", "lid", "depth"}`` in ascending ω (``depth`` = ∞ for deep water).
    """
    omega = check_omega(omega)
    k = finite_depth_wavenumber(omega, water_depth, g)
    deep = (k * water_depth >= deep_water_kh) if np.isfinite(water_depth) else np.ones(len(omega), bool)
    lid = omega >= omega_lid
    out = []
    for i, w in enumerate(omega):
        key = (bool(lid[i]), float(np.inf) if deep[i] else float(water_depth))
        if out and (out[-1]["lid"], out[-1]["depth"]) == key:
            out[-1]["omega"].append(float(w))
        else:
            out.append({"omega": [float(w)], "lid": key[0], "depth": key[1]})
    for r in out:
        r["omega"] = np.asarray(r["omega"])
    return out


def _squeeze_part(part: xr.Dataset, depth: float) -> xr.Dataset:
    """One Capytaine dataset without its size-1 water_depth / rho / g dims; coords per omega."""
    for d in ("water_depth", "rho", "g", "forward_speed"):
        if d in part.dims:
            part = part.isel({d: 0})
        if d in part.coords:
            part = part.drop_vars(d)
    om = part["omega"].values
    k = np.asarray(part["wavenumber"].values, float).reshape(-1)[: len(om)] if "wavenumber" in part.coords else None
    drop = [c for c in ("wavenumber", "wavelength", "period", "freq") if c in part.coords]
    part = part.drop_vars(drop)
    coords = {"green_water_depth": ("omega", np.full(len(om), depth))}
    if k is not None:
        coords["wavenumber"] = ("omega", k)
    return part.assign_coords(coords)


@blas_single_thread(preload=("capytaine",))
def solve_sweep(body, omega, wave_direction, *, water_depth: float, rho: float, g: float,
                kochin: bool = True, chunk: int = 8, log: logging.Logger | None = None,
                diffraction: bool = True, body_no_lid=None, omega_lid: float = 0.0,
                deep_water_kh: float = np.inf) -> xr.Dataset:
    """Radiation and diffraction of ``body`` over ``omega`` (rad/s) × ``wave_direction`` (rad).

    ``body`` carries the lid; with ``body_no_lid`` the lid-free body is solved at
    ω < ``omega_lid`` (below the irregular frequencies the lid only adds discretisation
    error: measured in docs/hydro.md).  Where the finite-depth wavenumber gives
    k h ≥ ``deep_water_kh`` the infinite-depth Green function is used (≈ 3× cheaper;
    measured difference in docs/hydro.md); elsewhere the finite-depth one with the
    fortran Prony decomposition.

    Returns Capytaine's variables (added_mass, radiation_damping, diffraction_force,
    Froude_Krylov_force, excitation_force, and kochin_radiation / kochin_diffraction when
    ``kochin``) without the water_depth / rho / g dimensions, with coordinates
    ``wavenumber`` (of the Green function used, rad/m) and ``green_water_depth``
    (m, ∞ where deep water was used) along omega.  Raises ``RuntimeError`` naming the
    missing variable or the frequency at which an output is NaN (a run that died or diverged).
    """
    import capytaine as cpt

    log = log or LOG
    omega = check_omega(omega)
    beta = np.asarray(wave_direction, dtype=float)
    if body_no_lid is None:
        omega_lid = 0.0
    regimes = frequency_regimes(omega, water_depth=water_depth, g=g, omega_lid=omega_lid, deep_water_kh=deep_water_kh)
    solvers = {
        "finite": cpt.BEMSolver(green_function=cpt.Delhommeau(finite_depth_prony_decomposition_method="fortran")),
        "deep": cpt.BEMSolver(green_function=cpt.Delhommeau()),
    }
    parts = []
    prog = Progress(len(omega), "capytaine sweep (frequencies)", log)
    t0 = time.perf_counter()
    for reg in regimes:
        b = body if reg["lid"] else body_no_lid
        solver = solvers["deep" if not np.isfinite(reg["depth"]) else "finite"]
        log.info("omega %.3f-%.3f rad/s: %s, %s", reg["omega"][0], reg["omega"][-1],
                 "lid" if reg["lid"] else "no lid", "deep water" if not np.isfinite(reg["depth"]) else
                 f"finite depth {reg['depth']:g} m")
        for i0 in range(0, len(reg["omega"]), chunk):
            om = reg["omega"][i0:i0 + chunk]
            coords = {
                "omega": om,
                "radiating_dof": list(b.dofs),
                "water_depth": [float(reg["depth"])],
                "rho": [float(rho)],
                "g": [float(g)],
            }
            if diffraction:
                coords["wave_direction"] = beta
            if kochin:
                coords["theta"] = kochin_theta()
            part = solver.fill_dataset(xr.Dataset(coords=coords), b, progress_bar=False, _check_wavelength=False)
            parts.append(_squeeze_part(part, reg["depth"]))
            prog.step(len(om))
    ds = xr.concat(parts, dim="omega", data_vars="minimal", coords="minimal", compat="override", join="outer")
    log.info("sweep of %d frequencies × %d directions: %.1f s", len(omega), len(beta), time.perf_counter() - t0)
    need = REQUIRED if diffraction else REQUIRED[:2]
    for name in need:
        if name not in ds:
            raise RuntimeError(f"Capytaine output {name!r} is missing: the run died or was cut short")
        v = ds[name].squeeze()
        nan = ~np.isfinite(v.values)
        if nan.any():
            idx = np.argwhere(nan)[0]
            om_bad = float(v["omega"].values[idx[list(v.dims).index("omega")]]) if "omega" in v.dims else float(omega[0])
            raise RuntimeError(f"Capytaine output {name!r} is NaN at omega = {om_bad:.4f} rad/s")
    return ds


@blas_single_thread(preload=("capytaine",))
def solve_infinite_frequency(body_no_lid, *, water_depth: float, rho: float, g: float) -> xr.DataArray:
    """Infinite-frequency added mass (kg, kg m, kg m²) with ω = ∞, no lid.

    The Green function is Capytaine's Delhommeau with a deterministic Prony decomposition
    (:mod:`mooredsim.hydro.green`): Capytaine's own one at ω = ∞ is drawn at random and
    changed the heave A∞ of identical runs by up to 7 %.
    """
    import capytaine as cpt

    from mooredsim.hydro.green import DeterministicDelhommeau

    solver = cpt.BEMSolver(green_function=DeterministicDelhommeau())
    coords = {"omega": [np.inf], "radiating_dof": list(body_no_lid.dofs), "water_depth": [float(water_depth)],
              "rho": [float(rho)], "g": [float(g)]}
    ds = solver.fill_dataset(xr.Dataset(coords=coords), body_no_lid, progress_bar=False, _check_wavelength=False)
    if "added_mass" not in ds:
        raise RuntimeError("Capytaine infinite-frequency run produced no added_mass")
    a = ds["added_mass"].squeeze(drop=True)
    for d in ("omega", "water_depth", "rho", "g", "period", "wavelength", "wavenumber", "freq"):
        if d in a.coords:
            a = a.drop_vars(d)
    if not np.all(np.isfinite(a.values)):
        raise RuntimeError("Capytaine infinite-frequency added mass contains NaN")
    return a
