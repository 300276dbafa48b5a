"""The engine's logs and wall records -> scalars/store.json: the run's wall pressure
and its engine cost, so that the summary reads no engine file."""

from pathlib import Path

from analysis.common.atomic import write_json
from analysis.common.engine_cost import cost_scalars
from analysis.store import netcdf
from shear_workflow.scripting import job_run, script_log
from shear_workflow.shear_job import chunk_inputs, run_cycles

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    jobs = snakemake.input.jobs
    logs = [Path(p).read_text() for p in [snakemake.input.prepare_log,
                                          *chunk_inputs(jobs, "log")]]
    seconds, atom_steps = map(sum, zip(*map(engine.loop_times, logs)))
    pressure = netcdf.wall_pressure(chunk_inputs(jobs, "wall"),
                                   steps_per_cycle=spec.steps.per_cycle,
                                   samples_per_cycle=spec.samples_per_cycle,
                                   transient=spec.transient_cycles, cycles=run_cycles(jobs))
    write_json(snakemake.output[0],
               dict(wall_pressure=pressure, **cost_scalars(seconds, atom_steps,
                                                           sum(map(engine.cpu_seconds, logs)))))
