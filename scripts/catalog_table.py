"""Snakemake adapter: the catalog configurations run, as a CSV a person reads (rule catalog_table)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.store import write_catalog_table  # noqa: E402

write_catalog_table(snakemake.params.rows, snakemake.output.table)
