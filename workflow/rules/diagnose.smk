# The diagnose stage: where the model fails (band × channel × hour residual map in
# noise-floor units), which physical effect is missing (candidate signatures computed
# by the solver, a detection test first), its calibration, and the skill history
# of this run's model versions.  Method: docs/diagnosis.md.  The diagnosis reads the
# campaign folder only: never campaign.truth_file.  Every file the rule reads is one of its
# inputs and every file it writes one of its outputs (tests/test_workflow_declared_io.py):
# the history across runs is built outside the workflow by `mooredsim diagnosis-history`.

DIAGNOSE_CAMPAIGN_DIR = (res("campaign", "synthetic") if config["campaign"]["source"] == "synthetic"
                         else config["campaign"]["source"])
DIAGNOSE_HAS_CAMPAIGN = config["campaign"]["source"] != "synthetic" or "campaign" in {r.name for r in workflow.rules}
# the model: the configuration sections a solver run reads (not campaign/operability)
DIAGNOSE_MODEL = {k: v for k, v in config.items()
                  if k in ("constants", "ship", "berth", "hydro", "simulation", "analysis", "mooring",
                           "catalog", "events", "hours_table")}
# the instrument chain the model output passes through (never the truth file)
DIAGNOSE_MODEL["campaign"] = {"sensor": config["campaign"].get("sensor", {})}
from mooredsim.catalog.jobs import table_files as _diagnose_table_files

DIAGNOSE_TABLES = _diagnose_table_files(DIAGNOSE_MODEL)
# the diagnosed mooring: the calibrated optimum when the select stage runs, else Opt. 1
DIAGNOSE_INPUTS = {"database": res("hydro", "hydrodb.nc"), "campaign": DIAGNOSE_CAMPAIGN_DIR,
                   "tables": DIAGNOSE_TABLES}
if (bool(globals().get("SKILL_HAS_CAMPAIGN", False)) and "select_optimum" in {r.name for r in workflow.rules}
        and config.get("diagnosis", {}).get("catalog_config_id") is None):
    DIAGNOSE_INPUTS["optimum"] = res("select", "optimum.json")


rule diagnose_run:
    input:
        **DIAGNOSE_INPUTS,
    output:
        summary=summary("diagnose"),
        residual_map=res("diagnosis", "residual_map.nc"),
        residual_table=res("diagnosis", "residual_table.csv"),
        ranking=res("diagnosis", "ranking.csv"),
        signatures=res("diagnosis", "signatures.nc"),
        details=res("diagnosis", "diagnosis.json"),
        text=res("diagnosis", "diagnosis.txt"),
        history=res("diagnosis", "history.csv"),  # the ledger of this run's model versions
        bha_deficits=res("diagnosis", "bha_deficits.nc"),
        bha_table=res("diagnosis", "bha_deficits.csv"),
        fig_map=report(res("diagnosis", "residual_map.png"), category="Diagnosis"),
        fig_ranking=report(res("diagnosis", "ranking.png"), category="Diagnosis"),
        fig_history=report(res("diagnosis", "history.png"), category="Diagnosis"),
    log:
        log_path("diagnosis", "diagnose.log"),
    benchmark:
        log_path("diagnosis", "diagnose.benchmark.tsv")
    params:
        model=DIAGNOSE_MODEL,
        # every diagnosis setting, incl. separation {enabled, alpha} and tie_break
        # {method, max_candidates}: a change reruns this rule only
        diagnosis=config.get("diagnosis", {}),
        outdir=lambda w, output: os.path.dirname(output.residual_map),
        version=model_version("hydro", "forcing", "solver", "analysis", "campaign", "diagnosis"),
    # the model runs go to `threads` worker processes (bounded by --cores); the numbers
    # do not depend on it (mooredsim.diagnosis.signatures.worker_pool)
    threads: 2
    resources:
        mem_mb=2000,
        runtime=120,
    message:
        "diagnosis of the model against the campaign → {output.summary}"
    script:
        "../../scripts/diagnose_run.py"


rule diagnose:
    input:
        summary("diagnose"),


if DIAGNOSE_HAS_CAMPAIGN:
    ALL_TARGETS.append(summary("diagnose"))
