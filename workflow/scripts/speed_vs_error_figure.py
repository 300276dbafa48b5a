"""The study's table -> its Pareto figure (rule speed_vs_error_pareto), or a scene's
own error page and figure (rule scene_error, which may have no table yet)."""

from pathlib import Path

import pandas as pd

from analysis.report.figures.pareto import not_measured, pareto
from analysis.report.figures.style import save
from analysis.report.pages import error_page
from analysis.common.atomic import atomic_path
from shear_workflow.scripting import ROOT, script_log


def shown(path) -> str:
    """A table path as the page shows it: relative to the workflow when inside it."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


with script_log(snakemake.log[0], snakemake.input) as log:
    inp, out, params = snakemake.input, snakemake.output, snakemake.params
    table = inp.table if "table" in inp.keys() else params.get("table", "")
    study = pd.read_csv(table) if table else None
    highlight = params.highlight
    fig = (pareto(study, highlight) if study is not None
           else not_measured("no speed-against-error table yet"))
    save(fig, Path(out.png).with_suffix(""))
    if "html" in out.keys():
        source = shown(table) if study is not None else ""
        with atomic_path(out.html) as tmp:
            tmp.write_text(error_page(highlight, study, source))
    log.info("written: %s", ", ".join(map(str, out)))
