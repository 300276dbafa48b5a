"""The steady-state (aging) test on series whose answer is known: a straight trend, a
constant, stationary noise (its false-alarm rate), a short run, and hand-built contact
lists and trajectories for the per-cycle series."""

import numpy as np
import pytest

from analysis.dynamics import aging

RNG = np.random.default_rng
CYCLES = np.arange(40.0, 180.0)   # the default scene's kept cycles


def _noise_series(rng, trend=0.0):
    return {name: rng.normal(0.0, 1.0, CYCLES.size) + trend * (CYCLES - CYCLES[0])
            for name in aging.AGING_SERIES}


def test_a_straight_trend_is_its_change_over_the_run_with_no_error():
    values = 4.0 - 0.01 * CYCLES            # Z falling by 0.01 a cycle
    d, se = aging.drift(CYCLES, values)
    assert d == pytest.approx(-0.01 * (CYCLES[-1] - CYCLES[0]), rel=1e-12)
    assert se == pytest.approx(0.0, abs=1e-12)
    verdict = aging.steady_state(CYCLES, {name: values for name in aging.AGING_SERIES})
    assert verdict["steady"] is False


def test_a_constant_series_has_no_drift_and_is_steady():
    series = {name: np.full(CYCLES.size, 0.84) for name in aging.AGING_SERIES}
    verdict = aging.steady_state(CYCLES, series)
    assert verdict["steady"] is True and verdict["drift_phi_cycle"] == 0.0


def test_stationary_noise_is_called_unsteady_at_the_designed_rate():
    # Each series alone: two-sided 99 % -> 1 % false alarms; the run's verdict over four
    # independent series 1 - 0.99^4 = 3.9 %. Over 3000 runs the binomial standard error
    # of that rate is 0.35 %, so 2.5 % .. 5.5 % is a 4-sigma band.
    rng = RNG(11)
    unsteady = [not aging.steady_state(CYCLES, _noise_series(rng))["steady"]
                for _ in range(3000)]
    assert 0.025 < np.mean(unsteady) < 0.055


def test_a_drift_of_ten_noise_widths_is_found():
    # noise sd 1 a cycle; a block of 17 cycles has sd 0.24, so a total change of 10
    # over the run is ~40 block-mean widths: never missed
    rng = RNG(12)
    slope = 10.0 / (CYCLES[-1] - CYCLES[0])
    found = [aging.steady_state(CYCLES, _noise_series(rng, slope))["steady"] is False
             for _ in range(200)]
    assert all(found)


def test_a_series_shorter_than_the_blocks_gives_no_verdict():
    short = {name: np.arange(5.0) for name in aging.AGING_SERIES}
    verdict = aging.steady_state(np.arange(5.0), short)
    assert verdict["steady"] is None and np.isnan(verdict["drift_z_cycle"])


def test_an_undefined_series_has_no_say():
    rng = RNG(13)
    series = _noise_series(rng)
    series["phi_cycle"] = np.full(CYCLES.size, np.nan)   # a pack without a bulk
    verdict = aging.steady_state(CYCLES, series)
    assert verdict["steady"] in (True, False) and np.isnan(verdict["drift_phi_cycle"])


def test_contacts_per_frame_by_hand():
    # frames 0..3: 01 at 0, 1, 3; 12 at 0; 23 at 2, 3 (listed twice at 3)
    rec = np.array([(0, 1, 0), (1, 2, 0), (0, 1, 1), (2, 3, 2), (0, 1, 3), (2, 3, 3),
                    (2, 3, 3)])
    present, kept = aging.contacts_per_frame(rec[:, 0], rec[:, 1], rec[:, 2], 4)
    np.testing.assert_array_equal(present, [2, 1, 1, 2])
    np.testing.assert_array_equal(kept, [1, 0, 1, 0])   # 01 0->1; 23 2->3; none after 3


def test_cycle_series_of_a_hand_built_run():
    # three mobile disks (d_s = 1) moving right at 0.1 cm a cycle, the third only from
    # frame 1 on, between a bottom wall disk at y = 0 and a top one at y = 30 that
    # comes down 0.5 cm a cycle; one mobile-mobile contact (0, 1) at frames 0 and 1
    T = 4
    x0 = np.array([[10.0, 10.0], [11.0, 10.0], [12.0, 10.0], [0.0, 0.0], [30.0, 30.0]])
    xy = np.stack([x0 + k * np.array([[0.1, 0], [0.1, 0], [0, 0], [0, 0], [0, -0.5]])
                   for k in range(T)])
    xy[2:, 2, 0] += 0.1 * np.arange(1, T - 1)
    wall = np.array([False, False, False, True, True])
    walls = (np.arange(5) == 4, np.arange(5) == 3)
    rec = np.array([(0, 1, 0), (0, 1, 1)])
    got = aging.cycle_series(xy, np.full(5, 0.5), wall, walls, rec[:, 0], rec[:, 1],
                             rec[:, 2])
    np.testing.assert_allclose(got["z_cycle"], [2 / 3, 2 / 3, 0, 0])
    np.testing.assert_allclose(got["tmsd_cycle"], [0.02 / 3, 0.01, 0.01, np.nan])
    np.testing.assert_allclose(got["contact_survival_cycle"], [1.0, 0.0, np.nan, np.nan])
    np.testing.assert_allclose(got["moving_cycle"], [2 / 3, 1.0, 1.0, np.nan])
    np.testing.assert_allclose(got["wall_height_cycle"], [30, 29.5, 29, 28.5])
    assert np.isnan(got["phi_cycle"]).all()   # three disks have no bulk


def test_a_disk_moves_when_it_goes_further_than_a_twentieth_of_d_s():
    x = np.zeros((3, 4, 2))
    x[1:, :, 0] = [0.049, 0.051, -0.06, 0.0]     # d_s = 1: two of four moved
    x[2] = x[1]                                   # then all still
    np.testing.assert_allclose(aging.moving_fraction(x, 1.0), [0.5, 0.0, np.nan])
    np.testing.assert_allclose(aging.moving_fraction(x, 2.0), [0.0, 0.0, np.nan])


def test_wall_rows_are_read_by_their_flag_meanings_not_their_numbers():
    kinds = np.array([1, 2, 3, 4, 5, 4, 3])
    top, bottom = aging.wall_rows(kinds, [1, 2, 3, 4, 5],
                                  "small_disk big_disk bottom_wall top_wall side_wall")
    assert top.tolist() == [False, False, False, True, False, True, False]
    assert bottom.tolist() == [False, False, True, False, False, False, True]
    top, _ = aging.wall_rows(kinds, [5, 4, 3, 2, 1],
                             "small_disk big_disk bottom_wall top_wall side_wall")
    assert np.flatnonzero(top).tolist() == [1]


def test_age_series_in_blocks_of_ten_cycles():
    """25 cycles: blocks 0-9, 10-19, 20-24. Cycles 10-19 quiet (2 % moving), the rest
    busy (50 %); Z = 4 with half the contacts kept: Z (1 - s) / 2 = 1 broken a disk."""
    cycle = np.arange(100, 125.0)
    moving = np.where((cycle >= 110) & (cycle < 120), 0.02, 0.5)
    moving[-1] = np.nan                                       # the last cycle has none
    series = {"tmsd_cycle": np.where(moving < 0.05, 1e-5, 1e-3), "moving_cycle": moving,
              "z_cycle": np.full(25, 4.0), "contact_survival_cycle": np.full(25, 0.5),
              "wall_height_cycle": 30 - 0.01 * (cycle - 100)}
    got = aging.age_series(cycle, series)
    np.testing.assert_allclose(got["age_cycle"], [104.5, 114.5, 122])
    np.testing.assert_allclose(got["age_quiet"], [0, 1, 0])
    np.testing.assert_allclose(got["age_broken"], [1, 1, 1])
    np.testing.assert_allclose(got["age_tmsd"], [1e-3, 1e-5, 1e-3])
    np.testing.assert_allclose(got["age_wall_height"], [29.955, 29.855, 29.78])
    assert aging.quiet_fraction(moving) == pytest.approx(10 / 24, abs=1e-15)
    assert np.isnan(aging.quiet_fraction(np.full(3, np.nan)))


def test_the_compaction_msd_of_an_affinely_compacting_pack():
    """Disks spread evenly over the height, the pack compacting affinely: the
    measured MSD at a lag equals (1/3) <dh^2> to the discreteness of the heights."""
    rng = np.random.default_rng(1)
    y0 = rng.uniform(0, 30, 200_000)
    height = 30 - 0.02 * np.arange(50) - 0.001 * np.arange(50) ** 2
    y = y0[None, :] * (height / height[0])[:, None]
    lag = 20
    measured = np.mean((y[lag:] - y[:-lag]) ** 2)
    # the sample's <(y / h)^2> is 1/3 to 1/sqrt(N): 0.3 %
    assert aging.compaction_msd(height, lag) == pytest.approx(measured, rel=5e-3)
    assert np.isnan(aging.compaction_msd(height, 50)) and np.isnan(aging.compaction_msd(height, 0))


def test_an_extension_verdict_needs_every_criterion():
    scalars = {"steady": True, "tau_cont_censored": False, "tau_tmsd_censored": True}
    assert aging.extension_verdict(scalars, ["steady", "tau_cont"]) == {
        "met": True, "checks": {"steady": True, "tau_cont": True}}
    verdict = aging.extension_verdict(scalars, ["steady", "tau_tmsd"])
    assert not verdict["met"] and verdict["checks"]["tau_tmsd"] is False
    # an aging test that cannot decide yet (too few cycles) is no pass
    assert not aging.extension_verdict(dict(scalars, steady=None), ["steady"])["met"]
    assert aging.extension_verdict(scalars, [])["met"]  # nothing asked: met at once


def test_contacts_kept_to_the_next_frame_match_a_set_intersection():
    # random histories of 40 pairs over 30 frames, against Python sets frame by frame
    rng = np.random.default_rng(3)
    present = rng.random((30, 40)) < 0.6
    pairs = rng.choice(200, size=(40, 2), replace=False)
    frame, p = np.nonzero(present)
    got_present, got_kept = aging.contacts_per_frame(pairs[p, 0], pairs[p, 1], frame, 30)
    sets = [set(np.flatnonzero(row)) for row in present]
    assert list(got_present) == [len(s) for s in sets]
    assert list(got_kept) == [len(a & b) for a, b in zip(sets, sets[1:])] + [0]


# ---------------------------------------------------------------- aged TMSD

def test_aged_pairs_start_at_the_middle_and_span_its_last_decade():
    """The relaxation scene's kept cycles 60 .. 560: origins from cycle 310, lags 25 ..
    250 log-spaced, at most 64 origins each, every end the origin's cycle plus the lag."""
    cycles = np.arange(60, 561)
    start, pairs = aging.aged_pairs(cycles)
    lags = [lag for lag, _, _ in pairs]
    assert start == 310 and lags[0] == 25 and lags[-1] == 250
    assert np.all(np.diff(lags) > 0) and len(lags) == aging.AGED_LAGS
    for lag, origins, ends in pairs:
        assert cycles[origins].min() >= 310 and cycles[ends].max() <= 560
        np.testing.assert_array_equal(cycles[ends], cycles[origins] + lag)
        assert origins.size == min(aging.AGED_ORIGINS, 560 - lag - 310 + 1)
        assert np.unique(origins).size == origins.size


def test_aged_pairs_on_a_period_grid_pair_stored_frames_only():
    """Frames of the multiples of 8 and of the last cycle: every lag a multiple of 8,
    both frames of every pair stored."""
    cycles = np.unique(np.r_[np.arange(0, 1001, 8), 1001])
    start, pairs = aging.aged_pairs(cycles, stride=8)
    assert start == 500 and pairs
    for lag, origins, ends in pairs:
        assert lag % 8 == 0
        np.testing.assert_array_equal(cycles[ends], cycles[origins] + lag)


def _walkers(rng, n=2000, frames=401, step=0.05, freeze_at=None, jitter=1e-3):
    """(frames, n, 2) Brownian walkers, frozen from ``freeze_at`` on into iid jitter of
    ``jitter`` per component about where they stopped."""
    x = np.cumsum(rng.normal(0.0, step, (frames, n, 2)), axis=0)
    if freeze_at is not None:
        x[freeze_at:] = x[freeze_at] + rng.normal(0.0, jitter, (frames - freeze_at, n, 2))
    return x


def test_the_aged_tmsd_of_a_walker_that_freezes_is_flat_where_the_all_origin_one_is_not():
    """Brownian for 150 frames, then caged: the aged TMSD (origins from frame 200) is
    4 jitter^2 at every lag, slope 0 (each lag averages >= 2000 disks: relative error
    <= 2 %, so the slope over a decade is within 0.03), while the all-origin TMSD's
    last decade, whose longest lags start in the walk, rises."""
    from analysis.common import statistics
    from analysis.dynamics.correlations import msd
    rng = RNG(5)
    x = _walkers(rng, freeze_at=150)
    cycles = np.arange(x.shape[0])
    blocks = np.arange(x.shape[1]) % 4
    aged = aging.aged_tmsd(lambda k: x[k], cycles, blocks)
    assert aged["start"] == 200 and aged["lag"][0] == 0
    np.testing.assert_allclose(aged["curve"][1:], 4 * 1e-3 ** 2, rtol=0.05)
    members = np.bincount(blocks)
    fit = statistics.slope_with_ci(aged["lag"], aged["curve"], aged["block"], members)
    assert abs(fit["slope"]) < 0.03
    every = msd(x)
    late = statistics.slope_with_ci(np.arange(x.shape[0]), every,
                                    msd(x, blocks), members)
    assert late["slope"] > 0.3


def test_the_aged_tmsd_of_a_walker_equals_the_exact_msd_of_the_aged_half():
    """With every origin kept, the aged TMSD is correlations.msd of the frames from the
    middle on, lag by lag, to round-off; of a walker throughout, its slope is 1."""
    from analysis.common import statistics
    from analysis.dynamics.correlations import msd
    rng = RNG(6)
    x = _walkers(rng, n=500, frames=201)
    cycles = np.arange(x.shape[0])
    blocks = np.zeros(x.shape[1], dtype=int)
    start, pairs = aging.aged_pairs(cycles, max_origins=10 ** 6)
    aged = aging.aged_tmsd(lambda k: x[k], cycles, blocks)
    exact = msd(x[int(start):])
    lags = [lag for lag, origins, _ in pairs if origins.size <= aging.AGED_ORIGINS]
    np.testing.assert_allclose(aged["curve"][np.isin(aged["lag"], lags)], exact[lags],
                               rtol=1e-12)
    fit = statistics.slope_with_ci(aged["lag"], aged["curve"], aged["block"],
                                   np.bincount(blocks))
    assert fit["slope"] == pytest.approx(1.0, abs=0.1)


def test_the_aged_tmsd_read_a_few_frames_at_a_time_is_the_same(monkeypatch):
    """A pack too large to read 64 frames at once is read three frames at a time
    (AGED_READ): the same curve, to the summation order's round-off."""
    rng = RNG(7)
    x = _walkers(rng, n=500, frames=301)
    cycles, blocks = np.arange(301), np.arange(500) % 4
    whole = aging.aged_tmsd(lambda k: x[k], cycles, blocks)
    monkeypatch.setattr(aging, "AGED_READ", 3 * 500)
    pieces = aging.aged_tmsd(lambda k: x[k], cycles, blocks)
    np.testing.assert_allclose(pieces["block"], whole["block"], rtol=1e-12)
