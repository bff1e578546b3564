"""Snakemake adapter: Figs. 7-8, the optimum's scores and the validate summary (rule validate_figures)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.catalog.scenarios import write_validation  # noqa: E402

write_validation(
    snakemake.input.skill,
    snakemake.input.scenarios,
    snakemake.input.optimum,
    snakemake.params.validation_event,
    fig7_path=snakemake.output.fig7,
    fig8_path=snakemake.output.fig8,
    table_path=snakemake.output.table,
    summary_path=snakemake.output.summary,
)
