"""The paper's qualitative claims, each evaluated on the user's own sweep.

``evaluate_claims(table)`` takes ``summary.csv`` (one row per run) or its
``statistics.aggregate_by_mu`` (one row per mu) and returns one row per claim with a
verdict computed from the data: ``holds``, ``does not hold`` or ``not enough data``.
No verdict is fixed in advance; the thresholds below are the tolerances, stated in
every row.

Choices where the paper is qualitative:

- **Enough data.** A claim about the mu-dependence needs at least ``MIN_MU`` = 3
  friction values where its quantities are finite (two points cannot show a
  trend, a minimum or a re-entrance). The mean-field relation is claimed to explain
  the mu-dependence of C^pp, so it too needs three. Claims about the ends of the
  paper's sweep ("Z-bar falls from about 4 to about 3") also need the sweep to reach
  both sides of the paper's glass zone, a mu below ``PAPER_MU_MIN`` = 0.02 and one
  above ``PAPER_MU_MAX`` = 0.2; otherwise the sweep cannot decide them.
- **Error bars.** Per mu, the spread is the standard deviation over the runs
  (``X_std``) or, for slopes and relaxation times, the 95% interval (``X_lo``,
  ``X_hi``). A single run has no standard deviation; it is then taken as 0 and only
  the absolute floor of each claim applies.
- **Monotonic within error bars** (``monotonic``): for consecutive mu (sorted), no step
  goes the wrong way by more than max(2 sqrt(s_k^2 + s_k+1^2), floor), and the net
  change from the smallest to the largest mu goes the claimed way by more than the
  floor. Floors: 0.02 for probabilities (eta), 0.005 for phi, 0.05 for Z-bar.
- **Glass zone** (``glass_zone``): the mu where every run is caged on its own
  (``tables.caged``, ``tables.in_zone``): its aged pack's late TMSD slope is near 0,
  the upper end of the run's 95% interval below ``GLASS_SLOPE`` = 0.2 (the slope
  itself where the run gives no interval), and its late TMSD below the cage size
  squared (config ``analysis.cage_size``, 0.1 d_s). mu_min and mu_max are the
  smallest and largest such mu. A mu where only some seeds are caged is outside the
  zone: a pack that arrests by chance at N = 1000 does not make a glass. The per-mu
  interval of the slope (the runs' own and their spread, ``statistics.seed_interval``)
  is shown, not used: over two seeds whose slopes differ by 0.2 it reaches past 1.
- **Relaxation times**: a censored time is a lower bound. A time is re-entrant when
  its largest value over the interior mu exceeds, by a factor ``REENTRANT_FACTOR`` =
  2, an uncensored value on each side (a censored side value cannot be shown
  smaller). The claim holds when every time that can be decided is re-entrant.
- **The two branches** (``analysis.report.fits``): below mu_min the fitted growth
  rate b of tau = A exp(b mu), above mu_max the exponent a of A (mu - mu_max)^-a, each
  with its 95% profile-likelihood interval from the runs' own errors and their
  seed-to-seed scatter; the claim holds when the paper's value lies in the interval
  (for a, widened by how far a moves when mu_max goes to the middle of its grid
  interval). Fewer than three uncensored runs on a branch decide nothing.
- **C^pp's maximum** is inside the zone when the mu of the largest C^pp lies between
  the grid points that bound mu_min and mu_max, and C^pp at both ends of the sweep
  is below it by more than twice their combined seed-to-seed spread.
- **C^pp predicts tau**: the concordance (Harrell's C) of C^pp and each relaxation
  time across mu, a censored time comparable only with smaller exact times; it holds
  when C > 0.5 and a one-sided permutation test (C^pp shuffled over mu,
  ``N_PERMUTATIONS``) gives p < 0.05.
"""

from typing import Callable, NamedTuple

import numpy as np
import pandas as pd

from analysis.dynamics import aging
from analysis.dynamics.outputs import TAUS
from analysis.report import fits
from analysis.report.tables import GLASS_SLOPE, caged, column, flag, glass_zone, per_mu

HOLDS, FAILS, UNDECIDED = "holds", "does not hold", "not enough data"
MIN_MU = 3
PAPER_MU_MIN, PAPER_MU_MAX = 0.02, 0.2
Z_START, Z_END, Z_TOL = 4.0, 3.0, 0.5
C_START, C_START_TOL, C_END_MIN = 1.0, 0.1, 1.5
MEAN_FIELD_TOL = 0.05
TMSD1_FACTOR = 2.0
ETA_BREAK_LOW = 0.1
REENTRANT_FACTOR = 2.0
FLOOR_ETA, FLOOR_PHI, FLOOR_Z = 0.02, 0.005, 0.05
N_PERMUTATIONS, P_VALUE = 10_000, 0.05


def _fmt(x) -> str:
    return "nan" if x is None or not np.isfinite(x) else f"{x:.3g}"


def _pairs(mu, values) -> str:
    return ", ".join(f"{_fmt(m)}: {_fmt(v)}" for m, v in zip(mu, values))


def _finite(agg, *names):
    """mu and the named columns, restricted to the rows where all are finite."""
    cols = [column(agg, n) for n in names]
    mu = column(agg, "mu")
    keep = np.isfinite(mu)
    for c in cols:
        keep &= np.isfinite(c)
    return mu[keep], [c[keep] for c in cols], keep


def _std(agg, name, keep):
    s = column(agg, f"{name}_std")[keep]
    return np.where(np.isfinite(s), s, 0.0)


def _spans_paper_range(mu) -> bool:
    return bool(mu.size and mu.min() < PAPER_MU_MIN and mu.max() > PAPER_MU_MAX)


def monotonic(values, errors, direction: int, floor: float) -> tuple[bool, float, float]:
    """Is ``values`` (in mu order) monotonic in ``direction`` (+1 rising, -1 falling)
    within error bars (module docstring)? Returns (verdict, worst wrong-way step beyond
    its allowance (<= 0 when none), net change in ``direction``)."""
    v = np.asarray(values, dtype=float) * direction
    e = np.asarray(errors, dtype=float)
    steps = np.diff(v)
    allowance = np.maximum(2.0 * np.hypot(e[:-1], e[1:]), floor)
    worst = float((-steps - allowance).max()) if steps.size else 0.0
    net = float(v[-1] - v[0])
    return bool(worst <= 0 and net > floor), worst, net


# ----------------------------------------------------------------------- claims
def _zbar_falls(agg):
    mu, (z,), _ = _finite(agg, "zbar")
    if mu.size < MIN_MU or not _spans_paper_range(mu):
        return UNDECIDED, f"Z-bar at mu {_pairs(mu, z)}; needs >= {MIN_MU} mu spanning " \
                          f"mu < {PAPER_MU_MIN} to mu > {PAPER_MU_MAX}"
    ok = abs(z[0] - Z_START) <= Z_TOL and abs(z[-1] - Z_END) <= Z_TOL and z[0] > z[-1]
    return (HOLDS if ok else FAILS), \
        f"Z-bar = {_fmt(z[0])} at mu = {_fmt(mu[0])}, {_fmt(z[-1])} at mu = {_fmt(mu[-1])}"


def _cbar_rises(agg):
    mu, (c,), _ = _finite(agg, "cbar")
    if mu.size < MIN_MU or not _spans_paper_range(mu):
        return UNDECIDED, f"C-bar at mu {_pairs(mu, c)}; needs >= {MIN_MU} mu spanning " \
                          f"mu < {PAPER_MU_MIN} to mu > {PAPER_MU_MAX}"
    ok = abs(c[0] - C_START) <= C_START_TOL and c[-1] >= C_END_MIN and c[-1] > c[0]
    return (HOLDS if ok else FAILS), \
        f"C-bar = {_fmt(c[0])} at mu = {_fmt(mu[0])}, {_fmt(c[-1])} at mu = {_fmt(mu[-1])}"


def _trend(name, direction, floor, label=None):
    """Claim evaluator: ``name`` changes monotonically with mu in ``direction``
    (+1 rises, -1 falls), within error bars and beyond ``floor`` (``monotonic``)."""
    label = label or name

    def evaluate(agg):
        mu, (values,), keep = _finite(agg, name)
        if mu.size < MIN_MU:
            return UNDECIDED, f"{label} at mu {_pairs(mu, values)}"
        ok, worst, net = monotonic(values, _std(agg, name, keep), direction, floor)
        return (HOLDS if ok else FAILS), \
            f"{label} at mu {_pairs(mu, values)}; net change {_fmt(net * direction)}, " \
            f"worst wrong-way step beyond error {_fmt(max(worst, 0.0))}"
    return evaluate


def _mean_field(agg):
    mu, (cpp, z, c), keep = _finite(agg, "cpp", "zbar", "cbar")
    if mu.size < MIN_MU:
        return UNDECIDED, f"{mu.size} mu with C^pp, Z-bar and C-bar"
    with np.errstate(divide="ignore", invalid="ignore"):
        dev = np.abs(cpp - z * c / 2.0) / cpp
    k = int(np.nanargmax(dev)) if np.isfinite(dev).any() else 0
    ok = bool(np.all(dev <= MEAN_FIELD_TOL))
    with np.errstate(divide="ignore", invalid="ignore"):
        swing = np.abs(column(agg, "z_gammamax") - column(agg, "z_gamma0"))[keep] / z
    premise = (f"; the SI's premise Z(t) ~ Z-bar: |Z(gamma0) - Z(0)| / Z-bar up to "
               f"{_fmt(100 * np.nanmax(swing))}%" if np.isfinite(swing).any() else "")
    return (HOLDS if ok else FAILS), \
        f"largest |C^pp - Z-bar C-bar / 2| / C^pp = {_fmt(100 * dev[k])}% at " \
        f"mu = {_fmt(mu[k])} (C^pp = {_fmt(cpp[k])}, Z-bar C-bar / 2 = " \
        f"{_fmt(z[k] * c[k] / 2)}){premise}"


def _tmsd1_minimum(agg):
    mu, (y,), keep = _finite(agg, "tmsd_1")
    if mu.size < MIN_MU:
        return UNDECIDED, f"TMSD(t=1) at mu {_pairs(mu, y)}"
    zone = glass_zone(agg)
    slopes_known = np.isfinite(column(agg, "tmsd_slope")).sum() >= MIN_MU
    s = _std(agg, "tmsd_1", keep)
    k = int(np.argmin(y))
    evidence = f"TMSD(t=1) at mu {_pairs(mu, y)}; minimum at mu = {_fmt(mu[k])}"
    if 0 < k < mu.size - 1:
        sides = [(y[:k], s[:k]), (y[k + 1:], s[k + 1:])]
        rises = all(np.any((v >= TMSD1_FACTOR * y[k]) & (v - y[k] > 2 * np.hypot(e, s[k])))
                    for v, e in sides)
    else:
        rises = False
    if zone is None:
        if not slopes_known:
            return UNDECIDED, evidence + "; glass zone undetermined (slopes missing)"
        return FAILS, evidence + "; no glass zone"
    inside = zone[0] <= mu[k] <= zone[1]
    evidence += f"; glass zone {_fmt(zone[0])}..{_fmt(zone[1])}"
    return (HOLDS if rises and inside else FAILS), evidence


def _glass_zone_exists(agg, runs):
    mu, (slope,), keep = _finite(agg, "tmsd_slope")
    if mu.size < MIN_MU:
        return UNDECIDED, f"TMSD slope at mu {_pairs(mu, slope)}"
    hi = column(agg, "tmsd_slope_hi")[keep]
    bound = np.where(np.isfinite(hi), hi, slope)
    zone = glass_zone(agg)
    evidence = ""
    if "n_caged" in agg.columns:
        counts = [f"{_fmt(m)}: {c:.0f} of {n:.0f}" for m, c, n in
                  zip(mu, column(agg, "n_caged")[keep], column(agg, "n_runs")[keep])]
        evidence = f"runs caged (each by its own aged pack) at mu {', '.join(counts)}; "
    evidence += f"per-mu TMSD slope (upper 95% bound) at mu {_pairs(mu, bound)}"
    late = column(agg, "tmsd_late")[keep]
    if np.isfinite(late).any():
        evidence += f"; late TMSD (cm^2) {_pairs(mu, late)}"
    aged = column(agg, "tmsd_aged_slope")[keep]
    if np.isfinite(aged).any():
        aged_hi = column(agg, "tmsd_aged_slope_hi")[keep]
        evidence += f"; aged pack (origins in the second half of the kept cycles), per mu: " \
                    f"slope bound " \
                    f"{_pairs(mu, np.where(np.isfinite(aged_hi), aged_hi, aged))}, TMSD " \
                    f"at its longest lag {_pairs(mu, column(agg, 'tmsd_aged_late')[keep])}"
    if np.isfinite(late).any():
        evidence += f"; cage {_fmt(np.nanmax(column(agg, 'tmsd_cage')))}"
    split = _seeds_disagree(runs)
    if zone is not None:
        outside = f"; outside it, seeds split at mu {split}" if split else ""
        rule = "every run caged" if "n_caged" in agg.columns else "the per-mu bound"
        return HOLDS, evidence + f"; glass zone ({rule}) mu = " \
                                 f"{_fmt(zone[0])}..{_fmt(zone[1])}{outside}"
    if not np.any((mu >= PAPER_MU_MIN) & (mu <= PAPER_MU_MAX)):
        return UNDECIDED, evidence + f"; no mu in the paper's zone " \
                                     f"{PAPER_MU_MIN}..{PAPER_MU_MAX}"
    if split:
        return UNDECIDED, evidence + f"; its runs disagree at mu {split} (each run by the "\
                                     "same two tests): more seeds or longer runs there decide"
    return FAILS, evidence


def _seeds_disagree(runs: pd.DataFrame) -> str:
    """The mu at which some runs are caged and others not (``tables.caged`` of each run
    alone), with the caged seeds: '0.03 (caged: seed 1 of 2)'; '' if none or if
    ``runs`` is an aggregate. Such a mu is outside the zone (not every run is caged);
    where no mu has every run caged but some split, the runs have not shown that the
    zone is absent: longer runs may cage the others."""
    if runs.empty or "n_runs" in runs.columns or "seed" not in runs.columns:
        return ""
    runs = runs.assign(caged=caged(runs))
    parts = []
    for mu, group in runs.groupby("mu", sort=True):
        if 0 < group["caged"].sum() < len(group):
            seeds = ", ".join(str(int(x)) for x in group.loc[group["caged"], "seed"])
            parts.append(f"{_fmt(mu)} (caged: seed {seeds} of {len(group)})")
    return ", ".join(parts)


def _eta_break_low(agg):
    mu, (eta,), keep = _finite(agg, "eta_break")
    if mu.size < MIN_MU:
        return UNDECIDED, f"eta_break at mu {_pairs(mu, eta)}"
    s = _std(agg, "eta_break", keep)
    rest, last = eta[:-1], eta[-1]
    k = int(np.argsort(rest)[len(rest) // 2])  # the (upper) median of the others
    low = bool(np.all(rest < ETA_BREAK_LOW))
    rise = bool(last - rest[k] > 2 * np.hypot(s[-1], s[k]))
    return (HOLDS if low and rise else FAILS), \
        f"eta_break at mu {_pairs(mu, eta)}; max below the largest mu {_fmt(rest.max())}, " \
        f"median of those {_fmt(rest[k])}, at the largest mu {_fmt(last)}"


def _reentrant(agg, tau):
    """(verdict, evidence) for one relaxation time (module docstring)."""
    mu, (value,), keep = _finite(agg, tau)
    censored = flag(agg, f"{tau}_censored")[keep]
    if mu.size < MIN_MU:
        return UNDECIDED, f"{tau}: {mu.size} mu"
    k = 1 + int(np.argmax(value[1:-1]))
    peak = value[k]
    verdicts = []
    for side in (slice(0, k), slice(k + 1, None)):
        v, c = value[side], censored[side]
        if np.any(~c & (v * REENTRANT_FACTOR <= peak)):
            verdicts.append(HOLDS)
        elif censored[k] or np.any(c & (v * REENTRANT_FACTOR <= peak)):
            # the peak is a lower bound (it may be higher), or a side value is one
            # (it may be lower): neither can be shown to miss the factor
            verdicts.append(UNDECIDED)
        else:
            verdicts.append(FAILS)
    verdict = FAILS if FAILS in verdicts else UNDECIDED if UNDECIDED in verdicts else HOLDS
    bound = ">=" if censored[k] else "="
    return verdict, f"{tau} peak {bound} {_fmt(peak)} at mu = {_fmt(mu[k])}, " \
                    f"{_fmt(value[0])} at mu = {_fmt(mu[0])}, {_fmt(value[-1])} at " \
                    f"mu = {_fmt(mu[-1])} ({int(censored.sum())} of {mu.size} censored)"


def _taus_reentrant(agg):
    results = [_reentrant(agg, tau) for tau in TAUS]
    decided = [v for v, _ in results if v != UNDECIDED]
    verdict = (UNDECIDED if not decided else FAILS if FAILS in decided else HOLDS)
    return verdict, "; ".join(f"{e} [{v}]" for v, e in results)


def _steady(agg):
    if "steady" not in agg.columns or agg.empty:
        return UNDECIDED, "no steady-state verdict in the table"
    verdict = agg["steady"].to_numpy()
    mu = agg["mu"].to_numpy()
    undecided = [m for m, v in zip(mu, verdict) if v is None or pd.isna(v)]
    unsteady = [m for m, v in zip(mu, verdict) if m not in undecided and not bool(v)]
    parts = [f"not steady at mu {', '.join(map(_fmt, unsteady))}" if unsteady else "",
             f"too short to tell at mu {', '.join(map(_fmt, undecided))}" if undecided else ""]
    evidence = "; ".join(filter(None, parts)) or "steady at every mu"
    if unsteady:
        return FAILS, evidence
    return (UNDECIDED if undecided else HOLDS), evidence


def _branch(quantity, missing, needs_zone=True):
    """Claim evaluator: the fitted parameter ``quantity`` of ``fits.fits_table`` (the
    growth rate below mu_min, the decay exponent above mu_max, TMSD(t = 1)'s exponent
    on its flank) against the paper's; ``missing`` says why a fit is absent."""

    def evaluate(agg, table):
        if needs_zone and not (table["quantity"] == "mu_min").any():
            return UNDECIDED, "no glass zone: mu_min and mu_max undefined"
        rows = table[table["quantity"] == quantity]
        if rows.empty:
            return UNDECIDED, missing
        spread = rows["edge_spread"].fillna(0.0)
        lo, hi = rows["lo"] - spread, rows["hi"] + spread
        ok = (lo <= rows["paper"]) & (rows["paper"] <= hi)
        results = [f"{r.tau}: {_fmt(r.value)} [{_fmt(a)}, {_fmt(b)}] from {r.n_runs:.0f} "
                   f"runs ({r.n_censored:.0f} censored) at mu {r.mu} "
                   f"[{HOLDS if good else FAILS}]"
                   for r, a, b, good in zip(rows.itertuples(), lo, hi, ok)]
        verdict = HOLDS if ok.all() else FAILS
        return verdict, f"paper {_fmt(rows['paper'].iloc[0])}; " + "; ".join(results)
    return evaluate


def _cpp_peak_in_zone(agg):
    mu, (cpp,), keep = _finite(agg, "cpp")
    edges = fits.zone_edges(agg)
    if mu.size < MIN_MU or edges is None:
        return UNDECIDED, f"C^pp at mu {_pairs(mu, cpp)}; " + \
            ("no glass zone" if edges is None else f"needs >= {MIN_MU} mu")
    s = _std(agg, "cpp", keep)
    k = int(np.argmax(cpp))
    lower = edges["mu_min"][1] if np.isfinite(edges["mu_min"][1]) else -np.inf
    upper = edges["mu_max"][2] if np.isfinite(edges["mu_max"][2]) else np.inf
    inside = lower < mu[k] < upper
    ends_lower = all(cpp[k] - cpp[e] > 2 * np.hypot(s[k], s[e]) for e in (0, -1))
    return (HOLDS if inside and ends_lower else FAILS), \
        f"C^pp max {_fmt(cpp[k])} at mu = {_fmt(mu[k])}; {_fmt(cpp[0])} at mu = " \
        f"{_fmt(mu[0])}, {_fmt(cpp[-1])} at mu = {_fmt(mu[-1])}; the zone's edges lie in " \
        f"({_fmt(lower)}, {_fmt(upper)})"


def concordance(score, time, censored) -> tuple[np.ndarray, int]:
    """Harrell's C of ``score`` against ``time`` with lower bounds: over the pairs whose
    order of time is known (both exact and different, or a bound above an exact time),
    the fraction where the larger time has the larger score (ties in score count
    half). ``score`` may hold several rows (one C each, the permutations). Returns
    (C, number of such pairs); NaN with none."""
    score, time = np.atleast_2d(np.asarray(score, float)), np.asarray(time, float)
    censored = np.asarray(censored, bool)
    longer, shorter = np.nonzero((time[:, None] > time[None, :]) & ~censored[None, :])
    if not longer.size:
        return np.full(score.shape[0], np.nan), 0
    d = np.sign(score[:, longer] - score[:, shorter])
    return ((d > 0).sum(axis=1) + 0.5 * (d == 0).sum(axis=1)) / longer.size, int(longer.size)


def _cpp_predicts(agg, tau, rng):
    mu, (cpp, value), keep = _finite(agg, "cpp", tau)
    censored = flag(agg, f"{tau}_censored")[keep]
    (c,), pairs = concordance(cpp, value, censored)
    if mu.size < MIN_MU or pairs < MIN_MU:
        return UNDECIDED, f"{tau}: {mu.size} mu, {pairs} comparable pairs"
    shuffled, _ = concordance(rng.permuted(np.tile(cpp, (N_PERMUTATIONS, 1)), axis=1),
                              value, censored)
    p = float((1 + (shuffled >= c).sum()) / (1 + N_PERMUTATIONS))
    verdict = HOLDS if c > 0.5 and p < P_VALUE else FAILS
    return verdict, f"{tau}: C = {_fmt(c)} over {pairs} pairs of {mu.size} mu, p = {_fmt(p)}"


def _cpp_predicts_taus(agg):
    rng = np.random.default_rng(0)  # the permutations: fixed, so a table gives one verdict
    results = [_cpp_predicts(agg, tau, rng) for tau in TAUS]
    decided = [v for v, _ in results if v != UNDECIDED]
    verdict = (UNDECIDED if not decided else FAILS if FAILS in decided else HOLDS)
    return verdict, "; ".join(f"{e} [{v}]" for v, e in results)


class Claim(NamedTuple):
    claim: str
    tolerance: str
    evaluate: Callable[..., tuple[str, str]]
    uses_fits: bool = False  # evaluate(agg, fits_table) instead of evaluate(agg)
    uses_runs: bool = False  # evaluate(agg, the per-run rows) instead of evaluate(agg)


CLAIMS = (
    Claim("Every run is in steady state over its kept cycles (the paper's premise)",
          f"no drift of Z, phi, the one-cycle TMSD, the one-cycle contact survival, the "
          f"share of disks that move or the wall height beyond "
          f"{aging.T_LIMIT:.2f} standard errors of its {aging.BLOCKS} block means "
          f"(Student t, {aging.CONFIDENCE:.0%}; analysis.dynamics.aging)",
          _steady),
    Claim("Z-bar falls from about 4 to about 3 across the sweep",
          f"|Z-bar - {Z_START}| <= {Z_TOL} at the smallest mu, |Z-bar - {Z_END}| <= "
          f"{Z_TOL} at the largest; sweep from mu < {PAPER_MU_MIN} to mu > {PAPER_MU_MAX}",
          _zbar_falls),
    Claim("Z-bar decreases monotonically with mu",
          f"no rise beyond 2 sigma (floor {FLOOR_Z}); net fall > {FLOOR_Z}",
          _trend("zbar", -1, FLOOR_Z, "Z-bar")),
    Claim("C-bar rises from 1 toward 2",
          f"|C-bar - {C_START}| <= {C_START_TOL} at the smallest mu, C-bar >= {C_END_MIN} "
          f"at the largest; sweep from mu < {PAPER_MU_MIN} to mu > {PAPER_MU_MAX}",
          _cbar_rises),
    Claim("eta_slide falls monotonically with mu",
          f"no rise beyond 2 sigma (floor {FLOOR_ETA}); net fall > {FLOOR_ETA}",
          _trend("eta_slide", -1, FLOOR_ETA)),
    Claim("eta_lock rises monotonically with mu",
          f"no fall beyond 2 sigma (floor {FLOOR_ETA}); net rise > {FLOOR_ETA}",
          _trend("eta_lock", +1, FLOOR_ETA)),
    Claim("C^pp ~ Z-bar C-bar / 2 (mean field)",
          f"relative deviation <= {100 * MEAN_FIELD_TOL:g}% at every mu", _mean_field),
    Claim("TMSD(t=1) is non-monotonic in mu with a minimum inside the glass zone",
          f"interior minimum, exceeded by a factor >= {TMSD1_FACTOR:g} and by 2 sigma on "
          f"both sides; glass zone: upper 95% bound of the late TMSD slope < "
          f"{GLASS_SLOPE} and the late TMSD in the cage", _tmsd1_minimum),
    Claim("A glass zone exists where the long-time TMSD slope is near 0",
          f"at some mu every run is caged: its upper 95% bound of the late slope < "
          f"{GLASS_SLOPE} and its late TMSD below the cage size squared, both of the aged "
          f"pack where measured (origins in the second half of the kept cycles); "
          f"undecided where no mu has every run caged but some mu's runs split",
          _glass_zone_exists, uses_runs=True),
    Claim("eta_break is low except for a rise at the largest mu",
          f"eta_break < {ETA_BREAK_LOW} at every mu but the largest, where it exceeds the "
          f"median of the others by more than 2 sigma", _eta_break_low),
    Claim("phi decreases with mu",
          f"no rise beyond 2 sigma (floor {FLOOR_PHI}); net fall > {FLOOR_PHI}",
          _trend("phi", -1, FLOOR_PHI)),
    Claim("Relaxation times are non-monotonic in mu (re-entrant)",
          f"interior maximum >= {REENTRANT_FACTOR:g} x an uncensored value on each side, "
          f"for every decidable time of {', '.join(TAUS)}", _taus_reentrant),
    Claim(f"Below mu_min tau grows exponentially, ln tau rising "
          f"{fits.PAPER_GROWTH_RATE:g} per unit mu",
          "the paper's rate inside the 95% profile-likelihood interval of the fitted rate "
          "(censored times as lower bounds), for every time with a fit",
          _branch("growth_rate", "fewer than 3 uncensored runs below mu_min for any time"),
          uses_fits=True),
    Claim(f"Above mu_max tau falls as (mu - mu_max)^-{fits.PAPER_DECAY_EXPONENT:g}",
          "the paper's exponent inside the 95% profile-likelihood interval of the fitted "
          "one, widened by its shift when mu_max moves to the middle of its grid interval",
          _branch("decay_exponent", f"fewer than 3 uncensored runs within "
                  f"{fits.DECAY_SPAN:g} above mu_max for any time"), uses_fits=True),
    Claim(f"TMSD(t=1) falls towards the zone as a power law of exponent "
          f"{fits.PAPER_CAGE_EXPONENT:g}",
          f"the paper's exponent inside the 95% interval of the line of ln TMSD(t=1) "
          f"against ln mu, each run a point, over the flank from the first mu below "
          f"{fits.PLATEAU_FRACTION:g} x the small-mu plateau to the minimum",
          _branch("tmsd1_exponent", "fewer than 3 mu on TMSD(t=1)'s falling flank",
                  needs_zone=False),
          uses_fits=True),
    Claim("C^pp is non-monotonic with its maximum inside the glass zone",
          "largest C^pp at a mu between the grid points bounding mu_min and mu_max; both "
          "ends of the sweep below it by more than 2 sigma", _cpp_peak_in_zone),
    Claim("C^pp predicts the relaxation time (larger C^pp, slower relaxation)",
          f"concordance C > 0.5 across mu, censored times as lower bounds, one-sided "
          f"permutation p < {P_VALUE} ({N_PERMUTATIONS} shuffles), for every decidable "
          f"time of {', '.join(TAUS)}", _cpp_predicts_taus),
)


def evaluate_claims(table: pd.DataFrame) -> pd.DataFrame:
    """The claims table: columns claim, verdict, evidence, tolerance, one row per
    ``CLAIMS`` entry, evaluated on ``table`` (summary.csv rows or their
    ``aggregate_by_mu``; the fitted branches are best from the rows, each run a point
    with its own error, where an aggregate gives only the means)."""
    agg, fitted = per_mu(table), fits.fits_table(table)
    rows = []
    for claim in CLAIMS:
        extra = (fitted,) if claim.uses_fits else (table,) if claim.uses_runs else ()
        verdict, evidence = claim.evaluate(agg, *extra)
        rows.append(dict(claim=claim.claim, verdict=verdict, evidence=evidence,
                         tolerance=claim.tolerance))
    return pd.DataFrame(rows, columns=["claim", "verdict", "evidence", "tolerance"])
