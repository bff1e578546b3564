"""Snakemake adapter: headline numbers of the catalog stage (rule catalog_summary)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.store import write_catalog_summary  # noqa: E402

write_catalog_summary(
    list(snakemake.input.stores),
    snakemake.output.summary,
    protocol=snakemake.params.protocol,
)
