"""Snakemake adapter: all runs of one spectral type (rule operability_type) → netCDF."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.operability.assess import write_type_assessment  # noqa: E402

write_type_assessment(
    snakemake.params.cfg,
    snakemake.wildcards.st,
    snakemake.input.hydro,
    snakemake.output.netcdf,
    optimum_json=snakemake.input.get("optimum"),
    version=snakemake.params.version,
)
