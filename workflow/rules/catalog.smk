# The catalog stage: every catalog configuration × berthing hour × seed, run in chunks
# (one job per chunk of `catalog.chunk_size` configurations, default 6), each writing
# one zarr store of per-run summaries (no time series).  The excitation of each hour
# (all seeds) is synthesised once, by `catalog_forcing`, and read by every chunk.
# Layout and protocol: docs/catalog.md.  `mooredsim regenerate CONFIG_ID HOUR_ID SEED
# --out FILE.nc` rebuilds the time series of any run bit for bit.

import re as CATALOG_RE

from mooredsim.catalog import forcing as CATALOG_FORCING
from mooredsim.catalog import jobs as CATALOG_JOBS
from mooredsim.catalog.store import STORE_FORMAT as CATALOG_STORE_FORMAT

CATALOG_PLAN = CATALOG_JOBS.CatalogPlan(config)
CATALOG_PHYSICS = CATALOG_JOBS.physics_config(config)
CATALOG_TABLES = CATALOG_JOBS.table_files(CATALOG_PHYSICS)
CATALOG_VERSION = model_version("hydro", "forcing", "solver", "analysis", store=CATALOG_STORE_FORMAT)
CATALOG_FORCING_CFG = CATALOG_FORCING.forcing_config(CATALOG_PHYSICS)
CATALOG_FORCING_VERSION = model_version("hydro", "forcing", "solver", excitation=CATALOG_FORCING.FORCING_FORMAT)
CATALOG_FORCING_HOURS = CATALOG_PLAN.forcing_hours()


rule catalog_forcing:
    input:
        hydro=res("hydro", "hydrodb.nc"),
        tables=CATALOG_JOBS.table_files(CATALOG_FORCING_CFG),
    output:
        # kept, not temp(): a temp file regenerated for one rerun job (one catalog row
        # edited) would rerun every job that reads it (measured on Snakemake 9.27)
        excitation=res("catalog", "forcing", "{hour}.nc"),
    log:
        log_path("catalog", "forcing", "{hour}.log"),
    # no `benchmark:` (see catalog_job): the file's attributes carry the job's CPU and peak RSS
    params:
        hour=lambda w: CATALOG_FORCING_HOURS[w.hour],
        physics=CATALOG_FORCING_CFG,
        version=CATALOG_FORCING_VERSION,
    wildcard_constraints:
        hour="|".join(CATALOG_RE.escape(h) for h in CATALOG_FORCING_HOURS),
    resources:
        mem_mb=800,
        runtime=10,
    message:
        "excitation of hour {wildcards.hour} (every seed), shared by every catalog job → {output.excitation}"
    script:
        "../../scripts/catalog_forcing.py"


rule catalog_forcing_index:
    # one small index of the hours' excitation files: each catalog_job declares it as one
    # input instead of the 32 files (the controller's per-job cost scales with the
    # declared inputs); rewritten whenever any excitation file is, so the jobs rerun as before
    input:
        excitation=[res("catalog", "forcing", f"{h}.nc") for h in CATALOG_FORCING_HOURS],
    output:
        index=res("catalog", "forcing", "index.json"),
    log:
        log_path("catalog", "forcing", "index.log"),
    params:
        hours=list(CATALOG_FORCING_HOURS),
        version=CATALOG_FORCING_VERSION,
    resources:
        mem_mb=200,
        runtime=5,
    message:
        "index of the excitation files of every hour → {output.index}"
    script:
        "../../scripts/catalog_forcing_index.py"


rule catalog_job:
    input:
        unpack(lambda w: CATALOG_PLAN.job_inputs(w.phase, hydro=res("hydro", "hydrodb.nc"), tables=CATALOG_TABLES,
                                                 members=res("select", "subcatalog.csv"),
                                                 forcing_index=res("catalog", "forcing", "index.json"))),
    output:
        store=directory(res("catalog", "{phase}", "{chunk}.zarr")),
    log:
        log_path("catalog", "{phase}", "{chunk}.log"),
    # no `benchmark:` here: Snakemake's psutil sampler (a new thread every 0.5 s, then
    # 30 s, each walking /proc for the job's children and reading its smaps_rollup) was
    # about half the controller's CPU on the catalog stage; the job records its own
    # wall, CPU (getrusage) and peak RSS in the store's attributes (docs/catalog.md)
    params:
        rows=lambda w: CATALOG_PLAN.phases[w.phase].chunks[w.chunk],
        hours=lambda w: CATALOG_PLAN.phases[w.phase].hours,
        physics=CATALOG_PHYSICS,
        version=CATALOG_VERSION,
        forcing_version=CATALOG_FORCING_VERSION,
    wildcard_constraints:
        phase="|".join(CATALOG_PLAN.phases),
        chunk=r"c\d+",
    resources:
        mem_mb=1500,
        runtime=60,
    message:
        "catalog job {wildcards.phase}/{wildcards.chunk}: configurations × hours × seeds → {output.store}"
    script:
        "../../scripts/catalog_job.py"


rule catalog_table:
    output:
        table=res("catalog", "catalog.csv"),
    log:
        log_path("catalog", "catalog_table.log"),
    benchmark:
        log_path("catalog", "catalog_table.benchmark.tsv")
    params:
        rows=[CATALOG_PLAN.rows[c] for c in CATALOG_PLAN.config_ids],
    resources:
        mem_mb=300,
        runtime=5,
    message:
        "catalog table of the configurations run → {output.table}"
    script:
        "../../scripts/catalog_table.py"


rule catalog_summary:
    input:
        stores=CATALOG_PLAN.stores(res),
        table=res("catalog", "catalog.csv"),
    output:
        summary=summary("catalog"),
    log:
        log_path("catalog", "catalog_summary.log"),
    benchmark:
        log_path("catalog", "catalog_summary.benchmark.tsv")
    params:
        protocol=CATALOG_PLAN.protocol,
    resources:
        mem_mb=500,
        runtime=10,
    message:
        "catalog stage summary → {output.summary}"
    script:
        "../../scripts/catalog_summary.py"


rule catalog:
    input:
        summary("catalog"),


ALL_TARGETS.append(summary("catalog"))
