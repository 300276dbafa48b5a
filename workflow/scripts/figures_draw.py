"""summary.csv and the runs' netCDF files -> one of the paper's figures (PNG, PDF):
the entry of ``analysis.report.figures.registry`` that the rule names.

Every run file is opened lazily; the map figures open only the files of the runs
they show and read only one frame and its contacts (``snapshot.map_snapshot``)."""

from pathlib import Path

import pandas as pd

from analysis.report.figures.inputs import FigureInputs
from analysis.report.figures.registry import FIGURES, SUMMARY
from analysis.report.figures.style import save
from shear_workflow.scripting import script_log

with script_log(snakemake.log[0], snakemake.input) as log:
    inp, figure = snakemake.input, FIGURES[snakemake.params.figure]
    summary = pd.read_csv(inp.summary) if SUMMARY in inp.keys() else None
    files = {kind: list(getattr(inp, kind)) for kind in inp.keys() if kind != SUMMARY}
    with FigureInputs(summary, files) as data:
        fig = figure.draw(data)
    written = save(fig, Path(snakemake.output.png).with_suffix(""))
    log.info("%s written: %s", figure.name, ", ".join(map(str, written)))
