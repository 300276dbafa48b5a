"""Render and run one shear chunk, keeping the run's progress.json up to date
(thin: the work is in analysis/)."""

import gzip
import json
import shutil
from pathlib import Path

from analysis.store import digests
from analysis.simulate.protocol import chunk_bounds
from shear_workflow.scripting import ChunkProgress, engine_templates, job_run, script_log

KEPT_GZIPPED = ("strobe", "quarter")


def engine_name(key):
    """The file the engine writes for output ``key`` (gzipped ones are compressed after)."""
    name = Path(snakemake.output[key]).name
    return name.removesuffix(".gz")


def gzip_into_place(key):
    raw = Path(snakemake.output[key]).with_name(engine_name(key))
    raw.touch()  # a chunk outside the window has no quarter frames: empty, not missing
    with open(raw, "rb") as src, gzip.open(snakemake.output[key], "wb", compresslevel=1) as dst:
        shutil.copyfileobj(src, dst, length=1 << 20)
    raw.unlink()


with script_log(snakemake.log.script, snakemake.input):
    spec, engine = job_run(snakemake)
    out, chunk = snakemake.output, int(snakemake.wildcards.chunk)
    first_cycle, last_cycle = chunk_bounds(spec.cycles, spec.chunk_cycles)[chunk]
    names = {key: engine_name(key) for key in engine.CHUNK_OUTPUTS}
    names.update(input=Path(out.input).name, log=Path(snakemake.log.engine).name,
                 previous_restart=Path(snakemake.input.restart).name)
    geometry = json.loads(Path(snakemake.input.geometry).read_text())
    progress = ChunkProgress(snakemake.params.progress, spec, chunk, first_cycle)
    progress.write(first_cycle, "running")
    try:
        engine.run_chunk(Path(out.input).parent, spec, engine_templates(snakemake), chunk,
                         geometry, names, on_step=progress.on_step)
    except engine.EngineError as err:
        progress.write(first_cycle, "failed", str(err))
        raise
    for key in ("samples", "cycle_contacts"):  # an engine that had none to write: empty
        Path(out[key]).touch()
    for key in KEPT_GZIPPED:
        gzip_into_place(key)
    for key in engine.CHUNK_OUTPUTS:  # what later jobs read is checked before they do
        digests.record(out[key])
    progress.write(last_cycle, "done")
