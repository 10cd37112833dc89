# Running the study on a SLURM cluster (Snakemake SLURM executor plugin, pinned in environment.lock):
#   snakemake --profile profiles/slurm --configfile config/paper.yaml \
#       --default-resources slurm_partition=<partition> slurm_account=<account>
# What each job asks for comes from the rules, derived from the config (workflow/rules/simulate.smk):
#   threads  = the config's `threads` (Numba threads per simulation, = --cpus-per-task);
#   mem_mb   = 500 + N/100 (discharge), 500 + N/200 (fill): measured ~0.9 KB per grain plus the
#              interpreter and Numba, with a wide margin;
#   runtime  = 2 x N x (duration / time_step) / (7e6 particle-steps/s x threads) minutes, at least
#              10 (the fill: half of that); 7e6 is the measured serial throughput of the core
#              (`silostudy bench`), the factor 2 the margin. `silostudy check CONFIG` prints it.
# The reducers and figures are `localrules` (seconds each) and run on the submitting host.
# Long jobs checkpoint every `checkpoint_interval` wall-clock seconds, so a job killed at its time
# limit resumes from its checkpoint when resubmitted (retries, rerun-incomplete below).
executor: slurm
jobs: 100                         # jobs in the queue at once
latency-wait: 60                  # s: shared file systems are slow to show new files
rerun-incomplete: true            # a job killed half-way is redone (from its checkpoint)
keep-going: true                  # a failed run marks only its own job failed
retries: 1                        # resubmit once (resumes from the checkpoint)
printshellcmds: true
# The greedy job selector, as in profiles/default: the ILP one holds Snakemake's scheduler lock
# while CBC solves, and on the trade study's 442-job DAG one solve ran for 10.5 min with nothing
# submitted or reaped meanwhile (2026-12-18; upstream snakemake#2354); a sweep's DAG is larger.
# The cluster, not this selector, packs the jobs onto nodes.
scheduler: greedy
# The job-rate limit re-evaluated once a minute, not once a second (why: profiles/default); 100
# submissions a minute is also a gentler pace for the cluster's controller.
max-jobs-per-timespan: 100/1m
default-resources:
  mem_mb: 1000                    # for rules that do not set their own
  runtime: 30                     # minutes, likewise
# The plugin asks `sacct` (slurmdbd accounting) for job states. On a cluster without accounting
# uncomment this, or the run waits for ever:
# slurm-status-command: squeue
