"""Snakemake adapter: ranking, optimum and Table 4 ranges (rule select_optimum)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.select import write_selection  # noqa: E402

write_selection(
    snakemake.input.skill,
    snakemake.input.subcatalog,
    snakemake.params.rows,
    snakemake.params.events,
    snakemake.output.ranking,
    snakemake.output.optimum,
    snakemake.output.ranges,
    snakemake.output.long_ranges,
    top_fraction=snakemake.params.top_fraction,
)
