# Workflow profile picked up automatically by `snakemake` (Snakemake >= 8).
# Keys are long command-line options; the command line overrides them.
cores: 2                 # the default machine has 2 cores
scheduler: greedy        # the ILP scheduler is slow on thousands of small jobs
# Snakemake's rate limiter (default 100/1s) re-runs a whole scheduling pass one timespan
# after every pass that has ready jobs, each time from a new timer thread, and every
# finished job starts one more such chain: on the full default's catalog stage (~160
# ready jobs) that was the largest part of the controller's 372 s of CPU (docs/catalog.md,
# "Cost").  A 10-s timespan makes those passes 10x rarer; 1000 jobs
# per 10 s never binds here.  Cost: the run may exit up to 10 s after its last job.
max-jobs-per-timespan: 1000/10s
rerun-incomplete: true   # a job interrupted half-way is rerun, never trusted
printshellcmds: true
show-failed-logs: true
keep-going: false
