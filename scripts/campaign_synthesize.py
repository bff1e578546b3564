"""Snakemake adapter: the synthetic prototype campaign (rule campaign_synthesize)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.campaign.synthesize import synthesize_campaign_files  # noqa: E402

synthesize_campaign_files(
    dict(snakemake.params.physics),
    truth_path=snakemake.input.truth,
    hydro_path=snakemake.input.database,
    folder=snakemake.output.campaign,
    summary_path=snakemake.output.summary,
)
