"""Catalog jobs on the real solver (mooredsim.catalog.jobs, regenerate, scenarios).

Properties checked, on the quick overlay's short records (600 s, dt 0.2 s) and the
coarse Capytaine database of the study ship (session fixture ``coarse_db``):

- a job prepares the forcing once per (hour, seed) and builds each configuration's
  mooring system once per hour — counted on the real functions;
- ``mooredsim regenerate`` rebuilds the time series a job analysed **bit for bit**
  (reference: the run the job handed to its ``on_run`` hook; tolerance: exact);
- a store's summaries are the analysis package's summaries of that run seen through
  the deterministic sensor chain (``campaign.sensor``), in float32;
- the baseline scenario of the validation runs is the catalog run of the optimum
  (exact), and the JONSWAP scenario is forced by one partition of the aggregated
  parameters.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from mooredsim.catalog import jobs, scenarios
from mooredsim.catalog.cli import main as regenerate_main
from mooredsim.catalog.store import open_store, write_store
from mooredsim.config import load_config

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def quick_cfg():
    return load_config(REPO / "config" / "config.yaml", REPO / "config" / "quick.yaml", base_dir=REPO)


@pytest.fixture(scope="module")
def plan(quick_cfg):
    return jobs.CatalogPlan(quick_cfg)


def _hour(plan, hour_id):
    return next(h for h in plan.hours if h["hour_id"] == hour_id)


def test_forcing_once_per_hour_and_seed_and_systems_once_per_hour(quick_cfg, plan, coarse_db, monkeypatch):
    import mooredsim.mooring.layout as layout
    import mooredsim.solver.run as run

    calls = {"forcing": [], "system": 0, "runs": 0}
    real_forcing, real_system, real_run = run.prepare_forcing, layout.build_system, run.run_system

    def forcing(cfg, hydro, hour, hour_index, seed):
        calls["forcing"].append((hour["hour_id"], seed))
        return real_forcing(cfg, hydro, hour, hour_index, seed)

    def system(*a, **k):
        calls["system"] += 1
        return real_system(*a, **k)

    def one_run(forcing, system, **k):
        calls["runs"] += 1
        assert k["record"] == "maxima"
        return real_run(forcing, system, **k)

    monkeypatch.setattr(run, "prepare_forcing", forcing)
    monkeypatch.setattr(layout, "build_system", system)
    monkeypatch.setattr(run, "run_system", one_run)
    cfg = jobs.physics_config(quick_cfg)
    cfg["simulation"] = dict(cfg["simulation"], duration_s=300.0, ramp_s=30.0)
    rows = [plan.rows[0], plan.rows[647]]
    hours = [_hour(plan, "E1"), _hour(plan, "B1")]
    ds = jobs.run_chunk(cfg, rows, hours, coarse_db, seeds=[11, 23])
    assert sorted(calls["forcing"]) == sorted([(h, s) for h in ("E1", "B1") for s in (11, 23)])
    assert calls["system"] == 2 * 2  # configurations × hours
    assert calls["runs"] == 2 * 2 * 2
    assert ds.attrs["n_run_batches"] == 2 * 2  # one forcing per (hour, seed)
    assert ds.sizes == dict(ds.sizes) and (ds.sizes["config"], ds.sizes["hour"], ds.sizes["seed"]) == (2, 2, 2)
    # plan c of E1 has L9, plan b of B1 has not
    assert np.isfinite(float(ds["line_tension_max"].sel(config=0, hour="E1", seed=11, line="L9")))
    assert np.isnan(float(ds["line_tension_max"].sel(config=0, hour="B1", seed=11, line="L9")))


#: store attributes that are CPU/wall measurements (differ between two runs of a job)
COST_ATTRS = ("wall_s", "cpu_s", "forcing_s", "system_s", "run_s", "analysis_s", "hour_cpu_s", "hour_split_s")


def test_maxima_job_store_equals_the_store_of_full_histories(quick_cfg, plan, coarse_db, monkeypatch):
    """The job runs with ``record="maxima"`` (no velocity, tension or reaction history;
    the integrator forms the maxima); its store equals, exactly (every variable,
    coordinate and non-cost attribute), the store of the history path — the same runs
    recorded in full, maxima by ``column_nanmax``.  One configuration fails for real
    (each line's MBL 1 % above its pretension, at least 1 kN: the lines break, the run
    ends before its record does): it is flagged with NaN summaries, its maxima and
    breakage times are those of its history up to the failure, the other runs are
    unaffected."""
    import dataclasses

    import mooredsim.solver.run as run

    real_build = jobs.build_systems

    def build(cfg, rows, hour, cog, cache=None):
        out = real_build(cfg, rows, hour, cog, cache)
        s = out[310]
        out[310] = dataclasses.replace(s, line_mbl=np.maximum(1.01 * s.line_pretension, 1.0e3))
        return out

    monkeypatch.setattr(jobs, "build_systems", build)
    cfg = jobs.physics_config(quick_cfg)
    cfg["simulation"] = dict(cfg["simulation"], duration_s=300.0, ramp_s=30.0)
    rows = [plan.rows[c] for c in (0, 310, 647)]
    hours = [_hour(plan, "E1")]
    batched = jobs.run_chunk(cfg, rows, hours, coarse_db, seeds=[11, 23])
    real_run = run.run_system
    monkeypatch.setattr(run, "run_system", lambda forcing, s, **k: real_run(forcing, s, **dict(k, record="history")))
    single = jobs.run_chunk(cfg, rows, hours, coarse_db, seeds=[11, 23])
    assert np.isfinite(single["line_tension_max"].sel(config=310).values).any()
    assert np.isfinite(single["line_broken_time"].sel(config=310).values).any()
    assert batched.attrs["n_run_batches"] == 2 and batched.attrs["n_failed"] == 2
    assert batched["failed"].sel(config=310).values.all()
    assert not batched["failed"].sel(config=[0, 647]).values.any()
    assert np.isnan(batched["pdf"].sel(config=310).values).all()
    assert np.isfinite(batched["spectrum"].sel(config=[0, 647]).values).all()
    for ds in (batched, single):
        for k in COST_ATTRS:
            ds.attrs.pop(k)
    xr.testing.assert_identical(batched, single)


def test_regenerate_is_bit_identical_to_what_the_job_analysed(quick_cfg, plan, coarse_db, tmp_path):
    from mooredsim.analysis.skill import summarise
    from mooredsim.campaign.chain import model_record
    from mooredsim.hydro import save_database

    hydro_path = tmp_path / "hydrodb.nc"
    save_database(coarse_db, hydro_path)
    seen = {}
    rows = [plan.rows[c] for c in plan.config_ids]  # 0, 310, 647 in the quick overlay
    hours = [_hour(plan, "E2")]
    ds = jobs.run_chunk(jobs.physics_config(quick_cfg), rows, hours, str(hydro_path),
                        on_run=lambda c, h, s, r: seen.__setitem__((c, h, s), r))
    write_store(ds, tmp_path / "c000.zarr")
    out = tmp_path / "run.nc"
    rc = regenerate_main(["310", "E2", "11", "--out", str(out), "--hydro", str(hydro_path), "--base-dir", str(REPO),
                          "--config", str(REPO / "config" / "config.yaml"), str(REPO / "config" / "quick.yaml")])
    assert rc == 0
    regen = xr.load_dataset(out)
    ref = seen[(310, "E2", 11)]
    for var in ("motion", "acceleration_sensor", "line_broken_time"):
        assert np.array_equal(regen[var].values, ref[var].values, equal_nan=True), var
    # the job's run kept maxima (record="maxima"): those of the regenerated histories
    assert "velocity" not in ref and "line_tension" not in ref
    np.testing.assert_array_equal(ref["line_tension_max"].values, np.nanmax(regen["line_tension"].values, axis=0))
    np.testing.assert_array_equal(ref["fender_reaction_max"].values, np.nanmax(regen["fender_reaction"].values, axis=0))
    # the store holds the analysis summaries of exactly that run (float32)
    st = open_store(tmp_path / "c000.zarr").load()
    summ = summarise(model_record(regen, quick_cfg["campaign"]["sensor"]),
                     jobs.store_analysis_cfg(quick_cfg["analysis"]))
    np.testing.assert_array_equal(st["pdf"].sel(config=310, hour="E2", seed=11).values,
                                  summ["pdf"].values.astype(np.float32))
    np.testing.assert_array_equal(st["spectrum"].sel(config=310, hour="E2", seed=11).values,
                                  summ["spectrum"].values.astype(np.float32))
    # a different configuration gives a different record (the check is not vacuous)
    assert not np.array_equal(seen[(0, "E2", 11)]["motion"].values, ref["motion"].values)


def test_regenerate_names_an_unknown_hour_and_seed(tmp_path, capsys):
    rc = regenerate_main(["310", "Z9", "11", "--out", str(tmp_path / "x.nc"), "--hydro", str(tmp_path / "none.nc"),
                          "--base-dir", str(REPO), "--config", str(REPO / "config" / "config.yaml")])
    assert rc == 1 and "none.nc" in capsys.readouterr().err
    from mooredsim.catalog.regenerate import RegenerateError, find_hour

    cfg = load_config(REPO / "config" / "config.yaml", base_dir=REPO)
    with pytest.raises(RegenerateError, match="Z9"):
        find_hour(cfg, "Z9")


def test_members_restrict_a_job_and_an_empty_job_writes_an_empty_store(quick_cfg, plan, coarse_db, tmp_path):
    cfg = jobs.physics_config(quick_cfg)
    cfg["simulation"] = dict(cfg["simulation"], duration_s=300.0, ramp_s=30.0)
    rows = [plan.rows[c] for c in plan.config_ids]
    hours = [_hour(plan, "E1")]
    ds = jobs.run_chunk(cfg, rows, hours, coarse_db, members=[647])
    assert ds["config"].values.tolist() == [647]
    empty = jobs.run_chunk(cfg, rows, hours, coarse_db, members=[5])
    assert empty.sizes["config"] == 0
    write_store(empty, tmp_path / "e.zarr")
    assert open_store(tmp_path / "e.zarr").sizes["config"] == 0


def test_baseline_scenario_is_the_catalog_run_and_jonswap_is_unimodal(quick_cfg, plan, coarse_db, monkeypatch):
    import mooredsim.solver.run as run

    cfg = jobs.physics_config(quick_cfg)
    cfg["simulation"] = dict(cfg["simulation"], duration_s=300.0, ramp_s=30.0)
    hours = [_hour(plan, "B1")]
    cat = jobs.run_chunk(cfg, [plan.rows[310]], hours, coarse_db)
    partitions = []
    real = run.prepare_forcing

    def spy(cfg_, hydro, hour, hour_index, seed):
        partitions.append(len(hour["partitions"]))
        return real(cfg_, hydro, hour, hour_index, seed)

    monkeypatch.setattr(run, "prepare_forcing", spy)
    sc = scenarios.run_scenarios(cfg, plan.rows[310], hours, coarse_db)
    assert sc["scenario_name"].values.tolist() == ["baseline", "jonswap", "elastic"]
    np.testing.assert_array_equal(sc["pdf"].sel(config=0).values, cat["pdf"].sel(config=310).values)
    np.testing.assert_array_equal(sc["spectrum"].sel(config=0).values, cat["spectrum"].sel(config=310).values)
    assert partitions == [len(hours[0]["partitions"]), 1]  # one partitioned, one JONSWAP forcing per seed
    assert len(hours[0]["partitions"]) >= 2
    # zero pretension and hysteresis change the response
    assert not np.array_equal(sc["spectrum"].sel(config=2).values, sc["spectrum"].sel(config=1).values)


def test_systems_cached_over_hours_equal_fresh_builds(quick_cfg, plan):
    """build_systems with the job's cache (a (plan, configuration) built once, moved to
    each later hour's sea level) gives every hour exactly the systems a fresh
    build_system gives (reference: build_systems without cache; tolerance: none), and
    reads the tables only once per (plan, configuration)."""
    import dataclasses

    import mooredsim.mooring.layout as layout

    cfg = jobs.physics_config(quick_cfg)
    cog = (-2.0, 0.0, 10.5)
    rows = [plan.rows[0], plan.rows[310], plan.rows[647]]
    hours = plan.hours
    assert len({h["sea_level_m"] for h in hours}) > 1 and len({h["plan"] for h in hours}) > 1
    cache: dict = {}
    for hour in hours:
        cached = jobs.build_systems(cfg, rows, hour, cog, cache)
        fresh = jobs.build_systems(cfg, rows, hour, cog)
        for cid, s in fresh.items():
            c = cached[cid]
            for f in dataclasses.fields(s):
                a, b = getattr(c, f.name), getattr(s, f.name)
                if f.name == "meta":
                    assert a.keys() == b.keys()
                    for k in a:
                        assert np.array_equal(a[k], b[k]) if isinstance(a[k], np.ndarray) else a[k] == b[k], k
                elif isinstance(a, np.ndarray):
                    assert np.array_equal(a, b) and a.dtype == b.dtype, (hour["hour_id"], cid, f.name)
                else:
                    assert a == b, (hour["hour_id"], cid, f.name)
    assert len(cache) == len(rows) * len({h["plan"] for h in hours})
    assert all(isinstance(s, layout.MooringSystem) for s in cache.values())


def test_job_database_load_does_not_scan_the_xarray_backends(coarse_db, tmp_path, monkeypatch):
    """A catalog job loads the database (load_database, checks included) without xarray
    guessing the engine: guessing loads every installed backend's entry point (about
    0.5 s CPU per job here).  The scan (xarray.backends.plugins.list_engines) is made to
    fail; the load must still give the saved database back exactly."""
    import xarray.backends.plugins as plugins

    from mooredsim.hydro import load_database, save_database

    path = tmp_path / "hydrodb.nc"
    save_database(coarse_db, path)

    def no_scan():
        raise AssertionError("the xarray backend entry points were scanned (open_dataset without engine)")

    monkeypatch.setattr(plugins, "list_engines", no_scan)
    back = load_database(path)
    assert set(back.data_vars) == set(coarse_db.data_vars)
    for name in coarse_db.data_vars:
        a, b = back[name].values, coarse_db[name].values
        # NaN entries (e.g. a damping-tail exponent of an uncoupled pair) round-trip as NaN
        nan_ok = np.issubdtype(a.dtype, np.inexact) and np.issubdtype(b.dtype, np.inexact)
        assert np.array_equal(a, b, equal_nan=nan_ok), name


_JOB_PROCESS = r'''
import sys
sys.modules.setdefault("dask", None)
import numpy as np
import xarray as xr
from mooredsim.catalog.jobs import end_job_process
from mooredsim.catalog.store import write_store
from mooredsim.io.logs import setup_logging

log = setup_logging(sys.argv[2])
ds = xr.Dataset({"x": (("config", "f"), np.arange(6.0).reshape(2, 3).astype(np.float32), {"units": "m2 Hz-1"})},
                coords={"config": [1, 2], "channel": ("config", np.asarray(["surge", "sway"], dtype=str))})
write_store(ds, sys.argv[1])
back = xr.open_zarr(sys.argv[1], chunks=None, consolidated=True).load()
assert back["x"].equals(ds["x"]), "store read back differs"
log.info("job done, dask.array imported: %s", "dask.array" in sys.modules)
print("stdout kept", "dask.array" in sys.modules)  # block-buffered on a pipe: flushed by end_job_process
end_job_process()
raise SystemExit(3)  # not reached when end_job_process exits
'''


def test_job_process_runs_without_dask_and_ends_with_its_logs_flushed(tmp_path):
    """The catalog adapters' process protocol (scripts/catalog_job.py): with dask marked
    absent before xarray is imported, a store is written and read without dask.array
    ever imported; end_job_process exits with status 0 at once (not the 3 after it),
    with the buffered stdout and the log file flushed."""
    import subprocess
    import sys

    script = tmp_path / "job.py"
    script.write_text(_JOB_PROCESS)
    store, log = tmp_path / "s.zarr", tmp_path / "job.log"
    import os

    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # stdout block-buffered
    proc = subprocess.run([sys.executable, str(script), str(store), str(log)], capture_output=True, text=True,
                          timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "stdout kept False"
    assert "job done, dask.array imported: False" in log.read_text()
    assert (store / ".zmetadata").is_file()
