"""Snakemake adapter: the index of the hours' excitation files (rule catalog_forcing_index)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.forcing import write_forcing_index  # noqa: E402

write_forcing_index(snakemake.params.hours, snakemake.input.excitation, snakemake.output.index,
                    version=snakemake.params.version)
