"""Every study run's summary.json -> results/{study}/table.csv."""

import json
from pathlib import Path

import pandas as pd

from analysis.report.speed_vs_error import error_table
from scripting import script_log
from analysis.store.atomic import write_csv


def scene_of(path) -> str:
    """results/{scene}/runs/mu../seed../summary.json -> {scene}."""
    return str(Path(path)).split("/runs/")[0].split("results/", 1)[1]


with script_log(snakemake.log[0], snakemake.input):
    records = pd.DataFrame([dict(json.loads(Path(p).read_text()), scene=scene_of(p))
                            for p in snakemake.input])
    write_csv(error_table(records, snakemake.params.variants), snakemake.output[0])
