"""The synthetic prototype campaign: made by the solver from the hidden truth, measured by
the IMU model, written in the campaign format, and isolated from calibration/diagnosis."""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from mooredsim.campaign.load import load_campaign
from mooredsim.campaign.synthesize import (TruthError, hidden_effect_skill, hidden_effects, load_truth,
                                           synthesize_campaign)

from conftest import dag_workdir

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def small(study_cfg):
    """Two hours, 30-min truth records, 30-min model runs, two model seeds."""
    cfg = copy.deepcopy(study_cfg)
    cfg["hours_subset"] = ["E1", "B1"]
    cfg["simulation"].update(duration_s=1800.0, ramp_s=120.0, seeds=[11, 23])
    cfg["analysis"]["segment_s"] = 300.0
    truth = load_truth(REPO / "config" / "truth.yaml")
    truth["record_duration_s"] = 1800.0
    return cfg, truth


def _low_band_energy(record, channel, f_max=1 / 30):
    from scipy.signal import welch

    x = record.sel(channel=channel).values
    f, p = welch(x - x.mean(), fs=5.0, nperseg=1500)
    return float(np.trapezoid(p[f < f_max], f[f < f_max]))


def test_default_truth_hides_one_effect_the_model_lacks(study_cfg):
    truth = load_truth(REPO / "config" / "truth.yaml")
    assert hidden_effects(study_cfg, truth) == ["free_long_waves"]
    assert truth["seed"] not in study_cfg["simulation"]["seeds"]
    # off the catalog grid: the truth's mooring is no catalog configuration
    from mooredsim.catalog.design import build_catalog, find_config
    with pytest.raises(LookupError):
        find_config(build_catalog(study_cfg), truth["mooring"])


def test_truth_file_errors_name_the_key(tmp_path):
    good = yaml.safe_load((REPO / "config" / "truth.yaml").read_text())
    bad = dict(good, colour="red")
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(TruthError, match=r"unknown key\(s\) \['colour'\]"):
        load_truth(tmp_path / "t.yaml")
    bad = {k: v for k, v in good.items() if k != "mooring"}
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(TruthError, match=r"missing key\(s\) \['mooring'\]"):
        load_truth(tmp_path / "t.yaml")
    bad = dict(good, sensor={"noise": 1})
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(TruthError, match="sensor has unknown key"):
        load_truth(tmp_path / "t.yaml")
    with pytest.raises(TruthError, match="does not exist"):
        load_truth(tmp_path / "none.yaml")


def test_synthetic_campaign_loads_clean_is_reproducible_and_carries_the_hidden_effect(small, coarse_db, tmp_path):
    cfg, truth = small
    s1 = synthesize_campaign(cfg, truth, coarse_db, tmp_path / "c1")
    synthesize_campaign(cfg, truth, coarse_db, tmp_path / "c2")
    assert sorted(s1["hours"]) == ["B1", "E1"] and s1["sampling_rate_hz"] == pytest.approx(10.0)
    camp = load_campaign(tmp_path / "c1", cfg["simulation"]["dt_s"], min_duration_s=1500.0,
                         lpp_m=cfg["ship"]["lpp_m"])
    # clean: no error and no warning of the plausibility checks (dead, gravity, scale, heading…)
    assert [str(p) for p in camp.problems if p.severity != "note"] == []
    rec = camp.records["E1"]
    assert rec.sizes["channel"] == 9
    assert float(rec["time"][1] - rec["time"][0]) == pytest.approx(0.2)
    assert rec.sizes["time"] == pytest.approx(1800 / 0.2, abs=2)
    # bit-identical from the same truth
    again = load_campaign(tmp_path / "c2", cfg["simulation"]["dt_s"], min_duration_s=1500.0)
    np.testing.assert_array_equal(rec.values, again.records["E1"].values)
    # the hidden effect is in the data: the same truth (same seed, so the first-order sea,
    # drift and gusts are identical) without free long waves has markedly less surge energy
    # below 1/30 Hz, the infragravity band (measured: 1.7x on E1 with 30-min records)
    plain = copy.deepcopy(truth)
    del plain["effects"]["free_long_waves"]
    synthesize_campaign(cfg, plain, coarse_db, tmp_path / "c3")
    no_ig = load_campaign(tmp_path / "c3", cfg["simulation"]["dt_s"], min_duration_s=1500.0)
    ratio = _low_band_energy(rec, "surge") / _low_band_energy(no_ig.records["E1"], "surge")
    assert ratio > 1.3, ratio


def test_hidden_effect_visibly_lowers_the_spectral_skill(small, coarse_db, tmp_path):
    """Through the two rules' functions: the synthesis (no model effects passed), then the
    summary with the model's configuration: "without" runs the model's own effects (the
    truth's minus the hidden one), "with" adds the hidden one, and the skill rises."""
    import json

    from mooredsim.campaign.synthesize import campaign_summary_file, synthesize_campaign_files
    from mooredsim.hydro import save_database

    cfg, truth = small
    (tmp_path / "truth.yaml").write_text(yaml.safe_dump(truth))
    save_database(coarse_db, tmp_path / "db.nc")
    # the synthesis rule gets none of the model's effects, sensor chain or analysis settings
    synthesis_cfg = {k: copy.deepcopy(v) for k, v in cfg.items() if k not in ("analysis", "campaign")}
    del synthesis_cfg["simulation"]["effects"]
    synthesize_campaign_files(synthesis_cfg, tmp_path / "truth.yaml", tmp_path / "db.nc", tmp_path / "c",
                              tmp_path / "synthesis.json")
    model_cfg = copy.deepcopy(cfg)
    model_cfg["campaign"].update(min_duration_s=1500.0, check_hours=["E1", "B1"])
    campaign_summary_file(model_cfg, tmp_path / "truth.yaml", tmp_path / "db.nc", tmp_path / "c",
                          tmp_path / "synthesis.json", tmp_path / "campaign.json")
    summary = json.loads((tmp_path / "campaign.json").read_text())
    assert summary["hidden_effects"] == ["free_long_waves"] and summary["n_hours"] == 2
    r = summary["hidden_effect_skill"]
    model_effects = sorted(cfg["simulation"]["effects"])
    assert model_effects and set(model_effects) < set(truth["effects"])
    assert r["variants"] == {"without": model_effects, "with": sorted(model_effects + ["free_long_waves"])}, r
    # the bug this guards against: "without" scored with no physics at all
    emptied = copy.deepcopy(model_cfg)
    emptied["simulation"]["effects"] = {}
    with pytest.raises(ValueError, match="share no effect with the truth"):
        hidden_effect_skill(emptied, truth, coarse_db, {}, ["E1"])
    # the truth's own mooring scores better once the missing effect is added: CORR up,
    # nRMSE down (the time-domain BHA sits at its noise floor for 30-min records)
    assert r["mean_corr_joint_with"] > r["mean_corr_joint_without"] + 0.05, r
    # nRMSE 2.51 with against 2.75 without on the coarse database (the CORR margin above is
    # the visible part; nRMSE must fall too)
    assert r["mean_nrmse_joint_with"] < 0.95 * r["mean_nrmse_joint_without"], r


def _filegraph_inputs(args=()):
    """{rule: [input files]} from `snakemake --filegraph` (the DAG's file view)."""
    out = subprocess.run([sys.executable, "-m", "snakemake", "--filegraph", *args, "-s", str(REPO / "Snakefile"),
                          "-d", str(dag_workdir()), "--workflow-profile", "none"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rules = {}
    for block in out.split("label=<")[1:]:
        name = re.search(r'<font point-size="18">([^<]+)</font>', block).group(1)
        inputs = block.split("&#8618; input")[1].split("output &rarr;")[0] if "&#8618; input" in block else ""
        rules[name] = re.findall(r'<font face="monospace">([^<]+)</font>', inputs)
    return rules


def _walk(obj):
    """Every leaf of a params value; for a function, the names and constants of its code."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield str(k)
            yield from _walk(v)
    elif isinstance(obj, (list, tuple, set)):
        for v in obj:
            yield from _walk(v)
    elif callable(obj) and hasattr(obj, "__code__"):
        yield from (str(c) for c in (*obj.__code__.co_names, *obj.__code__.co_consts))
    else:
        yield str(obj)


def test_no_calibration_or_diagnosis_rule_reads_the_truth():
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    truth = str((REPO / "config" / "truth.yaml").resolve())
    allowed = {"campaign_synthesize", "campaign_summary", "truth_recovery"}
    # 1. the concrete DAG: which jobs have the truth file among their inputs
    rules = _filegraph_inputs()
    assert truth in rules["campaign_synthesize"]
    readers = {r for r, ins in rules.items() if any(Path(i).name == "truth.yaml" for i in ins)}
    assert readers <= allowed, readers
    # 2. no rule passes the truth (or the campaign config that names it) as a parameter
    with SnakemakeApi(OutputSettings(quiet=set())) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=REPO / "Snakefile",
                          workdir=dag_workdir())._workflow
        for rule in wf.rules:
            if rule.name in allowed:
                continue
            leaves = list(_walk(dict(rule.params.items())))
            assert not any("truth" in leaf for leaf in leaves), rule.name
    # 3. no script reaches around the DAG through the global config (where the path lives)
    for script in (REPO / "scripts").glob("*.py"):
        assert "snakemake.config" not in script.read_text(), script.name


def test_the_campaign_summary_scores_with_the_models_effects_and_the_synthesis_without():
    """The workflow's wiring: campaign_summary (hidden_effect_skill) gets the model's
    simulation.effects as configured, campaign_synthesize none of them (the truth runs
    with its own, and a model change must not remake the campaign)."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    from mooredsim.config import load_config

    effects = load_config(REPO / "config" / "config.yaml")["simulation"]["effects"]
    assert effects
    with SnakemakeApi(OutputSettings(quiet=set())) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=REPO / "Snakefile",
                          workdir=dag_workdir())._workflow
        rules = {r.name: r for r in wf.rules}
        check = rules["campaign_summary"].params.physics
        synth = rules["campaign_synthesize"].params.physics
    assert check["simulation"]["effects"] == effects
    assert "effects" not in synth["simulation"] and "user_effect_modules" not in synth["simulation"]
    assert "analysis" not in synth and "campaign" not in synth
    assert check["analysis"] and check["campaign"]["sensor"] is not None
