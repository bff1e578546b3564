"""Snakemake adapter: type × plan table, combined netCDF and stage summary (rule operability_table)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.operability.assess import write_operability_tables  # noqa: E402

write_operability_tables(
    list(snakemake.input.types),
    snakemake.output.table,
    snakemake.output.netcdf,
    snakemake.output.summary,
    figures=list(snakemake.input.figures),
)
