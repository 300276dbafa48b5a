"""An observable against mu: line, markers, error bars, censored bounds, and the
panel's legend.

Bounds (where the paper is silent): a censored time (the run ended before the
function crossed) is drawn as an open marker with an arrow up. On a log axis an
error bar reaching 0 or below is drawn down to ``LOG_FLOOR`` of the value. Values
undefined (NaN; e.g. the slope of an identically zero RMSD at mu = 0) or not positive
on a log axis are left out and listed in the legend.
"""

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.path import Path as MPath

from analysis.report.tables import column, flag
from analysis.report.figures.axes import format_mu
from analysis.report.figures.style import has_data, legend_under

LOG_FLOOR = 1e-2      # a log-axis error bar reaching <= 0 is drawn down to this x value
SEED_MARKER, SEED_ALPHA = 2.5, 0.55  # one run's value: small and faint behind the mean
# An arrow from just above the marker upwards: a censored value is a lower bound.
_UP = MPath([(0, 0.3), (0, 1), (-0.3, 0.65), (0, 1), (0.3, 0.65)],
            [MPath.MOVETO, MPath.LINETO, MPath.MOVETO, MPath.LINETO, MPath.LINETO])


def series(ax, x, y, *, lo=None, hi=None, err=None, censored=None, log=False,
           color="black", marker="o", ls="-", label=None, lw=None):
    """One observable against mu: a line through the defined points, markers, error
    bars from (lo, hi) or from y -+ err, censored points open with an arrow up.
    Returns the mu where the value is undefined (NaN, or <= 0 on a log axis)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    lo, hi = _bounds(y, lo, hi, err)
    cens = np.zeros(y.size, dtype=bool) if censored is None else np.asarray(censored, dtype=bool)
    ok = np.isfinite(x) & np.isfinite(y) & ((y > 0) if log else True)
    missing = x[~ok & np.isfinite(x)]
    if not ok.any():
        return missing
    xs, ys, cs = x[ok], y[ok], cens[ok]
    ax.plot(xs, ys, ls=ls, color=color, marker=marker, markevery=list(np.flatnonzero(~cs)),
            label=label, lw=lw)
    los = lo[ok]
    if log:
        los = np.where(np.isfinite(los) & (los <= 0), ys * LOG_FLOOR, los)
    _error_bars(ax, xs, ys, los, hi[ok], cs, color)
    if cs.any():
        ax.plot(xs[cs], ys[cs], ls="none", marker=marker, mfc="white", mec=color, mew=0.8)
        ax.plot(xs[cs], ys[cs], ls="none", marker=_UP, markersize=14, mfc="none",
                mec=color, mew=0.8)
    return missing


def seed_points(ax, runs: pd.DataFrame, name: str, *, log=False, color="black",
                marker="o") -> None:
    """Each run's own value of ``name`` as a small faint marker behind the mean (open
    where the run's value is censored, a lower bound): the seeds' scatter at a glance.
    Nothing for an aggregated table (``n_runs``: one row per mu, no runs left)."""
    if runs.empty or "n_runs" in runs.columns or name not in runs.columns:
        return
    x, y = column(runs, "mu"), column(runs, name)
    ok = np.isfinite(x) & np.isfinite(y) & ((y > 0) if log else True)
    cens = flag(runs, f"{name}_censored") & ok
    for group, face in ((ok & ~cens, color), (cens, "none")):
        if group.any():
            ax.plot(x[group], y[group], ls="none", marker=marker, ms=SEED_MARKER, mfc=face,
                    mec=color, mew=0.5, alpha=SEED_ALPHA, zorder=1.5)


def _bounds(y, lo, hi, err):
    """(lower, upper) of each value: y -+ err, else lo and hi, else NaN (no bar)."""
    if err is not None:
        err = np.asarray(err, dtype=float)
        return y - err, y + err
    nan = np.full(y.size, np.nan)
    return (nan if lo is None else np.asarray(lo, dtype=float),
            nan if hi is None else np.asarray(hi, dtype=float))


def _error_bars(ax, xs, ys, los, his, censored, color) -> None:
    """Bars from ``los`` to ``his`` where either is defined and the value is not
    censored (a censored value has no upper bound)."""
    down = np.where(np.isfinite(los) & ~censored, np.maximum(ys - los, 0.0), 0.0)
    up = np.where(np.isfinite(his) & ~censored, np.maximum(his - ys, 0.0), 0.0)
    bars = (down > 0) | (up > 0)
    if bars.any():
        ax.errorbar(xs[bars], ys[bars], yerr=[down[bars], up[bars]], fmt="none",
                    ecolor=color, elinewidth=0.6, capsize=1.5, capthick=0.6)


def centred_censor(agg, name):
    """(value, lower, upper, censored) of a relaxation time of ``per_mu``'s table."""
    return (column(agg, name), column(agg, f"{name}_lo"), column(agg, f"{name}_hi"),
            flag(agg, f"{name}_censored"))


def missing_note(name: str, missing) -> list[str]:
    """A legend line for the mu where ``name`` is undefined (left out)."""
    if len(missing) == 0:
        return []
    shown = ", ".join(format_mu(m) for m in missing[:3]) + (" ..." if len(missing) > 3 else "")
    return [rf"no {name}: $\mu$ = {shown}"]


def unsteady_note(agg) -> list[str]:
    """A legend line for the mu whose runs are not all in steady state (the per-mu
    ``steady`` of summary_by_mu, False there; analysis.dynamics.aging)."""
    if "steady" not in agg.columns:
        return []
    unsteady = [m for m, v in zip(agg["mu"], agg["steady"]) if v is not None and not pd.isna(v)
                and not bool(v)]
    if not unsteady:
        return []
    shown = ", ".join(format_mu(m) for m in unsteady[:3]) + (" ..." if len(unsteady) > 3 else "")
    return [rf"not steady: $\mu$ = {shown}"]


def legend(ax, notes=(), censored=False) -> None:
    """The panel's legend under it: its labelled artists, an open-marker entry for
    censored values if any are drawn, then ``notes`` as text lines. Nothing for a
    panel without data (its note says so)."""
    if not has_data(ax):
        return
    handles, _ = ax.get_legend_handles_labels()
    if censored:
        handles.append(Line2D([], [], ls="none", marker="o", mfc="white", mec="black",
                              label=r"open, $\uparrow$: lower bound"))
    handles += [Line2D([], [], ls="none", label=n) for n in notes]
    if handles:
        legend_under(ax, handles)
