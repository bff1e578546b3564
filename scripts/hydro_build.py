"""Snakemake adapter: retardation functions and state-space fits on the sweep (rule hydro_database)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.hydro.stage import memory_file  # noqa: E402

memory_file(
    snakemake.input.sweep,
    {
        "hydro": {"retardation": snakemake.params.retardation, "state_space": snakemake.params.state_space},
        "simulation": {"dt_s": snakemake.params.dt_s},
    },
    snakemake.output.database,
)
