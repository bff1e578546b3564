"""Snakemake adapter: one berthing hour's excitation, every seed (rule catalog_forcing)."""

from mooredsim.catalog.forcing import write_excitation

write_excitation(
    snakemake.params.physics,
    snakemake.params.hour,
    snakemake.input.hydro,
    snakemake.output.excitation,
    version=snakemake.params.version,
    log_path=snakemake.log[0],
)
