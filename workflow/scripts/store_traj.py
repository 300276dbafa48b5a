"""Engine dumps -> traj.nc (thin: analysis.store.run_files does the work, and on a
period grid analysis.dynamics.grid_store sums what the frames not kept give)."""

from analysis.dynamics.grid_store import sparse_traj
from analysis.store.run_files import store_traj
from shear_workflow.shear_job import chunk_sources, keep_one_copy, run_cycles
from shear_workflow.scripting import job_run, script_log, store_attrs, traj_encoding

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    jobs = snakemake.input.jobs
    cycles = run_cycles(jobs)
    sparse = sparse_traj(spec, cycles, snakemake.params.run["traj_period"],
                         workers=snakemake.threads - 1, overlap_a=snakemake.params.overlap_a)
    store_traj(snakemake.output[0], snakemake.input.initial, chunk_sources(jobs, "strobe"),
               spec, engine, cycles, store_attrs(snakemake), traj_encoding(snakemake), sparse)
    if not snakemake.params.run["keep_cycle_dumps"]:
        keep_one_copy(snakemake.output[0], jobs, "strobe")
