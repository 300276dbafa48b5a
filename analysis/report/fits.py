"""The two branches of the relaxation times around the glass zone, fitted (issue 15).

- **Zone edges.** mu_min and mu_max are the smallest and largest mu of the glass zone
  (``tables.glass_zone``: the mu where every run is caged, its TMSD slope's upper
  95% bound below 0.2 and its late TMSD inside the cage). A sweep resolves an edge
  only to its grid: the edge lies between the last mu outside the zone and the first
  inside, and that interval is the uncertainty given (``lo``, ``hi``); a zone that
  reaches the end of the sweep has an open side (NaN).
- **Below mu_min** the paper has exponential growth, tau = A exp(b mu), b = 200 (the
  log-lin slope of its Fig. 1c inset); fitted as a line of ln tau against mu over the
  runs with mu < mu_min.
- **Above mu_max** a power law, tau = A (mu - mu_max)^(-a), a = 3.0; a line of ln tau
  against ln(mu - mu_max) over the runs with 0 < mu - mu_max <= DECAY_SPAN (0.5: the
  paper's law describes the approach to the zone, and its Fig. 1c flattens far above
  it, where tau_cont barely changes from mu = 1 to 10), mu_max fixed at its
  estimate (the fit cannot also place the edge with so few points; how much the
  exponent moves across the edge's interval is the ``edge_spread`` column).
- Every run is a point (seeds are independent samples), its own error the width of
  its 95% interval in ln tau; a censored time enters as a lower bound
  (``statistics.censored_line_fit``), never as a value.
- **TMSD(t = 1) on its way into the zone**, the cage shrinking: the paper finds it
  constant up to mu = 1e-3, then falling "compatible with a power law of exponent
  -2.0" to its minimum near mu = 0.15. Fitted as a line of ln TMSD(t = 1) against
  ln mu over the falling flank, which the data place themselves: from the first mu
  where the mean TMSD(t = 1) has fallen below PLATEAU_FRACTION of the plateau (its
  value at the sweep's smallest mu) to the mu of its minimum. The plateau's knee
  stays out (it would flatten the law); the flank needs three mu. Independent of the
  zone: the cage shrinks whether or not a sweep resolves the zone's edges.
"""

import numpy as np
import pandas as pd
from scipy import stats

from analysis.dynamics.outputs import TAUS
from analysis.report.tables import column, flag, glass_zone, per_mu
from analysis.common.statistics import CONFIDENCE, censored_line_fit

PAPER_GROWTH_RATE = 200.0    # d ln tau / d mu below mu_min
PAPER_DECAY_EXPONENT = 3.0   # -d ln tau / d ln(mu - mu_max) above mu_max
DECAY_SPAN = 0.5             # the power law is fitted over mu_max < mu <= mu_max + this
PAPER_CAGE_EXPONENT = -2.0   # d ln TMSD(t=1) / d ln mu approaching the zone
PLATEAU_FRACTION = 0.5       # the flank starts below this share of the small-mu plateau
COLUMNS = ("quantity", "tau", "value", "lo", "hi", "paper", "prefactor", "edge",
           "edge_spread", "n_runs", "n_censored", "scatter", "mu")


def zone_edges(table: pd.DataFrame, caged_runs: np.ndarray | None = None) -> dict | None:
    """{"mu_min": (value, lo, hi), "mu_max": (value, lo, hi)} of the glass zone
    (module docstring), or None without one; ``caged_runs`` as for ``tables.per_mu``."""
    agg = per_mu(table, caged_runs)
    zone = glass_zone(agg)
    if zone is None:
        return None
    mu = column(agg, "mu")
    below, above = mu[mu < zone[0]], mu[mu > zone[1]]
    return {"mu_min": (zone[0], below.max() if below.size else np.nan, zone[0]),
            "mu_max": (zone[1], zone[1], above.min() if above.size else np.nan)}


def branch_points(table: pd.DataFrame, tau: str, keep: np.ndarray):
    """(mu, ln tau, censored, error of ln tau) of the rows ``keep`` with a finite tau."""
    mu, value = column(table, "mu"), column(table, tau)
    lo, hi = column(table, f"{tau}_lo"), column(table, f"{tau}_hi")
    censored = flag(table, f"{tau}_censored")
    ok = keep & np.isfinite(value) & (value > 0)
    z = stats.norm.ppf((1 + CONFIDENCE) / 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        error = np.log(hi / lo) / (2 * z)
    error = np.where(np.isfinite(error) & ~censored, error, 0.0)
    return mu[ok], np.log(value[ok]), censored[ok], error[ok]


def growth_below(table: pd.DataFrame, tau: str, mu_min: float) -> dict | None:
    """The exponential branch of ``tau`` below ``mu_min``: rate b, its interval, A."""
    mu, y, censored, error = branch_points(table, tau, column(table, "mu") < mu_min)
    fit = censored_line_fit(mu, y, censored, error)
    if fit is None:
        return None
    return _row("growth_rate", tau, fit.slope, fit.slope_lo, fit.slope_hi,
                PAPER_GROWTH_RATE, fit, mu_min, mu)


def decay_above(table: pd.DataFrame, tau: str, mu_max: float, mu_next: float) -> dict | None:
    """The power-law branch of ``tau`` above ``mu_max``: exponent a, its interval, A.
    ``mu_next`` (the first mu above the zone) bounds the edge's interval."""
    above = column(table, "mu") - mu_max
    mu, y, censored, error = branch_points(table, tau, (above > 0) & (above <= DECAY_SPAN))
    fit = censored_line_fit(np.log(mu - mu_max), y, censored, error)
    if fit is None:
        return None
    row = _row("decay_exponent", tau, -fit.slope, -fit.slope_hi, -fit.slope_lo,
               PAPER_DECAY_EXPONENT, fit, mu_max, mu)
    if np.isfinite(mu_next):  # the edge at the middle of its interval instead
        middle = np.sqrt(mu_max * mu_next) if mu_max > 0 else 0.5 * mu_next
        moved = censored_line_fit(np.log(mu - middle), y, censored, error)
        if moved is not None:
            row["edge_spread"] = abs(-moved.slope - row["value"])
    return row


def cage_shrink(table: pd.DataFrame) -> dict | None:
    """The power law of TMSD(t = 1) against mu on its falling flank (module
    docstring): exponent, its interval, prefactor; ``edge`` is the flank's last mu
    (the minimum's). None with fewer than three mu on the flank."""
    agg = per_mu(table)
    mu, mean = column(agg, "mu"), column(agg, "tmsd_1")
    ok = np.isfinite(mean) & (mean > 0)
    if ok.sum() < 3:
        return None
    mu, mean = mu[ok], mean[ok]
    end = mu[np.argmin(mean)]
    flank = mu[(mu > 0) & (mu <= end) & (mean < PLATEAU_FRACTION * mean[0])]
    if flank.size < 3:
        return None
    runs_mu, runs_y = column(table, "mu"), column(table, "tmsd_1")
    keep = (runs_mu >= flank.min()) & (runs_mu <= end) & np.isfinite(runs_y) & (runs_y > 0)
    # each flank mu has a positive mean, so a positive run: three x values, a fit
    fit = censored_line_fit(np.log(runs_mu[keep]), np.log(runs_y[keep]),
                            np.zeros(keep.sum(), dtype=bool))
    return _row("tmsd1_exponent", "tmsd_1", fit.slope, fit.slope_lo, fit.slope_hi,
                PAPER_CAGE_EXPONENT, fit, end, runs_mu[keep])


def _row(quantity, tau, value, lo, hi, paper, fit, edge, mu) -> dict:
    return dict(quantity=quantity, tau=tau, value=value, lo=lo, hi=hi, paper=paper,
                prefactor=float(np.exp(fit.intercept)), edge=edge, edge_spread=np.nan,
                n_runs=fit.n_points, n_censored=fit.n_censored, scatter=fit.scatter,
                mu=" ".join(f"{m:g}" for m in np.unique(mu)))


def fits_table(table: pd.DataFrame, caged_runs: np.ndarray | None = None) -> pd.DataFrame:
    """The scene's fits (module docstring): the zone edges, then per time of ``TAUS``
    the growth rate below mu_min and the decay exponent above mu_max, where the data
    hold three exact points, then TMSD(t = 1)'s power law on its falling flank;
    ``table`` is summary.csv (one row per run), ``caged_runs`` another reading of
    its runs' cages (``tables.per_mu``)."""
    edges = zone_edges(table, caged_runs)
    rows = []
    if edges is not None:
        for name, (value, lo, hi) in edges.items():
            rows.append(dict(quantity=name, value=value, lo=lo, hi=hi,
                             paper={"mu_min": 0.02, "mu_max": 0.2}[name]))
        for tau in TAUS:
            rows.append(growth_below(table, tau, edges["mu_min"][0]))
            rows.append(decay_above(table, tau, edges["mu_max"][0], edges["mu_max"][2]))
    rows.append(cage_shrink(table))
    return pd.DataFrame([r for r in rows if r is not None], columns=list(COLUMNS))
