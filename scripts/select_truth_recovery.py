"""Snakemake adapter: recovery of the synthetic truth (rule truth_recovery, reporting only)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.select import write_truth_recovery  # noqa: E402

write_truth_recovery(
    snakemake.input.truth,
    snakemake.params.rows,
    snakemake.input.ranking,
    snakemake.input.subcatalog,
    snakemake.input.optimum,
    snakemake.output.recovery,
)
