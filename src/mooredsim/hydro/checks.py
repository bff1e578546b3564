"""Checks of a hydrodynamic database, on creation and on load (also of a user's database).

Each finding names the variable, the coupling (``radiating_dof → influenced_dof``) or
direction, and the frequency at fault.  Errors make :func:`raise_on_errors` raise
:class:`DatabaseError`; warnings are logged.

The problems guarded against are the usual ones of imported panel-code data
(the usual failures of panel-code databases): a run that died (missing variables), NaN,
negative diagonal damping, irregular-frequency spikes, wave directions in degrees,
wrong units, unstable or non-passive state-space fits.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import xarray as xr

from mooredsim.hydro.statespace import frequency_response

#: smallest scaled eigenvalue of the realised damping matrix accepted on load (round-off)
PASSIVITY_TOLERANCE = 1.0e-6

LOG = logging.getLogger("mooredsim.hydro.checks")

#: expected ``units`` attribute of each database variable / coordinate
UNITS = {
    "omega": "rad/s", "wave_direction": "rad", "time_lag": "s",
    "added_mass": "kg | kg m | kg m2", "added_mass_inf": "kg | kg m | kg m2",
    "radiation_damping": "kg/s | kg m/s | kg m2/s",
    "excitation_force": "N/m | N m/m", "Froude_Krylov_force": "N/m | N m/m",
    "diffraction_force": "N/m | N m/m",
    "mean_drift_force": "N/m2 | N m/m2",
    "hydrostatic_stiffness": "N/m | N | N m/rad", "inertia_matrix": "kg | kg m | kg m2",
    "retardation_kernel": "kg/s2 | kg m/s2 | kg m2/s2",
}
REQUIRED_VARS = tuple(k for k in UNITS if k not in ("omega", "wave_direction", "time_lag"))
#: a damping value below −NEG_DAMPING_TOL × max|B_ii| is an error (smaller ones are solver noise)
NEG_DAMPING_TOL = 0.01
#: an interior point deviating from the line through its neighbours by more than this
#: fraction of the coefficient's range is an irregular-frequency spike
SPIKE_TOL = 0.15


class DatabaseError(ValueError):
    """A hydrodynamic database that must not be used."""


@dataclass
class Finding:
    level: str  # "error" | "warning"
    message: str

    def __str__(self) -> str:
        return f"{self.level}: {self.message}"


def _spikes(omega: np.ndarray, y: np.ndarray):
    """Indices of interior points far from the straight line through their neighbours, worst first."""
    if len(y) < 3:
        return np.array([], dtype=int)
    scale = np.max(y) - np.min(y)
    if scale <= 0:
        return np.array([], dtype=int)
    w0, w1, w2 = omega[:-2], omega[1:-1], omega[2:]
    pred = y[:-2] + (y[2:] - y[:-2]) * (w1 - w0) / (w2 - w0)
    r = np.abs(y[1:-1] - pred) / scale
    idx = np.nonzero(r > SPIKE_TOL)[0]
    return idx[np.argsort(-r[idx], kind="stable")] + 1  # worst first


def check_database(ds: xr.Dataset, *, r2_min: float | None = None) -> list[Finding]:
    """All findings for ``ds`` (see the module docstring).  Does not raise."""
    out: list[Finding] = []
    for name in REQUIRED_VARS:
        if name not in ds:
            out.append(Finding("error", f"variable {name!r} is missing (a Capytaine run that died?)"))
    for name in ("omega", "wave_direction", "radiating_dof", "influenced_dof"):
        if name not in ds.coords:
            out.append(Finding("error", f"coordinate {name!r} is missing"))
    if any(f.level == "error" for f in out):
        return out
    for name, u in UNITS.items():
        if name in ds.variables and ds[name].attrs.get("units") != u:
            out.append(Finding("error", f"{name}: units attribute {ds[name].attrs.get('units')!r}, expected {u!r}"))
    om = ds["omega"].values.astype(float)
    if not (np.all(np.isfinite(om)) and np.all(om > 0) and np.all(np.diff(om) > 0)):
        out.append(Finding("error", "omega must be finite, > 0 and strictly ascending (rad/s)"))
    beta = ds["wave_direction"].values.astype(float)
    if np.any(beta < -1e-9) or np.any(beta >= 2 * np.pi + 1e-9):
        out.append(Finding("error", f"wave_direction spans {beta.min():g}…{beta.max():g}: expected radians in "
                                    "[0, 2π) (degrees given?)"))
    dofs = list(ds["radiating_dof"].values)
    for name in REQUIRED_VARS:
        v = ds[name]
        bad = ~np.isfinite(v.values)
        if bad.any():
            idx = np.argwhere(bad)[0]
            where = ", ".join(f"{d}={v[d].values[i]!s}" for d, i in zip(v.dims, idx) if d in v.coords)
            out.append(Finding("error", f"{name} is NaN/inf ({int(bad.sum())} values), first at {where}"))
    wall = bool(int(ds.attrs.get("quay_wall", 0))) or str(ds.attrs.get("berth_model", "open_water")) != "open_water"
    lim = float(ds.attrs.get("omega_mesh_limit", np.inf))
    valid = om <= lim
    if not valid.all():
        out.append(Finding("warning", f"{int((~valid).sum())} frequencies above the mesh limit "
                                      f"{lim:.3f} rad/s (omega up to {om.max():.3f}): not checked for spikes or negative damping"))
    B = ds["radiation_damping"].isel(omega=np.nonzero(valid)[0])
    A = ds["added_mass"].isel(omega=np.nonzero(valid)[0])
    om = om[valid]
    for d in dofs:
        b = B.sel(radiating_dof=d, influenced_dof=d).values
        ref = np.nanmax(np.abs(b))
        neg = np.nonzero(b < -NEG_DAMPING_TOL * ref)[0]
        if len(neg):
            out.append(Finding("error", f"radiation_damping {d}→{d} negative ({b[neg[0]]:.4g}) at omega = "
                                        f"{om[neg[0]]:.4f} rad/s ({len(neg)} frequencies)"))
        for var, y in (("added_mass", A.sel(radiating_dof=d, influenced_dof=d).values), ("radiation_damping", b)):
            if not np.all(np.isfinite(y)):
                continue
            sp = _spikes(om, y)
            if len(sp):
                # beside a quay wall or caissons, the (undamped or lid-damped) potential-flow gap resonances are sharp too:
                # reported, but not an error
                level, what = ("warning", "spike (gap resonance or irregular frequency)") if wall \
                    else ("error", "irregular-frequency spike")
                out.append(Finding(level, f"{var} {d}→{d}: {what} at omega = {om[sp[0]]:.4f} rad/s ({len(sp)} points)"))
    if "ss_A" in ds:
        _check_state_space(ds, out, r2_min)
    return out


def _check_state_space(ds, out, r2_min):
    """Stability of every realisation and passivity of the 6×6 realised damping
    ``Re Ĥ(iω)`` (its smallest eigenvalue scaled by ``diag(1/√max B_ii)`` ≥
    −:data:`PASSIVITY_TOLERANCE` on the dense grid of
    :func:`mooredsim.hydro.vectorfit.passivity_frequencies`, ω = 0 to 10³ ω_max)."""
    from mooredsim.hydro.vectorfit import passivity_frequencies, smallest_scaled_eigenvalue

    dofs = list(ds["radiating_dof"].values)
    om = ds["omega"].values
    n_c = ds.sizes["coupling"]
    real = []
    for c in range(n_c):
        n = int(ds["ss_order"].values[c])
        i, j = int(ds["ss_radiating"].values[c]), int(ds["ss_influenced"].values[c])
        name = f"{dofs[i]}→{dofs[j]}"
        A = ds["ss_A"].values[c, :n, :n]
        Bv = ds["ss_B"].values[c, :n]
        Cv = ds["ss_C"].values[c, :n]
        D = float(ds["ss_D"].values[c])
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(Bv)) and np.all(np.isfinite(Cv))):
            out.append(Finding("error", f"state-space fit {name}: non-finite matrix"))
            return
        lam = np.linalg.eigvals(A) if n else np.array([])
        if n and np.max(lam.real) >= 0:
            out.append(Finding("error", f"state-space fit {name} unstable: eigenvalue {lam[np.argmax(lam.real)]:.4g}"))
            return
        if r2_min is not None and "ss_r2" in ds and float(ds["ss_r2"].values[c]) < r2_min:
            out.append(Finding("warning", f"state-space fit {name}: R² = {float(ds['ss_r2'].values[c]):.3f} < {r2_min}"))
        real.append((i, j, A, Bv, Cv, D, lam))
    Bd = ds["radiation_damping"]
    bmax = np.array([float(Bd.sel(radiating_dof=d, influenced_dof=d).max()) for d in dofs])
    if not np.all(bmax > 0):
        return
    # the grid of the fit (its kernel-transform points reach 2× the last frequency)
    grid = passivity_frequencies(2.0 * float(om.max()), [r[6] for r in real])
    R = np.zeros((len(grid), 6, 6))
    for i, j, A, Bv, Cv, D, _ in real:
        h = frequency_response(A, Bv, Cv, D, grid).real
        R[:, j, i] += h
        if i != j and not any(r[0] == j and r[1] == i for r in real):
            R[:, i, j] += h  # stored once, applied both ways (reciprocity)
    R = 0.5 * (R + np.transpose(R, (0, 2, 1)))
    lam, _ = smallest_scaled_eigenvalue(R, bmax)
    k = int(np.argmin(lam))
    if lam[k] < -PASSIVITY_TOLERANCE:
        out.append(Finding("error", f"state-space radiation not passive: smallest scaled eigenvalue of the realised "
                                    f"damping matrix {lam[k]:.3g} at omega = {grid[k]:.4g} rad/s"))


def raise_on_errors(findings: list[Finding], *, source: str = "database", log: logging.Logger | None = None) -> None:
    """Log warnings; raise :class:`DatabaseError` listing every error."""
    log = log or LOG
    for f in findings:
        if f.level == "warning":
            log.warning("%s: %s", source, f.message)
    errors = [f.message for f in findings if f.level == "error"]
    if errors:
        raise DatabaseError(f"{source}: " + "; ".join(errors))
