"""Snakemake adapter: Fig. 6 scatter of the catalog's scores (rule select_fig6)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.plots.catalog import fig6_file  # noqa: E402

fig6_file(
    snakemake.input.skill,
    snakemake.input.subcatalog,
    snakemake.params.event,
    snakemake.output.figure,
)
