# The skill stage: the measured records summarised once per hour with the analysis
# settings, then every stored (configuration, hour) scored against them (joint BHA,
# joint nRMSE, joint CORR, per-series/per-channel scores) with the seed noise floor.
# Tables: results/skill/<scope>/skill.{nc,csv}, noise_floor.csv; docs/catalog.md.

# The measured campaign: a folder in the format of docs/measurements.md.  With
# `campaign.source: synthetic` it is the output of the campaign stage.
SKILL_CAMPAIGN_DIR = (res("campaign", "synthetic") if config["campaign"]["source"] == "synthetic"
                      else config["campaign"]["source"])
# Without measurements (synthetic source and no campaign stage in this version) the
# skill, select and validate stages stay out of `all` (their targets still exist).
SKILL_HAS_CAMPAIGN = config["campaign"]["source"] != "synthetic" or "campaign" in {r.name for r in workflow.rules}
# scopes of skill tables: "all" (every store) and, under protocol paper, "primary"
# (the stores of the calibration event alone, from which the sub-catalog is drawn)
SKILL_SCOPES = {"all": list(CATALOG_PLAN.phases)}
if CATALOG_PLAN.protocol == "paper":
    SKILL_SCOPES["primary"] = [CATALOG_PLAN.primary_phase]
SKILL_PRIMARY_SCOPE = "primary" if CATALOG_PLAN.protocol == "paper" else "all"


rule skill_measured:
    input:
        campaign=SKILL_CAMPAIGN_DIR,
    output:
        summaries=res("skill", "measured_summaries.nc"),
    log:
        log_path("skill", "skill_measured.log"),
    benchmark:
        log_path("skill", "skill_measured.benchmark.tsv")
    params:
        analysis=config["analysis"],
        dt_s=config["simulation"]["dt_s"],
        max_gap_s=config["campaign"]["max_gap_s"],
        min_duration_s=config["campaign"]["min_duration_s"],
        version=model_version("analysis", "campaign"),
    resources:
        mem_mb=1000,
        runtime=10,
    # ahead of the catalog jobs once the campaign exists: skill_tables, which waits
    # for it and for the last store, then starts as soon as that store is written
    priority: 10
    message:
        "summaries of the measured records, one per berthing hour → {output.summaries}"
    script:
        "../../scripts/skill_measured.py"


rule skill_tables:
    input:
        stores=lambda w: CATALOG_PLAN.stores(res, SKILL_SCOPES[w.scope]),
        measured=res("skill", "measured_summaries.nc"),
    output:
        netcdf=res("skill", "{scope}", "skill.nc"),
        table=res("skill", "{scope}", "skill.csv"),
        noise=res("skill", "{scope}", "noise_floor.csv"),
    log:
        log_path("skill", "skill_tables_{scope}.log"),
    benchmark:
        log_path("skill", "skill_tables_{scope}.benchmark.tsv")
    params:
        analysis=config["analysis"],
        version=model_version("analysis"),
    wildcard_constraints:
        scope="|".join(SKILL_SCOPES),
    resources:
        mem_mb=1500,
        runtime=30,
    message:
        "skill of every stored configuration and hour ({wildcards.scope}) → {output.table}"
    script:
        "../../scripts/skill_tables.py"


rule skill_summary:
    input:
        netcdf=res("skill", "all", "skill.nc"),
    output:
        summary=summary("skill"),
    log:
        log_path("skill", "skill_summary.log"),
    benchmark:
        log_path("skill", "skill_summary.benchmark.tsv")
    resources:
        mem_mb=500,
        runtime=5,
    message:
        "skill stage summary → {output.summary}"
    script:
        "../../scripts/skill_summary.py"


rule skill:
    input:
        summary("skill"),
        res("skill", "all", "skill.csv"),


if SKILL_HAS_CAMPAIGN:
    ALL_TARGETS.append(summary("skill"))
