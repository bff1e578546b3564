# Workflow profile for a SLURM cluster (snakemake 9.27, snakemake-executor-plugin-slurm 2.8).
#   snakemake --workflow-profile profiles/slurm
#   snakemake catalog --workflow-profile profiles/slurm --configfile config/quick.yaml
# (targets before options: --configfile takes several values).  Every key is a long
# command-line option of snakemake or of the plugin (--slurm-*); the command line
# overrides a key as a whole.  How to run, what to set and why: docs/cluster.md.
# Proven on a real single-node SLURM 22.05 by tests/test_slurm.py.

executor: slurm                 # submit every job with sbatch (plugin snakemake-executor-plugin-slurm)
jobs: 200                       # at most this many jobs queued or running at once
latency-wait: 60                # s to wait for a job's outputs to appear on a shared file system
rerun-incomplete: true          # never trust an output of a job that was interrupted
scheduler: greedy               # the ILP scheduler is slow on thousands of jobs (measured: 136 s vs 33 s for 2,000 jobs)
printshellcmds: true            # print the command of each job in the log
show-failed-logs: true          # print the log of a failed job in the main log
keep-going: true                # one failed job does not stop the independent others

# The catalog's solver jobs (one per chunk of catalog.chunk_size configurations, 162 by
# default) go as SLURM job arrays: one sbatch call per rule and batch of ready jobs,
# up to slurm-array-limit tasks each (the cluster's MaxArraySize - 1 caps it too).
slurm-array-jobs: catalog_job   # rules submitted as arrays (comma-separated; 'all' = every rule)
slurm-array-limit: 1000         # at most this many tasks per array submission

# Job status by squeue, not sacct.  Without slurmdbd `sacct` fails ("accounting storage
# is disabled") and the plugin, which prefers sacct whenever it is installed, then waits
# forever after the jobs have ended.  squeue forgets a job MinJobAge seconds (slurm.conf,
# 300 by default) after it ends, so the plugin keeps squeue only while MinJobAge >= 3 x
# the first status delay below (here 15 s) and otherwise silently goes back to sacct.
# On a cluster with working accounting, sacct is the better choice: it also reports why
# a job failed (delete the line or pass --slurm-status-command sacct).
slurm-status-command: squeue    # ask squeue, not sacct, whether jobs are done
slurm-init-seconds-before-status-checks: 5   # s before the first status check (plugin default 40)

# No default-resources here, on purpose: a --default-resources on the command line would
# replace this whole key, and one in a cluster profile (--profile) would be ignored in
# favour of it.  Without slurm_partition the plugin submits to the cluster's default
# partition (`sinfo`'s starred one).  Name your partition and account on the command line:
#   --default-resources slurm_partition=<partition> slurm_account=<account>
# Rules with no resources of their own then get snakemake's mem_mb/disk_mb defaults
# and the partition's default wall time; all of them run in seconds to minutes.

# Per-rule resources (runtime in minutes of wall time, mem_mb in MB per job); they
# override the rule's own `resources:`.  Sizes of the full study case (docs/cluster.md).
# Array jobs get a few MB more memory from the plugin (payload "memory fudge").
set-resources:
  hydro_sweep:                  # the Capytaine sweep, one job: 1,464 hull + 720 lid panels x 75
    runtime: 60                 # frequencies, ~5-7 s per frequency on 2 cores (measured),
    mem_mb: 2000                # i.e. ~10 min; peak RSS ~0.5 GB (0.21 GB on the quick grid)
  hydro_database:               # retardation functions + state-space fits on the sweep: seconds
    runtime: 20
    mem_mb: 1000
  campaign_synthesize:          # the synthetic campaign: one truth run per hour and seed,
    runtime: 30                 # ~2 s per 3-h run measured; peak RSS ~0.4 GB
    mem_mb: 2000
  catalog_forcing:              # one berthing hour's excitation, 3 seeds (3-h records): ~3 s CPU
    runtime: 10                 # with start-up (measured); one 17 MB netCDF file read by every
    mem_mb: 800                 # catalog_job; peak RSS ~0.3 GB measured
  catalog_job:                  # one chunk: 6 configurations x 32 hours x 3 seeds = 576 3-h runs,
    runtime: 60                 # 25-55 ms CPU each all-in + a few s start-up: under 1 min on
    mem_mb: 2000                # one core; peak RSS ~0.36 GB

# Threads per rule.  The plugin asks SLURM for --cpus-per-task = threads (unless a rule
# sets a cpus_per_task resource) and snakemake sets OMP_NUM_THREADS to them in the job.
set-threads:
  hydro_sweep: 2
