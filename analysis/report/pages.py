"""Standalone HTML pages for the report (claims, provenance, a scene's error): one
style, one page builder, one table format. The provenance page is
``analysis.report.provenance``. And the report's first page: ``headline_rst``, the
headline (Fig. 1 and the claims' verdicts) that the report's front text includes.
"""

import base64
import html
import textwrap

import pandas as pd

from analysis.report import speed_vs_error

# a claim's verdict (``claims.evaluate_claims``) -> the STYLE class of its cell, and the
# colour of that cell on every page
VERDICT_CLASS = {"holds": "holds", "does not hold": "fails", "not enough data": "undecided"}
VERDICT_COLOUR = {"holds": "#dff0d8", "does not hold": "#f8d7da", "not enough data": "#eeeeee"}
STYLE = """
body { font-family: sans-serif; font-size: 14px; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; }
""" + "".join(f"td.{VERDICT_CLASS[v]} {{ background: {c}; }}\n" for v, c in VERDICT_COLOUR.items())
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


# The report's front text sits in a narrow column beside the rule graph, in a box that
# centres it vertically, so that a front text taller than the window loses its top
# beyond reach of the scroll bar. The headline widens the column and tops the box (CSS
# :has: only a front text with a headline), and styles its own table: the report's
# stylesheet knows none of STYLE's classes.
HEADLINE_CSS = (".prose:has(#headline) { max-width: 60rem; } "
                ".h-screen.items-center:has(#headline) { align-items: flex-start; } "
                "#headline table { font-size: 12px; border-collapse: collapse; } "
                "#headline th, #headline td { border: 1px solid #ccc; padding: 2px 6px; "
                "vertical-align: top; text-align: left; }")


def verdict_counts(claims: pd.DataFrame) -> str:
    """'holds: 3, does not hold: 1, not enough data: 2': the verdicts as labels, so
    that a count of one or of many reads alike."""
    counts = claims["verdict"].value_counts()
    return ", ".join(f"{v}: {counts.get(v, 0)}" for v in VERDICT_CLASS)


def headline_rst(scene: str, claims: pd.DataFrame, fig1_png: bytes) -> str:
    """The report's headline, as reStructuredText for its front text to include:
    Fig. 1 (embedded, so the page stands alone) and one row per claim with its
    verdict, before the pipeline's description."""
    rows = "\n".join(
        f"<tr><td>{html.escape(str(r.claim))}</td><td style='background: "
        f"{VERDICT_COLOUR.get(r.verdict, '#eeeeee')}'>{html.escape(str(r.verdict))}</td>"
        f"<td>{html.escape(str(r.evidence))}</td></tr>" for r in claims.itertuples(index=False))
    # in lines of 76 characters: docutils refuses a line over 10,000, and a URL parser
    # drops the newlines of a data URI
    image = base64.encodebytes(fig1_png).decode("ascii").strip()
    body = (f"<style>{HEADLINE_CSS}</style>\n<div id='headline'>\n"
            f"<img src='data:image/png;base64,{image}' alt='Fig. 1 of scene "
            f"{html.escape(scene)}' style='width: 100%; max-width: 100%'>\n"
            f"<p><b>The paper's claims on scene {html.escape(scene)}</b>: "
            f"{html.escape(verdict_counts(claims))} (Claims: the tolerances and the fits; "
            f"Figures: every figure with its caption).</p>\n"
            f"<table><tr><th>claim</th><th>verdict</th><th>evidence</th></tr>\n{rows}\n</table>"
            "\n</div>")
    return (f"Headline: Fig. 1 and the claims\n{'-' * 31}\n\n.. raw:: html\n\n"
            + textwrap.indent(body, "   ") + "\n")


def claims_page(scene: str, claims: pd.DataFrame, fits: pd.DataFrame) -> str:
    """claims.html: how many claims hold, the table, and the fits of the relaxation
    branches (``analysis.report.fits``) beside the paper's values."""
    summary = verdict_counts(claims)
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
