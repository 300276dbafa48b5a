"""The Extended Data figures of curves and of structure against mu: ``ed_msd``,
``ed_persistence``, ``ed_chi4`` (dynamics.nc by mu), ``ed_structure`` (summary) and
``ed_forces`` (constraints.nc by mu). The force-network maps are ``maps.ed_force_network``."""

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.dynamics.outputs import TAUS
from analysis.report.tables import column, glass_zone, per_mu
from analysis.report.figures.axes import format_mu, glass_band, log_scale, log_y, mu_axis
from analysis.report.figures.curves import curve_mus, mean_curve, mu_colours, mu_key
from analysis.report.figures.series import (centred_censor, legend, missing_note, series,
                                            unsteady_note)
from analysis.report.figures.style import (DOUBLE_MM, OKABE_ITO, SINGLE_MM, TAU_STYLES, empty,
                                           has_data, new_figure, panel, styled)

# ed_forces: (panel, variable, phase, force, strain) of each panel.
FORCE_PANELS = (("a", "fn_pdf", 0.0, r"$|F_n|$", r"$\gamma$ = 0"),
                ("b", "ft_pdf", 0.0, r"$|F_t|$", r"$\gamma$ = 0"),
                ("c", "fn_pdf", 0.25, r"$|F_n|$", r"$\gamma = \gamma_0$"),
                ("d", "ft_pdf", 0.25, r"$|F_t|$", r"$\gamma = \gamma_0$"))


def _curves_panel(ax, by_mu: Mapping, var: str, colours: dict, *, log: bool,
                  name: str, lag: str = "t") -> list[str]:
    """One curve per mu against the lag (dim ``lag``; log t, t >= 1; log y too where
    ``log``); returns notes (naming the curve ``name``) on the mu whose curve is
    missing or identically zero (not drawable on a log axis)."""
    zero, missing = [], []
    for m in colours:
        curve = mean_curve(by_mu.get(m), var, lag)
        if curve is None or not np.isfinite(curve[1]).any():
            missing.append(m)
            continue
        t, y = curve
        keep = (t >= 1) & np.isfinite(y)
        if log:
            if not np.any(y[keep] > 0):
                zero.append(m)
                continue
            keep &= y > 0
        ax.plot(t[keep], y[keep], color=colours[m], lw=0.9, marker="o" if keep.sum() < 12
                else None, markersize=2)
    if has_data(ax):
        log_scale(ax, "x")
        if log:
            log_scale(ax, "y")
    else:
        empty(ax, "no data")
    ax.set_xlabel("$t$ (cycles)")
    return _curve_notes(name, zero, missing)


def _curve_notes(name: str, zero, missing) -> list[str]:
    notes = []
    if zero:
        notes.append(rf"{name} $\equiv$ 0, not shown: $\mu$ = "
                     + ", ".join(format_mu(m) for m in zero))
    if missing:
        notes.append(rf"no {name}: $\mu$ = " + ", ".join(format_mu(m) for m in missing))
    return notes


def _slope_guides(ax):
    """Power laws t^1 (dashed) and t^2 (dotted) through the middle of the drawn data,
    without changing the limits."""
    if not has_data(ax):
        return
    ax.autoscale(False)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    x = np.geomspace(max(x0, 1.0), x1, 20)
    xm, ym = np.sqrt(x[0] * x[-1]), np.sqrt(y0 * y1)
    for k, ls in ((1.0, "--"), (2.0, ":")):
        ax.plot(x, ym * (x / xm) ** k, color="0.45", lw=0.7, ls=ls, zorder=0.5,
                label=rf"$\propto t^{{{k:g}}}$")


@styled
def ed_msd(dynamics: Mapping) -> Figure:
    """Extended Data: TMSD(t) and RMSD(t) for every mu, and the TMSD of the aged pack
    (origins in the second half of the kept cycles), with t and t^2 guides."""
    fig = new_figure(DOUBLE_MM, 66)
    axd = fig.subplot_mosaic([["a", "b", "c"]])
    colours = mu_colours(curve_mus(dynamics))
    notes = []
    for key, var, lag, label, name in (
            ("a", "tmsd", "t", r"TMSD (cm$^2$)", "TMSD"),
            ("b", "rmsd", "t", r"RMSD (rad$^2$)", "RMSD"),
            ("c", "tmsd_aged", "aged_t", r"TMSD, aged pack (cm$^2$)", "aged TMSD")):
        notes += _curves_panel(axd[key], dynamics, var, colours, log=True, name=name,
                               lag=lag)
        _slope_guides(axd[key])
        axd[key].set_ylabel(label)
        panel(axd[key], key)
    if colours:
        guides = [Line2D([], [], color="0.45", lw=0.7, ls="--", label=r"$\propto t$"),
                  Line2D([], [], color="0.45", lw=0.7, ls=":", label=r"$\propto t^2$")]
        mu_key(fig, list(axd.values()), colours, guides + notes)
    return fig


@styled
def ed_persistence(dynamics: Mapping) -> Figure:
    """Extended Data: self-overlap Q_s(t), Voronoi persistence P_vor(t) and contact
    persistence P_cont(t), with the 1/e level that defines the relaxation times."""
    fig = new_figure(DOUBLE_MM, 62)
    axd = fig.subplot_mosaic([["a", "b", "c"]])
    colours = mu_colours(curve_mus(dynamics))
    notes = []
    for key, var, label, short in (
            ("a", "overlap", "self-overlap $Q_s$", "$Q_s$"),
            ("b", "p_voronoi", r"Voronoi persistence $P_{\rm vor}$", r"$P_{\rm vor}$"),
            ("c", "p_contact", r"contact persistence $P_{\rm cont}$", r"$P_{\rm cont}$")):
        ax = axd[key]
        notes += _curves_panel(ax, dynamics, var, colours, log=False, name=short)
        if has_data(ax):
            ax.axhline(np.exp(-1), color="0.5", lw=0.6, ls="--", zorder=0.5)
            ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel(label)
        panel(ax, key)
    if colours:
        mu_key(fig, [axd["a"], axd["b"], axd["c"]], colours,
               sorted(set(notes)) + ["dashed: 1/e"])
    return fig


@styled
def ed_chi4(dynamics: Mapping) -> Figure:
    """Extended Data: the dynamic susceptibility chi4(t) for every mu."""
    fig = new_figure(SINGLE_MM, 66)
    ax = fig.add_subplot()
    colours = mu_colours(curve_mus(dynamics))
    notes = _curves_panel(ax, dynamics, "chi4", colours, log=False, name=r"$\chi_4$")
    ax.set_ylabel(r"$\chi_4$")
    if colours:
        mu_key(fig, [ax], colours, notes)
    return fig


@styled
def ed_structure(summary: pd.DataFrame) -> Figure:
    """Extended Data: a packing fraction, b rattler fraction (std over runs), c the
    relaxation times over tau_cont."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = new_figure(DOUBLE_MM, 62)
    axd = fig.subplot_mosaic([["a", "b", "c"]])
    for key, name, label in (("a", "phi", r"packing fraction $\phi$"),
                             ("b", "rattler_fraction", "rattler fraction")):
        miss = series(axd[key], mu, column(agg, name), err=column(agg, f"{name}_std"),
                      color=OKABE_ITO["blue"])
        axd[key].set_ylabel(label)
        panel(axd[key], key)
        if not has_data(axd[key]):
            empty(axd[key])
        elif len(miss):
            legend(axd[key], missing_note(label, miss))
    _tau_ratio_panel(axd["c"], agg)
    for key in "abc":
        glass_band(axd[key], zone)
        mu_axis(axd[key], mu)
    return fig


def _tau_ratio_panel(ax, agg) -> None:
    """Every time of ``TAUS`` over tau_cont. The ratio's interval is [lo_x / hi_cont,
    hi_x / lo_cont]; a censored tau_x over an uncensored tau_cont is a lower bound;
    over a censored tau_cont the ratio is undefined and left out."""
    mu = column(agg, "mu")
    cont, cont_lo, cont_hi, cont_cens = centred_censor(agg, "tau_cont")
    notes = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for name in (t for t in TAUS if t != "tau_cont"):
            col, m, label = TAU_STYLES[name]
            value, lo, hi, cens = centred_censor(agg, name)
            ratio = np.where(cont_cens, np.nan, value / cont)
            miss = series(ax, mu, ratio, lo=lo / cont_hi, hi=hi / cont_lo, censored=cens,
                          log=True, color=col, marker=m, label=rf"{label}$/\tau_{{\rm cont}}$")
            notes += missing_note(label, np.setdiff1d(miss, mu[cont_cens]))
    if cont_cens.any():
        notes.append(r"left out where $\tau_{\rm cont}$ is censored")
    if cont_cens.all() and cont_cens.size:
        empty(ax, "no ratio:\n" + r"$\tau_{\rm cont}$ censored at every $\mu$")
    log_y(ax)
    ax.set_ylabel(r"$\tau / \tau_{\rm cont}$")
    panel(ax, "c")
    legend(ax, notes + unsteady_note(agg))


@styled
def ed_forces(constraints: Mapping) -> Figure:
    """Extended Data: PDFs of |Fn| / <|Fn|> and |Ft| / <|Ft|> at gamma = 0 (a, b) and
    gamma = gamma0 (c, d), log density, every mu."""
    fig = new_figure(DOUBLE_MM, 110)
    axd = fig.subplot_mosaic([["a", "b"], ["c", "d"]])
    colours = mu_colours(curve_mus(constraints))
    notes = []
    for key, var, phase, force, strain in FORCE_PANELS:
        ax = axd[key]
        undefined = _force_pdfs(ax, constraints, var, phase, colours)
        if undefined:
            notes.append(rf"{force} undefined: $\mu$ = " + ", ".join(format_mu(m)
                                                                     for m in undefined))
        log_y(ax)
        ax.set_xlabel(rf"{force} / $\langle${force}$\rangle$")
        ax.set_ylabel("PDF")
        panel(ax, key, strain)
    if colours:
        mu_key(fig, [axd[k] for k in "abcd"], colours, sorted(set(notes)))
    return fig


def _force_pdfs(ax, constraints: Mapping, var: str, phase: float, colours: dict) -> list:
    """The PDF ``var`` at ``phase`` of every mu of ``colours`` (positive values);
    returns the mu where it is undefined."""
    undefined = []
    for m in colours:
        curve = mean_curve(constraints[m], var, "force_bin", phase=phase)
        if curve is None or not np.isfinite(curve[1]).any():
            undefined.append(m)
            continue
        x, y = curve
        ok = np.isfinite(y) & (y > 0)
        ax.plot(x[ok], y[ok], color=colours[m], lw=0.8)
    return undefined
