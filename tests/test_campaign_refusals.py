"""Broken measurement campaigns, one table of cases: each is refused by name (an error, or a
warning that makes ``mooredsim check-campaign`` exit 1 until accepted), or accepted with a
stated reason (a declaration in the manifest, an ``accept`` entry, a note naming the
configured processing) — never a traceback, never a silent acceptance.

Every case starts from one small valid campaign (two hours, 5 Hz, 400 s, CSV) built in
tmp_path and breaks one thing.  The table states for each case the expected finding
(severity, file, row, column, check and a word of the message) and the exit status of
``check-campaign`` without and with ``--accept-warnings``.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd
import pytest
import yaml

from mooredsim.campaign.check import blocking_problems, check_campaign
from mooredsim.campaign.cli import main as cli_main
from mooredsim.campaign.format import CampaignError, make_record
from mooredsim.campaign.load import load_campaign
from mooredsim.campaign.plausibility import G_STANDARD, YAW_MAX_DEG
from mooredsim.campaign.write import write_campaign
from mooredsim.conventions import HOUR_COLUMNS

DT = 0.2
FS = 5.0
DURATION = 400.0
MIN_DUR = 300.0
LPP = 140.0
START = ["2020-02-04T17:00:00", "2020-02-04T18:00:00"]
EPOCH = [1580835600, 1580839200]  # START as Unix time (UTC)
HEEL_LEAK = G_STANDARD * np.sin(np.radians(2.0))  # acc_y of an uncompensated IMU at a 2° heel
# (amplitude in SI, period s) per channel: slow horizontal motions, wave-frequency rest
_SIGNALS = [(0.2, 60.0), (0.3, 80.0), (0.1, 8.0), (0.01, 9.0), (0.003, 7.0), (0.005, 70.0),
            (0.05, 8.0), (0.06, 9.0), (0.04, 7.0)]
MANIFEST = {
    "ship": {"name": "Volcán del Teide", "lpp_m": LPP},
    "berth": {"name": "Berth 3", "port": "Las Palmas"},
    "sensor": {"position_ship_m": {"x": 10.0, "y": 0.0, "z": 18.0}, "gravity_compensated": True},
    "time_zone": "UTC",
    "provenance": "synthetic test campaign",
}


def _record(seed):
    t = np.arange(0.0, DURATION, 1 / FS)
    rng = np.random.default_rng(seed)
    data = np.vstack([a * np.sin(2 * np.pi * t / p + i) + 1e-3 * a * rng.standard_normal(t.size)
                      for i, (a, p) in enumerate(_SIGNALS)])
    return make_record(data, t)


def _forcing():
    rows = []
    for i, h in enumerate(["A1", "A2"]):
        r = {c: np.nan for c in HOUR_COLUMNS}
        r.update(hour_id=h, event="A", hour_index=i, start_time=START[i], plan="a",
                 hm0_1_m=0.27, tp_1_s=4.8, dm_1_deg=180.0, spread_1_deg=20.0, gamma_1=3.3, shape_1="jonswap",
                 wind_speed_ms=4.0, wind_dir_deg=100.0, sea_level_m=1.8)
        rows.append(r)
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def valid_campaign(tmp_path_factory):
    folder = tmp_path_factory.mktemp("valid") / "camp"
    write_campaign(folder, MANIFEST, _forcing(), {"A1": _record(1), "A2": _record(2)})
    return folder


# ------------------------------------------------------------------ editing helpers
def _motion(folder, name="A1"):
    return pd.read_csv(folder / f"motions/{name}.csv")


def _put_motion(folder, df, name="A1"):
    df.to_csv(folder / f"motions/{name}.csv", index=False)


def _col(column, func, name="A1"):
    """Apply ``func(values, time)`` to one column of one motion file."""
    def edit(folder):
        df = _motion(folder, name)
        df[column] = func(df[column].to_numpy(dtype=float), df["time_s"].to_numpy(dtype=float))
        _put_motion(folder, df, name)
    return edit


def _rows(func, name="A1"):
    """Apply ``func(df) -> df`` to one motion file."""
    def edit(folder):
        _put_motion(folder, func(_motion(folder, name)), name)
    return edit


def _manifest(func):
    def edit(folder):
        m = yaml.safe_load((folder / "manifest.yaml").read_text(encoding="utf-8"))
        func(m)
        (folder / "manifest.yaml").write_text(yaml.safe_dump(m, allow_unicode=True), encoding="utf-8")
    return edit


def _forcing_col(column, values):
    def edit(folder):
        df = pd.read_csv(folder / "forcing.csv", dtype=str, keep_default_na=False)
        df[column] = values
        df.to_csv(folder / "forcing.csv", index=False)
    return edit


def _both(*edits):
    def edit(folder):
        for e in edits:
            e(folder)
    return edit


def _set(d, path, value):
    for k in path[:-1]:
        d = d.setdefault(k, {})
    d[path[-1]] = value


def _clip(x, _t):
    lim = 0.8 * np.abs(x).max()
    return np.clip(x, -lim, lim)


def _hold_1hz(df):
    """Every channel held for 5 rows: 1 Hz of information at 5 Hz stamps."""
    cols = [c for c in df.columns if c != "time_s"]
    df[cols] = df[cols].iloc[(np.arange(len(df)) // 5) * 5].to_numpy()
    return df


def _flat(x, _t):
    x = x.copy()
    x[1000:1200] = x[1000]  # 40 s stuck
    return x


def _nan(a, b):
    def f(x, _t):
        x = x.copy()
        x[a:b] = np.nan
        return x
    return f


def _swap(df):
    t = df["time_s"].to_numpy().copy()
    t[[100, 101]] = t[[101, 100]]
    df["time_s"] = t
    return df


def _dup(df):
    t = df["time_s"].to_numpy().copy()
    t[51] = t[50]
    df["time_s"] = t
    return df


def _jitter(df):
    t = df["time_s"].to_numpy().copy()
    t[40] += 0.03  # 15 % of a sample: above the 10 % warning, below the 25 % error
    df["time_s"] = t
    return df


def _accept(check, reason, **where):
    return _manifest(lambda m: m.setdefault("accept", []).append({"check": check, "reason": reason, **where}))


def _netcdf_10hz(folder):
    """The hour A1 rewritten as a 10 Hz netCDF file while the manifest says 5 Hz."""
    t = np.arange(0.0, DURATION, 0.1)
    rec = make_record(np.vstack([a * np.sin(2 * np.pi * t / p + i) for i, (a, p) in enumerate(_SIGNALS)]), t)
    tmp = folder.parent / "nc10"
    write_campaign(tmp, MANIFEST, _forcing().head(1), {"A1": rec}, fmt="netcdf")
    (folder / "motions/A1.csv").unlink()
    shutil.copy(tmp / "motions/A1.nc", folder / "motions/A1.nc")
    _forcing_col("motion_file", ["motions/A1.nc", "motions/A2.csv"])(folder)


# ------------------------------------------------------------------ the table
@dataclass(frozen=True)
class Case:
    name: str
    edit: Callable
    severity: str            # expected finding: error | warning | note | accepted | none (no finding)
    file: str | None = None
    column: str | None = None
    check: str | None = None
    text: str = ""
    row: int | None = None
    exit_plain: int = 1      # check-campaign exit status
    exit_accept: int = 1     # ... with --accept-warnings
    reason: str = ""         # for accepted cases: why


M1 = "motions/A1.csv"
CASES = [
    # --- dates and time stamps
    Case("day_first_date", _forcing_col("start_time", ["04/02/2020 17:00", START[1]]), "error", "forcing.csv",
         "start_time", "time_format", "ambiguous", row=1),
    Case("month_first_date", _forcing_col("start_time", [START[0], "02/13/2020 18:00"]), "error", "forcing.csv",
         "start_time", "time_format", "not ISO 8601", row=2),
    Case("epoch_start_time", _forcing_col("start_time", [str(EPOCH[0]), START[1]]), "error", "forcing.csv",
         "start_time", "time_format", "Unix time", row=1),
    Case("date_without_time", _forcing_col("start_time", ["2020-02-04", START[1]]), "error", "forcing.csv",
         "start_time", "time_format", "time of day", row=1),
    Case("declared_day_first_format",
         _both(_forcing_col("start_time", ["04/02/2020 17:00", "04/02/2020 18:00"]),
               _manifest(lambda m: m.update(start_time_format="%d/%m/%Y %H:%M"))),
         "accepted", exit_plain=0, exit_accept=0, reason="format declared in the manifest; read as 4 February"),
    Case("declared_epoch_format",
         _both(_forcing_col("start_time", [str(e) for e in EPOCH]),
               _manifest(lambda m: m.update(start_time_format="unix_epoch_s"))),
         "accepted", exit_plain=0, exit_accept=0, reason="unix_epoch_s declared in the manifest"),
    Case("declared_format_not_followed",
         _both(_forcing_col("start_time", ["04/02/2020 17:00", START[1]]),
               _manifest(lambda m: m.update(start_time_format="%d/%m/%Y %H:%M"))),
         "error", "forcing.csv", "start_time", "time_format", "does not match", row=2),
    Case("declared_format_without_day", _manifest(lambda m: m.update(start_time_format="%H:%M")), "error",
         "manifest.yaml", "start_time_format", None, "no year, month, day"),
    Case("duplicate_start_time", _forcing_col("start_time", [START[0], START[0]]), "error", "forcing.csv",
         "start_time", "duplicate_start_time", "two hours at once", row=2),
    Case("epoch_time_s", _col("time_s", lambda x, t: x + EPOCH[0]), "error", M1, "time_s", "epoch_time",
         "Unix epoch", row=1),
    Case("epoch_time_s_declared",
         _both(_col("time_s", lambda x, t: x + EPOCH[0]), _col("time_s", lambda x, t: x + EPOCH[1], name="A2"),
               _manifest(lambda m: m.update(time_s_reference="unix_epoch"))),
         "accepted", exit_plain=0, exit_accept=0, reason="time_s_reference: unix_epoch declared; start_time subtracted"),
    Case("rate_1hz_claiming_5hz", _rows(lambda d: d.iloc[::5].reset_index(drop=True)), "error", M1, "time_s",
         None, "disagrees with the stated"),
    Case("netcdf_10hz_claiming_5hz", _netcdf_10hz, "error", "motions/A1.nc", "time_s", None,
         "disagrees with the stated"),
    Case("reversed_time_stamps", _rows(_swap), "error", M1, "time_s", None, "backwards", row=102),
    Case("duplicated_time_stamps", _rows(_dup), "error", M1, "time_s", None, "duplicated", row=52),
    Case("jittered_time_stamps", _rows(_jitter), "warning", M1, "time_s", "time_jitter", "deviate", row=41,
         exit_accept=0),
    Case("time_s_offset_by_two_hours", _col("time_s", lambda x, t: x + 7200.0), "warning", M1, "time_s",
         "time_range", "seconds from the hour", exit_accept=0),
    # --- channels: dead, gravity, units, heading
    Case("dead_channel_all_zero", _col("acc_x_ms2", lambda x, t: 0 * x), "error", M1, "acc_x_ms2", "dead_channel",
         "every value is 0"),
    Case("dead_channel_constant", _col("heave_m", lambda x, t: 0 * x + 0.5), "error", M1, "heave_m", "dead_channel",
         "dead"),
    Case("gravity_left_in_acc_z", _col("acc_z_ms2", lambda x, t: x + G_STANDARD), "error", M1, "acc_z_ms2",
         "gravity_in_acc", "gravity_compensated: true"),
    Case("gravity_left_in_acc_z_negative", _col("acc_z_ms2", lambda x, t: x - 9.81), "error", M1, "acc_z_ms2",
         "gravity_in_acc", "1.00 g"),
    Case("gravity_in_acc_x_axes_swapped", _col("acc_x_ms2", lambda x, t: x + 9.81), "error", M1, "acc_x_ms2",
         "gravity_in_acc", "gravity"),
    Case("acc_in_g_with_gravity", _col("acc_z_ms2", lambda x, t: x / G_STANDARD + 1.0), "warning", M1, "acc_z_ms2",
         "acc_offset", "units of g", exit_accept=0),
    Case("acc_bias", _col("acc_y_ms2", lambda x, t: x + 0.3), "warning", M1, "acc_y_ms2", "acc_offset", "bias",
         exit_accept=0),
    Case("static_heel_not_compensated_imu",
         _both(_col("roll_deg", lambda x, t: x + 2.0), _col("acc_y_ms2", lambda x, t: x + HEEL_LEAK),
               _manifest(lambda m: _set(m, ("sensor", "gravity_compensated"), False))),
         "none", exit_plain=0, exit_accept=0,
         reason="the 0.34 m s-2 in acc_y is the gravity leakage of the 2° mean roll of an uncompensated IMU"),
    Case("static_heel_reading_of_a_compensated_imu",
         _both(_col("roll_deg", lambda x, t: x + 2.0), _col("acc_y_ms2", lambda x, t: x + HEEL_LEAK)),
         "warning", M1, "acc_y_ms2", "acc_offset", "bias", exit_accept=0),
    Case("sway_in_cm", _col("sway_m", lambda x, t: 100 * x), "warning", M1, "sway_m", "displacement_scale", "cm",
         exit_accept=0),
    Case("surge_in_mm", _col("surge_m", lambda x, t: 1000 * x), "warning", M1, "surge_m", "displacement_scale",
         "0.1 Lpp", exit_accept=0),
    Case("heave_in_cm", _col("heave_m", lambda x, t: 100 * x), "warning", M1, "heave_m", "displacement_scale",
         "Hm0", exit_accept=0),
    Case("yaw_compass_heading", _col("yaw_deg", lambda x, t: x + 123.4), "error", M1, "yaw_deg", "yaw_heading",
         "compass heading"),
    Case("yaw_heading_wrapping_0_360", _col("yaw_deg", lambda x, t: np.mod(x + 0.3 * np.sin(2 * np.pi * t / 70), 360.0)),
         "error", M1, "yaw_deg", "yaw_heading", "unwrap"),
    Case("yaw_beyond_line_break", _col("yaw_deg", lambda x, t: 15.0 * np.sin(2 * np.pi * t / 70)), "warning", M1,
         "yaw_deg", "displacement_scale", f"{YAW_MAX_DEG:.1f}°", exit_accept=0),
    Case("roll_beyond_30_deg", _col("roll_deg", lambda x, t: 40.0 * np.sin(2 * np.pi * t / 9)), "warning", M1,
         "roll_deg", "implausible_magnitude", "plausible 30", exit_accept=0),
    # --- stuck, saturated, held
    Case("flat_line_40s", _col("heave_m", _flat), "warning", M1, "heave_m", "flat_line", "40 s", row=1001,
         exit_accept=0),
    Case("clipped_acc_y", _col("acc_y_ms2", _clip), "warning", M1, "acc_y_ms2", "clipping", "saturates",
         exit_accept=0),
    Case("held_1hz_at_5hz", _rows(_hold_1hz), "warning", M1, None, "held_samples", "about 1 Hz", exit_accept=0),
    # --- gaps and names
    Case("short_nan_run_interpolated", _col("pitch_deg", _nan(100, 105)), "note", M1, "pitch_deg", "gap",
         "interpolated", row=101, exit_plain=0, exit_accept=0),
    Case("long_nan_run_splits", _col("roll_deg", _nan(300, 320)), "note", M1, "roll_deg", "gap", "split",
         row=301, exit_plain=0, exit_accept=0),
    Case("nan_run_leaves_too_little", _col("surge_m", _nan(500, 1200)), "error", M1, None, "short_record",
         "min_duration_s"),
    Case("channel_all_nan", _col("sway_m", lambda x, t: np.nan * x), "error", M1, "sway_m", "empty_channel",
         "no value"),
    Case("misnamed_channel", _rows(lambda d: d.rename(columns={"heave_m": "Heave"})), "error", M1, "heave_m", None,
         "did you mean 'Heave'"),
    Case("non_numeric_cell", _rows(lambda d: d.astype({"sway_m": str}).assign(
        sway_m=lambda e: e["sway_m"].where(e.index != 9, "0,12"))), "error", M1, "sway_m", None, "not a number",
         row=10),
    # --- acceptances
    Case("sway_in_cm_accepted_in_manifest",
         _both(_col("sway_m", lambda x, t: 100 * x),
               _accept("displacement_scale", "test rig: sway of a scale model", file="motions/A*.csv", column="sway_m")),
         "accepted", M1, "sway_m", "displacement_scale", exit_plain=0, exit_accept=0,
         reason="manifest accept entry with its reason"),
    Case("acceptance_for_another_column_does_not_apply",
         _both(_col("sway_m", lambda x, t: 100 * x), _accept("displacement_scale", "surge only", column="surge_m")),
         "warning", M1, "sway_m", "displacement_scale", "cm", exit_accept=0),
    Case("stale_acceptance", _accept("clipping", "old note"), "note", "manifest.yaml", "accept[0]",
         "stale_acceptance", "no such warning", exit_plain=0, exit_accept=0),
    Case("errors_cannot_be_accepted",
         _both(_col("acc_x_ms2", lambda x, t: 0 * x), _accept("dead_channel", "we know")), "error", "manifest.yaml",
         "accept.0.check", None, "is not one of"),
]


def _finding(problems, case):
    sev = "warning" if case.severity == "accepted" else case.severity
    hits = [p for p in problems if p.severity == sev and p.file == case.file
            and (case.column is None or p.column == case.column)
            and (case.check is None or p.check == case.check) and case.text in p.message]
    assert hits, f"{case.name}: no {sev} {case.file}/{case.column}/{case.check} with {case.text!r} in:\n" + \
        "\n".join(map(str, problems))
    return hits[0]


@pytest.fixture
def broken(valid_campaign, tmp_path, request):
    case = request.param
    folder = tmp_path / "camp"
    shutil.copytree(valid_campaign, folder)
    case.edit(folder)
    return case, folder


def _cli(folder, *extra):
    return cli_main([str(folder), "--min-duration-s", str(MIN_DUR), *extra])


def test_valid_campaign_has_no_finding_at_all(valid_campaign, capsys):
    """The base of every case: no error, no warning, no note; exit 0."""
    assert check_campaign(valid_campaign, DT, min_duration_s=MIN_DUR) == []
    assert _cli(valid_campaign) == 0
    assert "0 error(s), 0 warning(s)" in capsys.readouterr().out


@pytest.mark.parametrize("broken", CASES, ids=[c.name for c in CASES], indirect=True)
def test_case(broken, capsys):
    """Each case: its finding, named by file (row) and column, and the exit status of
    check-campaign with and without --accept-warnings; no traceback anywhere (the checker
    and the CLI return, load_campaign raises only CampaignError)."""
    case, folder = broken
    problems = check_campaign(folder, DT, min_duration_s=MIN_DUR)
    if case.file is not None:
        p = _finding(problems, case)
        if case.row is not None:
            assert p.row == case.row, str(p)
        assert case.file in str(p) and (case.column is None or case.column in str(p))
        if case.severity == "accepted":
            assert p.accepted and not p.blocking
        elif case.severity == "warning":
            assert p.accepted is None and p.blocking
    if case.severity in ("accepted", "note", "none"):
        assert not blocking_problems(problems), "\n".join(map(str, problems))
    if case.severity == "none":
        assert problems == [], "\n".join(map(str, problems))
    assert _cli(folder) == case.exit_plain
    assert _cli(folder, "--accept-warnings") == case.exit_accept
    out = capsys.readouterr().out
    assert "Traceback" not in out
    if case.exit_plain:
        assert ("refused" in out)
    # load_campaign: errors raise CampaignError naming the file; warnings never raise
    errors = [q for q in problems if q.severity == "error"]
    if errors:
        with pytest.raises(CampaignError) as err:
            load_campaign(folder, DT, min_duration_s=MIN_DUR)
        assert errors[0].file in str(err.value)
    else:
        camp = load_campaign(folder, DT, min_duration_s=MIN_DUR)
        assert set(camp.records) == {"A1", "A2"}


def test_declared_day_first_format_reads_4_february(valid_campaign, tmp_path):
    """04/02/2020 17:00 with start_time_format '%d/%m/%Y %H:%M' is 4 February, the same
    instant as the ISO cell it replaces; unix_epoch_s likewise."""
    ref = load_campaign(valid_campaign, DT, min_duration_s=MIN_DUR).forcing["start_time"]
    for name in ("declared_day_first_format", "declared_epoch_format"):
        case = next(c for c in CASES if c.name == name)
        folder = tmp_path / name
        shutil.copytree(valid_campaign, folder)
        case.edit(folder)
        got = load_campaign(folder, DT, min_duration_s=MIN_DUR).forcing["start_time"]
        assert list(got) == list(ref)
        assert got[0].month == 2 and got[0].day == 4


def test_declared_epoch_time_s_gives_the_same_record(valid_campaign, tmp_path):
    """time_s in Unix time with time_s_reference: unix_epoch loads to the very same records."""
    case = next(c for c in CASES if c.name == "epoch_time_s_declared")
    folder = tmp_path / "c"
    shutil.copytree(valid_campaign, folder)
    case.edit(folder)
    ref = load_campaign(valid_campaign, DT, min_duration_s=MIN_DUR)
    got = load_campaign(folder, DT, min_duration_s=MIN_DUR)
    for h in ("A1", "A2"):
        np.testing.assert_allclose(got.records[h]["time"].values, ref.records[h]["time"].values, atol=1e-6)
        np.testing.assert_allclose(got.records[h].values, ref.records[h].values, atol=1e-9)


def test_sway_bound_follows_the_ship_length(valid_campaign, tmp_path):
    """The surge/sway bound is 0.1 Lpp: a 3 m sway excursion is refused for a 20 m launch
    (bound 2 m) and passes for the 140 m ferry (bound 14 m); without any Lpp there is no
    such bound (only the format's 20 m plausibility limit)."""
    folder = tmp_path / "c"
    shutil.copytree(valid_campaign, folder)
    _col("sway_m", lambda x, t: 3.0 * np.sin(2 * np.pi * t / 80))(folder)
    assert not blocking_problems(check_campaign(folder, DT, min_duration_s=MIN_DUR))
    _manifest(lambda m: _set(m, ("ship", "lpp_m"), 20.0))(folder)
    p = _finding(check_campaign(folder, DT, min_duration_s=MIN_DUR),
                 Case("x", None, "warning", M1, "sway_m", "displacement_scale", "2 m"))
    assert "Lpp = 20 m" in p.message
    _manifest(lambda m: m["ship"].pop("lpp_m"))(folder)
    assert not blocking_problems(check_campaign(folder, DT, min_duration_s=MIN_DUR))
    assert blocking_problems(check_campaign(folder, DT, min_duration_s=MIN_DUR, lpp_m=20.0))


def test_resample_false_finds_the_same_problems(valid_campaign, tmp_path):
    """The configuration check (resample=False) reports exactly what the loader reports."""
    folder = tmp_path / "c"
    shutil.copytree(valid_campaign, folder)
    _both(_col("sway_m", lambda x, t: 100 * x), _col("roll_deg", _nan(300, 320), name="A2"),
          _col("acc_z_ms2", lambda x, t: x + 9.81, name="A2"))(folder)
    full = check_campaign(folder, DT, min_duration_s=MIN_DUR)
    fast = check_campaign(folder, DT, min_duration_s=MIN_DUR, resample=False)
    assert [str(p) for p in fast] == [str(p) for p in full]


# ------------------------------------------------------------------ the configuration and the workflow
def _overlay(tmp_path, folder, **campaign):
    path = tmp_path / "overlay.yaml"
    path.write_text(yaml.safe_dump({"campaign": {"source": str(folder), **campaign}}))
    return path


def test_check_config_checks_the_listed_campaign(valid_campaign, tmp_path, repo_root, capsys):
    """A campaign folder listed in the config is checked by check-config: an error names
    the file and channel (exit 1); a warning stops it until accepted by
    campaign.accept_warnings or by the manifest; the valid campaign passes."""
    from mooredsim.config import ConfigError, validate_config
    from mooredsim.config.cli import main as check_config

    base = repo_root / "config" / "config.yaml"
    quick = repo_root / "config" / "quick.yaml"
    folder = tmp_path / "c"
    shutil.copytree(valid_campaign, folder)
    # the quick config's min_duration_s is the study's 3000 s: the test records are 400 s
    args = [str(base), str(quick), "--base-dir", str(repo_root)]
    ov = _overlay(tmp_path, folder, min_duration_s=MIN_DUR)
    assert check_config([*args[:2], str(ov), *args[2:]]) == 0
    _col("acc_z_ms2", lambda x, t: x + 9.81)(folder)
    assert check_config([*args[:2], str(ov), *args[2:]]) == 1
    out = capsys.readouterr().out
    assert "motions/A1.csv, column acc_z_ms2" in out and "gravity_in_acc" in out
    shutil.rmtree(folder)
    shutil.copytree(valid_campaign, folder)
    _col("sway_m", lambda x, t: 100 * x)(folder)
    assert check_config([*args[:2], str(ov), *args[2:]]) == 1
    assert "displacement_scale" in capsys.readouterr().out
    ov2 = _overlay(tmp_path, folder, min_duration_s=MIN_DUR, accept_warnings=True)
    assert check_config([*args[:2], str(ov2), *args[2:]]) == 0
    _accept("displacement_scale", "scale model", column="sway_m")(folder)
    assert check_config([*args[:2], str(ov), *args[2:]]) == 0
    # the same check inside validate_config (the Snakefile's): ConfigError naming the file
    _col("yaw_deg", lambda x, t: x + 200.0, name="A2")(folder)
    cfg = yaml.safe_load(base.read_text())
    cfg["campaign"].update(source=str(folder), min_duration_s=MIN_DUR)
    with pytest.raises(ConfigError) as err:
        validate_config(cfg, base_dir=repo_root)
    assert "motions/A2.csv, column yaw_deg" in str(err.value) and "yaw_heading" in str(err.value)


@pytest.mark.slow
def test_snakemake_refuses_a_broken_campaign_before_any_job(valid_campaign, tmp_path, repo_root):
    """snakemake -n with a broken campaign as campaign.source stops at DAG time (config
    validation) with the file and channel named, and runs no job."""
    from conftest import run_snakemake

    folder = tmp_path / "c"
    shutil.copytree(valid_campaign, folder)
    _col("acc_x_ms2", lambda x, t: 0 * x)(folder)
    ov = _overlay(tmp_path, folder, min_duration_s=MIN_DUR)
    work = tmp_path / "work"
    work.mkdir()
    proc = run_snakemake(["-n", "--cores", "1"], work, check=False,
                         configfiles=[repo_root / "config" / "quick.yaml", ov])
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "motions/A1.csv, column acc_x_ms2" in text and "dead_channel" in text
    assert "Traceback" not in text
    assert not (work / "results").exists()
