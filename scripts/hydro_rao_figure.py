"""Snakemake adapter: Fig. 14 RAO maps (rule hydro_rao_figure)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.hydro.stage import rao_figure_file  # noqa: E402

rao_figure_file(snakemake.input.database, snakemake.output.figure,
                orientation_deg=snakemake.params.orientation_deg)
