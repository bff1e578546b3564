"""Snakemake adapter: per-hour summaries of the measured campaign (rule skill_measured)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.skill import write_measured_summaries  # noqa: E402

write_measured_summaries(
    snakemake.input.campaign,
    snakemake.params.dt_s,
    snakemake.params.analysis,
    snakemake.output.summaries,
    max_gap_s=snakemake.params.max_gap_s,
    min_duration_s=snakemake.params.min_duration_s,
)
