"""Every run's summary.json -> the scene's summary.csv."""

import json
from pathlib import Path

from analysis.summary import scene_table
from scripting import script_log, write_csv_atomic

with script_log(snakemake.log[0]):
    records = [json.loads(Path(p).read_text()) for p in snakemake.input]
    write_csv_atomic(scene_table(records), snakemake.output[0])
