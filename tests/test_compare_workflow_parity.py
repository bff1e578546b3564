"""`mooredsim compare` gives the workflow's skill numbers on the same pair, whatever
the measured file's format, and refuses a time axis it cannot trust, naming the file.

The pair is built in a temporary folder with the library's own writers: a 1-h campaign
hour sampled at 10 Hz with instrument noise up to its Nyquist frequency (the IMU rate of
the synthetic campaign; the model runs at 5 Hz), written in both motion-file formats by
:func:`mooredsim.campaign.write.write_campaign`, and model runs laid out as the solver
writes them.  The workflow side is the skill stage's own entries:
:func:`mooredsim.catalog.skill.write_measured_summaries` on the campaign folder, a store
filled as a catalog job fills it (:class:`mooredsim.catalog.jobs.SensorChain`,
:func:`~mooredsim.catalog.jobs.summarise_run_arrays`, :class:`~mooredsim.catalog.store.
ChunkAccumulator`, :func:`~mooredsim.catalog.store.write_store`) and
:func:`mooredsim.catalog.skill.build_skill_tables`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from mooredsim.analysis import cli
from mooredsim.conventions import CHANNEL_NAMES, DOFS, HOUR_COLUMNS

REPO = Path(__file__).resolve().parents[1]
CONFIG = [str(REPO / "config" / "config.yaml")]
FS_MEAS = 10.0   # Hz, the measured file
DT_MODEL = 0.2   # s, the model runs
DURATION = 3600.0
STD = np.array([0.2, 0.3, 0.1, 0.01, 0.003, 0.004, 0.05, 0.05, 0.05])
NOISE = 0.05     # white instrument noise, fraction of each channel's std
HOUR = "H1"


def process(seed: int, dt: float, n: int) -> np.ndarray:
    """(9, n) Gaussian process (SI) with a 0.1 Hz wave peak and a 0.02 Hz slow peak."""
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, dt)
    S = np.exp(-0.5 * ((f - 0.1) / 0.01) ** 2) + 0.3 * np.exp(-0.5 * ((f - 0.02) / 0.004) ** 2)
    x = np.fft.irfft(np.sqrt(S) * (rng.standard_normal((9, f.size)) + 1j * rng.standard_normal((9, f.size))), n)
    return x / x.std(axis=1, keepdims=True) * STD[:, None]


def run_dataset(x: np.ndarray, dt: float = DT_MODEL) -> xr.Dataset:
    """A model run as the solver writes it (record="maxima": line / fender maxima)."""
    t = np.arange(x.shape[1]) * dt
    return xr.Dataset(
        {"motion": (("time", "dof"), x[:6].T, {"units": "m or rad"}),
         "acceleration_sensor": (("time", "axis"), x[6:].T, {"units": "m s-2"}),
         "line_tension_max": ("line", [1.0e5, 2.0e5]), "fender_reaction_max": ("fender", [3.0e5]),
         "line_broken_time": ("line", [np.nan, np.nan])},
        coords={"time": ("time", t, {"units": "s"}), "dof": list(DOFS), "axis": ["x", "y", "z"],
                "line": ["L1", "L2"], "fender": ["F1"]},
        attrs={"failed": 0, "dt_s": dt})  # as `mooredsim simulate` writes it


def forcing_row() -> pd.DataFrame:
    r = {c: np.nan for c in HOUR_COLUMNS}
    r.update(hour_id=HOUR, event="E", hour_index=0, start_time="2020-02-03T19:00:00", plan="c",
             hm0_1_m=0.27, tp_1_s=4.8, dm_1_deg=180.0, wind_speed_ms=4.0, wind_dir_deg=100.0, sea_level_m=1.8)
    return pd.DataFrame([r])


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """The campaign (netCDF and CSV), three model runs, and the workflow's skill table."""
    from mooredsim.analysis.skill import summary_dataset
    from mooredsim.campaign.format import make_record
    from mooredsim.campaign.write import write_campaign
    from mooredsim.catalog.jobs import SensorChain, store_analysis_cfg, summarise_run_arrays
    from mooredsim.catalog.skill import build_skill_tables, write_measured_summaries
    from mooredsim.catalog.store import ChunkAccumulator, write_store

    root = tmp_path_factory.mktemp("pair")
    settings = cli.compare_settings(CONFIG, base_dir=REPO)
    n = int(DURATION * FS_MEAS)
    truth = process(1, 1 / FS_MEAS, n)
    noisy = truth + NOISE * STD[:, None] * np.random.default_rng(2).standard_normal(truth.shape)
    rec = make_record(noisy, np.arange(n) / FS_MEAS)
    manifest = {"ship": {"name": "Volcán del Teide"}, "berth": {"name": "Berth 3", "port": "Las Palmas"},
                "sensor": {"position_ship_m": {"x": 10.0, "y": 0.0, "z": 18.0}, "sampling_rate_hz": FS_MEAS},
                "time_zone": "Atlantic/Canary", "provenance": "synthetic test campaign"}
    camps = {}
    for fmt in ("netcdf", "csv"):
        camps[fmt] = root / f"camp_{fmt}"
        write_campaign(camps[fmt], manifest, forcing_row(), {HOUR: rec}, fmt=fmt)
    runs = []
    for s in range(3):
        path = root / f"run{s}.nc"
        run_dataset(process(10 + s, DT_MODEL, int(DURATION / DT_MODEL) + 1)).to_netcdf(path)
        runs.append(path)
    # the workflow: measured summaries of the campaign, one store per number of seeds
    # (filled as run_chunk fills it), the skill tables
    meas_nc = root / "measured_summaries.nc"
    write_measured_summaries(camps["netcdf"], DT_MODEL, settings["analysis"], meas_nc,
                             max_gap_s=settings["max_gap_s"], min_duration_s=settings["min_duration_s"])
    acfg = store_analysis_cfg(settings["analysis"])
    skill = {}
    for n_seeds in (1, 3):
        acc = ChunkAccumulator([310], [{"hour_id": HOUR, "event": "E", "plan": "c"}], list(range(n_seeds)),
                               ["L1", "L2"], ["F1"])
        chain = SensorChain(settings["sensor"])
        for s in range(n_seeds):
            run = cli.read_run(runs[s])
            summary = summarise_run_arrays(run, acfg, chain=chain)
            if not acc.has_layout:
                summary = summary_dataset(summary, chain.record_dt(run), int(run.sizes["time"]), acfg)
            acc.add(310, HOUR, s, run, summary)
        store = root / f"store{n_seeds}.zarr"
        write_store(acc.to_dataset(), store)
        out = root / f"skill{n_seeds}"
        out.mkdir()
        build_skill_tables([store], meas_nc, settings["analysis"], out / "skill.nc", out / "skill.csv",
                           out / "noise.csv", n_noise=0)
        skill[n_seeds] = xr.load_dataset(out / "skill.nc").sel(config=310, hour=HOUR)
    return {"root": root, "camps": camps, "runs": runs, "skill": skill, "settings": settings}


def motion_file(pair, fmt: str) -> Path:
    return pair["camps"][fmt] / "motions" / f"{HOUR}.{'nc' if fmt == 'netcdf' else 'csv'}"


def compare(pair, measured, runs, out, *extra) -> int:
    return cli.main(["--measured", str(measured), "--model", *[str(r) for r in runs], "--out", str(out),
                     "--config", *CONFIG, "--base-dir", str(REPO), "--no-figures", *extra])


#: (workflow variable, compare variable)
METRICS = (("joint_bha", "bha_joint"), ("joint_nrmse", "nrmse_joint"), ("joint_corr", "corr_joint"),
           ("bha", "bha"), ("nrmse", "nrmse"), ("corr", "corr"))


def max_difference(workflow: xr.Dataset, scores: xr.Dataset) -> dict:
    out = {}
    for a, b in METRICS:
        x, y = np.atleast_1d(workflow[a].values), np.atleast_1d(scores[b].values)
        assert np.array_equal(np.isnan(x), np.isnan(y)), a
        ok = ~np.isnan(x)
        out[a] = float(np.max(np.abs(x[ok] - y[ok]))) if ok.any() else 0.0
    return out


# (measured format, number of runs, the stated rate given to compare or None)
PARITY_CASES = [("netcdf", 1, None), ("csv", 1, None), ("netcdf", 3, FS_MEAS), ("csv", 3, FS_MEAS)]


@pytest.mark.parametrize("fmt,n_runs,rate", PARITY_CASES)
def test_compare_equals_the_workflow_skill(pair, tmp_path, fmt, n_runs, rate):
    """compare of the 10-Hz motion file (netCDF or CSV) and 1 or 3 runs: every BHA (27 +
    joint), nRMSE and CORR (9 + joint) equal the workflow's skill table to 1e-9.  Fails
    when compare reads the file's time axis wrongly (netCDF read as 1 Hz: CORR 0.4),
    skips the resampling to the model step (zero crossings of the instrument noise),
    the sensor chain of the runs or the band cut, or scores other summaries."""
    extra = ["--sampling-rate-hz", str(rate)] if rate else []
    assert compare(pair, motion_file(pair, fmt), pair["runs"][:n_runs], tmp_path / "out", *extra) == 0
    scores = xr.load_dataset(tmp_path / "out" / "scores.nc")
    diff = max_difference(pair["skill"][n_runs], scores)
    assert max(diff.values()) < 1e-9, diff
    assert int(scores["n_seeds"]) == int(pair["skill"][n_runs]["n_seeds"]) == n_runs


def test_netcdf_and_csv_measurements_give_the_same_numbers(pair, tmp_path):
    """The same hour as netCDF and as CSV: the same scores (1e-9), the measured summary
    on the model step (dt 0.2 s, not the file's 0.1 s nor an assumed 1 s) with the same
    wave counts."""
    res = {fmt: cli.compare_pair(motion_file(pair, fmt), pair["runs"][:1], pair["settings"]) for fmt in ("netcdf", "csv")}
    a, b = res["netcdf"], res["csv"]
    for _, name in METRICS:
        np.testing.assert_allclose(a["scores"][name].values, b["scores"][name].values, rtol=0, atol=1e-9)
    for r in (a, b):
        assert r["measured_summary"].attrs["dt_s"] == pytest.approx(DT_MODEL, rel=1e-12)
        assert r["measured"].attrs["source_sampling_rate_hz"] == pytest.approx(FS_MEAS, rel=1e-9)
    np.testing.assert_array_equal(a["measured_summary"]["n_waves"].values, b["measured_summary"]["n_waves"].values)


def test_the_parity_test_can_fail(pair):
    """The pair discriminates: summarising the raw 10-Hz record (no resampling: the
    instrument noise adds zero crossings) or the runs without the sensor chain moves
    the scores far beyond 1e-9 — so the parity test would catch either omission."""
    from mooredsim.analysis.records import read_record, record_from_run
    from mooredsim.analysis.skill import stack_summaries, summarise
    from mooredsim.catalog.jobs import store_analysis_cfg
    from mooredsim.catalog.skill import measured_summary, score_pair

    s = pair["settings"]
    good = cli.compare_pair(motion_file(pair, "csv"), pair["runs"][:1], s)
    raw = measured_summary(read_record(motion_file(pair, "csv")), s["analysis"])
    heave = CHANNEL_NAMES.index("heave")
    assert raw["n_waves"].values[heave] > good["measured_summary"]["n_waves"].values[heave]
    no_resampling = score_pair(good["model_summaries"], raw, s["analysis"])
    assert abs(float(no_resampling["bha_joint"]) - float(pair["skill"][1]["joint_bha"])) > 1e-3
    run = record_from_run(xr.load_dataset(pair["runs"][0]))
    no_chain = score_pair(stack_summaries([summarise(run, store_analysis_cfg(s["analysis"]))], [0]),
                          good["measured_summary"], s["analysis"])
    assert abs(float(no_chain["nrmse"].sel(channel="heave")) - float(pair["skill"][1]["nrmse"].sel(channel="heave"))) > 1e-3


# ------------------------------------------------------------------ refused time axes
def _nc_without_time_s(src, dst):
    ds = xr.load_dataset(src)
    ds.drop_vars("time_s").to_netcdf(dst)  # samples only numbered: no time axis


def _nc_with_numbered_time(src, dst):
    ds = xr.load_dataset(src)
    ds.assign_coords(time=("time", np.arange(ds.sizes["time"], dtype=float), {"units": "s"})).to_netcdf(dst)


def _nc_time_in_ms(src, dst):
    ds = xr.load_dataset(src)
    ds["time_s"] = ds["time_s"] * 1000.0
    ds["time_s"].attrs["units"] = "ms"
    ds.to_netcdf(dst)


def _csv_edit(func):
    def edit(src, dst):
        df = pd.read_csv(src)
        func(df)
        df.to_csv(dst, index=False)
    return edit


def _drop_time(df):
    df.drop(columns=["time_s"], inplace=True)


def _rate_change(df):
    # from row 18000 on the stamps come every 0.25 s (4 Hz) instead of every 0.1 s
    k = np.arange(len(df))
    df["time_s"] = np.where(k < 18000, k * 0.1, 1800.0 + (k - 18000) * 0.25)


def _duplicate(df):
    df.loc[500, "time_s"] = df.loc[499, "time_s"]


def _as_model_run(src, dst):
    run_dataset(process(5, 1 / FS_MEAS, int(DURATION * FS_MEAS)), dt=1 / FS_MEAS).to_netcdf(dst)


# (case, source format, editor, extra arguments, words the message must hold)
MEASURED_REFUSALS = [
    ("netCDF without time_s", "netcdf", _nc_without_time_s, [], "'time_s' is missing"),
    ("netCDF time coordinate disagreeing with time_s", "netcdf", _nc_with_numbered_time, [], "two time axes"),
    ("netCDF time_s in ms", "netcdf", _nc_time_in_ms, [], "given in 'ms'"),
    ("CSV without time_s", "csv", _csv_edit(_drop_time), [], "'time_s' is missing"),
    ("non-uniform: a rate change", "csv", _csv_edit(_rate_change), [], "not on a uniform"),
    ("duplicated stamps", "csv", _csv_edit(_duplicate), [], "duplicated time stamps"),
    ("stated rate 1 Hz for a 10-Hz file", "netcdf", lambda a, b: b.write_bytes(a.read_bytes()),
     ["--sampling-rate-hz", "1"], "disagrees with the stated sampling_rate_hz = 1"),
    ("a model run given as the measurement", "netcdf", _as_model_run, [], "'time_s' is missing"),
]


@pytest.mark.parametrize("case,fmt,edit,extra,words", MEASURED_REFUSALS, ids=[c[0] for c in MEASURED_REFUSALS])
def test_a_measured_time_axis_that_cannot_be_trusted_is_refused_by_name(pair, tmp_path, capsys,
                                                                       case, fmt, edit, extra, words):
    """Exit status 1, no output written, a message naming the measured file and the fault."""
    src = motion_file(pair, fmt)
    bad = tmp_path / f"bad{src.suffix}"
    edit(src, bad)
    rc = compare(pair, bad, pair["runs"][:1], tmp_path / "out", *extra)
    err = capsys.readouterr().err
    assert rc == 1, err
    assert str(bad) in err and words in err, err
    assert not (tmp_path / "out" / "scores.csv").exists()


def _run_without_time(path):
    ds = xr.load_dataset(path)
    return ds.drop_vars("time")


def _run_stated_dt(path):
    ds = xr.load_dataset(path)
    ds.attrs["dt_s"] = 0.1
    return ds


def _run_non_uniform(path):
    ds = xr.load_dataset(path)
    t = ds["time"].values.copy()
    t[100:] += 0.05
    return ds.assign_coords(time=("time", t, {"units": "s"}))


# (case, run editor, words)
RUN_REFUSALS = [
    ("run without a time coordinate", _run_without_time, "no 'time' coordinate"),
    ("run whose dt_s disagrees with its time axis", _run_stated_dt, "disagrees with its attribute dt_s"),
    ("run with a non-uniform time axis", _run_non_uniform, "not uniform"),
]


@pytest.mark.parametrize("case,edit,words", RUN_REFUSALS, ids=[c[0] for c in RUN_REFUSALS])
def test_a_model_run_without_a_trustworthy_time_axis_is_refused_by_name(pair, tmp_path, capsys, case, edit, words):
    bad = tmp_path / "bad_run.nc"
    edit(pair["runs"][0]).to_netcdf(bad)
    rc = compare(pair, motion_file(pair, "netcdf"), [bad], tmp_path / "out")
    err = capsys.readouterr().err
    assert rc == 1 and str(bad) in err and words in err, err


def test_runs_with_different_steps_are_refused(pair, tmp_path, capsys):
    other = tmp_path / "run_dt01.nc"
    run_dataset(process(7, 0.1, 36001), dt=0.1).to_netcdf(other)
    rc = compare(pair, motion_file(pair, "netcdf"), [pair["runs"][0], other], tmp_path / "out")
    err = capsys.readouterr().err
    assert rc == 1 and "different time steps" in err and str(other) in err, err


def test_read_record_takes_the_time_axis_of_a_campaign_netcdf(pair, tmp_path):
    """read_record of the campaign's netCDF motion file: the 0.1-s step of its time_s
    (not the sample numbers of the bare dimension); a file without any time axis is
    refused naming it."""
    from mooredsim.analysis.records import read_record

    rec = read_record(motion_file(pair, "netcdf"))
    np.testing.assert_allclose(np.diff(rec["time"].values), 1 / FS_MEAS, rtol=1e-9)
    bad = tmp_path / "no_time.nc"
    _nc_without_time_s(motion_file(pair, "netcdf"), bad)
    with pytest.raises(ValueError, match="no_time.nc: no time axis"):
        read_record(bad)
