"""Every study run's summary.json -> the study's table.csv."""

import json
from pathlib import Path

import pandas as pd

from analysis.report.speed_vs_error import error_table
from shear_workflow.scripting import script_log
from analysis.common.atomic import write_csv

with script_log(snakemake.log[0], snakemake.input):
    records = pd.DataFrame([dict(json.loads(Path(p).read_text()), scene=scene)
                            for p, scene in zip(snakemake.input, snakemake.params.scenes,
                                                strict=True)])
    write_csv(error_table(records, snakemake.params.variants), snakemake.output[0])
