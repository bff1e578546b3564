"""Snakemake adapter: headline numbers of the select stage (rule select_summary)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.select import write_select_summary  # noqa: E402

write_select_summary(
    snakemake.input.optimum,
    snakemake.output.summary,
    truth_json=snakemake.input.recovery[0] if snakemake.input.recovery else None,
)
