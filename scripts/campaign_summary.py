"""Snakemake adapter: the campaign summary with the skill the hidden effects cost (rule campaign_summary)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.campaign.synthesize import campaign_summary_file  # noqa: E402

campaign_summary_file(
    dict(snakemake.params.physics),
    truth_path=snakemake.input.truth,
    hydro_path=snakemake.input.database,
    folder=snakemake.input.campaign,
    synthesis_json=snakemake.input.synthesis,
    summary_path=snakemake.output.summary,
)
