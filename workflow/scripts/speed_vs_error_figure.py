"""The study's table -> its Pareto figure (rule speed_vs_error_pareto), or a scene's
own error page and figure (rule scene_error, which may have no table yet)."""

import html
from pathlib import Path

import pandas as pd

from analysis import figures, speed_vs_error
from scripting import ROOT, atomic_path, script_log

HOW = ("Run <code>snakemake --cores 2 speed_vs_error</code> to measure it (the study "
       "of config.yaml's <code>speed_vs_error</code> section).")


def error_page(scene: str, table: pd.DataFrame | None, source: str) -> str:
    if table is None:
        body = f"<p>No speed-against-error table yet. {HOW}</p>"
    else:
        rows = speed_vs_error.scene_rows(table, scene)
        ranked = speed_vs_error.speedups(table)
        body = (f"<p>From <code>{html.escape(source)}</code>. rel_error is this scene's "
                "knob combination against the reference, at the reference's mu, seeds "
                "and transient; noise is the reference's seed-to-seed standard error; "
                "significant: |rel_error| above twice the combined noise.</p>")
        body += (rows.to_html(index=False, float_format=lambda x: f"{x:.4g}") if len(rows)
                 else f"<p>Scene {html.escape(scene)} is not in the study: add its config "
                      f"to <code>speed_vs_error.scenes</code>. {HOW}</p>")
        body += "<h2>Every variant, fewest significant shifts first</h2>"
        body += ranked.to_html(index=False, float_format=lambda x: f"{x:.4g}")
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>Error of scene "
            f"{html.escape(scene)}</title></head><body><h1>Error of scene "
            f"{html.escape(scene)}</h1>\n{body}\n</body></html>\n")


def shown(path) -> str:
    """A table path as the page shows it: relative to the workflow when inside it."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


with script_log(snakemake.log[0]) as log:
    inp, out = snakemake.input, snakemake.output
    table = pd.read_csv(inp.table) if "table" in inp.keys() else None
    highlight = snakemake.params.highlight
    fig = (figures.pareto(table, highlight) if table is not None
           else figures.not_measured("no speed-against-error table yet"))
    figures.save(fig, Path(out.png).with_suffix(""))
    if "html" in out.keys():
        source = shown(inp.table) if table is not None else ""
        with atomic_path(out.html) as tmp:
            tmp.write_text(error_page(highlight, table, source))
    log.info("written: %s", ", ".join(map(str, out)))
