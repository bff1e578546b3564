"""The catalog → skill → select → validate workflow, as Snakemake sees and runs it.

Fast checks (dry runs and the job plan): the full default holds 108 catalog jobs that
partition the 648 configurations; under ``protocol: paper`` only the jobs of the
non-primary events read the sub-catalog; the synthetic truth file is an input of the
reporting rule ``truth_recovery`` and of no other rule (parsed from ``--filegraph``).

Slow end-to-end checks (``-m slow``).  (a) The quick overlay with three markedly different
configurations (0, 310, 647) run on a synthetic campaign made from configuration 310
(Table 4's Opt. 1) with a seed the model does not use; asserts on the stores, the skill table, the selection (the truth is
recovered: rank 1), the validation, and the rerun plans of ``snakemake -n`` after
(1) an analysis-only change, (2) a physics change, (3) one catalog row edited.
(b) ``protocol: paper`` run end to end on the quick overlay with one hour of events A
and C added: it runs only what the paper ran — every configuration on E, the
sub-catalog only on A and C, the optimum (and its comparison scenarios) only on B —
checked on the stores, the excitation jobs and the executed job counts.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from conftest import run_snakemake, write_valid_campaign
from mooredsim.catalog import jobs
from mooredsim.config import load_config

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config" / "config.yaml"
QUICK = REPO / "config" / "quick.yaml"
TARGETS = ["catalog", "skill", "select", "validate"]


def job_counts(stdout: str) -> dict[str, int]:
    """Rule → job count from the 'Job stats' table of a Snakemake (dry) run."""
    m = re.search(r"Job stats:\n.*?\n-+\s+-+\n(.*?)\n\s*total\s+\d+", stdout, re.S)
    if not m:
        return {}
    out = {}
    for line in m.group(1).splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            out[parts[0]] = int(parts[1])
    return out


def filegraph_inputs(dot: str) -> dict[str, set[str]]:
    """Rule → its input files, from ``snakemake --filegraph`` (dot with HTML labels)."""
    out: dict[str, set[str]] = {}
    for block in re.split(r"\n\d+ \[ shape=none", dot)[1:]:
        rule = re.search(r'<font point-size="18">([^<]+)</font>', block).group(1)
        inp = block.split("&#8618; input", 1)[1].split("output &rarr;", 1)[0] if "&#8618; input" in block else ""
        out.setdefault(rule, set()).update(re.findall(r'<font face="monospace">([^<]+)</font>', inp))
    return out


def _overlay(tmp: Path, data: dict) -> Path:
    p = tmp / "overlay.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))  # level order defines config_id
    return p


def test_full_default_plan_has_108_jobs_partitioning_the_648_configurations():
    cfg = load_config(CONFIG, base_dir=REPO)
    plan = jobs.CatalogPlan(cfg)
    assert list(plan.phases) == ["all"]
    chunks = plan.phases["all"].chunks
    assert len(chunks) == 108 and all(len(rows) == 6 for rows in chunks.values())
    ids = [r["config_id"] for rows in chunks.values() for r in rows]
    assert sorted(ids) == list(range(648)) and len(ids) == 648
    assert len(plan.phases["all"].hours) == 32
    assert plan.calibration_events == ["A", "C", "D", "E"] and plan.validation_event == "B"


def test_paper_protocol_runs_the_subcatalog_phase_from_the_selection_table(tmp_path):
    write_valid_campaign(tmp_path / "camp")  # a measured campaign is checked with the config
    over = _overlay(tmp_path, {"campaign": {"source": str(tmp_path / "camp"), "protocol": "paper"},
                               "hours_subset": ["A1", "C1", "E1", "E2", "B1"]})
    cfg = load_config(CONFIG, QUICK, over, base_dir=REPO)
    plan = jobs.CatalogPlan(cfg)
    assert list(plan.phases) == ["E", "AC"]
    assert not plan.phases["E"].needs_subcatalog and plan.phases["AC"].needs_subcatalog
    assert {h["event"] for h in plan.phases["E"].hours} == {"E"}
    assert {h["event"] for h in plan.phases["AC"].hours} == {"A", "C"}  # B (validation) in no phase
    kw = {"hydro": "h.nc", "tables": [], "members": "subcatalog.csv"}
    assert "members" not in plan.job_inputs("E", **kw)
    assert plan.job_inputs("AC", **kw)["members"] == "subcatalog.csv"
    dry = run_snakemake(TARGETS + ["-n"], tmp_path, configfiles=[CONFIG, QUICK, over]).stdout
    counts = job_counts(dry)
    assert counts["catalog_job"] == 2  # one chunk (3 configurations) × phases E and AC
    assert counts["skill_tables"] == 2  # primary (E, for the sub-catalog) and all


def test_truth_file_is_an_input_of_the_truth_recovery_rule_only(tmp_path):
    write_valid_campaign(tmp_path / "camp")  # a measured campaign is checked with the config
    truth = tmp_path / "truth.yaml"
    truth.write_text(yaml.safe_dump({"mooring": {"L7": {"pretension_kN": 180}}}))
    over = _overlay(tmp_path, {"campaign": {"source": str(tmp_path / "camp"), "truth_file": str(truth)}})
    dot = run_snakemake(["all", "--filegraph"], tmp_path, configfiles=[CONFIG, QUICK, over]).stdout
    inputs = filegraph_inputs(dot)
    readers = sorted(r for r, files in inputs.items() if str(truth) in files)
    assert readers == ["truth_recovery"]
    # input functions are shown unevaluated in the rule graph; the job-level check on
    # the executed DAG is test_e2e_truth_is_read_only_by_truth_recovery
    # the graph does contain the calibration rules (the check is not vacuous)
    assert {"catalog_job", "skill_tables", "select_subcatalog", "select_optimum"} <= set(inputs)


# --- end to end ------------------------------------------------------------------------

# the first and last configurations of the factor design (every factor at its first /
# last level) and the truth, Table 4's Opt. 1; chunks of 2: [0, 310], [647]
SUBSET = [0, 310, 647]
TRUTH_ID = 310
TRUTH_SEED = 5


def _synthetic_campaign(folder: Path, hydro_path: Path, configfiles=(CONFIG, QUICK)) -> None:
    """Measurements made by the model itself: configuration 310 with a seed (5) the
    catalog does not use, on the selected hours of ``configfiles`` (default: the quick
    overlay's), through the same deterministic sensor chain, written in the campaign
    format (600-s records)."""
    from mooredsim.campaign import write_campaign
    from mooredsim.campaign.chain import model_record
    from mooredsim.catalog.regenerate import find_hour, find_row
    from mooredsim.config.hours import selected_hours

    cfg = load_config(*configfiles, base_dir=REPO)
    hours = selected_hours(cfg)
    shutil.rmtree(folder)  # the placeholder campaign the configuration was checked with
    phys = jobs.physics_config(cfg)
    recs = {h: model_record(jobs.simulate_run(phys, str(hydro_path), find_row(cfg, TRUTH_ID),
                                              find_hour(cfg, h), TRUTH_SEED), cfg["campaign"]["sensor"])
            for h in hours["hour_id"]}
    manifest = {"format_version": 1, "ship": {"name": "Volcán del Teide"}, "berth": {"name": "Berth 3"},
                "sensor": {"position_ship_m": cfg["ship"]["sensor_ship_m"], "sampling_rate_hz": 5.0},
                "time_zone": "UTC", "provenance": f"synthetic: configuration {TRUTH_ID}, seed {TRUTH_SEED}"}
    write_campaign(folder, manifest, hours, recs)


@pytest.fixture(scope="module")
def e2e(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("catalog_e2e")
    spec = yaml.safe_load(CONFIG.read_text())["catalog"]["reference"]["opt1"]
    (tmp / "truth.yaml").write_text(yaml.safe_dump({"mooring": spec}))
    write_valid_campaign(tmp / "campaign")  # placeholder until the hydro database exists
    base = {"campaign": {"source": str(tmp / "campaign"), "truth_file": str(tmp / "truth.yaml"),
                         "min_duration_s": 500.0},
            "catalog": {"subset": SUBSET, "chunk_size": 2}}
    over = _overlay(tmp, base)
    cfgs = [CONFIG, QUICK, over]
    # the quick hydro database, by the workflow itself; the measurements are then made
    # with it, and the stages under test run on it
    run_snakemake(["hydro_database", "--cores", "2"], tmp, configfiles=cfgs, timeout=1500)
    _synthetic_campaign(tmp / "campaign", tmp / "results_quick" / "hydro" / "hydrodb.nc")
    proc = run_snakemake(TARGETS + ["--cores", "2"], tmp, configfiles=cfgs, timeout=1500)
    return {"dir": tmp, "over": over, "base": base, "log": proc.stdout + proc.stderr}


def _json(path: Path) -> dict:
    return json.loads(path.read_text())


@pytest.mark.slow
def test_e2e_stores_hold_every_run_summary_without_time_series(e2e):
    res = e2e["dir"] / "results_quick"
    cat = _json(res / "summary" / "catalog.json")
    assert (cat["n_jobs"], cat["n_configs"], cat["n_runs"], cat["n_failed_runs"]) == (2, 3, 3 * 3 * 1, 0)
    st = xr.open_zarr(res / "catalog" / "all" / "c000.zarr")
    assert st["config"].values.tolist() == [0, 310]
    assert "time" not in st.dims and st["pdf"].dtype == np.float32
    assert {"pdf", "spectrum", "A_s", "A_max", "T_s", "T_max", "line_tension_max", "fender_reaction_max",
            "line_broken", "line_broken_time", "failed"} <= set(st.data_vars)
    assert st.sizes["series"] == 27 and st.sizes["channel"] == 9
    assert cat["store_bytes_total"] < 2e6
    # job costs from the stores' attributes (catalog_job has no benchmark: file)
    assert cat["job_max_rss_mb_max"] > 50 and cat["job_wall_s_max"] > 0
    assert not list((res / "logs" / "catalog" / "all").glob("*.benchmark.tsv"))


@pytest.mark.slow
def test_e2e_skill_selection_recovers_the_truth_and_validates(e2e):
    res = e2e["dir"] / "results_quick"
    table = pd.read_csv(res / "skill" / "all" / "skill.csv")
    assert len(table) == 3 * 3 and table["joint_bha"].between(0, 1).all()
    skill = _json(res / "summary" / "skill.json")
    assert skill["n_cells_scored"] == 9
    sel = _json(res / "summary" / "select.json")
    rec = sel["truth_recovery"]
    assert rec["truth_nearest_config_id"] == TRUTH_ID and rec["truth_in_catalog"]
    assert rec["truth_nearest_in_subcatalog"] and rec["truth_nearest_rank"] == 1
    assert sel["optimum_config_id"] == TRUTH_ID and 1 <= sel["subcatalog_size"] <= 3
    t4 = pd.read_csv(res / "select" / "table4_ranges.csv").set_index("target")
    assert float(t4.loc["L7", "pretension_kN_optimum"]) == 180.0  # Opt. 1 of Table 4
    val = _json(res / "summary" / "validate.json")
    assert val["optimum_config_id"] == TRUTH_ID
    assert val["baseline_vs_catalog_max_abs_diff_joint_bha"] == 0.0  # same runs, same scores
    assert set(val["scenarios_mean_per_event"]) == {"B", "E"}
    for fig in ("select/fig6_scatter.png", "validate/fig7_optimum_scatter.png", "validate/fig8_scenarios_scatter.png"):
        assert (res / fig).stat().st_size > 10_000


@pytest.mark.slow
def test_e2e_compare_reproduces_the_skill_table(e2e, tmp_path):
    """`mooredsim compare` of a campaign hour and the regenerated catalog runs of every
    stored configuration of that hour: BHA, nRMSE, CORR (per item and joint) equal the
    workflow's skill.nc to 1e-9 — real solver runs, real stores, the workflow's configs."""
    from mooredsim.analysis import cli
    from mooredsim.catalog.regenerate import regenerate_to_file

    res = e2e["dir"] / "results_quick"
    cfgs = [str(CONFIG), str(QUICK), str(e2e["over"])]
    skill = xr.load_dataset(res / "skill" / "all" / "skill.nc")
    forcing = pd.read_csv(e2e["dir"] / "campaign" / "forcing.csv")
    hour = "E1"
    motion = e2e["dir"] / "campaign" / forcing.set_index("hour_id").loc[hour, "motion_file"]
    seeds = load_config(*cfgs, base_dir=REPO)["simulation"]["seeds"]
    for cid in SUBSET:
        runs = [regenerate_to_file(cfgs, cid, hour, s, tmp_path / f"run_{cid}_{s}.nc", base_dir=REPO,
                                   hydro_path=res / "hydro" / "hydrodb.nc") for s in seeds]
        out = tmp_path / f"cmp_{cid}"
        assert cli.main(["--measured", str(motion), "--model", *map(str, runs), "--out", str(out), "--config", *cfgs,
                         "--base-dir", str(REPO), "--sampling-rate-hz", "5", "--no-figures"]) == 0
        sc = xr.load_dataset(out / "scores.nc")
        cell = skill.sel(config=cid, hour=hour)
        for a, b in (("joint_bha", "bha_joint"), ("joint_nrmse", "nrmse_joint"), ("joint_corr", "corr_joint"),
                     ("bha", "bha"), ("nrmse", "nrmse"), ("corr", "corr")):
            np.testing.assert_allclose(sc[b].values, cell[a].values, rtol=0, atol=1e-9, err_msg=f"{cid} {a}")


@pytest.mark.slow
def test_e2e_truth_is_read_only_by_truth_recovery(e2e):
    """Job level: every output of the executed DAG with the input files of its job."""
    out = run_snakemake(TARGETS + ["--detailed-summary"], e2e["dir"],
                        configfiles=[CONFIG, QUICK, e2e["over"]]).stdout
    truth = str(e2e["dir"] / "truth.yaml")
    rows = [line.split("\t") for line in out.splitlines() if line.count("\t") >= 6]
    header, rows = rows[0], rows[1:]
    rule_i, inp_i = header.index("rule"), header.index("input-file(s)")
    readers = {r[rule_i] for r in rows if truth in r[inp_i].split(",")}
    assert readers == {"truth_recovery"}
    assert {"catalog_job", "skill_tables", "select_optimum", "validate_scenarios"} <= {r[rule_i] for r in rows}


@pytest.mark.slow
def test_e2e_rerun_plans(e2e, tmp_path):
    work = tmp_path / "copy"
    shutil.copytree(e2e["dir"], work, symlinks=True)
    cfgs = [CONFIG, QUICK]
    base = e2e["base"]
    # nothing to do on the copied outputs
    same = _overlay(work, base)
    assert job_counts(run_snakemake(TARGETS + ["-n"], work, configfiles=cfgs + [same]).stdout) == {}
    # (1) the comparison band (an analysis parameter the stores do not depend on)
    over = _overlay(work, {**base, "analysis": {"f_max_hz": 0.30}})
    plan = job_counts(run_snakemake(TARGETS + ["-n"], work, configfiles=cfgs + [over]).stdout)
    # the stores stay; skill and every later rule rerun (the scenario runs hang on the
    # optimum, which the new scores may move)
    assert "catalog_job" not in plan and "hydro_database" not in plan and "catalog_forcing" not in plan
    assert plan.get("skill_tables") == 1 and plan.get("skill_measured") == 1
    assert {"select_subcatalog", "select_optimum", "validate_scores", "validate_figures"} <= set(plan)
    # (2) a physics setting reruns every solver job it affects
    over = _overlay(work, {**base, "simulation": {"ramp_s": 50.0}})
    plan = job_counts(run_snakemake(TARGETS + ["-n"], work, configfiles=cfgs + [over]).stdout)
    assert plan.get("catalog_job") == 2 and plan.get("validate_scenarios") == 1 and "hydro_database" not in plan
    assert plan.get("catalog_forcing") == 3  # the excitation of each of the 3 hours, once
    # (3) one catalog row edited: config 647 is the only one of the subset at level
    # "lowered" of the hanging-fender factor (ids ≡ 2 mod 3), alone in chunk c001
    factors = yaml.safe_load(CONFIG.read_text())["catalog"]["factors"]
    z = next(f for f in factors if f["name"] == "z_hanging")
    z["levels"]["lowered"] = {"F01": -0.4, "F04": -0.5}
    over = _overlay(work, {**base, "catalog": {**base["catalog"], "factors": factors}})
    out = run_snakemake(TARGETS + ["-n"], work, configfiles=cfgs + [over]).stdout
    assert job_counts(out).get("catalog_job") == 1 and "catalog_forcing" not in job_counts(out)
    assert "results_quick/catalog/all/c001.zarr" in out and "results_quick/catalog/all/c000.zarr" not in out


# --- protocol: paper, end to end ------------------------------------------------------

PAPER_HOURS = ["A1", "C1", "E1", "E2", "B1"]


@pytest.mark.slow
def test_e2e_paper_protocol_runs_only_what_the_paper_ran(tmp_path):
    write_valid_campaign(tmp_path / "campaign")  # placeholder until the hydro database exists
    over = _overlay(tmp_path, {"campaign": {"source": str(tmp_path / "campaign"), "truth_file": None,
                                            "min_duration_s": 500.0, "protocol": "paper"},
                               "hours_subset": PAPER_HOURS, "catalog": {"subset": SUBSET, "chunk_size": 2}})
    cfgs = [CONFIG, QUICK, over]
    run_snakemake(["hydro_database", "--cores", "2"], tmp_path, configfiles=cfgs, timeout=1500)
    res = tmp_path / "results_quick"
    _synthetic_campaign(tmp_path / "campaign", res / "hydro" / "hydrodb.nc", cfgs)
    proc = run_snakemake(TARGETS + ["--cores", "2"], tmp_path, configfiles=cfgs, timeout=1500)
    counts = job_counts(proc.stdout + proc.stderr)
    # E: 2 chunks of all configurations; AC: the same 2 chunks restricted to the members
    assert counts["catalog_job"] == 4 and counts["catalog_forcing"] == 4, counts
    assert counts["skill_tables"] == 2 and counts["validate_scenarios"] == 1, counts
    members = set(pd.read_csv(res / "select" / "subcatalog.csv")["config_id"].astype(int))
    assert members and members <= set(SUBSET)
    e = [xr.open_zarr(res / "catalog" / "E" / f"c00{i}.zarr") for i in (0, 1)]
    assert sorted(int(c) for st in e for c in st["config"].values) == SUBSET  # all 648 → all of the subset
    assert all(st["hour"].values.tolist() == ["E1", "E2"] for st in e)
    ac = [xr.open_zarr(res / "catalog" / "AC" / f"c00{i}.zarr") for i in (0, 1)]
    assert {int(c) for st in ac for c in st["config"].values} == members  # only the sub-catalog on A, C
    assert all(st["hour"].values.tolist() == ["A1", "C1"] for st in ac if st.sizes["config"])
    assert not (res / "catalog" / "all").exists()
    # B only in the validation runs, for the optimum
    opt = _json(res / "select" / "optimum.json")["optimum_config_id"]
    assert opt in members
    val = xr.open_zarr(res / "validate" / "scenarios.zarr")
    assert "B1" in val["hour"].values.tolist() and val.attrs.get("optimum_config_id", opt) == opt
    # one excitation per hour the catalog runs, none for the validation event
    # (the logs of the catalog_forcing jobs; index.log is the catalog_forcing_index rule's)
    logs = sorted(p.stem for p in (res / "logs" / "catalog" / "forcing").glob("*.log") if p.stem != "index")
    assert logs == ["A1", "C1", "E1", "E2"]
    assert sorted(p.stem for p in (res / "catalog" / "forcing").glob("*.nc")) == logs
    sel = _json(res / "summary" / "select.json")
    assert sel["subcatalog_size"] == len(members)
