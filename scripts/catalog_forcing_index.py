"""Snakemake adapter: the index of the hours' excitation files (rule catalog_forcing_index)."""

from mooredsim.catalog.forcing import write_forcing_index
from mooredsim.io.logs import setup_logging

setup_logging(snakemake.log[0])
write_forcing_index(snakemake.params.hours, snakemake.input.excitation, snakemake.output.index,
                    version=snakemake.params.version)
