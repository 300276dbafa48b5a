# SLURM profile (snakemake-executor-plugin-slurm). From the repository root:
#   export SHEAR_SLURM_ACCOUNT=... SHEAR_SLURM_PARTITION=...   # the site's; "" = its default
#   .venv/bin/snakemake --profile workflow/profiles/slurm --configfile configs/paper.yaml
# profiles/default (rerun triggers, rerun-incomplete) applies as well. See
# docs/cluster.md, "Running the paper's sweep".
executor: slurm
# Each run is a chain of engine jobs, so at most one job per run is queued at a time.
jobs: 100
# Outputs written on a compute node show up late on a shared filesystem.
latency-wait: 120
# An engine job killed at its limit or lost with its node goes on from its last finished
# chunk, asking for more time (workflow/lib/shear_workflow/job_resources.py), never over
# execution.time_limit_minutes.
retries: 1

# The engine rules and the dynamics analysis set their own runtime and mem_mb from the
# scene; these are for the rest, whose times are generous, not measured at the paper's
# scale.
# Account and partition come from the environment (expanded when each job's resources
# are evaluated), so that no site value is written here and a command-line
# --default-resources, which would replace this whole list, is never needed.
default-resources:
  slurm_account: "'$SHEAR_SLURM_ACCOUNT'"
  slurm_partition: "'$SHEAR_SLURM_PARTITION'"
  mem_mb: "max(4000, 3 * input.size_mb)"
  runtime: "max(30, input.size_mb // 20)"

# These stream their dumps in slabs or read a few frames and the measurement window
# (1.2 GB for the paper's 70,001 samples): memory does not follow the input's size.
# store_traj asks for its own (job_resources.store_traj_mem_mb: 4000 and its
# tessellating processes on a period grid).
set-resources:
  store_quarter: &streaming {mem_mb: 4000}
  store_cycle_contacts: *streaming
  store_contacts: *streaming
  constraint_reduction: *streaming
  constraints: *streaming
  d2min: *streaming

# The dynamics analysis tessellates its frames in threads - 1 processes beside its
# one pass over them (analysis.dynamics.streaming): about 3x faster at eight, enough
# for a 9e5-frame run of 10^4 disks to fit a day.
set-threads:
  dynamics: 8

# A run's analyses (about ten short jobs) as one SLURM job, once its last chunk is done.
groups:
  store_traj: run_analysis
  store_quarter: run_analysis
  store_cycle_contacts: run_analysis
  store_contacts: run_analysis
  dynamics: run_analysis
  d2min: run_analysis
  constraint_reduction: run_analysis
  constraints: run_analysis
  summary_run: run_analysis
