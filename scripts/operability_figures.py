"""Snakemake adapter: pattern and joint-distribution figures of one type (rule operability_figures)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.operability.plots import write_type_figures  # noqa: E402

write_type_figures(
    snakemake.input.netcdf,
    snakemake.output.pattern,
    list(snakemake.output.joint),
    snakemake.params.plans,
)
