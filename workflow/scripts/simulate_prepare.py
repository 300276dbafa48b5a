"""Generate the scene and run the preparation of one run, then check that the pack came
to rest (thin: the work is in analysis/)."""

from pathlib import Path

from analysis.store import digests
from analysis.simulate.engines import adapter
from scripting import TEMPLATE_ROOT, run_from_wildcards, script_log

with script_log(snakemake.log.script, snakemake.input):
    cfg, spec = run_from_wildcards(snakemake)
    engine = adapter(cfg["engine"])
    out = snakemake.output
    names = {key: Path(out[key]).name for key in
             ("data", "input", "atoms", "geometry", "restart")}
    names["log"] = Path(snakemake.log.engine).name
    geometry = engine.run_preparation(Path(out.input).parent, spec,
                                      TEMPLATE_ROOT / cfg["engine"], names)
    spec.check_settled(geometry["ke_per_atom"])
    for key in ("data", "atoms", "geometry", "restart"):  # checked before a chunk reads them
        digests.record(out[key])
