# Running the study on a SLURM cluster (Snakemake SLURM executor plugin):
#   snakemake --profile profiles/slurm --configfile config/paper.yaml
# Each rule's threads, mem_mb and runtime (minutes) come from the rules themselves
# (workflow/rules/simulate.smk): runtime = 2 x N x steps / (7e6 particle-steps/s x threads),
# at least 10 min; mem_mb = 500 + N / 100. Long jobs checkpoint every `checkpoint_interval`
# wall-clock seconds, so a job killed at its time limit resumes when resubmitted
# (--rerun-incomplete below).
executor: slurm
jobs: 100                         # jobs in the queue at once
latency-wait: 60                  # shared file systems are slow to show new files
rerun-incomplete: true
keep-going: true                  # a failed run marks only its own job failed
retries: 1                        # resubmit once (resumes from the checkpoint)
printshellcmds: true
default-resources:
  slurm_partition: ""             # set to your partition, or pass --default-resources
  mem_mb: 1000
  runtime: 30
set-threads:
  discharge: 4                    # Numba threads per discharge (cores per job)
  discharge_with_snapshots: 4
  fill: 4
# Clusters without slurmdbd accounting: use squeue for the job status
# slurm-status-command: squeue
