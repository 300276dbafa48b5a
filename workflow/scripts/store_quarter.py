"""Engine dumps -> traj_quarter.nc (thin: analysis.store.netcdf does the work)."""

from analysis.store import netcdf
from shear_workflow.scripting import job_run, script_log

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    netcdf.write_traj_quarter(snakemake.output[0], snakemake.input.quarter,
                             snakemake.input.traj, columns=engine.QUARTER_COLUMNS,
                             steps_per_cycle=spec.steps.per_cycle, window=spec.window,
                             period=spec.period)
