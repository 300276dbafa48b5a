"""Throughput and peak memory of the streaming constraint reduction.

Feeds: docs/testing.md (the constraint reduction's throughput and memory at the paper's
    size).

Synthetic window of the paper's size: 10^4 mobile + 10^3 wall atoms, 2 x 10^4
mobile-mobile contacts (plus 5% wall contacts, which the reduction filters out), S =
100 samples per cycle, records in a fixed shuffled (engine-like) order, each contact
flickering off at 2% of the samples and sliding at about 1/6 of them. Timed: the
whole reduction (states, per-sample Z and C, eta, C-bar^ij, C-bar^i, force and
C-bar^i PDFs) i.e. ``ConstraintReducer.feed`` over every chunk plus ``finalize``;
generating the synthetic chunks is not timed. Peak memory: tracemalloc peak (numpy
reports its buffers) of a second, traced pass, during feed and finalize only: the
chunk being fed, the reducer's state and its temporaries, not the generator's.

Run: .venv/bin/python benchmarks/bench_constraints.py [cycles ...]
(default 5 10 20). Prints figures, asserts nothing.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402

import numpy as np  # noqa: E402

from analysis.constraints.reduction import ConstraintReducer  # noqa: E402
from analysis.store.netcdf import ContactFrames  # noqa: E402

N_MOBILE, N_WALL = 10_000, 1_000
N_CONTACTS, WALL_SHARE = 20_000, 0.05
S = 100
MU = 0.1


def synthetic_pairs(rng):
    n_wall_contacts = int(N_CONTACTS * WALL_SHARE)
    i = rng.integers(0, N_MOBILE - 1, 2 * N_CONTACTS)
    j = rng.integers(i + 1, N_MOBILE)
    pairs = np.unique(np.c_[i, j], axis=0)[:N_CONTACTS]
    walls = np.c_[rng.integers(0, N_MOBILE, n_wall_contacts),
                  rng.integers(N_MOBILE, N_MOBILE + N_WALL, n_wall_contacts)]
    pairs = np.unique(np.r_[pairs, walls], axis=0)
    return pairs[rng.permutation(len(pairs))]


def chunks(cycles, chunk_samples, seed=0):
    """ContactFrames of ``chunk_samples`` samples over cycles * S + 1 samples."""
    rng = np.random.default_rng(seed)
    pairs = synthetic_pairs(rng)
    n_samples = cycles * S + 1
    for s0 in range(0, n_samples, chunk_samples):
        s1 = min(s0 + chunk_samples, n_samples)
        on = rng.random((s1 - s0, len(pairs))) >= 0.02
        sample = np.repeat(np.arange(s0, s1, dtype=np.int32), on.sum(axis=1))
        idx = np.nonzero(on)[1]
        del on
        fn = rng.uniform(0.5e5, 1.5e5, idx.size)
        ft = np.minimum(fn * (MU * 1.2) * rng.random(idx.size), MU * fn)
        i, j = pairs[idx, 0].astype(np.int32), pairs[idx, 1].astype(np.int32)
        del idx
        yield ContactFrames(start=s0, stop=s1, frame=sample, i=i, j=j, fn=fn, ft=ft)
        del i, j, fn, ft, sample


def run(cycles, chunk_samples, trace=False):
    wall = np.r_[np.zeros(N_MOBILE, bool), np.ones(N_WALL, bool)]
    times = np.arange(cycles * S + 1) / S
    reducer = ConstraintReducer(wall, MU, S, times)
    records, seconds, peak, final_peak = 0, 0.0, 0, 0
    if trace:
        tracemalloc.start()
    for chunk in chunks(cycles, chunk_samples):
        records += chunk.i.size
        if trace:  # the generator's own temporaries are not the reducer's
            tracemalloc.reset_peak()
        t = time.perf_counter()
        reducer.feed(chunk)
        seconds += time.perf_counter() - t
        if trace:
            peak = max(peak, tracemalloc.get_traced_memory()[1])
        del chunk
    if trace:
        tracemalloc.reset_peak()
    t = time.perf_counter()
    ds = reducer.finalize()
    seconds += time.perf_counter() - t
    if trace:
        final_peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return records, seconds, (peak, final_peak), ds


def main(cycle_counts):
    print(f"{N_MOBILE} mobile + {N_WALL} wall atoms, {N_CONTACTS} contacts "
          f"(+{WALL_SHARE:.0%} wall), S = {S}, mu = {MU}, numpy {np.__version__}")
    print(f"{'cycles':>6} {'chunk':>6} {'records':>11} {'seconds':>8} {'records/s':>10} "
          f"{'feed MiB':>9} {'final MiB':>9} {'output MiB':>10}")
    for chunk_samples in (S, 10):
        for cycles in cycle_counts:
            records, seconds, _, _ = run(cycles, chunk_samples)
            _, _, (peak, final_peak), ds = run(cycles, chunk_samples, trace=True)
            out = ds.nbytes / 2**20
            print(f"{cycles:>6} {chunk_samples:>6} {records:>11.3e} {seconds:>8.2f} "
                  f"{records / seconds:>10.3e} {peak / 2**20:>9.1f} "
                  f"{final_peak / 2**20:>9.1f} {out:>10.1f}")
    print("feed MiB: peak while feeding (the chunk, one cycle of records, the rows kept "
          "so far at 10 bytes per contact and cycle); final MiB: peak of finalize, which "
          "builds the output Dataset ('output MiB', proportional to the cycles).")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [5, 10, 20])
