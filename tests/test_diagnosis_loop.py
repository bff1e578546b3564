"""The diagnosis loop on hidden-effect synthetic campaigns (coarse database, short records).

One model setup (2 energetic hours of event E, 15-min records, 5 seeds) and its
candidate signatures are computed once per module by the solver; each scenario adds
one hidden effect to the truth with a functional form or parameters that differ from
the candidate's (free long waves vs the bound-wave candidate, gravity leakage with
sensor noise, a user-defined harbour seiche), or none.  The measured features come from
a truth seed that is not among the model's.  The full sweep over effects, strengths and
seeds is in ``test_diagnosis_sweep.py`` (``-m full``).
"""

from __future__ import annotations

import copy
import difflib
import json
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from mooredsim.diagnosis import config_writer as CW
from mooredsim.diagnosis import history as H
from mooredsim.diagnosis import rank as R
from mooredsim.diagnosis import run as DR
from mooredsim.diagnosis import signatures as SG
from mooredsim.diagnosis import synthetic as SY
from mooredsim.diagnosis import words as W

REPO = Path(__file__).resolve().parents[1]
HOURS = ("E3", "E4")
CANDIDATES = ["infragravity", "wind_gusts", "fender_friction", "mooring_stiffness", "gravity_leakage",
              "harbour_seiche"]
TRUTH_SEED = 5001


def _doc_example_source() -> str:
    text = (REPO / "docs" / "diagnosis.md").read_text()
    m = re.search(r"<!-- example: harbour_seiche.py -->\s*```python\n(.*?)```", text, re.S)
    assert m, "docs/diagnosis.md lost its harbour_seiche example"
    return m.group(1)


@pytest.fixture(scope="module")
def user_module(tmp_path_factory):
    """The docs' user effect module, written to a folder on sys.path and imported."""
    d = tmp_path_factory.mktemp("user_effects")
    (d / "harbour_seiche.py").write_text(_doc_example_source())
    sys.path.insert(0, str(d))
    sys.modules.pop("harbour_seiche", None)
    yield "harbour_seiche"
    sys.path.remove(str(d))


@pytest.fixture(scope="module")
def setup(study_cfg, coarse_db, user_module):
    from mooredsim.config.hours import hour_record, read_hours

    cfg = copy.deepcopy(study_cfg)
    cfg["simulation"].update(ramp_s=60.0, effects={"first_order_waves": {}},
                             user_effect_modules=[user_module])
    hours = [hour_record(r) for _, r in read_hours(cfg["hours_table"]).iterrows() if r["hour_id"] in HOURS]
    row = DR.catalog_row_for(cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return DR.build_setup(cfg, coarse_db, hours, row, seeds=DR.seeds_for(cfg, 5),
                              sensor_cfg={"gravity_leakage": False}, duration_s=900.0, segment_s=300.0)


@pytest.fixture(scope="module")
def prepared(setup, user_module):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return DR.prepare(setup, candidate_names=CANDIDATES, user_modules=[user_module])


def _measure(setup, scenario):
    eff, sen = scenario.truth(setup.effects, setup.sensor_cfg)
    ms = copy.copy(setup)
    ms.seeds = [TRUTH_SEED]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return SG.simulate_features(ms, eff, sen).isel(seed=0, drop=True)


def _diagnose(setup, prepared, scenario, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return DR.diagnose(setup, _measure(setup, scenario), prepared=prepared,
                           hour_events=[h["event"] for h in setup.hours], **kw)


def test_bands_follow_the_moored_natural_periods(setup):
    """The bands come from the database and the linearised mooring stiffness: the surge
    natural period (lines only, soft) lies in the moored_natural band, and every band
    spans at least four Welch bins of the 300-s segment."""
    fn = setup.natural_hz
    assert "Surge" in fn and 20.0 < 1.0 / fn["Surge"] < 200.0
    b = {x.name: x for x in setup.bands}
    assert b["moored_natural"].f_lo <= fn["Surge"] < b["moored_natural"].f_hi
    assert all(x.f_hi - x.f_lo >= 4 / 300 - 1e-12 for x in setup.bands)


def test_gravity_leakage_signature_is_in_the_horizontal_accelerometers(prepared):
    """Physics of the sensor candidate (computed by running the solver and the sensor
    chain, not assumed): gravity leaking through roll and pitch raises acc_x and acc_y
    energies (g·θ ≫ the kinematic acceleration at the wave periods); the motion channels
    are unchanged (|s| < 1e-6) since only the sensor differs."""
    s = prepared.signatures.sel(candidate="gravity_leakage")
    acc = [f for f in s["feature"].values if str(f).startswith(("acc_x|", "acc_y|"))]
    mot = [f for f in s["feature"].values if str(f).split("|")[0] in ("surge", "sway", "heave", "roll", "pitch", "yaw")
           and not str(f).endswith(("coherence", "stick"))]
    assert float(s.sel(feature=acc).mean()) > 3.0
    assert float(np.abs(s.sel(feature=mot)).max()) < 1e-6


def test_no_hidden_effect_is_nothing_detectable(setup, prepared):
    """Truth = model (other seed): the answer must be 'nothing detectable'."""
    d = _diagnose(setup, prepared, SY.Scenario("none", None), do_calibrate=False)
    assert d.ranking.verdict == R.NOTHING, d.text
    assert "nothing detectable" in d.text.lower()


def test_free_long_waves_rank_infragravity_first_and_calibration_cuts_the_error(setup, prepared):
    """Hidden free long waves (own JONSWAP spectrum, Hm0 0.08 m, Tp 80 s) where the
    candidate is bound waves: infragravity ranks first and is detected; calibrating its
    strength cuts the joint error by more than 40 % (7.37 → 4.02 with the passive
    frequency-domain radiation model; 3.91 with twice the evaluations: the bound-wave
    candidate does not have the free waves' form, so the cut stops there, short of the
    noise floor, ≈ 1)."""
    sc = next(s for s in SY.scenarios() if s.name == "free_long_waves")
    d = _diagnose(setup, prepared, sc, do_calibrate=True, max_evals=5, max_evals_shape=0)
    assert d.ranking.verdict == "infragravity", d.text
    c = d.calibration
    assert c["error_after"] < 0.6 * c["error_before"], c
    labels = [e["label"] for e in d.history]
    # baseline, + dose, one row per calibration evaluation, + calibrated
    assert labels[0] == "baseline" and labels[1].startswith("+ infragravity") and "calibrated" in labels[-1]
    assert len(labels) == 3 + len(c["evaluations"]) and all(x.startswith("  calibration") for x in labels[2:-1])
    assert min(e["error"] for e in c["evaluations"]) == c["error_after"]
    assert "infragravity explains" in d.text.lower()


def test_gravity_leakage_with_sensor_noise_is_named(setup, prepared):
    """Hidden sensor effect (gravity leakage plus white accelerometer noise the
    candidate does not have): gravity_leakage ranks first."""
    sc = next(s for s in SY.scenarios() if s.name == "gravity_leakage_noisy")
    d = _diagnose(setup, prepared, sc, do_calibrate=False)
    assert d.ranking.verdict == "gravity_leakage", d.text


def test_user_defined_effect_enters_ranking_and_history(setup, prepared):
    """The docs' walk-through: a user module registered from the config
    (simulation.user_effect_modules) adds its effect and candidate; a truth with a
    harbour seiche of a period (100 s) and strength (2.5e4 N) other than the candidate's
    dose names harbour_seiche, and the history gains its entry."""
    assert "harbour_seiche" in set(prepared.signatures["effect_candidate"].values)
    sc = SY.Scenario("seiche", "harbour_seiche", {"harbour_seiche": {"force_std_N": 2.5e4, "period_s": 100.0}})
    d = _diagnose(setup, prepared, sc, do_calibrate=False)
    assert d.ranking.verdict == "harbour_seiche", d.text
    hist = H.run_ledger(d.history)
    assert hist.iloc[0]["label"] == "baseline" and hist.iloc[1]["label"].startswith("+ harbour_seiche (force_std_N")
    assert hist.iloc[1]["joint_error"] < hist.iloc[0]["joint_error"]


#: the clock of the history's ``timestamp`` column during the end-to-end runs (the only
#: value of the outputs that is not a function of the inputs)
FIXED_TIME = "2026-01-02T03:04:05Z"


def _diagnose_folder(setup, db, folder, out, summary_path):
    # 4 model seeds: with 3, the leave-one-seed-out null has 3 samples per hour and its
    # projection variance on the gravity signature came out 46 (6.4 with 4 seeds, 5.4 with
    # 5), so the true effect (79 % explained) fell under the detection threshold
    with pytest.MonkeyPatch.context() as mp, warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mp.setattr(H, "utc_now", lambda: FIXED_TIME)
        return DR.diagnose_campaign(setup.cfg, db, folder, out, summary_path=summary_path,
                                    diagnosis_cfg={"n_seeds": 4, "candidates": ["infragravity", "gravity_leakage"],
                                                   "calibrate": False, "segment_s": 300.0,
                                                   "min_duration_s": 600.0})


@pytest.fixture(scope="module")
def campaign_run(setup, coarse_db, tmp_path_factory):
    """A synthetic campaign folder (the campaign format, no truth inside), its database
    file, and one diagnose_campaign run on them in a fresh folder."""
    from mooredsim.hydro import save_database

    tmp = tmp_path_factory.mktemp("diagnose_campaign")
    folder = tmp / "campaign"
    sc = next(s for s in SY.scenarios() if s.name == "gravity_leakage_noisy")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        SY.write_synthetic_campaign(folder, setup, sc, TRUTH_SEED)
    db = tmp / "db.nc"
    save_database(coarse_db, db)
    out = tmp / "fresh" / "diagnosis"
    summary = _diagnose_folder(setup, db, folder, out, tmp / "fresh" / "diagnose.json")
    return {"folder": folder, "db": db, "out": out, "summary": summary, "summary_path": tmp / "fresh" / "diagnose.json"}


def test_diagnose_campaign_reads_the_campaign_folder_and_writes_outputs(campaign_run):
    """End to end through the files: a synthetic campaign folder (the campaign format,
    no truth inside) → diagnose_campaign → tables, figures, JSON; the verdict names the
    hidden effect."""
    folder, out, summary = campaign_run["folder"], campaign_run["out"], campaign_run["summary"]
    text = " ".join(p.read_text() for p in folder.glob("*.*") if p.suffix in (".yaml", ".csv"))
    assert "gravity" not in text and "leak" not in text  # the truth is not in the data
    assert summary["verdict"] == "gravity_leakage"
    for name in ("residual_map.nc", "residual_table.csv", "ranking.csv", "history.csv", "diagnosis.txt",
                 "residual_map.png", "ranking.png", "history.png"):
        assert (out / name).stat().st_size > 0, name
    rmap = xr.open_dataset(out / "residual_map.nc")
    assert set(rmap["z"].dims) == {"hour", "channel", "band"} and rmap["z"].attrs["units"] == "1"
    assert json.loads(campaign_run["summary_path"].read_text())["verdict"] == "gravity_leakage"
    # the paper's metric beside it: 27 per-series BHA per hour with their noise floor;
    # gravity leakage spoils the accelerometer PDFs more than the motion PDFs
    bha = xr.open_dataset(out / "bha_deficits.nc")
    assert bha.sizes["series"] == 27 and set(bha["bha"].dims) == {"hour", "series"}
    assert float(bha["bha"].min()) >= 0.0 and float(bha["bha"].max()) <= 1.0 + 1e-12
    z = bha["deficit_z"].mean("hour")
    acc = [s for s in z["series"].values if str(s).split(":")[1] in ("acc_x", "acc_y")]
    mot = [s for s in z["series"].values if str(s).split(":")[1] in ("surge", "sway", "heave", "roll", "pitch", "yaw")]
    assert acc and mot and float(z.sel(series=acc).mean()) > float(z.sel(series=mot).mean())


def _stale_ledger(path: Path) -> bytes:
    """A ledger of model versions this run never evaluated, with orders 0-1."""
    path.parent.mkdir(parents=True, exist_ok=True)
    old = H.run_ledger([H.entry("baseline", {"first_order_waves": {}, "wind_gusts": {}}, 41.0, 1.0),
                        H.entry("+ slow_drift", {"slow_drift": {"strength": 3.0}}, 12.0, 1.0)])
    old.to_csv(path, index=False)
    return path.read_bytes()


def _same_outputs(a: Path, b: Path) -> None:
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    for name in names:
        if name.endswith(".nc"):
            with xr.open_dataset(a / name) as x, xr.open_dataset(b / name) as y:
                xr.testing.assert_identical(x.load(), y.load())
        else:
            assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_diagnosis_outputs_are_a_function_of_its_declared_inputs(setup, campaign_run, tmp_path, monkeypatch):
    """A run in a tree where earlier files are lying around — a stale history.csv (and
    every other output) in the output folder, and the ledger of the former layout,
    ``results/diagnosis_history/ledger.csv``, under the working directory — writes
    exactly the files of a run in an empty folder, byte for byte (netCDF: identical
    datasets), and leaves the stale ledger untouched.  The files written are exactly
    the ones the rule declares (``OUTPUT_FILES``, ``FIGURE_FILES``; the rule side is
    checked by tests/test_workflow_declared_io.py)."""
    fresh = campaign_run["out"]
    assert sorted(p.name for p in fresh.iterdir()) == sorted(DR.OUTPUT_FILES + DR.FIGURE_FILES)
    monkeypatch.chdir(tmp_path)
    former = _stale_ledger(tmp_path / "results" / "diagnosis_history" / "ledger.csv")
    out = tmp_path / "results" / "diagnosis"
    out.mkdir(parents=True)
    for name in DR.OUTPUT_FILES + DR.FIGURE_FILES:  # stale copies of every output
        (out / name).write_bytes(b"stale\n")
    stale_history = _stale_ledger(out / "history.csv")
    _diagnose_folder(setup, campaign_run["db"], campaign_run["folder"], out, tmp_path / "diagnose.json")
    _same_outputs(fresh, out)
    assert (tmp_path / "diagnose.json").read_bytes() == campaign_run["summary_path"].read_bytes()
    assert (tmp_path / "results" / "diagnosis_history" / "ledger.csv").read_bytes() == former
    assert (out / "history.csv").read_bytes() != stale_history  # replaced, not merged into


def _documented_history_columns() -> list[str]:
    """The column names of the table in docs/diagnosis.md under "Columns of history.csv"."""
    text = (REPO / "docs" / "diagnosis.md").read_text()
    m = re.search(r"Columns of `history.csv`.*?\n(\|.*?)\n\n", text, re.S)
    assert m, "docs/diagnosis.md lost its table of the history columns"
    rows = [r for r in m.group(1).splitlines()[2:] if r.startswith("|")]
    return [re.sub(r"[`\s]", "", r.split("|")[1]) for r in rows]


def test_the_run_ledger_has_the_documented_columns(campaign_run):
    """history.csv of a run: the columns of docs/diagnosis.md in that order, one row per
    model version this run evaluated (baseline, then the verdict at its dose), orders
    0..n-1, the baseline's joint BHA against its floor, and it reads back through the
    ledger reader of ``mooredsim diagnosis-history``."""
    documented = _documented_history_columns()
    assert documented == list(H.COLUMNS)
    df = pd.read_csv(campaign_run["out"] / "history.csv")
    assert list(df.columns) == documented
    assert list(df["label"]) == ["baseline", "+ gravity_leakage"]
    assert list(df["order"]) == [0, 1] and df["model_id"].is_unique
    assert set(df["timestamp"]) == {FIXED_TIME}
    assert 0.0 < df.loc[0, "joint_bha"] <= 1.0 and 0.0 < df.loc[0, "joint_bha_floor"] <= 1.0
    assert df.loc[1, "joint_error"] < df.loc[0, "joint_error"]
    assert json.loads(df.loc[0, "effects"]) == json.loads(campaign_run["summary"]["history"][0]["effects"])
    back = H.read_ledger(campaign_run["out"] / "history.csv")
    assert list(back["label"]) == list(df["label"]) and np.allclose(back["joint_error"], df["joint_error"])


# ------------------------------------------------------------------ words, history, config writer


def _rmap(z_surge_sway: float):
    hours, ch, bands = ["E1", "E2", "E3"], ["surge", "sway", "heave"], ["infragravity", "swell"]
    z = np.zeros((3, 3, 2))
    lr = np.zeros((3, 3, 2))
    z[:, :2, 0] = z_surge_sway
    lr[:, :2, 0] = np.log(4.0)
    return xr.Dataset({"z": (("hour", "channel", "band"), z), "log_ratio": (("hour", "channel", "band"), lr)},
                      coords={"hour": hours, "channel": ch, "band": bands, "event": ("hour", ["E"] * 3)})


def test_words_say_which_channels_band_factor_and_hours():
    """The words' reference sentence: 'surge and sway energy … is 4× too low … in every
    hour of event E'."""
    from mooredsim.diagnosis.bands import Band

    s = W.describe_residual(_rmap(6.0), [Band("infragravity", 0.0017, 0.03, "")])
    assert s == ["surge and sway energy in the infragravity band (0.0017–0.03 Hz) is 4.0× too low in the model "
                 "in every hour of event E"]
    assert W.describe_residual(_rmap(1.0)) == []


def _write_run(path: Path, entries) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    H.run_ledger(entries).to_csv(path, index=False)
    return path


def test_history_across_runs_replaces_a_rerun_and_appends_a_new_version(tmp_path):
    """Two runs' ledgers merged oldest first: the rerun baseline replaces its row in
    place (order 0 kept), the new version is appended; within one run the calibrated
    model equal to its best evaluation keeps one row, the calibrated label."""
    base = {"first_order_waves": {}}
    drift = {"first_order_waves": {}, "slow_drift": {"strength": 2.0}}
    r1 = _write_run(tmp_path / "run1" / "history.csv", [H.entry("baseline", base, 9.0, 1.0),
                                                        H.entry("  calibration 1 (strength): + slow_drift", drift, 3.0, 1.0),
                                                        H.entry("+ slow_drift calibrated", drift, 3.0, 1.0)])
    assert list(pd.read_csv(r1)["label"]) == ["baseline", "+ slow_drift calibrated"]
    r2 = _write_run(tmp_path / "run2" / "history.csv", [H.entry("baseline", base, 8.5, 1.0),
                                                        H.entry("+ wind_gusts", {**base, "wind_gusts": {}}, 6.0, 1.0)])
    df = H.merge_ledgers([H.read_ledger(r1), H.read_ledger(r2)])
    assert list(df["label"]) == ["baseline", "+ slow_drift calibrated", "+ wind_gusts"]
    assert list(df["order"]) == [0, 1, 2] and list(df["joint_error"]) == [8.5, 3.0, 6.0]
    # the other order of the same runs: run1's baseline is the later word
    assert list(H.merge_ledgers([H.read_ledger(r2), H.read_ledger(r1)])["joint_error"]) == [9.0, 6.0, 3.0]


def test_mooredsim_diagnosis_history_reads_only_the_files_it_is_given(tmp_path, capsys):
    """The command merges the named ledgers into --out (extending a history means naming
    it first); a history file not named is not read; a bad ledger is refused by file and
    row, exit 2, and nothing is written."""
    from mooredsim.cli import main as mooredsim

    base = {"first_order_waves": {}}
    r1 = _write_run(tmp_path / "r1.csv", [H.entry("baseline", base, 9.0, 1.0)])
    r2 = _write_run(tmp_path / "r2.csv", [H.entry("baseline", base, 8.0, 1.0),
                                          H.entry("+ slow_drift", {**base, "slow_drift": {}}, 4.0, 1.0)])
    hist = tmp_path / "history" / "ledger.csv"
    _write_run(hist, [H.entry("+ infragravity", {**base, "infragravity": {}}, 2.0, 1.0)])  # not named below
    assert mooredsim(["diagnosis-history", "--out", str(hist), str(r1), str(r2),
                      "--figure", str(tmp_path / "history.png")]) == 0
    df = pd.read_csv(hist)
    assert list(df.columns) == list(H.COLUMNS)
    assert list(df["label"]) == ["baseline", "+ slow_drift"] and list(df["joint_error"]) == [8.0, 4.0]
    assert (tmp_path / "history.png").stat().st_size > 0
    r3 = _write_run(tmp_path / "r3.csv", [H.entry("+ wind_gusts", {**base, "wind_gusts": {}}, 5.0, 1.0)])
    assert mooredsim(["diagnosis-history", "--out", str(hist), str(hist), str(r3)]) == 0  # extend: named first
    assert list(pd.read_csv(hist)["label"]) == ["baseline", "+ slow_drift", "+ wind_gusts"]
    before = hist.read_bytes()
    bad = tmp_path / "bad.csv"
    bad.write_text(r3.read_text().replace(",5.0,", ",five,"))
    capsys.readouterr()
    assert mooredsim(["diagnosis-history", "--out", str(hist), str(hist), str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "row 1" in err and "joint_error" in err
    assert mooredsim(["diagnosis-history", "--out", str(hist), str(tmp_path / "missing.csv")]) == 2
    err = capsys.readouterr().err
    assert "missing.csv" in err and "no such file" in err
    lacking = tmp_path / "lacking.csv"
    lacking.write_text("order,label,model_id\n0,baseline,abc\n")
    assert mooredsim(["diagnosis-history", "--out", str(hist), str(lacking)]) == 2
    assert "missing column(s)" in capsys.readouterr().err
    assert hist.read_bytes() == before


def test_add_effect_changes_exactly_one_line_of_config_yaml(tmp_path):
    """The config writer on the real config: one added line, comments kept, the parsed
    file equals the old one plus the effect."""
    src = (REPO / "config" / "config.yaml").read_text()
    p = tmp_path / "config.yaml"
    p.write_text(src)
    line = CW.add_effect(p, "bound_long_waves", {"strength": 2.0})
    new = p.read_text()
    diff = [d for d in difflib.unified_diff(src.splitlines(), new.splitlines(), lineterm="", n=0)
            if d[:1] in "+-" and not d.startswith(("+++", "---"))]
    assert diff == ["+    bound_long_waves: {strength: 2.0}"] and line == "bound_long_waves: {strength: 2.0}"
    old, got = yaml.safe_load(src), yaml.safe_load(new)
    old["simulation"]["effects"]["bound_long_waves"] = {"strength": 2.0}
    assert got == old
    CW.add_effect(p, "bound_long_waves", {"strength": 3.0})  # replaces, does not duplicate
    assert yaml.safe_load(p.read_text())["simulation"]["effects"]["bound_long_waves"] == {"strength": 3.0}
    assert p.read_text().count("bound_long_waves") == 1


def test_add_effect_creates_an_overlay_and_refuses_inline_effects(tmp_path):
    p = tmp_path / "overlay.yaml"
    CW.add_effect(p, "slow_drift", {"strength": 1.5})
    assert yaml.safe_load(p.read_text()) == {"simulation": {"effects": {"slow_drift": {"strength": 1.5}}}}
    q = tmp_path / "inline.yaml"
    q.write_text("simulation:\n  effects: {first_order_waves: {}}\n")
    with pytest.raises(CW.ConfigEditError, match="line 2.*inline"):
        CW.add_effect(q, "slow_drift", {})


def test_add_effect_command_maps_a_candidate_to_its_effect_line(tmp_path, capsys):
    from mooredsim.diagnosis.cli import add_effect_main

    p = tmp_path / "o.yaml"
    assert add_effect_main(["roll_damping", "--strength", "0.05", "--config", str(p)]) == 0
    eff = yaml.safe_load(p.read_text())["simulation"]["effects"]
    assert eff == {"quadratic_roll_damping": {"linear_fraction_critical": 0.05}}
    assert add_effect_main(["no_such_effect", "--config", str(p)]) == 2
    assert "unknown effect 'no_such_effect'" in capsys.readouterr().err
    assert add_effect_main(["wind", "--param", "spectrum=nonsense", "--config", str(p)]) == 2


def _dry_run(tmp_path, overlay: dict, *extra):
    o = tmp_path / f"overlay{len(list(tmp_path.glob('overlay*')))}.yaml"
    o.write_text(yaml.safe_dump(overlay))
    cmd = [sys.executable, "-m", "snakemake", "diagnose_run", "-n", "--forceall", *extra, "-s",
           str(REPO / "Snakefile"), "-d", str(tmp_path / "wd"), "--workflow-profile", "none", "--configfile",
           str(REPO / "config" / "config.yaml"), str(REPO / "config" / "quick.yaml"), str(o)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=REPO)


def test_dag_feeds_the_truth_to_campaign_synthesis_only(tmp_path):
    """The diagnosis never reads the synthetic truth.  (1) With a synthetic campaign the
    rule graph feeds diagnose_run from hydro_database, campaign_synthesize and the
    calibrated optimum (select_optimum) only, never from truth_recovery;
    (2) with the truth file absent, the dry run fails in campaign_synthesize (the only
    rule that needs it) and (3) with a real campaign folder the diagnosis DAG builds
    without the truth file at all (an empty folder is refused at DAG time)."""
    missing = str(tmp_path / "no_truth.yaml")
    truth = tmp_path / "truth.yaml"
    truth.write_text("effects: {}\n")
    graph = _dry_run(tmp_path, {"campaign": {"source": "synthetic", "truth_file": str(truth)}}, "--rulegraph")
    assert graph.returncode == 0, graph.stderr[-3000:]
    names = dict(re.findall(r'(\d+)\[label = "(\w+)"', graph.stdout))
    edges = {(names[a], names[b]) for a, b in re.findall(r"(\d+) -> (\d+)", graph.stdout)}
    assert {a for a, b in edges if b == "diagnose_run"} == {"hydro_database", "campaign_synthesize", "select_optimum"}
    # the calibrated optimum reaches the diagnosis, the truth-recovery report never does
    ancestors, frontier = set(), {"diagnose_run"}
    while frontier:
        frontier = {a for a, b in edges if b in frontier} - ancestors
        ancestors |= frontier
    assert "truth_recovery" not in ancestors and "select_optimum" in ancestors
    synth = _dry_run(tmp_path, {"campaign": {"source": "synthetic", "truth_file": missing}})
    assert synth.returncode != 0
    err = synth.stdout + synth.stderr
    assert "Missing input files for rule campaign_synthesize" in err and missing in err
    real = tmp_path / "real_campaign"
    real.mkdir()
    # an empty folder is refused before any job (the campaign is checked with the config) ...
    empty = _dry_run(tmp_path, {"campaign": {"source": str(real), "truth_file": missing}})
    assert empty.returncode != 0 and "manifest.yaml" in empty.stdout + empty.stderr
    # ... a valid measured campaign builds the DAG
    from conftest import write_valid_campaign

    write_valid_campaign(real)
    ok = _dry_run(tmp_path, {"campaign": {"source": str(real), "truth_file": missing}})
    assert ok.returncode == 0, (ok.stdout + ok.stderr)[-3000:]
    assert "campaign_synthesize" not in ok.stdout and "diagnose_run" in ok.stdout


def _smk(wd: Path, *args, configfiles=()):
    cmd = [sys.executable, "-m", "snakemake", "diagnose_run", *args, "-c1", "-s", str(REPO / "Snakefile"), "-d",
           str(wd), "--workflow-profile", "none", "--configfile", str(REPO / "config" / "config.yaml"),
           str(REPO / "config" / "quick.yaml"), *map(str, configfiles)]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=REPO)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout + out.stderr


def _planned_jobs(text: str) -> dict:
    m = re.search(r"Job stats:\n.*?\n-+\s+-+\n(.*?)\ntotal", text, re.S)
    return {} if m is None else {a: int(b) for a, b in re.findall(r"^(\w+)\s+(\d+)$", m.group(1), re.M)}


def test_separation_and_tie_break_keys_rerun_the_diagnosis_only(tmp_path):
    """diagnosis.separation and diagnosis.tie_break reach diagnose_run through its params:
    on a work directory whose every output of the quick DAG exists with Snakemake's
    provenance (``--touch --forceall`` on placeholder files, no job run), nothing is to
    be done with the same config, and a change of ``tie_break`` (method and
    max_candidates) or of ``separation.enabled`` plans exactly one job, diagnose_run,
    for "params have changed" (a rule that ignored the keys would plan nothing, one
    that hashed the whole config would plan every job)."""
    wd = tmp_path / "wd"
    listing = _smk(wd, "-n", "--forceall", "--summary")
    for line in listing.splitlines():
        cols = line.split("\t")
        if len(cols) < 5 or cols[0] == "output_file":
            continue
        f = wd / cols[0]
        if f.suffix == ".zarr" or cols[0].endswith("campaign/synthetic"):
            f.mkdir(parents=True, exist_ok=True)
        else:
            f.parent.mkdir(parents=True, exist_ok=True)
            f.touch()
    for _ in range(3):  # benchmark files are outputs the summary does not list
        _smk(wd, "--touch", "--forceall")
        plan = _smk(wd, "-n")
        missing = re.findall(r"Missing output files: (\S+)", plan)
        if not missing:
            break
        for f in missing:
            (wd / f).parent.mkdir(parents=True, exist_ok=True)
            (wd / f).touch()
    assert _planned_jobs(plan) == {} and "Nothing to be done" in plan, plan[-2000:]
    for k, change in enumerate(({"tie_break": {"method": "none", "max_candidates": 3}},
                                {"separation": {"enabled": False}})):
        o = tmp_path / f"change{k}.yaml"
        o.write_text(yaml.safe_dump({"diagnosis": {"n_seeds": 3, "max_evals": 4, "max_evals_shape": 4, **change}}))
        out = _smk(wd, "-n", configfiles=[o])
        assert _planned_jobs(out) == {"diagnose_run": 1}, (change, out[-2000:])
        assert "Params have changed" in out


def test_diagnose_command_refuses_a_bad_config_naming_the_key(tmp_path, capsys):
    """`mooredsim diagnose` validates the config first and names the offending key."""
    from mooredsim.diagnosis import add_effect, cli

    bad = tmp_path / "bad.yaml"
    bad.write_text("simulation:\n  dt_s: -1\n")
    rc = cli.main(["--config", str(REPO / "config" / "config.yaml"), str(bad), "--hydro", "x.nc",
                   "--campaign", str(tmp_path), "--out", str(tmp_path / "o")])
    assert rc == 2 and "dt_s" in capsys.readouterr().err
    assert add_effect.main is cli.add_effect_main  # the dispatcher's entry of `mooredsim add-effect`


def test_worker_pool_gives_the_serial_numbers_bit_for_bit(setup):
    """diagnose_run on the cores it is given: the model runs of a
    diagnosis sent to 2 worker processes (:func:`SG.worker_pool`) give the same
    features as the serial path, exactly (np.array_equal, tolerance 0), with and
    without the kept records, also for a copy of the setup with other seeds (how the
    truth and the calibration call it).  Every diagnosis number goes through
    simulate_features, so this is the whole parallel path.  Tiny case: 2 hours × 2
    seeds, 10-min records."""
    small = copy.copy(setup)
    small.seeds = setup.seeds[:2]
    small.cfg = copy.deepcopy(setup.cfg)
    small.cfg["simulation"]["duration_s"] = 600.0
    eff = {**setup.effects, "fender_coulomb_friction": {"mu": 0.5}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        rec1: dict = {}
        f1 = SG.simulate_features(small, eff, setup.sensor_cfg, records=rec1)
        with SG.worker_pool(small, 2) as ex:
            assert ex is not None
            rec2: dict = {}
            f2 = SG.simulate_features(small, eff, setup.sensor_cfg, records=rec2)
            other = copy.copy(small)  # a copy sharing the database (other seeds) uses the pool too
            other.seeds = [TRUTH_SEED]
            f3 = SG.simulate_features(other, eff, setup.sensor_cfg)
        f4 = SG.simulate_features(other, eff, setup.sensor_cfg)
    assert f1.dims == f2.dims and list(f1["feature"].values) == list(f2["feature"].values)
    assert np.array_equal(f1.values, f2.values, equal_nan=True)
    assert np.array_equal(f3.values, f4.values, equal_nan=True)
    assert sorted(rec1) == sorted(rec2)
    for h in rec1:
        assert sorted(rec1[h]) == sorted(rec2[h])
        for s in rec1[h]:
            assert np.array_equal(rec1[h][s].values, rec2[h][s].values, equal_nan=True)


def test_fender_coulomb_friction_is_a_builtin_effect():
    """The calibratable friction law of the fender_friction candidate is registered
    with the built-ins (effects.registry.BUILTIN_MODULES), so a config line written by
    `mooredsim add-effect fender_friction` resolves in a process that never imported the
    diagnosis (a catalog job): checked in a fresh interpreter, with its parameters
    validated (v_reg_ms must be a number)."""
    code = ("import sys; from mooredsim.effects import registry as r; "
            "p = r.resolve({'fender_coulomb_friction': {'mu': 0.4, 'v_reg_ms': 0.01}}); "
            "assert p[0][0].name == 'fender_coulomb_friction' and p[0][1]['mu'] == 0.4; "
            "assert 'mooredsim.diagnosis.run' not in sys.modules\n"
            "try:\n    r.resolve({'fender_coulomb_friction': {'v_reg_ms': 'x'}})\n"
            "except r.EffectError as e:\n    assert 'fender_coulomb_friction.v_reg_ms' in str(e); print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-2000:]


#: the synthetic campaign's IMU (config/truth.yaml): white noise per channel, SI /√Hz
TRUTH_IMU_NOISE = {"surge": 0.002, "sway": 0.002, "heave": 0.002, "roll": 2e-5, "pitch": 2e-5, "yaw": 2e-5,
                   "acc_x": 5e-4, "acc_y": 5e-4, "acc_z": 5e-4}


def test_instrument_noise_in_the_model_removes_the_acc_z_too_low_residual(setup, prepared):
    """No hidden effect, but the truth is measured by a noisy IMU (the synthetic
    campaign's densities).  A model compared without the instrument's noise finds acc_z
    in the moored_natural band several times too low (the measured energy there is the
    IMU's white noise) and says so; the model carrying the noise estimated from the
    measured records' own high-frequency floor (no figure given) matches it within the
    noise floor, the words do not blame the physics for it, and they say what the
    instrument explains.  (15-min records, 5 seeds: the moored_natural band has 6 Welch
    bins, so the ×2.4 deficit without the noise is z ≈ 1.5 there.)"""
    from mooredsim.campaign.instrument import band_noise_energy, chain_with_noise, instrument_noise
    from mooredsim.diagnosis import residuals as Z

    sc = SY.Scenario("none_noisy_imu", None, {}, {"noise_density": TRUTH_IMU_NOISE})
    eff, sen = sc.truth(setup.effects, setup.sensor_cfg)
    ms = copy.copy(setup)
    ms.seeds = [TRUTH_SEED]
    records: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        measured = SG.simulate_features(ms, eff, sen, records=records).isel(seed=0, drop=True)
    noise = instrument_noise(setup.sensor_cfg, None, {h: r[TRUTH_SEED] for h, r in records.items()})
    print("estimated / planted density:", {ch: (round(e["density"] / TRUTH_IMU_NOISE[ch], 3) if e["density"]
                                                else e["reasons"]) for ch, e in noise["estimate"].items()})
    assert set(noise["source"]["noise_density"].values()) == {"estimated"}
    assert abs(noise["noise_density"]["acc_z"] / 5e-4 - 1.0) < 0.1  # 15-min records: ~3 % per hour
    noisy = chain_with_noise(setup.sensor_cfg, noise)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        base_noisy = SG.simulate_features(setup, sensor_cfg=noisy)
    f = "acc_z|moored_natural"
    out = {}
    for label, base, sensor in (("without", prepared.baseline, setup.sensor_cfg), ("with", base_noisy, noisy)):
        sigma = Z.noise_scale(base)
        z = Z.residual_z(measured, base, sigma)
        rmap = Z.residual_map(z, measured, base, instrument=band_noise_energy(sensor, setup.bands), sigma=sigma)
        out[label] = (float(np.exp((measured.sel(feature=f) - base.mean("seed").sel(feature=f)).mean("hour"))),
                      float(z.sel(feature=f).median()), " ".join(W.describe_residual(rmap, setup.bands)), rmap)
    ratio0, z0, words0, _ = out["without"]
    ratio1, z1, words1, rmap1 = out["with"]
    print("acc_z|moored_natural measured/model energy: without noise %.2f (z %.2f), with %.2f (z %.2f)"
          % (ratio0, z0, ratio1, z1))
    assert ratio0 > 2.0 and z0 > 1.0, out["without"][:3]
    assert abs(np.log(ratio1)) < np.log(1.5) and abs(z1) < 2.0, out["with"][:3]
    assert not re.search(r"acc_z[^;]*moored_natural[^;]*too low", words1), words1
    # the instrument's floor of the cell is the estimated density over the band
    b = next(x for x in setup.bands if x.name == "moored_natural")
    e_ins = float(rmap1["instrument_energy"].sel(channel="acc_z", band="moored_natural"))
    assert e_ins == pytest.approx(noise["noise_density"]["acc_z"] ** 2 * (b.f_hi - b.f_lo), rel=1e-12)
    assert "estimated: surge" in W.instrument_sentence(rmap1, noise["source"])


def test_words_never_blame_the_physics_for_a_cell_within_the_instrument_noise():
    """A consistent 4× deficit (z = 6) in cells whose measured energy stands only 1 σ
    above the instrument's own noise is not said of the physics; the same deficit 10 σ
    above the instrument is; the instrument sentence names the cells it explains."""
    r = _rmap(6.0)
    r["above_instrument_z"] = xr.full_like(r["z"], 1.0)
    assert W.describe_residual(r) == []
    assert "surge, sway and heave in the infragravity band" in W.instrument_sentence(r)
    r["above_instrument_z"] = xr.full_like(r["z"], 10.0)
    assert W.describe_residual(r)[0].startswith("surge and sway energy in the infragravity band")
    assert W.instrument_sentence(r) == ""


def test_one_hour_no_effect_campaign_with_a_noisy_imu_is_matched_once_the_model_carries_the_noise(
        study_cfg, coarse_db):
    """The issue's case on 1-h records (hours A1, B1: the calm sea states where the ship
    barely accelerates; model = truth physics, first-order waves, slow drift, wind; 5
    seeds; the truth seed is not among them) measured by the synthetic campaign's IMU.
    Without the instrument's noise the model's acc_z energy in the moored_natural band
    is far too low (measured ≈ 70–150× the model there, z > 10) and the words blame the
    physics for it; with the noise estimated from the records (within 5 % of the planted
    densities on 1-h records) the cell is matched within the noise (|z| < 3, ratio within
    1.5), the words name no acc_z cell, and the joint error falls to the noise floor's
    order (< 2; it is ≈ 16 without)."""
    from mooredsim.campaign.instrument import band_noise_energy, chain_with_noise, instrument_noise
    from mooredsim.config.hours import hour_record, read_hours
    from mooredsim.diagnosis import residuals as Z

    cfg = copy.deepcopy(study_cfg)
    cfg["simulation"].update(ramp_s=60.0, effects={"first_order_waves": {}, "slow_drift": {}, "wind": {}})
    hours = [hour_record(r) for _, r in read_hours(cfg["hours_table"]).iterrows() if r["hour_id"] in ("A1", "B1")]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        su = DR.build_setup(cfg, coarse_db, hours, DR.catalog_row_for(cfg), seeds=DR.seeds_for(cfg, 5),
                            sensor_cfg={"gravity_leakage": False}, duration_s=3600.0)
        eff, sen = SY.Scenario("none_noisy_imu", None, {}, {"noise_density": TRUTH_IMU_NOISE}).truth(
            su.effects, su.sensor_cfg)
        ms = copy.copy(su)
        ms.seeds = [TRUTH_SEED]
        records: dict = {}
        measured = SG.simulate_features(ms, eff, sen, records=records).isel(seed=0, drop=True)
        noise = instrument_noise(su.sensor_cfg, None, {h: r[TRUTH_SEED] for h, r in records.items()})
        for ch, n in TRUTH_IMU_NOISE.items():
            assert abs(noise["noise_density"][ch] / n - 1.0) < 0.05, (ch, noise["estimate"][ch])
        noisy = chain_with_noise(su.sensor_cfg, noise)
        out = {}
        for label, sensor in (("without", su.sensor_cfg), ("with", noisy)):
            base = SG.simulate_features(su, sensor_cfg=sensor)
            sigma = Z.noise_scale(base)
            z = Z.residual_z(measured, base, sigma)
            rmap = Z.residual_map(z, measured, base, instrument=band_noise_energy(sensor, su.bands), sigma=sigma)
            f = "acc_z|moored_natural"
            ratio = np.exp((measured.sel(feature=f) - base.mean("seed").sel(feature=f)).values)
            out[label] = (ratio, z.sel(feature=f).values, Z.joint_error(z), " ".join(W.describe_residual(rmap, su.bands)))
    print({k: (np.round(v[0], 2), np.round(v[1], 2), round(v[2], 2)) for k, v in out.items()})
    r0, z0, e0, w0 = out["without"]
    r1, z1, e1, w1 = out["with"]
    assert np.all(r0 > 10.0) and np.all(z0 > 10.0) and e0 > 8.0, out["without"]
    assert re.search(r"acc_z[^;]*moored_natural[^;]*too low", w0), w0
    assert np.all(np.abs(np.log(r1)) < np.log(1.5)) and np.all(np.abs(z1) < 3.0), out["with"]
    assert e1 < 2.0 and "acc_z" not in w1, out["with"]
