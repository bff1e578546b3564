"""Snakemake adapter: the sub-catalog of the calibration event (rule select_subcatalog)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.select import write_subcatalog  # noqa: E402

write_subcatalog(
    snakemake.input.skill,
    snakemake.params.rows,
    snakemake.params.event,
    snakemake.params.top_fraction,
    snakemake.output.subcatalog,
)
