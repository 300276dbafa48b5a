"""Run one engine job: the run's chunks first..last that are not finished, then the
job's manifest (thin: shear_workflow.shear_job holds the logic, analysis/ the engines)."""

import json
from pathlib import Path

from shear_workflow.scripting import engine_templates, job_run, script_log
from shear_workflow.shear_job import ShearJob, write_manifest

with script_log(snakemake.log.script, snakemake.input) as log:
    spec, engine = job_run(snakemake)
    first, last = int(snakemake.wildcards.first), int(snakemake.wildcards.last)
    out = snakemake.output
    job = ShearJob(Path(out.manifest).parent, spec, engine, first, last,
                   trigger=snakemake.params.trigger["settings"], log_suffix=snakemake.params.log_suffix)
    geometry = json.loads(Path(snakemake.input.geometry).read_text())
    samples = Path(out.samples)
    records = job.run(engine_templates(snakemake), geometry, samples,
                      snakemake.params.progress, log)
    samples.touch()  # a job of chunks outside the window has none: empty, not missing
    write_manifest(out.manifest, first, last, records)
