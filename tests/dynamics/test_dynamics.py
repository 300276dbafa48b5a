"""Dynamics analysis on synthetic trajectories with known answers: Brownian walkers,
ballistic rotors, caged (Ornstein-Uhlenbeck) particles, independent jumpers, and
hand-built Voronoi and contact histories; the Dataset entry points end to end."""

import json
import math

import numpy as np
import pytest
import xarray as xr
from scipy.spatial import cKDTree

from analysis.common.declarations import differences
from analysis.dynamics import aging, correlations as dy, outputs, streaming
from analysis.dynamics.exact import dynamics_dataset
from analysis.dynamics.scalars import dynamics_scalars
from analysis.common import statistics as st

RNG = np.random.default_rng


# ---------------------------------------------------------------- synthetic runs

TYPE_FLAGS = {"flag_values": np.array([1, 2, 3, 4, 5], np.int32),
              "flag_meanings": "small_disk big_disk bottom_wall top_wall side_wall"}


def _wall_ring(size, spacing=1.0):
    """Wall particles on a square ring around [0, size]^2 (they touch their
    neighbours: spacing = 2 r)."""
    s = np.arange(-1.0, size + 1.0 + 1e-9, spacing)
    inner = s[1:-1]
    return np.concatenate([np.c_[s, np.full_like(s, -1.0)], np.c_[s, np.full_like(s, s[-1])],
                           np.c_[np.full_like(inner, -1.0), inner],
                           np.c_[np.full_like(inner, s[-1]), inner]])


def make_run(x, rotation, size, t0=10):
    """traj.nc- and cycle_contacts.nc-like Datasets for mobile positions ``x`` (T, N, 2)
    and ``rotation`` (T, N), inside a fixed wall ring; contacts are pairs closer than
    the radius sum 2 * 0.5 (wall-wall and wall-mobile pairs included, as the engine
    lists them)."""
    T, N, _ = x.shape
    ring = _wall_ring(size)
    xy = np.concatenate([x, np.broadcast_to(ring, (T,) + ring.shape)], axis=1)
    n_atoms = xy.shape[1]
    wall = np.r_[np.zeros(N, np.int8), np.ones(len(ring), np.int8)]
    side = (len(ring) - 2) // 4 + 1              # the ring: bottom row, top row, sides
    kind = np.r_[np.ones(N), np.full(side, 3), np.full(side, 4),
                 np.full(len(ring) - 2 * side, 5)].astype(np.int32)
    coords = np.concatenate([xy, np.zeros((T, n_atoms, 1))], axis=2)
    rot = np.concatenate([rotation, np.zeros((T, len(ring)))], axis=1)
    traj = xr.Dataset(
        {"coordinates": (("frame", "atom", "spatial"), coords, {"units": "centimeter"}),
         "radius": ("atom", np.full(n_atoms, 0.5)), "wall": ("atom", wall),
         "type": ("atom", kind, TYPE_FLAGS),
         "rotation": (("frame", "atom"), rot),
         "ncontacts": (("frame", "atom"), np.zeros((T, n_atoms), np.int32)),
         "cell_lengths": (("frame", "cell_spatial"), np.full((T, 3), size + 2.0))},
        coords={"time": ("frame", t0 + np.arange(T, dtype=float))},
        attrs={"mu": 0.0, "seed": 1, "n_mobile": N, "strain_amplitude": 0.05})
    records = []
    for k, frame in enumerate(xy):
        pairs = cKDTree(frame).query_pairs(1.0, output_type="ndarray")
        records.append(np.c_[pairs, np.full(len(pairs), k)])
    rec = np.concatenate(records)
    contacts = xr.Dataset({"i": ("record", rec[:, 0].astype(np.int32)),
                           "j": ("record", rec[:, 1].astype(np.int32)),
                           "fn": ("record", np.ones(len(rec))),
                           "ft": ("record", np.zeros(len(rec))),
                           "frame": ("record", rec[:, 2].astype(np.int32))})
    return traj, contacts


def _grid(n_side, spacing, offset):
    g = offset + spacing * np.arange(n_side)
    return np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)


def brownian(T, N, D, seed=0, start=None):
    """2D Brownian walkers at integer times: TMSD = 4 D t."""
    rng = RNG(seed)
    start = rng.uniform(0, 30, (N, 2)) if start is None else start
    steps = rng.normal(0.0, math.sqrt(2 * D), (T, N, 2))
    steps[0] = 0.0
    return start + np.cumsum(steps, axis=0)


D_BROWN = 0.005     # cm^2 / cycle
A = dy.OVERLAP_A


@pytest.fixture(scope="module")
def brownian_run():
    """400 Brownian disks (D = 0.005 cm^2/cycle) in a 30 cm wall ring, 200 frames,
    rotation constant in time (the mu = 0 case: RMSD identically 0)."""
    T, side = 200, 20
    x = brownian(T, side * side, D_BROWN, seed=11, start=_grid(side, 1.3, 2.6))
    rotation = np.broadcast_to(RNG(3).uniform(-3, 3, side * side), (T, side * side)).copy()
    traj, contacts = make_run(x, rotation, size=30.0)
    dyn = dynamics_dataset(traj, contacts)
    return traj, contacts, dyn, dynamics_scalars(dyn)


# ---------------------------------------------------------------- MSD

def _naive_msd(x):
    T = len(x)
    return np.array([np.mean(np.sum((x[t:] - x[:T - t]) ** 2, axis=-1)) for t in range(T)])


def test_fft_msd_equals_double_loop():
    rng = RNG(1)
    x = 60.0 + np.cumsum(rng.normal(0, 0.3, (80, 7, 2)), axis=0)   # far from the origin
    x[:, 3] = 60.0                                                   # one particle still
    ref = _naive_msd(x)
    np.testing.assert_allclose(dy.msd(x)[1:], ref[1:], rtol=1e-10)
    assert dy.msd(x)[0] == 0.0
    angles = np.cumsum(rng.normal(0, 1, (80, 5)), axis=0)
    np.testing.assert_allclose(dy.msd(angles)[1:], _naive_msd(angles[..., None])[1:], rtol=1e-10)


def test_msd_blocks_recombine_and_chunking_is_invisible():
    x = brownian(50, 30, 0.02, seed=2)
    blocks = np.arange(30) % 4
    per_block = dy.msd(x, blocks, chunk=7)
    assert per_block.shape == (4, 50)
    members = np.bincount(blocks)
    np.testing.assert_allclose(members @ per_block / 30, dy.msd(x), rtol=1e-12)
    np.testing.assert_allclose(per_block[1], dy.msd(x[:, blocks == 1]), rtol=1e-12)


def test_brownian_tmsd_is_4dt(brownian_run):
    _, _, dyn, _ = brownian_run
    t = np.arange(1, 21)
    # time-averaged MSD of a Brownian walk: relative variance ~ (4/3) t / T per
    # particle (t << T), over N = 400 particles; 5 standard errors
    tol = 5 * np.sqrt(4 * t / (3 * 200 * 400))
    np.testing.assert_array_less(np.abs(dyn["tmsd"].values[t] / (4 * D_BROWN * t) - 1), tol)


def test_brownian_slope_one_within_its_ci(brownian_run):
    *_, scalars = brownian_run
    assert scalars["tmsd_slope_lo"] <= 1.0 <= scalars["tmsd_slope_hi"]
    assert abs(scalars["tmsd_slope"] - 1.0) < 0.05
    # the last decade of the 199 lags: 20 .. 199 (analysis.slope_decades = 1)
    assert scalars["tmsd_slope_decades"] == pytest.approx(math.log10(199 / 20))
    assert (scalars["tmsd_slope_lag_min"], scalars["tmsd_slope_lag_max"]) == (20, 199)
    assert not scalars["tmsd_zero"]


def test_a_caged_then_diffusive_walker_has_a_late_slope_of_one():
    """1000 walkers in an AR(1) cage (plateau 4 s^2) whose centre diffuses with
    D = s^2 / 15 a cycle: TMSD(t) = 4 s^2 (1 - phi^t) + 4 D t, the cage's crossover at
    t = 15. Over the last decade of 5000 lags the analytic curve's log-log slope is
    ln((1 + 5000/15) / (1 + 500/15)) / ln 10 = 0.988; the sampling error of a slope
    over one decade at 1000 walkers (a few % at the longest lags) is about 0.02, so
    the late slope is 1 within 0.05. Fitted as before, on lags log-spaced from 1 (each
    decade weighing the same), the crossover pulls it to 0.77: that slope says
    'sub-diffusive' of a walker that diffuses."""
    T, N, phi, s = 5001, 1000, 0.3, 0.05
    rng = RNG(21)
    centre = np.cumsum(rng.normal(0, s * math.sqrt(2 / 15), (T, N, 2)),  # 4 D = 2 var
                       axis=0)
    x = _ornstein_uhlenbeck(T, N, phi, s, seed=22) + centre
    tmsd = dy.msd(x)
    blocks = dy.spatial_blocks(x[0])
    block_curves, members = dy.msd(x, blocks), np.bincount(blocks)
    late = st.slope_with_ci(np.arange(T), tmsd, block_curves, members, n_boot=200)
    assert (late["lag_min"], late["lag_max"]) == (500, 5000)
    assert abs(late["slope"] - 1.0) < 0.05 and late["lo"] <= 1.0 <= late["hi"]
    before = np.unique(np.rint(np.geomspace(1, T - 1, 38)).astype(int))
    assert st.loglog_slope(before, tmsd[before]) < 0.85


def test_slope_ci_covers_the_true_slope():
    # 40 independent runs of 64 walkers: a 95% interval should cover slope 1 in about
    # 38 of them; a naive OLS interval on all lags would cover only a few. Binomial
    # with p = 0.95: fewer than 33 hits has probability < 1%.
    hits = 0
    for seed in range(40):
        x = brownian(100, 64, 0.01, seed=100 + seed)
        blocks = dy.spatial_blocks(x[0])
        fit = st.slope_with_ci(np.arange(100), dy.msd(x), dy.msd(x, blocks),
                               np.bincount(blocks), n_boot=400, seed=seed)
        hits += fit["lo"] <= 1.0 <= fit["hi"]
    assert hits >= 33


def test_ballistic_rotors_rmsd_slope_two():
    T, N = 300, 50
    rng = RNG(5)
    omega = rng.normal(0, 0.2, N)
    theta = rng.uniform(-3, 3, N) + omega * np.arange(T)[:, None]
    rmsd = dy.msd(theta)
    t = np.arange(T)
    np.testing.assert_allclose(rmsd[1:], np.mean(omega ** 2) * t[1:] ** 2, rtol=1e-10)
    blocks = np.arange(N) % 8
    fit = st.slope_with_ci(t, rmsd, dy.msd(theta, blocks), np.bincount(blocks))
    assert fit["slope"] == pytest.approx(2.0, abs=1e-9)
    assert fit["lo"] - 1e-9 <= 2.0 <= fit["hi"] + 1e-9


def _ornstein_uhlenbeck(T, N, phi, s, seed):
    """AR(1) cage, x_k = phi x_{k-1} + noise, stationary variance s^2 per component:
    the discrete-time harmonic particle, TMSD(t) = 2 d s^2 (1 - phi^t) with d = 2,
    plateau 4 s^2 = 2 d kT / k."""
    rng = RNG(seed)
    x = np.empty((T, N, 2))
    x[0] = rng.normal(0, s, (N, 2))
    noise = rng.normal(0, s * math.sqrt(1 - phi ** 2), (T, N, 2))
    for k in range(1, T):
        x[k] = phi * x[k - 1] + noise[k]
    return x + rng.uniform(0, 30, (1, N, 2))


def test_caged_particle_plateau_and_flat_slope():
    T, N, phi, s = 1001, 200, 0.3, 0.05
    x = _ornstein_uhlenbeck(T, N, phi, s, seed=6)
    tmsd = dy.msd(x)
    t = np.arange(1, 300)
    # 200 particles x 700+ nearly independent origins: sub-percent noise
    np.testing.assert_allclose(tmsd[t], 4 * s * s * (1 - phi ** t), rtol=0.03)
    blocks = dy.spatial_blocks(x[0])
    fit = st.slope_with_ci(np.arange(T), tmsd, dy.msd(x, blocks), np.bincount(blocks),
                           decades=3.0)
    assert fit["decades"] == pytest.approx(3.0)
    # the fit starts at lag 1, where the cage is 70% full: a small positive slope
    assert np.isfinite([fit["slope"], fit["lo"], fit["hi"]]).all()
    assert fit["lo"] <= fit["slope"] <= fit["hi"] and abs(fit["slope"]) < 0.1
    assert fit["hi"] - fit["lo"] < 0.05


def test_zero_floor_of_stored_precision():
    x = np.full((4, 3, 2), 100.0)
    assert dy.zero_floor(x) == pytest.approx(2 * (np.finfo(float).eps * 100.0) ** 2)
    assert dy.zero_floor(x.astype(np.float32)) > dy.zero_floor(x)


# ---------------------------------------------------------------- self-overlap, chi4

def _naive_overlap(x, a):
    T, N, _ = x.shape
    q, chi4 = [], []
    for t in range(T):
        d = x[t:] - x[:T - t]
        per_origin = ((d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]) < a * a).mean(axis=1)
        q.append(per_origin.mean())
        chi4.append(N * per_origin.var())
    return np.array(q), np.array(chi4)


@pytest.mark.parametrize("block", [4, 16, 64])
def test_self_overlap_equals_direct_sum(block):
    # caged, diffusing (mixed tiles) and fast particles; T not a multiple of block
    rng = RNG(7)
    steps = rng.normal(0, 1, (45, 30, 2)) * np.repeat([0.01, 0.08, 0.5], 10)[None, :, None]
    x = 20.0 + np.cumsum(steps, axis=0)
    blocks = np.arange(30) % 3
    q, chi4 = dy.self_overlap(x, A, block=block)
    q_blocks, chi4_b = dy.self_overlap(x, A, blocks, block=block)
    q_ref, chi4_ref = _naive_overlap(x, A)
    # the per-pair test is the same arithmetic; counts are exact integers
    np.testing.assert_allclose(q, q_ref, rtol=0, atol=1e-14)
    np.testing.assert_allclose(chi4, chi4_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.bincount(blocks) @ q_blocks / 30, q_ref, atol=1e-14)
    np.testing.assert_allclose(chi4_b, chi4_ref, atol=1e-12)
    np.testing.assert_allclose(q_blocks[2], _naive_overlap(x[:, 2::3], A)[0], atol=1e-14)


def test_self_overlap_in_3d_and_unsorted_blocks_equal_direct_sum():
    # the kernel's generic-d pair loop (d = 3) and blocks whose members interleave
    rng = RNG(11)
    steps = rng.normal(0, 1, (37, 24, 3)) * np.repeat([0.02, 0.1, 0.4], 8)[None, :, None]
    x = 5.0 + np.cumsum(steps, axis=0)
    blocks = rng.permutation(np.arange(24) % 4)
    q_blocks, chi4 = dy.self_overlap(x, A, blocks, block=8)
    q_ref, chi4_ref = [], []
    for t in range(37):
        d = x[t:] - x[:37 - t]
        hit = (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2]) < A * A
        q_ref.append([hit[:, blocks == b].mean() for b in range(4)])
        chi4_ref.append(24 * hit.mean(axis=1).var())
    np.testing.assert_allclose(q_blocks, np.array(q_ref).T, rtol=0, atol=1e-14)
    np.testing.assert_allclose(chi4, chi4_ref, rtol=0, atol=1e-12)


def _expected_jump_chi4(p, t, T):
    """Exact E[chi4] for independent particles that each jump beyond a with
    probability p per cycle, for the estimator N Var_t0 over the n = T - t
    overlapping windows. A particle overlaps at (t0, t) iff it does not jump in the
    t cycles after t0: q = (1 - p)^t. With Q_k the overlap of origin k,
    E[(1/n) sum_k (Q_k - Qbar)^2] = (1/n) sum_k Var Q_k - Var Qbar,
    Var Q_k = q (1 - q) / N and Var Qbar = (1 / (N n^2)) sum_kl c_kl, where c_kl, the
    covariance of one particle's indicators at origins k and l, is
    (1 - p)^(2t - o) - (1 - p)^(2t) with o = max(0, t - |k - l|) shared cycles. So
    E[chi4] = q (1 - q) - (1 / n^2) sum_kl c_kl, independent of N."""
    n = T - t
    q = (1 - p) ** t
    k = np.arange(n)
    shared = np.maximum(0, t - np.abs(k[:, None] - k[None, :]))
    return q * (1 - q) - ((1 - p) ** (2 * t - shared) - (1 - p) ** (2 * t)).sum() / n ** 2


def test_self_overlap_and_chi4_of_independent_jumpers():
    # jumps of +1 cm in x (> a, always forward: a jumped particle never overlaps again)
    p, T, N, R = 0.1, 40, 50, 200
    lags = np.arange(1, 21)
    q_runs, chi4_runs = [], []
    for r in range(R):
        rng = RNG(1000 + r)
        jumps = np.zeros((T, N, 2))
        jumps[1:, :, 0] = rng.random((T - 1, N)) < p
        x = rng.uniform(0, 50, (1, N, 2)) + np.cumsum(jumps, axis=0)
        q, chi4 = dy.self_overlap(x, A)
        q_runs.append(q[lags])
        chi4_runs.append(chi4[lags])
    q_runs, chi4_runs = np.array(q_runs), np.array(chi4_runs)
    expected_q = (1 - p) ** lags
    expected_chi4 = np.array([_expected_jump_chi4(p, t, T) for t in lags])
    # means over R independent runs against the exact expectations, 4 standard errors
    for got, expected in ((q_runs, expected_q), (chi4_runs, expected_chi4)):
        se = got.std(axis=0, ddof=1) / math.sqrt(R)
        np.testing.assert_array_less(np.abs(got.mean(axis=0) - expected), 4 * se + 1e-12)


def test_brownian_self_overlap_and_tau_qs(brownian_run):
    _, _, dyn, scalars = brownian_run
    t = np.arange(1, 30)
    # 2D Gaussian displacement of variance 2 D t per component:
    # P(|dr| < a) = 1 - exp(-a^2 / (4 D t)); statistical error < 0.01 here
    exact = 1 - np.exp(-A * A / (4 * D_BROWN * t))
    np.testing.assert_allclose(dyn["overlap"].values[t], exact, atol=0.02)
    tau = A * A / (4 * D_BROWN * -math.log(1 - math.exp(-1)))      # 9.81 cycles
    assert scalars["tau_qs"] == pytest.approx(tau, rel=0.05)
    assert scalars["tau_qs_lo"] <= scalars["tau_qs"] <= scalars["tau_qs_hi"]
    assert scalars["tau_tmsd"] == pytest.approx(0.1 / (4 * D_BROWN), rel=0.05)
    assert scalars["tau_tmsd_lo"] <= scalars["tau_tmsd"] <= scalars["tau_tmsd_hi"]
    assert not scalars["tau_qs_censored"] and not scalars["tau_tmsd_censored"]
    assert dyn["chi4"].values[0] == 0.0 and (dyn["chi4"].values >= -1e-12).all()


# ---------------------------------------------------------------- persistence

def _naive_label_persistence(labels, returns=False):
    """Direct count over origins: equal at the ends (returns) or at every frame between."""
    T = len(labels)
    if returns:
        return np.array([np.mean(labels[t:] == labels[:T - t]) for t in range(T)])
    unchanged = [np.all(labels[k:k + t + 1] == labels[k], axis=0) for t in range(T)
                 for k in range(T - t)]
    counts = np.cumsum([T - t for t in range(T)])
    return np.array([np.mean(unchanged[c - (T - t):c]) for t, c in enumerate(counts)])


@pytest.mark.parametrize("returns", [False, True])
def test_label_persistence_equals_direct_count(returns):
    rng = RNG(8)
    labels = rng.integers(0, 3, (40, 25)).astype(np.uint64)      # returns to old labels
    labels[:, :5] = 7                                              # never changes
    np.testing.assert_allclose(dy.label_persistence(labels, returns=returns),
                               _naive_label_persistence(labels, returns), rtol=0, atol=1e-15)
    blocks = np.arange(25) % 4
    per_block = dy.label_persistence(labels, blocks, returns=returns)
    np.testing.assert_allclose(per_block[3], _naive_label_persistence(labels[:, 3::4], returns),
                               atol=1e-15)


def test_survival_never_exceeds_the_present_again_reading():
    labels = RNG(3).integers(0, 2, (30, 12))
    survival = dy.label_persistence(labels)
    again = dy.label_persistence(labels, returns=True)
    assert (survival <= again + 1e-15).all() and survival[0] == again[0] == 1
    assert (np.diff(survival) <= 1e-15).all()   # a survival function never rises


def test_run_pair_counts_do_not_depend_on_chunking():
    # runs of 3 keys, each key coming back several times; chunks of 5 pairs vs one chunk
    start = np.array([0, 4, 9, 1, 6, 2, 5, 8, 11])
    stop = np.array([2, 7, 12, 3, 10, 4, 6, 10, 12])
    same = np.array([False, True, True, False, True, False, True, True, True])
    block = np.array([0, 0, 0, 1, 1, 0, 0, 0, 0])
    whole = dy._run_pair_lag_counts(same, start, stop, block, 2, 12)
    np.testing.assert_array_equal(
        dy._run_pair_lag_counts(same, start, stop, block, 2, 12, max_pairs=5), whole)
    # key 1 (block 1): runs [1, 3) and [6, 10) -> lag 0: 6 frames, lag 5: (1,6) (2,7)
    assert whole[1, 0] == 6 and whole[1, 5] == 2


def test_voronoi_persistence_by_hand():
    # Four equal disks, A = (0, 0), B = (2, 0), C = (1, +-h), D = (1, -h): for h = 0.8
    # C-D are neighbours, for h = 1.2 A-B are instead (test_voronoi works both out);
    # every disk's set differs between the two. Frames: near, near, far, near, so per
    # disk the set sequence is s s f s. Survival: P(1) = 1/3 (only 0->1 keeps), P(2) =
    # 0 (0..2 and 1..3 both pass the far frame), P(3) = 0. Present again: P(1) = 1/3,
    # P(2) = 1/2 (1->3 equal, 0->2 not), P(3) = 1 (0->3).
    def quad(h):
        return np.array([[0.0, 0.0], [2.0, 0.0], [1.0, h], [1.0, -h]])
    frames = np.stack([quad(0.8), quad(0.8), quad(1.2), quad(0.8)])
    got = dy.voronoi_persistence(frames, np.full(4, 0.5), np.ones(4, bool))
    np.testing.assert_allclose(got, [1, 1 / 3, 0, 0], atol=1e-15)
    again = dy.voronoi_persistence(frames, np.full(4, 0.5), np.ones(4, bool), returns=True)
    np.testing.assert_allclose(again, [1, 1 / 3, 1 / 2, 1], atol=1e-15)


def test_contact_persistence_by_hand():
    # C0 = {01, 12}, C1 = {01, 12, 23}, C2 = {01}, C3 = {01, 23}; 01 is intact
    # throughout, 12 over frames 0-1, 23 breaks after frame 1 and re-forms at 3.
    # Survival, intact at every frame t0 .. t0 + t:
    # t=1: (2 [01, 12] + 1 [01] + 1 [01]) / (|C0| + |C1| + |C2| = 6)
    # t=2: (1 [01] + 1 [01]) / 5;  t=3: 1 [01] / 2
    # Present again adds 23 at (1, 3): t=2 (1 + 2) / 5; t=1, 3 as survival.
    rec = np.array([(0, 1, 0), (1, 2, 0), (0, 1, 1), (1, 2, 1), (2, 3, 1), (0, 1, 2),
                    (0, 1, 3), (2, 3, 3), (2, 3, 3)])        # a duplicated record counts once
    p, origins = dy.contact_persistence(rec[:, 0], rec[:, 1], rec[:, 2], 4)
    np.testing.assert_allclose(p, [1, 4 / 6, 2 / 5, 1 / 2], atol=1e-15)
    np.testing.assert_array_equal(origins, [8, 6, 5, 2])
    again, _ = dy.contact_persistence(rec[:, 0], rec[:, 1], rec[:, 2], 4, returns=True)
    np.testing.assert_allclose(again, [1, 4 / 6, 3 / 5, 1 / 2], atol=1e-15)


def test_contact_persistence_equals_direct_count_and_handles_no_contacts():
    rng = RNG(9)
    T, n = 30, 10
    present = rng.random((T, n, n)) < 0.3
    iu = np.triu_indices(n, 1)
    rec = np.array([(a, b, k) for k in range(T) for a, b in zip(*iu) if present[k, a, b]])
    up = present[:, iu[0], iu[1]]
    total = [up[:T - t].sum() for t in range(T)]
    intact = [sum(up[k:k + t + 1].all(axis=0).sum() for k in range(T - t)) for t in range(T)]
    again = [sum((up[k] & up[k + t]).sum() for k in range(T - t)) for t in range(T)]
    for returns, kept in ((False, intact), (True, again)):
        p, _ = dy.contact_persistence(rec[:, 0], rec[:, 1], rec[:, 2], T, returns=returns)
        np.testing.assert_allclose(p, np.array(kept) / total, atol=1e-15)
    p, origins = dy.contact_persistence([], [], [], 5)
    assert np.isnan(p).all() and (origins == 0).all()


def test_contact_persistence_counts_mobile_pairs_only(brownian_run):
    traj, contacts, dyn, _ = brownian_run
    mobile = traj["wall"].values == 0
    i, j, f = (contacts[v].values for v in ("i", "j", "frame"))
    keep = mobile[i] & mobile[j]
    expected, _ = dy.contact_persistence(i[keep], j[keep], f[keep], traj.sizes["frame"])
    np.testing.assert_allclose(dyn["p_contact"].values, expected, rtol=1e-12)
    # the permanent wall-wall contacts would have raised it (the walkers start apart,
    # so the last lag, whose only origin is frame 0, has no mobile contact: NaN)
    with_walls, _ = dy.contact_persistence(i, j, f, traj.sizes["frame"])
    defined = np.isfinite(expected)
    assert defined[:-1].all() and np.isnan(expected[-1])
    assert (with_walls[1:][defined[1:]] > expected[1:][defined[1:]]).all()


# ---------------------------------------------------------------- Dataset entry points

SCALARS = {q.name for q in outputs.SCALARS}
EXTRAS = {q.name for q in outputs.EXTRA_SCALARS}


def test_dynamics_dataset_writes_what_it_declares(brownian_run, tmp_path):
    traj, _, dyn, _ = brownian_run
    traj.to_netcdf(tmp_path / "traj.nc")
    # what dynamics_of_run and the dynamics rule add before it writes
    dyn = aging.with_age_series(streaming.with_aged_tmsd(dyn, tmp_path / "traj.nc"))
    assert dyn.attrs["aged_from"] == traj["time"].values[0] + 99
    # Brownian: diffusive at every age (400 disks, a lag's mean within ~5 %)
    assert dynamics_scalars(dyn)["tmsd_aged_slope"] == pytest.approx(1.0, abs=0.15)
    assert differences(dyn, outputs.DYNAMICS_NC, overlap_a=dy.OVERLAP_A) == []
    assert dyn["overlap"].attrs["long_name"] == f"self-overlap Q_s, threshold {dy.OVERLAP_A} cm"
    for name in ("tmsd", "rmsd", "tmsd_block", "rmsd_block", "tmsd_aged", "tmsd_aged_block"):
        assert dyn[name].attrs["zero_floor"] >= 0, name
    dyn.to_netcdf(tmp_path / "dynamics.nc")
    with xr.open_dataset(tmp_path / "dynamics.nc") as back:
        assert differences(back, outputs.DYNAMICS_NC, overlap_a=dy.OVERLAP_A) == []


def test_dynamics_dataset_layout(brownian_run):
    traj, _, dyn, _ = brownian_run
    T = traj.sizes["frame"]
    for name in ("tmsd", "rmsd", "overlap", "chi4", "p_contact", "p_voronoi"):
        assert dyn[name].dims == ("t",) and "units" in dyn[name].attrs
    np.testing.assert_array_equal(dyn["t"].values, np.arange(T))
    assert dyn["t"].attrs["units"] == "cycle" and dyn["tmsd"].attrs["units"] == "centimeter^2"
    assert dyn["tmsd_block"].dims == ("block", "t") and dyn.sizes["block"] == 16
    assert dyn["n_mobile_block"].values.sum() == dyn.attrs["n_mobile"] == 400
    for name in ("overlap", "p_contact", "p_voronoi"):
        assert dyn[name].values[0] == 1.0 and (np.diff(dyn[name].values[:20]) <= 1e-12).all()


def test_dynamics_scalars_names_and_json(brownian_run):
    *_, scalars = brownian_run
    assert set(scalars) == SCALARS | EXTRAS
    assert all(type(v) in (float, bool) for v in scalars.values())
    assert json.loads(json.dumps(scalars)).keys() == scalars.keys()


def test_zero_rmsd_gives_undefined_flagged_slope(brownian_run):
    _, _, dyn, scalars = brownian_run
    assert (dyn["rmsd"].values == 0).all()
    assert scalars["rmsd_zero"] and math.isnan(scalars["rmsd_slope"])
    assert math.isnan(scalars["rmsd_slope_lo"]) and math.isnan(scalars["rmsd_slope_hi"])
    assert scalars["rmsd_1"] == 0.0


def test_scalars_survive_a_netcdf_round_trip(brownian_run, tmp_path):
    *_, dyn, scalars = brownian_run
    dyn.to_netcdf(tmp_path / "dynamics.nc")
    with xr.open_dataset(tmp_path / "dynamics.nc") as back:
        again = dynamics_scalars(back)
    assert json.dumps(again) == json.dumps(scalars)


def test_censored_persistence_in_a_frozen_run():
    # nothing moves: every persistence stays 1, the TMSD 0 -> all taus censored at
    # the longest lag, flagged, with hi NaN; slopes of the zero curves undefined
    T, side = 12, 5
    x = np.broadcast_to(_grid(side, 1.0, 1.0), (T, side * side, 2)).copy()
    dyn = dynamics_dataset(*make_run(x, np.zeros((T, side * side)), size=6.0))
    s = dynamics_scalars(dyn, n_boot=50)
    for tau in outputs.TAUS:
        assert s[tau] == s[f"{tau}_lo"] == T - 1 and s[f"{tau}_censored"]
        assert math.isnan(s[f"{tau}_hi"])
    assert s["tmsd_zero"] and math.isnan(s["tmsd_slope"])


def _triangular(n_side, spacing, offset):
    """A triangular lattice (no four sites on a circle, so its Voronoi neighbours are
    unambiguous, unlike a square grid's)."""
    i, j = np.meshgrid(np.arange(n_side), np.arange(n_side))
    x = offset + spacing * (i + 0.5 * (j % 2))
    y = offset + spacing * math.sqrt(3) / 2 * j
    return np.c_[x.ravel(), y.ravel()]


def test_a_caged_run_that_never_relaxes_is_censored_with_finite_slopes():
    # disks rattling in cages (AR(1), rms 0.01 cm) on a jammed triangular lattice
    # whose contacts (0.9 apart, radius sum 1) and neighbours never change: no
    # persistence decays, so every tau is censored at the longest lag, while the
    # motion is real and the slopes are finite and near 0
    T, side = 40, 8
    n = side * side
    x = _ornstein_uhlenbeck(T, n, 0.3, 0.01, seed=8)
    x += _triangular(side, 0.9, 1.5) - x.mean(axis=0)
    rot = _ornstein_uhlenbeck(T, n, 0.3, 0.05, seed=9)[..., 0]
    dyn = dynamics_dataset(*make_run(x, rot - rot.mean(axis=0), size=10.0))
    s = dynamics_scalars(dyn, n_boot=50)
    for tau in outputs.TAUS:
        assert s[f"{tau}_censored"] and s[tau] == T - 1, tau
    for slope in ("tmsd_slope", "rmsd_slope"):
        assert np.isfinite([s[slope], s[f"{slope}_lo"], s[f"{slope}_hi"]]).all(), slope
        assert abs(s[slope]) < 0.2, slope
    assert not s["tmsd_zero"] and not s["rmsd_zero"]


@pytest.mark.parametrize("T", [1, 2, 3])
def test_runs_with_very_few_frames(T):
    x = brownian(T, 36, 0.05, seed=T, start=_grid(6, 1.2, 1.0))
    rot = np.cumsum(RNG(T).normal(0, 0.1, (T, 36)), axis=0)
    dyn = dynamics_dataset(*make_run(x, rot, size=8.0))
    s = dynamics_scalars(dyn, n_boot=50)
    assert set(s) == SCALARS | EXTRAS and dyn.sizes["t"] == T
    if T == 3:        # lags 1 and 2: a two-point fit over log10(2) decades
        assert s["tmsd_slope_decades"] == pytest.approx(math.log10(2))
        assert np.isfinite(s["tmsd_slope"]) and np.isfinite(s["rmsd_slope"])
    else:
        assert math.isnan(s["tmsd_slope"]) and s["tmsd_slope_decades"] == 0.0
    assert math.isnan(s["tmsd_1"]) == (T == 1)


def test_dynamics_dataset_rejects_gaps_in_time():
    x = brownian(4, 9, 0.01, seed=0, start=_grid(3, 1.2, 1.0))
    traj, contacts = make_run(x, np.zeros((4, 9)), size=4.0)
    traj = traj.assign_coords(time=("frame", [0.0, 1.0, 3.0, 4.0]))
    with pytest.raises(ValueError, match="one cycle apart"):
        dynamics_dataset(traj, contacts)


def test_spatial_blocks_are_compact_grid_cells():
    xy = np.array([[0.0, 0.0], [9.9, 0.0], [0.0, 9.9], [10.0, 10.0], [1.0, 1.0]])
    blocks = dy.spatial_blocks(xy, grid=2)
    np.testing.assert_array_equal(blocks, [0, 1, 2, 3, 0])
    # empty cells are skipped: labels stay 0 .. n_blocks - 1
    np.testing.assert_array_equal(dy.spatial_blocks(xy[[0, 3]], grid=4), [0, 1])
