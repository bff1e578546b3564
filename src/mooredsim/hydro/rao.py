"""Motion RAOs, natural periods, and the RAO maps of the paper's Fig. 14.

RAO (linear, frequency domain, e^{-iωt}):
``X(ω, β) = [−ω² (M + A(ω)) − iω B(ω) + C + C_ext]⁻¹ F(ω, β)`` per unit wave amplitude,
about the CoG (m/m for translations, rad/m for rotations).  ``C_ext`` is an optional
linearised mooring stiffness (6 × 6, N/m, N, N m/rad); without it the ship is free
floating, as in the paper's Fig. 14.

Natural periods of heave, roll and pitch: the fixed point of
``T = 2π √((M_ii + A_ii(2π/T)) / C_ii)`` with A interpolated in ω (undamped, uncoupled).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from mooredsim.conventions import beta_to_nautical, nautical_to_beta

RAO_UNITS = {"Surge": "m/m", "Sway": "m/m", "Heave": "m/m", "Roll": "rad/m", "Pitch": "rad/m", "Yaw": "rad/m"}


def motion_rao(ds: xr.Dataset, stiffness: np.ndarray | None = None) -> xr.DataArray:
    """Complex RAO (omega, wave_direction, dof) of the database ``ds`` (see module docstring)."""
    om = ds["omega"].values
    M = ds["inertia_matrix"].values
    C = ds["hydrostatic_stiffness"].values.copy()
    if stiffness is not None:
        stiffness = np.asarray(stiffness, float)
        if stiffness.shape != (6, 6):
            raise ValueError(f"stiffness must be 6 × 6, got {stiffness.shape}")
        C = C + stiffness
    # database A/B are (radiating, influenced); the equation needs (influenced, radiating)
    A = np.transpose(ds["added_mass"].values, (0, 2, 1))
    B = np.transpose(ds["radiation_damping"].values, (0, 2, 1))
    F = ds["excitation_force"].values  # (omega, beta, dof)
    X = np.empty_like(F)
    for k, w in enumerate(om):
        Z = -w ** 2 * (M + A[k]) - 1j * w * B[k] + C
        X[k] = np.linalg.solve(Z, F[k].T).T
    dofs = list(ds["influenced_dof"].values)
    return xr.DataArray(X, dims=["omega", "wave_direction", "dof"],
                        coords={"omega": om, "wave_direction": ds["wave_direction"].values, "dof": dofs},
                        attrs={"units": "m/m (translations) | rad/m (rotations)"})


def natural_periods(ds: xr.Dataset, dofs=("Heave", "Roll", "Pitch"), stiffness: np.ndarray | None = None) -> dict:
    """Undamped uncoupled natural periods (s) of ``dofs``; NaN where the stiffness is ≤ 0."""
    om = ds["omega"].values
    names = list(ds["radiating_dof"].values)
    out = {}
    for d in dofs:
        i = names.index(d)
        c = float(ds["hydrostatic_stiffness"].values[i, i]) + (float(stiffness[i, i]) if stiffness is not None else 0.0)
        m = float(ds["inertia_matrix"].values[i, i])
        a = ds["added_mass"].values[:, i, i]
        if c <= 0:
            out[d] = float("nan")
            continue
        w = np.sqrt(c / (m + a[len(a) // 2]))
        for _ in range(100):
            w_new = np.sqrt(c / (m + np.interp(w, om, a)))
            if abs(w_new - w) < 1e-10:
                break
            w = w_new
        out[d] = float(2 * np.pi / w)
    return out


def rao_map(ds: xr.Dataset, *, periods_s=None, directions_deg=None, orientation_deg: float = 0.0,
            stiffness: np.ndarray | None = None) -> xr.DataArray:
    """|RAO| on wave period (s) × nautical coming-from direction (deg), per dof.

    Rotations in deg/m (an I/O quantity), translations in m/m.  Interpolated linearly in
    ω and (periodically) in β from the database grid.
    """
    periods_s = np.linspace(5, 20, 61) if periods_s is None else np.asarray(periods_s, float)
    directions_deg = np.arange(90, 271, 5.0) if directions_deg is None else np.asarray(directions_deg, float)
    X = np.abs(motion_rao(ds, stiffness))
    beta = X["wave_direction"].values
    Xp = xr.concat([X, X.isel(wave_direction=0).assign_coords(wave_direction=2 * np.pi)], dim="wave_direction")
    b = nautical_to_beta(directions_deg, orientation_deg)
    out = Xp.interp(omega=2 * np.pi / periods_s, wave_direction=b)
    out = out.assign_coords(period=("omega", periods_s), direction_deg=("wave_direction", directions_deg))
    out = out.swap_dims(omega="period", wave_direction="direction_deg").drop_vars(["omega", "wave_direction"])
    scale = xr.DataArray([1, 1, 1, 180 / np.pi, 180 / np.pi, 180 / np.pi], dims=["dof"], coords={"dof": X["dof"]})
    out = out * scale
    out.attrs["units"] = "m/m (Surge, Sway, Heave) | deg/m (Roll, Pitch, Yaw)"
    out["period"].attrs["units"] = "s"
    out["direction_deg"].attrs["units"] = "deg (nautical, coming from)"
    del beta
    return out


def plot_rao_maps(ds: xr.Dataset, path, *, orientation_deg: float = 0.0, stiffness: np.ndarray | None = None,
                  title: str | None = None) -> None:
    """Fig. 14: |RAO| maps, period 5–20 s × direction 90–270° (nautical, from), one panel per dof (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mooredsim.io.atomic import atomic_path

    m = rao_map(ds, orientation_deg=orientation_deg, stiffness=stiffness)
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True, sharey=True, constrained_layout=True)
    for ax, d in zip(axes.ravel(), m["dof"].values):
        v = m.sel(dof=d)
        pc = ax.pcolormesh(v["period"], v["direction_deg"], v.T, shading="auto", cmap="viridis")
        fig.colorbar(pc, ax=ax, label="m/m" if d in ("Surge", "Sway", "Heave") else "deg/m")
        ax.set_title(d)
    for ax in axes[-1]:
        ax.set_xlabel("wave period T (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("wave direction, coming from (deg N)")
    kind = "with linearised moorings" if stiffness is not None else "free floating"
    berth = str(ds.attrs.get("berth_model", "image_wall" if int(ds.attrs.get("quay_wall", 0)) else "open_water"))
    kind += {"open_water": ", open water", "image_wall": ", quay wall (image method)",
             "caissons": ", beside the caissons"}.get(berth, f", {berth}")
    fig.suptitle(title or f"RAO amplitude ({kind}); bow to N: from 90° = beam (E), 180° = following (S), 270° = beam (W)")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


__all__ = ["motion_rao", "natural_periods", "rao_map", "plot_rao_maps", "beta_to_nautical"]
