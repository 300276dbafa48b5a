"""Statistics of the dynamics observables: long-time log-log slopes, threshold
crossing times with censoring, the cluster bootstrap behind their 95% confidence
intervals, and the average over the runs of one friction value.

Uncertainty within one run
--------------------------
Consecutive lags of an MSD or a persistence curve are averages over almost the same
time origins, so their errors are strongly correlated and the scatter of a curve about
a fit says little about its uncertainty (a naive OLS interval on all lags is far too
narrow). Long lags cannot be resampled over time either: the longest lag of a run has a
single origin. The intervals here therefore come from a **cluster bootstrap over
spatial blocks of particles**: the mobile particles are split into blocks by their
position in the first frame (``analysis.dynamics.correlations.spatial_blocks``), each observable is
kept per block, and a bootstrap replicate is the weighted mean over blocks drawn with
replacement. Blocks (not single particles) are the resampled unit because displacements
in a sheared pack are spatially correlated; a block is many particle diameters wide.
The interval is the percentile interval of the replicates. It measures the sampling
variability of the particles within the run; the run-to-run variability enters through
``aggregate_by_mu``.

Uncertainty over the runs of one mu
-----------------------------------
A bare Student t over two seeds (quantile 12.7) decides nothing unless the two agree
to a few hundredths, and throws away what each run knows of itself. ``seed_interval``
combines both: with n runs of values y_i and within-run standard errors se_i (from
their own intervals), the mean's variance is the larger of what the runs' own errors
give, mean(se_i^2) / n, and what their spread gives, s^2 / n. Where the spread is
within the runs' errors (the seeds agree) the interval is mean -+ q_n sqrt(mean(se_i^2)
/ n), else the t interval over seeds. q_n (``AGREEMENT_QUANTILE``) is above the normal
1.96 for few seeds because seeds can agree by chance when they truly differ; it is the
smallest quantile whose 95 % intervals cover at least 0.94 at every between-seed spread
(0 to 20 within-run errors) in ``benchmarks/seed_coverage.py``, which prints the
coverage of both intervals on synthetic sweeps. The bare t interval stays beside it
(``X_lo_seeds``, ``X_hi_seeds``).
"""

from collections.abc import Iterator
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy import optimize, special, stats

CONFIDENCE = 0.95
N_BOOT = 1000
BOOT_CHUNK = 128  # replicates evaluated at once, bounds memory to BOOT_CHUNK x n_lags


def fit_lags(t: np.ndarray, decades: float) -> np.ndarray:
    """Indices of the lags ``t`` (increasing, from 0) a long-time fit takes: every
    stored lag in the last ``decades`` decades, [max(1, t_max / 10^decades), t_max] (a
    run shorter than that uses all it has from lag 1). Every lag, not a log-spaced
    subset: the fit is the plain least-squares line of the curve's late part, and on a
    banded grid (a long run) the stored lags are log-spaced already."""
    t = np.asarray(t)
    if t.size < 2 or t[-1] < 2:
        return np.array([], dtype=np.int64)
    return np.flatnonzero(t >= max(1.0, t[-1] / 10.0**decades))


def loglog_slope(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least-squares slope of ``log y`` against ``log t`` along the last axis of ``y``.

    Vectorised over leading axes (one slope per row). A row with a non-positive or
    non-finite value gives NaN: its logarithm is undefined.
    """
    lx = np.log(np.asarray(t, dtype=np.float64))
    y = np.asarray(y, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        ly = np.where(y > 0, np.log(np.where(y > 0, y, 1.0)), np.nan)
    dx = lx - lx.mean()
    slope = ((ly - ly.mean(axis=-1, keepdims=True)) * dx).sum(axis=-1) / (dx * dx).sum()
    return np.where(np.isfinite(ly).all(axis=-1), slope, np.nan)


def resample_blocks(n_blocks: int, n_boot: int = N_BOOT, seed: int = 0) -> np.ndarray:
    """Bootstrap multiplicities, shape (n_boot, n_blocks): how often each block is drawn
    when ``n_blocks`` blocks are drawn with replacement. Deterministic for a seed."""
    rng = np.random.default_rng(seed)
    return rng.multinomial(n_blocks, np.full(n_blocks, 1.0 / n_blocks), size=n_boot)


def block_means(multiplicity: np.ndarray, values: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted means over blocks, one per row of ``multiplicity``.

    ``values`` (n_blocks, n_lags) are the per-block curves, ``weights`` (n_blocks,) or
    (n_blocks, n_lags) what each block's value averages over (particles, or contacts
    times origins). Row r is sum_b m_rb w_b v_b / sum_b m_rb w_b; a block of zero weight
    contributes nothing even where its own value is NaN.
    """
    values = np.asarray(values, dtype=np.float64)
    weights = np.broadcast_to(np.asarray(weights, dtype=np.float64).reshape(len(values), -1),
                              values.shape)
    weighted = np.where(weights > 0, weights * values, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (multiplicity @ weighted) / (multiplicity @ weights)


def _replicates(values, weights, n_boot, seed) -> Iterator[np.ndarray]:
    """Bootstrap replicate curves in chunks of BOOT_CHUNK rows."""
    multiplicity = resample_blocks(len(values), n_boot, seed)
    for start in range(0, n_boot, BOOT_CHUNK):
        yield block_means(multiplicity[start:start + BOOT_CHUNK], values, weights)


def _interval(replicates: np.ndarray, confidence: float) -> tuple[float, float]:
    """Percentile interval of the non-NaN replicates (empirical quantiles, so that
    +inf replicates give an infinite bound rather than an interpolation artefact)."""
    kept = replicates[~np.isnan(replicates)]
    if kept.size == 0:
        return float("nan"), float("nan")
    tail = (1.0 - confidence) / 2.0
    lo, hi = np.quantile(kept, [tail, 1.0 - tail], method="inverted_cdf")
    return float(lo), float(hi)


def slope_with_ci(t, y, block_values, block_weights, *, decades: float = 1.0,
                  zero_floor: float = 0.0, n_boot: int = N_BOOT, seed: int = 0,
                  confidence: float = CONFIDENCE) -> dict:
    """Long-time slope of log y vs log t with its bootstrap confidence interval.

    The fit is ordinary least squares of log y on log t at every stored lag of the
    last ``decades`` decades (``fit_lags``; fewer if the run is shorter); the interval
    is the percentile interval of the same fit on cluster-bootstrap replicates of the curve
    (module docstring). ``t`` are the increasing integer lags of ``y`` from 0: every
    lag 0 .. T-1, or a sparser grid (the banded lags of a long run).

    A curve that never exceeds ``zero_floor`` at lags >= 1 is identically zero (e.g. the
    RMSD at mu = 0): its slope is undefined and is returned as NaN with ``zero`` True,
    never a fit to round-off. Returns slope, lo, hi, decades (spanned by the fit),
    lag_min and lag_max (its first and last lag; NaN without two), zero.
    """
    t = np.asarray(t)
    y = np.asarray(y, dtype=np.float64)
    idx = fit_lags(t, decades)
    lags = t[idx]
    used = float(np.log10(lags[-1] / lags[0])) if lags.size > 1 else 0.0
    zero = bool(t[-1] >= 1 and np.nanmax(y[t >= 1]) <= zero_floor)
    ends = (float(lags[0]), float(lags[-1])) if lags.size > 1 else (float("nan"),) * 2
    out = dict(slope=float("nan"), lo=float("nan"), hi=float("nan"), decades=used,
               lag_min=ends[0], lag_max=ends[1], zero=zero)
    if zero or lags.size < 2:
        return out
    out["slope"] = float(loglog_slope(lags, y[idx]))
    values = np.asarray(block_values, dtype=np.float64)[:, idx]
    weights = np.asarray(block_weights, dtype=np.float64)
    weights = weights[:, idx] if weights.ndim == 2 else weights
    slopes = np.concatenate([loglog_slope(lags, rep)
                             for rep in _replicates(values, weights, n_boot, seed)])
    out["lo"], out["hi"] = _interval(slopes, confidence)
    return out


def crossing_time(t, y, level: float, rising: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """First time a curve reaches ``level``, along the last axis of ``y``.

    Falling curves (``rising`` False, persistence functions at 1/e) cross at the first
    lag with y <= level, rising ones (the TMSD at 0.1 d_s^2) at the first with
    y >= level. The time is interpolated linearly in t and y between that lag and the
    one before (lags one cycle apart are finer than any difference between linear and
    logarithmic interpolation that matters for tau; on a banded grid the neighbours
    are 1/16 to 1/32 of the lag apart). A curve that never reaches the
    level is **censored**: the time returned is the longest lag ``t[-1]``, a lower bound,
    never an extrapolation. A curve that is NaN at lag 0 (no data) gives NaN, not
    censored. Returns (tau, censored), arrays of the shape of ``y`` without its last axis.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    reached = y >= level if rising else y <= level
    found = reached.any(axis=-1)
    k = np.argmax(reached, axis=-1)
    k0 = np.maximum(k - 1, 0)
    y0 = np.take_along_axis(y, k0[..., None], -1)[..., 0]
    y1 = np.take_along_axis(y, k[..., None], -1)[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(k > 0, (level - y0) / (y1 - y0), 0.0)
    tau = np.where(found, t[k0] + frac * (t[k] - t[k0]), t[-1])
    no_data = np.isnan(y[..., 0])
    return np.where(no_data, np.nan, tau), ~found & ~no_data


def crossing_time_with_ci(t, y, block_values, block_weights, level: float, *,
                          rising: bool = False, n_boot: int = N_BOOT, seed: int = 0,
                          confidence: float = CONFIDENCE) -> dict:
    """``crossing_time`` of the curve with a cluster-bootstrap percentile interval.

    Censored (the curve never reaches the level within the run): tau = lo = the longest
    lag (a lower bound) and hi = NaN (no upper bound from this run). Otherwise lo/hi
    are the percentile interval of the replicates' crossing times; a replicate that does
    not cross counts as +inf, and an upper bound beyond the run is reported as NaN.
    Returns tau, lo, hi, censored.
    """
    tau, censored = crossing_time(t, y, level, rising)
    out = dict(tau=float(tau), lo=float("nan"), hi=float("nan"), censored=bool(censored))
    if censored:
        out["lo"] = out["tau"]
        return out
    if np.isnan(tau):
        return out
    reps = []
    for rep in _replicates(block_values, block_weights, n_boot, seed):
        rep_tau, rep_censored = crossing_time(t, rep, level, rising)
        reps.append(np.where(rep_censored, np.inf, rep_tau))
    lo, hi = _interval(np.concatenate(reps), confidence)
    out["lo"], out["hi"] = lo, (hi if np.isfinite(hi) else float("nan"))
    return out


# q_n of seed_interval for n runs (module docstring; benchmarks/seed_coverage.py): from
# four runs on the normal quantile covers (the calibration gives 1.9 for four).
AGREEMENT_QUANTILE = {2: 4.3, 3: 2.3}
NORMAL_QUANTILE = float(stats.norm.ppf(0.975))


def seed_interval(values, lo, hi, confidence: float = CONFIDENCE,
                  quantile: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The interval of the mean of ``values`` over runs (the last axis, n >= 2) from
    the runs' own intervals [lo, hi] and their spread (module docstring); vectorised
    over leading axes. ``quantile`` replaces q_n (for its calibration). A row with a
    run whose interval is not finite has only the spread: the t interval over runs."""
    values, lo, hi = (np.asarray(v, dtype=np.float64) for v in (values, lo, hi))
    n = values.shape[-1]
    mean = values.mean(axis=-1)
    spread = values.var(axis=-1, ddof=1) / n
    t_half = stats.t.ppf((1 + confidence) / 2, n - 1) * np.sqrt(spread)
    within = np.mean(((hi - lo) / (2 * NORMAL_QUANTILE)) ** 2, axis=-1) / n
    q = AGREEMENT_QUANTILE.get(n, NORMAL_QUANTILE) if quantile is None else quantile
    agree = np.isfinite(within) & (spread <= within)
    half = np.where(agree, q * np.sqrt(np.where(agree, within, 0.0)), t_half)
    return mean - half, mean + half


# Flags that hold for a mu only when they hold in every run (the steady-state verdict);
# every other flag holds when it does in any run (a censored time, a zero curve).
EVERY_RUN_FLAGS = ("steady",)


def aggregate_by_mu(summary: pd.DataFrame, confidence: float = CONFIDENCE) -> pd.DataFrame:
    """Average the per-run rows of each friction value: one row per ``mu``.

    Generic over columns; the rules, in the order of the input columns:

    - ``mu`` is the group key; ``seed`` is dropped; ``n_runs`` counts the rows.
    - A column ``X`` that comes with ``X_lo`` and ``X_hi`` (slopes, relaxation times) is
      averaged over the runs where it is finite, with the interval of
      ``seed_interval`` (the runs' own intervals and their spread), and beside it the
      bare t interval over those runs, ``X_lo_seeds``, ``X_hi_seeds``: mean -+
      t_{(1+confidence)/2, n-1} s / sqrt(n) (s the sample standard deviation); with a
      single run, that run's own ``X_lo``/``X_hi`` (and no t interval). If
      ``X_censored`` is True in any run the mean is a lower bound: ``X_censored`` True,
      ``X_lo`` = the mean, ``X_hi`` NaN (the convention of ``crossing_time_with_ci``).
    - Columns ending in ``_censored`` and boolean columns are flags: True if True in any
      run; those of ``EVERY_RUN_FLAGS`` are True if True in every run, False if False in
      one, and None when no run says False but one cannot tell (an empty value).
    - Every other numeric column ``Y`` (the scalars of outputs.md, ``cycles`` and any
      column unknown here) gives ``Y`` = mean and ``Y_std`` = sample standard deviation
      (NaN for a single run), skipping NaN.
    - Non-numeric columns are dropped.
    """
    every_run = {c: summary[c] for c in EVERY_RUN_FLAGS if c in summary.columns}
    summary = summary.drop(columns=list(every_run)).apply(_nullable_numbers)
    columns = [c for c in summary.columns if c not in ("mu", "seed")]
    with_ci = [c for c in columns if f"{c}_lo" in columns and f"{c}_hi" in columns]
    bounds = {f"{c}_{side}" for c in with_ci for side in ("lo", "hi")}
    flags = [c for c in columns if c.endswith("_censored")
             or pd.api.types.is_bool_dtype(summary[c])]
    rows = []
    for mu, runs in summary.groupby("mu", sort=True):
        row = {"mu": mu, "n_runs": len(runs)}
        row.update({c: _in_every_run(values.loc[runs.index]) for c, values in every_run.items()})
        for c in columns:
            if c in with_ci:
                row.update(_ci_over_runs(runs, c, confidence))
            elif c in flags:
                row[c] = bool(runs[c].fillna(False).astype(bool).any())
            elif c not in bounds and pd.api.types.is_numeric_dtype(summary[c]):
                row[c] = runs[c].mean()
                row[f"{c}_std"] = runs[c].std(ddof=1)
        rows.append(row)
    return pd.DataFrame(rows)


def _in_every_run(values: pd.Series):
    """True if every value is true, False if one is false, else None (undecided)."""
    if any(not pd.isna(v) and not bool(v) for v in values):
        return False
    return None if values.isna().any() else True


def _nullable_numbers(column: pd.Series) -> pd.Series:
    """A column of numbers with None for undefined values (as read from summary.json,
    which writes NaN as null) becomes float with NaN; other columns are unchanged."""
    if column.dtype != object:
        return column
    values = column.dropna()
    if not len(values):  # undefined in every run (an upper bound no run has)
        return column.astype(float)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           for v in values):
        return column.astype(float)
    if all(isinstance(v, bool) for v in values):
        return column.fillna(False).astype(bool)
    return column


def _ci_over_runs(runs: pd.DataFrame, c: str, confidence: float) -> dict:
    values = runs[c].astype(float)
    finite = np.isfinite(values)
    n = int(finite.sum())
    mean = float(values[finite].mean()) if n else float("nan")
    flag = f"{c}_censored"
    censored = flag in runs and bool(runs[flag].fillna(False).astype(bool).any())
    seeds = (float("nan"), float("nan"))
    if n >= 2 and not censored:
        half = stats.t.ppf((1 + confidence) / 2, n - 1) * values[finite].std(ddof=1) / np.sqrt(n)
        seeds = (mean - half, mean + half)
    if censored:
        lo, hi = mean, float("nan")
    elif n >= 2:
        ends = (runs.loc[finite, f"{c}_{side}"].astype(float) for side in ("lo", "hi"))
        lo, hi = map(float, seed_interval(values[finite], *ends, confidence))
    elif n == 1:
        lo, hi = (float(runs.loc[finite, f"{c}_{side}"].iloc[0]) for side in ("lo", "hi"))
    else:
        lo = hi = float("nan")
    return {c: mean, f"{c}_lo": lo, f"{c}_hi": hi,
            f"{c}_lo_seeds": seeds[0], f"{c}_hi_seeds": seeds[1]}


# ---------------------------------------------------- line fits with lower bounds
class LineFit(NamedTuple):
    """y = intercept + slope x, fitted with lower bounds (``censored_line_fit``)."""

    intercept: float
    slope: float
    slope_lo: float      # profile-likelihood interval; -inf / inf where unbounded
    slope_hi: float
    scatter: float       # the scatter beyond the points' own errors (sigma_x)
    n_points: int
    n_censored: int


def censored_line_fit(x, y, censored, errors=None, *,
                      confidence: float = CONFIDENCE) -> LineFit | None:
    """Maximum-likelihood straight line through points of which some are lower bounds.

    Each point is y_i = a + b x_i + e_i with Gaussian e_i of variance s_i^2 + sigma^2:
    ``errors`` s_i are the points' own standard errors (0 if None) and sigma, fitted,
    is the scatter beyond them (seed-to-seed variation the s_i do not hold). An exact
    point enters with its density, a ``censored`` one (the truth is >= y_i: a
    relaxation time that outlasted its run) with the probability of lying above
    (a Tobit likelihood). The interval of the slope is where the profile
    log-likelihood is within (k/2) ln(1 + t^2 / (k - 2)) of its maximum, k the number
    of exact points and t the Student quantile with k - 2 degrees of freedom: with no
    bounds and no s_i that is exactly the textbook t interval of a least-squares slope
    (the chi^2 calibration would be too narrow for so few points), and it follows the
    likelihood's own shape where bounds make it lopsided. Needs three exact points;
    else None.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    censored = np.asarray(censored, dtype=bool)
    s2 = np.zeros_like(x) if errors is None else np.nan_to_num(np.asarray(errors, float)) ** 2
    exact = ~censored
    if exact.sum() < 3 or np.ptp(x[exact]) == 0:
        return None
    # A floor on sigma keeps points that lie exactly on a line (no s_i) from making the
    # likelihood unbounded; 1e-6 is far below any scatter a measured time has. Bounded
    # so that a scatter the s_i already explain stops at the floor.
    floor = 1e-6 * max(np.ptp(y), 1.0)
    log_sigma_bounds = (np.log(floor), np.log(10 * np.ptp(y) + floor))

    def nll(a, b, log_sigma):  # log_ndtr(-z): the log of the normal survival, stably
        sd = np.sqrt(s2 + np.exp(2 * log_sigma))
        z = (y - a - b * x) / sd
        return (0.5 * z[exact] ** 2 + np.log(sd[exact])).sum() \
            - special.log_ndtr(-z[censored]).sum()

    def minimise(f, start, bounds):
        return optimize.minimize(f, start, method="Nelder-Mead", bounds=bounds,
                                 options=dict(xatol=1e-9, fatol=1e-12, maxiter=4000))

    def best_given_slope(b, start):
        return minimise(lambda p: nll(p[0], b, p[1]), start, [(None, None), log_sigma_bounds]).fun

    slope0, a0 = np.polyfit(x[exact], y[exact], 1)
    spread = np.std(y[exact] - a0 - slope0 * x[exact])
    start = np.array([a0, slope0, np.clip(np.log(spread + floor), *log_sigma_bounds)])
    best = minimise(lambda p: nll(*p), start, [(None, None), (None, None), log_sigma_bounds])
    a, b, log_sigma = best.x
    k = int(exact.sum())
    t = stats.t.ppf((1 + confidence) / 2, k - 2)
    limit = best.fun + 0.5 * k * np.log1p(t**2 / (k - 2))
    lo, hi = (_profile_edge(lambda s: best_given_slope(s, [a, log_sigma]) - limit, b,
                            direction, np.ptp(y) / np.ptp(x[exact]) + abs(b))
              for direction in (-1, 1))
    return LineFit(float(a), float(b), lo, hi, float(np.exp(log_sigma)),
                   int(x.size), int(censored.sum()))


def _profile_edge(excess, centre: float, direction: int, scale: float) -> float:
    """Where ``excess`` (the profile likelihood above its limit, < 0 at ``centre``)
    crosses 0 on the ``direction`` side, or +-inf if it does not within 2^10 ``scale``."""
    step = scale
    for _ in range(10):
        edge = centre + direction * step
        if excess(edge) > 0:
            return float(optimize.brentq(excess, *sorted((centre, edge)), xtol=1e-7 * scale))
        step *= 2
    return direction * float("inf")
