"""Engine dumps -> traj_quarter.nc (thin: analysis.store.netcdf does the work)."""

from analysis.store import netcdf
from shear_workflow.shear_job import chunk_inputs
from shear_workflow.scripting import job_run, script_log, traj_encoding

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    quarter = chunk_inputs(snakemake.input.jobs, "quarter", window_only=True)
    netcdf.write_traj_quarter(snakemake.output[0], quarter, snakemake.input.traj,
                             columns=engine.QUARTER_COLUMNS,
                             steps_per_cycle=spec.steps.per_cycle, window=spec.window,
                             period=spec.period, encoding=traj_encoding(snakemake))
