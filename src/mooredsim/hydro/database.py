"""The hydrodynamic database: build it from the configuration, save it, load it (checked).

File format: ``docs/hydro-database.md``.  Conventions: ``docs/conventions.md`` — SI,
``wave_direction`` β in radians (propagation, anticlockwise from x), e^{-iωt}, all
coefficients about the CoG, mesh origin at the CoG's horizontal position and the still
water line.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import xarray as xr

from mooredsim import _env  # noqa: F401
from mooredsim.conventions import DOFS
from mooredsim.hydro.checks import UNITS, DatabaseError, check_database, raise_on_errors
from mooredsim.hydro.hull import build_ship_body
from mooredsim.hydro.retardation import (kernel_consistency, ogilvie_added_mass_inf, power_law_tail,
                                         retardation_kernel)
from mooredsim.hydro.statespace import symmetric_couplings
from mooredsim.hydro.vectorfit import fit_radiation, impedance, to_state_space
from mooredsim.hydro.sweep import (finite_depth_wavenumber, first_irregular_frequency, solve_infinite_frequency,
                                   solve_sweep)
from mooredsim._env import blas_single_thread

LOG = logging.getLogger("mooredsim.hydro.database")

#: dofs symmetric (Surge, Heave, Pitch) and antisymmetric (Sway, Roll, Yaw) about xOz
_SYM = np.array([0, 2, 4])
_ANTI = np.array([1, 3, 5])
CONVENTIONS = ("SI; wave_direction = propagation angle beta (rad, anticlockwise from x, [0, 2pi)); "
               "time dependence exp(-i omega t); coefficients about the CoG; mesh origin at the CoG "
               "horizontally and the still water line; see docs/conventions.md and docs/hydro-database.md")
_DROP = ("water_depth", "rho", "g", "body_name", "forward_speed", "wavelength", "period", "freq",
         "rotation_center", "theta", "kochin", "kochin_diffraction", "kochin_radiation")


def _zero_asymmetric(a: np.ndarray, axes: tuple[int, int]) -> np.ndarray:
    """Set the symmetric–antisymmetric couplings to zero (exact for a port/starboard symmetric hull)."""
    a = np.array(a, copy=True)
    i, j = axes
    idx = [slice(None)] * a.ndim
    for p, q in ((_SYM, _ANTI), (_ANTI, _SYM)):
        idx[i], idx[j] = p[:, None], q[None, :]
        if i > j:
            idx[i], idx[j] = q[None, :], p[:, None]
        a[tuple(idx)] = 0
    return a


def _mean_drift(ds_cpt: xr.Dataset, rao: xr.DataArray, log) -> np.ndarray:
    """Far-field mean drift (Maruo 1960; Capytaine ``far_field_mean_drift_force``), (omega, beta, 6).

    Frequencies solved with the infinite-depth Green function (coordinate
    ``green_water_depth`` = ∞) use the deep-water form of the formula with their deep-water
    wavenumber, the others the finite-depth form: each consistent with its Kochin functions.
    """
    import capytaine as cpt

    betas = ds_cpt["wave_direction"].values
    out = np.zeros((ds_cpt.sizes["omega"], len(betas), 6))
    depths = ds_cpt["green_water_depth"].values
    for h in np.unique(depths):
        idx = np.flatnonzero(depths == h)
        grp = ds_cpt.isel(omega=idx).assign_coords(water_depth=float(h))
        Xg = rao.isel(omega=idx)
        for k, b in enumerate(betas):
            sub = grp.sel(wave_direction=[b])
            X = Xg.sel(wave_direction=[b])
            dr = cpt.post_pro.far_field_mean_drift_force(X, sub)
            for n, dof in ((0, "drift_force_surge"), (1, "drift_force_sway"), (5, "drift_force_yaw")):
                v = dr[dof].values[:, 0, 0]
                out[idx, k, n] = np.real(v)
    return out


def _units(ds: xr.Dataset) -> xr.Dataset:
    for name, u in UNITS.items():
        if name in ds.variables:
            ds[name].attrs["units"] = u
    return ds


def build_database(cfg: dict, *, log: logging.Logger | None = None) -> xr.Dataset:
    """Build the hydrodynamic database from the full configuration ``cfg``: the panel-model
    sweep (:func:`sweep_database`) then the radiation memory (:func:`add_memory`).

    Returns the Dataset of ``docs/hydro-database.md``, already checked (raises
    :class:`DatabaseError`).
    """
    return add_memory(sweep_database(cfg, log=log), cfg, log=log)


@blas_single_thread(preload=("capytaine",))
def sweep_database(cfg: dict, *, log: logging.Logger | None = None) -> xr.Dataset:
    """The Capytaine frequency–direction sweep of the configured hull, without K(t).

    Reads ``ship``, ``berth.depth_lwl_m``, ``constants``, ``hydro`` (mesh, omega range,
    direction step, sea level, quay wall, caissons, retardation, state space); with
    ``hydro.caissons.enabled`` also the caisson and fender tables and ``ship.midship_x_m``
    (:func:`mooredsim.hydro.berth.berth_geometry`) and ``simulation.dt_s``
    (the step of K(t); 0.2 s when absent).  Returns the Dataset of
    ``docs/hydro-database.md``, already checked (raises :class:`DatabaseError`).
    """
    import capytaine as cpt

    log = log or LOG
    t0, c0 = time.perf_counter(), time.process_time()
    ship, hydro, const = cfg["ship"], cfg["hydro"], cfg["constants"]
    rho, g = float(const["rho_kg_m3"]), float(const["g_m_s2"])
    depth = float(cfg["berth"]["depth_lwl_m"]) + float(hydro["sea_level_m"])
    omega = np.linspace(float(hydro["omega_min_rad_s"]), float(hydro["omega_max_rad_s"]), int(hydro["n_omega"]))
    step = float(hydro["wave_direction_step_deg"])
    if not 0 < step <= 180 or abs(360 / step - round(360 / step)) > 1e-9:
        raise ValueError(f"hydro.wave_direction_step_deg must divide 360, got {step}")
    beta = np.deg2rad(np.arange(0.0, 360.0 - 1e-9, step))
    sb = build_ship_body(ship, hydro, const)
    quay = hydro.get("quay_wall", {}) or {}
    caissons = hydro.get("caissons", {}) or {}
    if quay.get("enabled") and caissons.get("enabled"):
        raise ValueError("hydro.quay_wall.enabled and hydro.caissons.enabled are both true: choose one berth model")
    mode = berth_mode(hydro)
    omega_lid, deep_kh = 0.0, np.inf
    berth_info: dict = {}
    if mode == "caissons":
        from mooredsim.hydro.berth import build_berth_model, solve_berth_infinite_frequency, solve_berth_sweep

        model = build_berth_model(cfg, sb, depth)
        omega_lid, _ = sweep_options(hydro, sb, g)
        berth_info = dict(caisson_gap_m=model.gap_m, n_caisson_panels=model.n_caisson_panels,
                          n_caisson_lid_panels=model.n_caisson_lid_panels, n_damping_lid_panels=model.n_patch_panels,
                          damping_lid_epsilon=model.epsilon, caisson_panel_size_m=float(caissons.get("panel_size_m", 3.0)),
                          omega_mesh_limit_caissons=model.omega_mesh_limit_caissons)
        log.info("caissons: %d wall + %d lid panels, hull %d panels (full mesh), gap %.2f m, damping lid %d panels "
                 "(epsilon %g); lids at omega >= %.3f rad/s", model.n_caisson_panels, model.n_caisson_lid_panels,
                 model.n_ship_panels, model.gap_m, model.n_patch_panels, model.epsilon, omega_lid)
        ds_cpt = solve_berth_sweep(model, omega, beta, water_depth=depth, rho=rho, g=g, omega_lid=omega_lid, log=log)
        a_inf = solve_berth_infinite_frequency(model, water_depth=depth, rho=rho, g=g)
    elif mode == "image_wall":
        from mooredsim.hydro.quay import solve_with_quay_wall

        ds_cpt, a_inf = solve_with_quay_wall(sb, omega, beta, water_depth=depth, rho=rho, g=g,
                                             gap_m=float(quay["gap_m"]), beam_m=float(ship["beam_m"]), log=log)
    else:
        omega_lid, deep_kh = sweep_options(hydro, sb, g)
        log.info("lid at omega >= %.3f rad/s; deep-water Green function at k h >= %g", omega_lid, deep_kh)
        ds_cpt = solve_sweep(sb.body, omega, beta, water_depth=depth, rho=rho, g=g, kochin=True, log=log,
                             body_no_lid=sb.body_no_lid, omega_lid=omega_lid, deep_water_kh=deep_kh)
        a_inf = solve_infinite_frequency(sb.body_no_lid, water_depth=depth, rho=rho, g=g)
    dofs = list(DOFS)
    K_hs = sb.body.compute_hydrostatic_stiffness(rho=rho, g=g).sel(influenced_dof=dofs, radiating_dof=dofs).values
    # port/starboard symmetry holds for the parametric hull in open water only (a wall or
    # caissons on the starboard side couple sway, roll and yaw with surge, heave and pitch)
    symmetric = sb.info.get("mesh_source") == "parametric" and mode == "open_water"

    def sq(name):
        v = ds_cpt[name]
        for d in ("water_depth", "rho", "g", "forward_speed"):
            if d in v.dims:
                v = v.isel({d: 0})
        return v

    am = sq("added_mass").transpose("omega", "radiating_dof", "influenced_dof").sel(radiating_dof=dofs, influenced_dof=dofs)
    bd = sq("radiation_damping").transpose("omega", "radiating_dof", "influenced_dof").sel(radiating_dof=dofs, influenced_dof=dofs)
    ex = {n: sq(n).transpose("omega", "wave_direction", "influenced_dof").sel(influenced_dof=dofs).values
          for n in ("excitation_force", "Froude_Krylov_force", "diffraction_force")}
    A, Bv = am.values.astype(float), bd.values.astype(float)
    Ainf = a_inf.transpose("radiating_dof", "influenced_dof").sel(radiating_dof=dofs, influenced_dof=dofs).values
    if symmetric:
        A, Bv = _zero_asymmetric(A, (1, 2)), _zero_asymmetric(Bv, (1, 2))
        Ainf, K_hs = _zero_asymmetric(Ainf, (0, 1)), _zero_asymmetric(K_hs, (0, 1))
    # mean drift from the free-floating RAO (the ship's real inertia and hydrostatics)
    if mode != "open_water":
        drift = np.zeros((len(omega), len(beta), 6))
        log.warning("%s: the far-field (Maruo) mean drift is not valid beside a structure and Capytaine 3.0 has "
                    "no near-field drift: mean_drift_force is set to zero (attribute mean_drift_computed = 0)",
                    mode.replace("_", " "))
    else:
        work = ds_cpt.copy()
        work["inertia_matrix"] = xr.DataArray(sb.inertia_matrix, dims=["influenced_dof", "radiating_dof"],
                                              coords={"influenced_dof": dofs, "radiating_dof": dofs})
        work["hydrostatic_stiffness"] = xr.DataArray(K_hs, dims=["influenced_dof", "radiating_dof"],
                                                     coords={"influenced_dof": dofs, "radiating_dof": dofs})
        for d in ("water_depth", "rho", "g"):
            if d in work.dims:
                work = work.isel({d: 0})
        work = work.assign_coords(rho=rho, g=g)
        rao = cpt.post_pro.rao(work)
        drift = _mean_drift(work, rao, log)
    coords = {
        "omega": ("omega", omega), "wave_direction": ("wave_direction", beta),
        "radiating_dof": ("radiating_dof", dofs), "influenced_dof": ("influenced_dof", dofs),
    }
    ds = xr.Dataset(coords=coords)
    ds["omega"].attrs.update(long_name="angular frequency")
    ds["wave_direction"].attrs.update(long_name="wave propagation direction beta, anticlockwise from x")
    # the physical (finite-depth) wavenumber, also where the deep-water Green function was used
    ds = ds.assign_coords(wavenumber=("omega", finite_depth_wavenumber(omega, depth, g)))
    ds["wavenumber"].attrs["units"] = "rad/m"
    rd = ("omega", "radiating_dof", "influenced_dof")
    ds["added_mass"] = (rd, A)
    ds["radiation_damping"] = (rd, Bv)
    ds["added_mass_inf"] = (("radiating_dof", "influenced_dof"), Ainf)
    fd = ("omega", "wave_direction", "influenced_dof")
    for n, v in ex.items():
        ds[n] = (fd, v)
    ds["mean_drift_force"] = (fd, drift)
    ds["hydrostatic_stiffness"] = (("influenced_dof", "radiating_dof"), K_hs)
    ds["inertia_matrix"] = (("influenced_dof", "radiating_dof"), sb.inertia_matrix)
    ds.attrs.update(
        rho=rho, g=g, water_depth=depth, sea_level_m=float(hydro["sea_level_m"]),
        cog_ship_frame=sb.cog_ship_frame, displacement_kg=sb.mass, KG_m=sb.KG, GM_m=sb.GM, KB_m=sb.KB, BM_m=sb.BM,
        n_panels=sb.n_panels, n_lid_panels=sb.n_lid_panels, mesh_hash=sb.mesh_hash,
        capytaine_version=cpt.__version__, quay_wall=int(mode == "image_wall"), berth_model=mode,
        mean_drift_computed=int(mode == "open_water"),
        quay_gap_m=float(quay.get("gap_m", np.nan)) if quay.get("enabled") else np.nan,
        omega_mesh_limit=sb.omega_mesh_limit, omega_lid_min=float(omega_lid), deep_water_kh=float(deep_kh),
        mesh_spacing=str(hydro["mesh"].get("spacing", "uniform")),
        conventions=CONVENTIONS, mesh_source=str(sb.info.get("mesh_source")),
    )
    ds.attrs.update(berth_info)
    for key in ("block_coefficient", "midship_coefficient_mesh", "hull_exponent"):
        if key in sb.info:
            ds.attrs[key] = float(sb.info[key])
    ds = _units(ds)
    ds.attrs["sweep_time_s"] = time.perf_counter() - t0
    ds.attrs["sweep_cpu_s"] = time.process_time() - c0
    log.info("panel-model sweep done in %.1f s", ds.attrs["sweep_time_s"])
    return ds


def berth_mode(hydro: dict) -> str:
    """The berth model of the sweep: ``open_water``, ``image_wall`` (``hydro.quay_wall``) or
    ``caissons`` (``hydro.caissons``; :mod:`mooredsim.hydro.berth`)."""
    if (hydro.get("caissons", {}) or {}).get("enabled"):
        return "caissons"
    if (hydro.get("quay_wall", {}) or {}).get("enabled"):
        return "image_wall"
    return "open_water"


def sweep_options(hydro: dict, sb, g: float) -> tuple[float, float]:
    """(ω from which the lid is used, k h from which deep water is used) for the sweep.

    ``hydro.lid_omega_fraction`` × the estimated first irregular frequency of the hull
    (:func:`mooredsim.hydro.sweep.first_irregular_frequency` on the mesh's waterline
    length, beam and draught; 0 = lid everywhere) and ``hydro.deep_water_kh`` (absent or
    null: finite depth everywhere).
    """
    frac = float(hydro.get("lid_omega_fraction", 0.0))
    if frac < 0:
        raise ValueError(f"hydro.lid_omega_fraction must be >= 0, got {frac}")
    v = np.asarray(sb.body_no_lid.mesh.merged().vertices if hasattr(sb.body_no_lid.mesh, "merged")
                   else sb.body_no_lid.mesh.vertices)
    length, beam, draught = np.ptp(v[:, 0]), np.ptp(v[:, 1]), -v[:, 2].min()
    omega_lid = frac * first_irregular_frequency(length, beam, draught, g) if frac > 0 else 0.0
    kh = hydro.get("deep_water_kh")
    kh = np.inf if kh is None else float(kh)
    if not kh > 0:
        raise ValueError(f"hydro.deep_water_kh must be > 0 (or null for finite depth everywhere), got {kh}")
    return omega_lid, kh


@blas_single_thread(preload=("scipy.linalg",))
def add_memory(sweep: xr.Dataset, cfg: dict, *, log: logging.Logger | None = None) -> xr.Dataset:
    """Retardation functions and state-space fits on top of a sweep; the checked database.

    Reads ``hydro.retardation`` (memory, taper, tail, added_mass_inf), ``hydro.state_space``
    (max order, R² target) and ``simulation.dt_s`` (the step of K(t); 0.2 s when absent).
    Cheap compared with the sweep, so the workflow runs it as its own rule: a change of
    these settings does not rerun Capytaine.

    K(t) is the cosine transform of B(ω) with, by default (``tail: power_law``), the
    unresolved part above ``omega_mesh_limit`` replaced by a fitted algebraic tail
    (:func:`mooredsim.hydro.retardation.power_law_tail`); ``added_mass_inf: ogilvie``
    (default) replaces A∞ by the value consistent with A(ω) and K(t) over
    T = 30 s … the mesh limit (:func:`mooredsim.hydro.retardation.ogilvie_added_mass_inf`),
    keeping the panel model's one as ``added_mass_inf_panel``.
    """
    log = log or LOG
    t0, c0 = time.perf_counter(), time.process_time()
    hydro = cfg["hydro"]
    ret = hydro["retardation"]
    ds = sweep.copy()
    if "added_mass_inf_panel" in ds:  # a database rebuilt: start again from the panel model's A∞
        ds["added_mass_inf"] = ds["added_mass_inf_panel"].copy()
    for v in ("retardation_kernel", "ss_A", "ss_B", "ss_C", "ss_D", "ss_order", "ss_r2", "ss_radiating",
              "ss_influenced", "ss_impedance_error", "ss_damping_error", "ss_impedance_error_omega",
              "ss_damping_error_omega", "added_mass_inf_panel", "kernel_tail_exponent"):
        if v in ds:
            ds = ds.drop_vars(v)
    ds = ds.drop_dims([d for d in ("time_lag", "coupling", "ss_row", "ss_col") if d in ds.dims])
    omega = ds["omega"].values
    Bv = ds["radiation_damping"].transpose("omega", "radiating_dof", "influenced_dof").values
    mem = float(ret["memory_s"])
    dt_k = float(cfg.get("simulation", {}).get("dt_s", 0.2))
    tail = str(ret.get("tail", "none"))
    if tail not in ("power_law", "none"):
        raise ValueError(f"hydro.retardation.tail must be 'power_law' or 'none', got {tail!r}")
    ainf_mode = str(ret.get("added_mass_inf", "panel"))
    if ainf_mode not in ("ogilvie", "panel"):
        raise ValueError(f"hydro.retardation.added_mass_inf must be 'ogilvie' or 'panel', got {ainf_mode!r}")
    omega_lim = float(ds.attrs.get("omega_mesh_limit", np.inf))
    dofs = list(ds["radiating_dof"].values)
    rd = ("radiating_dof", "influenced_dof")
    if tail == "power_law" and omega_lim < omega[-1]:
        Bv, p = power_law_tail(omega, Bv, omega_lim)
        ds["kernel_tail_exponent"] = (rd, p, {"units": "1", "long_name": "exponent p of the damping tail "
                                                                        "B_m (omega_m/omega)^p above omega_mesh_limit"})
        log.info("damping above the mesh limit %.3f rad/s replaced by power-law tails (diagonal p = %s)", omega_lim,
                 ", ".join(f"{d} {p[k, k]:.2f}" for k, d in enumerate(dofs)))
    # B is used up to the last frequency (cutting it at the mesh limit loses the slowly
    # decaying sway/yaw damping: measured A–K inconsistency 5 % instead of 1 %), rolled off
    # over the last 20 % of the band
    omega_cut = float(omega[-1])
    t, K = retardation_kernel(omega, Bv, memory_s=mem, dt_s=dt_k, taper=ret.get("taper", "cosine"),
                              omega_cut=omega_cut)
    ds = ds.assign_coords(time_lag=("time_lag", t))
    ds["retardation_kernel"] = (("time_lag", "radiating_dof", "influenced_dof"), K)
    if ainf_mode == "ogilvie":
        band = (2 * np.pi / 30.0, min(omega_lim, float(omega[-1])))
        A = ds["added_mass"].transpose("omega", "radiating_dof", "influenced_dof").values
        ds["added_mass_inf_panel"] = ds["added_mass_inf"].copy()
        ds["added_mass_inf_panel"].attrs.update(long_name="A_inf of the panel model (Capytaine omega = inf)")
        ainf = ogilvie_added_mass_inf(t, K, omega, A, band)
        ds["added_mass_inf"] = (rd, ainf, {"long_name": "A_inf consistent with A(omega) and K(t) (Ogilvie 1964)"})
        ds.attrs["added_mass_inf_band"] = np.asarray(band)
        rel = {d: (ainf[k, k] - float(ds["added_mass_inf_panel"].values[k, k])) /
               float(np.max(np.abs(A[(omega >= band[0]) & (omega <= band[1]), k, k]))) for k, d in enumerate(dofs)}
        log.info("A_inf from Ogilvie's relation over %.3f-%.3f rad/s; minus the panel A_inf, / max A: %s", *band,
                 ", ".join(f"{d} {100 * v:+.1f} %" for d, v in rel.items()))
    ds.attrs["added_mass_inf_source"] = ainf_mode
    ds.attrs["kernel_tail"] = tail
    _add_state_space(ds, hydro, log)
    ds = _units(ds)
    ds.attrs.update(omega_cut_kernel=omega_cut, memory_s=mem, taper=str(ret.get("taper", "cosine")))
    cons = kernel_consistency(ds)
    ds.attrs["kernel_consistency_max"] = float(cons.max())
    ds.attrs["kernel_consistency_dof"] = str(cons["dof"].values[int(np.argmax(cons.values))])
    ds.attrs["memory_time_s"] = time.perf_counter() - t0
    ds.attrs["memory_cpu_s"] = time.process_time() - c0
    ds.attrs["run_time_s"] = float(ds.attrs.get("sweep_time_s", 0.0)) + ds.attrs["memory_time_s"]
    raise_on_errors(check_database(ds), source="built database", log=log)
    log.info("database built in %.1f s; largest A–K inconsistency %.3f (%s)", ds.attrs["run_time_s"],
             ds.attrs["kernel_consistency_max"], ds.attrs["kernel_consistency_dof"])
    return ds


def radiation_fit_data(ds: xr.Dataset):
    """Target of the state-space fit from a database with ``retardation_kernel``.

    Returns ``(omega, H, Z, Bmax, band, omega_tail, H_tail)``: ω = 0, the database
    frequencies up to ``omega_mesh_limit`` and 3 points in each interval between them
    (A and B by monotone piecewise-cubic (PCHIP) interpolation, which does not ring at
    a kink of the panel data) (rad/s); ``H = B + iω(A − A∞)`` (H = 0 at
    ω = 0: B(0) = 0); ``Z = −ω²(M + A) − iωB + C``; ``Bmax`` the largest B_ii there;
    ``band`` the frequencies of wave periods 5–30 s where the criteria are judged (as
    :func:`mooredsim.hydro.retardation.kernel_consistency`);
    beyond the mesh limit up to twice the last frequency, the transform of the stored
    kernel ``∫K(t) e^{−iωt} dt`` (trapezoid), the high-frequency behaviour the
    convolution path has.
    """
    om = ds["omega"].values.astype(float)
    lim = min(float(ds.attrs.get("omega_mesh_limit", np.inf)), float(om[-1]))
    sel = om <= lim
    mat = ("omega", "influenced_dof", "radiating_dof")
    A = ds["added_mass"].transpose(*mat).values[sel].astype(float)
    B = ds["radiation_damping"].transpose(*mat).values[sel].astype(float)
    M = ds["inertia_matrix"].transpose("influenced_dof", "radiating_dof").values.astype(float)
    C = ds["hydrostatic_stiffness"].transpose("influenced_dof", "radiating_dof").values.astype(float)
    Ainf = ds["added_mass_inf"].transpose("influenced_dof", "radiating_dof").values.astype(float)
    # the database frequencies and 3 points in each interval (PCHIP of A and B):
    # a lightly damped resonance (roll) falls between database frequencies
    from scipy.interpolate import PchipInterpolator

    wd = om[sel]
    w = np.unique(np.concatenate([wd] + [np.linspace(a, b, 5)[1:-1] for a, b in zip(wd[:-1], wd[1:])]))
    A = PchipInterpolator(wd, A, axis=0)(w)
    B = PchipInterpolator(wd, B, axis=0)(w)
    omega = np.concatenate([[0.0], w])
    H = np.concatenate([np.zeros((1, 6, 6), complex), B + 1j * w[:, None, None] * (A - Ainf[None])])
    Z = impedance(w, M, A, B, C)
    Z = np.concatenate([impedance(np.zeros(1), M, A[:1], np.zeros((1, 6, 6)), C), Z])
    Bmax = np.array([B[:, k, k].max() for k in range(6)])
    band = (omega >= 2 * np.pi / 30.0) & (omega <= 2 * np.pi / 5.0)
    K = ds["retardation_kernel"].transpose("time_lag", "influenced_dof", "radiating_dof").values.astype(float)
    tl = ds["time_lag"].values.astype(float)
    wq = np.full(tl.size, tl[1] - tl[0])
    wq[0] *= 0.5
    wq[-1] *= 0.5
    omega_tail = np.linspace(lim, 2.0 * om[-1], 31)[1:]
    H_tail = np.einsum("wt,tij->wij", np.exp(-1j * np.outer(omega_tail, tl)) * wq[None], K)
    return omega, H, Z, Bmax, band, omega_tail, H_tail


def _add_state_space(ds: xr.Dataset, hydro: dict, log) -> None:
    """Fit every non-zero coupling (i ≤ j) in the frequency domain, passive as a 6×6
    system (:mod:`mooredsim.hydro.vectorfit`); store padded matrices (see the file
    format) and the fit report; raise :class:`DatabaseError` naming the worst coupling
    and frequency of each criterion not met."""
    from mooredsim.hydro.statespace import impulse_response, r_squared

    ss = hydro["state_space"]
    max_order = int(ss["max_order"])
    ez_max, eb_max = float(ss["impedance_error_max"]), float(ss["damping_error_max"])
    # the fit aims at its targets (orders grow until they are met, up to max_order); the
    # build fails only above the acceptance limits
    ez_aim, eb_aim = float(ss["impedance_error_target"]), float(ss["damping_error_target"])
    eig_min = float(ss["passivity_eig_min"])
    K = ds["retardation_kernel"].values
    t = ds["time_lag"].values
    pairs = symmetric_couplings(K, ds["radiating_dof"].values)
    omega, H, Z, Bmax, band, om_t, H_t = radiation_fit_data(ds)
    res = fit_radiation(omega, H, Z, Bmax, pairs, max_order=max_order, impedance_error_max=ez_aim,
                        damping_error_max=eb_aim, band=band, omega_tail=om_t, H_tail=H_t, log=log)
    n = len(pairs)
    width = max([res["order"][p] for p in pairs] + [1])
    sA = np.zeros((n, width, width))
    sB = np.zeros((n, width))
    sC = np.zeros((n, width))
    sD = np.zeros(n)
    order = np.zeros(n, dtype=int)
    r2 = np.zeros(n)
    ez = np.zeros(n)
    eb = np.zeros(n)
    ez_w = np.zeros(n)
    eb_w = np.zeros(n)
    stable = np.zeros(n, bool)
    for c, p in enumerate(pairs):
        Am, Bm, Cm = to_state_space(*res["fits"][p])
        o = Am.shape[0]
        sA[c, :o, :o], sB[c, :o], sC[c, :o] = Am, Bm, Cm
        order[c] = o
        r2[c] = r_squared(K[:, p[0], p[1]], impulse_response(Am, Bm, Cm, t))
        ez[c], eb[c] = res["eZ"][p].max(), res["eB"][p].max()
        ez_w[c], eb_w[c] = omega[int(np.argmax(res["eZ"][p]))], omega[int(np.argmax(res["eB"][p]))]
        stable[c] = bool(np.max(np.linalg.eigvals(Am).real) < 0)
    ds["ss_A"] = (("coupling", "ss_row", "ss_col"), sA, {"units": "1/s"})
    ds["ss_B"] = (("coupling", "ss_row"), sB, {"units": "1 (scaled)"})
    ds["ss_C"] = (("coupling", "ss_row"), sC, {"units": "K units (scaled)"})
    ds["ss_D"] = (("coupling",), sD, {"units": "kg/s | kg m/s | kg m2/s"})
    ds["ss_order"] = (("coupling",), order, {"units": "1"})
    ds["ss_r2"] = (("coupling",), r2, {"units": "1", "long_name": "R2 of the impulse response against K(t)"})
    ds["ss_impedance_error"] = (("coupling",), ez, {"units": "1", "long_name": "max over the band of "
                                "omega |H_fit - H| / sqrt(|Z_ii| |Z_jj|)"})
    ds["ss_damping_error"] = (("coupling",), eb, {"units": "1", "long_name": "max over the band of "
                              "|B_fit - B| / sqrt(max B_ii max B_jj)"})
    ds["ss_impedance_error_omega"] = (("coupling",), ez_w, {"units": "rad/s"})
    ds["ss_damping_error_omega"] = (("coupling",), eb_w, {"units": "rad/s"})
    ds["ss_radiating"] = (("coupling",), np.array([p[0] for p in pairs], dtype=int), {"units": "1"})
    ds["ss_influenced"] = (("coupling",), np.array([p[1] for p in pairs], dtype=int), {"units": "1"})
    dofs = ds["radiating_dof"].values
    names = [f"{dofs[i]}-{dofs[j]}" for i, j in pairs]
    ds.coords["coupling"] = ("coupling", names)  # in place: ds is the caller's
    ds.attrs.update(ss_method="vector_fitting_passive", ss_passivity_min_eig=res["min_eig"],
                    ss_passivity_min_eig_omega=res["omega_min_eig"], ss_passivity_constraints=int(res["constraints"]))
    log.info("state-space fits (vector fitting, %d passivity constraints): %s", res["constraints"],
             ", ".join(f"{nm} n={o} eZ={a:.4f}@{wa:.3f} eB={b:.4f}@{wb:.3f}"
                       for nm, o, a, wa, b, wb in zip(names, order, ez, ez_w, eb, eb_w)))
    log.info("realised damping matrix: smallest scaled eigenvalue %.3g at omega = %.4g rad/s (total states %d)",
             res["min_eig"], res["omega_min_eig"], int(order.sum()))
    msgs = []
    k = int(np.argmax(ez))
    if ez[k] > ez_max:
        msgs.append(f"impedance-relative error {ez[k]:.4f} > hydro.state_space.impedance_error_max {ez_max} "
                    f"in coupling {names[k]} at omega = {ez_w[k]:.4f} rad/s")
    k = int(np.argmax(eb))
    if eb[k] > eb_max:
        msgs.append(f"damping error {eb[k]:.4f} > hydro.state_space.damping_error_max {eb_max} "
                    f"in coupling {names[k]} at omega = {eb_w[k]:.4f} rad/s")
    if res["min_eig"] < eig_min:
        msgs.append(f"not passive: smallest scaled eigenvalue of the realised damping {res['min_eig']:.3g} < "
                    f"hydro.state_space.passivity_eig_min {eig_min} at omega = {res['omega_min_eig']:.4g} rad/s")
    if not stable.all():
        k = int(np.nonzero(~stable)[0][0])
        msgs.append(f"unstable realisation of coupling {names[k]}")
    if msgs:
        raise DatabaseError("state-space radiation fit: " + "; ".join(msgs))


def save_database(ds: xr.Dataset, path) -> None:
    """Write ``ds`` to netCDF atomically; complex variables split on a ``complex`` dim (re, im)."""
    from mooredsim.io.atomic import write_netcdf

    out = ds.copy()
    for name in list(out.data_vars):
        if np.iscomplexobj(out[name].values):
            v = out[name]
            out[name] = xr.concat([v.real, v.imag], dim=xr.DataArray(["re", "im"], dims="complex", name="complex"))
            out[name].attrs = dict(v.attrs)
    attrs = {}
    for k, v in out.attrs.items():
        attrs[k] = np.asarray(v) if isinstance(v, (list, tuple, np.ndarray)) else v
    out.attrs = attrs
    for c in ("radiating_dof", "influenced_dof", "coupling"):
        if c in out.coords:
            out[c] = out[c].astype(str)
    write_netcdf(out, path)


def load_database(path, check: bool = True) -> xr.Dataset:
    """Read a database written by :func:`save_database` (or a compatible one); complex merged back.

    With ``check`` the checks of :mod:`mooredsim.hydro.checks` run and errors raise
    :class:`mooredsim.hydro.checks.DatabaseError`.

    The file is opened with the ``netcdf4`` engine (netCDF-4/HDF5 and netCDF-3 files):
    without an engine xarray loads every installed backend's entry point to guess one,
    which costs about 0.5 s CPU per process in this environment (a third-party backend
    imports dask and s3fs) — once per catalog job.
    """
    with xr.open_dataset(path, engine="netcdf4") as f:
        ds = f.load()
    if "complex" in ds.dims:
        for name in list(ds.data_vars):
            if "complex" in ds[name].dims:
                v = ds[name]
                ds[name] = (v.sel(complex="re", drop=True) + 1j * v.sel(complex="im", drop=True)).assign_attrs(v.attrs)
        ds = ds.drop_dims("complex", errors="ignore") if not any("complex" in ds[v].dims for v in ds.data_vars) else ds
        if "complex" in ds.coords:
            ds = ds.drop_vars("complex")
    if check:
        raise_on_errors(check_database(ds), source=str(path))
    return ds
