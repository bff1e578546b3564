"""One catalog job: a chunk of configurations × hours × seeds → one summary store.

The paper runs every catalog configuration for every berthing hour with three fixed
seeds (Section 2.3.1: "3 random seeds × 3-h duration … for each numerical
configuration in the catalog and each of the 32 berthing hours").  A job here runs a
*chunk* of configurations so that the workflow holds hundreds, not tens of
thousands, of jobs (measured with Snakemake 9.27: 1–2 s start-up per Python
job).  Inside a job:

- the hydrodynamic database is loaded once;
- per hour, the mooring system of every configuration is built once
  (:func:`mooredsim.mooring.layout.build_system` with the hour's plan and sea level; an
  hour whose plan an earlier hour had moves that system to its sea level,
  :func:`mooredsim.mooring.layout.with_sea_level`, bit-identical);
- per (hour, seed), the excitation is computed **once for the whole catalog** by the
  rule ``catalog_forcing`` (:mod:`mooredsim.catalog.forcing`) and read by every job
  (``forcing_files``), or — without stored files — computed once per job
  (:func:`mooredsim.solver.run.prepare_forcing`) and shared by its configurations; it
  does not depend on the mooring (effects contract, :mod:`mooredsim.effects.base`);
- the configurations of one (hour, seed) share its forcing and run one after the
  other (:func:`run_one`, ``record="maxima"``: motions and sensor acceleration per
  step, line tension and fender reaction maxima formed by the integrator); each run
  is reduced at once to its
  summaries (:func:`mooredsim.analysis.skill.summarise` of the run seen through the
  deterministic sensor chain, :func:`mooredsim.campaign.chain.model_record`) and its
  line / fender maxima;
  no time series is kept (:mod:`mooredsim.catalog.store`).

Because every random stream is seeded from (seed, hour index, stream)
(``docs/conventions.md``), a run does not depend on the job partitioning, and
:func:`simulate_run` (used by ``mooredsim regenerate``) reproduces the time series a
job analysed bit for bit.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Callable, Iterable

import numba
import numpy as np
import pandas as pd
import xarray as xr

from mooredsim.catalog.store import STORE_F_MAX_HZ, ChunkAccumulator, write_store
from mooredsim.io.logs import Progress, setup_logging
from mooredsim._env import blas_single_thread

log = logging.getLogger("mooredsim.catalog")


#: the CPU split of a job's work, per hour and in total (store attributes)
SPLIT = ("forcing_s", "system_s", "run_s", "analysis_s")


class CatalogJobError(ValueError):
    """Bad input to a catalog job (names the configuration, hour or key)."""


def store_analysis_cfg(analysis_cfg: dict) -> dict:
    """The analysis settings the stores are computed with.

    The same as ``analysis_cfg`` except the spectral band, which a store keeps up to
    :data:`mooredsim.catalog.store.STORE_F_MAX_HZ`; the comparison band
    ``analysis.f_max_hz`` is applied by the skill stage.
    """
    out = dict(analysis_cfg)
    fmax = float(out.get("f_max_hz", STORE_F_MAX_HZ))
    if fmax > STORE_F_MAX_HZ:
        raise CatalogJobError(
            f"analysis.f_max_hz = {fmax} Hz exceeds the band kept in catalog stores ({STORE_F_MAX_HZ} Hz)")
    out["f_max_hz"] = STORE_F_MAX_HZ
    return out


def _hydro(hydro):
    if isinstance(hydro, (str, Path)):
        from mooredsim.hydro.database import load_database

        return load_database(hydro)
    return hydro


def cog_ship_frame(hydro: xr.Dataset) -> np.ndarray:
    """The CoG (x from midship, y from centreline, z from baseline; m) of the database."""
    try:
        return np.asarray(hydro.attrs["cog_ship_frame"], dtype=float)
    except KeyError:
        raise CatalogJobError("hydrodynamic database lacks the attribute 'cog_ship_frame'") from None


def _row_series(row) -> pd.Series:
    if isinstance(row, pd.Series):
        return row
    if isinstance(row, dict):
        if "config_id" not in row:
            raise CatalogJobError(f"catalog row without 'config_id': {sorted(row)[:8]}…")
        return pd.Series(row)
    raise CatalogJobError(f"catalog row must be a dict or pandas Series, got {type(row).__name__}")


def build_systems(cfg: dict, rows, hour: dict, cog, cache: dict | None = None) -> dict:
    """The mooring system of each configuration for one hour (plan and sea level).

    With ``cache`` (a dict kept by the caller for one ``cfg``, ``rows`` and ``cog``,
    e.g. one job), the system of a (plan, configuration) built for an earlier hour is
    moved to this hour's sea level (:func:`mooredsim.mooring.layout.with_sea_level`,
    bit-identical to a new :func:`~mooredsim.mooring.layout.build_system`) instead of
    being rebuilt from the tables.
    """
    from mooredsim.mooring.layout import build_system, with_sea_level

    out = {}
    plan, sea = hour["plan"], float(hour["sea_level_m"])
    for row in rows:
        r = _row_series(row)
        cid = int(r["config_id"])
        try:
            base = None if cache is None else cache.get((str(plan), cid))
            if base is None:
                out[cid] = build_system(cfg, plan, r, sea, cog)
                if cache is not None:
                    cache[(str(plan), cid)] = out[cid]
            else:
                out[cid] = with_sea_level(base, cfg, sea, cog)
        except Exception as err:  # re-raised with the configuration and hour named
            raise CatalogJobError(
                f"configuration {cid}, hour {hour.get('hour_id')!r}: cannot build the mooring system: {err}"
            ) from err
    return out


def sensor_point(cfg: dict, cog) -> np.ndarray:
    """The IMU position from the CoG in body axes (m), as :func:`mooredsim.solver.run.run_case`."""
    from mooredsim.solver.run import sensor_point_B

    return sensor_point_B(cfg, cog)


def run_one(forcing, system, sensor_B, record: str = "history", arrays: dict | None = None):
    """One time-domain run of ``system`` under a prepared ``forcing`` (solver Dataset;
    ``record`` and ``arrays`` as :func:`mooredsim.solver.run.run_system`), with the
    ``seed`` and ``hour_index`` of the forcing as attributes (as
    :func:`mooredsim.solver.run.run_case` sets them): they seed the instrument noise of
    the sensor chain (:func:`mooredsim.campaign.chain.run_rng`)."""
    from mooredsim.solver.run import run_system

    run = run_system(forcing, system, sensor_B=sensor_B, record=record, arrays=arrays)
    if forcing.ctx is not None:
        run.attrs.setdefault("seed", int(forcing.ctx.seed))
        run.attrs.setdefault("hour_index", int(forcing.ctx.hour_index))
    return run


def sensor_config(cfg: dict) -> dict | None:
    """The instrument chain model output passes through (``campaign.sensor``), if any.

    Its model part (:func:`mooredsim.campaign.chain.model_sensor`: the deterministic
    chain and the datasheet noise terms ``noise_density`` / ``drift_density``); empty
    noise tables are left out, so that a configuration without instrument noise keeps
    the catalog's parameters (and stores) of before.  The catalog does not read the
    campaign: the manifest's noise figures and the estimate from the records
    (:func:`mooredsim.campaign.instrument.instrument_noise`) enter the diagnosis only.
    """
    from mooredsim.campaign.chain import model_sensor
    from mooredsim.campaign.instrument import NOISE_KEYS

    sensor = (cfg.get("campaign") or {}).get("sensor")
    if sensor is None:
        return None
    return {k: v for k, v in model_sensor(sensor).items() if not (k in NOISE_KEYS and not v)}


def summarise_run(run: xr.Dataset, analysis_cfg: dict, sensor_cfg: dict | None = None) -> xr.Dataset | None:
    """Store summaries of one run (None for a run the solver flagged failed).

    The run is first seen as the instrument reports it: the deterministic part of the
    sensor chain ``sensor_cfg`` (``campaign.sensor``: gravity leakage, high-pass,
    demeaning; :func:`mooredsim.campaign.chain.model_record`), the same chain the
    measurements went through.
    """
    from mooredsim.analysis.skill import summarise
    from mooredsim.campaign.chain import model_record

    if bool(run.attrs.get("failed", False)):
        return None
    return summarise(model_record(run, sensor_cfg), analysis_cfg)


@numba.njit(cache=True)
def _sosfilt_inplace(sos, x, zi0, x0):
    """``x[:] = scipy.signal.sosfilt(sos, x, zi=zi0 * x0)[0]``, in place; pure otherwise.

    The direct form II transposed recursion of scipy's ``_sosfilt`` (scipy/signal/
    _sosfilt.pyx: per sample, per section ``y = b0 x + z0; z0 = b1 x − a1 y + z1;
    z1 = b2 x − a2 y``, ``sos`` rows ``(b0, b1, b2, a0 = 1, a1, a2)``), the same
    operations in the same order, so bit-identical to it (tested), without scipy's
    per-call checks and copies.
    """
    n_sec = sos.shape[0]
    zi = np.empty((n_sec, 2))
    for s in range(n_sec):
        zi[s, 0] = zi0[s, 0] * x0
        zi[s, 1] = zi0[s, 1] * x0
    for i in range(x.shape[0]):
        x_n = x[i]
        for s in range(n_sec):
            y = sos[s, 0] * x_n + zi[s, 0]
            zi[s, 0] = sos[s, 1] * x_n - sos[s, 4] * y + zi[s, 1]
            zi[s, 1] = sos[s, 2] * x_n - sos[s, 5] * y
            x_n = y
        x[i] = x_n


@numba.njit(cache=True)
def _stack_transposed(q, acc, out):
    """``out[:]= vstack([q.T, acc.T])`` for ``q`` (time, 6) and ``acc`` (time, 3); copies only."""
    n, nq = q.shape
    na = acc.shape[1]
    for i in range(n):
        for c in range(nq):
            out[c, i] = q[i, c]
        for c in range(na):
            out[nq + c, i] = acc[i, c]


class SensorChain:
    """The deterministic sensor chain of :func:`mooredsim.campaign.chain.model_record`,
    on the arrays of solver runs, set up once per job.

    ``model_record(run, sensor_cfg)`` is ``imu_measure`` of the run's motions and
    sensor acceleration with the model's part of ``campaign.sensor``
    (:func:`mooredsim.campaign.chain.model_sensor`: no quantisation or resampling),
    i.e. (:mod:`mooredsim.campaign.sensor`): the 6 motions
    and 3 accelerations stacked in :data:`mooredsim.conventions.CHANNEL_NAMES` order,
    the gravity leak ``g (Rᵀ e_z − e_z)`` added to the accelerations when
    ``gravity_leakage``, the instrument's drift and white noise per channel (drawn from
    :func:`mooredsim.campaign.chain.run_rng` of the run's seed and hour index, channel
    by channel, drift first: the draws of ``sensor_transfer``), the Butterworth high-pass (second-order sections, initial
    state scaled by the first sample) on the ``highpass`` channels, the record mean
    removed from the ``demean`` channels.  This class performs exactly those operations,
    with the campaign package's own functions (``_resolve``, ``gravity_in_body``), the
    filter design of ``highpass_sos`` and ``sosfilt_zi`` transcribed bit for bit
    (:mod:`mooredsim.analysis.highpass`: no ``scipy.signal`` import) and scipy's
    ``sosfilt`` recursion in :func:`_sosfilt_inplace`, in the same order, but resolves the
    configuration and designs the filter once per job instead of once per run and
    skips the per-run xarray selections and checks of a solver output whose layout is
    fixed (about 11 ms per 3-h run).  Tested bit-identical to ``model_record``
    (``tests/test_catalog_forcing.py``).
    """

    def __init__(self, sensor_cfg: dict | None):
        from mooredsim.campaign.chain import has_noise, model_sensor
        from mooredsim.campaign.sensor import _resolve

        self.cfg = _resolve(model_sensor(sensor_cfg))
        self.noisy = has_noise(self.cfg)
        if self.cfg["sample_rate_hz"] is not None:  # model_sensor drops it; guard the premise
            raise CatalogJobError("campaign.sensor: the model chain must not resample (sample_rate_hz)")
        self._sos: dict[float, tuple] = {}
        self._buffer: np.ndarray | None = None
        self._dt_index = None
        self._dt = 0.0
        self._fs_index = None
        self._fs = 0.0
        self._labels = None

    def record_dt(self, run: xr.Dataset) -> float:
        """:func:`mooredsim.analysis.crossings.record_dt` of ``run``, checked once per
        time index: the solver's runs of one grid share their ``time`` index object
        (``mooredsim.solver.run._output_template``), so the same object has the same
        values and step; another index is checked afresh."""
        from mooredsim.analysis.crossings import record_dt

        index = run.indexes["time"]
        if index is not self._dt_index:
            self._dt = record_dt(run)
            self._dt_index = index
        return self._dt

    def buffer(self, run: xr.Dataset) -> np.ndarray:
        """A (9, n_time) float64 work array for :meth:`values` of ``run``, kept across runs
        of the same length (overwritten by each call that is given it)."""
        n = int(run.sizes["time"])
        if self._buffer is None or self._buffer.shape[1] != n:
            from mooredsim.conventions import CHANNEL_NAMES

            self._buffer = np.empty((len(CHANNEL_NAMES), n))
        return self._buffer

    def _filter(self, fs: float):
        """Sections and unit initial state of the high-pass at ``fs`` Hz, designed once.

        ``campaign.sensor.highpass_sos`` (``scipy.signal.butter``'s numbers) and
        :func:`mooredsim.analysis.highpass.sosfilt_zi` (``scipy.signal.sosfilt_zi``'s), bit
        for bit, without the ≈ 0.8 s CPU import of ``scipy.signal`` in every catalog job."""
        if fs not in self._sos:
            from mooredsim.analysis.highpass import sosfilt_zi
            from mooredsim.campaign.sensor import highpass_sos

            hp = self.cfg["highpass"]
            try:
                sos = highpass_sos(int(hp.get("order", 2)), float(hp.get("corner_period_s", 25.0)), fs)
            except ValueError as e:
                raise CatalogJobError(f"campaign.sensor.highpass: {e} of the runs") from None
            self._sos[fs] = (np.ascontiguousarray(sos, dtype=np.float64),
                             np.ascontiguousarray(sosfilt_zi(sos), dtype=np.float64))
        return self._sos[fs]

    def values(self, run: xr.Dataset, out: np.ndarray | None = None) -> np.ndarray:
        """The record (channel, time) of ``run`` in SI, as ``model_record(run).values``.

        ``out`` (optional): a float64 C-ordered (9, n_time) array to write the record
        into and return (the catalog job reuses one buffer for all its runs: no new
        3.9 MB array, and its page faults, per 3-h run); by default a new array."""
        from mooredsim.campaign.sensor import gravity_in_body
        from mooredsim.conventions import CHANNEL_NAMES, DOFS

        var = run.variables
        labels = (run.indexes["dof"], run.indexes["axis"])
        if self._labels is None or labels[0] is not self._labels[0] or labels[1] is not self._labels[1]:
            # checked once per pair of index objects (shared by the runs of a job)
            if tuple(str(d) for d in var["dof"].values) != DOFS or \
                    tuple(str(a) for a in var["axis"].values) != ("x", "y", "z"):
                raise CatalogJobError("solver run: dof / axis labels are not in the conventions' order")
            self._labels = labels
        q = np.asarray(var["motion"].values, dtype=float)
        acc = np.asarray(var["acceleration_sensor"].values, dtype=float)
        if self.cfg["gravity_leakage"]:
            acc = acc + gravity_in_body(q[:, 3], q[:, 4], float(self.cfg["g_m_s2"]))
        # the stacked (channel, time) record, as np.vstack([q.T, acc.T]) (a copy, by one
        # numba pass: values copied, so exactly the same numbers)
        shape = (q.shape[1] + acc.shape[1], q.shape[0])
        if out is None:
            hi = np.empty(shape)
        elif out.shape != shape or out.dtype != np.float64 or not out.flags.c_contiguous:
            raise CatalogJobError(f"sensor chain buffer has shape {out.shape} {out.dtype}, expected {shape} float64")
        else:
            hi = out
        _stack_transposed(np.ascontiguousarray(q), np.ascontiguousarray(acc), hi)
        hp = self.cfg["highpass"]
        if self.noisy or (hp and hp.get("channels")):
            index = run.indexes["time"]
            if index is not self._fs_index:
                t = np.asarray(var["time"].values, dtype=float)
                self._fs, self._fs_index = float(1.0 / float(np.diff(t)[0])), index
        if self.noisy:
            from mooredsim.campaign.chain import run_rng

            rng, fs, n = run_rng(run), self._fs, hi.shape[1]
            for i, ch in enumerate(CHANNEL_NAMES):  # the draws of sensor_transfer, in its order
                dq = self.cfg["drift_density"].get(ch, 0.0)
                if dq > 0:
                    hi[i] += np.cumsum(rng.normal(0.0, dq * np.sqrt(1.0 / fs), n))
                s = self.cfg["noise_density"].get(ch, 0.0)
                if s > 0:
                    hi[i] += rng.normal(0.0, s * np.sqrt(0.5 * fs), n)
        if hp and hp.get("channels"):
            sos, zi0 = self._filter(self._fs)
            for ch in hp["channels"]:
                i = CHANNEL_NAMES.index(ch)
                _sosfilt_inplace(sos, hi[i], zi0, hi[i, 0])
        for ch in self.cfg["demean"]:
            i = CHANNEL_NAMES.index(ch)
            hi[i] -= hi[i].mean()
        return hi


def summarise_run_arrays(run: xr.Dataset, analysis_cfg: dict, sensor_cfg: dict | None = None, *,
                         chain: SensorChain | None = None) -> dict | None:
    """:func:`summarise_run` as plain arrays (:func:`mooredsim.analysis.skill.summary_arrays`).

    The same record (through ``chain``, default ``SensorChain(sensor_cfg)``) and the
    same numbers without building the summary Dataset; the store's layout comes from
    the job's first such arrays wrapped by :func:`mooredsim.analysis.skill.summary_dataset`
    (the Dataset :func:`summarise_run` would give).
    """
    from mooredsim.analysis.skill import check_analysis_cfg, summary_arrays

    if bool(run.attrs.get("failed", False)):
        return None
    check_analysis_cfg(analysis_cfg)
    chain = chain or SensorChain(sensor_cfg)
    x = chain.values(run, out=chain.buffer(run))
    if not np.isfinite(x.sum()) and not np.all(np.isfinite(x)):
        raise CatalogJobError("solver run not flagged failed has non-finite motions")
    return summary_arrays(np.ascontiguousarray(x, dtype=np.float64), chain.record_dt(run), analysis_cfg)


def simulate_run(cfg: dict, hydro, catalog_row, hour: dict, seed: int) -> xr.Dataset:
    """The full solver Dataset of one (configuration, hour, seed), as a job runs it.

    The same calls in the same order as :func:`run_chunk` (system for the hour's plan
    and sea level, forcing of (hour, seed), one run), so the result is bit-identical
    to what the job analysed (the job runs the same :func:`run_one` with
    ``record="maxima"``, whose motions, sensor acceleration and maxima are this run's
    numbers; tested in ``tests/test_catalog_jobs.py``).
    """
    from mooredsim.solver.run import prepare_forcing

    hydro = _hydro(hydro)
    cog = cog_ship_frame(hydro)
    r = _row_series(catalog_row)
    system = build_systems(cfg, [r], hour, cog)[int(r["config_id"])]
    forcing = prepare_forcing(cfg, hydro, hour, int(hour["hour_index"]), int(seed))
    return run_one(forcing, system, sensor_point(cfg, cog))


def _union(names: Iterable[list[str]]) -> list[str]:
    out: list[str] = []
    for group in names:
        for n in group:
            if n not in out:
                out.append(n)
    return out


def run_chunk(cfg: dict, rows: list, hours: list[dict], hydro, *, seeds=None,
              members: Iterable[int] | None = None,
              on_run: Callable[[int, str, int, xr.Dataset], None] | None = None,
              attrs: dict | None = None, forcing_files: dict | None = None,
              forcing_version: str | None = None) -> xr.Dataset:
    """Run configurations ``rows`` × ``hours`` × ``seeds``; return the store Dataset.

    Parameters
    ----------
    cfg : dict
        Configuration slices the physics reads (constants, ship, berth, mooring,
        hydro, simulation, analysis — tables resolved).
    rows : list of dict
        Catalog rows (:func:`mooredsim.catalog.design.build_catalog`).
    hours : list of dict
        Hour records (:func:`mooredsim.config.hours.hour_record`).
    hydro : xarray.Dataset or path
        The hydrodynamic database.
    seeds : sequence of int, optional
        Default ``cfg["simulation"]["seeds"]``.
    members : iterable of int, optional
        Run only these configuration ids (the sub-catalog under ``protocol: paper``);
        rows outside it are skipped and absent from the store.
    on_run : callable, optional
        Called as ``on_run(config_id, hour_id, seed, run)`` after each run (tests,
        diagnostics); it must not modify ``run``.
    forcing_files : mapping hour_id → path, optional
        The hours' stored excitations (:mod:`mooredsim.catalog.forcing`, rule
        ``catalog_forcing``); runs are bit-identical with and without them.  Without,
        the excitation of each (hour, seed) is synthesised here.
    forcing_version : str, optional
        Model version the stored excitations must carry (checked when given).

    The configurations of one (hour, seed) share its forcing and run one after the
    other, each analysed as soon as it ends (:func:`run_one` with ``record="maxima"``:
    motions and sensor acceleration per step, tension and reaction maxima, the numbers
    of the history run, tested); a run the solver flags failed is recorded as such
    (``failed``, NaN summaries) and the rest of the job goes on.

    The store's attributes carry the job's cost: ``wall_s`` and ``cpu_s`` of this call
    and its CPU split ``forcing_s`` (synthesis or reading of the excitation),
    ``system_s`` (mooring systems and their kernel arrays), ``run_s`` (equilibrium, integration, output
    Dataset; ``n_run_batches`` counts the (hour, seed) forcings) and
    ``analysis_s`` (sensor chain, summaries, store arrays, timed per run), in CPU seconds
    (``time.process_time``: the machine's other load does not count); ``hour_cpu_s``
    lists the CPU seconds of each hour and ``hour_split_s`` its split in the order of
    ``split`` (the first hour carries the one-off costs: numba kernels loaded from their
    cache, lazy imports).
    """
    from mooredsim.analysis.crossings import record_dt
    from mooredsim.analysis.skill import summary_dataset
    from mooredsim.catalog.forcing import ForcingBuilder, read_excitation
    from mooredsim.solver.run import prepare_forcing, system_arrays

    t0 = time.perf_counter()
    c0 = time.process_time()
    hydro = _hydro(hydro)
    cog = cog_ship_frame(hydro)
    sensor_B = sensor_point(cfg, cog)
    seeds = [int(s) for s in (cfg["simulation"]["seeds"] if seeds is None else seeds)]
    rows = [_row_series(r) for r in rows]
    if members is not None:
        keep = {int(m) for m in members}
        rows = [r for r in rows if int(r["config_id"]) in keep]
    ids = [int(r["config_id"]) for r in rows]
    if len(set(ids)) != len(ids):
        raise CatalogJobError(f"duplicate configuration ids in a job: {ids}")
    acfg = store_analysis_cfg(cfg["analysis"])
    sensor = sensor_config(cfg)
    plans = cfg["mooring"]["plans"]
    unknown = sorted({str(h["plan"]) for h in hours} - set(plans))
    if unknown:
        raise CatalogJobError(f"hours use mooring plans {unknown} not in mooring.plans")
    line_names = _union(plans[str(h["plan"])] for h in hours)
    if forcing_files is not None:
        lacking = [str(h["hour_id"]) for h in hours if str(h["hour_id"]) not in forcing_files]
        if lacking:
            raise CatalogJobError(f"no stored excitation for hours {lacking}")
    builder = None
    chain = SensorChain(sensor)
    system_cache: dict = {}

    acc = None
    n_runs = len(rows) * len(hours) * len(seeds)
    progress = Progress(n_runs, f"catalog job ({len(rows)} configurations)", log)
    timings = {k: 0.0 for k in SPLIT}
    n_failed = n_batches = 0
    hour_cpu, hour_split = [], []
    for hour in hours:
        if not rows:
            break
        ts = time.process_time()
        th, before = ts, dict(timings)
        systems = build_systems(cfg, rows, hour, cog, system_cache)
        # the kernel arrays of each system, formed once for its three seeds
        arrays = {cid: system_arrays(system) for cid, system in systems.items()}
        timings["system_s"] += time.process_time() - ts
        if acc is None:
            fenders = list(next(iter(systems.values())).fender_names)
            acc = ChunkAccumulator(ids, hours, seeds, line_names, fenders)
        stored = None
        if forcing_files is not None:
            tf = time.process_time()
            if builder is None:
                builder = ForcingBuilder(cfg, hydro)
            stored = read_excitation(forcing_files[str(hour["hour_id"])], hour, seeds, cfg["simulation"],
                                     version=forcing_version)
            timings["forcing_s"] += time.process_time() - tf
        for seed in seeds:
            tf = time.process_time()
            if stored is None:
                forcing = prepare_forcing(cfg, hydro, hour, int(hour["hour_index"]), seed)
            else:
                forcing = builder.forcing(hour, seed, stored.pop(seed))
            timings["forcing_s"] += time.process_time() - tf
            # the job's configurations share this forcing; each run is analysed as soon
            # as it ends (its record is still in the cache) and kept as maxima only
            # (record="maxima": the store holds no history)
            n_batches += 1
            for cid in ids:
                tr = time.process_time()
                run = run_one(forcing, systems[cid], sensor_B, record="maxima", arrays=arrays[cid])
                ta = time.process_time()
                timings["run_s"] += ta - tr
                if on_run is not None:
                    on_run(cid, str(hour["hour_id"]), seed, run)
                summary = summarise_run_arrays(run, acfg, chain=chain)
                if summary is not None and not acc.has_layout:
                    # the first summary fixes the store's layout: the Dataset of
                    # summarise_run, built from the same arrays
                    summary = summary_dataset(summary, record_dt(run), int(run.sizes["time"]), acfg)
                if summary is None:
                    n_failed += 1
                    log.warning("configuration %d, hour %s, seed %d: run failed (%s)", cid,
                                hour["hour_id"], seed, run.attrs.get("failure_reason", ""))
                acc.add(cid, hour["hour_id"], seed, run, summary)
                timings["analysis_s"] += time.process_time() - ta
                progress.step()
                del run
        hour_cpu.append(round(time.process_time() - th, 3))
        hour_split.append([round(timings[k] - before[k], 4) for k in SPLIT])
    if acc is None:  # no configuration to run (e.g. a chunk outside the sub-catalog)
        acc = ChunkAccumulator([], hours, seeds, line_names, [])
    wall = time.perf_counter() - t0
    meta = {"n_runs": n_runs, "n_failed": n_failed, "n_run_batches": n_batches, "wall_s": round(wall, 3),
            "cpu_s": round(time.process_time() - c0, 3),
            **{k: round(v, 3) for k, v in timings.items()}, "hour_cpu_s": hour_cpu,
            "hour_split_s": hour_split, "split": list(SPLIT)}
    meta.update(attrs or {})
    log.info("catalog job done: %s", meta)
    return acc.to_dataset(meta)


def process_cost() -> dict:
    """CPU seconds of this process so far (user + system) and its peak RSS (MB).

    Measured by the kernel (``resource.getrusage``), not sampled: the CPU time at the
    entry of a workflow job is its start-up cost (interpreter, Snakemake's script
    preamble, imports).
    """
    import resource

    ru = resource.getrusage(resource.RUSAGE_SELF)
    return {"cpu_s": ru.ru_utime + ru.ru_stime, "max_rss_mb": ru.ru_maxrss / 1024.0}


def end_job_process() -> None:
    """End a dedicated workflow job process after its outputs are complete (a ``script:``
    adapter's last call): flush the logs and stdio, then ``os._exit(0)``.

    The interpreter's normal shutdown of a catalog job (module teardown, the finalizers
    of numba's LLVM objects, zarr's I/O thread; ≈ 0.4 s CPU per job) produces nothing:
    the store was moved into place atomically before, and the kernel owns its written
    pages.  ``os._exit`` is how :mod:`multiprocessing` ends its worker processes after
    their work (``multiprocessing.popen_fork.Popen._launch``).  Nothing is lost: numba
    writes a kernel's cache file when it compiles it (``Dispatcher.compile`` →
    ``save_overload``), not at exit, and the log file handler flushes every record.  Any
    exception before this call propagates and exits with the usual traceback and
    non-zero status.

    The same adapters start with ``sys.modules.setdefault("dask", None)``, before any
    import of xarray: xarray imports ``dask.array`` (≈ 0.33 s CPU with its dependencies)
    the first time it builds a Variable whenever dask is installed, only to ask whether
    the data is a dask array (``xarray.namedarray.pycompat.array_type("dask")``), and it
    caches whether dask is available at its own import (``module_available``).  A
    catalog or excitation job holds numpy arrays only (netCDF read without ``chunks``,
    the zarr store written from memory): no chunked computation happens.  ``None`` in
    ``sys.modules`` is Python's documented way to make an import raise
    ``ModuleNotFoundError`` (language reference, import system, "The module cache"),
    so xarray takes its no-dask paths, the same operations for numpy data (the stores
    are identical, tested).  Only for a process that ends with its job.
    """
    import logging
    import os
    import sys

    logging.shutdown()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    os._exit(0)


@blas_single_thread
def run_chunk_to_store(cfg: dict, rows: list, hours: list[dict], hydro_path, out_path, *,
                       members_path=None, log_path=None, version: str = "", forcing_paths=None,
                       forcing_index=None, forcing_version: str | None = None) -> None:
    """Workflow entry of a ``catalog_job``: run the chunk and write its zarr store.

    ``members_path`` (optional) is the sub-catalog CSV (column ``config_id``) of
    :func:`mooredsim.catalog.select.subcatalog`; only its members are run.
    ``forcing_paths`` (optional) are the hours' excitation files of ``catalog_forcing``,
    in the order of ``hours``, or ``forcing_index`` (optional) the index of those files
    (:func:`mooredsim.catalog.forcing.write_forcing_index`, rule ``catalog_forcing_index``:
    one declared input per job instead of one per hour).  The store's attributes record the job's CPU time at
    entry (``cpu_startup_s``), after the runs (``cpu_runs_s``) and its peak RSS
    (``max_rss_mb``), from :func:`process_cost`.
    """
    start = process_cost()
    setup_logging(log_path)
    members = None
    if members_path:
        members = pd.read_csv(members_path)["config_id"].astype(int).tolist()
    files = None
    if forcing_paths is not None:
        forcing_paths = list(forcing_paths)
        if len(forcing_paths) != len(hours):
            raise CatalogJobError(f"{len(forcing_paths)} excitation files for {len(hours)} hours")
        files = {str(h["hour_id"]): p for h, p in zip(hours, forcing_paths)}
    if forcing_index is not None:
        if files is not None:
            raise CatalogJobError("give the excitation files either as forcing_paths or as forcing_index, not both")
        from mooredsim.catalog.forcing import read_forcing_index

        files = read_forcing_index(forcing_index, [h["hour_id"] for h in hours], version=forcing_version)
    ds = run_chunk(cfg, rows, hours, hydro_path, members=members, attrs={"version": version},
                   forcing_files=files, forcing_version=forcing_version)
    end = process_cost()
    ds.attrs.update({"cpu_startup_s": round(start["cpu_s"], 3), "cpu_runs_s": round(end["cpu_s"] - start["cpu_s"], 3),
                     "max_rss_mb": round(end["max_rss_mb"], 1)})
    write_store(ds, out_path)


# --- the workflow's plan of catalog jobs ---------------------------------------------

#: configuration sections a time-domain run reads (tables resolved); ``analysis`` enters
#: without ``f_max_hz`` (applied by the skill stage, see :func:`store_analysis_cfg`), and
#: ``campaign`` with its ``sensor`` chain only.
PHYSICS_KEYS = ("constants", "ship", "berth", "mooring", "hydro", "simulation")
#: chunk size when ``catalog.chunk_size`` is not configured (108 jobs for 648 rows)
DEFAULT_CHUNK_SIZE = 6


def physics_config(cfg: dict) -> dict:
    """The configuration slices a catalog job depends on (its ``params``)."""
    missing = [k for k in (*PHYSICS_KEYS, "analysis") if k not in cfg]
    if missing:
        raise CatalogJobError(f"configuration lacks sections {missing}")
    out = {k: cfg[k] for k in PHYSICS_KEYS}
    out["analysis"] = {k: v for k, v in cfg["analysis"].items() if k != "f_max_hz"}
    out["campaign"] = {"sensor": sensor_config(cfg)}
    return out


def table_files(obj) -> list[str]:
    """Paths of every ``*_table`` entry in a (nested) configuration slice, sorted."""
    found: set[str] = set()

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k.endswith("_table") and isinstance(v, str) and v:
                    found.add(v)
                else:
                    walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(obj)
    return sorted(found)


class Phase:
    """One set of catalog jobs: the events it runs and its chunks of configurations."""

    def __init__(self, name: str, events: list[str], hours: list[dict], chunks: dict[str, list[dict]],
                 needs_subcatalog: bool):
        self.name = name
        self.events = events
        self.hours = hours
        self.chunks = chunks
        self.needs_subcatalog = needs_subcatalog


class CatalogPlan:
    """The catalog jobs of a configuration (``campaign.protocol``: ``full`` or ``paper``).

    - ``full``: one phase ``all``: every selected configuration on every selected hour.
    - ``paper`` (Section 3.1): phase ``<primary event>`` (``calibration_event``, E) runs
      every configuration; phase ``<other events>`` (e.g. ``ACD``: every event but the
      primary and the ``validation_event``) runs only the sub-catalog members — its jobs
      take the sub-catalog table as an input, one job per chunk whatever the members,
      so the DAG is fixed (no checkpoint).  The validation event is run for the optimum
      only (validate stage).
    """

    def __init__(self, cfg: dict):
        from mooredsim.catalog.design import build_catalog, selected_config_ids
        from mooredsim.config.hours import hour_record, selected_hours

        camp = cfg.get("campaign", {})
        self.protocol = str(camp.get("protocol", "full"))
        if self.protocol not in ("full", "paper"):
            raise CatalogJobError(f"campaign.protocol must be 'full' or 'paper', got {self.protocol!r}")
        catalog = build_catalog(cfg)
        ids = selected_config_ids(cfg)
        unknown = sorted(set(ids) - set(catalog["config_id"]))
        if unknown:
            raise CatalogJobError(f"catalog.subset names configurations {unknown} outside 0..{len(catalog) - 1}")
        self.catalog = catalog
        self.rows = {int(r["config_id"]): _plain(r) for r in catalog.to_dict("records") if int(r["config_id"]) in set(ids)}
        self.config_ids = sorted(self.rows)
        hours_df = selected_hours(cfg)
        self.hours = [hour_record(r) for r in hours_df.to_dict("records")]
        self.primary_event = str(cfg.get("calibration_event", "E"))
        self.validation_event = str(cfg.get("validation_event", "B"))
        events = list(dict.fromkeys(h["event"] for h in self.hours))
        if self.primary_event not in events:
            raise CatalogJobError(f"calibration_event {self.primary_event!r} has no selected hour (events {events})")
        self.events = events
        self.calibration_events = [e for e in events if e != self.validation_event]
        size = int(cfg["catalog"].get("chunk_size", DEFAULT_CHUNK_SIZE))
        from mooredsim.catalog.store import chunk_ids, chunk_name

        groups = chunk_ids(self.config_ids, size)
        chunks = {chunk_name(i, len(groups)): [self.rows[c] for c in g] for i, g in enumerate(groups)}
        self.phases: dict[str, Phase] = {}
        if self.protocol == "full":
            self.phases["all"] = Phase("all", events, self.hours, chunks, False)
            self.primary_phase = "all"
        else:
            p = self.primary_event
            self.phases[p] = Phase(p, [p], self.event_hours([p]), chunks, False)
            others = [e for e in events if e not in (p, self.validation_event)]
            if others:
                name = "".join(others)
                self.phases[name] = Phase(name, others, self.event_hours(others), chunks, True)
            self.primary_phase = p

    def event_hours(self, events) -> list[dict]:
        return [h for h in self.hours if h["event"] in set(events)]

    def job_inputs(self, phase: str, *, hydro: str, tables: list[str], members: str,
                   forcing: str | None = None, forcing_index: str | None = None) -> dict:
        """Named inputs of a ``catalog_job``: the database, the tables, the sub-catalog
        table (``members``) for a phase that runs only its members, and — when
        ``forcing`` (a path with ``{hour}``) is given — the excitation files of the
        phase's hours, in their order, or — when ``forcing_index`` is given — the one
        index of those files (rule ``catalog_forcing_index``; what the workflow uses)."""
        out = {"hydro": hydro, "tables": list(tables)}
        if forcing is not None and forcing_index is not None:
            raise CatalogJobError("job_inputs takes forcing or forcing_index, not both")
        if forcing is not None:
            out["forcing"] = [forcing.format(hour=h["hour_id"]) for h in self.phases[phase].hours]
        if forcing_index is not None:
            out["forcing_index"] = forcing_index
        if self.phases[phase].needs_subcatalog:
            out["members"] = members
        return out

    def forcing_hours(self) -> dict[str, dict]:
        """``{hour_id: hour record}`` of every hour a phase runs (the ``catalog_forcing`` jobs)."""
        return {str(h["hour_id"]): h for ph in self.phases.values() for h in ph.hours}

    def stores(self, res, phases=None) -> list[str]:
        """Store paths of the phases (all by default), via the workflow's ``res``."""
        names = list(self.phases) if phases is None else list(phases)
        return [res("catalog", ph, f"{c}.zarr") for ph in names for c in self.phases[ph].chunks]


def _plain(d: dict) -> dict:
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in d.items()}
