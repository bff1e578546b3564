"""The excitation of each berthing hour, computed once for the whole catalog.

The excitation of an (hour, seed) is computed once and shared by every
configuration: it does not depend on the mooring (effects contract,
:mod:`mooredsim.effects.base`: excitation effects read the waves, the wind, the hull
and the hydrodynamic database only).  The workflow therefore has one
``catalog_forcing`` job per berthing hour that writes the summed excitation of every
seed (:func:`excitation_dataset`, the array ``Forcing.force`` of
:func:`mooredsim.solver.run.prepare_forcing`, float64, on the dt/2 grid, unramped), and
every catalog job reads it (:class:`ForcingBuilder`) instead of synthesising it again.

Bit identity.  The stored array *is* ``prepare_forcing(cfg, …).force`` (float64 written
to netCDF without compression or scaling reads back bit for bit), and
:meth:`ForcingBuilder.forcing` rebuilds the rest of the :class:`~mooredsim.solver.run.Forcing`
with the public pieces ``prepare_forcing`` uses — :func:`~mooredsim.solver.run.prepare_model`,
:func:`~mooredsim.solver.run.time_grid`, :class:`~mooredsim.effects.base.EffectContext`,
:func:`mooredsim.effects.registry.resolve`, :func:`~mooredsim.solver.run.make_forcing` —
so a run from a stored excitation equals :func:`mooredsim.solver.run.run_case` and
``mooredsim regenerate`` (which synthesise it from scratch) to the bit (tested).  The
model matrices and the resolved effects are built once per job (they depend on the
database and ``simulation`` only), the context once per (hour, seed).  A state effect
that reads ``ctx.cache`` (the wave field) rebuilds it on demand from the same seeded
streams, so its numbers do not change either.

The excitation is computed with the configuration sections :data:`FORCING_KEYS` only
(``constants``, ``ship``, ``berth``, ``hydro``, ``simulation``): an excitation effect
that read the mooring would fail with a KeyError instead of silently coupling the
forcing to a catalog row.

File (one per hour, ``results/catalog/forcing/<hour_id>.nc``, 5.2 MB per seed of a
3-h record at dt 0.2 s: 0.5 GB for the 32 hours × 3 seeds of the full default).  It is
kept, not a Snakemake ``temp()`` output: a temporary file regenerated for the one job
that reruns after a catalog row is edited would make every other job that reads it
rerun too ("input files updated by another job"): an edited row must rerun one job.
variable ``excitation`` (seed, time, dof), N for Surge/Sway/Heave and N m for
Roll/Pitch/Yaw about the CoG in the earth frame E (``docs/conventions.md``); ``time``
on t = k dt/2 from the start of the ramp (s); attributes ``hour_id``, ``hour_index``,
``dt_s``, ``ramp_s``, ``duration_s``, ``version`` and ``forcing_format``.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import xarray as xr
from mooredsim._env import blas_single_thread

log = logging.getLogger("mooredsim.catalog")

#: format of the per-hour excitation files
FORCING_FORMAT = "1"
#: configuration sections the excitation may read (the ``params`` of ``catalog_forcing``)
FORCING_KEYS = ("constants", "ship", "berth", "hydro", "simulation")
DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


class ForcingFileError(ValueError):
    """A stored excitation that does not match the run asked for (names file and key)."""


def forcing_config(cfg: dict) -> dict:
    """The configuration slices the excitation is computed with (:data:`FORCING_KEYS`)."""
    missing = [k for k in FORCING_KEYS if k not in cfg]
    if missing:
        raise ForcingFileError(f"configuration lacks sections {missing} needed by the excitation")
    return {k: cfg[k] for k in FORCING_KEYS}


def _timing(sim: dict) -> tuple[float, float, float]:
    try:
        return float(sim["dt_s"]), float(sim.get("ramp_s", 0.0)), float(sim["duration_s"])
    except KeyError as err:
        raise ForcingFileError(f"simulation.{err.args[0]} is missing") from None


def excitation_dataset(cfg: dict, hydro, hour: dict, seeds, *, version: str = "") -> xr.Dataset:
    """The summed excitation of ``hour`` for every seed (see the module docstring).

    ``cfg`` is reduced to :data:`FORCING_KEYS`; ``hydro`` a database Dataset or path;
    ``hour`` an hour record (:func:`mooredsim.config.hours.hour_record`).  Each seed's
    array is ``prepare_forcing(cfg, hydro, hour, hour["hour_index"], seed).force``.
    """
    from mooredsim.catalog.jobs import _hydro
    from mooredsim.solver.run import prepare_forcing, time_grid

    fcfg = forcing_config(cfg)
    hydro = _hydro(hydro)
    dt, ramp, dur = _timing(fcfg["simulation"])
    t = time_grid(dt, ramp, dur)
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ForcingFileError("no seeds to synthesise (simulation.seeds is empty)")
    data = np.empty((len(seeds), t.size, 6))
    for i, s in enumerate(seeds):
        data[i] = prepare_forcing(fcfg, hydro, hour, int(hour["hour_index"]), s).force
    return xr.Dataset(
        {"excitation": (("seed", "time", "dof"), data,
                        {"units": "N, N, N, N m, N m, N m",
                         "long_name": "summed excitation effects about the CoG in E, unramped"})},
        coords={"seed": ("seed", np.asarray(seeds, dtype=np.int64)),
                "time": ("time", t, {"units": "s", "long_name": "time from the start of the ramp, step dt/2"}),
                "dof": list(DOFS)},
        attrs={"hour_id": str(hour["hour_id"]), "hour_index": int(hour["hour_index"]), "dt_s": dt,
               "ramp_s": ramp, "duration_s": dur, "version": str(version), "forcing_format": FORCING_FORMAT,
               "conventions": "docs/conventions.md; mooredsim.catalog.forcing"},
    )


@blas_single_thread
def write_excitation(cfg: dict, hour: dict, hydro_path, out_path, *, version: str = "", log_path=None) -> None:
    """Workflow entry of ``catalog_forcing``: one hour's excitation file, atomically.

    float64 without compression or scale factors, so that it reads back bit for bit.
    The file's attributes record the job's CPU seconds at entry (``cpu_startup_s``) and
    for the synthesis (``cpu_s``) and its peak RSS (``max_rss_mb``).
    """
    from mooredsim.catalog.jobs import process_cost
    from mooredsim.io.atomic import write_netcdf
    from mooredsim.io.logs import setup_logging

    start = process_cost()
    setup_logging(log_path)
    seeds = cfg["simulation"]["seeds"]
    ds = excitation_dataset(cfg, hydro_path, hour, seeds, version=version)
    end = process_cost()
    ds.attrs.update({"cpu_startup_s": round(start["cpu_s"], 3), "cpu_s": round(end["cpu_s"] - start["cpu_s"], 3),
                     "max_rss_mb": round(end["max_rss_mb"], 1)})
    enc = {"excitation": {"dtype": "float64", "zlib": False, "_FillValue": None},
           "time": {"dtype": "float64", "_FillValue": None}}
    write_netcdf(ds, out_path, encoding=enc)
    log.info("excitation of hour %s, seeds %s → %s (%.1f MB)", hour["hour_id"], list(seeds), out_path,
             Path(out_path).stat().st_size / 1e6)


def _attr(value):
    """An HDF5 attribute of a netCDF-4 file as a Python value (netCDF text attributes
    read as bytes, numbers as one-element arrays)."""
    if isinstance(value, bytes):
        return value.decode()
    arr = np.asarray(value)
    return arr.reshape(-1)[0].item() if arr.size == 1 else arr


def read_excitation(path, hour: dict, seeds, sim: dict, *, version: str | None = None) -> dict[int, np.ndarray]:
    """``{seed: excitation (2 n + 1, 6)}`` of one hour's file, checked against the run.

    The hour id, the time grid (``dt_s``, ``ramp_s``, ``duration_s`` of ``sim``), the
    seeds and — when given — the model ``version`` must match; a mismatch names the file
    and the key (a stale file never feeds a run silently).

    The file (netCDF-4, written by :func:`write_excitation`: float64, contiguous, no
    compression) is read through its HDF5 layer with ``h5py``: the same bytes as
    ``xarray.open_dataset(path)["excitation"]`` (tested), about 11 ms less per file
    than xarray's decoding machinery, which a catalog job would pay for each of its
    hours (32 files per job in the full default).  The variable's dimensions must be
    ``(seed, time, dof)`` (its netCDF dimension scales), else the file is refused.
    """
    import h5py

    path = Path(path)
    if not path.exists():
        raise ForcingFileError(f"excitation file {path} does not exist (rule catalog_forcing)")
    try:
        fh = h5py.File(path, "r")
    except OSError as e:
        raise ForcingFileError(f"{path}: not a readable netCDF-4 excitation file ({e})") from None
    with fh:
        attrs = {k: _attr(v) for k, v in fh.attrs.items()}
        if str(attrs.get("hour_id")) != str(hour["hour_id"]):
            raise ForcingFileError(f"{path}: holds hour {attrs.get('hour_id')!r}, not {hour['hour_id']!r}")
        if version is not None and str(attrs.get("version")) != str(version):
            raise ForcingFileError(f"{path}: version {attrs.get('version')!r}, the job runs {version!r}")
        for key, want in zip(("dt_s", "ramp_s", "duration_s"), _timing(sim)):
            got = float(attrs.get(key, np.nan))
            if got != want:
                raise ForcingFileError(f"{path}: {key} = {got}, the run has simulation.{key} = {want}")
        if "excitation" not in fh or "seed" not in fh:
            raise ForcingFileError(f"{path}: no excitation or seed variable")
        var = fh["excitation"]
        dims = tuple(d[0].name.lstrip("/") if len(d) else "" for d in var.dims)
        if dims != ("seed", "time", "dof"):
            raise ForcingFileError(f"{path}: excitation has dimensions {dims}, expected ('seed', 'time', 'dof')")
        have = [int(s) for s in fh["seed"][()]]
        missing = [int(s) for s in seeds if int(s) not in have]
        if missing:
            raise ForcingFileError(f"{path}: seeds {missing} missing (file has {have})")
        if var.dtype != np.float64:
            raise ForcingFileError(f"{path}: excitation stored as {var.dtype}, expected float64")
        arr = var[()]
    return {int(s): np.ascontiguousarray(arr[have.index(int(s))]) for s in seeds}


#: format of the hours' index of excitation files (:func:`write_forcing_index`)
FORCING_INDEX_FORMAT = "1"


def write_forcing_index(hour_ids, paths, out_path, *, version: str = "") -> None:
    """Write the index ``{hour_id: excitation file}`` of the ``catalog_forcing`` outputs (JSON).

    The workflow's ``catalog_job`` rule takes this one small file as input instead of the
    32 excitation files of the full default: the same dependency (the index is written
    after, and rewritten whenever, any of the files it lists), with 1 instead of 32
    declared inputs per job, which is what the Snakemake controller's per-job
    bookkeeping scales with (``docs/catalog.md``, Cost).  Each file must exist; the
    ``version`` of the excitation model is recorded and checked by
    :func:`read_forcing_index`.  Written atomically (:func:`mooredsim.io.atomic.write_json`).
    """
    from mooredsim.io.atomic import write_json

    hour_ids, paths = [str(h) for h in hour_ids], [str(q) for q in paths]
    if len(hour_ids) != len(paths):
        raise ForcingFileError(f"{len(paths)} excitation files for {len(hour_ids)} hours")
    if len(set(hour_ids)) != len(hour_ids):
        raise ForcingFileError(f"duplicate hours in the excitation index: {hour_ids}")
    absent = [q for q in paths if not Path(q).exists()]
    if absent:
        raise ForcingFileError(f"excitation files {absent} do not exist (rule catalog_forcing)")
    write_json({"forcing_index_format": FORCING_INDEX_FORMAT, "version": str(version),
                "files": dict(zip(hour_ids, paths))}, out_path)


def read_forcing_index(path, hour_ids, *, version: str | None = None) -> dict[str, str]:
    """``{hour_id: excitation file}`` of an index of :func:`write_forcing_index`, for
    ``hour_ids``; an hour the index lacks, another index format or — when given — another
    excitation ``version`` is refused naming the file and the key."""
    import json

    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ForcingFileError(f"excitation index {path} does not exist (rule catalog_forcing_index)") from None
    if str(data.get("forcing_index_format")) != FORCING_INDEX_FORMAT:
        raise ForcingFileError(f"{path}: forcing_index_format {data.get('forcing_index_format')!r}, "
                               f"expected {FORCING_INDEX_FORMAT!r}")
    if version is not None and str(data.get("version")) != str(version):
        raise ForcingFileError(f"{path}: version {data.get('version')!r}, the job runs {version!r}")
    files = data.get("files") or {}
    lacking = [str(h) for h in hour_ids if str(h) not in files]
    if lacking:
        raise ForcingFileError(f"{path}: no excitation file for hours {lacking}")
    return {str(h): str(files[str(h)]) for h in hour_ids}


class ForcingBuilder:
    """Build :class:`~mooredsim.solver.run.Forcing` objects from stored excitations.

    What :func:`~mooredsim.solver.run.prepare_forcing` does, minus the synthesis: the
    model (``M + A∞`` inverted, radiation arrays) and the resolved effects are built once
    for the job, the :class:`~mooredsim.effects.base.EffectContext` per (hour, seed)
    with the job's configuration ``cfg`` (what state and system effects read).
    """

    def __init__(self, cfg: dict, hydro):
        from mooredsim.effects import registry
        from mooredsim.solver.run import prepare_model

        self.cfg = cfg
        self.hydro = hydro
        sim = cfg["simulation"]
        self.sim = sim
        self.dt, self.ramp_s, self.duration_s = _timing(sim)
        self.model = prepare_model(hydro, self.dt, sim.get("radiation", "state_space"),
                                   cfg.get("hydro", {}).get("retardation", {}).get("memory_s"),
                                   sim.get("integrator", "verlet"))
        resolved = registry.resolve(sim.get("effects", {}), sim.get("user_effect_modules", ()))
        self.state_effects = [(e, p) for e, p in resolved if e.kind == "state"]
        self.system_effects = [(e, p) for e, p in resolved if e.kind not in ("state", "excitation")]

    def forcing(self, hour: dict, seed: int, excitation: np.ndarray):
        """The Forcing of (``hour``, ``seed``) with the stored ``excitation`` (N, N m)."""
        from mooredsim.effects.base import EffectContext
        from mooredsim.solver.run import make_forcing, time_grid

        t = time_grid(self.dt, self.ramp_s, self.duration_s)
        ctx = EffectContext(hydro=self.hydro, hour=hour, config=self.cfg, time=t, seed=int(seed),
                            hour_index=int(hour["hour_index"]))
        return make_forcing(self.model, excitation, ramp_s=self.ramp_s, duration_s=self.duration_s,
                            state_effects=self.state_effects, system_effects=self.system_effects, ctx=ctx)
