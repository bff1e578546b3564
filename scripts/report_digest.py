"""Snakemake adapter: the digest of the stage summaries (rule report_digest)."""

from mooredsim.io.logs import rule_logging

rule_logging(snakemake)

from mooredsim.io.digest import write_digest  # noqa: E402

write_digest(list(snakemake.input.summaries), snakemake.output.digest, snakemake.output.markdown)
