"""Every run's summary.json -> the scene's summary.csv, and its averages per mu
(summary_by_mu.csv: 95% CI over runs for slopes and times, std otherwise, and how
many runs of each mu are caged)."""

import json
from pathlib import Path

from analysis.report.summary import scene_table
from analysis.report.tables import per_mu
from shear_workflow.scripting import script_log
from analysis.common.atomic import write_csv

with script_log(snakemake.log[0], snakemake.input):
    records = [json.loads(Path(p).read_text()) for p in snakemake.input]
    table = scene_table(records)
    write_csv(table, snakemake.output.runs)
    write_csv(per_mu(table), snakemake.output.by_mu)
