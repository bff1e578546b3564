"""Tests of ``mooredsim compare`` (mooredsim.analysis.cli), the record adapters and the figures."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from mooredsim.analysis import cli, records, skill
from mooredsim.conventions import CHANNEL_FILE_COLUMNS, CHANNEL_NAMES, DOFS

DT = 0.2
STD = np.array([0.2, 0.3, 0.1, 0.01, 0.003, 0.004, 0.05, 0.05, 0.05])


def process(seed: int, n: int) -> np.ndarray:
    """(9, n) Gaussian process with a 0.1 Hz wave peak and a 0.02 Hz slow peak (SI)."""
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, DT)
    S = np.exp(-0.5 * ((f - 0.1) / 0.01) ** 2) + 0.3 * np.exp(-0.5 * ((f - 0.02) / 0.004) ** 2)
    x = np.fft.irfft(np.sqrt(S) * (rng.standard_normal((9, f.size)) + 1j * rng.standard_normal((9, f.size))), n)
    return x / x.std(axis=1, keepdims=True) * STD[:, None]


def run_dataset(x: np.ndarray) -> xr.Dataset:
    """A model run as the solver writes it: motion (time, dof), acceleration_sensor (time, axis)."""
    t = np.arange(x.shape[1]) * DT
    return xr.Dataset(
        {"motion": (("time", "dof"), x[:6].T, {"units": "m or rad"}),
         "acceleration_sensor": (("time", "axis"), x[6:].T, {"units": "m s-2"})},
        coords={"time": ("time", t, {"units": "s"}), "dof": list(DOFS), "axis": ["x", "y", "z"]})


def measured_csv(x: np.ndarray, path) -> None:
    """The measured table: time_s and the file columns (rotations in degrees)."""
    df = pd.DataFrame({"time_s": np.arange(x.shape[1]) * DT})
    for c, col in CHANNEL_FILE_COLUMNS.items():
        k = 180 / np.pi if col.endswith("_deg") else 1.0
        df[col] = x[CHANNEL_NAMES.index(c)] * k
    df.to_csv(path, index=False)


def measured_nc(x: np.ndarray, path) -> None:
    """The measured motion file in the campaign's netCDF layout (time_s over dim time)."""
    from mooredsim.campaign.format import FILE_UNITS, make_record, record_to_file_table

    table = record_to_file_table(make_record(x, np.arange(x.shape[1]) * DT))
    xr.Dataset({c: ("time", table[c].to_numpy(), {"units": FILE_UNITS[c]}) for c in table.columns if c != "time_s"},
               coords={"time_s": ("time", table["time_s"].to_numpy(), {"units": "s"})}).to_netcdf(path)


def sensed(x: np.ndarray) -> np.ndarray:
    """The record of a run as compare sees it: through the default sensor chain
    (heave high-pass, displacements about their mean)."""
    from mooredsim.analysis.cli import compare_settings
    from mooredsim.campaign.chain import model_record

    return model_record(run_dataset(x), compare_settings()["sensor"]).values


def test_record_from_run_keeps_values_and_orders_channels():
    """record_from_run copies motion (dof order Surge…Yaw, even if stored shuffled) and the
    sensor accelerations unchanged into channels surge…acc_z (exact)."""
    x = process(1, 6000)
    ds = run_dataset(x).isel(dof=[3, 0, 5, 1, 4, 2])
    rec = records.record_from_run(ds)
    assert rec.dims == ("channel", "time") and tuple(rec.channel.values) == CHANNEL_NAMES
    np.testing.assert_array_equal(rec.values, x)
    with pytest.raises(KeyError, match="acceleration_sensor"):
        records.record_from_run(ds.drop_vars("acceleration_sensor"))


def test_measured_csv_degrees_are_converted_to_radians(tmp_path):
    """read_record of the CSV gives the SI record back (deg → rad once) to 1e-12 relative."""
    x = process(2, 6000)
    measured_csv(x, tmp_path / "m.csv")
    rec = records.read_record(tmp_path / "m.csv")
    np.testing.assert_allclose(rec.values, x, rtol=1e-12, atol=1e-15)
    bad = pd.read_csv(tmp_path / "m.csv").drop(columns=["pitch_deg"])
    bad.to_csv(tmp_path / "bad.csv", index=False)
    with pytest.raises(KeyError, match="pitch_deg"):
        records.read_record(tmp_path / "bad.csv")


def test_compare_of_a_run_with_itself_scores_perfectly(tmp_path):
    """`mooredsim compare` with the measured CSV made from the model run itself, as the
    sensor chain reports it: every BHA 1, CORR 1, nRMSE 0 in scores.csv, to the store's
    float32 precision (a wrong degree conversion would break the rotation PDFs and
    spectra)."""
    x = process(3, 18000)
    run_dataset(x).to_netcdf(tmp_path / "run0.nc")
    measured_csv(sensed(x), tmp_path / "meas.csv")
    rc = cli.main(["--measured", str(tmp_path / "meas.csv"), "--model", str(tmp_path / "run0.nc"),
                   "--out", str(tmp_path / "out"), "--no-figures"])
    assert rc == 0
    assert not (tmp_path / "out" / "spectra.png").exists()
    table = pd.read_csv(tmp_path / "out" / "scores.csv")
    bha = table[table.metric == "bha"].value.to_numpy()
    assert bha.size == 27
    np.testing.assert_allclose(bha, 1.0, rtol=1e-6)
    np.testing.assert_allclose(table[table.metric == "corr"].value, 1.0, rtol=1e-6)
    np.testing.assert_allclose(table[table.metric == "nrmse"].value, 0.0, atol=1e-5)


def test_compare_writes_scores_noise_floor_and_figures(tmp_path):
    """Three 2-h runs against a 1-h measurement: scores.nc holds each metric with its
    noise floor (finite std from 3 seeds × 2 pieces = 6 comparisons), scores.csv the same
    numbers, and the four PNG figures are written."""
    for s in range(3):
        run_dataset(process(10 + s, 36000)).to_netcdf(tmp_path / f"run{s}.nc")
    measured_nc(process(20, 18000), tmp_path / "meas.nc")
    out = tmp_path / "out"
    rc = cli.main(["--measured", str(tmp_path / "meas.nc"), "--model",
                   *[str(tmp_path / f"run{s}.nc") for s in range(3)], "--out", str(out), "--label", "test hour"])
    assert rc == 0
    sc = xr.load_dataset(out / "scores.nc")
    for name in skill.SCORE_VARIABLES:
        assert name in sc and f"{name}_noise_mean" in sc and f"{name}_noise_std" in sc
    assert np.isfinite(float(sc["bha_joint_noise_std"])) and float(sc["bha_joint_noise_std"]) > 0
    table = pd.read_csv(out / "scores.csv")
    joint = table[(table.metric == "bha_joint")].iloc[0]
    assert joint.value == pytest.approx(float(sc["bha_joint"]), rel=1e-12)
    assert joint.noise_mean == pytest.approx(float(sc["bha_joint_noise_mean"]), rel=1e-12)
    for png in ("spectra.png", "pdfs.png", "joint_measured.png", "joint_model.png"):
        data = (out / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, png


def test_compare_reports_a_missing_measured_file(tmp_path, capsys):
    """A missing measured file: exit status 1 and a message naming it, no traceback."""
    rc = cli.main(["--measured", str(tmp_path / "nope.csv"), "--model", str(tmp_path / "r.nc"),
                   "--out", str(tmp_path / "o")])
    assert rc == 1 and "nope.csv" in capsys.readouterr().err


def test_compare_manifest_aggregates_hours(tmp_path):
    """--manifest with two hours × two runs: scores_by_hour.csv holds both hours' tables and
    scores_summary.csv the mean over hours of each joint metric equal to the mean of the
    per-hour values (1e-12); a manifest naming two measured files for one hour is refused."""
    rows = []
    for h in ("h1", "h2"):
        measured_nc(process({"h1": 51, "h2": 52}[h], 18000), tmp_path / f"{h}_meas.nc")
        for s in range(2):
            run_dataset(process(100 + 10 * s + len(rows), 18000)).to_netcdf(tmp_path / f"{h}_run{s}.nc")
            rows.append({"hour_id": h, "measured": f"{h}_meas.nc", "model": f"{h}_run{s}.nc"})
    pd.DataFrame(rows).to_csv(tmp_path / "hours.csv", index=False)
    assert cli.main(["--manifest", str(tmp_path / "hours.csv"), "--out", str(tmp_path / "out"), "--no-figures"]) == 0
    by_hour = pd.read_csv(tmp_path / "out" / "scores_by_hour.csv")
    summary = pd.read_csv(tmp_path / "out" / "scores_summary.csv").set_index("metric")
    assert set(by_hour.hour_id) == {"h1", "h2"}
    joint = by_hour[by_hour.metric == "bha_joint"].value
    assert summary.loc["bha_joint", "mean"] == pytest.approx(joint.mean(), rel=1e-12)
    assert summary.loc["bha_joint", "n_hours"] == 2
    bad = pd.DataFrame(rows)
    bad.loc[0, "measured"] = "h2_meas.nc"
    bad.to_csv(tmp_path / "bad.csv", index=False)
    with pytest.raises(cli.CompareError, match="hour 'h1' names 2 measured files"):
        cli.read_manifest(tmp_path / "bad.csv")
