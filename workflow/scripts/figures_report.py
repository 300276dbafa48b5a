"""The report's tables: the claims and the fits they test (rule ``claims``: claims.csv,
fits.csv and claims.html, ``analysis.report.pages``), the headline of its first page
(rule ``headline``: headline.rst) and the provenance (rule ``provenance``:
provenance.html, ``analysis.report.provenance``)."""

from pathlib import Path


import pandas as pd

from analysis.report.claims import evaluate_claims
from analysis.report.fits import fits_table
from analysis.report.pages import claims_page, headline_rst
from analysis.report.provenance import scene_provenance
from analysis.common.atomic import atomic_path, write_csv
from shear_workflow.scripting import script_log

with script_log(snakemake.log[0], snakemake.input):
    inp, params = snakemake.input, snakemake.params
    summary = pd.read_csv(inp.summary) if "summary" in inp.keys() else None
    if snakemake.rule == "headline":
        text = headline_rst(params.scene, pd.read_csv(inp.claims), Path(inp.fig1).read_bytes())
        output = snakemake.output[0]
    elif snakemake.rule == "claims":
        claims, fits = evaluate_claims(summary), fits_table(summary)
        write_csv(claims, snakemake.output.table)
        write_csv(fits, snakemake.output.fits)
        text, output = claims_page(params.scene, claims, fits), snakemake.output.html
    else:
        text = scene_provenance(
            scene=params.scene, scene_dir=params.scene_dir, benchmark_dir=params.benchmark_dir,
            config=params.config,
            config_sha256=params.config_sha256, git_commit=params.git_commit,
            summary=summary, claims=pd.read_csv(inp.claims), traj_paths=inp.traj,
            figure_paths=inp.figures)
        output = snakemake.output[0]
    with atomic_path(output) as tmp:
        tmp.write_text(text)
