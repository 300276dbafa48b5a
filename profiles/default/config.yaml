# Local defaults for `snakemake --cores N` run from the repository root.
# A simulation chunk is re-run when its inputs or parameters change, not when a
# script's text changes: a week-long run must not restart for a comment.
rerun-triggers: [mtime, params, input]
# A job killed mid-way (SIGKILL, node lost, time limit) left incomplete outputs:
# re-running the same command redoes that job, from the last finished chunk.
rerun-incomplete: true
