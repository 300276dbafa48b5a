"""The run's scalar parts (the analyses' and the store's) -> summary.json; who the run
is, from its traj.nc."""

import json
from pathlib import Path

from analysis.common.atomic import write_json
from analysis.report.summary import run_summary
from analysis.store.identity import read_identity
from shear_workflow.scripting import script_log
from shear_workflow.shear_job import run_cycles

with script_log(snakemake.log[0], snakemake.input):
    identity = read_identity(snakemake.input.traj)
    parts = [json.loads(Path(p).read_text()) for p in snakemake.input.parts]
    run = dict(mu=float(identity["mu"]), seed=int(identity["seed"]),
               cycles=run_cycles(snakemake.input.jobs))
    write_json(snakemake.output[0], run_summary(run, parts))
