"""Question: Does scipy.stats.bootstrap (BCa) cover better than the workflow's own
    percentile bootstrap over 16 spatial blocks?
Command:  .venv/bin/python studies/bootstrap_coverage.py --trials 1000
Answer:   No: every bootstrap undercovers with 16 blocks (0.888-0.922 for 95 %
    intervals, +-0.007), BCa no better than the percentile one, so the workflow's own
    bootstrap stays (commit 6b033b8).

Does scipy.stats.bootstrap (BCa) cover better than the workflow's own percentile
bootstrap over 16 spatial blocks? (issue 18 item 7)

A synthetic run whose answer is known: 16 blocks of particles, block b with its own
diffusivity D_b (lognormal, spread ``--spread``: the blocks of a sheared pack differ)
and weight w_b (its particle count, +-20 %), block MSD curves 4 D_b t. The relaxation
time is where the weighted mean curve reaches the level L, tau = L / (4 D-bar); its
true value uses the population mean of D. For ``--trials`` such runs, the 95 %
interval of tau from

- ``statistics.crossing_time_with_ci``: the workflow's percentile bootstrap, 1000
  block resamples;
- ``scipy.stats.bootstrap`` on the same blocks (paired values and weights), 1000
  resamples, methods percentile, basic and BCa,

and how often each interval holds the truth (coverage: 0.95 is right), its median
width relative to tau, and the time per interval. Prints a table, asserts nothing.

Run:  .venv/bin/python studies/bootstrap_coverage.py [--trials 400]
"""

import argparse
import time

import numpy as np
from scipy import stats

from analysis.common.statistics import crossing_time_with_ci

N_BLOCKS, LEVEL, N_BOOT = 16, 1.0, 1000
LAGS = np.arange(0, 2001, dtype=float)


def synthetic_run(rng, spread: float):
    """(block curves, block weights) of one run: curves 4 D_b t, D_b lognormal."""
    d = rng.lognormal(0.0, spread, N_BLOCKS) * 1e-3
    w = rng.integers(50, 76, N_BLOCKS).astype(float)
    return 4 * d[:, None] * LAGS[None, :], w, d


def tau_of(d, w, axis=-1):
    """The crossing time of the weighted mean of curves 4 D t (vectorised over resamples)."""
    return LEVEL / (4 * np.sum(w * d, axis=axis) / np.sum(w, axis=axis))


def scipy_interval(d, w, method: str, seed: int):
    res = stats.bootstrap((d, w), tau_of, paired=True, vectorized=True, n_resamples=N_BOOT,
                          method=method, confidence_level=0.95, random_state=seed)
    return res.confidence_interval.low, res.confidence_interval.high


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=400)
    parser.add_argument("--spread", type=float, default=0.6)
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    truth = LEVEL / (4 * 1e-3 * np.exp(args.spread**2 / 2))  # E[D] of the lognormal
    methods = ("workflow percentile", "scipy percentile", "scipy basic", "scipy BCa")
    hits = {m: 0 for m in methods}
    widths = {m: [] for m in methods}
    seconds = {m: 0.0 for m in methods}
    for trial in range(args.trials):
        curves, w, d = synthetic_run(rng, args.spread)
        tau = tau_of(d, w)
        for m in methods:
            start = time.perf_counter()
            if m == "workflow percentile":
                out = crossing_time_with_ci(LAGS, np.average(curves, axis=0, weights=w),
                                            curves, w, LEVEL, rising=True, seed=trial)
                lo, hi = out["lo"], out["hi"]
            else:
                lo, hi = scipy_interval(d, w, m.split()[1], trial)
            seconds[m] += time.perf_counter() - start
            hits[m] += lo <= truth <= hi
            widths[m].append((hi - lo) / tau)
    print(f"{args.trials} synthetic runs of {N_BLOCKS} blocks, lognormal spread "
          f"{args.spread}; 95% intervals of the crossing time, {N_BOOT} resamples")
    print(f"{'method':22s} {'coverage':>9s} {'median width/tau':>17s} {'ms/interval':>12s}")
    se = np.sqrt(0.95 * 0.05 / args.trials)
    for m in methods:
        print(f"{m:22s} {hits[m] / args.trials:9.3f} {np.median(widths[m]):17.3f} "
              f"{1e3 * seconds[m] / args.trials:12.2f}")
    print(f"(coverage standard error at 0.95: {se:.3f})")


if __name__ == "__main__":
    main()
