"""Snakemake adapter: the diagnosis loop on the campaign (rule diagnose)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.diagnosis.run import diagnose_campaign  # noqa: E402

diagnose_campaign(
    dict(snakemake.params.model),
    snakemake.input.database,
    snakemake.input.campaign,
    snakemake.params.outdir,
    diagnosis_cfg=dict(snakemake.params.diagnosis),
    summary_path=snakemake.output.summary,
    optimum_json=snakemake.input.get("optimum"),
    workers=snakemake.threads,
)
