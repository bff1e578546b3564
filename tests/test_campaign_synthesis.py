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
    s2 = synthesize_campaign(cfg, truth, coarse_db, tmp_path / "c2")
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
    cfg, truth = small
    synthesize_campaign(cfg, truth, coarse_db, tmp_path / "c")
    camp = load_campaign(tmp_path / "c", cfg["simulation"]["dt_s"], min_duration_s=1500.0)
    r = hidden_effect_skill(cfg, truth, coarse_db, camp.records, ["E1", "B1"])
    # the truth's own mooring scores better once the missing effect is added: CORR up,
    # nRMSE down (the time-domain BHA sits at its noise floor for 30-min records)
    assert r["mean_corr_joint_with"] > r["mean_corr_joint_without"] + 0.05, r
    assert r["mean_nrmse_joint_with"] < 0.9 * r["mean_nrmse_joint_without"], r


def _filegraph_inputs(args=()):
    """{rule: [input files]} from `snakemake --filegraph` (the DAG's file view)."""
    out = subprocess.run([sys.executable, "-m", "snakemake", "--filegraph", *args, "-s", str(REPO / "Snakefile"),
                          "-d", str(REPO), "--workflow-profile", "none"],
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
    allowed = {"campaign_synthesize", "truth_recovery"}
    # 1. the concrete DAG: which jobs have the truth file among their inputs
    rules = _filegraph_inputs()
    assert truth in rules["campaign_synthesize"]
    readers = {r for r, ins in rules.items() if any(Path(i).name == "truth.yaml" for i in ins)}
    assert readers <= allowed, readers
    # 2. no rule passes the truth (or the campaign config that names it) as a parameter
    with SnakemakeApi(OutputSettings(quiet=set())) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=REPO / "Snakefile",
                          workdir=REPO)._workflow
        for rule in wf.rules:
            if rule.name in allowed:
                continue
            leaves = list(_walk(dict(rule.params.items())))
            assert not any("truth" in leaf for leaf in leaves), rule.name
    # 3. no script reaches around the DAG through the global config (where the path lives)
    for script in (REPO / "scripts").glob("*.py"):
        assert "snakemake.config" not in script.read_text(), script.name
