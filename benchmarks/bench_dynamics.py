"""Time and peak memory of the dynamics analysis at the paper's size, N = 1e4 mobile
particles x T = 1e3 stroboscopic frames, on one core; and the scaling in T.

Feeds: the timings in correlations.py's docstring; docs/testing.md.

    .venv/bin/python benchmarks/bench_dynamics.py [--quick]

Prints figures, asserts nothing. The self-overlap's numba kernel is compiled (or loaded
from numba's on-disk cache) by a warm-up call before anything is timed; the time of a
fresh compile, without the cache, is printed separately. Wall time and CPU time are both printed (on a shared
machine CPU time is the steadier figure). Peak memory is the tracemalloc peak of the
call (numpy's buffers are traced; inputs excluded) from a second, traced run of the
same call: tracemalloc's allocation hooks double the time of the self-overlap's many
small allocations, and resident-set deltas miss memory the allocator reuses. BLAS is
pinned to one thread.

Synthetic trajectories, because the cost of the self-overlap depends on the motion:
- caged: Ornstein-Uhlenbeck rattling in a cage, TMSD plateau 1e-3 cm^2 (glass zone);
- diffusive: Brownian, D = 1e-3 cm^2/cycle (TMSD reaches 0.1 d_s^2 after 25 cycles);
- fast: Brownian, D = 0.025 cm^2/cycle (TMSD(1) = 0.1 d_s^2).
Voronoi persistence needs one tessellation per frame: the per-frame cost is measured
on a few frames and extrapolated to T (labelled), the persistence count itself runs
on the full T x N array of set hashes.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402

from analysis.dynamics import correlations as dy  # noqa: E402
from analysis.dynamics.d2min import d2min  # noqa: E402
from analysis.dynamics.voronoi import neighbour_set_hashes  # noqa: E402

BOX = 120.0  # cm, the paper's box


def measure(fn, *args, **kwargs):
    """(result, wall s, cpu s, peak MB) of a call: timed untraced, then run again
    under tracemalloc for the peak."""
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    tracemalloc.start()
    fn(*args, **kwargs)
    peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    return out, wall, cpu, peak


def report(label, wall, cpu, peak, note=""):
    print(f"  {label:44s} wall {wall:7.2f} s  cpu {cpu:7.2f} s  peak {peak:7.0f} MB  {note}")


def packing(n, rng):
    """n disk centres on a jittered triangular lattice filling the box (~1.13 cm apart)."""
    side = int(np.ceil(np.sqrt(n / 0.866)))
    a = BOX / side
    i, j = np.meshgrid(np.arange(side), np.arange(side), indexing="ij")
    xy = np.stack([(i + 0.5 * (j % 2)) * a, j * a * 0.866], axis=-1).reshape(-1, 2)[:n]
    return xy + rng.uniform(-0.05, 0.05, xy.shape) * a


def trajectory(kind, T, N, rng):
    start = packing(N, rng)
    if kind == "caged":
        phi, s = 0.3, np.sqrt(1e-3 / 4)
        x = np.empty((T, N, 2))
        x[0] = rng.normal(0, s, (N, 2))
        for k in range(1, T):
            x[k] = phi * x[k - 1] + rng.normal(0, s * np.sqrt(1 - phi ** 2), (N, 2))
        return start + x
    D = {"diffusive": 1e-3, "fast": 0.025}[kind]
    steps = rng.normal(0, np.sqrt(2 * D), (T, N, 2))
    steps[0] = 0
    return start + np.cumsum(steps, axis=0)


def wall_ring(n_per_side):
    s = np.linspace(-1.0, BOX + 1.0, n_per_side)
    return np.concatenate([np.c_[s, np.full_like(s, -1.0)], np.c_[s, np.full_like(s, BOX + 1)],
                           np.c_[np.full_like(s, -1.0), s], np.c_[np.full_like(s, BOX + 1), s]])


def synthetic_hashes(T, N, rng, rate=0.02, states=3):
    """Piecewise-constant labels: each particle switches, at rate ``rate`` a frame,
    between ``states`` neighbour sets (so it also returns to earlier ones)."""
    switch = rng.random((T, N)) < rate
    return (np.cumsum(switch, axis=0) % states).astype(np.uint64)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 2000, T = 250 (a smoke run)")
    opts = parser.parse_args()
    N, T = (2000, 250) if opts.quick else (10_000, 1000)
    rng = np.random.default_rng(0)
    print(f"dynamics benchmark: N = {N} mobile particles, T = {T} frames, one core")
    tiny = rng.normal(0, 0.1, (8, 4, 2))
    wall = time.perf_counter()
    dy.self_overlap(tiny)
    print(f"  self-overlap kernel, first call (compile or cache load)   wall "
          f"{time.perf_counter() - wall:6.2f} s")
    fresh = numba.njit(cache=False, nogil=True)(dy._overlap_counts.py_func)
    wall = time.perf_counter()
    fresh(tiny, np.arange(4), np.array([0, 4]), 0.09, 32, 64)
    print(f"  self-overlap kernel, fresh JIT compile (numba {numba.__version__})   wall "
          f"{time.perf_counter() - wall:6.2f} s  (once per machine with the cache)")

    totals = {}
    for kind in ("caged", "diffusive", "fast"):
        x = trajectory(kind, T, N, rng)
        blocks = dy.spatial_blocks(x[0])
        rotation = np.cumsum(rng.normal(0, 0.1, (T, N)), axis=0)
        print(f"{kind}:")
        _, w1, c1, p1 = measure(dy.msd, x, blocks)
        report("TMSD (FFT, per block)", w1, c1, p1)
        _, w2, c2, p2 = measure(dy.msd, rotation, blocks)
        report("RMSD (FFT, per block)", w2, c2, p2)
        _, w3, c3, p3 = measure(dy.self_overlap, x, dy.OVERLAP_A, blocks)
        report("Q_s + chi4 (all origins, exact)", w3, c3, p3)
        totals[kind] = (w1 + w2 + w3, c1 + c2 + c3)
        print(f"  {'MSDs + Q_s/chi4 together':44s} wall {totals[kind][0]:7.2f} s  "
              f"cpu {totals[kind][1]:7.2f} s")

    print("scaling in T (N fixed):")
    for kind in ("caged", "diffusive"):
        for t_len in (T // 4, T // 2, T):
            x = trajectory(kind, t_len, N, rng)
            blocks = dy.spatial_blocks(x[0])
            _, wm, cm, pm = measure(dy.msd, x, blocks)
            _, wq, cq, pq = measure(dy.self_overlap, x, dy.OVERLAP_A, blocks)
            print(f"  {kind:9s} T = {t_len:5d}   TMSD cpu {cm:6.2f} s ({pm:5.0f} MB)   "
                  f"Q_s/chi4 cpu {cq:6.2f} s ({pq:5.0f} MB)")

    print("Voronoi persistence (radical tessellation, walls as generators):")
    walls = wall_ring(int(BOX) + 3)
    n_frames = 10
    x = trajectory("diffusive", n_frames, N, rng)
    positions = np.concatenate([x, np.broadcast_to(walls, (n_frames,) + walls.shape)], axis=1)
    radii = np.r_[rng.choice([0.5, 0.7], N, p=[2 / 3, 1 / 3]), np.full(len(walls), 0.5)]
    _, wv, cv, pv = measure(neighbour_set_hashes, positions, radii, np.arange(N))
    report(f"tessellation + set hashes, {n_frames} frames", wv, cv, pv,
           f"({len(radii)} generators, {1e3 * wv / n_frames:.1f} ms/frame)")
    report(f"  extrapolated to T = {T} frames", wv * T / n_frames, cv * T / n_frames, pv,
           "EXTRAPOLATED")
    labels = synthetic_hashes(T, N, rng)
    _, wl, cl, pl = measure(dy.label_persistence, labels, dy.spatial_blocks(x[0]))
    report(f"persistence count, full {T} x {N} hashes", wl, cl, pl)

    print("contact persistence (2 contacts per particle per frame, 2% break a frame):")
    pairs = np.sort(rng.integers(0, N, (2 * N, 2)), axis=1)
    alive = np.cumsum(rng.random((T, 2 * N)) < 0.02, axis=0) % 2 == 0
    frame, which = np.nonzero(alive)
    _, wc, cc, pc = measure(dy.contact_persistence, pairs[which, 0], pairs[which, 1], frame, T,
                            np.zeros(N, np.int64))
    report(f"{frame.size:.2e} records", wc, cc, pc)

    print("D2min (cutoff 2.0 d_s, all atoms):")
    ref = np.concatenate([packing(N, rng), walls])
    cur = ref + rng.normal(0, 0.01, ref.shape)
    _, wd, cd, pd = measure(d2min, ref, cur)
    report(f"one frame pair, {len(ref)} atoms", wd, cd, pd)

    per_run = wv * T / n_frames + wl + wc + 2 * wd
    print("per-run dynamics analysis (wall time; Voronoi extrapolated):")
    for kind, (wall, _) in totals.items():
        total = wall + per_run
        atom_steps = N * T * 50_000   # paper: 50,000 steps a cycle
        print(f"  {kind:9s} {total:7.1f} s; under 10% of the engine time while the engine "
              f"runs below {atom_steps / (10 * total):.2e} atom-steps/s")


if __name__ == "__main__":
    main()
