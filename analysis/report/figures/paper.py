"""The paper's main figures against mu: Fig. 1 (dynamics), Fig. 2 (constraints) and
Fig. 4 (percolation; its map, panel b, is drawn by ``maps.strain_map``).

- ``fig1(summary)``: a long-time slopes of TMSD and RMSD (95% CI), b MSD(t = 1)
  (std over runs) with a mu^-2 guide, c tau_cont, tau_vor, tau_qs, tau_tmsd (95% CI)
  with the paper's two insets, drawn beside the panel: log tau against linear mu
  up to mu_min with exp(200 mu) guides, and tau against mu - mu_max for mu > mu_max
  with a slope -3 guide. Each run's own value is a small faint marker behind its mu's
  mean (from a per-run summary), and the paper's zone edges, mu = 0.02 and 0.2, are
  dashed lines beside the sweep's grey band.
- ``fig2(summary, constraints)``: a C-bar, C^pp, Z-bar (solid: cycle average, dashed:
  gamma = 0, dotted: gamma = gamma0) and the mean field Z-bar C-bar / 2, b eta,
  c PDF of C-bar^i with a zoom.
- ``fig4(summary, snapshot=None)``: a largest-cluster fraction (solid) and x-extent
  (dashed) per contact class, its fractal dimension beside it; b network and D2min at
  maximal strain for one mu.

C^pp at gamma = 0 and gamma0 (where the paper is silent) is Z C / 2 from the window
means of Z and C at that phase (per sample C^pp = Z C / 2 exactly; the product of
means differs from the mean of products by their covariance over cycles).
"""

from collections.abc import Mapping

import numpy as np
import pandas as pd
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.constraints.percolation import CONTACT_CLASSES
from analysis.dynamics.outputs import TAUS
from analysis.report.claims import PAPER_MU_MAX, PAPER_MU_MIN
from analysis.report.figures.axes import (PAPER_COLOUR, glass_band, log_scale, log_y,
                                          mu_axis, paper_zone)
from analysis.report.figures.curves import choose_mus, curve_mus, mean_curve, mu_colours, mu_key
from analysis.report.figures.maps import strain_map
from analysis.report.figures.series import (SEED_ALPHA, SEED_MARKER, centred_censor, legend,
                                            missing_note, seed_points, series, unsteady_note)
from analysis.report.figures.style import (DOUBLE_MM, OKABE_ITO, TAU_STYLES, empty, has_data,
                                           legend_under, new_figure, note, panel, styled)
from analysis.report.fits import DECAY_SPAN, fits_table
from analysis.report.tables import column, flag, glass_zone, per_mu

PDF_MU = 6            # Fig. 2c: at most this many mu, spread over the sweep
ZOOM = (3.0, 5.0)     # Fig. 2c inset: C-bar^i range around the chain peak at 4
# Fig. 4a: the colour of each contact class of ``CONTACT_CLASSES``, in its order.
CLASS_COLOURS = dict(zip(CONTACT_CLASSES, (OKABE_ITO["blue"], OKABE_ITO["orange"],
                                           OKABE_ITO["green"])))


# ------------------------------------------------------------------ figure 1
@styled
def fig1(summary: pd.DataFrame) -> Figure:
    """Fig. 1: long-time slopes, MSD(t = 1), relaxation times against mu."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = new_figure(DOUBLE_MM, 68)
    axd = fig.subplot_mosaic([["a", "b", "c", "l"], ["a", "b", "c", "r"]],
                             width_ratios=[1, 1, 1.1, 0.75])
    fitted = fits_table(summary)
    _slopes_panel(axd["a"], agg, summary)
    _msd_at_one_panel(axd["b"], agg, summary, fitted)
    _taus_panel(axd["c"], agg, summary)
    for key in "abc":
        glass_band(axd[key], zone)
        mu_axis(axd[key], mu)
        paper_zone(axd[key], PAPER_MU_MIN, PAPER_MU_MAX)
    _tau_insets(axd["l"], axd["r"], agg, zone, fitted)
    return fig


def _slopes_panel(ax, agg, runs) -> None:
    """Fig. 1a: long-time slopes of log TMSD and log RMSD, and of the aged pack's TMSD
    (the glass zone's test) where measured, levels 0, 1, 2 dotted; the legend also
    keys the figure's run markers and the paper's zone edges."""
    mu, notes = column(agg, "mu"), []
    styles = [("tmsd", OKABE_ITO["blue"], "o", "TMSD"),
              ("rmsd", OKABE_ITO["orange"], "s", "RMSD")]
    if np.isfinite(column(agg, "tmsd_aged_slope")).any():
        styles.append(("tmsd_aged", OKABE_ITO["vermillion"], "D", "aged TMSD"))
    for name, c, m, label in styles:
        seed_points(ax, runs, f"{name}_slope", color=c, marker=m)
        miss = series(ax, mu, column(agg, f"{name}_slope"), lo=column(agg, f"{name}_slope_lo"),
                      hi=column(agg, f"{name}_slope_hi"), color=c, marker=m, label=label)
        notes += missing_note(f"{label} slope", miss)
    if has_data(ax):  # caged, diffusive, ballistic
        for level in (0, 1, 2):
            ax.axhline(level, color="0.75", lw=0.5, ls=":", zorder=0)
        _slope_range(ax, agg, runs, [name for name, *_ in styles])
        if "n_runs" not in runs.columns:
            ax.plot([], [], ls="none", marker="o", ms=SEED_MARKER, color="0.3",
                    alpha=SEED_ALPHA, label="one run")
        ax.plot([], [], color=PAPER_COLOUR, lw=0.7, ls=(0, (3, 2)),
                label=r"paper's $\mu_{\min}$, $\mu_{\max}$")
    else:
        empty(ax)
    ax.set_ylabel("long-time slope of log MSD")
    panel(ax, "a")
    legend(ax, notes)


def _slope_range(ax, agg, runs, names, margin=0.3) -> None:
    """The slopes' axis spans the levels 0 to 2 and every mean and run value, not the
    intervals: two seeds that disagree give a t interval of +-10 and more, which would
    squeeze every slope into a band (their bars run to the frame instead)."""
    values = [column(table, f"{name}_slope") for table in (agg, runs) for name in names]
    values = np.concatenate([v[np.isfinite(v)] for v in values] + [np.array([0.0, 2.0])])
    ax.set_ylim(values.min() - margin, values.max() + margin)


def _msd_at_one_panel(ax, agg, runs, fitted) -> None:
    """Fig. 1b: TMSD and RMSD at t = 1 cycle, with the paper's mu^-2 guide and the
    scene's fitted power law on TMSD's falling flank (``fitted``: fits.csv)."""
    mu, notes = column(agg, "mu"), []
    for name, c, m, label in (("tmsd", OKABE_ITO["blue"], "o", r"TMSD (cm$^2$)"),
                              ("rmsd", OKABE_ITO["orange"], "s", r"RMSD (rad$^2$)")):
        seed_points(ax, runs, f"{name}_1", log=True, color=c, marker=m)
        miss = series(ax, mu, column(agg, f"{name}_1"), err=column(agg, f"{name}_1_std"),
                      log=True, color=c, marker=m, label=label)
        notes += missing_note(label.split()[0], miss)
    _power_guide(ax, mu, column(agg, "tmsd_1"))
    _fitted_cage(ax, fitted)
    log_y(ax)
    ax.set_ylabel("MSD($t$ = 1)")
    panel(ax, "b")
    legend(ax, notes)


def _taus_panel(ax, agg, runs) -> None:
    """Fig. 1c: every relaxation time of ``TAUS``, censored ones as lower bounds."""
    mu, notes = column(agg, "mu"), []
    for name in TAUS:
        c, m, label = TAU_STYLES[name]
        seed_points(ax, runs, name, log=True, color=c, marker=m)
        value, lo, hi, cens = centred_censor(agg, name)
        miss = series(ax, mu, value, lo=lo, hi=hi, censored=cens, log=True, color=c,
                      marker=m, label=label)
        notes += missing_note(label, miss)
    log_y(ax)
    ax.set_ylabel(r"relaxation time $\tau$ (cycles)")
    panel(ax, "c")
    # the runs that are not steady once, for the whole figure, under its widest panel:
    # under each, the note widened the narrow panels' legends past the figure's edge
    legend(ax, notes + unsteady_note(agg),
           censored=any(flag(agg, f"{name}_censored").any() for name in TAUS))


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
    # on a white ground: the paper's zone edge (a dashed line) may run through it
    ax.annotate(rf"$\propto\mu^{{{exponent:g}}}$", (x[10], guide[10]), xytext=(3, 3),
                textcoords="offset points", color="0.4", ha="left", va="bottom",
                bbox=dict(fc="white", ec="none", pad=0.5, alpha=0.85))


def _fitted_cage(ax, fitted) -> None:
    """The fitted TMSD(t = 1) power law over its flank, dashed, its exponent in the
    legend (its interval in fits.csv: a second legend line squeezes every panel)."""
    rows = fitted[fitted["quantity"] == "tmsd1_exponent"]
    if rows.empty:
        return
    row = rows.iloc[0]
    x = np.geomspace(float(row["mu"].split()[0]), row["edge"], 20)
    ax.plot(x, row["prefactor"] * x ** row["value"], color=OKABE_ITO["blue"], lw=0.8,
            ls="--", label=rf"fit $\propto\mu^{{{row['value']:.2g}}}$")


def _tau_insets(left, right, agg, zone, fitted):
    """The paper's insets of Fig. 1c as two small panels: log tau vs linear mu up to
    mu_min (exp(200 mu) guides, grey), and tau vs mu - mu_max above mu_max (slope -3),
    each with the scene's fitted branches (``fitted``: ``fits.fits_table``) dashed."""
    mu = column(agg, "mu")
    panel(left, "c", r"small $\mu$")
    panel(right, "c", r"$\mu > \mu_{\max}$")
    if zone is None:
        for ax in (left, right):
            note(ax, "no glass zone:\n" + r"$\mu_{\min}$, $\mu_{\max}$" + "\nundefined")
            ax.set_xticks([])
            ax.set_yticks([])
        return
    below, above = mu <= zone[0], mu > zone[1]
    for ax, keep, x in ((left, below, mu), (right, above, mu - zone[1])):
        for name in TAUS:
            c, m, _ = TAU_STYLES[name]
            value, lo, hi, cens = centred_censor(agg, name)
            series(ax, x[keep], value[keep], lo=lo[keep], hi=hi[keep], censored=cens[keep],
                   log=True, color=c, marker=m, lw=0.8)
    left.set_xlabel(r"$\mu$")
    right.set_xlabel(r"$\mu - \mu_{\max}$")
    for ax, guide in ((left, "exp"), (right, "power")):
        if not has_data(ax):
            note(ax, "no $\\mu$ here")
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        _inset_guides(ax, guide)
        _fitted_branches(ax, fitted, "growth_rate" if guide == "exp" else "decay_exponent")


def _inset_guides(ax, guide: str) -> None:
    """Log scales of an inset and its grey guides through the geometric mean of the
    drawn times: exp(200 mu) at three heights (``guide`` "exp"), or a slope -3 power
    law ("power")."""
    if guide == "power":
        log_scale(ax, "x")
    log_scale(ax, "y")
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


def _short(value: float) -> str:
    """A fitted number for a narrow inset: whole from 10 on, two digits below."""
    return f"{value:.0f}" if abs(value) >= 10 else f"{value:.2g}"


def _fitted_branches(ax, fitted, quantity: str) -> None:
    """Each time's fitted branch ``quantity`` across the inset, dashed in its colour,
    and in the corner the first fitted time's parameter (95% interval) beside the
    paper's (every time's is in fits.csv: four would hide the data)."""
    rows = fitted[fitted["quantity"] == quantity]
    lo, hi = ax.get_xlim()
    symbol = "b" if quantity == "growth_rate" else "a"
    lines = []
    for row in rows.itertuples():
        c, _, label = TAU_STYLES[row.tau]
        if quantity == "growth_rate":
            x = np.linspace(lo, min(hi, row.edge), 30)
            ax.plot(x, row.prefactor * np.exp(row.value * x), color=c, lw=0.7, ls="--")
        else:
            x = np.geomspace(lo, hi, 30)
            ax.plot(x, row.prefactor * x ** -row.value, color=c, lw=0.7, ls="--")
        lines.append(f"{label}: {symbol} = {_short(row.value)} "
                     f"[{_short(row.lo)}, {_short(row.hi)}]")
    if lines:
        text = f"{lines[0]}\npaper: {symbol} = {rows['paper'].iloc[0]:g}"
    elif quantity == "growth_rate":
        text = "no fit: < 3 exact\ntimes below " + r"$\mu_{\min}$"
    else:  # as narrow as the inset: a wider note shifts the whole figure's layout
        text = f"no fit: < 3 exact\ntimes to {DECAY_SPAN:g} above " + r"$\mu_{\max}$"
    # under the axis label: no corner of an inset is free of data
    ax.annotate(text, (0.5, 0.0), xycoords=ax.xaxis.label, xytext=(0, -1),
                textcoords="offset points", ha="center", va="top", fontsize=4.5,
                color="0.2", linespacing=1.1)


# ------------------------------------------------------------------ figure 2
@styled
def fig2(summary: pd.DataFrame, constraints: Mapping) -> Figure:
    """Fig. 2: constraints and coordination, eta, PDF of C-bar^i."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = new_figure(DOUBLE_MM, 68)
    axd = fig.subplot_mosaic([["a", "b", "c", "z"]], width_ratios=[1, 1, 1, 0.6])
    _constraints_panel(axd["a"], agg)
    _eta_panel(axd["b"], agg)
    for key in "ab":
        glass_band(axd[key], zone)
        mu_axis(axd[key], mu)
    _cbar_particle_pdf(fig, axd["c"], axd["z"], constraints)
    return fig


def _constraints_panel(ax, agg) -> None:
    """Fig. 2a: Z-bar, C^pp, C-bar (cycle average, at gamma = 0 and gamma0) and the
    mean field Z-bar C-bar / 2."""
    mu = column(agg, "mu")
    z, c = column(agg, "zbar"), column(agg, "cbar")
    colours = {"Z": OKABE_ITO["blue"], "Cpp": OKABE_ITO["vermillion"], "C": OKABE_ITO["green"]}
    series(ax, mu, z, err=column(agg, "zbar_std"), color=colours["Z"])
    series(ax, mu, column(agg, "cpp"), err=column(agg, "cpp_std"), color=colours["Cpp"],
           marker="s")
    series(ax, mu, c, err=column(agg, "cbar_std"), color=colours["C"], marker="^")
    for phase, ls in (("gamma0", "--"), ("gammamax", ":")):
        zp, cp = column(agg, f"z_{phase}"), column(agg, f"cbar_{phase}")
        for y, key in ((zp, "Z"), (zp * cp / 2, "Cpp"), (cp, "C")):
            series(ax, mu, y, color=colours[key], marker="none", ls=ls, lw=0.8)
    series(ax, mu, z * c / 2, color="0.4", marker="none", ls="-.", lw=0.7)
    handles = [Line2D([], [], color=colours["Z"], marker="o", label=r"$\overline{Z}$"),
               Line2D([], [], color=colours["Cpp"], marker="s", label=r"$\overline{C^{pp}}$"),
               Line2D([], [], color=colours["C"], marker="^", label=r"$\overline{C}$"),
               Line2D([], [], color="black", label="cycle average"),
               Line2D([], [], color="black", ls="--", lw=0.8, label=r"$\gamma$ = 0"),
               Line2D([], [], color="black", ls=":", lw=0.8, label=r"$\gamma = \gamma_0$"),
               Line2D([], [], color="0.4", ls="-.", lw=0.7,
                      label=r"$\overline{Z}\,\overline{C}/2$")]
    if has_data(ax):
        legend_under(ax, handles)
    else:
        empty(ax)
    ax.set_ylabel("contacts, constraints")
    panel(ax, "a")


def _eta_panel(ax, agg) -> None:
    """Fig. 2b: the probabilities per cycle that a contact breaks, slides, locks."""
    mu = column(agg, "mu")
    etas = (("eta_break", OKABE_ITO["vermillion"], "o", r"$\eta_{\rm break}$"),
            ("eta_slide", OKABE_ITO["blue"], "s", r"$\eta_{\rm slide}$"),
            ("eta_lock", OKABE_ITO["green"], "^", r"$\eta_{\rm lock}$"))
    for name, col, m, label in etas:
        series(ax, mu, column(agg, name), err=column(agg, f"{name}_std"), color=col,
               marker=m, label=label)
    series(ax, mu, column(agg, "eta_break_any"), color=OKABE_ITO["vermillion"],
           marker="none", ls="--", lw=0.7, label=r"$\eta_{\rm break}$, any sample")
    if not has_data(ax):
        empty(ax)
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("probability per cycle")
    panel(ax, "b")
    legend(ax, unsteady_note(agg))


def _cbar_particle_pdf(fig, ax, zoom, constraints):
    """Fig. 2c: the PDF of C-bar^i of up to ``PDF_MU`` mu, and its zoom on ``ZOOM``."""
    curves = {}
    for m in choose_mus(curve_mus(constraints), PDF_MU):
        curve = mean_curve(constraints[m], "cbar_particle_pdf", "cbar_bin")
        if curve is not None and np.isfinite(curve[1]).any():
            curves[m] = curve
    panel(ax, "c")
    panel(zoom, "c", "zoom")
    ax.set_xlabel(r"$\overline{C^i}$")
    ax.set_ylabel("PDF")
    zoom.set_xlabel(r"$\overline{C^i}$")
    if not curves:
        for a in (ax, zoom):
            empty(a)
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
    mu_key(fig, [ax, zoom], colours, under=ax)


# ------------------------------------------------------------------ figure 4
def class_label(cls: str) -> str:
    """The C-bar^ij range of a contact class of ``CONTACT_CLASSES``, as a legend shows
    it (the lower bound of the first class, 0, goes without saying)."""
    lower, upper = CONTACT_CLASSES[cls]
    cij = r"\overline{C^{ij}}"
    if lower == 0:
        return rf"${cij} \leq {upper:g}$"
    if np.isinf(upper):
        return rf"${cij} > {lower:g}$"
    return rf"${lower:g} < {cij} \leq {upper:g}$"


@styled
def fig4(summary: pd.DataFrame, snapshot: xr.Dataset | None = None) -> Figure:
    """Fig. 4: percolation of the C-bar^ij network per contact class (a: fraction of
    contacts in the largest cluster, solid; its x-extent, dashed; beside it the
    box-counting dimension, dotted) and b the network and D2min at maximal strain of
    one run (``snapshot``, see ``maps.fig4_map_mu``)."""
    agg = per_mu(summary)
    mu, zone = column(agg, "mu"), glass_zone(agg)
    fig = new_figure(DOUBLE_MM, 72)
    axd = fig.subplot_mosaic([["a", "d", "b"], ["a", "d", "k"]],
                             width_ratios=[1.25, 0.75, 1.0], height_ratios=[1, 0.05])
    _percolation_panels(axd["a"], axd["d"], agg)
    for a in (axd["a"], axd["d"]):
        glass_band(a, zone)
        mu_axis(a, mu)
    strain_map(fig, axd["b"], axd["k"], snapshot, DOUBLE_MM / 3)
    return fig


def _percolation_panels(ax, dim, agg) -> None:
    """Fig. 4a: the largest cluster's fraction and x-extent per contact class on
    ``ax``, its fractal dimension on ``dim``."""
    mu = column(agg, "mu")
    for cls, col in CLASS_COLOURS.items():
        series(ax, mu, column(agg, f"cluster_fraction_{cls}"),
               err=column(agg, f"cluster_fraction_{cls}_std"), color=col,
               label=class_label(cls))
        series(ax, mu, column(agg, f"cluster_xextent_{cls}"),
               err=column(agg, f"cluster_xextent_{cls}_std"), color=col, marker="s",
               ls="--", lw=0.8)
        series(dim, mu, column(agg, f"cluster_dimension_{cls}"),
               err=column(agg, f"cluster_dimension_{cls}_std"), color=col, marker="^",
               ls=":")
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        handles += [Line2D([], [], color="black", marker="o", label="cluster fraction"),
                    Line2D([], [], color="black", marker="s", ls="--", lw=0.8,
                           label="x-extent / box")]
        legend_under(ax, handles)
    else:
        empty(ax)
    if not has_data(dim):
        empty(dim)
    ax.set_ylim(-0.03, 1.08)
    ax.set_ylabel("largest cluster: fraction, x-extent")
    dim.set_ylabel("fractal dimension")
    panel(ax, "a")
    panel(dim, "a", "dimension")
