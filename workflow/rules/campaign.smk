# The campaign stage: with `campaign.source: synthetic`, a synthetic prototype campaign
# made by the solver from the hidden truth (campaign.truth_file) and measured by the IMU
# sensor model, written in the campaign format of docs/measurements.md.  With a folder as
# `campaign.source` (real data) this stage is absent and later stages read that folder.
# The truth file is an input of campaign_synthesize (and of the reporting rule
# truth_recovery) only: no calibration or diagnosis rule reads it.

CAMPAIGN_SYNTHETIC = config["campaign"]["source"] == "synthetic"

# The configuration the truth runs with (its own physics replace simulation.effects).
CAMPAIGN_PHYSICS = {k: config[k] for k in ("constants", "ship", "berth", "mooring", "simulation",
                                           "hours_table", "hours_subset", "events", "analysis") if k in config}
# the truth's effects replace the model's: an added model effect must not rerun the campaign
CAMPAIGN_PHYSICS["simulation"] = {k: v for k, v in config["simulation"].items()
                                  if k not in ("effects", "user_effect_modules")}
CAMPAIGN_PHYSICS["simulation"]["effects"] = {}
CAMPAIGN_PHYSICS["campaign"] = {k: v for k, v in config["campaign"].items()
                                if k in ("sensor", "check_hours", "max_gap_s", "min_duration_s")}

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
            summary=summary("campaign"),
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

    rule campaign:
        input:
            res("campaign", "synthetic"),
            summary("campaign"),

    ALL_TARGETS.append(summary("campaign"))
