"""Render and run one shear chunk, keeping the run's progress.json up to date
(thin: the work is in analysis/)."""

import json
from pathlib import Path

from analysis.engines import lammps
from analysis.protocol import chunk_bounds
from analysis.scene import box_width
from scripting import TEMPLATE_ROOT, ChunkProgress, run_from_wildcards, script_log

WINDOW_DUMPS = ("quarter", "samples")  # written only by chunks in the window

with script_log(snakemake.log.script):
    cfg, spec = run_from_wildcards(snakemake)
    out, chunk = snakemake.output, int(snakemake.wildcards.chunk)
    first_cycle, last_cycle = chunk_bounds(spec.cycles, spec.chunk_cycles)[chunk]
    names = {key: Path(out[key]).name for key in
             ("restart", "strobe", "cycle_contacts", "quarter", "samples", "wall", "drive")}
    names["previous_restart"] = Path(snakemake.input.restart).name
    geometry = json.loads(Path(snakemake.input.geometry).read_text())
    params = lammps.chunk_params(spec, box_width(spec.n_mobile), chunk, geometry, names)
    Path(out.input).write_text(
        lammps.render(TEMPLATE_ROOT / cfg["engine"], "chunk.in.j2", params))
    progress = ChunkProgress(snakemake.params.progress, spec, chunk, first_cycle)
    progress.write(first_cycle, "running")
    try:
        lammps.run(Path(out.input).name, Path(snakemake.log.engine).name, ranks=spec.ranks,
                   cwd=Path(out.input).parent, on_step=progress.on_step)
    except lammps.EngineError as err:
        progress.write(first_cycle, "failed", str(err))
        raise
    progress.write(last_cycle, "done")
    for key in WINDOW_DUMPS:
        Path(out[key]).touch()  # a chunk outside the window has none: empty, not missing
