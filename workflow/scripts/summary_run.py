"""The run's analysis scalars and engine figures -> summary.json."""

import json
from pathlib import Path

from analysis import store
from analysis.engines import adapter
from analysis.summary import run_summary
from scripting import run_from_wildcards, script_log, write_json_atomic

with script_log(snakemake.log[0], snakemake.input):
    cfg, spec = run_from_wildcards(snakemake)
    engine = adapter(cfg["engine"])
    parts = [json.loads(Path(p).read_text()) for p in snakemake.input.parts]
    logs = [Path(p).read_text() for p in [snakemake.input.prepare_log,
                                          *snakemake.input.chunk_logs]]
    seconds, atom_steps = map(sum, zip(*map(engine.loop_times, logs)))
    pressure = store.wall_pressure(snakemake.input.wall, steps_per_cycle=spec.steps.per_cycle,
                                   samples_per_cycle=spec.samples_per_cycle,
                                   transient=spec.transient_cycles, cycles=spec.cycles)
    record = run_summary(dict(mu=spec.mu, seed=spec.seed, cycles=spec.cycles), parts,
                         wall_pressure=pressure, engine_seconds=seconds, atom_steps=atom_steps,
                         cpu_seconds=sum(map(engine.cpu_seconds, logs)))
    write_json_atomic(snakemake.output[0], record)
