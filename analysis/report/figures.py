"""The paper's figures, redrawn from a sweep's own data with matplotlib.

One function per figure; each takes explicit data and returns a
``matplotlib.figure.Figure`` (no pyplot, no global state, no file paths):

- ``fig1(summary)``: a long-time slopes of TMSD and RMSD (95% CI), b MSD(t = 1)
  (std over runs) with a mu^-2 guide, c tau_cont, tau_vor, tau_qs, tau_tmsd (95% CI)
  with the paper's two insets, drawn beside the panel: log tau against linear mu
  up to mu_min with exp(200 mu) guides, and tau against mu - mu_max for mu > mu_max
  with a slope -3 guide.
- ``fig2(summary, constraints)``: a C-bar, C^pp, Z-bar (solid: cycle average, dashed:
  gamma = 0, dotted: gamma = gamma0) and the mean field Z-bar C-bar / 2, b eta,
  c PDF of C-bar^i with a zoom.
- ``fig3(snapshots)``: C-bar^ij network (upper left) and D2min after one cycle (lower
  right) for up to four mu.
- ``fig4(summary, snapshot=None)``: a largest-cluster fraction (solid) and x-extent
  (dashed) per contact class, its fractal dimension beside it; b network and D2min at
  maximal strain for one mu.
- Extended Data: ``ed_msd(dynamics)``, ``ed_persistence(dynamics)``,
  ``ed_structure(summary)``, ``ed_chi4(dynamics)``, ``ed_forces(constraints)``,
  ``ed_force_network(snapshots)``.

Inputs. ``summary`` is summary.csv (one row per run) or its
``statistics.aggregate_by_mu``; runs of one mu are averaged there (slopes and taus
with their 95% interval, everything else with the standard deviation over runs,
NaN for one run, then no bar is drawn). ``dynamics`` and ``constraints`` map mu to
a dynamics.nc / constraints.nc Dataset or a sequence of them (one per seed): the
curves of one mu are averaged over its runs, lag by lag (runs of different length
average over those that reach the lag). ``snapshots`` map mu to ``map_snapshot``
Datasets, the few arrays a map needs, taken lazily from a run's files.

Choices where the paper is silent:

- **mu axis** (``mu_axis``, shared by every figure): logarithmic, and when the
  sweep has mu = 0 a symmetric-log axis whose linear part [0, mu_1] (mu_1 the
  smallest positive mu) is one decade wide, so mu = 0 sits one decade left of
  mu_1, is labelled "0", and a // mark on the axis says that this stretch is not
  logarithmic. Without mu = 0 the axis is plainly logarithmic.
- **Palette**: Okabe & Ito's colourblind-safe set for categories, viridis for the
  sequence of mu (legend up to ``MAX_LEGEND_MU`` values, a colour bar beyond) and
  for C-bar^ij, cividis for forces, grey levels for D2min (the paper's), with
  vermillion marking particles where D2min is undefined (NaN).
- **Bounds**: a censored time (the run ended before the function crossed) is drawn
  as an open marker with an arrow up. On a log axis an error bar reaching 0 or
  below is drawn down to 1/100 of the value. Values undefined (NaN; e.g. the slope
  of an identically zero RMSD at mu = 0) or not positive on a log axis are left out
  and listed in the legend.
- **Glass zone**: mu_min..mu_max (``claims.glass_zone``: upper 95% bound of the
  TMSD slope < 0.2) is a light grey band in every panel against mu (the paper's red
  lines would read as one more curve among the coloured ones).
- **C^pp at gamma = 0 and gamma0**: Z C / 2 from the window means of Z and C at that
  phase (per sample C^pp = Z C / 2 exactly; the product of means differs from the
  mean of products by their covariance over cycles).
- **Maps**: the box is split along its diagonal, the contact network drawn in the
  upper-left triangle (contacts whose midpoint lies there) over light grey disks,
  the D2min of the disks whose centre lies in the lower right; wall particles pale
  blue (apart from every grey). Only contacts between two mobile disks are drawn,
  as they are analysed. The frame is the pack plus one wall layer. Colour scales
  are shared by the panels of a figure (D2min: log scale between the 2nd and 98th
  percentiles of the positive values shown). Line width follows the disk size in
  the panel; in force networks it grows with |Fn| / <|Fn|>. Fig. 3 and the force
  networks show the mu of ``map_mus``, Fig. 4b that of ``fig4_map_mu``.
- **Legends** sit under their panel (or along the bottom of the figure for a key of
  mu), never over the data.
- Panels without data are drawn empty with a note, never an error.

Sizes: the paper's columns (single ``SINGLE_MM`` = 89 mm, double ``DOUBLE_MM`` =
183 mm), fonts 7 pt, constrained layout. ``save(fig, stem)`` writes stem.png and
stem.pdf atomically.
"""

import functools
import math
from collections.abc import Mapping
from pathlib import Path

import matplotlib as mpl
import numpy as np
import pandas as pd
import xarray as xr
from matplotlib import colors, ticker
from matplotlib.cm import ScalarMappable
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.path import Path as MPath

from analysis.report import speed_vs_error
from analysis.store.atomic import atomic_path
from analysis.report.claims import column, flag, glass_zone, per_mu

FIGURES = ("fig1", "fig2", "fig3", "fig4", "ed_msd", "ed_persistence", "ed_structure",
           "ed_chi4", "ed_forces", "ed_force_network")
SINGLE_MM, DOUBLE_MM = 89.0, 183.0
MM = 1.0 / 25.4
FONT_PT = 7.0
MAX_LEGEND_MU = 8
PDF_MU = 6            # Fig. 2c: at most this many mu, spread over the sweep
MAP_MU = 4            # Fig. 3, Extended Data force networks
PAPER_FIG4_MU = 0.14  # Fig. 4b: the paper's mu (inside its glass zone)
# symlog's linear part [0, linthresh] spans linscale / (1 - 1/base) decades
# (matplotlib's SymmetricalLogTransform): 0.9 makes [0, mu_1] exactly one decade.
LINSCALE = 0.9
MU_LABELS = 4         # at most this many labelled decades on a mu axis (~45 mm wide)
LOG_FLOOR = 1e-2      # a log-axis error bar reaching <= 0 is drawn down to this x value
ZOOM = (3.0, 5.0)     # Fig. 2c inset: C-bar^i range around the chain peak at 4
LEGEND_DROP_PT = 24.0  # legends under a panel start this far below its x axis

OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky": "#56B4E9",
             "green": "#009E73", "yellow": "#F0E442", "blue": "#0072B2",
             "vermillion": "#D55E00", "purple": "#CC79A7"}
WALL_COLOUR, DISK_GREY, GLASS_GREY = "#a6d3ef", "#e4e4e4", "#e6e6e6"
D2MIN_CMAP = colors.ListedColormap(mpl.colormaps["Greys"](np.linspace(0.12, 1.0, 256)))
RC = {
    "font.size": FONT_PT, "axes.labelsize": FONT_PT, "axes.titlesize": FONT_PT,
    "xtick.labelsize": FONT_PT, "ytick.labelsize": FONT_PT, "legend.fontsize": FONT_PT,
    "legend.title_fontsize": FONT_PT, "figure.titlesize": FONT_PT,
    "axes.linewidth": 0.6, "lines.linewidth": 1.0, "lines.markersize": 3.5,
    "xtick.major.width": 0.6, "ytick.major.width": 0.6, "xtick.minor.width": 0.4,
    "ytick.minor.width": 0.4, "xtick.major.size": 2.5, "ytick.major.size": 2.5,
    "xtick.minor.size": 1.5, "ytick.minor.size": 1.5, "legend.frameon": False,
    "legend.handlelength": 1.8, "legend.borderaxespad": 0.3, "legend.labelspacing": 0.25,
    "axes.prop_cycle": mpl.cycler(color=list(OKABE_ITO.values())),
    "pdf.fonttype": 42, "savefig.dpi": 300,
}
# An arrow from just above the marker upwards: a censored value is a lower bound.
_UP = MPath([(0, 0.3), (0, 1), (-0.3, 0.65), (0, 1), (0.3, 0.65)],
            [MPath.MOVETO, MPath.LINETO, MPath.MOVETO, MPath.LINETO, MPath.LINETO])


def _styled(draw):
    """Run a figure function under the module's rcParams (fonts, lines, palette)."""
    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with mpl.rc_context(RC):
            return draw(*args, **kwargs)
    return wrapper


def _figure(width_mm: float, height_mm: float) -> Figure:
    return Figure(figsize=(width_mm * MM, height_mm * MM), layout="constrained")


def save(fig: Figure, stem, dpi: int = 300, formats=("png", "pdf")) -> list[Path]:
    """Write ``stem``.png and ``stem``.pdf atomically (``analysis.store.atomic``).
    Metadata without dates, so the same figure gives the same PDF bytes. Returns the
    paths written."""
    stem = Path(stem)
    written = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        metadata = {"CreationDate": None} if fmt == "pdf" else {}
        with atomic_path(path, digest=False) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)
        written.append(path)
    return written


# --------------------------------------------------------------------- mu axis
def format_mu(mu: float) -> str:
    """mu for a label: 0, 10^-k for powers of ten below 0.01, else %g."""
    if mu == 0:
        return "0"
    k = np.log10(mu)
    if abs(k - round(k)) < 1e-9 and mu < 0.01:
        return f"$10^{{{int(round(k))}}}$"
    return f"{mu:g}"


def _tick_label(value, _pos=None) -> str:
    if value == 0:
        return "0"
    k = np.log10(abs(value))
    if abs(k - round(k)) < 1e-9:
        k = int(round(k))
        return {0: "1", 1: "10"}.get(k, f"$10^{{{k}}}$")
    return f"{value:g}"


def mu_axis(ax, mus, label: str = r"friction coefficient $\mu$") -> None:
    """Make the x axis of ``ax`` a mu axis for the sweep ``mus`` (see the module
    docstring): symlog with mu = 0 one decade left of the smallest positive mu when
    the sweep has mu = 0, log otherwise, linear with one tick for a sweep of mu = 0
    alone. Call it for every axes against mu, after plotting."""
    mus = np.unique(np.asarray([m for m in np.ravel(mus) if np.isfinite(m)], dtype=float))
    positive = mus[mus > 0]
    ax.set_xlabel(label)
    if mus.size == 0:
        ax.set_xticks([])
        return
    if positive.size == 0:
        ax.set_xscale("linear")
        ax.set_xlim(-1.0, 1.0)
        ax.xaxis.set_major_locator(ticker.FixedLocator([0.0]))
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(_tick_label))
        ax.xaxis.set_minor_locator(ticker.NullLocator())
        return
    lo, hi = positive.min(), positive.max()
    pad = 10 ** 0.35
    has_zero = bool((mus == 0).any())
    if has_zero:
        ax.set_xscale("symlog", linthresh=lo, linscale=LINSCALE)
        ax.set_xlim(-0.35 * lo, hi * pad)
        first = lo
    else:
        ax.set_xscale("log")
        ax.set_xlim(lo / pad, hi * pad)
        first = lo / pad
    k0, k1 = int(np.ceil(np.log10(first) - 1e-9)), int(np.floor(np.log10(hi * pad) + 1e-9))
    decades = np.arange(k0, k1 + 1)
    stride = max(1, int(np.ceil(decades.size / MU_LABELS)))
    majors = [10.0 ** k for k in decades[::stride]] if decades.size else list(positive)
    minors = [m * 10.0 ** k for k in range(k0 - 1, k1 + 1) for m in range(2, 10)
              if first <= m * 10.0 ** k <= hi * pad]
    minors += [10.0 ** k for k in decades if 10.0 ** k not in majors]
    ax.xaxis.set_major_locator(ticker.FixedLocator(([0.0] if has_zero else []) + majors))
    ax.xaxis.set_major_formatter(ticker.FuncFormatter(_tick_label))
    ax.xaxis.set_minor_locator(ticker.FixedLocator(minors))
    ax.xaxis.set_minor_formatter(ticker.NullFormatter())
    if has_zero:  # the // break between 0 and mu_1
        brk = MPath([(-1.0, -1.0), (-0.2, 1.0), (0.2, -1.0), (1.0, 1.0)],
                    [MPath.MOVETO, MPath.LINETO, MPath.MOVETO, MPath.LINETO])
        ax.plot([lo / 2], [0.0], transform=ax.get_xaxis_transform(), marker=brk,
                markersize=7, color="black", mew=0.7, clip_on=False, zorder=5,
                markerfacecolor="none")


def _glass_band(ax, zone) -> None:
    """The glass zone mu_min..mu_max as a light grey band behind the data (a line at
    a zone of one mu)."""
    if zone is None:
        return
    if zone[1] > zone[0]:
        ax.axvspan(zone[0], zone[1], color=GLASS_GREY, lw=0, zorder=0)
    else:
        ax.axvline(zone[0], color=GLASS_GREY, lw=3, zorder=0)


# ---------------------------------------------------------- colours and keys
def mu_colours(mus) -> dict:
    """mu -> colour: viridis by rank (stopping short of its palest yellow)."""
    mus = sorted(set(float(m) for m in mus))
    if len(mus) == 1:
        return {mus[0]: mpl.colormaps["viridis"](0.35)}
    return {m: mpl.colormaps["viridis"](0.88 * k / (len(mus) - 1)) for k, m in enumerate(mus)}


def _mu_key(fig, axes, colours: dict, notes=(), under=None) -> None:
    """Which colour is which mu: for a few mu a legend (under the axes ``under`` if
    given, else along the bottom of the figure), for many a colour bar beside
    ``axes``. ``notes`` (text, or artists such as guide lines) join the legend."""
    mus = sorted(colours)
    handles = [n if isinstance(n, Line2D) else Line2D([], [], ls="none", label=n)
               for n in notes]
    if len(mus) <= MAX_LEGEND_MU:
        handles = [Line2D([], [], color=colours[m], label=rf"$\mu$ = {format_mu(m)}")
                   for m in mus] + handles
    else:
        cmap = colors.ListedColormap([colours[m] for m in mus])
        norm = colors.BoundaryNorm(np.arange(len(mus) + 1) - 0.5, len(mus))
        bar = fig.colorbar(ScalarMappable(norm, cmap), ax=axes, location="right",
                           aspect=30, pad=0.01)
        ticks = np.unique(np.linspace(0, len(mus) - 1, min(len(mus), 7)).round().astype(int))
        bar.set_ticks(ticks, labels=[format_mu(mus[k]) for k in ticks])
        bar.set_label(r"$\mu$")
        bar.ax.minorticks_off()
    if not handles:
        return
    if under is not None:
        _legend_under(under, handles)
    else:
        fig.legend(handles=handles, loc="outside lower center",
                   ncols=min(len(handles), 6 if len(axes) > 1 else 3))


def _legend_under(ax, handles) -> None:
    """A legend below the x label of ``ax`` (outside the data, so nothing overlaps;
    constrained layout makes room for it)."""
    offset = mpl.transforms.ScaledTranslation(0, -LEGEND_DROP_PT / 72, ax.figure.dpi_scale_trans)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
              bbox_transform=ax.transAxes + offset, ncols=2 if len(handles) > 3 else 1,
              columnspacing=1.0, handlelength=1.6)


def _note(ax, text: str) -> None:
    """A note in the middle of the panel."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center",
            color="0.35", wrap=True)


def _empty(ax, text: str = "no data") -> None:
    """A panel without data: the note, and no y ticks that would suggest a scale."""
    _note(ax, text)
    ax.set_yticks([])


def _panel(ax, letter: str, title: str = "") -> None:
    ax.set_title(f"$\\bf{{{letter}}}$  {title}".rstrip(), loc="left")


# ------------------------------------------------------------------ plotting
def _series(ax, x, y, *, lo=None, hi=None, err=None, censored=None, log=False,
            color="black", marker="o", ls="-", label=None, lw=None):
    """One observable against mu: a line through the defined points, markers, error
    bars from (lo, hi) or from y -+ err, censored points open with an arrow up.
    Returns the mu where the value is undefined (NaN, or <= 0 on a log axis)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n = y.size
    lo = y - np.asarray(err, dtype=float) if err is not None else (
        np.full(n, np.nan) if lo is None else np.asarray(lo, dtype=float))
    hi = y + np.asarray(err, dtype=float) if err is not None else (
        np.full(n, np.nan) if hi is None else np.asarray(hi, dtype=float))
    cens = np.zeros(n, dtype=bool) if censored is None else np.asarray(censored, dtype=bool)
    ok = np.isfinite(x) & np.isfinite(y) & ((y > 0) if log else True)
    missing = x[~ok & np.isfinite(x)]
    if not ok.any():
        return missing
    xs, ys, cs = x[ok], y[ok], cens[ok]
    ax.plot(xs, ys, ls=ls, color=color, marker=marker, markevery=list(np.flatnonzero(~cs)),
            label=label, lw=lw)
    los, his = lo[ok], hi[ok]
    if log:
        los = np.where(np.isfinite(los) & (los <= 0), ys * LOG_FLOOR, los)
    down = np.where(np.isfinite(los) & ~cs, np.maximum(ys - los, 0.0), 0.0)
    up = np.where(np.isfinite(his) & ~cs, np.maximum(his - ys, 0.0), 0.0)
    bars = (down > 0) | (up > 0)
    if bars.any():
        ax.errorbar(xs[bars], ys[bars], yerr=[down[bars], up[bars]], fmt="none",
                    ecolor=color, elinewidth=0.6, capsize=1.5, capthick=0.6)
    if cs.any():
        ax.plot(xs[cs], ys[cs], ls="none", marker=marker, mfc="white", mec=color, mew=0.8)
        ax.plot(xs[cs], ys[cs], ls="none", marker=_UP, markersize=14, mfc="none",
                mec=color, mew=0.8)
    return missing


def _missing_note(name: str, missing) -> list[str]:
    """A legend line for the mu where ``name`` is undefined (left out)."""
    if len(missing) == 0:
        return []
    shown = ", ".join(format_mu(m) for m in missing[:3]) + (" ..." if len(missing) > 3 else "")
    return [rf"no {name}: $\mu$ = {shown}"]


def _legend(ax, notes=(), censored=False) -> None:
    """The panel's legend under it: its labelled artists, an open-marker entry for
    censored values if any are drawn, then ``notes`` as text lines. Nothing for a
    panel without data (its note says so)."""
    if not _has_data(ax):
        return
    handles, _ = ax.get_legend_handles_labels()
    if censored:
        handles.append(Line2D([], [], ls="none", marker="o", mfc="white", mec="black",
                              label=r"open, $\uparrow$: lower bound"))
    handles += [Line2D([], [], ls="none", label=n) for n in notes]
    if handles:
        _legend_under(ax, handles)


def _has_data(ax) -> bool:
    return any(len(line.get_xdata()) for line in ax.get_lines()) or bool(ax.collections)


def _log_scale(ax, which: str) -> None:
    """Log scale on the ``which`` ("x" or "y") axis, fitted to the data drawn: decades
    labelled (at most six), or for a range under two decades ticks at 1, 2, 5 x 10^k
    in plain numbers; no minor labels, so none crowds the axis."""
    axis = ax.xaxis if which == "x" else ax.yaxis
    (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    ax.relim()
    ax.autoscale_view()
    lo, hi = ax.get_xlim() if which == "x" else ax.get_ylim()
    if hi / lo < 100:
        k = np.arange(np.floor(np.log10(lo)), np.ceil(np.log10(hi)) + 1)
        ticks = [m * 10 ** e for e in k for m in (1, 2, 5) if lo <= m * 10 ** e <= hi]
        axis.set_major_locator(ticker.FixedLocator(ticks) if len(ticks) >= 2
                               else ticker.MaxNLocator(3))
        axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    else:
        axis.set_major_locator(ticker.LogLocator(numticks=6))
        axis.set_major_formatter(ticker.FuncFormatter(_tick_label))
    axis.set_minor_formatter(ticker.NullFormatter())


def _log_y(ax) -> None:
    """Log y if anything positive was drawn, else a note (unless the panel has one)."""
    if _has_data(ax):
        _log_scale(ax, "y")
    elif not ax.texts:
        _empty(ax)


def _centred_censor(agg, name):
    return (column(agg, name), column(agg, f"{name}_lo"), column(agg, f"{name}_hi"),
            flag(agg, f"{name}_censored"))


# --------------------------------------------------------------- run curves
def _runs(value) -> list:
    """A mapping value as a list of Datasets (None and empty entries dropped)."""
    if value is None:
        return []
    if isinstance(value, xr.Dataset):
        return [value]
    return [ds for ds in value if ds is not None]


def mean_curve(runs, var: str, dim: str, **sel):
    """(coordinate, values) of ``var`` along ``dim`` averaged over the Datasets
    ``runs`` (outer join on the coordinate, NaN skipped); ``sel`` picks e.g. a
    phase (nearest). None when no run has the variable."""
    arrays = []
    for ds in _runs(runs):
        if var not in ds.variables:
            continue
        da = ds[var]
        if sel:
            da = da.sel(sel, method="nearest")
        if dim not in da.dims or da.sizes[dim] == 0:
            continue
        if dim not in da.coords:
            da = da.assign_coords({dim: np.arange(da.sizes[dim])})
        arrays.append(da.reset_coords(drop=True).load())
    if not arrays:
        return None
    da = arrays[0] if len(arrays) == 1 else xr.concat(arrays, "run", join="outer").mean(
        "run", skipna=True)
    return da[dim].values.astype(float), da.values.astype(float)


def _curve_mus(by_mu: Mapping) -> list[float]:
    return sorted(float(m) for m, v in by_mu.items() if _runs(v))


def choose_mus(mus, n: int) -> list[float]:
    """At most ``n`` of ``mus``, spread evenly by rank (ends included)."""
    mus = sorted(set(float(m) for m in mus))
    if len(mus) <= n:
        return mus
    return [mus[k] for k in np.unique(np.linspace(0, len(mus) - 1, n).round().astype(int))]


# ------------------------------------------------------------------ figure 1
@_styled
def fig1(summary: pd.DataFrame) -> Figure:
    """Fig. 1: long-time slopes, MSD(t = 1), relaxation times against mu."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = _figure(DOUBLE_MM, 68)
    axd = fig.subplot_mosaic([["a", "b", "c", "l"], ["a", "b", "c", "r"]],
                             width_ratios=[1, 1, 1.1, 0.75])
    blue, orange = OKABE_ITO["blue"], OKABE_ITO["orange"]

    ax = axd["a"]
    notes = []
    for name, c, m, label in (("tmsd", blue, "o", "TMSD"), ("rmsd", orange, "s", "RMSD")):
        miss = _series(ax, mu, column(agg, f"{name}_slope"), lo=column(agg, f"{name}_slope_lo"),
                       hi=column(agg, f"{name}_slope_hi"), color=c, marker=m, label=label)
        notes += _missing_note(f"{label} slope", miss)
    if _has_data(ax):  # caged, diffusive, ballistic
        for level in (0, 1, 2):
            ax.axhline(level, color="0.75", lw=0.5, ls=":", zorder=0)
    else:
        _empty(ax)
    ax.set_ylabel("long-time slope of log MSD")
    _panel(ax, "a")
    _legend(ax, notes)

    ax = axd["b"]
    notes = []
    for name, c, m, label in (("tmsd", blue, "o", r"TMSD (cm$^2$)"),
                              ("rmsd", orange, "s", r"RMSD (rad$^2$)")):
        miss = _series(ax, mu, column(agg, f"{name}_1"), err=column(agg, f"{name}_1_std"),
                       log=True, color=c, marker=m, label=label)
        notes += _missing_note(label.split()[0], miss)
    _power_guide(ax, mu, column(agg, "tmsd_1"))
    _log_y(ax)
    ax.set_ylabel("MSD($t$ = 1)")
    _panel(ax, "b")
    _legend(ax, notes)

    taus = (("tau_cont", OKABE_ITO["green"], "o", r"$\tau_{\rm cont}$"),
            ("tau_vor", OKABE_ITO["purple"], "s", r"$\tau_{\rm vor}$"),
            ("tau_qs", blue, "^", r"$\tau_{\rm qs}$"),
            ("tau_tmsd", "black", "D", r"$\tau_{\rm TMSD}$"))
    ax = axd["c"]
    notes = []
    for name, c, m, label in taus:
        value, lo, hi, cens = _centred_censor(agg, name)
        miss = _series(ax, mu, value, lo=lo, hi=hi, censored=cens, log=True, color=c,
                       marker=m, label=label)
        notes += _missing_note(label, miss)
    _log_y(ax)
    ax.set_ylabel(r"relaxation time $\tau$ (cycles)")
    _panel(ax, "c")
    _legend(ax, notes, censored=any(flag(agg, f"{name}_censored").any() for name, *_ in taus))

    for key in "abc":
        _glass_band(axd[key], zone)
        mu_axis(axd[key], mu)
    _tau_insets(axd["l"], axd["r"], agg, taus, zone)
    return fig


def _power_guide(ax, mu, y, exponent=-2.0):
    """A mu^exponent guide over the decade below the minimum of ``y`` at positive mu
    (from the smallest positive mu at most, so it stays on the log part of the axis),
    three times above the data so it does not hide it."""
    ok = np.isfinite(y) & (y > 0) & (mu > 0)
    if not ok.any():
        return
    k = np.flatnonzero(ok)[np.argmin(y[ok])]
    start = max(mu[k] / 10, mu[mu > 0].min())
    if start >= mu[k]:
        return
    x = np.geomspace(start, mu[k], 20)
    guide = 3 * y[k] * (x / mu[k]) ** exponent
    ax.plot(x, guide, color="0.55", lw=0.8, zorder=0.8)
    ax.annotate(rf"$\propto\mu^{{{exponent:g}}}$", (x[10], guide[10]), xytext=(3, 3),
                textcoords="offset points", color="0.4", ha="left", va="bottom")


def _tau_insets(left, right, agg, taus, zone):
    """The paper's insets of Fig. 1c as two small panels: log tau vs linear mu up to
    mu_min (exp(200 mu) guides, grey), and tau vs mu - mu_max above mu_max (slope -3)."""
    mu = column(agg, "mu")
    _panel(left, "c", r"small $\mu$")
    _panel(right, "c", r"$\mu > \mu_{\max}$")
    if zone is None:
        for ax in (left, right):
            _note(ax, "no glass zone:\n" + r"$\mu_{\min}$, $\mu_{\max}$ undefined")
            ax.set_xticks([])
            ax.set_yticks([])
        return
    below, above = mu <= zone[0], mu > zone[1]
    for ax, keep, x in ((left, below, mu), (right, above, mu - zone[1])):
        for name, c, m, _ in taus:
            value, lo, hi, cens = _centred_censor(agg, name)
            _series(ax, x[keep], value[keep], lo=lo[keep], hi=hi[keep], censored=cens[keep],
                    log=True, color=c, marker=m, lw=0.8)
    for ax, guide in ((left, "exp"), (right, "power")):
        if not _has_data(ax):
            _note(ax, "no $\\mu$ here")
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        if guide == "power":
            _log_scale(ax, "x")
        _log_scale(ax, "y")
        ax.autoscale(False)
        xlim = ax.get_xlim()
        ys = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
        ys = np.concatenate([y[np.isfinite(y) & (y > 0)] for y in ys])
        y0 = float(np.exp(np.mean(np.log(ys))))
        if guide == "exp":
            x = np.linspace(*xlim, 20)
            for shift in (0.1, 1.0, 10.0):
                ax.plot(x, shift * y0 * np.exp(200 * (x - x.mean())), color="0.7", lw=0.6,
                        zorder=0.5)
        else:
            x = np.geomspace(*xlim, 20)
            ax.plot(x, y0 * (x / np.sqrt(xlim[0] * xlim[1])) ** -3.0, color="0.6", lw=0.6,
                    zorder=0.5)
    left.set_xlabel(r"$\mu$")
    right.set_xlabel(r"$\mu - \mu_{\max}$")


# ------------------------------------------------------------------ figure 2
@_styled
def fig2(summary: pd.DataFrame, constraints: Mapping) -> Figure:
    """Fig. 2: constraints and coordination, eta, PDF of C-bar^i."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = _figure(DOUBLE_MM, 68)
    axd = fig.subplot_mosaic([["a", "b", "c", "z"]], width_ratios=[1, 1, 1, 0.6])

    ax = axd["a"]
    z, c = column(agg, "zbar"), column(agg, "cbar")
    colours = {"Z": OKABE_ITO["blue"], "Cpp": OKABE_ITO["vermillion"], "C": OKABE_ITO["green"]}
    _series(ax, mu, z, err=column(agg, "zbar_std"), color=colours["Z"])
    _series(ax, mu, column(agg, "cpp"), err=column(agg, "cpp_std"), color=colours["Cpp"],
            marker="s")
    _series(ax, mu, c, err=column(agg, "cbar_std"), color=colours["C"], marker="^")
    for phase, ls in (("gamma0", "--"), ("gammamax", ":")):
        zp, cp = column(agg, f"z_{phase}"), column(agg, f"cbar_{phase}")
        for y, key in ((zp, "Z"), (zp * cp / 2, "Cpp"), (cp, "C")):
            _series(ax, mu, y, color=colours[key], marker="none", ls=ls, lw=0.8)
    _series(ax, mu, z * c / 2, color="0.4", marker="none", ls="-.", lw=0.7)
    handles = [Line2D([], [], color=colours["Z"], marker="o", label=r"$\overline{Z}$"),
               Line2D([], [], color=colours["Cpp"], marker="s", label=r"$\overline{C^{pp}}$"),
               Line2D([], [], color=colours["C"], marker="^", label=r"$\overline{C}$"),
               Line2D([], [], color="black", label="cycle average"),
               Line2D([], [], color="black", ls="--", lw=0.8, label=r"$\gamma$ = 0"),
               Line2D([], [], color="black", ls=":", lw=0.8, label=r"$\gamma = \gamma_0$"),
               Line2D([], [], color="0.4", ls="-.", lw=0.7,
                      label=r"$\overline{Z}\,\overline{C}/2$")]
    if _has_data(ax):
        _legend_under(ax, handles)
    else:
        _empty(ax)
    ax.set_ylabel("contacts, constraints")
    _panel(ax, "a")

    ax = axd["b"]
    etas = (("eta_break", OKABE_ITO["vermillion"], "o", r"$\eta_{\rm break}$"),
            ("eta_slide", OKABE_ITO["blue"], "s", r"$\eta_{\rm slide}$"),
            ("eta_lock", OKABE_ITO["green"], "^", r"$\eta_{\rm lock}$"))
    for name, col, m, label in etas:
        _series(ax, mu, column(agg, name), err=column(agg, f"{name}_std"), color=col,
                marker=m, label=label)
    _series(ax, mu, column(agg, "eta_break_any"), color=OKABE_ITO["vermillion"],
            marker="none", ls="--", lw=0.7, label=r"$\eta_{\rm break}$, any sample")
    if not _has_data(ax):
        _empty(ax)
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("probability per cycle")
    _panel(ax, "b")
    _legend(ax)
    for key in "ab":
        _glass_band(axd[key], zone)
        mu_axis(axd[key], mu)

    _cbar_particle_pdf(fig, axd["c"], axd["z"], constraints)
    return fig


def _cbar_particle_pdf(fig, ax, zoom, constraints):
    curves = {}
    for m in choose_mus(_curve_mus(constraints), PDF_MU):
        curve = mean_curve(constraints[m], "cbar_particle_pdf", "cbar_bin")
        if curve is not None and np.isfinite(curve[1]).any():
            curves[m] = curve
    _panel(ax, "c")
    _panel(zoom, "c", "zoom")
    ax.set_xlabel(r"$\overline{C^i}$")
    ax.set_ylabel("PDF")
    zoom.set_xlabel(r"$\overline{C^i}$")
    if not curves:
        for a in (ax, zoom):
            _empty(a)
        return
    colours = mu_colours(curves)
    x_max, y_zoom = 1.0, 0.0
    for m, (x, y) in curves.items():
        for a in (ax, zoom):
            a.plot(x, y, color=colours[m], lw=0.8)
        nonzero = np.flatnonzero(np.nan_to_num(y) > 1e-3 * np.nanmax(y))
        if nonzero.size:
            x_max = max(x_max, x[nonzero[-1]])
        window = (x >= ZOOM[0]) & (x <= ZOOM[1])
        if window.any():
            y_zoom = max(y_zoom, float(np.nanmax(y[window])))
    ax.set_xlim(0, x_max + 0.5)
    ax.set_ylim(bottom=0)
    zoom.set_xlim(*ZOOM)
    zoom.set_ylim(0, 1.1 * y_zoom if y_zoom > 0 else 1.0)
    height = min(zoom.get_ylim()[1], ax.get_ylim()[1])
    ax.indicate_inset((ZOOM[0], 0, ZOOM[1] - ZOOM[0], height), inset_ax=None,
                      edgecolor="0.3", linestyle=":", lw=0.8, alpha=1)
    _mu_key(fig, [ax, zoom], colours, under=ax)


# ---------------------------------------------------------------------- maps
def _sorted_slice(values: xr.DataArray, low: float, high: float) -> slice:
    """Records whose non-decreasing ``values`` lie in [low, high], found by bisection
    with O(log n) single-element reads: a lazily opened netCDF column is never read
    whole."""
    n = values.size

    def first(pred):
        a, b = 0, n
        while a < b:
            mid = (a + b) // 2
            if pred(float(values[mid].values)):
                b = mid
            else:
                a = mid + 1
        return a
    return slice(first(lambda v: v >= low), first(lambda v: v > high))


def _contacts_between(ds, rows: slice, mobile, force: str | None = None):
    i = np.asarray(ds["i"][rows].values, dtype=np.int64)
    j = np.asarray(ds["j"][rows].values, dtype=np.int64)
    keep = mobile[i] & mobile[j]
    out = [i[keep], j[keep]]
    if force is not None:
        out.append(np.asarray(ds[force][rows].values, dtype=float)[keep])
    return out


def map_snapshot(traj: xr.Dataset, constraints: xr.Dataset | None = None,
                 d2min: xr.Dataset | None = None, cycle_contacts: xr.Dataset | None = None,
                 traj_quarter: xr.Dataset | None = None,
                 contact_samples: xr.Dataset | None = None) -> xr.Dataset:
    """What a map of one run needs, read lazily from its files (any but traj.nc may
    be None): positions at the D2min reference frame (``reference_frame`` attribute
    of d2min.nc, else the frame at the first window cycle) and, from traj_quarter.nc,
    a quarter cycle later; radius, wall; D2min after one cycle and at maximal strain;
    the C-bar^ij of the window cycle that starts closest to that frame; |Fn| of the
    contacts at that frame (cycle_contacts.nc, gamma = 0) and a quarter cycle later
    (contacts.nc, gamma = gamma0, if kept). Contacts between mobile disks only.
    Records are found by bisection on their sorted frame / cycle / sample columns, so
    memory stays that of one frame. Returns a Dataset on dims atom, cbar_contact,
    fn_contact, fnq_contact."""
    times = np.asarray(traj["time"].values, dtype=float)
    if d2min is not None and "reference_frame" in d2min.attrs:
        frame = int(d2min.attrs["reference_frame"])
    elif constraints is not None and constraints.sizes.get("cycle_start", 0):
        first = float(constraints["cycle_start"].values[0])
        frame = int(np.argmin(np.abs(times - first)))
    else:
        frame = 0
    t_ref = float(times[frame])
    xy = np.asarray(traj["coordinates"][frame, :, :2].values, dtype=float)
    n = xy.shape[0]
    wall = np.asarray(traj["wall"].values).astype(bool)
    mobile = ~wall
    nan = np.full(n, np.nan)
    attrs = {"mu": float(traj.attrs.get("mu", np.nan)), "frame": frame, "time": t_ref}
    data = {"x": ("atom", xy[:, 0]), "y": ("atom", xy[:, 1]),
            "radius": ("atom", np.asarray(traj["radius"].values, dtype=float)),
            "wall": ("atom", wall)}
    quarter = nan, nan
    if traj_quarter is not None and traj_quarter.sizes.get("frame", 0):
        q_times = np.asarray(traj_quarter["time"].values, dtype=float)
        k = int(np.argmin(np.abs(q_times - (t_ref + 0.25))))
        if abs(q_times[k] - (t_ref + 0.25)) < 0.1:
            q = np.asarray(traj_quarter["coordinates"][k, :, :2].values, dtype=float)
            quarter = q[:, 0], q[:, 1]
            attrs["quarter_time"] = float(q_times[k])
    data["xq"], data["yq"] = ("atom", quarter[0]), ("atom", quarter[1])
    for name in ("d2min_cycle", "d2min_quarter"):
        values = d2min[name].values if d2min is not None and name in d2min else nan
        data[name] = ("atom", np.asarray(values, dtype=float))

    empty = [np.zeros(0, dtype=np.int64)] * 2 + [np.zeros(0)]
    cbar = empty
    if constraints is not None and constraints.sizes.get("cycle_start", 0) \
            and constraints.sizes.get("contact", 0):
        starts = np.asarray(constraints["cycle_start"].values, dtype=float)
        cycle = float(starts[np.argmin(np.abs(starts - t_ref))])
        rows = _sorted_slice(constraints["cycle"], cycle - 1e-6, cycle + 1e-6)
        cbar = _contacts_between(constraints, rows, mobile, "cbar")
        attrs["cbar_cycle"] = cycle
    fn = empty
    if cycle_contacts is not None and cycle_contacts.sizes.get("record", 0):
        rows = _sorted_slice(cycle_contacts["frame"], frame, frame)
        fn = _contacts_between(cycle_contacts, rows, mobile, "fn")
    fnq = empty
    if contact_samples is not None and contact_samples.sizes.get("record", 0):
        s_times = np.asarray(contact_samples["cycle"].values, dtype=float)
        s = int(np.argmin(np.abs(s_times - (t_ref + 0.25))))
        if abs(s_times[s] - (t_ref + 0.25)) < 1e-6:
            rows = _sorted_slice(contact_samples["sample"], s, s)
            fnq = _contacts_between(contact_samples, rows, mobile, "fn")
            attrs["fnq_time"] = float(s_times[s])
    for prefix, dim, (ci, cj, value), name in (
            ("cbar", "cbar_contact", cbar, "cbar"), ("fn", "fn_contact", fn, "fn"),
            ("fnq", "fnq_contact", fnq, "fnq")):
        data[f"{prefix}_i"], data[f"{prefix}_j"] = (dim, ci), (dim, cj)
        data[name] = (dim, value)
    return xr.Dataset(data, attrs=attrs)


def map_mus(summary: pd.DataFrame, available, n: int = MAP_MU) -> list[float]:
    """The mu of Fig. 3's panels, like the paper's: the smallest, the largest below
    mu_min (approaching the glass zone), the one inside the zone closest (in log) to
    its geometric centre, and the largest. Without a glass zone, or to fill up when
    those coincide, mu spread by rank. At most ``n``, sorted."""
    mus = sorted(set(float(m) for m in available))
    if len(mus) <= n:
        return mus
    zone = glass_zone(per_mu(summary))
    picks = [mus[0]]
    if zone is not None:
        below = [m for m in mus if m < zone[0]]
        inside = [m for m in mus if zone[0] <= m <= zone[1] and m > 0]
        if below:
            picks.append(below[-1])
        if inside:
            centre = np.sqrt(zone[0] * zone[1]) if zone[0] > 0 else zone[1]
            picks.append(min(inside, key=lambda m: abs(np.log(m / centre))))
    picks.append(mus[-1])
    picks = sorted(set(picks))[:n]
    for m in choose_mus(mus, n) + mus:  # fill up: spread by rank, then in order
        if len(picks) >= n:
            break
        if m not in picks:
            picks.append(m)
    return sorted(picks)


def fig4_map_mu(available) -> float | None:
    """Fig. 4b's mu: the available positive mu closest in log to the paper's 0.14."""
    positive = [float(m) for m in available if float(m) > 0]
    if positive:
        return min(positive, key=lambda m: abs(np.log(m / PAPER_FIG4_MU)))
    return float(min(available)) if len(available) else None


def _map_norms(snaps, *d2min_vars):
    """Shared log norm of the D2min variables of the snapshots' mobile disks."""
    values = [s[v].values[~s["wall"].values.astype(bool)] for s in snaps for v in d2min_vars]
    values = np.concatenate(values) if values else np.zeros(0)
    positive = values[np.isfinite(values) & (values > 0)]
    if positive.size:
        lo, hi = np.percentile(positive, [2, 98])
        hi = hi if hi > lo else lo * 10
        return colors.LogNorm(lo, hi, clip=True)
    return colors.LogNorm(1e-6, 1.0, clip=True)


def _line_width(ax_width_mm: float, box_width_cm: float) -> float:
    """Contact line width (pt): a quarter of a small disk's diameter in the panel."""
    pt_per_cm = ax_width_mm / 25.4 * 72 / max(box_width_cm, 1e-9)
    return float(np.clip(0.25 * pt_per_cm, 0.15, 2.5))


def _map_panel(ax, snap, *, network: str, d2min_var: str, quarter: bool, lw: float,
               net_norm, net_cmap, d2_norm) -> bool:
    """Network in the upper-left triangle, D2min in the lower right; False (and a
    note) when the snapshot lacks the positions asked for."""
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ax.spines.values():
        side.set_visible(False)
    x = snap["xq" if quarter else "x"].values
    y = snap["yq" if quarter else "y"].values
    if not np.isfinite(x).any():
        _note(ax, "no frame at maximal strain" if quarter else "no positions")
        return False
    r, wall = snap["radius"].values, snap["wall"].values.astype(bool)
    x0, x1, y0, y1 = _pack_box(x, y, r, wall)
    upper = (y - y0) / (y1 - y0) > (x - x0) / (x1 - x0)
    d2 = snap[d2min_var].values
    face = np.empty((x.size, 4))
    face[:] = colors.to_rgba(DISK_GREY)
    lower = ~upper & ~wall
    defined = lower & np.isfinite(d2)
    face[defined] = D2MIN_CMAP(d2_norm(np.where(d2[defined] > 0, d2[defined], d2_norm.vmin)))
    face[lower & ~np.isfinite(d2)] = colors.to_rgba(OKABE_ITO["vermillion"])
    face[wall] = colors.to_rgba(WALL_COLOUR)
    ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy",
                                        offsets=np.c_[x, y], offset_transform=ax.transData,
                                        facecolors=face, edgecolors="none", zorder=1))
    ci, cj = snap[f"{network}_i"].values, snap[f"{network}_j"].values
    value = snap[network].values
    if ci.size:
        mid_u = ((x[ci] + x[cj]) / 2 - x0) / (x1 - x0)
        mid_v = ((y[ci] + y[cj]) / 2 - y0) / (y1 - y0)
        keep = (mid_v > mid_u) & np.isfinite(value)
        segments = np.stack([np.c_[x[ci], y[ci]], np.c_[x[cj], y[cj]]], axis=1)[keep]
        widths = lw
        if network != "cbar":  # force chains: wider for larger |Fn| / <|Fn|>
            widths = lw * np.clip(value[keep] / net_norm.vmax * 2, 0.3, 2.5)
        lines = LineCollection(segments, cmap=net_cmap, norm=net_norm, linewidths=widths,
                               capstyle="round", zorder=2)
        lines.set_array(value[keep])
        ax.add_collection(lines)
    ax.plot([x0, x1], [y0, y1], color="black", lw=0.5, zorder=3)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    return True


def _map_key(fig, cax, mappable, label):
    bar = fig.colorbar(mappable, cax=cax, orientation="horizontal")
    bar.set_label(label)
    return bar


def _map_grid(fig, keys, n_cols):
    """Panels ``keys`` in rows of ``n_cols`` (each two mosaic columns wide, so any
    layout has a left and a right half) over a row of two colour keys, k1 and k2."""
    rows = []
    for k in range(0, len(keys), n_cols):
        row = [key for key in keys[k:k + n_cols] for _ in (0, 1)]
        rows.append(row + ["."] * (2 * n_cols - len(row)))
    mosaic = rows + [["k1"] * n_cols + ["k2"] * n_cols]
    return fig.subplot_mosaic(mosaic, height_ratios=[1] * len(rows) + [0.05],
                              empty_sentinel=".")


def _pack_box(x, y, r, wall):
    """The map's frame: the mobile disks' extent plus a wall layer's thickness (the
    side walls reach higher than the pack; the frame stops at its top)."""
    mobile = ~wall & np.isfinite(x)
    if not mobile.any():
        mobile = np.isfinite(x)
    margin = 2 * float(np.nanmax(r[mobile]))
    return (float(np.nanmin(x[mobile])) - margin, float(np.nanmax(x[mobile])) + margin,
            float(np.nanmin(y[mobile])) - margin, float(np.nanmax(y[mobile])) + margin)


def _box_width(snap) -> float:
    if not np.isfinite(snap["x"].values).any():
        return 1.0
    x0, x1, _, _ = _pack_box(snap["x"].values, snap["y"].values, snap["radius"].values,
                             snap["wall"].values.astype(bool))
    return x1 - x0


def _box_aspect(snaps) -> float:
    """Height over width of the first snapshot's frame (1 if there is none)."""
    for snap in snaps:
        if np.isfinite(snap["x"].values).any():
            x0, x1, y0, y1 = _pack_box(snap["x"].values, snap["y"].values,
                                       snap["radius"].values, snap["wall"].values.astype(bool))
            return float(np.clip((y1 - y0) / (x1 - x0), 0.3, 3.0))
    return 1.0


def _snapshots(snapshots: Mapping):
    return {float(m): s for m, s in sorted(snapshots.items()) if s is not None}


@_styled
def fig3(snapshots: Mapping) -> Figure:
    """Fig. 3: C-bar^ij network (upper left) and D2min after one cycle (lower right),
    one panel per mu of ``snapshots`` (``map_snapshot`` Datasets; use ``map_mus``)."""
    snaps = _snapshots(snapshots)
    n = len(snaps)
    n_cols = 1 if n <= 1 else 2
    width = 120 if n > 1 else SINGLE_MM
    rows = max(1, -(-n // n_cols))
    fig = _figure(width, 24 + 0.95 * width / n_cols * _box_aspect(snaps.values()) * rows)
    if not snaps:
        ax = fig.add_subplot()
        ax.set_axis_off()
        _note(ax, "no maps: no run with a trajectory")
        return fig
    letters = [chr(ord("a") + k) for k in range(n)]
    axd = _map_grid(fig, letters, n_cols)
    net_norm, net_cmap = colors.Normalize(0, 2), mpl.colormaps["viridis"]
    d2_norm = _map_norms(snaps.values(), "d2min_cycle")
    for letter, (m, snap) in zip(letters, snaps.items()):
        ax = axd[letter]
        _map_panel(ax, snap, network="cbar", d2min_var="d2min_cycle", quarter=False,
                   lw=_line_width(width / n_cols, _box_width(snap)), net_norm=net_norm,
                   net_cmap=net_cmap, d2_norm=d2_norm)
        _panel(ax, letter, rf"$\mu$ = {format_mu(m)}")
    _map_key(fig, axd["k1"], ScalarMappable(net_norm, net_cmap), r"$\overline{C^{ij}}$")
    _map_key(fig, axd["k2"], ScalarMappable(d2_norm, D2MIN_CMAP),
             r"$D^2_{\min}$, one cycle (cm$^2$)" "\nvermillion: undefined")
    return fig


# ------------------------------------------------------------------ figure 4
CLASSES = (("le1", OKABE_ITO["blue"], r"$\overline{C^{ij}} \leq 1$"),
           ("mid", OKABE_ITO["orange"], r"$1 < \overline{C^{ij}} \leq 1.99$"),
           ("gt199", OKABE_ITO["green"], r"$\overline{C^{ij}} > 1.99$"))


@_styled
def fig4(summary: pd.DataFrame, snapshot: xr.Dataset | None = None) -> Figure:
    """Fig. 4: percolation of the C-bar^ij network per contact class (a: fraction of
    contacts in the largest cluster, solid; its x-extent, dashed; beside it the
    box-counting dimension, dotted) and b the network and D2min at maximal strain of
    one run (``snapshot``, see ``fig4_map_mu``)."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = _figure(DOUBLE_MM, 72)
    axd = fig.subplot_mosaic([["a", "d", "b"], ["a", "d", "k"]],
                             width_ratios=[1.25, 0.75, 1.0], height_ratios=[1, 0.05])
    ax, dim = axd["a"], axd["d"]
    for cls, col, label in CLASSES:
        _series(ax, mu, column(agg, f"cluster_fraction_{cls}"),
                err=column(agg, f"cluster_fraction_{cls}_std"), color=col, label=label)
        _series(ax, mu, column(agg, f"cluster_xextent_{cls}"),
                err=column(agg, f"cluster_xextent_{cls}_std"), color=col, marker="s",
                ls="--", lw=0.8)
        _series(dim, mu, column(agg, f"cluster_dimension_{cls}"),
                err=column(agg, f"cluster_dimension_{cls}_std"), color=col, marker="^",
                ls=":")
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        handles += [Line2D([], [], color="black", marker="o", label="cluster fraction"),
                    Line2D([], [], color="black", marker="s", ls="--", lw=0.8,
                           label="x-extent / box")]
        _legend_under(ax, handles)
    else:
        _empty(ax)
    if not _has_data(dim):
        _empty(dim)
    ax.set_ylim(-0.03, 1.08)
    ax.set_ylabel("largest cluster: fraction, x-extent")
    dim.set_ylabel("fractal dimension")
    _panel(ax, "a")
    _panel(dim, "a", "dimension")
    for a in (ax, dim):
        _glass_band(a, zone)
        mu_axis(a, mu)

    mb = axd["b"]
    title = "no map"
    net_norm, net_cmap = colors.Normalize(0, 2), mpl.colormaps["viridis"]
    if snapshot is not None:
        d2_norm = _map_norms([snapshot], "d2min_quarter")
        _map_panel(mb, snapshot, network="cbar", d2min_var="d2min_quarter", quarter=True,
                   lw=_line_width(DOUBLE_MM / 3, _box_width(snapshot)), net_norm=net_norm, net_cmap=net_cmap,
                   d2_norm=d2_norm)
        title = rf"$\mu$ = {format_mu(snapshot.attrs.get('mu', np.nan))}, maximal strain"
        bar = fig.colorbar(ScalarMappable(d2_norm, D2MIN_CMAP), ax=mb, location="right",
                           shrink=0.7, pad=0.02)
        bar.set_label(r"$D^2_{\min}$, quarter cycle (cm$^2$)")
        _map_key(fig, axd["k"], ScalarMappable(net_norm, net_cmap), r"$\overline{C^{ij}}$")
    else:
        mb.set_axis_off()
        axd["k"].set_axis_off()
        _note(mb, "no map: no run with a trajectory")
    _panel(mb, "b", title)
    return fig


# ------------------------------------------------------------ Extended Data
def _curves_panel(ax, by_mu: Mapping, var: str, colours: dict, *, log_y: bool,
                  name: str) -> list[str]:
    """One curve per mu against the lag t (log t, t >= 1); returns notes (naming the
    curve ``name``) on the mu whose curve is missing or identically zero (not
    drawable on a log axis)."""
    zero, missing = [], []
    for m in colours:
        curve = mean_curve(by_mu.get(m), var, "t")
        if curve is None or not np.isfinite(curve[1]).any():
            missing.append(m)
            continue
        t, y = curve
        keep = (t >= 1) & np.isfinite(y)
        if log_y:
            if not np.any(y[keep] > 0):
                zero.append(m)
                continue
            keep &= y > 0
        ax.plot(t[keep], y[keep], color=colours[m], lw=0.9, marker="o" if keep.sum() < 12
                else None, markersize=2)
    notes = []
    if zero:
        notes.append(rf"{name} $\equiv$ 0, not shown: $\mu$ = "
                     + ", ".join(format_mu(m) for m in zero))
    if missing:
        notes.append(rf"no {name}: $\mu$ = " + ", ".join(format_mu(m) for m in missing))
    if _has_data(ax):
        _log_scale(ax, "x")
        if log_y:
            _log_scale(ax, "y")
    else:
        _empty(ax, "no data")
    ax.set_xlabel("$t$ (cycles)")
    return notes


def _slope_guides(ax):
    """Power laws t^1 (dashed) and t^2 (dotted) through the middle of the drawn data,
    without changing the limits."""
    if not _has_data(ax):
        return
    ax.autoscale(False)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    x = np.geomspace(max(x0, 1.0), x1, 20)
    xm, ym = np.sqrt(x[0] * x[-1]), np.sqrt(y0 * y1)
    for k, ls in ((1.0, "--"), (2.0, ":")):
        ax.plot(x, ym * (x / xm) ** k, color="0.45", lw=0.7, ls=ls, zorder=0.5,
                label=rf"$\propto t^{{{k:g}}}$")


@_styled
def ed_msd(dynamics: Mapping) -> Figure:
    """Extended Data: TMSD(t) and RMSD(t) for every mu, with t and t^2 guides."""
    fig = _figure(DOUBLE_MM, 70)
    axd = fig.subplot_mosaic([["a", "b"]])
    colours = mu_colours(_curve_mus(dynamics))
    notes = {}
    for key, var, label in (("a", "tmsd", r"TMSD (cm$^2$)"), ("b", "rmsd", r"RMSD (rad$^2$)")):
        notes[key] = _curves_panel(axd[key], dynamics, var, colours, log_y=True,
                                   name=var.upper())
        _slope_guides(axd[key])
        axd[key].set_ylabel(label)
        _panel(axd[key], key)
    if colours:
        guides = [Line2D([], [], color="0.45", lw=0.7, ls="--", label=r"$\propto t$"),
                  Line2D([], [], color="0.45", lw=0.7, ls=":", label=r"$\propto t^2$")]
        _mu_key(fig, [axd["a"], axd["b"]], colours, guides + notes["a"] + notes["b"])
    return fig


@_styled
def ed_persistence(dynamics: Mapping) -> Figure:
    """Extended Data: self-overlap Q_s(t), Voronoi persistence P_vor(t) and contact
    persistence P_cont(t), with the 1/e level that defines the relaxation times."""
    fig = _figure(DOUBLE_MM, 62)
    axd = fig.subplot_mosaic([["a", "b", "c"]])
    colours = mu_colours(_curve_mus(dynamics))
    notes = []
    for key, var, label, short in (
            ("a", "overlap", "self-overlap $Q_s$", "$Q_s$"),
            ("b", "p_voronoi", r"Voronoi persistence $P_{\rm vor}$", r"$P_{\rm vor}$"),
            ("c", "p_contact", r"contact persistence $P_{\rm cont}$", r"$P_{\rm cont}$")):
        ax = axd[key]
        notes += _curves_panel(ax, dynamics, var, colours, log_y=False, name=short)
        if _has_data(ax):
            ax.axhline(np.exp(-1), color="0.5", lw=0.6, ls="--", zorder=0.5)
            ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel(label)
        _panel(ax, key)
    if colours:
        _mu_key(fig, [axd["a"], axd["b"], axd["c"]], colours,
                sorted(set(notes)) + ["dashed: 1/e"])
    return fig


@_styled
def ed_chi4(dynamics: Mapping) -> Figure:
    """Extended Data: the dynamic susceptibility chi4(t) for every mu."""
    fig = _figure(SINGLE_MM, 66)
    ax = fig.add_subplot()
    colours = mu_colours(_curve_mus(dynamics))
    notes = _curves_panel(ax, dynamics, "chi4", colours, log_y=False, name=r"$\chi_4$")
    ax.set_ylabel(r"$\chi_4$")
    if colours:
        _mu_key(fig, [ax], colours, notes)
    return fig


@_styled
def ed_structure(summary: pd.DataFrame) -> Figure:
    """Extended Data: a packing fraction, b rattler fraction (std over runs), c the
    relaxation times over tau_cont. The ratio's interval is [lo_x / hi_cont,
    hi_x / lo_cont]; a censored tau_x over an uncensored tau_cont is a lower bound;
    over a censored tau_cont the ratio is undefined and left out."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = _figure(DOUBLE_MM, 62)
    axd = fig.subplot_mosaic([["a", "b", "c"]])
    for key, name, label in (("a", "phi", r"packing fraction $\phi$"),
                             ("b", "rattler_fraction", "rattler fraction")):
        miss = _series(axd[key], mu, column(agg, name), err=column(agg, f"{name}_std"),
                       color=OKABE_ITO["blue"])
        axd[key].set_ylabel(label)
        _panel(axd[key], key)
        if not _has_data(axd[key]):
            _empty(axd[key])
        elif len(miss):
            _legend(axd[key], _missing_note(label, miss))
    ax = axd["c"]
    cont, cont_lo, cont_hi, cont_cens = _centred_censor(agg, "tau_cont")
    notes = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for name, col, m, label in (("tau_vor", OKABE_ITO["purple"], "s", r"$\tau_{\rm vor}$"),
                                    ("tau_qs", OKABE_ITO["blue"], "^", r"$\tau_{\rm qs}$"),
                                    ("tau_tmsd", "black", "D", r"$\tau_{\rm TMSD}$")):
            value, lo, hi, cens = _centred_censor(agg, name)
            ratio = np.where(cont_cens, np.nan, value / cont)
            miss = _series(ax, mu, ratio, lo=lo / cont_hi, hi=hi / cont_lo, censored=cens,
                           log=True, color=col, marker=m, label=rf"{label}$/\tau_{{\rm cont}}$")
            notes += _missing_note(label, np.setdiff1d(miss, mu[cont_cens]))
    if cont_cens.any():
        notes.append(r"left out where $\tau_{\rm cont}$ is censored")
    if cont_cens.all() and cont_cens.size:
        _empty(ax, "no ratio:\n" + r"$\tau_{\rm cont}$ censored at every $\mu$")
    _log_y(ax)
    ax.set_ylabel(r"$\tau / \tau_{\rm cont}$")
    _panel(ax, "c")
    _legend(ax, notes)
    for key in "abc":
        _glass_band(axd[key], zone)
        mu_axis(axd[key], mu)
    return fig


@_styled
def ed_forces(constraints: Mapping) -> Figure:
    """Extended Data: PDFs of |Fn| / <|Fn|> and |Ft| / <|Ft|> at gamma = 0 (a, b) and
    gamma = gamma0 (c, d), log density, every mu."""
    fig = _figure(DOUBLE_MM, 110)
    axd = fig.subplot_mosaic([["a", "b"], ["c", "d"]])
    colours = mu_colours(_curve_mus(constraints))
    notes = []
    panels = (("a", "fn_pdf", 0.0, r"$|F_n|$", r"$\gamma$ = 0"),
              ("b", "ft_pdf", 0.0, r"$|F_t|$", r"$\gamma$ = 0"),
              ("c", "fn_pdf", 0.25, r"$|F_n|$", r"$\gamma = \gamma_0$"),
              ("d", "ft_pdf", 0.25, r"$|F_t|$", r"$\gamma = \gamma_0$"))
    for key, var, phase, force, strain in panels:
        ax = axd[key]
        undefined = []
        for m in colours:
            curve = mean_curve(constraints[m], var, "force_bin", phase=phase)
            if curve is None or not np.isfinite(curve[1]).any():
                undefined.append(m)
                continue
            x, y = curve
            ok = np.isfinite(y) & (y > 0)
            ax.plot(x[ok], y[ok], color=colours[m], lw=0.8)
        if undefined:
            notes.append(rf"{force} undefined: $\mu$ = " + ", ".join(format_mu(m)
                                                                     for m in undefined))
        _log_y(ax)
        ax.set_xlabel(rf"{force} / $\langle${force}$\rangle$")
        ax.set_ylabel("PDF")
        _panel(ax, key, strain)
    if colours:
        _mu_key(fig, [axd[k] for k in "abcd"], colours, sorted(set(notes)))
    return fig


@_styled
def ed_force_network(snapshots: Mapping) -> Figure:
    """Extended Data: normal-force network (upper left; colour and width from
    |Fn| / <|Fn|> of the panel) and D2min (lower right) for each mu of ``snapshots``,
    at gamma = 0 (first row, D2min after one cycle) and at gamma = gamma0 (second
    row, contacts from contacts.nc and D2min at maximal strain; drawn when kept)."""
    snaps = _snapshots(snapshots)
    n = max(1, len(snaps))
    width = DOUBLE_MM if n > 2 else 120 if n == 2 else SINGLE_MM
    fig = _figure(width, 26 + 2 * 0.95 * width / n * _box_aspect(snaps.values()))
    if not snaps:
        ax = fig.add_subplot()
        ax.set_axis_off()
        _note(ax, "no maps: no run with a trajectory")
        return fig
    keys = [[f"r{row}c{k}" for k in range(n)] for row in (0, 1)]
    axd = _map_grid(fig, keys[0] + keys[1], n)
    f_norm, f_cmap = colors.Normalize(0, 3), mpl.colormaps["cividis"]
    d2_norm = _map_norms(list(snaps.values()), "d2min_cycle", "d2min_quarter")
    letters = iter("abcdefghijklmnop")
    for row, (network, d2, quarter, strain) in enumerate(
            (("fn", "d2min_cycle", False, r"$\gamma$ = 0"),
             ("fnq", "d2min_quarter", True, r"$\gamma = \gamma_0$"))):
        for k, (m, snap) in enumerate(snaps.items()):
            ax = axd[keys[row][k]]
            mean = np.nanmean(snap[network].values) if snap[network].size else np.nan
            scaled = snap.assign({network: snap[network] / mean}) if np.isfinite(mean) else snap
            drawn = _map_panel(ax, scaled, network=network, d2min_var=d2, quarter=quarter,
                               lw=0.6 * _line_width(width / n, _box_width(snap)),
                               net_norm=f_norm, net_cmap=f_cmap, d2_norm=d2_norm)
            if drawn and not snap[network].size:
                ax.text(0.02, 0.98, "no contacts stored\n(keep_contact_samples)"
                        if quarter else "no contacts stored", transform=ax.transAxes,
                        va="top", color="0.3")
            _panel(ax, next(letters), rf"$\mu$ = {format_mu(m)}, {strain}")
    _map_key(fig, axd["k1"], ScalarMappable(f_norm, f_cmap),
             r"$|F_n| / \langle |F_n| \rangle$")
    _map_key(fig, axd["k2"], ScalarMappable(d2_norm, D2MIN_CMAP),
             r"$D^2_{\min}$ (cm$^2$)" "\ntop: one cycle, bottom: quarter\nvermillion: undefined")
    return fig


# --------------------------------------------------------------- speed vs error
OBSERVABLE_LABELS = {"zbar": r"$\bar Z$", "cbar": r"$\bar C$", "cpp": r"$C^{pp}$",
                     "eta_lock": r"$\eta_{\rm lock}$", "phi": r"$\phi$",
                     "tmsd_1": r"TMSD$(t=1)$"}
KNOB_STYLE = {"timestep": ("blue", "o"), "strain_rate": ("vermillion", "s"),
              "n_mobile": ("green", "^"), "samples_per_cycle": ("purple", "D"),
              "window_cycles": ("orange", "v")}


@_styled
def pareto(table: pd.DataFrame, highlight: str | None = None) -> Figure:
    """Error against cost (engine CPU seconds per run), one panel per observable,
    one curve per knob (its values in order of cost), every scene as a star; the
    grey band is the reference's noise (2 standard errors), the dotted line the
    reference's cost. |rel_error| on a log axis: a variant with no error at all is
    drawn hollow at the panel's floor. ``highlight``: a scene (knob = scene row)
    whose star is drawn larger. Several mu: errors averaged over them."""
    names = [n for n in OBSERVABLE_LABELS if n in set(table["observable"])]
    rows_n = math.ceil(len(names) / 3)
    fig = _figure(DOUBLE_MM, 42 * rows_n + 12)
    axes = fig.subplots(rows_n, 3, squeeze=False).ravel()
    mean = table.assign(seconds=speed_vs_error.cost(table)).groupby(
        ["knob", "value", "observable"], sort=False).agg(
        wall=("seconds", "mean"), error=("rel_error", lambda e: e.abs().mean()),
        noise=("noise", "mean")).reset_index()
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


def _pareto_panel(ax, rows: pd.DataFrame, highlight) -> None:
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


@_styled
def not_measured(text: str) -> Figure:
    """A placeholder figure that says why there is nothing to draw."""
    fig = _figure(SINGLE_MM, 30)
    _empty(fig.subplots(), text)
    return fig
