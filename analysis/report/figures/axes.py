"""Axis scales: the mu axis every figure shares, log axes fitted to the data, the
glass-zone band.

The mu axis (where the paper is silent) is logarithmic, and when the sweep has
mu = 0 a symmetric-log axis whose linear part [0, mu_1] (mu_1 the smallest positive
mu) is one decade wide, so mu = 0 sits one decade left of mu_1, is labelled "0", and
a // mark on the axis says that this stretch is not logarithmic. Without mu = 0 the
axis is plainly logarithmic.

The glass zone mu_min..mu_max (``tables.glass_zone``: the mu where every run is
caged) is a light grey band in every panel against mu; where a figure sets the
paper's beside it, the paper's edges are thin dashed dark-grey lines (``paper_zone``).
"""

import numpy as np
from matplotlib import ticker
from matplotlib.path import Path as MPath

from analysis.report.figures.style import GLASS_GREY, empty, has_data

# symlog's linear part [0, linthresh] spans linscale / (1 - 1/base) decades
# (matplotlib's SymmetricalLogTransform): 0.9 makes [0, mu_1] exactly one decade.
LINSCALE = 0.9
PAPER_COLOUR = "0.3"  # the paper's values drawn beside the sweep's
LABEL_MM = 11         # a labelled decade ("10^-3" and its gap) takes this much width
MU_PAD = 10 ** 0.35   # the axis reaches this factor beyond the largest mu
# The // break between mu = 0 and mu_1, in marker coordinates.
_BREAK = MPath([(-1.0, -1.0), (-0.2, 1.0), (0.2, -1.0), (1.0, 1.0)],
               [MPath.MOVETO, MPath.LINETO, MPath.MOVETO, MPath.LINETO])


def format_mu(mu: float) -> str:
    """mu for a label: 0, 10^-k for powers of ten below 0.01, else %g."""
    if mu == 0:
        return "0"
    k = np.log10(mu)
    if abs(k - round(k)) < 1e-9 and mu < 0.01:
        return f"$10^{{{int(round(k))}}}$"
    return f"{mu:g}"


def _tick_label(value, _pos=None) -> str:
    """A log-axis tick: 0, 1, 10, 10^k at decades, %g elsewhere."""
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
        _zero_only_axis(ax)
        return
    lo, hi = positive.min(), positive.max()
    has_zero = bool((mus == 0).any())
    first = _mu_scale(ax, lo, hi, has_zero)
    _mu_ticks(ax, positive, first, hi * MU_PAD, has_zero)
    if has_zero:
        ax.plot([lo / 2], [0.0], transform=ax.get_xaxis_transform(), marker=_BREAK,
                markersize=7, color="black", mew=0.7, clip_on=False, zorder=5,
                markerfacecolor="none")


def _zero_only_axis(ax) -> None:
    """A sweep of mu = 0 alone: a linear axis with its one tick."""
    ax.set_xscale("linear")
    ax.set_xlim(-1.0, 1.0)
    ax.xaxis.set_major_locator(ticker.FixedLocator([0.0]))
    ax.xaxis.set_major_formatter(ticker.FuncFormatter(_tick_label))
    ax.xaxis.set_minor_locator(ticker.NullLocator())


def _mu_scale(ax, lo: float, hi: float, has_zero: bool) -> float:
    """Symlog (mu = 0 one decade below ``lo``) or log scale and limits; returns the
    smallest x of the logarithmic part shown."""
    if has_zero:
        ax.set_xscale("symlog", linthresh=lo, linscale=LINSCALE)
        ax.set_xlim(-0.35 * lo, hi * MU_PAD)
        return lo
    ax.set_xscale("log")
    ax.set_xlim(lo / MU_PAD, hi * MU_PAD)
    return lo / MU_PAD


def width_mm(ax) -> float:
    """The width of ``ax`` in mm, as its figure's grid places it."""
    return ax.get_position().width * ax.figure.get_figwidth() * 25.4


def _mu_ticks(ax, positive, first: float, last: float, has_zero: bool) -> None:
    """As many labelled decades in [first, last] (and 0) as the axes' width holds
    (one per ``LABEL_MM``), every other one or fewer beyond; minor ticks at the other
    decades and at 2..9 times each."""
    k0, k1 = int(np.ceil(np.log10(first) - 1e-9)), int(np.floor(np.log10(last) + 1e-9))
    decades = np.arange(k0, k1 + 1)
    labels = max(2, int(width_mm(ax) // LABEL_MM) - has_zero)
    stride = max(1, int(np.ceil(decades.size / labels)))
    majors = [10.0 ** k for k in decades[::stride]] if decades.size else list(positive)
    minors = [m * 10.0 ** k for k in range(k0 - 1, k1 + 1) for m in range(2, 10)
              if first <= m * 10.0 ** k <= last]
    minors += [10.0 ** k for k in decades if 10.0 ** k not in majors]
    ax.xaxis.set_major_locator(ticker.FixedLocator(([0.0] if has_zero else []) + majors))
    ax.xaxis.set_major_formatter(ticker.FuncFormatter(_tick_label))
    ax.xaxis.set_minor_locator(ticker.FixedLocator(minors))
    ax.xaxis.set_minor_formatter(ticker.NullFormatter())


def glass_band(ax, zone) -> None:
    """The glass zone mu_min..mu_max as a light grey band behind the data (a line at
    a zone of one mu)."""
    if zone is None:
        return
    if zone[1] > zone[0]:
        ax.axvspan(zone[0], zone[1], color=GLASS_GREY, lw=0, zorder=0)
    else:
        ax.axvline(zone[0], color=GLASS_GREY, lw=3, zorder=0)


def paper_zone(ax, mu_min: float, mu_max: float) -> None:
    """The paper's glass-zone edges as thin dashed lines, to set the sweep's own zone
    (``glass_band``) beside; an edge outside the sweep's axis, or a panel without data,
    gets none."""
    if not has_data(ax):
        return
    lo, hi = sorted(ax.get_xlim())
    for edge in (mu_min, mu_max):
        if lo < edge < hi:
            ax.axvline(edge, color=PAPER_COLOUR, lw=0.7, ls=(0, (3, 2)), zorder=0.5)


def log_scale(ax, which: str) -> None:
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
        # 1, 2, 5 x 10^k where the axis is wide enough for them, else 1 x 10^k
        steps = (1, 2, 5) if which == "y" or width_mm(ax) > 3 * LABEL_MM else (1,)
        ticks = [m * 10 ** e for e in k for m in steps if lo <= m * 10 ** e <= hi]
        axis.set_major_locator(ticker.FixedLocator(ticks) if len(ticks) >= 2
                               else ticker.MaxNLocator(3))
        axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    else:
        axis.set_major_locator(ticker.LogLocator(numticks=6))
        axis.set_major_formatter(ticker.FuncFormatter(_tick_label))
    axis.set_minor_formatter(ticker.NullFormatter())


def log_y(ax) -> None:
    """Log y if anything positive was drawn, else a note (unless the panel has one)."""
    if has_data(ax):
        log_scale(ax, "y")
    elif not ax.texts:
        empty(ax)
