"""The speed-against-error figure of a study's table (``speed_vs_error.error_table``):
error against cost per observable and knob; ``not_measured`` stands in for it while
there is no table."""

import math

import numpy as np
import pandas as pd
from matplotlib import ticker
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.report import speed_vs_error
from analysis.report.figures.style import (DOUBLE_MM, GLASS_GREY, OKABE_ITO, SINGLE_MM, empty,
                                           new_figure, styled)

OBSERVABLE_LABELS = {"zbar": r"$\bar Z$", "cbar": r"$\bar C$", "cpp": r"$C^{pp}$",
                     "eta_lock": r"$\eta_{\rm lock}$", "phi": r"$\phi$",
                     "tmsd_1": r"TMSD$(t=1)$"}
KNOB_STYLE = {"timestep": ("blue", "o"), "strain_rate": ("vermillion", "s"),
              "n_mobile": ("green", "^"), "samples_per_cycle": ("purple", "D"),
              "window_cycles": ("orange", "v")}


@styled
def pareto(table: pd.DataFrame, highlight: str | None = None) -> Figure:
    """Error against cost (engine CPU seconds per run), one panel per observable,
    one curve per knob (its values in order of cost), every scene as a star; the
    grey band is the reference's noise (2 standard errors), the dotted line the
    reference's cost. |rel_error| on a log axis: a variant with no error at all is
    drawn hollow at the panel's floor. ``highlight``: a scene (knob = scene row)
    whose star is drawn larger. Several mu: errors averaged over them."""
    names = [n for n in OBSERVABLE_LABELS if n in set(table["observable"])]
    rows_n = math.ceil(len(names) / 3)
    fig = new_figure(DOUBLE_MM, 42 * rows_n + 12)
    axes = fig.subplots(rows_n, 3, squeeze=False).ravel()
    mean = _mean_over_mu(table)
    for ax, name in zip(axes, names):
        _pareto_panel(ax, mean[mean["observable"] == name], highlight)
        ax.set_ylabel(f"|rel. error| of {OBSERVABLE_LABELS[name]}")
    for ax in axes[len(names):]:
        ax.set_visible(False)
    handles = [Line2D([], [], color=OKABE_ITO[c], marker=m, label=k.replace("_", " "))
               for k, (c, m) in KNOB_STYLE.items() if k in set(table["knob"])]
    handles += [Line2D([], [], color="black", marker="*", ls="none", ms=6, label="scene"),
                Line2D([], [], color=GLASS_GREY, lw=6, label="reference noise (2 s.e.)"),
                Line2D([], [], color="0.5", ls=":", label="reference cost")]
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 5))
    return fig


def _mean_over_mu(table: pd.DataFrame) -> pd.DataFrame:
    """Per knob, value and observable: mean cost (``wall``, s), mean |rel_error|
    (``error``) and mean noise over the table's mu: what the figure draws."""
    return table.assign(seconds=speed_vs_error.cost(table)).groupby(
        ["knob", "value", "observable"], sort=False).agg(
        wall=("seconds", "mean"), error=("rel_error", lambda e: e.abs().mean()),
        noise=("noise", "mean")).reset_index()


def _pareto_panel(ax, rows: pd.DataFrame, highlight) -> None:
    """One observable: the reference's noise band and cost line, a curve per knob,
    a star per scene."""
    floor = _error_floor(rows["error"])
    ref = rows[rows["knob"] == "reference"]
    if len(ref):
        noise = ref["noise"].iloc[0]
        if np.isfinite(noise):
            ax.axhspan(floor, max(2 * noise, floor), color=GLASS_GREY, lw=0)
        ax.axvline(ref["wall"].iloc[0], color="0.5", ls=":", lw=0.8)
    for knob, (colour, marker) in KNOB_STYLE.items():
        pts = rows[rows["knob"] == knob].sort_values("wall")
        if len(pts):
            ax.plot(pts["wall"], np.maximum(pts["error"], floor), marker=marker,
                    color=OKABE_ITO[colour], mfc="none" if (pts["error"] == 0).all() else None)
    for scene in rows[rows["knob"] == "scene"].itertuples():
        y = max(scene.error, floor)
        ax.plot(scene.wall, y, marker="*", ls="none", color="black",
                ms=9 if scene.value == highlight else 6,
                mfc="none" if scene.error == 0 else "black")
        ax.annotate(str(scene.value), (scene.wall, y), xytext=(3, 2),
                    textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(ticker.FuncFormatter(_one_two_five))
    ax.set_xlabel("engine CPU s per run")


def _one_two_five(value, _pos=None) -> str:
    """Minor log-axis labels at 2 and 5 times a power of ten only (no clutter)."""
    return f"{value:g}" if f"{value:.0e}"[0] in "25" else ""


def _error_floor(errors: pd.Series) -> float:
    """Where a zero error is drawn on a log axis: a decade below the smallest
    nonzero one (1e-6 if there is none)."""
    positive = errors[(errors > 0) & np.isfinite(errors)]
    return float(positive.min()) / 10 if len(positive) else 1e-6


@styled
def not_measured(text: str) -> Figure:
    """A placeholder figure that says why there is nothing to draw."""
    fig = new_figure(SINGLE_MM, 30)
    empty(fig.subplots(), text)
    return fig
