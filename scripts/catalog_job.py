"""Snakemake adapter: one catalog job (rule catalog_job) → one zarr store of summaries."""

from mooredsim.catalog.jobs import run_chunk_to_store

run_chunk_to_store(
    snakemake.params.physics,
    snakemake.params.rows,
    snakemake.params.hours,
    snakemake.input.hydro,
    snakemake.output.store,
    members_path=snakemake.input.get("members"),
    log_path=snakemake.log[0],
    version=snakemake.params.version,
    forcing_index=snakemake.input.forcing_index,
    forcing_version=snakemake.params.forcing_version,
)
