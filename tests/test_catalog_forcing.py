"""The per-hour excitation files shared by every catalog job (mooredsim.catalog.forcing).

Properties checked, on the quick overlay's physics with short records (300 s + 30 s
ramp, dt 0.2 s) and the coarse Capytaine database of the study ship (``coarse_db``):

- a catalog job fed the stored excitation (rule ``catalog_forcing`` → netCDF file)
  runs exactly what :func:`mooredsim.solver.run.run_case` and ``mooredsim
  regenerate`` (:func:`mooredsim.catalog.jobs.simulate_run`) compute from scratch —
  reference: those functions; tolerance: bit for bit, every output variable — and its
  store equals the store of a job that synthesised the forcing itself (exact);
- with the files, the job synthesises nothing (``prepare_forcing`` never called);
- a file that does not match the run (hour, time grid, seeds, version) is refused
  with an error naming the file and the key.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from mooredsim.catalog import forcing as cforcing
from mooredsim.catalog import jobs
from mooredsim.config import load_config

REPO = Path(__file__).resolve().parents[1]
OUTPUTS = ("motion", "velocity", "acceleration_sensor", "line_tension", "fender_reaction",
           "line_broken_time", "equilibrium")


@pytest.fixture(scope="module")
def setup(coarse_db, tmp_path_factory):
    from mooredsim.hydro import save_database

    tmp = tmp_path_factory.mktemp("catalog_forcing")
    quick = load_config(REPO / "config" / "config.yaml", REPO / "config" / "quick.yaml", base_dir=REPO)
    cfg = jobs.physics_config(quick)
    cfg["simulation"] = dict(cfg["simulation"], duration_s=300.0, ramp_s=30.0, seeds=[11, 23])
    plan = jobs.CatalogPlan(quick)
    hydro_path = tmp / "hydrodb.nc"
    save_database(coarse_db, hydro_path)
    hours = [next(h for h in plan.hours if h["hour_id"] == hid) for hid in ("E1", "B1")]
    files = {}
    for h in hours:
        files[h["hour_id"]] = tmp / f"{h['hour_id']}.nc"
        cforcing.write_excitation(cforcing.forcing_config(cfg), h, hydro_path, files[h["hour_id"]], version="v-test")
    return {"cfg": cfg, "plan": plan, "hydro": hydro_path, "hours": hours, "files": files, "tmp": tmp}


def test_run_from_the_stored_excitation_is_bit_identical_to_run_case_and_regenerate(setup, coarse_db, monkeypatch):
    import mooredsim.solver.run as run

    cfg, plan = setup["cfg"], setup["plan"]
    rows = [plan.rows[310], plan.rows[647]]
    seen = {}
    calls = []
    real = run.prepare_forcing

    def spy(*a, **k):
        calls.append(a[2]["hour_id"])
        return real(*a, **k)

    monkeypatch.setattr(run, "prepare_forcing", spy)
    stored = jobs.run_chunk(cfg, rows, setup["hours"], str(setup["hydro"]), forcing_files=setup["files"],
                            forcing_version="v-test", on_run=lambda c, h, s, r: seen.__setitem__((c, h, s), r))
    assert calls == []  # nothing synthesised inside the job
    monkeypatch.setattr(run, "prepare_forcing", real)
    for cid, hid, seed in ((310, "E1", 23), (647, "B1", 11)):
        hour = next(h for h in setup["hours"] if h["hour_id"] == hid)
        row = plan.rows[cid]
        ref = run.run_case(cfg, coarse_db, hour["plan"], jobs._row_series(row), hour, hour["hour_index"], seed)
        regen = jobs.simulate_run(cfg, coarse_db, row, hour, seed)
        got = seen[(cid, hid, seed)]
        for var in OUTPUTS:  # the job's runs keep maxima (record="maxima"), the others histories
            if var in got:
                assert np.array_equal(got[var].values, ref[var].values, equal_nan=True), (cid, hid, seed, var)
            assert np.array_equal(regen[var].values, ref[var].values, equal_nan=True), (cid, hid, seed, var)
        assert "motion" in got and "acceleration_sensor" in got
        for var in ("line_tension", "fender_reaction"):
            np.testing.assert_array_equal(got[f"{var}_max"].values, np.nanmax(ref[var].values, axis=0))
    # a job synthesising its own forcing stores exactly the same summaries
    scratch = jobs.run_chunk(cfg, rows, setup["hours"], coarse_db)
    for var in scratch.data_vars:
        assert np.array_equal(stored[var].values, scratch[var].values, equal_nan=True), var
    # the two seeds and the two hours differ (the comparison is not vacuous)
    assert not np.array_equal(seen[(310, "E1", 11)]["motion"].values, seen[(310, "E1", 23)]["motion"].values)
    assert stored.attrs["forcing_s"] >= 0 and stored.attrs["cpu_s"] > 0


def test_the_file_holds_float64_excitation_with_units_and_the_grid(setup):
    ds = xr.load_dataset(setup["files"]["E1"])
    ex = ds["excitation"]
    assert ex.dims == ("seed", "time", "dof") and ex.dtype == np.float64
    assert ds["seed"].values.tolist() == [11, 23]
    assert ex.attrs["units"] == "N, N, N, N m, N m, N m"
    # dt/2 grid over ramp + duration: 2 n + 1 samples, n = 330 s / 0.2 s
    assert ds.sizes["time"] == 2 * 1650 + 1 and ds["time"].values[1] == pytest.approx(0.1)
    assert np.all(np.isfinite(ex.values)) and float(np.abs(ex.sel(dof="Sway")).max()) > 0


@pytest.mark.parametrize("change, key", [
    ({"hour_id": "E2"}, "E2"),
    ({"duration_s": 600.0}, "duration_s"),
    ({"seeds": [11, 99]}, "99"),
    ({"version": "other"}, "version"),
])
def test_a_stale_or_foreign_file_is_refused_naming_the_key(setup, change, key):
    hour = dict(setup["hours"][0])
    sim = dict(setup["cfg"]["simulation"])
    seeds, version = [11, 23], "v-test"
    if "hour_id" in change:
        hour["hour_id"] = change["hour_id"]
    if "duration_s" in change:
        sim["duration_s"] = change["duration_s"]
    seeds = change.get("seeds", seeds)
    version = change.get("version", version)
    with pytest.raises(cforcing.ForcingFileError, match=key) as err:
        cforcing.read_excitation(setup["files"]["E1"], hour, seeds, sim, version=version)
    assert "E1.nc" in str(err.value)


def test_read_excitation_returns_the_bytes_xarray_reads_per_seed_in_the_asked_order(setup):
    """h5py reads what xarray reads (bit for bit), seeds in the order asked for."""
    path = setup["files"]["E1"]
    hour = dict(setup["hours"][0])
    got = cforcing.read_excitation(path, hour, [23, 11], setup["cfg"]["simulation"])
    assert list(got) == [23, 11]
    with xr.open_dataset(path) as ds:
        for s in (11, 23):
            ref = ds["excitation"].sel(seed=s).transpose("time", "dof").values
            assert got[s].dtype == np.float64 and got[s].flags.c_contiguous
            assert np.array_equal(got[s], ref)
    assert not np.array_equal(got[11], got[23])


def test_read_excitation_refuses_a_file_with_transposed_dimensions(setup, tmp_path):
    path = setup["files"]["E1"]
    with xr.open_dataset(path) as ds:
        bad = ds.load().transpose("time", "seed", "dof")
    out = tmp_path / "E1.nc"
    bad.to_netcdf(out)
    with pytest.raises(cforcing.ForcingFileError, match="dimensions") as err:
        cforcing.read_excitation(out, dict(setup["hours"][0]), [11], setup["cfg"]["simulation"])
    assert "E1.nc" in str(err.value)
    (tmp_path / "junk.nc").write_text("not netCDF")
    with pytest.raises(cforcing.ForcingFileError, match="junk.nc"):
        cforcing.read_excitation(tmp_path / "junk.nc", dict(setup["hours"][0]), [11], setup["cfg"]["simulation"])


def test_a_job_without_a_file_for_one_of_its_hours_is_refused(setup):
    cfg, plan = setup["cfg"], setup["plan"]
    with pytest.raises(jobs.CatalogJobError, match="B1"):
        jobs.run_chunk(cfg, [plan.rows[0]], setup["hours"], str(setup["hydro"]),
                       forcing_files={"E1": setup["files"]["E1"]})


def test_the_excitation_reads_only_the_forcing_sections(setup):
    fcfg = cforcing.forcing_config(setup["cfg"])
    assert set(fcfg) == {"constants", "ship", "berth", "hydro", "simulation"}
    with pytest.raises(cforcing.ForcingFileError, match="simulation"):
        cforcing.forcing_config({k: v for k, v in fcfg.items() if k != "simulation"})


@pytest.mark.parametrize("sensor", [
    "config",  # the study's chain: no gravity leak, heave high-pass, displacements demeaned
    None,  # the sensor model's defaults: gravity leak on
    {"gravity_leakage": True, "highpass": {"channels": ["heave", "roll"], "order": 1, "corner_period_s": 40.0},
     "demean": ["surge", "yaw", "acc_z"], "noise_density": {"heave": 0.01, "acc_z": 5e-4},
     "drift_density": {"surge": 2e-4, "yaw": 1e-6}},  # the instrument's noise and drift, from the run's seed
    {"gravity_leakage": False, "highpass": None, "demean": []},
])
def test_the_job_sensor_chain_is_model_record_bit_for_bit(setup, coarse_db, sensor):
    """Reference: mooredsim.campaign.chain.model_record (the chain the measurements went
    through); tolerance: exact, every channel and sample; and the array summaries of a
    run equal summarise(model_record(run)) exactly."""
    from mooredsim.analysis.skill import summarise
    from mooredsim.campaign.chain import model_record

    cfg, plan = setup["cfg"], setup["plan"]
    sensor_cfg = jobs.sensor_config(load_config(REPO / "config" / "config.yaml", base_dir=REPO)) \
        if sensor == "config" else sensor
    hour = setup["hours"][0]
    run = jobs.simulate_run(cfg, coarse_db, plan.rows[310], hour, 11)
    ref = model_record(run, sensor_cfg).values
    got = jobs.SensorChain(sensor_cfg).values(run)
    assert np.array_equal(got, ref)
    acfg = jobs.store_analysis_cfg(cfg["analysis"])
    arr = jobs.summarise_run_arrays(run, acfg, sensor_cfg)
    summ = summarise(model_record(run, sensor_cfg), acfg)
    for var in ("pdf", "n_values", "spectrum", "A_s", "T_s", "A_max", "T_max", "mean", "std", "n_waves"):
        assert np.array_equal(arr[var], summ[var].values), var
    # the chain changes the heave record where it filters it (the comparison is not vacuous)
    filtered = sensor_cfg is None or "heave" in ((sensor_cfg.get("highpass") or {}).get("channels") or [])
    assert np.array_equal(got[2], run["motion"].values[:, 2]) != filtered


@pytest.mark.parametrize("integrator", ["verlet", "rk4"])
def test_the_job_integrates_with_the_configured_scheme(setup, coarse_db, integrator):
    """``simulation.integrator`` reaches the runs of a job fed stored excitation: the
    rebuilt model carries the configured scheme (reference: ``prepare_forcing``'s model
    for the same config) and the run equals ``run_case`` bit for bit."""
    from mooredsim.solver import run

    cfg = dict(setup["cfg"], simulation=dict(setup["cfg"]["simulation"], integrator=integrator,
                                             duration_s=60.0, ramp_s=10.0, seeds=[11]))
    hour = setup["hours"][0]
    builder = cforcing.ForcingBuilder(cfg, coarse_db)
    ref_forcing = run.prepare_forcing(cfg, coarse_db, hour, hour["hour_index"], 11)
    assert builder.model.integrator == ref_forcing.model.integrator == integrator
    forcing = builder.forcing(hour, 11, ref_forcing.force)
    row = setup["plan"].rows[310]
    from mooredsim.mooring.layout import build_system

    system = build_system(cfg, hour["plan"], jobs._row_series(row), hour["sea_level_m"],
                          np.asarray(coarse_db.attrs["cog_ship_frame"]))
    got = run.run_system(forcing, system)
    ref = run.run_system(ref_forcing, system)
    assert got.attrs["integrator"] == integrator
    assert np.array_equal(got["motion"].values, ref["motion"].values, equal_nan=True)


def test_a_job_reads_its_excitation_through_the_index_with_the_same_store(setup, tmp_path):
    """The workflow's catalog job takes one index of the excitation files
    (rule catalog_forcing_index) instead of one input per hour: its store equals,
    exactly, the store of the same job given the files themselves."""
    cfg, plan, hours, files = setup["cfg"], setup["plan"], setup["hours"], setup["files"]
    index = tmp_path / "index.json"
    cforcing.write_forcing_index([h["hour_id"] for h in hours], [files[h["hour_id"]] for h in hours], index,
                                 version="v-test")
    assert cforcing.read_forcing_index(index, ["B1"], version="v-test") == {"B1": str(files["B1"])}
    kw = {"version": "x", "forcing_version": "v-test"}
    rows = [plan.rows[plan.config_ids[0]]]
    jobs.run_chunk_to_store(cfg, rows, hours, setup["hydro"], tmp_path / "a.zarr", forcing_index=index, **kw)
    jobs.run_chunk_to_store(cfg, rows, hours, setup["hydro"], tmp_path / "b.zarr",
                            forcing_paths=[files[h["hour_id"]] for h in hours], **kw)
    a, b = xr.open_zarr(tmp_path / "a.zarr").load(), xr.open_zarr(tmp_path / "b.zarr").load()
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert not a["failed"].values.any() and np.isfinite(a["spectrum"].values).all()


def test_the_excitation_index_refuses_a_missing_hour_file_or_version(setup, tmp_path):
    files = setup["files"]
    index = tmp_path / "index.json"
    cforcing.write_forcing_index(["E1"], [files["E1"]], index, version="v-test")
    with pytest.raises(cforcing.ForcingFileError, match="B1"):
        cforcing.read_forcing_index(index, ["E1", "B1"])
    with pytest.raises(cforcing.ForcingFileError, match="version"):
        cforcing.read_forcing_index(index, ["E1"], version="other")
    with pytest.raises(cforcing.ForcingFileError, match="gone.nc"):
        cforcing.write_forcing_index(["E1"], [tmp_path / "gone.nc"], tmp_path / "i2.json")
    with pytest.raises(cforcing.ForcingFileError, match="does not exist"):
        cforcing.read_forcing_index(tmp_path / "none.json", ["E1"])
    with pytest.raises(jobs.CatalogJobError, match="not both"):
        setup["plan"].job_inputs("all", hydro="h.nc", tables=[], members="m.csv", forcing="{hour}.nc",
                                 forcing_index="index.json")
    one = setup["plan"].job_inputs("all", hydro="h.nc", tables=[], members="m.csv", forcing_index="index.json")
    assert one == {"hydro": "h.nc", "tables": [], "forcing_index": "index.json"}
