"""Snakemake adapter: the Capytaine frequency-direction sweep (rule hydro_sweep)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.hydro.stage import sweep_file  # noqa: E402

sweep_file(
    {
        "ship": snakemake.params.ship,
        "berth": snakemake.params.berth,
        "hydro": snakemake.params.hydro,
        "constants": snakemake.params.constants,
    },
    snakemake.output.sweep,
    threads=snakemake.threads,
)
