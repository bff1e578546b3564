"""Snakemake adapter: one berthing hour's excitation, every seed (rule catalog_forcing)."""

import sys

sys.modules.setdefault("dask", None)  # no dask in this job process (see mooredsim.catalog.jobs.end_job_process)

from mooredsim.io.logs import rule_logging  # noqa: E402

rule_logging(snakemake)

from mooredsim.catalog.forcing import write_excitation  # noqa: E402
from mooredsim.catalog.jobs import end_job_process  # noqa: E402

write_excitation(
    snakemake.params.physics,
    snakemake.params.hour,
    snakemake.input.hydro,
    snakemake.output.excitation,
    version=snakemake.params.version,
)
end_job_process()  # the file is in place: skip the interpreter's shutdown
