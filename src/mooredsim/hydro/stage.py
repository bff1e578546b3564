"""The functions the hydro rules and the ``mooredsim hydro`` command call (one per output)."""

from __future__ import annotations

import logging
import os

from mooredsim.io.atomic import write_json
from mooredsim.io.logs import setup_logging

LOG = logging.getLogger("mooredsim.hydro")


def build_database_file(cfg: dict, output: str, *, log_path: str | None = None, threads: int | None = None) -> None:
    """Build the database from ``cfg`` (sections ship, berth, hydro, constants, optional simulation) into ``output``."""
    if threads:
        os.environ["OMP_NUM_THREADS"] = str(int(threads))
    log = setup_logging(log_path)
    from mooredsim.hydro.database import build_database, save_database

    ds = build_database(cfg, log=log)
    save_database(ds, output)
    log.info("wrote %s", output)


def sweep_file(cfg: dict, output: str, *, log_path: str | None = None, threads: int | None = None) -> None:
    """The panel-model sweep only (rule hydro_sweep): ``cfg`` sections ship, berth, hydro, constants."""
    if threads:
        os.environ["OMP_NUM_THREADS"] = str(int(threads))
    log = setup_logging(log_path)
    from mooredsim.hydro.database import save_database, sweep_database

    save_database(sweep_database(cfg, log=log), output)
    log.info("wrote %s", output)


def memory_file(sweep: str, cfg: dict, output: str, *, log_path: str | None = None) -> None:
    """Retardation functions + state-space fits on a sweep → the checked database (rule hydro_database).

    ``cfg`` holds ``hydro`` (retardation, state_space) and ``simulation.dt_s``.
    """
    log = setup_logging(log_path)
    from mooredsim.hydro.database import add_memory, load_database, save_database

    ds = add_memory(load_database(sweep, check=False), cfg, log=log)
    save_database(ds, output)
    log.info("wrote %s", output)


def _attr(ds, key: str):
    """A float attribute of the database, or None when an older database lacks it."""
    return float(ds.attrs[key]) if key in ds.attrs else None


def summary_file(database: str, output: str, *, log_path: str | None = None) -> dict:
    """Write the stage summary JSON: panels, run time, natural periods, largest A–K inconsistency,
    state-space fit quality and the solver's radiation state count."""
    log = setup_logging(log_path)
    from mooredsim.hydro.database import load_database
    from mooredsim.hydro.rao import natural_periods

    ds = load_database(database)
    tn = natural_periods(ds)
    order = ds["ss_order"].values
    off = ds["ss_radiating"].values != ds["ss_influenced"].values
    out = {
        "n_panels": int(ds.attrs["n_panels"]), "n_lid_panels": int(ds.attrs["n_lid_panels"]),
        "run_time_s": float(ds.attrs["run_time_s"]),
        # time per part of the stage, wall clock and process CPU (all threads), as measured
        # inside rule hydro_sweep (Capytaine) and rule hydro_database (K(t), state space)
        "sweep_time_s": _attr(ds, "sweep_time_s"),
        "sweep_cpu_s": _attr(ds, "sweep_cpu_s"),
        "database_time_s": _attr(ds, "memory_time_s"),
        "database_cpu_s": _attr(ds, "memory_cpu_s"),
        "berth_model": str(ds.attrs.get("berth_model", "image_wall" if int(ds.attrs.get("quay_wall", 0)) else "open_water")),
        "mean_drift_computed": bool(int(ds.attrs.get("mean_drift_computed", 1))),
        "displacement_kg": float(ds.attrs["displacement_kg"]), "KG_m": float(ds.attrs["KG_m"]),
        "GM_m": float(ds.attrs["GM_m"]), "water_depth_m": float(ds.attrs["water_depth"]),
        "natural_period_heave_s": tn["Heave"], "natural_period_roll_s": tn["Roll"], "natural_period_pitch_s": tn["Pitch"],
        "kernel_consistency_max": float(ds.attrs["kernel_consistency_max"]),
        "kernel_consistency_dof": str(ds.attrs["kernel_consistency_dof"]),
        "omega_mesh_limit_rad_s": float(ds.attrs["omega_mesh_limit"]),
        "state_space_min_r2": float(ds["ss_r2"].min()), "state_space_max_order": int(ds["ss_order"].max()),
        "state_space_max_impedance_error": float(ds["ss_impedance_error"].max()),
        "state_space_max_damping_error": float(ds["ss_damping_error"].max()),
        "state_space_passivity_min_eig": float(ds.attrs["ss_passivity_min_eig"]),
        # radiation states of the time-domain solver: an off-diagonal fit runs twice (K_ij = K_ji)
        "state_space_solver_states": int(order.sum() + order[off].sum()),
        "added_mass_inf_source": str(ds.attrs.get("added_mass_inf_source", "panel")),
        "mesh_hash": str(ds.attrs["mesh_hash"]), "capytaine_version": str(ds.attrs["capytaine_version"]),
    }
    write_json(out, output)
    log.info("summary %s", out)
    return out


def rao_figure_file(database: str, output: str, *, orientation_deg: float = 0.0, log_path: str | None = None) -> None:
    """Fig. 14 (free floating) as a PNG."""
    setup_logging(log_path)
    from mooredsim.hydro.database import load_database
    from mooredsim.hydro.rao import plot_rao_maps

    plot_rao_maps(load_database(database), output, orientation_deg=orientation_deg)
