"""Do the per-mu 95 % intervals cover with 2, 3 and 4 seeds? (issue 29 item 3)

Feeds: statistics.AGREEMENT_QUANTILE (--calibrate); docs/seed-intervals.md.

A synthetic sweep whose answer is known: a quantity (a slope, say) whose population
value over seeds is theta; each seed's run has its own true value theta + b_i, b_i
normal with standard deviation ``tau`` (a real between-seed spread: one seed cages
while another creeps), and measures it with a normal error of standard deviation se_i,
se_i spread lognormally (0.3) about se between runs. Each run reports its value and a
95 % interval from an estimate of se_i with the noise of a bootstrap over 16 spatial
blocks (se_i sqrt(chi^2_15 / 15)). For each number of seeds and tau / se from 0 to 20,
over ``--trials`` sweeps, how often the interval of the mean over seeds holds theta:

- ``combined``: ``statistics.seed_interval``, what summary_by_mu.csv's ``X_lo``,
  ``X_hi`` and the claims use (the runs' own errors where the seeds agree within
  them, the t interval over seeds where they do not);
- ``t``: the bare t interval over seeds (``X_lo_seeds``, ``X_hi_seeds``), before.

with the median half-width of each in units of se. ``--calibrate`` also prints, for
each number of seeds, the smallest q_n (on a grid of 0.1) whose coverage is at least
0.94 at every spread: the table ``statistics.AGREEMENT_QUANTILE``. The last check runs
the shipped per-mu aggregation (``aggregate_by_mu``) on one sweep of 2,000 mu and
compares it with the vectorised interval. Asserts nothing; prints tables.

Run:  .venv/bin/python benchmarks/seed_coverage.py [--trials 100000] [--calibrate]
"""

import argparse

import numpy as np
import pandas as pd

from analysis.common import statistics

SEEDS = (2, 3, 4)
SPREADS = (0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0)
THETA, SE, TARGET = 0.5, 0.05, 0.94


def sweep(rng, trials: int, seeds: int, tau: float):
    """(values, lo, hi), each (trials, seeds): the runs of ``trials`` synthetic mu."""
    se = SE * rng.lognormal(0.0, 0.3, (trials, seeds))
    values = THETA + rng.normal(0, tau * SE, (trials, 1 if tau == 0 else seeds)) * (tau > 0) \
        + rng.normal(0, 1, (trials, seeds)) * se
    estimated = se * np.sqrt(rng.chisquare(15, (trials, seeds)) / 15)
    half = statistics.NORMAL_QUANTILE * estimated
    return values, values - half, values + half


def t_interval(values):
    n = values.shape[-1]
    half = statistics.stats.t.ppf(0.975, n - 1) * values.std(axis=-1, ddof=1) / np.sqrt(n)
    return values.mean(axis=-1) - half, values.mean(axis=-1) + half


def coverage(lo, hi) -> float:
    return float(np.mean((lo <= THETA) & (THETA <= hi)))


def table(rng, trials: int) -> None:
    print(f"coverage of 95 % intervals of the mean over seeds ({trials} sweeps a cell); "
          "half-width in units of se")
    print("seeds  tau/se   combined  (half)      t  (half)")
    for n in SEEDS:
        for tau in SPREADS:
            values, lo, hi = sweep(rng, trials, n, tau)
            c_lo, c_hi = statistics.seed_interval(values, lo, hi)
            t_lo, t_hi = t_interval(values)
            print(f"{n:5d} {tau:7.2f}   {coverage(c_lo, c_hi):8.3f} "
                  f"({np.median(c_hi - c_lo) / 2 / SE:5.2f})   {coverage(t_lo, t_hi):6.3f} "
                  f"({np.median(t_hi - t_lo) / 2 / SE:5.2f})")


def calibrate(rng, trials: int) -> None:
    print(f"smallest q_n covering >= {TARGET} at every tau/se in {SPREADS}:")
    for n in SEEDS:
        runs = [sweep(rng, trials, n, tau) for tau in SPREADS]
        for q in np.arange(1.9, 8.0, 0.1):
            worst = min(coverage(*statistics.seed_interval(*run, quantile=q)) for run in runs)
            if worst >= TARGET:
                print(f"  {n} seeds: q = {q:.1f} (worst coverage {worst:.3f})")
                break


def shipped_path_agrees(rng) -> None:
    """aggregate_by_mu on a table of 2,000 mu x 2 seeds gives seed_interval's ends."""
    values, lo, hi = sweep(rng, 2000, 2, 1.0)
    mu = np.repeat(np.arange(2000.0), 2)
    table = pd.DataFrame({"mu": mu, "seed": np.tile([1, 2], 2000), "x": values.ravel(),
                          "x_lo": lo.ravel(), "x_hi": hi.ravel()})
    agg = statistics.aggregate_by_mu(table)
    want_lo, want_hi = statistics.seed_interval(values, lo, hi)
    worst = max(np.abs(agg["x_lo"] - want_lo).max(), np.abs(agg["x_hi"] - want_hi).max())
    print(f"aggregate_by_mu against seed_interval, 2000 mu: largest difference {worst:.1e}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100_000)
    parser.add_argument("--calibrate", action="store_true")
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    if args.calibrate:
        calibrate(rng, args.trials)
    table(rng, args.trials)
    shipped_path_agrees(rng)


if __name__ == "__main__":
    main()
