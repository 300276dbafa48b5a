"""The study's table -> its Pareto figure (rule speed_vs_error_pareto), or a scene's
own error page and figure (rule scene_error, which may have no table yet)."""

import html
from pathlib import Path

import pandas as pd

from analysis.report.figures.pareto import not_measured, pareto
from analysis.report.figures.style import save
from analysis.report import speed_vs_error
from analysis.report.pages import page, table
from scripting import ROOT, script_log
from analysis.store.atomic import atomic_path

HOW = ("Run <code>snakemake --cores 2 speed_vs_error</code> to measure it (the study "
       "of config.yaml's <code>speed_vs_error</code> section).")


def error_page(scene: str, study: pd.DataFrame | None, source: str) -> str:
    title = f"Error of scene {scene}"
    if study is None:
        return page(title, [("Not measured", f"<p>No speed-against-error table yet. {HOW}</p>")])
    rows = speed_vs_error.scene_rows(study, scene)
    intro = (f"<p>From <code>{html.escape(source)}</code>. rel_error is this scene's knob "
             "combination against the reference, at the reference's mu, seeds and "
             "transient; noise is the reference's seed-to-seed standard error; "
             "significant: |rel_error| above twice the combined noise.</p>")
    own = (table(rows) if len(rows) else
           f"<p>Scene {html.escape(scene)} is not in the study: add its config to "
           f"<code>speed_vs_error.scenes</code>. {HOW}</p>")
    return page(title, [("This scene against the reference", intro + own),
                        ("Every variant, fewest significant shifts first",
                         table(speed_vs_error.speedups(study)))])


def shown(path) -> str:
    """A table path as the page shows it: relative to the workflow when inside it."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


with script_log(snakemake.log[0], snakemake.input) as log:
    inp, out = snakemake.input, snakemake.output
    study = pd.read_csv(inp.table) if "table" in inp.keys() else None
    highlight = snakemake.params.highlight
    fig = (pareto(study, highlight) if study is not None
           else not_measured("no speed-against-error table yet"))
    save(fig, Path(out.png).with_suffix(""))
    if "html" in out.keys():
        source = shown(inp.table) if study is not None else ""
        with atomic_path(out.html) as tmp:
            tmp.write_text(error_page(highlight, study, source))
    log.info("written: %s", ", ".join(map(str, out)))
