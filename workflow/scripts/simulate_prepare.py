"""Render and run the preparation of one run, and check that the pack came to rest
(thin: the work is in analysis/)."""

import json
from pathlib import Path

from analysis.engines import lammps
from analysis.scene import build_scene
from scripting import TEMPLATE_ROOT, run_from_wildcards, script_log

with script_log(snakemake.log.script):
    cfg, spec = run_from_wildcards(snakemake)
    out = snakemake.output
    scene = build_scene(spec.n_mobile, spec.seed, spec.d_small, spec.d_big,
                        spec.small_fraction, spec.strain_amplitude)
    lammps.write_data(scene, out.data)
    names = {key: Path(out[key]).name for key in ("atoms", "contacts", "geometry", "restart")}
    params = lammps.prepare_params(spec, scene.width, names)
    params.data_file = Path(out.data).name
    Path(out.input).write_text(
        lammps.render(TEMPLATE_ROOT / cfg["engine"], "prepare.in.j2", params))
    lammps.run(Path(out.input).name, Path(snakemake.log.engine).name, ranks=spec.ranks,
               cwd=Path(out.input).parent)
    spec.check_settled(json.loads(Path(out.geometry).read_text())["ke_per_atom"])
