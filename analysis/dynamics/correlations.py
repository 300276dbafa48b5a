"""The exact kernels of the long-time dynamics of the stroboscopic trajectory, on
every lag and origin: mean squared displacements, self-overlap and chi4, Voronoi and
contact persistence, and the spatial blocks of their bootstrap. The observables of
``analysis.dynamics.observables`` call them in the exact pass (``exact``).

Conventions shared by every function here:

- Time is counted in shear cycles; trajectories are stroboscopic, frame k at cycle
  t0 + k, and lags are the integers t = 0 .. T-1.
- Every time-correlation function is averaged over **all** time origins t0 = 0 .. T-1-t
  of the run, so lag t averages T - t origins.
- Only mobile particles are observed (wall particles are neighbours in the Voronoi
  tessellation, nothing else).
- ``blocks`` (optional) labels each particle with a spatial block 0 .. n_blocks-1
  (``spatial_blocks``). A function given blocks returns one curve per block, shape
  (n_blocks, T), instead of the overall curve (T,); the overall curve is the mean of the
  block curves weighted by what each block averages over. The per-block curves feed
  the cluster bootstrap of ``analysis.common.statistics``.
"""

import numba
import numpy as np
import scipy.fft

from analysis.dynamics.voronoi import neighbour_set_hashes

OVERLAP_A = 0.3    # cm, 0.3 d_s: self-overlap threshold (paper)
TMSD_LEVEL = 0.1   # cm^2, 0.1 d_s^2: tau_TMSD threshold (paper)
CAGE = 0.01        # cm^2, (0.1 d_s)^2: a caged run's late TMSD stays below it
SLOPE_DECADES = 1.0  # the long-time slopes' fit: the last decade of lags
BLOCK_GRID = 4     # bootstrap blocks: a BLOCK_GRID x BLOCK_GRID grid over the pack


def _blocks(blocks, n: int) -> tuple[np.ndarray, int]:
    """Block labels of n particles (all 0 when none are given) and their number."""
    if blocks is None:
        return np.zeros(n, dtype=np.int64), 1
    blocks = np.asarray(blocks, dtype=np.int64)
    return blocks, int(blocks.max()) + 1 if blocks.size else 1


def _out(curves: np.ndarray, blocks):
    """Per-block curves if blocks were given, else the single overall curve."""
    return curves[0] if blocks is None else curves


def spatial_blocks(xy: np.ndarray, grid: int = BLOCK_GRID) -> np.ndarray:
    """Block label of each particle: the cell of a ``grid`` x ``grid`` grid over the
    bounding box of ``xy`` (n, 2) that holds it, relabelled 0 .. n_blocks-1 over the
    non-empty cells (row-major order).

    Used with the positions of the first frame: a block is a fixed set of particles
    that started close together, the unit of the cluster bootstrap. The default 4 x 4
    grid makes 16 blocks of 30 cm (~600 particles) in the paper's 120 cm box. The
    bootstrap assumes blocks are nearly independent, i.e. that correlated regions of
    the displacement field are smaller than a block; where they are not (a shear band
    across the pack), the intervals come out too narrow.
    """
    xy = np.asarray(xy, dtype=np.float64)
    lo, span = xy.min(axis=0), np.ptp(xy, axis=0)
    cell = np.floor((xy - lo) / np.where(span > 0, span, 1.0) * grid).astype(np.int64)
    cell = np.clip(cell, 0, grid - 1)
    return np.unique(cell[:, 1] * grid + cell[:, 0], return_inverse=True)[1]


def msd(x: np.ndarray, blocks=None, chunk: int = 1024) -> np.ndarray:
    """Mean squared displacement over all time origins, by FFT.

    MSD(t) = < |x_i(t0 + t) - x_i(t0)|^2 >_{i, t0}, for ``x`` (T, N, d) positions
    (unwrapped; the TMSD, cm^2) or (T, N) angles (integrated rotation; the RMSD, rad^2).
    Per particle and component, with the trajectory shifted to start at 0 (exact for
    any float input, and it keeps the terms small), the sum over origins is
    S1(t) - 2 S2(t) (Calandrini et al. 2011, nMOLDYN): S1(t) = sum_{k<T-t} x_{k+t}^2 +
    x_k^2 from cumulative sums, S2(t) = sum_k x_k x_{k+t} the autocorrelation, by a real
    FFT zero-padded to >= 2T - 1 (no wrap-around). Power spectra are summed over the
    particles of a block before the inverse transform, so the cost is one forward FFT
    per particle and component: O(N d T log T) time, float64 throughout; memory
    O(chunk d T) besides ``x``. Round-off can leave -1e-16-level values where the MSD
    is zero; they are clipped to 0.
    """
    x = np.asarray(x, dtype=np.float64)
    x = x[:, :, None] if x.ndim == 2 else x
    T, N, _ = x.shape
    labels, n_blocks = _blocks(blocks, N)
    nfft = scipy.fft.next_fast_len(2 * T - 1, real=True)
    squares = np.zeros((T, n_blocks))
    power = np.zeros((nfft // 2 + 1, n_blocks))
    for start in range(0, N, chunk):
        part = x[:, start:start + chunk] - x[:1, start:start + chunk]
        members = np.eye(n_blocks)[labels[start:start + chunk]]        # (n, n_blocks)
        squares += np.einsum("tnd,tnd->tn", part, part) @ members
        spectrum = scipy.fft.rfft(part, n=nfft, axis=0)
        power += (spectrum.real ** 2 + spectrum.imag ** 2).sum(axis=2) @ members
    lag = np.arange(T)
    cum = np.concatenate([np.zeros((1, n_blocks)), np.cumsum(squares, axis=0)])
    s1 = cum[T] - cum[lag] + cum[T - lag]
    s2 = scipy.fft.irfft(power, n=nfft, axis=0)[:T]
    total = np.maximum(s1 - 2.0 * s2, 0.0)
    total[0] = 0.0
    counts = np.bincount(labels, minlength=n_blocks)[:, None] * (T - lag)[None, :]
    return _out(total.T / counts, blocks)


def zero_floor(x: np.ndarray) -> float:
    """The MSD below which a curve is indistinguishable from no motion at the stored
    precision of ``x``: d (eps |x|_max)^2, a displacement of one unit in the last place
    in each of the d components. ``analysis.common.statistics.slope_with_ci`` calls a curve
    that never exceeds it identically zero."""
    x = np.asarray(x)
    dims = x.shape[2] if x.ndim == 3 else 1
    return precision_floor(np.abs(x).max(), dims, x.dtype) if x.size else 0.0


def precision_floor(largest: float, dims: int, dtype=np.float64) -> float:
    """``zero_floor`` of coordinates whose largest magnitude is ``largest``."""
    eps = np.finfo(dtype).eps if np.issubdtype(dtype, np.floating) else 0.0
    return float(dims * (eps * largest) ** 2)


def check_one_cycle_apart(time: np.ndarray, source: str = "traj.nc") -> None:
    """The analyses' frames are stroboscopic, one a cycle: refuse any other spacing."""
    if time.size > 1 and not np.allclose(np.diff(time), 1.0):
        raise ValueError(f"{source}: frames must be one cycle apart (consecutive integer "
                         f"times); got time steps {np.unique(np.diff(time))}")


@numba.njit(cache=True, nogil=True)
def _overlap_counts(x, order, block_start, a2, tile, chunk):
    """Kernel of ``self_overlap``: (hits (n_blocks, T), squares (T,)), int64.

    ``order`` lists the particles block by block, block b being
    order[block_start[b]:block_start[b + 1]]. count[t0, t] (all particles) is kept as
    a difference array over t, where a run of hits (a row or tile pair within a) costs
    two updates, plus an array of the pairs evaluated one by one.
    """
    T, N, d = x.shape
    n_blocks = block_start.size - 1
    n_tiles = (T + tile - 1) // tile
    diff = np.zeros((T, T + 1), np.int32)      # runs of hits: count[t0, t] =
    single = np.zeros((T, T), np.int32)        # cumsum over t of diff[t0] + single[t0, t]
    inside = np.zeros((n_tiles, n_tiles), np.int64)
    column = np.zeros(T, np.int64)             # sum over t0 of count[t0, t], so far
    hits = np.zeros((n_blocks, T), np.int64)
    buf = np.empty((chunk, d, T))
    lo = np.empty((n_tiles, d))
    hi = np.empty((n_tiles, d))
    for b in range(n_blocks):
        inside[:] = 0
        for c0 in range(block_start[b], block_start[b + 1], chunk):
            m = min(chunk, block_start[b + 1] - c0)
            for t in range(T):                 # gather a chunk of trajectories
                for k in range(m):
                    for c in range(d):
                        buf[k, c, t] = x[t, order[c0 + k], c]
            for k in range(m):
                p = buf[k]
                for I in range(n_tiles):
                    s = I * tile
                    for c in range(d):
                        lo[I, c] = p[c, s]
                        hi[I, c] = p[c, s]
                    for t in range(s + 1, min(T, s + tile)):
                        for c in range(d):
                            lo[I, c] = min(lo[I, c], p[c, t])
                            hi[I, c] = max(hi[I, c], p[c, t])
                for I in range(n_tiles):
                    s0, e0 = I * tile, min(T, I * tile + tile)
                    for J in range(I, n_tiles):
                        s1, e1 = J * tile, min(T, J * tile + tile)
                        near = 0.0
                        far = 0.0
                        for c in range(d):
                            gap = max(max(lo[J, c] - hi[I, c], lo[I, c] - hi[J, c]), 0.0)
                            span = max(hi[J, c] - lo[I, c], hi[I, c] - lo[J, c])
                            near += gap * gap
                            far += span * span
                        if near >= a2:
                            continue
                        if far < a2 and I != J:
                            inside[I, J] += 1
                            continue
                        for t0 in range(s0, e0):   # mixed: bound each row, then pairs
                            first = max(s1, t0)
                            near = 0.0
                            far = 0.0
                            for c in range(d):
                                gap = max(max(lo[J, c] - p[c, t0], p[c, t0] - hi[J, c]), 0.0)
                                span = max(hi[J, c] - p[c, t0], p[c, t0] - lo[J, c])
                                near += gap * gap
                                far += span * span
                            if near >= a2:
                                continue
                            if far < a2:
                                diff[t0, first - t0] += 1
                                diff[t0, e1 - t0] -= 1
                                continue
                            row = single[t0, first - t0:e1 - t0]
                            if d == 2:             # branch-free, vectorisable
                                x0, y0 = p[0, t0], p[1, t0]
                                for u in range(e1 - first):
                                    dx = p[0, first + u] - x0
                                    dy = p[1, first + u] - y0
                                    row[u] += dx * dx + dy * dy < a2
                            else:
                                for u in range(e1 - first):
                                    d2 = 0.0
                                    for c in range(d):
                                        dx = p[c, first + u] - p[c, t0]
                                        d2 += dx * dx
                                    row[u] += d2 < a2
        for I in range(n_tiles):               # this block's tile pairs entirely within a
            for J in range(I + 1, n_tiles):
                n = inside[I, J]
                if n:
                    s1, e1 = J * tile, min(T, J * tile + tile)
                    for t0 in range(I * tile, min(T, I * tile + tile)):
                        diff[t0, s1 - t0] += n
                        diff[t0, e1 - t0] -= n
        previous = column.copy()
        column[:] = 0
        for t0 in range(T):
            run = 0
            for t in range(T - t0):
                run += diff[t0, t]
                column[t] += run + single[t0, t]
        hits[b] = column - previous
    squares = np.zeros(T, np.int64)
    for t0 in range(T):
        run = 0
        for t in range(T - t0):
            run += diff[t0, t]
            n = run + single[t0, t]
            squares[t] += n * n
    return hits, squares


def self_overlap(x: np.ndarray, a: float = OVERLAP_A, blocks=None, block: int = 32,
                 chunk: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """Self-overlap Q_s(t) and its dynamic susceptibility chi4(t).

    Q(t0, t) = (1/N) sum_i Theta(a - |x_i(t0 + t) - x_i(t0)|) (strictly closer than a) is
    the per-origin overlap of the N particles of ``x`` (T, N, d); Q_s(t) = <Q(t0, t)>_t0
    and chi4(t) = N Var_t0 Q(t0, t), the population variance (ddof = 0) over the T - t
    origins. chi4 is over all particles whatever ``blocks`` says.

    Exact, with pruning, in a compiled (numba) kernel, ``_overlap_counts``: time is cut
    into tiles of ``block`` frames; for a particle and a pair of tiles the bounding
    boxes of its positions in the two tiles bound every pair distance from below and
    above. Tile pairs entirely beyond ``a`` contribute nothing, those entirely within
    ``a`` are counted per tile pair and spread over their frame pairs once per spatial
    block. In the remaining "mixed" tiles each origin frame is bounded against the
    other tile's box the same way (a whole row beyond or within ``a``), and only the
    rows still undecided are evaluated pair by pair. The bounds are computed with the
    same floating-point operations as the distances, so pruning never changes a
    result. The integer count N Q(t0, t) is accumulated in int32: runs of hits in a
    (T, T + 1) difference array over t (two updates a run), single pairs in a (T, T)
    array; per-block sums over origins are taken from them after each block
    (particles are visited block by block, gathered ``chunk`` at a time). Cost: O(N T^2 / block^2) for the tile bounds,
    O(block) per mixed tile pair for the row bounds, plus the undecided pairs, plus
    O(n_blocks T^2) for the sums. The pair loop is branch-free for d = 2 (one int32
    add per pair into a second (T, T) array), so LLVM vectorises it. On one core for
    N = 1e4, T = 1e3 (benchmarks/bench_dynamics.py): 0.3 s caged, 1.2 s fast and 2.1 s
    slow diffusion (the numpy version this replaced took 1.4, 7 and 13 s), growing as
    T^1.1 (caged) to T^1.6 (diffusing). The first call on a new machine compiles the
    kernel (~5 s, reported by the benchmark); numba caches it on disk (``cache=True``).
    Memory: a float64 ``x`` (a copy only if it is not one), two (T, T) int32 arrays
    (8 MB at T = 1e3) and ``chunk`` trajectories.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    T, N, d = x.shape
    labels, n_blocks = _blocks(blocks, N)
    order = np.argsort(labels, kind="stable")
    block_start = np.searchsorted(labels[order], np.arange(n_blocks + 1))
    hits, s2 = _overlap_counts(x, order, block_start, float(a) * float(a), int(block),
                               int(chunk))
    # integer sums: the variance below is exact up to its final division (int64 holds
    # n S2 for T N < 3e9)
    s1 = hits.sum(axis=0)
    origins = T - np.arange(T)
    chi4 = (origins * s2 - s1 * s1) / (origins.astype(np.float64) ** 2 * N)
    members = np.bincount(labels, minlength=n_blocks)[:, None]
    return _out(hits / (members * origins), blocks), chi4


def _run_pair_lag_counts(same_key: np.ndarray, start: np.ndarray, stop: np.ndarray,
                         run_block: np.ndarray, n_blocks: int, n_frames: int,
                         max_pairs: int = 1 << 22) -> np.ndarray:
    """sum over keys of the autocorrelation of the key's presence, per block and lag.

    Runs are maximal intervals [start, stop) of frames in which a key (a contact, or a
    particle with a given neighbour set) is present, sorted by key then start;
    ``same_key[r]`` says that run r has the key of run r - 1. For every ordered pair of
    runs p <= q of one key, the number of frame pairs (k, k + t), k in run p and k + t in
    run q, is a trapezoid in t, f(t) = R(t - b0 + a1) - R(t - b0 + a0) - R(t - b1 + a1) +
    R(t - b1 + a0) with R(s) = max(s, 0), [a0, a1) and [b0, b1) the two runs: four point
    masses in the second difference of the result, which two cumulative sums turn back
    into counts. Exact integer counts in O(R + P) for R runs and P same-key run pairs
    (P = R when no key comes back), pairs generated in chunks of ``max_pairs``.
    Returns int64 (n_blocks, n_frames).
    """
    T, width = n_frames, 2 * n_frames + 2   # second-difference index s + T, s in [1-T, T+1]
    n_runs = len(start)
    key_start = np.flatnonzero(~same_key)
    key_stop = np.r_[key_start[1:], n_runs]
    partners = key_stop[np.cumsum(~same_key) - 1] - np.arange(n_runs)   # runs q >= p
    ends = np.cumsum(partners)
    total = int(ends[-1]) if n_runs else 0
    cuts = np.searchsorted(ends, np.arange(max_pairs, total, max_pairs))
    cuts = np.unique(np.r_[0, cuts, n_runs])
    plus = np.zeros(n_blocks * width, dtype=np.int64)
    minus = np.zeros(n_blocks * width, dtype=np.int64)
    for p0, p1 in zip(cuts[:-1], cuts[1:]):
        c = partners[p0:p1]
        p = np.repeat(np.arange(p0, p1), c)
        q = p + np.arange(p.size) - np.repeat(np.cumsum(c) - c, c)
        base = run_block[p] * width + T + 1
        a0, a1, b0, b1 = start[p], stop[p], start[q], stop[q]
        plus += np.bincount(base + b0 - a1, minlength=plus.size)
        plus += np.bincount(base + b1 - a0, minlength=plus.size)
        minus += np.bincount(base + b0 - a0, minlength=plus.size)
        minus += np.bincount(base + b1 - a1, minlength=plus.size)
    second = (plus - minus).reshape(n_blocks, width)
    return np.cumsum(np.cumsum(second, axis=1), axis=1)[:, T:2 * T]


def label_persistence(labels: np.ndarray, blocks=None, returns: bool = False) -> np.ndarray:
    """Probability that a particle's label has survived from t0 to t0 + t.

    Survival (the default, the paper's "is still in the same cell"): P(t) =
    < 1[L_i(t0) = L_i(t0 + 1) = ... = L_i(t0 + t)] >_{i, t0}. With ``returns`` the
    label need only be equal at the two ends, < 1[L_i(t0 + t) == L_i(t0)] >, so a label
    that comes back counts again. ``labels`` (T, N) of any integer type; with
    neighbour-set hashes as labels this is the Voronoi persistence. Exact and fast
    whatever the length of the run: the labels are cut into runs of constant value
    and the count of surviving pairs per lag comes from the runs (each its own key:
    ``_run_pair_lag_counts``); O(N T), plus, with ``returns``, the number of pairs of
    runs where a particle returns to an earlier label.
    """
    labels = np.asarray(labels)
    T, N = labels.shape
    block_of, n_blocks = _blocks(blocks, N)
    by_particle = labels.T
    change = np.ones((N, T), dtype=bool)
    change[:, 1:] = by_particle[:, 1:] != by_particle[:, :-1]
    particle, start = np.nonzero(change)
    last = np.r_[particle[1:] != particle[:-1], True]
    stop = np.where(last, T, np.r_[start[1:], 0])
    value = by_particle[particle, start]
    order = np.lexsort((start, value, particle))
    particle, value, start, stop = particle[order], value[order], start[order], stop[order]
    same = np.r_[False, (particle[1:] == particle[:-1]) & (value[1:] == value[:-1])]
    same &= returns  # survival: a run is never the same key as an earlier one
    equal = _run_pair_lag_counts(same, start, stop, block_of[particle], n_blocks, T)
    members = np.bincount(block_of, minlength=n_blocks)[:, None]
    return _out(equal / (members * (T - np.arange(T))), blocks)


def voronoi_hashes(positions: np.ndarray, radii: np.ndarray, mobile: np.ndarray) -> np.ndarray:
    """(T, n_mobile) hashes of the mobile particles' radical Voronoi neighbour sets.

    ``positions`` (T, n, 2) of all atoms, ``radii`` (n,), ``mobile`` (n,) bool. All atoms,
    wall particles included, generate the tessellation (``analysis.dynamics.voronoi``);
    only mobile particles are observed. Sets are compared by 64-bit hashes. Cost: one
    tessellation per frame, O(T n log n).
    """
    return neighbour_set_hashes(np.asarray(positions, dtype=np.float64), radii,
                                np.flatnonzero(mobile))


def voronoi_persistence(positions: np.ndarray, radii: np.ndarray, mobile: np.ndarray,
                        blocks=None, returns: bool = False) -> np.ndarray:
    """Voronoi persistence P_vor(t): the fraction of mobile particles whose radical
    Voronoi neighbour set has not changed from t0 to t0 + t (with ``returns``: is the
    same at t0 + t as at t0), averaged over origins.

    ``positions`` (T, n, 2) of all atoms, ``radii`` (n,), ``mobile`` (n,) bool. All atoms,
    wall particles included, generate the tessellation (``analysis.dynamics.voronoi``); only
    mobile particles are observed, and ``blocks`` labels those. Sets are compared by
    64-bit hashes. Cost: one tessellation per frame (O(T n log n), the dominant term)
    plus ``label_persistence``.
    """
    return label_persistence(voronoi_hashes(positions, radii, mobile), blocks, returns)


def contact_persistence(i: np.ndarray, j: np.ndarray, frame: np.ndarray, n_frames: int,
                        atom_blocks=None, returns: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Contact persistence P_cont(t): of the contacts present at t0, the fraction still
    intact at t0 + t, i.e. present at every frame t0 .. t0 + t (the paper's tau_cont,
    "the time for a particle to disconnect from a neighbor"). With ``returns``: the
    fraction present at t0 + t, a contact that broke and re-formed counting again.

    Contacts are the records (i, j, frame) given, a pair being the same contact when
    its (i, j) is (the caller selects mobile-mobile pairs). Pooled over origins:
    P_cont(t) = sum_t0 |C(t0) & C(t0 + t)| / sum_t0 |C(t0)| over t0 = 0 .. T-1-t, so every
    contact present at an origin weighs the same (the number of contacts barely changes
    between frames, and the ratio of sums stays defined when a frame has none).
    ``atom_blocks`` assigns a
    contact to the block of its particle i. Exact, in O(C log C) for C records via
    runs of frames per contact (``_run_pair_lag_counts``); the records are sorted as
    one int64 each, so i j n_frames must stay below 9e18. Returns (P_cont, origins):
    the curves and their denominators sum_t0 |C(t0)|, NaN where that is 0; both
    (n_blocks, T) when ``atom_blocks`` is given.
    """
    i, j, frame = (np.asarray(v, dtype=np.int64) for v in (i, j, frame))
    block_of, n_blocks = _blocks(atom_blocks, int(max(i.max(), j.max())) + 1 if i.size else 1)
    if i.size == 0:
        empty = np.full((n_blocks, n_frames), np.nan)
        return _out(empty, atom_blocks), _out(np.zeros((n_blocks, n_frames), np.int64), atom_blocks)
    width = int(j.max()) + 1
    # one int64 per record, (i, j, frame) in lexicographic order, sorted and deduplicated
    # (np.sort: numpy 2's hash-based np.unique is ~15x slower on 1e7 records)
    record = np.sort((i * width + j) * n_frames + frame)
    record = record[np.r_[True, record[1:] != record[:-1]]]
    key, frame = np.divmod(record, n_frames)
    first_atom = key // width
    run_start = np.r_[True, (key[1:] != key[:-1]) | (frame[1:] != frame[:-1] + 1)]
    first = np.flatnonzero(run_start)
    last = np.r_[first[1:], key.size] - 1
    run_key = key[first]
    same = np.r_[False, run_key[1:] == run_key[:-1]] & returns
    block = block_of[first_atom[first]]
    kept = _run_pair_lag_counts(same, frame[first], frame[last] + 1, block, n_blocks, n_frames)
    present = np.bincount(block_of[first_atom] * n_frames + frame,
                          minlength=n_blocks * n_frames).reshape(n_blocks, n_frames)
    cum = np.concatenate([np.zeros((n_blocks, 1), np.int64), np.cumsum(present, axis=1)], axis=1)
    origins = cum[:, n_frames - np.arange(n_frames)]
    with np.errstate(divide="ignore", invalid="ignore"):
        persistence = np.where(origins > 0, kept / origins, np.nan)
    return _out(persistence, atom_blocks), _out(origins, atom_blocks)
