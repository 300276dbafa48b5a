"""Curves of the runs (MSD, persistence, PDFs): one per mu, averaged over its runs,
coloured by mu, with the key that says which colour is which mu.

``by_mu`` mappings take mu to a dynamics.nc / constraints.nc Dataset or a sequence
of them (one per seed): the curves of one mu are averaged over its runs, lag by lag
(runs of different length average over those that reach the lag).
"""

from collections.abc import Mapping

import matplotlib as mpl
import numpy as np
import xarray as xr
from matplotlib import colors
from matplotlib.cm import ScalarMappable
from matplotlib.lines import Line2D

from analysis.report.figures.axes import format_mu
from analysis.report.figures.style import legend_under

MAX_LEGEND_MU = 8     # a legend of mu up to this many values, a colour bar beyond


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


def curve_mus(by_mu: Mapping) -> list[float]:
    """The mu of ``by_mu`` that have at least one run, sorted."""
    return sorted(float(m) for m, v in by_mu.items() if _runs(v))


def choose_mus(mus, n: int) -> list[float]:
    """At most ``n`` of ``mus``, spread evenly by rank (ends included)."""
    mus = sorted(set(float(m) for m in mus))
    if len(mus) <= n:
        return mus
    return [mus[k] for k in np.unique(np.linspace(0, len(mus) - 1, n).round().astype(int))]


def mu_colours(mus) -> dict:
    """mu -> colour: viridis by rank (stopping short of its palest yellow)."""
    mus = sorted(set(float(m) for m in mus))
    if len(mus) == 1:
        return {mus[0]: mpl.colormaps["viridis"](0.35)}
    return {m: mpl.colormaps["viridis"](0.88 * k / (len(mus) - 1)) for k, m in enumerate(mus)}


def mu_key(fig, axes, colours: dict, notes=(), under=None) -> None:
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
        _mu_colour_bar(fig, axes, colours)
    if not handles:
        return
    if under is not None:
        legend_under(under, handles)
    else:
        fig.legend(handles=handles, loc="outside lower center",
                   ncols=min(len(handles), 6 if len(axes) > 1 else 3))


def _mu_colour_bar(fig, axes, colours: dict) -> None:
    """A colour bar of the mu in ``colours``, one band each, beside ``axes``."""
    mus = sorted(colours)
    cmap = colors.ListedColormap([colours[m] for m in mus])
    norm = colors.BoundaryNorm(np.arange(len(mus) + 1) - 0.5, len(mus))
    bar = fig.colorbar(ScalarMappable(norm, cmap), ax=axes, location="right",
                       aspect=30, pad=0.01)
    ticks = np.unique(np.linspace(0, len(mus) - 1, min(len(mus), 7)).round().astype(int))
    bar.set_ticks(ticks, labels=[format_mu(mus[k]) for k in ticks])
    bar.set_label(r"$\mu$")
    bar.ax.minorticks_off()
