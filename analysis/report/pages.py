"""Standalone HTML pages for the report (claims, provenance, a scene's error): one
style, one page builder, one table format. The provenance page is
``analysis.report.provenance``."""

import html

import pandas as pd

from analysis.report import speed_vs_error

STYLE = """
body { font-family: sans-serif; font-size: 14px; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.holds { background: #dff0d8; } td.fails { background: #f8d7da; }
td.undecided { background: #eeeeee; }
pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; }
"""
# a claim's verdict (``claims.evaluate_claims``) -> the STYLE class of its cell
VERDICT_CLASS = {"holds": "holds", "does not hold": "fails", "not enough data": "undecided"}
HOW = ("Run <code>snakemake --cores 2 speed_vs_error</code> to measure it (the study "
       "of config.yaml's <code>speed_vs_error</code> section).")


def page(title: str, sections: list[tuple[str, str]]) -> str:
    """A standalone HTML page: ``sections`` are (heading, HTML body)."""
    body = "\n".join(f"<h2>{html.escape(h)}</h2>\n{b}" for h, b in sections)
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{STYLE}</style></head>\n<body><h1>{html.escape(title)}</h1>\n"
            f"{body}\n</body></html>\n")


def table(frame: pd.DataFrame) -> str:
    """An HTML table of ``frame`` (values escaped, no index)."""
    return frame.to_html(index=False, escape=True, border=0, na_rep="",
                         float_format=lambda x: f"{x:.4g}")


def claims_table(claims: pd.DataFrame) -> str:
    """The claims as an HTML table, verdict cells coloured."""
    head = "".join(f"<th>{h}</th>" for h in ("claim", "verdict", "evidence", "tolerance"))
    rows = []
    for row in claims.itertuples(index=False):
        cls = VERDICT_CLASS.get(row.verdict, "undecided")
        cells = [f"<td>{html.escape(str(row.claim))}</td>",
                 f"<td class='{cls}'>{html.escape(str(row.verdict))}</td>",
                 f"<td>{html.escape(str(row.evidence))}</td>",
                 f"<td>{html.escape(str(row.tolerance))}</td>"]
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>\n" + "\n".join(rows) + "\n</table>"


def claims_page(scene: str, claims: pd.DataFrame, fits: pd.DataFrame) -> str:
    """claims.html: how many claims hold, the table, and the fits of the relaxation
    branches (``analysis.report.fits``) beside the paper's values."""
    counts = claims["verdict"].value_counts()
    summary = ", ".join(f"{counts.get(v, 0)} {v}" for v in VERDICT_CLASS)
    fitted = (table(fits) if len(fits) else
              "<p>No glass zone in this scene: mu_min and mu_max, and so the branches, "
              "are undefined.</p>")
    return page(f"Claims of the paper on scene {scene}", [
        ("Verdicts", f"<p>{html.escape(summary)}. Each verdict is computed from this "
                     "scene's summary.csv (analysis/report/claims.py); the tolerance column says "
                     "what counts.</p>\n" + claims_table(claims)),
        ("Fits of the relaxation branches (fits.csv)",
         "<p>mu_min, mu_max: the glass zone's edges, lo..hi the grid interval that holds "
         "each. growth_rate: b of tau = A exp(b mu) below mu_min; decay_exponent: a of "
         "tau = A (mu - mu_max)^-a above it; lo..hi their 95% profile-likelihood "
         "intervals, with censored times as lower bounds (analysis/report/fits.py); "
         "edge_spread: how far a moves with mu_max at the middle of its interval.</p>\n"
         + fitted)])


def error_page(scene: str, study: pd.DataFrame | None, source: str) -> str:
    """error.html: ``scene``'s rows of the speed-against-error table ``study`` (read
    from ``source``) and every variant ranked, or how to measure it while there is
    no table."""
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
