# The validate stage (paper, Section 3.1, Figs. 7-8): the optimum and the two comparison
# scenarios (unimodal JONSWAP forcing; excessively elastic mooring with that forcing)
# run on the validation event (B) and the calibration event (E); scores per hour.

VALIDATE_EVENTS = [e for e in (CATALOG_PLAN.validation_event, CATALOG_PLAN.primary_event)
                   if e in CATALOG_PLAN.events]


rule validate_scenarios:
    input:
        hydro=res("hydro", "hydrodb.nc"),
        tables=CATALOG_TABLES,
        optimum=res("select", "optimum.json"),
    output:
        store=directory(res("validate", "scenarios.zarr")),
    log:
        log_path("validate", "validate_scenarios.log"),
    benchmark:
        log_path("validate", "validate_scenarios.benchmark.tsv")
    params:
        hours=CATALOG_PLAN.event_hours(VALIDATE_EVENTS),
        physics=CATALOG_PHYSICS,
        version=CATALOG_VERSION,
    resources:
        mem_mb=1500,
        runtime=30,
    message:
        "optimum, JONSWAP and elastic scenarios on events {VALIDATE_EVENTS} → {output.store}"
    script:
        "../../scripts/validate_scenarios.py"


rule validate_scores:
    input:
        stores=[res("validate", "scenarios.zarr")],
        measured=res("skill", "measured_summaries.nc"),
    output:
        netcdf=res("validate", "scenario_scores.nc"),
        table=res("validate", "scenario_scores.csv"),
        noise=res("validate", "scenario_noise_floor.csv"),
    log:
        log_path("validate", "validate_scores.log"),
    benchmark:
        log_path("validate", "validate_scores.benchmark.tsv")
    params:
        analysis=config["analysis"],
        version=model_version("analysis"),
    resources:
        mem_mb=1000,
        runtime=10,
    message:
        "scores of the scenarios per hour → {output.table}"
    script:
        "../../scripts/skill_tables.py"


rule validate_figures:
    input:
        skill=res("skill", "all", "skill.nc"),
        scenarios=res("validate", "scenario_scores.nc"),
        optimum=res("select", "optimum.json"),
    output:
        fig7=report(res("validate", "fig7_optimum_scatter.png"), category="Validation"),
        fig8=report(res("validate", "fig8_scenarios_scatter.png"), category="Validation"),
        table=res("validate", "optimum_scores.csv"),
        summary=summary("validate"),
    log:
        log_path("validate", "validate_figures.log"),
    benchmark:
        log_path("validate", "validate_figures.benchmark.tsv")
    params:
        validation_event=CATALOG_PLAN.validation_event,
        version=model_version("calibration"),
    resources:
        mem_mb=500,
        runtime=5,
    message:
        "Figs. 7-8 and the validation summary → {output.summary}"
    script:
        "../../scripts/validate_figures.py"


rule validate:
    input:
        summary("validate"),


if SKILL_HAS_CAMPAIGN:
    ALL_TARGETS.append(summary("validate"))
