"""Snakemake adapter: run the optimum and the Fig. 8 scenarios (rule validate_scenarios)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.scenarios import run_scenarios_to_store  # noqa: E402

run_scenarios_to_store(
    snakemake.params.physics,
    snakemake.input.optimum,
    snakemake.params.hours,
    snakemake.input.hydro,
    snakemake.output.store,
    version=snakemake.params.version,
)
