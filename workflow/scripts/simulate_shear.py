"""Run one engine job: the run's chunks first..last that are not finished (up to where
a self-extending run stops), then the job's manifest (thin: shear_workflow.shear_job
holds the logic, analysis/ the engines and the assessment's analysis)."""

import json
from pathlib import Path

from analysis.dynamics.extension import assessor
from shear_workflow.scripting import (engine_templates, job_run, script_log,
                                      stop_on_sigterm, store_attrs)
from shear_workflow.shear_job import ShearJob, StopRule, write_manifest


def stop_rule(spec, engine):
    """The run's StopRule from the rule's ``stop`` param, None for a fixed length."""
    rule = snakemake.params.stop
    if not rule:
        return None
    assess = assessor(spec, engine, initial=snakemake.input.initial, data=snakemake.input.data,
                      attrs=store_attrs(snakemake), overlap_a=rule["overlap_a"],
                      until=rule["until"], lag_grid=rule["lag_grid"], memory_gb=rule["memory_gb"],
                      traj_period=rule.get("traj_period", 1))
    return StopRule(rule["min_cycles"], rule["until"], assess)


with script_log(snakemake.log.script, snakemake.input) as log, stop_on_sigterm():
    spec, engine = job_run(snakemake)
    first, last = int(snakemake.wildcards.first), int(snakemake.wildcards.last)
    out = snakemake.output
    job = ShearJob(Path(out.manifest).parent, spec, engine, first, last,
                   trigger=snakemake.params.trigger["settings"],
                   identity=snakemake.params.run["identity"],
                   log_suffix=snakemake.params.log_suffix)
    geometry = json.loads(Path(snakemake.input.geometry).read_text())
    samples = Path(out.samples)
    records = job.run(engine_templates(snakemake), geometry, samples,
                      snakemake.params.progress, log, stop=stop_rule(spec, engine))
    samples.touch()  # a job of chunks outside the window has none: empty, not missing
    write_manifest(out.manifest, first, last, records)
