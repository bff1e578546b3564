# The campaign stage: with `campaign.source: synthetic`, a synthetic prototype campaign
# made by the solver from the hidden truth (campaign.truth_file) and measured by the IMU
# sensor model, written in the campaign format of docs/measurements.md.  With a folder as
# `campaign.source` (real data) this stage is absent and later stages read that folder.
# The truth file is an input of campaign_synthesize, of campaign_summary (the cost of the
# hidden effects in skill) and of the reporting rule truth_recovery only: no calibration or
# diagnosis rule reads it.

CAMPAIGN_SYNTHETIC = config["campaign"]["source"] == "synthetic"

# The configuration the truth runs with: the study case's ship, berth, mooring, hours and
# solver settings.  The truth runs with its own effects and its own sensor (truth file,
# synthesize.truth_config), so the synthesis gets none of the model's effects, sensor chain
# or analysis settings: changing those must not remake the synthetic campaign.
CAMPAIGN_PHYSICS = {k: config[k] for k in ("constants", "ship", "berth", "mooring", "simulation",
                                           "hours_table", "hours_subset", "events") if k in config}
CAMPAIGN_PHYSICS["simulation"] = {k: v for k, v in config["simulation"].items()
                                  if k not in ("effects", "user_effect_modules")}
# the cost of the hidden effects (campaign_summary) is scored with the MODEL's physics, its
# effects kept ("without" = the model as configured, "with" = plus the truth's hidden
# effects), through the model's sensor chain and the skill's analysis settings
CAMPAIGN_MODEL_PHYSICS = {**CAMPAIGN_PHYSICS, "simulation": config["simulation"], "analysis": config["analysis"],
                          "campaign": {k: v for k, v in config["campaign"].items()
                                       if k in ("sensor", "check_hours", "max_gap_s", "min_duration_s")}}

from mooredsim.catalog.jobs import table_files as _campaign_table_files

CAMPAIGN_TABLES = _campaign_table_files(CAMPAIGN_PHYSICS)

if CAMPAIGN_SYNTHETIC:

    rule campaign_synthesize:
        input:
            database=res("hydro", "hydrodb.nc"),
            truth=config["campaign"]["truth_file"],
            tables=CAMPAIGN_TABLES,
        output:
            campaign=directory(res("campaign", "synthetic")),
            summary=res("campaign", "synthesis.json"),
        log:
            log_path("campaign", "campaign_synthesize.log"),
        benchmark:
            log_path("campaign", "campaign_synthesize.benchmark.tsv")
        params:
            physics=CAMPAIGN_PHYSICS,
            version=model_version("hydro", "forcing", "solver", "campaign"),
        resources:
            mem_mb=1500,
            runtime=30,
        message:
            "synthetic prototype campaign from the hidden truth → {output.campaign}"
        script:
            "../../scripts/campaign_synthesize.py"

    rule campaign_summary:
        input:
            database=res("hydro", "hydrodb.nc"),
            truth=config["campaign"]["truth_file"],
            campaign=res("campaign", "synthetic"),
            synthesis=res("campaign", "synthesis.json"),
            tables=_campaign_table_files(CAMPAIGN_MODEL_PHYSICS),
        output:
            summary=summary("campaign"),
        log:
            log_path("campaign", "campaign_summary.log"),
        params:
            physics=CAMPAIGN_MODEL_PHYSICS,
            version=model_version("hydro", "forcing", "solver", "analysis", "campaign"),
        resources:
            mem_mb=1500,
            runtime=30,
        message:
            "the skill the hidden effects cost the model (truth's mooring, model physics) → {output.summary}"
        script:
            "../../scripts/campaign_summary.py"

    rule campaign:
        input:
            res("campaign", "synthetic"),
            summary("campaign"),

    ALL_TARGETS.append(summary("campaign"))
