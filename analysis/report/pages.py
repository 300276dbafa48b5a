"""Standalone HTML pages for the report (claims, provenance, a scene's error): one
style, one page builder, one table format."""

import html

import pandas as pd

STYLE = """
body { font-family: sans-serif; font-size: 14px; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.holds { background: #dff0d8; } td.fails { background: #f8d7da; }
td.undecided { background: #eeeeee; }
pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; }
"""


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
