"""Snakemake adapter: the hydro stage summary JSON (rule hydro_summary)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.hydro.stage import summary_file  # noqa: E402

summary_file(snakemake.input.database, snakemake.output.summary)
