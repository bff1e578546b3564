"""Snakemake adapter: headline numbers of the skill stage (rule skill_summary)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.skill import write_skill_summary_json  # noqa: E402

write_skill_summary_json(snakemake.input.netcdf, snakemake.output.summary)
