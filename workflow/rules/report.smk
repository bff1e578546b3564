# The report stage: a digest of every stage's headline numbers (results/summary/report.json
# and a Markdown page in the HTML report).  The HTML report itself, after a run, with the
# same config files as that run (the report reads the files of its results_dir):
#   snakemake --report results/report.html
#   snakemake --report results_quick/report.html --configfile config/quick.yaml

REPORT_INPUTS = [p for p in ALL_TARGETS if p.endswith(".json") and p != summary("report")]


rule report_digest:
    input:
        summaries=REPORT_INPUTS,
    output:
        digest=summary("report"),
        markdown=report(res("report", "digest.md"), category="Digest"),
    log:
        log_path("report", "report_digest.log"),
    params:
        version=model_version("report"),
    resources:
        mem_mb=200,
        runtime=2,
    message:
        "digest of the stage summaries → {output.digest}"
    script:
        "../../scripts/report_digest.py"


rule report:
    input:
        summary("report"),


ALL_TARGETS.append(summary("report"))
