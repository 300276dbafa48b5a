"""Engine dumps -> traj.nc (thin: analysis.store.netcdf does the work)."""

from shear_workflow.shear_job import chunk_sources, keep_one_copy, run_cycles
from shear_workflow.scripting import job_run, script_log, store_attrs, store_traj, traj_encoding

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    jobs = snakemake.input.jobs
    store_traj(snakemake.output[0], snakemake.input.initial, chunk_sources(jobs, "strobe"),
               spec, engine, run_cycles(jobs), store_attrs(snakemake), traj_encoding(snakemake),
               snakemake.params.run["traj_period"], workers=snakemake.threads - 1,
               overlap_a=snakemake.params.overlap_a)
    if not snakemake.params.run["keep_cycle_dumps"]:
        keep_one_copy(snakemake.output[0], jobs, "strobe")
