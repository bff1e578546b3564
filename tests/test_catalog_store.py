"""Catalog stores and skill tables (mooredsim.catalog.store, mooredsim.catalog.skill).

The runs here are solver-shaped Datasets built from analytic records (sums of sines and
a seeded Gaussian process), summarised by the analysis package's own ``summarise``.
References: the skill of a model against itself (BHA = 1, nRMSE = 0, CORR = 1 exactly)
and ``mooredsim.analysis.skill.score_from_summaries`` called directly on the same
summaries (the stores must reproduce it after the float32 round trip, to 1e-5).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from mooredsim.analysis.skill import score_from_summaries, summarise
from mooredsim.catalog.jobs import store_analysis_cfg
from mooredsim.catalog.skill import SkillError, cut_band, score_stores, skill_frame
from mooredsim.catalog.store import (STORE_F_MAX_HZ, ChunkAccumulator, StoreError, chunk_ids, chunk_name,
                                     open_store, write_store)
from mooredsim.conventions import DOFS

ANALYSIS = {"bin_width_motion": 0.05, "bin_width_acc_ms2": 0.025, "bin_width_tzz_motion_s": 2.5,
            "bin_width_tzz_acc_s": 1.5, "f_max_hz": 0.33, "segment_s": 100.0}
DT = 0.2
N = 3000  # 600 s


def _run(seed: int, scale: float = 1.0, lines=("L1", "L2"), failed=False, broken_at=None) -> xr.Dataset:
    """A solver-shaped run: Gaussian random-phase motions (m, rad) with a spectral peak
    at 0.08·scale Hz (Rayleigh amplitudes, so realisations differ), accelerations,
    tensions."""
    rng = np.random.default_rng(seed)
    t = np.arange(N) * DT
    freqs = np.linspace(0.005, 0.3, 120)
    shape = np.exp(-(((freqs - 0.08 * scale) / 0.03) ** 2))
    def proc():
        ph = rng.uniform(0, 2 * np.pi, freqs.size)
        amp = 0.1 * np.sqrt(shape) * rng.rayleigh(1.0, freqs.size)
        return (amp[:, None] * np.cos(2 * np.pi * freqs[:, None] * t[None, :] + ph[:, None])).sum(0)
    motion = np.stack([proc() * (0.02 if k >= 3 else 1.0) for k in range(6)], axis=1)
    acc = np.stack([proc() * 0.05 for _ in range(3)], axis=1)
    tens = 1e5 + 1e4 * np.abs(np.stack([proc() for _ in lines], axis=1))
    bt = np.full(len(lines), np.nan)
    if broken_at is not None:
        bt[0] = broken_at
    ds = xr.Dataset(
        {"motion": (("time", "dof"), motion), "acceleration_sensor": (("time", "axis"), acc),
         "line_tension": (("time", "line"), tens), "fender_reaction": (("time", "fender"), 2 * tens[:, :1]),
         "line_broken_time": (("line",), bt)},
        coords={"time": t, "dof": list(DOFS), "axis": ["x", "y", "z"], "line": list(lines), "fender": ["F01"]},
        attrs={"failed": failed, "failure_reason": "diverged" if failed else ""})
    return ds


def _summary(run):
    from mooredsim.analysis.records import record_from_run

    return summarise(record_from_run(run), store_analysis_cfg(ANALYSIS))


HOURS = [{"hour_id": "E1", "event": "E", "plan": "c"}, {"hour_id": "B1", "event": "B", "plan": "b"}]


def _store(tmp_path, name, configs, seeds=(11, 23), scale_of=lambda c: 1.0, fail=()):
    acc = ChunkAccumulator(configs, HOURS, seeds, ["L1", "L2", "L9"], ["F01"])
    for c in configs:
        for j, h in enumerate(HOURS):
            for s in seeds:
                lines = ("L1", "L2", "L9") if h["plan"] == "c" else ("L1", "L2")
                run = _run(1000 * c + 10 * j + s, scale_of(c), lines=lines, failed=(c, h["hour_id"], s) in fail)
                acc.add(c, h["hour_id"], s, run, None if run.attrs["failed"] else _summary(run))
    path = tmp_path / f"{name}.zarr"
    write_store(acc.to_dataset({"wall_s": 1.0}), path)
    return path


def _measured(seed_of_hour):
    from mooredsim.analysis.records import record_from_run

    parts = [summarise(record_from_run(_run(seed_of_hour[h["hour_id"]])), store_analysis_cfg(ANALYSIS))
             for h in HOURS]
    ds = xr.concat(parts, dim="hour", coords="minimal", compat="override", join="override")
    return ds.assign_coords(hour=[h["hour_id"] for h in HOURS], event=("hour", [h["event"] for h in HOURS]),
                            plan=("hour", [h["plan"] for h in HOURS]))


def test_store_round_trip_keeps_summaries_maxima_and_line_union(tmp_path):
    path = _store(tmp_path, "c000", [3, 5])
    st = open_store(path).load()
    assert st.sizes["config"] == 2 and st.sizes["hour"] == 2 and st.sizes["seed"] == 2
    assert st["pdf"].dtype == np.float32 and st["spectrum"].dtype == np.float32
    # the stored spectrum band is the store's, not analysis.f_max_hz
    assert float(st["f"].max()) == pytest.approx(STORE_F_MAX_HZ)
    ref = _run(1000 * 5 + 10 * 1 + 23, lines=("L1", "L2"))
    got = st["line_tension_max"].sel(config=5, hour="B1", seed=23)
    np.testing.assert_allclose(got.sel(line=["L1", "L2"]).values, ref["line_tension"].max("time").values, rtol=1e-6)
    assert np.isnan(float(got.sel(line="L9")))  # L9 is not in plan b
    assert list(st["event"].values) == ["E", "B"]
    exp = _summary(ref)["pdf"].values.astype(np.float32)
    np.testing.assert_array_equal(st["pdf"].sel(config=5, hour="B1", seed=23).values, exp)


def test_failed_run_is_flagged_and_its_summaries_are_nan(tmp_path):
    path = _store(tmp_path, "c001", [1], fail={(1, "E1", 23)})
    st = open_store(path).load()
    assert bool(st["failed"].sel(config=1, hour="E1", seed=23))
    assert np.isnan(st["spectrum"].sel(config=1, hour="E1", seed=23).values).all()
    assert not bool(st["failed"].sel(config=1, hour="E1", seed=11))


def test_accumulator_refuses_runs_outside_the_job():
    acc = ChunkAccumulator([1], HOURS, [11], ["L1"], ["F01"])
    with pytest.raises(StoreError, match="\\(2, E1, 11\\)"):
        acc.add(2, "E1", 11, _run(0, lines=("L1",)), None)


def test_scores_from_stores_equal_score_from_summaries_and_self_score_is_perfect(tmp_path):
    p1 = _store(tmp_path, "c000", [0, 1], scale_of=lambda c: 1.0 + c)
    p2 = _store(tmp_path, "c001", [2])
    # the measurement of E1 is the very record of config 2, hour E1, seed 11 (and a
    # one-seed store of config 2 would score it perfectly): use seeds (11,) for that check
    p3 = _store(tmp_path, "c002", [7], seeds=(11,))
    meas = _measured({"E1": 1000 * 7 + 0 + 11, "B1": 99})
    skill, noise = score_stores([p1, p2, p3], meas, ANALYSIS, n_noise=3)
    assert skill["config"].values.tolist() == [0, 1, 2, 7]
    assert float(skill["joint_bha"].sel(config=7, hour="E1")) == pytest.approx(1.0, abs=1e-6)
    assert float(skill["joint_nrmse"].sel(config=7, hour="E1")) == pytest.approx(0.0, abs=1e-4)
    assert float(skill["joint_corr"].sel(config=7, hour="E1")) == pytest.approx(1.0, abs=1e-6)
    # against the analysis package's own scorer on the float64 summaries (band 0.33 Hz)
    st = open_store(p1).load()
    model = cut_band(xr.concat([_summary(_run(1000 * 1 + 10 * 1 + s, 2.0, lines=("L1", "L2")))
                                for s in (11, 23)], dim="seed"), ANALYSIS["f_max_hz"])
    ref = score_from_summaries(model, cut_band(meas.sel(hour="B1"), ANALYSIS["f_max_hz"]))
    assert float(skill["joint_bha"].sel(config=1, hour="B1")) == pytest.approx(float(ref["bha_joint"]), abs=1e-5)
    assert float(skill["joint_nrmse"].sel(config=1, hour="B1")) == pytest.approx(float(ref["nrmse_joint"]), rel=1e-4)
    assert float(skill["joint_corr"].sel(config=1, hour="B1")) == pytest.approx(float(ref["corr_joint"]), abs=1e-5)
    assert st.sizes["seed"] == 2
    # a spectral peak moved to 0.16 Hz (config 1) is further from the measurement than config 0
    assert float(skill["joint_bha"].sel(config=1, hour="E1")) < float(skill["joint_bha"].sel(config=0, hour="E1"))
    # noise floor from the 2-seed stores: defined, and BHA floor below 1
    assert 0.0 < float(noise["joint_bha_noise_mean"].sel(hour="E1")) < 1.0
    frame = skill_frame(skill)
    assert len(frame) == 4 * 2 and {"nrmse_surge", "corr_acc_z"} <= set(frame.columns)
    # the noise floor is exactly that of the analysis package's noise_floor_from_summaries
    # on each cell's per-seed summaries (configs 0, 1, 2; 7 has one seed), in store order
    from mooredsim.analysis.noise import noise_floor_from_summaries
    from mooredsim.catalog.skill import noise_by_hour

    cells = {"E1": [], "B1": []}
    for p in (p1, p2):
        st = cut_band(open_store(p)[["pdf", "n_values", "spectrum", "failed"]].load(), ANALYSIS["f_max_hz"])
        for jh in range(st.sizes["hour"]):
            for ic in range(st.sizes["config"]):
                # the cell as the skill stage selected it before (one isel, seeds by a
                # list: a C-ordered copy; numpy's sums follow the memory layout)
                cells[str(st["hour"].values[jh])].append(
                    noise_floor_from_summaries(st.isel(config=ic, hour=jh, seed=np.array([0, 1]))))
    xr.testing.assert_identical(noise, noise_by_hour(cells, ["E1", "B1"]))
    # the batched scoring equals the one-cell scorer (score_arrays) on every cell, to the
    # last bit, and the stage's zarr reads equal the xarray-decoded store
    from mooredsim.catalog.skill import score_arrays
    from mooredsim.catalog.store import read_store_arrays

    m = cut_band(meas, ANALYSIS["f_max_hz"])
    for p in (p1, p2, p3):
        arrays, dims, _ = read_store_arrays(p, ("config", "hour", "pdf", "n_values", "spectrum", "failed"))
        st = cut_band(open_store(p)[["pdf", "n_values", "spectrum", "failed"]].load(), ANALYSIS["f_max_hz"])
        for name in ("pdf", "n_values", "failed"):
            np.testing.assert_array_equal(arrays[name], st[name].values)
        assert dims["spectrum"] == st["spectrum"].dims
        for jh, h in enumerate(st["hour"].values):
            mh = m.sel(hour=h)
            q, qn, y = (np.ascontiguousarray(mh[v].values) for v in ("pdf", "n_values", "spectrum"))
            for ic, cid in enumerate(st["config"].values):
                one = score_arrays(st["pdf"].values[ic, jh].astype(float), st["n_values"].values[ic, jh],
                                   np.ascontiguousarray(st["spectrum"].values[ic, jh]).astype(float), q, qn, y,
                                   float(mh["f"].values[1] - mh["f"].values[0]))
                cell = skill.sel(config=cid, hour=h)
                for k in ("joint_bha", "joint_nrmse", "joint_corr", "bha", "nrmse", "corr"):
                    np.testing.assert_array_equal(cell[k].values, one[k], err_msg=f"{p.name} {cid} {h} {k}")
    assert int(noise["n_configs_noise"].sel(hour="E1")) == 3


def test_a_cell_with_a_failed_seed_is_scored_on_its_good_seeds(tmp_path):
    """Configuration 1 lost seed 23 at E1: that cell is scored alone on seed 11
    (n_seeds 1, the one-cell scorer's numbers), the cells around it together with all
    their seeds; every seed of configuration 0 at B1 failed: no score there."""
    from mooredsim.catalog.skill import score_arrays

    p = _store(tmp_path, "c000", [0, 1, 2], scale_of=lambda c: 1.0 + 0.3 * c,
               fail={(1, "E1", 23), (0, "B1", 11), (0, "B1", 23)})
    meas = _measured({"E1": 5, "B1": 6})
    skill, _ = score_stores([p], meas, ANALYSIS, n_noise=3)
    assert skill["n_seeds"].sel(hour="E1").values.tolist() == [2, 1, 2]
    assert skill["n_seeds"].sel(hour="B1").values.tolist() == [0, 2, 2]
    assert np.isnan(float(skill["joint_bha"].sel(config=0, hour="B1")))
    st = cut_band(open_store(p)[["pdf", "n_values", "spectrum"]].load(), ANALYSIS["f_max_hz"])
    m = cut_band(meas, ANALYSIS["f_max_hz"]).sel(hour="E1")
    q, qn, y = (np.ascontiguousarray(m[v].values) for v in ("pdf", "n_values", "spectrum"))
    df = float(m["f"].values[1] - m["f"].values[0])
    for cid, seeds in ((1, [0]), (2, [0, 1])):
        cell = st.sel(config=cid, hour="E1").isel(seed=seeds)
        one = score_arrays(cell["pdf"].values.astype(float), cell["n_values"].values,
                           np.ascontiguousarray(cell["spectrum"].values).astype(float), q, qn, y, df)
        for k in ("joint_bha", "joint_nrmse", "joint_corr", "bha", "nrmse", "corr"):
            np.testing.assert_array_equal(skill[k].sel(config=cid, hour="E1").values, one[k], err_msg=f"{cid} {k}")


def test_skill_refuses_a_band_beyond_the_store_and_hours_without_measurement(tmp_path):
    p = _store(tmp_path, "c000", [0])
    meas = _measured({"E1": 1, "B1": 2})
    with pytest.raises(SkillError, match="f_max_hz = 0.6"):
        score_stores([p], meas, dict(ANALYSIS, f_max_hz=0.6))
    with pytest.raises(SkillError, match="B1"):
        score_stores([p], meas.sel(hour=["E1"]), ANALYSIS)


def test_skill_refuses_measured_summaries_on_other_bins_or_frequencies(tmp_path):
    p = _store(tmp_path, "c000", [0])
    meas = _measured({"E1": 1, "B1": 2})
    wider = meas.assign_coords(bin_width=meas["bin_width"] * np.where(np.arange(meas.sizes["series"]) == 4, 2.0, 1.0))
    with pytest.raises(SkillError, match=rf"store {p}.*different bins \(bin width of {wider['series'].values[4]}\)"):
        score_stores([p], wider, ANALYSIS)
    with pytest.raises(SkillError, match=r"different bins \(number of bins\)"):
        score_stores([p], meas.isel(bin=slice(1, None)), ANALYSIS)
    shifted = meas.assign_coords(f=meas["f"] * (1 + 1e-6))
    with pytest.raises(SkillError, match=r"different spectral frequencies"):
        score_stores([p], shifted, ANALYSIS)
    # equal within the tolerances (float32 round trip of the store): scored
    skill, _ = score_stores([p], meas.assign_coords(f=meas["f"] * (1 + 1e-12)), ANALYSIS, n_noise=0)
    assert np.isfinite(float(skill["joint_bha"].sel(config=0, hour="E1")))


def test_chunks_partition_the_ids_in_order():
    assert chunk_ids([5, 0, 3, 9, 7], 2) == [[0, 3], [5, 7], [9]]
    assert [chunk_name(i, 162) for i in (0, 161)] == ["c000", "c161"]
    with pytest.raises(StoreError, match="chunk_size"):
        chunk_ids([1], 0)


# --- the fast paths of a job (numbers unchanged) -----------------------------------------

def test_column_nanmax_equals_numpy_nanmax_bit_for_bit():
    """Reference numpy.nanmax(axis=0); exact (a maximum is exact); NaN columns stay NaN."""
    from mooredsim.catalog.store import column_nanmax

    rng = np.random.default_rng(3)
    a = rng.normal(size=(5001, 7)) * 1e5
    a[rng.random(a.shape) < 0.1] = np.nan
    a[:, 2] = np.nan  # a line absent (all NaN)
    a[:40, 4] = np.nan  # a run failed after the start: leading NaN
    a[:, 5] = 0.0  # a slack line
    with np.errstate(invalid="ignore"), pytest.warns(RuntimeWarning):
        ref = np.nanmax(a, axis=0)
    got = column_nanmax(a)
    assert np.array_equal(got, ref, equal_nan=True) and np.isnan(got[2]) and got[5] == 0.0
    assert column_nanmax(np.zeros((0, 3))).shape == (3,) and np.isnan(column_nanmax(np.zeros((0, 3)))).all()


def test_array_summaries_fill_the_store_exactly_like_summary_datasets():
    """Reference: the accumulator fed analysis Datasets; exact equality of every variable
    (the job passes plain arrays of summary_arrays after its first run)."""
    from mooredsim.analysis.crossings import record_dt
    from mooredsim.analysis.records import record_from_run
    from mooredsim.analysis.skill import summary_arrays

    runs = [_run(s, scale=1.0 + 0.1 * s, broken_at=50.0 if s == 2 else None) for s in range(3)]
    acfg = store_analysis_cfg(ANALYSIS)
    a = ChunkAccumulator([7], [{"hour_id": "E1", "event": "E", "plan": "c"}], [0, 1, 2], ["L1", "L2", "L9"], ["F01"])
    b = ChunkAccumulator([7], [{"hour_id": "E1", "event": "E", "plan": "c"}], [0, 1, 2], ["L1", "L2", "L9"], ["F01"])
    for s, run in enumerate(runs):
        a.add(7, "E1", s, run, _summary(run))
        rec = record_from_run(run)
        b.add(7, "E1", s, run, _summary(run) if s == 0 else summary_arrays(rec.values, record_dt(rec), acfg))
    da, db = a.to_dataset(), b.to_dataset()
    assert set(da.data_vars) == set(db.data_vars) and "pdf" in db
    for v in da.data_vars:
        assert np.array_equal(da[v].values, db[v].values, equal_nan=True), v
    # maxima are those of the run, NaN for a line outside the plan
    assert da["line_tension_max"].values[0, 0, 1, 1] == np.float32(runs[1]["line_tension"].values[:, 1].max())
    assert np.isnan(da["line_tension_max"].values[..., 2]).all()
    assert bool(da["line_broken"].values[0, 0, 2, 0]) and not bool(da["line_broken"].values[0, 0, 1, 0])
    with pytest.raises(StoreError, match="Dataset"):
        ChunkAccumulator([7], [{"hour_id": "E1", "event": "E", "plan": "c"}], [0], ["L1", "L2"], ["F01"]).add(
            7, "E1", 0, runs[0], summary_arrays(record_from_run(runs[0]).values, DT, acfg))


def test_catalog_summary_takes_job_costs_from_the_store_attributes(tmp_path):
    """catalog.json's job figures come from the stores (catalog_job has no `benchmark:`):
    wall total/max from ``wall_s``, peak RSS from ``max_rss_mb`` (exact sums/maxima of
    the attributes written); a store without ``max_rss_mb`` gives None, not 0."""
    from mooredsim.catalog.store import catalog_summary

    paths = []
    for name, cfgs, attrs in (("c000", [1, 2], {"wall_s": 2.5, "max_rss_mb": 410.2}),
                              ("c001", [3], {"wall_s": 4.0, "max_rss_mb": 455.7})):
        acc = ChunkAccumulator(cfgs, HOURS, [11], ["L1"], ["F01"])
        for c in cfgs:
            for h in HOURS:
                acc.add(c, h["hour_id"], 11, _run(c, lines=("L1",)), None)
        paths.append(tmp_path / f"{name}.zarr")
        write_store(acc.to_dataset(attrs), paths[-1])
    s = catalog_summary(paths, protocol="paper")
    assert (s["n_jobs"], s["n_configs"], s["n_runs"]) == (2, 3, 6)
    assert s["job_wall_s_total"] == pytest.approx(6.5, abs=1e-9) and s["job_wall_s_max"] == pytest.approx(4.0)
    assert s["job_max_rss_mb_max"] == pytest.approx(455.7)
    bare = ChunkAccumulator([9], HOURS[:1], [11], ["L1"], ["F01"])
    bare.add(9, "E1", 11, _run(9, lines=("L1",)), None)
    write_store(bare.to_dataset({"wall_s": 1.0}), tmp_path / "c002.zarr")
    assert catalog_summary([tmp_path / "c002.zarr"], protocol="paper")["job_max_rss_mb_max"] is None


def _tree_bytes(root):
    from pathlib import Path

    root = Path(root)
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_write_store_writes_the_bytes_of_xarray_to_zarr_on_a_directory(tmp_path):
    """write_store encodes into a MemoryStore and writes its keys as files: the store
    must be byte for byte what ``Dataset.to_zarr`` writes to a directory (same file
    names, same bytes, consolidated metadata included), and read back identical."""
    path = _store(tmp_path, "c000", [3, 5])
    ds = open_store(path).load()
    for v in ds.variables.values():
        v.encoding = {}
    mine, ref = tmp_path / "mine.zarr", tmp_path / "ref.zarr"
    write_store(ds, mine)
    enc = {n: {"dtype": object} for n, v in ds.variables.items() if v.dtype.kind in "UT"}
    ds.to_zarr(ref, mode="w", consolidated=True, zarr_format=2, encoding=enc)
    got, want = _tree_bytes(mine), _tree_bytes(ref)
    assert sorted(got) == sorted(want) and ".zmetadata" in got and "pdf/.zarray" in got
    assert [k for k in want if got[k] != want[k]] == []
    assert open_store(mine).load().identical(ds)
    # atomic: rewriting over an existing store replaces it and leaves no temporary sibling
    write_store(ds.isel(config=[0]), mine)
    assert open_store(mine).sizes["config"] == 1
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []
