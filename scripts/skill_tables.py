"""Snakemake adapter: score the catalog stores against the measurements (rule skill_tables)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.skill import build_skill_tables  # noqa: E402

build_skill_tables(
    list(snakemake.input.stores),
    snakemake.input.measured,
    snakemake.params.analysis,
    snakemake.output.netcdf,
    snakemake.output.table,
    snakemake.output.noise,
)
