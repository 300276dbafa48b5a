"""Engine dumps -> traj.nc (thin: analysis.store.netcdf does the work)."""

from analysis.store import netcdf
from shear_workflow.shear_job import chunk_inputs, run_cycles
from shear_workflow.scripting import job_run, script_log, store_attrs

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    strobe = chunk_inputs(snakemake.input.jobs, "strobe")
    netcdf.write_traj(snakemake.output[0], snakemake.input.initial, strobe,
                     static_columns=engine.STATIC_COLUMNS,
                     strobe_columns=engine.STROBE_COLUMNS,
                     steps_per_cycle=spec.steps.per_cycle, transient=spec.transient_cycles,
                     cycles=run_cycles(snakemake.input.jobs), period=spec.period,
                     attrs=store_attrs(snakemake))
