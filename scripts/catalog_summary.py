"""Snakemake adapter: headline numbers of the catalog stage (rule catalog_summary)."""

from mooredsim.catalog.store import write_catalog_summary

write_catalog_summary(
    list(snakemake.input.stores),
    snakemake.output.summary,
    protocol=snakemake.params.protocol,
    log_path=snakemake.log[0],
)
