# The select stage (paper, Section 3.1): on the calibration event, per hour, the
# configurations above the 95th percentile of the joint BHA; their union is the
# sub-catalog; the optimum over the other non-validation events; Table 4 ranges; Fig. 6.
# The synthetic truth (campaign.truth_file) is read ONLY by rule truth_recovery.

SELECT_ALL_ROWS = [CATALOG_PLAN.rows[c] for c in CATALOG_PLAN.config_ids]
SELECT_TRUTH = config["campaign"].get("truth_file")
SELECT_HAS_TRUTH = bool(SELECT_TRUTH) and os.path.exists(SELECT_TRUTH)


rule select_subcatalog:
    input:
        skill=res("skill", SKILL_PRIMARY_SCOPE, "skill.nc"),
    output:
        subcatalog=res("select", "subcatalog.csv"),
    log:
        log_path("select", "select_subcatalog.log"),
    benchmark:
        log_path("select", "select_subcatalog.benchmark.tsv")
    params:
        event=CATALOG_PLAN.primary_event,
        top_fraction=config["catalog"]["top_fraction"],
        rows=SELECT_ALL_ROWS,
        version=model_version("calibration"),
    resources:
        mem_mb=500,
        runtime=5,
    message:
        "sub-catalog: configurations above the 95th percentile in any hour of event {params.event} → {output.subcatalog}"
    script:
        "../../scripts/select_subcatalog.py"


rule select_optimum:
    input:
        skill=res("skill", "all", "skill.nc"),
        subcatalog=res("select", "subcatalog.csv"),
    output:
        ranking=res("select", "ranking.csv"),
        optimum=res("select", "optimum.json"),
        ranges=res("select", "table4_ranges.csv"),
        long_ranges=res("select", "parameter_ranges.csv"),
    log:
        log_path("select", "select_optimum.log"),
    benchmark:
        log_path("select", "select_optimum.benchmark.tsv")
    params:
        events=CATALOG_PLAN.calibration_events,
        top_fraction=config["catalog"]["top_fraction"],
        rows=SELECT_ALL_ROWS,
        version=model_version("calibration"),
    resources:
        mem_mb=500,
        runtime=5,
    message:
        "optimum over events {params.events} (mean joint BHA, ties by nRMSE) → {output.optimum}"
    script:
        "../../scripts/select_optimum.py"


rule select_fig6:
    input:
        skill=res("skill", SKILL_PRIMARY_SCOPE, "skill.nc"),
        subcatalog=res("select", "subcatalog.csv"),
    output:
        figure=report(res("select", "fig6_scatter.png"), category="Calibration"),
    log:
        log_path("select", "select_fig6.log"),
    benchmark:
        log_path("select", "select_fig6.benchmark.tsv")
    params:
        event=CATALOG_PLAN.primary_event,
        version=model_version("calibration"),
    resources:
        mem_mb=500,
        runtime=5,
    message:
        "Fig. 6: BHA / CORR / nRMSE of the catalog on the first hour of event {params.event} → {output.figure}"
    script:
        "../../scripts/select_fig6.py"


if SELECT_HAS_TRUTH:

    rule truth_recovery:
        input:
            truth=SELECT_TRUTH,
            ranking=res("select", "ranking.csv"),
            subcatalog=res("select", "subcatalog.csv"),
            optimum=res("select", "optimum.json"),
        output:
            recovery=res("select", "truth_recovery.json"),
        log:
            log_path("select", "truth_recovery.log"),
        benchmark:
            log_path("select", "truth_recovery.benchmark.tsv")
        params:
            rows=SELECT_ALL_ROWS,
            version=model_version("calibration"),
        resources:
            mem_mb=300,
            runtime=5,
        message:
            "reporting only: rank of the configuration nearest the synthetic truth → {output.recovery}"
        script:
            "../../scripts/select_truth_recovery.py"


rule select_summary:
    input:
        optimum=res("select", "optimum.json"),
        ranges=res("select", "table4_ranges.csv"),
        figure=res("select", "fig6_scatter.png"),
        recovery=[res("select", "truth_recovery.json")] if SELECT_HAS_TRUTH else [],
    output:
        summary=summary("select"),
    log:
        log_path("select", "select_summary.log"),
    benchmark:
        log_path("select", "select_summary.benchmark.tsv")
    params:
        version=model_version("calibration"),
    resources:
        mem_mb=300,
        runtime=5,
    message:
        "select stage summary → {output.summary}"
    script:
        "../../scripts/select_summary.py"


rule select:
    input:
        summary("select"),


if SKILL_HAS_CAMPAIGN:
    ALL_TARGETS.append(summary("select"))
