"""Regenerate the full time series of any catalog run, exactly as its job analysed it.

A catalog store keeps summaries only.  Because a run depends only on (configuration,
hour, seed) and the configuration — every random stream is seeded from (seed, hour
index, stream), ``docs/conventions.md`` — :func:`regenerate` rebuilds the solver Dataset
of one run bit for bit with the same calls a job makes
(:func:`mooredsim.catalog.jobs.simulate_run`).
"""

from __future__ import annotations

import os
from pathlib import Path

import xarray as xr

from mooredsim.catalog import jobs
from mooredsim.io.atomic import write_netcdf
from mooredsim._env import blas_single_thread


class RegenerateError(ValueError):
    """An unknown configuration id or hour id (names it and the valid range)."""


def find_hour(cfg: dict, hour_id: str) -> dict:
    """The hour record of ``hour_id`` from the configuration's hours table."""
    from mooredsim.config.hours import hour_record, read_hours

    df = read_hours(cfg["hours_table"])
    rows = df.loc[df["hour_id"].astype(str) == str(hour_id)]
    if rows.empty:
        raise RegenerateError(f"hour {hour_id!r} is not in {cfg['hours_table']} "
                              f"(hours: {', '.join(df['hour_id'].astype(str))})")
    return hour_record(rows.iloc[0].to_dict())


def find_row(cfg: dict, config_id: int) -> dict:
    """The catalog row of ``config_id`` (plain values, as a job's ``params.rows``)."""
    from mooredsim.catalog.design import build_catalog

    cat = build_catalog(cfg)
    rows = cat.loc[cat["config_id"] == int(config_id)]
    if rows.empty:
        raise RegenerateError(f"configuration {config_id} is not in the catalog (0..{len(cat) - 1})")
    return jobs._plain(rows.iloc[0].to_dict())


@blas_single_thread
def regenerate(cfg: dict, hydro, config_id: int, hour_id: str, seed: int) -> xr.Dataset:
    """The solver Dataset of run (``config_id``, ``hour_id``, ``seed``) under ``cfg``
    (a validated configuration) and the hydrodynamic database ``hydro`` (Dataset or path)."""
    seeds = [int(s) for s in cfg["simulation"]["seeds"]]
    if int(seed) not in seeds:
        raise RegenerateError(f"seed {seed} is not one of simulation.seeds {seeds}")
    ds = jobs.simulate_run(jobs.physics_config(cfg), hydro, find_row(cfg, config_id),
                           find_hour(cfg, hour_id), int(seed))
    ds.attrs.update({"config_id": int(config_id), "hour_id": str(hour_id), "seed": int(seed),
                     "regenerated_by": "mooredsim regenerate"})
    return ds


def regenerate_to_file(config_files, config_id: int, hour_id: str, seed: int, out, *,
                       hydro_path=None, base_dir=None) -> Path:
    """Load the configuration files, regenerate one run, write it as netCDF (atomic).

    ``hydro_path`` defaults to ``<results_dir>/hydro/hydrodb.nc`` under ``base_dir``
    (default: the current directory, where the workflow ran).
    """
    from mooredsim.config import load_config

    base = os.getcwd() if base_dir is None else str(base_dir)
    cfg = load_config(*config_files, base_dir=base)
    if hydro_path is None:
        hydro_path = Path(cfg["results_dir"])
        hydro_path = (hydro_path if hydro_path.is_absolute() else Path(base) / hydro_path) / "hydro" / "hydrodb.nc"
    if not Path(hydro_path).exists():
        raise RegenerateError(f"hydrodynamic database {hydro_path} not found (run `snakemake hydro` or pass --hydro)")
    ds = regenerate(cfg, str(hydro_path), config_id, hour_id, seed)
    attrs = {k: (str(v) if isinstance(v, (bool, dict, list)) else v) for k, v in ds.attrs.items()}
    ds.attrs = attrs
    write_netcdf(ds, out)
    return Path(out)
