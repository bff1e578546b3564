"""Snakemake adapter: the diagnosis loop on the campaign (rule diagnose)."""

from mooredsim.diagnosis.run import diagnose_campaign
from mooredsim.io.logs import setup_logging

setup_logging(snakemake.log[0])
diagnose_campaign(
    dict(snakemake.params.model),
    snakemake.input.database,
    snakemake.input.campaign,
    snakemake.params.outdir,
    diagnosis_cfg=dict(snakemake.params.diagnosis),
    ledger=snakemake.params.ledger,
    summary_path=snakemake.output.summary,
    optimum_json=snakemake.input.get("optimum"),
    workers=snakemake.threads,
)
