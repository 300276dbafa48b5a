"""Generate the scene and run the preparation of one run, then check that the pack came
to rest (thin: the work is in analysis/)."""

from pathlib import Path

from analysis.common import digests
from shear_workflow import run_identity
from shear_workflow.scripting import engine_templates, job_run, script_log

with script_log(snakemake.log.script, snakemake.input):
    spec, engine = job_run(snakemake)
    out = snakemake.output
    run_dir, identity = Path(out.input).parents[1], snakemake.params.run["identity"]
    run_identity.record(run_dir, identity)  # refused if the folder holds another run
    names = {key: Path(out[key]).name for key in
             ("data", "input", "atoms", "geometry", "restart")}
    names["log"] = Path(snakemake.log.engine).name
    geometry = engine.run_preparation(Path(out.input).parent, spec,
                                      engine_templates(snakemake), names)
    spec.check_settled(geometry["ke_per_atom"])
    for key in ("data", "atoms", "geometry", "restart"):  # checked before a chunk reads them
        digests.record(out[key])
    run_identity.record(run_dir, identity, prepared_restart=digests.recorded(out.restart))
