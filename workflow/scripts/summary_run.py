"""The run's analysis scalars and engine figures -> summary.json."""

import json
from pathlib import Path

from analysis.store import netcdf
from analysis.report.summary import run_summary
from shear_workflow.shear_job import chunk_inputs, run_cycles
from shear_workflow.scripting import job_run, script_log
from analysis.common.atomic import write_json

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    parts = [json.loads(Path(p).read_text()) for p in snakemake.input.parts]
    logs = [Path(p).read_text() for p in [snakemake.input.prepare_log,
                                          *chunk_inputs(snakemake.input.jobs, "log")]]
    seconds, atom_steps = map(sum, zip(*map(engine.loop_times, logs)))
    wall, cycles = chunk_inputs(snakemake.input.jobs, "wall"), run_cycles(snakemake.input.jobs)
    pressure = netcdf.wall_pressure(wall, steps_per_cycle=spec.steps.per_cycle,
                                   samples_per_cycle=spec.samples_per_cycle,
                                   transient=spec.transient_cycles, cycles=cycles)
    record = run_summary(dict(mu=spec.mu, seed=spec.seed, cycles=cycles), parts,
                         wall_pressure=pressure, engine_seconds=seconds, atom_steps=atom_steps,
                         cpu_seconds=sum(map(engine.cpu_seconds, logs)))
    write_json(snakemake.output[0], record)
