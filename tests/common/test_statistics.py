"""Slopes, crossing times, the cluster bootstrap and the average over runs, on
hand-made curves and tables with known answers."""

import io
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from analysis.common import statistics as st
from analysis.dynamics.outputs import TAUS
from analysis.report.summary import QUANTITIES


def test_fit_lags_are_every_stored_lag_of_the_last_decades():
    t = np.arange(10_001)
    idx = st.fit_lags(t, 1.0)
    assert t[idx[0]] == 1000 and t[idx[-1]] == 10_000 and idx.size == 9001
    assert t[st.fit_lags(t, 3.0)[0]] == 10
    # a banded grid: the stored lags in range, whatever their spacing
    banded = np.array([0, 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 99])
    assert banded[st.fit_lags(banded, 1.0)].tolist() == [12, 16, 24, 32, 48, 64, 99]


def test_fit_lags_of_a_short_run_use_what_it_has():
    assert np.arange(201)[st.fit_lags(np.arange(201), 3.0)].tolist() == list(range(1, 201))
    assert st.fit_lags(np.arange(2), 1.0).size == 0    # one lag: no fit
    assert st.fit_lags(np.arange(3), 1.0).tolist() == [1, 2]


def test_loglog_slope_of_power_laws_rowwise():
    t = np.arange(1, 50)
    y = np.stack([3.0 * t ** 1.0, 0.5 * t ** 2.0, t ** 0.0])
    np.testing.assert_allclose(st.loglog_slope(t, y), [1.0, 2.0, 0.0], atol=1e-12)
    y[0, 3] = 0.0                                   # log undefined -> NaN, not a number
    assert np.isnan(st.loglog_slope(t, y)[0])


def test_block_means_weights_and_empty_blocks():
    values = np.array([[1.0, 2.0], [3.0, np.nan]])
    weights = np.array([[1.0, 3.0], [3.0, 0.0]])    # block 1 has no data at lag 1
    m = np.array([[1, 1], [2, 0], [0, 2]])
    # row 0: (1*1 + 3*3) / 4 = 2.5 and (3*2) / 3 = 2; row 1: block 0 only; row 2: block 1
    expected = [[2.5, 2.0], [1.0, 2.0], [3.0, np.nan]]
    np.testing.assert_allclose(st.block_means(m, values, weights), expected)


def test_resample_blocks_is_deterministic_multinomial():
    m = st.resample_blocks(7, n_boot=50, seed=3)
    assert m.shape == (50, 7) and np.all(m.sum(axis=1) == 7)
    np.testing.assert_array_equal(m, st.resample_blocks(7, n_boot=50, seed=3))


def _blocks_of(curve, n_blocks=8, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    return curve[None, :] * (1 + noise * rng.standard_normal((n_blocks, curve.size)))


def test_slope_with_ci_exact_power_law():
    t = np.arange(400)
    y = 0.02 * t ** 1.5
    fit = st.slope_with_ci(t, y, _blocks_of(y), np.ones(8))
    assert fit["slope"] == pytest.approx(1.5, abs=1e-12)
    assert fit["lo"] == pytest.approx(1.5, abs=1e-9) and fit["hi"] == pytest.approx(1.5, abs=1e-9)
    # the last decade by default: lags 40 .. 399
    assert fit["decades"] == pytest.approx(math.log10(399 / 40)) and not fit["zero"]
    assert (fit["lag_min"], fit["lag_max"]) == (40, 399)
    every = st.slope_with_ci(t, y, _blocks_of(y), np.ones(8), decades=3)
    assert every["decades"] == pytest.approx(math.log10(399)) and every["lag_min"] == 1


def test_slope_with_ci_noisy_blocks_bracket_the_slope():
    t = np.arange(1000)
    y = 0.02 * t ** 1.0
    blocks = _blocks_of(y, n_blocks=16, noise=0.05)
    fit = st.slope_with_ci(t, blocks.mean(axis=0), blocks, np.ones(16))
    assert fit["lo"] < fit["slope"] < fit["hi"]
    assert 0.001 < fit["hi"] - fit["lo"] < 0.2


def test_zero_curve_has_undefined_flagged_slope():
    t = np.arange(100)
    y = np.zeros(100)
    fit = st.slope_with_ci(t, y, np.zeros((4, 100)), np.ones(4))
    assert fit["zero"] and math.isnan(fit["slope"]) and math.isnan(fit["lo"])
    # round-off below the stated floor is still zero, not a power law
    fit = st.slope_with_ci(t, y + 1e-40 * t, np.zeros((4, 100)), np.ones(4), zero_floor=1e-30)
    assert fit["zero"] and math.isnan(fit["slope"])


@pytest.mark.parametrize("n_frames", [1, 2])
def test_slope_needs_two_lags(n_frames):
    t = np.arange(n_frames)
    fit = st.slope_with_ci(t, t * 1.0, np.ones((2, n_frames)), np.ones(2))
    assert math.isnan(fit["slope"]) and fit["decades"] == 0.0


def test_crossing_time_falling_interpolates_linearly():
    tau = 5.3
    t = np.arange(50)
    y = np.exp(-t / tau)
    # first lag at or below 1/e is 6; linear interpolation between lags 5 and 6
    expected = 5 + (math.exp(-1) - y[5]) / (y[6] - y[5])
    got, censored = st.crossing_time(t, y, math.exp(-1))
    assert got == pytest.approx(expected, rel=1e-12) and not censored
    assert abs(got - tau) < 0.05       # lin-lin error between integer lags is small


def test_crossing_time_rising_and_rowwise():
    t = np.arange(10)
    y = np.stack([0.03 * t, 0.5 * t])
    tau, censored = st.crossing_time(t, y, 0.1, rising=True)
    np.testing.assert_allclose(tau, [0.1 / 0.03, 0.2])
    assert not censored.any()


def test_crossing_time_censored_is_the_longest_lag():
    t = np.arange(30)
    y = 0.9 + 0.1 * np.exp(-t)                       # never reaches 1/e
    tau, censored = st.crossing_time(t, y, math.exp(-1))
    assert tau == 29 and censored
    tau, censored = st.crossing_time(t, np.full(30, np.nan), math.exp(-1))
    assert math.isnan(tau) and not censored


def test_crossing_time_with_ci_censored_gives_flagged_bound():
    t = np.arange(30)
    y = 0.9 + 0.1 * np.exp(-t)
    res = st.crossing_time_with_ci(t, y, _blocks_of(y, noise=0.01), np.ones(8), math.exp(-1))
    assert res == {"tau": 29.0, "lo": 29.0, "hi": res["hi"], "censored": True}
    assert math.isnan(res["hi"])


def test_crossing_time_with_ci_brackets_and_open_upper_bound():
    t = np.arange(40)
    blocks = np.stack([np.exp(-t / tau) for tau in np.linspace(4, 6, 8)])
    res = st.crossing_time_with_ci(t, blocks.mean(axis=0), blocks, np.ones(8), math.exp(-1))
    assert 4 < res["lo"] < res["tau"] < res["hi"] < 6 and not res["censored"]
    # one block that never decays: replicates that draw it mostly do not cross in the run
    blocks[:6] = 1.0
    res = st.crossing_time_with_ci(t, blocks.mean(axis=0), blocks, np.ones(8), 0.9)
    assert not res["censored"] and math.isnan(res["hi"])


@pytest.fixture
def summary():
    """Two mu values: three runs at mu = 0.1 (one censored tau_vor), one at mu = 0.2."""
    return pd.DataFrame({
        "mu": [0.1, 0.1, 0.1, 0.2],
        "seed": [1, 2, 3, 4],
        "cycles": [100, 100, 200, 50],
        "scene": ["s"] * 4,
        "tmsd_slope": [1.0, 1.2, 1.1, 0.5],
        "tmsd_slope_lo": [0.9, 1.1, 1.0, 0.4],
        "tmsd_slope_hi": [1.1, 1.3, 1.2, 0.7],
        "tmsd_zero": [False, False, False, False],
        "tau_vor": [10.0, 20.0, 99.0, 7.0],
        "tau_vor_lo": [9.0, 18.0, 99.0, 6.0],
        "tau_vor_hi": [11.0, 22.0, np.nan, 8.5],
        "tau_vor_censored": [False, False, True, False],
        "zbar": [4.0, 4.2, 4.4, 3.5],
        "mystery": [1.0, 2.0, np.nan, 3.0],
    })


def test_aggregate_by_mu_means_cis_and_flags(summary):
    agg = st.aggregate_by_mu(summary).set_index("mu")
    assert list(agg.index) == [0.1, 0.2]
    assert "seed" not in agg and "scene" not in agg
    r = agg.loc[0.1]
    assert r["n_runs"] == 3
    # slope: t interval over 3 runs, mean 1.1, s = 0.1
    half = sps.t.ppf(0.975, 2) * 0.1 / math.sqrt(3)
    assert r["tmsd_slope"] == pytest.approx(1.1)
    assert r["tmsd_slope_lo"] == pytest.approx(1.1 - half)
    assert r["tmsd_slope_hi"] == pytest.approx(1.1 + half)
    # censored in one run -> the mean is a lower bound: flagged, lo = mean, hi = NaN
    assert r["tau_vor_censored"] and r["tau_vor"] == pytest.approx(43.0)
    assert r["tau_vor_lo"] == pytest.approx(43.0) and math.isnan(r["tau_vor_hi"])
    # other numeric columns: mean and sample standard deviation, NaN skipped
    assert r["zbar"] == pytest.approx(4.2) and r["zbar_std"] == pytest.approx(0.2)
    assert r["mystery"] == pytest.approx(1.5) and r["mystery_std"] == pytest.approx(math.sqrt(0.5))
    assert r["cycles"] == pytest.approx(400 / 3)
    assert not r["tmsd_zero"]


def test_aggregate_by_mu_single_run_keeps_its_own_ci(summary):
    r = st.aggregate_by_mu(summary).set_index("mu").loc[0.2]
    assert r["n_runs"] == 1
    assert (r["tmsd_slope"], r["tmsd_slope_lo"], r["tmsd_slope_hi"]) == (0.5, 0.4, 0.7)
    assert (r["tau_vor"], r["tau_vor_lo"], r["tau_vor_hi"]) == (7.0, 6.0, 8.5)
    assert not r["tau_vor_censored"]
    assert math.isnan(r["zbar_std"])


def test_aggregate_by_mu_skips_undefined_values(summary):
    summary.loc[1, "tmsd_slope"] = np.nan            # e.g. an identically zero curve
    summary.loc[1, "tmsd_zero"] = True
    r = st.aggregate_by_mu(summary).set_index("mu").loc[0.1]
    half = sps.t.ppf(0.975, 1) * np.std([1.0, 1.1], ddof=1) / math.sqrt(2)
    assert r["tmsd_slope"] == pytest.approx(1.05)
    assert r["tmsd_slope_hi"] == pytest.approx(1.05 + half)
    assert r["tmsd_zero"]


# Every scalar the stages declare (outputs.md's and the extensions), as summary.csv
# carries them.
OUTPUT_SCALARS = list(QUANTITIES)


def test_aggregate_by_mu_on_the_full_output_contract():
    rng = np.random.default_rng(0)
    n = 7
    table = {"mu": [0.0, 0.0, 0.01, 0.01, 0.01, 0.3, 1.0], "seed": np.arange(n),
             "cycles": rng.integers(10, 100, n)}
    def is_flag(name):
        return name.endswith(("_censored", "_zero")) or name in st.EVERY_RUN_FLAGS

    for name in OUTPUT_SCALARS:
        table[name] = rng.random(n) < 0.3 if is_flag(name) else rng.random(n)
    agg = st.aggregate_by_mu(pd.DataFrame(table))
    assert list(agg["mu"]) == [0.0, 0.01, 0.3, 1.0]
    assert list(agg["n_runs"]) == [2, 3, 1, 1]
    with_ci = {"tmsd_slope", "rmsd_slope", "tmsd_aged_slope", *TAUS}
    for name in OUTPUT_SCALARS:
        assert name in agg                       # every contract column survives
        is_bound = name.endswith(("_lo", "_hi")) and name.rsplit("_", 1)[0] in with_ci
        assert (f"{name}_std" in agg) == (not (is_flag(name) or is_bound or name in with_ci))
    assert agg["tau_qs_censored"].dtype == bool
    # steady holds for a mu only if it holds in every run of it
    runs = pd.DataFrame(table).groupby("mu")["steady"].all()
    assert agg.set_index("mu")["steady"].tolist() == runs.tolist()


def test_aggregate_by_mu_takes_summary_json_records_with_nulls():
    # summary.json writes undefined values as null: a table built from the records
    # has None where summary.csv has NaN; both must aggregate the same.
    records = [dict(mu=0.0, seed=1, cycles=10, rmsd_slope=None, rmsd_slope_lo=None,
                    rmsd_slope_hi=None, tau_qs=8.0, tau_qs_lo=8.0, tau_qs_hi=None,
                    tau_qs_censored=True, zbar=4.0),
               dict(mu=0.0, seed=2, cycles=10, rmsd_slope=None, rmsd_slope_lo=None,
                    rmsd_slope_hi=None, tau_qs=6.0, tau_qs_lo=5.0, tau_qs_hi=7.0,
                    tau_qs_censored=False, zbar=3.0)]
    table = pd.DataFrame.from_records(records)
    from_json = st.aggregate_by_mu(table)
    from_csv = st.aggregate_by_mu(pd.read_csv(io.StringIO(table.to_csv(index=False))))
    pd.testing.assert_frame_equal(from_json, from_csv)
    assert from_json["zbar"].iloc[0] == 3.5 and bool(from_json["tau_qs_censored"].iloc[0])
    assert np.isnan(from_json["rmsd_slope"].iloc[0])


def test_aggregate_by_mu_takes_a_bound_that_no_run_has():
    # One finite tau per mu whose upper bound is null in every run (the bootstrap's
    # upper end beyond the run): the single run's own interval, NaN above.
    records = [dict(mu=0.1, seed=1, cycles=10, tau_cont=6.0, tau_cont_lo=5.0,
                    tau_cont_hi=None, tau_cont_censored=False),
               dict(mu=1.0, seed=1, cycles=10, tau_cont=None, tau_cont_lo=None,
                    tau_cont_hi=None, tau_cont_censored=None)]
    agg = st.aggregate_by_mu(pd.DataFrame.from_records(records))
    assert agg["tau_cont"].iloc[0] == 6.0 and agg["tau_cont_lo"].iloc[0] == 5.0
    assert np.isnan(agg["tau_cont_hi"].iloc[0]) and np.isnan(agg["tau_cont"].iloc[1])


# ------------------------------------------------------------ censored_line_fit
def _line(n=10, slope=2.0, noise=0.3, seed=5):
    rng = np.random.default_rng(seed)
    x = np.linspace(0, 3, n)
    return x, 1.0 + slope * x + rng.normal(0, noise, n)


def test_censored_line_fit_without_bounds_is_least_squares_with_its_t_interval():
    x, y = _line()
    fit = st.censored_line_fit(x, y, np.zeros(x.size, bool))
    ols = sps.linregress(x, y)
    half = sps.t.ppf(0.975, x.size - 2) * ols.stderr
    # Nelder-Mead to 1e-10 and the 1e-6 sigma floor: agreement to 1e-6 relative.
    np.testing.assert_allclose([fit.slope, fit.intercept], [ols.slope, ols.intercept], rtol=1e-6)
    np.testing.assert_allclose([fit.slope_lo, fit.slope_hi],
                               [ols.slope - half, ols.slope + half], rtol=1e-6)
    assert fit.n_points == 10 and fit.n_censored == 0


def test_a_bound_the_line_already_satisfies_changes_nothing():
    x, y = _line()
    censored = np.zeros(x.size, bool)
    censored[-1] = True
    low = y.copy()
    low[-1] -= 10.0  # a lower bound 30 sigma below the line: its probability is 1
    with_bound = st.censored_line_fit(x, low, censored)
    without = st.censored_line_fit(x[:-1], y[:-1], censored[:-1])
    np.testing.assert_allclose(with_bound.slope, without.slope, rtol=1e-6)


def test_a_bound_above_the_line_pulls_it_up():
    x, y = _line()
    censored = np.zeros(x.size, bool)
    censored[-1] = True
    high = y.copy()
    high[-1] += 3.0  # the last point is at least 10 sigma above the others' line
    fit = st.censored_line_fit(x, high, censored)
    assert fit.slope > st.censored_line_fit(x[:-1], y[:-1], censored[:-1]).slope


def test_censored_line_fit_needs_three_exact_points():
    x, y = _line(n=4)
    assert st.censored_line_fit(x, y, np.array([0, 0, 1, 1], bool)) is None
    assert st.censored_line_fit(np.ones(4), y, np.zeros(4, bool)) is None


def test_seed_interval_of_two_seeds_that_agree_within_their_errors():
    """Slopes 0.02 and 0.08, each +-1.96 x 0.05: the spread (s^2 / 2 = 9e-4) is within
    the runs' errors (0.05^2 / 2 = 1.25e-3), so the half-width is q_2 = 4.3 times
    sqrt(1.25e-3) = 0.152, where the t over two seeds gives 12.71 x 0.03 = 0.381."""
    y = np.array([0.02, 0.08])
    lo, hi = st.seed_interval(y, y - 1.96 * 0.05, y + 1.96 * 0.05)
    half = 4.3 * np.sqrt(0.05 ** 2 * (1.96 / st.NORMAL_QUANTILE) ** 2 / 2)
    assert (lo, hi) == pytest.approx((0.05 - half, 0.05 + half), abs=1e-12)
    assert half == pytest.approx(0.152, abs=1e-3)


def test_seed_interval_of_seeds_that_disagree_is_the_t_interval_over_them():
    """One seed caged (0.0 +- 0.02), the other creeping (0.7 +- 0.02): the spread is
    far beyond the runs' errors, and the interval is the t over the two seeds,
    0.35 -+ 12.706 x 0.35 = [-4.10, 4.80]; so it is where a run's interval is unknown."""
    y = np.array([0.0, 0.7])
    t_half = sps.t.ppf(0.975, 1) * 0.35
    lo, hi = st.seed_interval(y, y - 0.02, y + 0.02)
    assert (lo, hi) == pytest.approx((0.35 - t_half, 0.35 + t_half), rel=1e-12)
    agree = np.array([0.30, 0.31])
    lo, hi = st.seed_interval(agree, agree - 1.0, [np.nan, 1.31])
    assert hi - lo == pytest.approx(2 * sps.t.ppf(0.975, 1) * 0.005, rel=1e-12)


def test_aggregate_by_mu_keeps_the_bare_t_interval_beside_the_combined_one():
    table = pd.DataFrame({"mu": [0.1, 0.1, 1.0], "seed": [1, 2, 1],
                          "x": [0.02, 0.08, 0.5], "x_lo": [-0.078, -0.018, 0.4],
                          "x_hi": [0.118, 0.178, 0.6]})
    agg = st.aggregate_by_mu(table).set_index("mu")
    t_half = sps.t.ppf(0.975, 1) * 0.03
    assert (agg.loc[0.1, "x_lo_seeds"], agg.loc[0.1, "x_hi_seeds"]) == pytest.approx(
        (0.05 - t_half, 0.05 + t_half), rel=1e-12)
    assert agg.loc[0.1, "x_hi"] - agg.loc[0.1, "x_lo"] < agg.loc[0.1, "x_hi_seeds"] - \
        agg.loc[0.1, "x_lo_seeds"]
    assert (agg.loc[1.0, "x_lo"], agg.loc[1.0, "x_hi"]) == (0.4, 0.6)   # one run: its own
    assert np.isnan(agg.loc[1.0, "x_lo_seeds"])
