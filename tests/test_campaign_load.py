"""Campaign loader and checker: every validation problem names its file, row or column;
gaps are interpolated or split at the limit; resampling; write → load round trip; CLI."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from mooredsim.campaign.check import check_campaign
from mooredsim.campaign.cli import main as cli_main
from mooredsim.campaign.format import CampaignError, make_record
from mooredsim.campaign.load import load_campaign
from mooredsim.campaign.write import write_campaign
from mooredsim.conventions import HOUR_COLUMNS

DT = 0.2
# (amplitude in SI, period s) per channel: slow horizontal motions, wave-frequency rest
_SIGNALS = [(0.2, 60.0), (0.3, 80.0), (0.1, 8.0), (0.01, 9.0), (0.003, 7.0), (0.005, 70.0),
            (0.05, 8.0), (0.06, 9.0), (0.04, 7.0)]
MANIFEST = {
    "ship": {"name": "Volcán del Teide"},
    "berth": {"name": "Berth 3", "port": "Las Palmas"},
    "sensor": {"position_ship_m": {"x": 10.0, "y": 0.0, "z": 18.0}},
    "time_zone": "Atlantic/Canary",
    "provenance": "synthetic test campaign",
}


def _record(fs=5.0, duration=400.0):
    t = np.arange(0.0, duration, 1 / fs)
    data = np.vstack([a * np.sin(2 * np.pi * t / p + i) for i, (a, p) in enumerate(_SIGNALS)])
    return make_record(data, t)


def _forcing(hours):
    rows = []
    for i, h in enumerate(hours):
        r = {c: np.nan for c in HOUR_COLUMNS}
        r.update(hour_id=h, event="A", hour_index=i, start_time=f"2020-02-03T{19 + i}:00:00", plan="a",
                 hm0_1_m=0.27, tp_1_s=4.8, dm_1_deg=180.0, spread_1_deg=20.0, gamma_1=3.3, shape_1="jonswap",
                 wind_speed_ms=4.0, wind_dir_deg=100.0, sea_level_m=1.8)
        rows.append(r)
    return pd.DataFrame(rows)


@pytest.fixture
def campaign(tmp_path):
    """A clean two-hour CSV campaign at 5 Hz, 400 s per hour."""
    folder = tmp_path / "camp"
    write_campaign(folder, MANIFEST, _forcing(["A1", "A2"]), {"A1": _record(), "A2": _record()})
    return folder


def _load(folder, **kw):
    kw.setdefault("min_duration_s", 300.0)
    return load_campaign(folder, DT, **kw)


def _check(folder, **kw):
    kw.setdefault("min_duration_s", 300.0)
    return check_campaign(folder, DT, **kw)


def _find(problems, severity, file, column=None, text=""):
    hits = [p for p in problems if p.severity == severity and p.file == file
            and (column is None or p.column == column) and text in p.message]
    assert hits, f"no {severity} for {file}/{column} containing {text!r} in:\n" + "\n".join(map(str, problems))
    return hits[0]


def _edit_csv(path, func):
    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    df = func(df)
    df.to_csv(path, index=False)


# ------------------------------------------------------------------ round trip and clean data
@pytest.mark.parametrize("fmt", ["csv", "netcdf"])
def test_write_then_load_round_trip(tmp_path, fmt):
    """write_campaign → load_campaign gives back every record within 1e-12 (SI, rad), the
    forcing values, the manifest, and no problem at all."""
    recs = {"A1": _record(), "A2": _record(duration=350.0)}
    forcing = _forcing(["A1", "A2"])
    write_campaign(tmp_path / "c", MANIFEST, forcing, recs, fmt=fmt)
    camp = _load(tmp_path / "c")
    assert camp.problems == []
    for h, rec in recs.items():
        got = camp.records[h]
        assert got.dims == ("channel", "time")
        np.testing.assert_allclose(got.values, rec.values, atol=1e-12, rtol=0)
        np.testing.assert_allclose(got["time"].values, rec["time"].values, atol=1e-12)
        assert len(camp.segments[h]) == 1
    np.testing.assert_allclose(camp.forcing["hm0_1_m"], forcing["hm0_1_m"])
    assert list(camp.forcing["hour_id"]) == ["A1", "A2"]
    assert camp.forcing["start_time"][1] == pd.Timestamp("2020-02-03T20:00:00", tz="Atlantic/Canary")
    assert camp.manifest["provenance"] == MANIFEST["provenance"]
    # a second write of what was loaded reads back identically (timestamps written ISO 8601)
    write_campaign(tmp_path / "d", camp.manifest, camp.forcing, camp.records, fmt=fmt)
    again = _load(tmp_path / "d")
    assert (again.forcing["start_time"] == camp.forcing["start_time"]).all()
    np.testing.assert_allclose(again.records["A2"].values, camp.records["A2"].values, atol=1e-12)


def test_config_hours_table_follows_the_forcing_format(tmp_path, repo_root):
    """config/hours.csv (the study's hourly forcing) fits the campaign forcing schema: a
    campaign written from its first two rows loads with no problem."""
    hours = pd.read_csv(repo_root / "config" / "hours.csv").head(2)
    ids = list(hours["hour_id"].astype(str))
    write_campaign(tmp_path / "c", MANIFEST, hours, {h: _record() for h in ids})
    assert _check(tmp_path / "c") == []


def test_100hz_imu_record_resampled_to_model_step(tmp_path):
    """A 100 Hz file is resampled to 0.2 s: a 0.1 Hz heave sine survives within 1e-4 m,
    a 2 Hz component added to acc_z is removed (residual < 1e-3 of 0.05 m s-2 amplitude
    in the interior)."""
    fs = 100.0
    t = np.arange(0.0, 120.0, 1 / fs)
    rec = _record(fs=fs, duration=120.0)
    rec.loc["heave"] = 0.1 * np.sin(2 * np.pi * 0.1 * t)
    rec.loc["acc_z"] = 0.05 * np.sin(2 * np.pi * 2.0 * t)
    write_campaign(tmp_path / "c", MANIFEST, _forcing(["A1"]), {"A1": rec})
    camp = _load(tmp_path / "c", min_duration_s=60.0)
    out = camp.records["A1"]
    tt = out["time"].values
    assert np.allclose(np.diff(tt), DT) and out.attrs["source_sampling_rate_hz"] == 100.0
    inner = (tt > 10) & (tt < 110)
    np.testing.assert_allclose(out.sel(channel="heave").values[inner], 0.1 * np.sin(2 * np.pi * 0.1 * tt[inner]), atol=1e-4)
    assert np.abs(out.sel(channel="acc_z").values[inner]).max() < 0.05e-3


# ------------------------------------------------------------------ channels and units
def test_misnamed_channel_reported_with_the_close_name(campaign):
    """A column 'rol_deg' instead of 'roll_deg': error naming the file and 'roll_deg' and
    suggesting 'rol_deg'; note on 'rol_deg' suggesting 'roll_deg'."""
    _edit_csv(campaign / "motions/A1.csv", lambda d: d.rename(columns={"roll_deg": "rol_deg"}))
    probs = _check(campaign)
    _find(probs, "error", "motions/A1.csv", "roll_deg", "did you mean 'rol_deg'")
    _find(probs, "note", "motions/A1.csv", "rol_deg", "did you mean 'roll_deg'")
    with pytest.raises(CampaignError, match="roll_deg"):
        _load(campaign)


def test_manifest_unit_mismatch_rad_in_deg_column(campaign):
    """roll_deg declared in 'rad' in the manifest: error on that channels entry."""
    man = yaml.safe_load((campaign / "manifest.yaml").read_text())
    i = [c["column"] for c in man["channels"]].index("roll_deg")
    man["channels"][i]["units"] = "rad"
    (campaign / "manifest.yaml").write_text(yaml.safe_dump(man))
    p = _find(_check(campaign), "error", "manifest.yaml", f"channels[{i}]", "'rad'")
    assert "deg" in p.message


def test_netcdf_units_attribute_mismatch(tmp_path):
    """A netCDF variable pitch_deg with units 'rad': error naming the file and variable."""
    write_campaign(tmp_path / "c", MANIFEST, _forcing(["A1"]), {"A1": _record()}, fmt="netcdf")
    path = tmp_path / "c/motions/A1.nc"
    ds = xr.load_dataset(path, decode_times=False, decode_timedelta=False)
    ds["pitch_deg"].attrs["units"] = "rad"
    ds.to_netcdf(path)
    _find(_check(tmp_path / "c"), "error", "motions/A1.nc", "pitch_deg", "'rad'")


def test_implausible_yaw_heading_refused(campaign):
    """A yaw given as a heading (≈ 180°) is an error in that column."""
    _edit_csv(campaign / "motions/A2.csv", lambda d: d.assign(yaw_deg=(d["yaw_deg"].astype(float) + 180).astype(str)))
    p = _find(_check(campaign), "error", "motions/A2.csv", "yaw_deg", "heading")
    assert p.check == "yaw_heading"


# ------------------------------------------------------------------ gaps
def _blank(path, column, rows):
    def f(d):
        d.loc[rows, column] = ""
        return d
    _edit_csv(path, f)


def test_short_gap_interpolated_linearly(campaign):
    """A 1.0-s gap (5 samples) in heave with max_gap_s = 2: warning naming file, row and
    column with position and length; the values are the linear interpolation between the
    neighbours (exact to 1e-12, the file is already at the model step)."""
    rows = list(range(100, 105))
    _blank(campaign / "motions/A1.csv", "heave_m", rows)
    camp = _load(campaign, max_gap_s=2.0)
    p = _find(camp.problems, "note", "motions/A1.csv", "heave_m", "interpolated")
    assert p.row == 101 and "1 s" in p.message and "t = 20 s" in p.message
    h = _record().sel(channel="heave").values
    got = camp.records["A1"].sel(channel="heave").values
    expected = np.interp(np.arange(100, 105), [99, 105], [h[99], h[105]])
    np.testing.assert_allclose(got[100:105], expected, atol=1e-12)
    assert len(camp.segments["A1"]) == 1


def test_gap_at_the_limit_interpolated_one_sample_more_split(campaign):
    """max_gap_s = 2 s at 5 Hz: a 10-sample (2.0 s) gap is interpolated; an 11-sample
    (2.2 s) gap splits the record into two segments, the gap kept as NaN with segment −1."""
    _blank(campaign / "motions/A1.csv", "sway_m", list(range(500, 510)))
    _blank(campaign / "motions/A2.csv", "sway_m", list(range(500, 511)))
    camp = _load(campaign, max_gap_s=2.0)
    _find(camp.problems, "note", "motions/A1.csv", "sway_m", "interpolated")
    _find(camp.problems, "note", "motions/A2.csv", "sway_m", "split")
    assert len(camp.segments["A1"]) == 1
    a2 = camp.records["A2"]
    assert len(camp.segments["A2"]) == 2
    assert np.isnan(a2.values[:, 500:511]).all() and (a2["segment"].values[500:511] == -1).all()
    assert np.isfinite(a2.values[:, :500]).all() and np.isfinite(a2.values[:, 511:]).all()
    seg_a, seg_b = camp.segments["A2"]
    assert seg_a["time"].values[-1] == pytest.approx(99.8) and seg_b["time"].values[0] == pytest.approx(102.2)


def test_missing_time_stamps_are_a_gap(campaign):
    """Rows removed from the file (a time jump of 1 s) are reported on time_s and filled
    like a NaN gap."""
    _edit_csv(campaign / "motions/A1.csv", lambda d: d.drop(index=range(200, 205)).reset_index(drop=True))
    camp = _load(campaign)
    p = _find(camp.problems, "note", "motions/A1.csv", "time_s", "missing")
    assert p.row == 201 and "t = 40 s" in p.message and "interpolated" in p.message
    assert [q.column for q in camp.problems] == ["time_s"]  # reported once, not per channel
    assert camp.records["A1"].sizes["time"] == 2000
    assert np.isfinite(camp.records["A1"].values).all()


def test_record_shorter_than_minimum_is_an_error(campaign):
    """400 s of data with min_duration_s = 3000 s: error naming the file and the limit."""
    p = _find(_check(campaign, min_duration_s=3000.0), "error", "motions/A1.csv", None, "min_duration_s")
    assert "400 s" in p.message


# ------------------------------------------------------------------ time stamps
def test_non_monotonic_time_stamps(campaign):
    """Two swapped rows: error on time_s naming the row where time goes back."""
    def swap(d):
        d.iloc[[50, 51]] = d.iloc[[51, 50]].to_numpy()
        return d
    _edit_csv(campaign / "motions/A1.csv", swap)
    p = _find(_check(campaign), "error", "motions/A1.csv", "time_s", "backwards")
    assert p.row == 52


def test_duplicated_time_stamps(campaign):
    """A duplicated time stamp: error on time_s naming the duplicate's row."""
    def dup(d):
        d.loc[80, "time_s"] = d.loc[79, "time_s"]
        return d
    _edit_csv(campaign / "motions/A2.csv", dup)
    p = _find(_check(campaign), "error", "motions/A2.csv", "time_s", "duplicated")
    assert p.row == 81


def test_sampling_rate_disagreeing_with_manifest(campaign):
    """Manifest says 10 Hz, the file is at 5 Hz: error on time_s of each file."""
    man = yaml.safe_load((campaign / "manifest.yaml").read_text())
    man["sensor"]["sampling_rate_hz"] = 10.0
    (campaign / "manifest.yaml").write_text(yaml.safe_dump(man))
    _find(_check(campaign), "error", "motions/A1.csv", "time_s", "sampling_rate_hz")


def test_non_numeric_cell(campaign):
    """A text cell in acc_x_ms2: error naming row and column."""
    def bad(d):
        d.loc[9, "acc_x_ms2"] = "n/a?"
        return d
    _edit_csv(campaign / "motions/A1.csv", bad)
    p = _find(_check(campaign), "error", "motions/A1.csv", "acc_x_ms2", "not a number")
    assert p.row == 10


# ------------------------------------------------------------------ forcing table and files
def test_forcing_row_without_motion_file_and_file_without_row(campaign):
    """Empty motion_file cell → error on forcing.csv row 2; the now unreferenced file →
    error 'without a forcing row'; a referenced file that does not exist → error."""
    def f(d):
        d.loc[1, "motion_file"] = ""
        d.loc[0, "motion_file"] = "motions/A1_missing.csv"
        return d
    _edit_csv(campaign / "forcing.csv", f)
    probs = _check(campaign)
    p = _find(probs, "error", "forcing.csv", "motion_file", "no motion file")
    assert p.row == 2
    q = _find(probs, "error", "forcing.csv", "motion_file", "does not exist")
    assert q.row == 1 and "did you mean 'motions/A1.csv'" in q.message
    _find(probs, "error", "motions/A2.csv", None, "without a forcing row")


def test_forcing_cells_validated(campaign):
    """Forcing table: a direction of 400° (above 360), a text wave height, a missing tp
    for a present partition, and a misnamed column are each reported with row/column."""
    def f(d):
        d.loc[0, "dm_1_deg"] = "400"
        d.loc[1, "hm0_1_m"] = "high"
        d.loc[0, "tp_1_s"] = ""
        return d.rename(columns={"wind_speed_ms": "wind_speed"})
    _edit_csv(campaign / "forcing.csv", f)
    probs = _check(campaign)
    assert _find(probs, "error", "forcing.csv", "dm_1_deg", "maximum").row == 1
    assert _find(probs, "error", "forcing.csv", "hm0_1_m", "not a number").row == 2
    assert _find(probs, "error", "forcing.csv", "tp_1_s", "partition 1").row == 1
    _find(probs, "error", "forcing.csv", "wind_speed_ms", "did you mean 'wind_speed'")


def test_duplicate_hour_id(campaign):
    """Two rows with the same hour_id: error on hour_id naming both rows."""
    def f(d):
        d.loc[1, "hour_id"] = "A1"
        return d
    _edit_csv(campaign / "forcing.csv", f)
    p = _find(_check(campaign), "error", "forcing.csv", "hour_id", "unique")
    assert "1, 2" in p.message


def test_manifest_schema_problems(campaign):
    """Manifest: a misspelt key ('sensr', so 'sensor' is missing) and an unknown time zone
    are errors naming the key, the misspelling with a suggestion."""
    man = yaml.safe_load((campaign / "manifest.yaml").read_text())
    man["sensr"] = man.pop("sensor")
    man["time_zone"] = "Canary/Nowhere"
    (campaign / "manifest.yaml").write_text(yaml.safe_dump(man))
    probs = _check(campaign)
    _find(probs, "error", "manifest.yaml", None, "'sensr'")
    assert any("did you mean 'sensor'" in p.message for p in probs)
    _find(probs, "error", "manifest.yaml", "time_zone", "Canary/Nowhere")


def test_missing_manifest_and_forcing(tmp_path):
    """An empty folder: errors for the missing manifest.yaml and forcing.csv."""
    probs = _check(tmp_path)
    _find(probs, "error", "manifest.yaml", None, "missing")
    _find(probs, "error", "forcing.csv", None, "missing")


# ------------------------------------------------------------------ raising and the CLI
def test_load_raises_listing_every_error(campaign):
    """Errors in two files: CampaignError's message lists both; warnings not raised."""
    _edit_csv(campaign / "motions/A1.csv", lambda d: d.drop(columns=["acc_y_ms2"]))
    _blank(campaign / "motions/A2.csv", "heave_m", [3])
    with pytest.raises(CampaignError) as err:
        _load(campaign)
    msg = str(err.value)
    assert "motions/A1.csv, column acc_y_ms2" in msg and "1 error(s)" in msg
    assert "heave_m" not in msg  # the interpolated gap is a note, not an error
    assert any(p.severity == "note" and p.column == "heave_m" for p in err.value.problems)


def test_cli_prints_problems_and_exit_status(campaign, capsys):
    """`mooredsim check-campaign`: exit 0 on a clean folder, 1 with errors, every problem
    printed on its own line."""
    assert cli_main([str(campaign), "--min-duration-s", "300"]) == 0
    assert "0 error(s)" in capsys.readouterr().out
    (campaign / "motions/extra.csv").write_text("time_s\n0\n")
    assert cli_main([str(campaign), "--min-duration-s", "300"]) == 1
    out = capsys.readouterr().out
    assert "error: motions/extra.csv: motion file without a forcing row" in out


def test_dispatcher_knows_check_campaign(campaign, capsys):
    """The top-level `mooredsim check-campaign` dispatches to this module."""
    from mooredsim.cli import main
    assert main(["check-campaign", str(campaign), "--min-duration-s", "300"]) == 0
    assert "0 error(s)" in capsys.readouterr().out


@pytest.mark.parametrize("fmt", ["csv", "netcdf"])
def test_round_trip_keeps_a_split_record(tmp_path, campaign, fmt):
    """A record split by a 4-s gap, written back and loaded again, keeps the same NaN
    samples, the same two segments and the same values (1e-12)."""
    _blank(campaign / "motions/A1.csv", "roll_deg", list(range(300, 320)))
    first = _load(campaign)
    write_campaign(tmp_path / "w", first.manifest, first.forcing, first.records, fmt=fmt)
    again = _load(tmp_path / "w")
    a, b = first.records["A1"], again.records["A1"]
    np.testing.assert_array_equal(np.isnan(a.values), np.isnan(b.values))
    np.testing.assert_allclose(a.values, b.values, atol=1e-12, equal_nan=True)
    assert len(again.segments["A1"]) == 2
    _find(again.problems, "note", f"motions/A1.{'csv' if fmt == 'csv' else 'nc'}", "roll_deg", "split")


def test_jittered_time_stamps_snapped_with_warning(campaign):
    """A stamp 0.03 s off the 5-Hz grid (15 % of a sample): warning on time_s naming the
    row; the sample is kept at its grid position (values unchanged to 1e-12)."""
    def jitter(d):
        d.loc[40, "time_s"] = str(float(d.loc[40, "time_s"]) + 0.03)
        return d
    _edit_csv(campaign / "motions/A1.csv", jitter)
    camp = _load(campaign)
    assert _find(camp.problems, "warning", "motions/A1.csv", "time_s", "deviate").row == 41
    np.testing.assert_allclose(camp.records["A1"].values, _record().values, atol=1e-12)


def test_missing_time_column(campaign):
    """A motion file without time_s: error naming the column; no record for that hour."""
    _edit_csv(campaign / "motions/A2.csv", lambda d: d.drop(columns=["time_s"]))
    camp_problems = _check(campaign)
    _find(camp_problems, "error", "motions/A2.csv", "time_s", "missing")
