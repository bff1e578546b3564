"""Snakemake adapter: one catalog job (rule catalog_job) → one zarr store of summaries."""

import sys

sys.modules.setdefault("dask", None)  # no dask in this job process (see mooredsim.catalog.jobs.end_job_process)

from mooredsim.io.logs import rule_logging  # noqa: E402

rule_logging(snakemake)

from mooredsim.catalog.jobs import end_job_process, run_chunk_to_store  # noqa: E402

run_chunk_to_store(
    snakemake.params.physics,
    snakemake.params.rows,
    snakemake.params.hours,
    snakemake.input.hydro,
    snakemake.output.store,
    members_path=snakemake.input.get("members"),
    version=snakemake.params.version,
    forcing_index=snakemake.input.forcing_index,
    forcing_version=snakemake.params.forcing_version,
)
end_job_process()  # the store is in place: skip the interpreter's shutdown
