"""The relaxation branches fitted on hand-built sweeps with known laws."""

import numpy as np
import pandas as pd
import pytest

from analysis.report import fits
from analysis.report.fits import fits_table, zone_edges

BELOW = [0.0, 0.001, 0.003, 0.01]
ZONE = [0.03, 0.1]
ABOVE = [0.15, 0.2, 0.3, 0.45, 0.6, 1.0, 10.0]  # the fit takes those up to 0.6


def sweep(rate=150.0, exponent=1.5, noise=0.02, censor_above=None, seed=0, far=None):
    """Two runs per mu: tau = 30 exp(rate mu) below the zone, censored at 500 inside
    (TMSD slope 0), 5 (mu - 0.1)^-exponent above, or ``far`` cycles where mu > 0.6 if
    given (a plateau far from the zone); ln tau scattered by ``noise``."""
    rng = np.random.default_rng(seed)
    rows = []
    for mu in BELOW + ZONE + ABOVE:
        for run in (1, 2):
            inside = mu in ZONE
            tau = 500.0 if inside else (30 * np.exp(rate * mu) if mu < 0.03
                                        else 5 * (mu - 0.1) ** -exponent)
            tau = far if far is not None and mu > 0.6 else tau
            tau *= 1.0 if inside else np.exp(rng.normal(0, noise))
            censored = inside or (censor_above is not None and tau > censor_above)
            tau = min(tau, censor_above) if censor_above and not inside else tau
            rows.append(dict(mu=mu, seed=run, tmsd_slope=0.0 if inside else 1.0,
                             tmsd_slope_lo=np.nan, tmsd_slope_hi=np.nan,
                             tau_cont=tau, tau_cont_lo=tau * (1 if censored else 0.95),
                             tau_cont_hi=np.nan if censored else tau * 1.05,
                             tau_cont_censored=censored))
    return pd.DataFrame(rows)


def row(table, quantity, tau=None):
    rows = table[(table["quantity"] == quantity) & ((table["tau"] == tau) if tau else True)]
    assert len(rows) == 1, (quantity, tau)
    return rows.iloc[0]


def test_zone_edges_lie_between_the_grid_points_around_the_zone():
    edges = zone_edges(sweep())
    assert edges["mu_min"] == (0.03, 0.01, 0.03)
    assert edges["mu_max"] == (0.1, 0.1, 0.15)


def test_no_zone_no_fits():
    table = sweep().assign(tmsd_slope=1.0)
    assert zone_edges(table) is None and fits_table(table).empty


def test_both_laws_are_recovered_within_their_intervals():
    # 8 and 10 points (mu - mu_max <= 0.5) with 2% scatter in ln tau: the slopes are
    # known to a few %.
    fits = fits_table(sweep())
    growth, decay = row(fits, "growth_rate", "tau_cont"), row(fits, "decay_exponent", "tau_cont")
    assert growth["lo"] < 150 < growth["hi"] and growth["value"] == pytest.approx(150, rel=0.05)
    assert growth["prefactor"] == pytest.approx(30, rel=0.05)
    assert decay["lo"] < 1.5 < decay["hi"] and decay["value"] == pytest.approx(1.5, rel=0.05)
    assert decay["prefactor"] == pytest.approx(5, rel=0.05)
    assert (growth["paper"], decay["paper"]) == (200.0, 3.0)
    assert growth["n_runs"] == 8 and decay["n_runs"] == 10 and growth["n_censored"] == 0
    assert decay["edge_spread"] > 0  # moving mu_max into its interval moves the exponent
    assert row(fits, "mu_min")["paper"] == 0.02


def test_censored_times_are_bounds_not_values():
    # tau above 100 cycles is censored at 100: both runs at mu = 0.15 and 0.2 (about 450
    # and 160). Taken as values they would flatten the law; as bounds the fit still
    # finds an exponent near 1.5 with a wider interval.
    fits = fits_table(sweep(censor_above=100.0))
    decay = row(fits, "decay_exponent", "tau_cont")
    assert decay["n_censored"] >= 2
    assert decay["lo"] < 1.5 < decay["hi"]
    values_only = sweep(censor_above=100.0).assign(tau_cont_censored=lambda t: t["mu"].isin(ZONE))
    naive = row(fits_table(values_only), "decay_exponent", "tau_cont")
    assert naive["value"] < decay["value"]


def test_the_power_law_is_fitted_only_near_the_zone(monkeypatch):
    # Far above the zone tau stops falling (a plateau at mu = 1 and 10, as tau_cont on
    # the relaxation scene); the fit over 0 < mu - mu_max <= 0.5 does not see it.
    near = row(fits_table(sweep(far=40.0)), "decay_exponent", "tau_cont")
    assert near["lo"] < 1.5 < near["hi"] and near["mu"] == "0.15 0.2 0.3 0.45 0.6"
    monkeypatch.setattr(fits, "DECAY_SPAN", np.inf)  # every mu above the zone
    assert row(fits_table(sweep(far=40.0)), "decay_exponent", "tau_cont")["value"] < 1.2


def cage_sweep(exponent=-2.0, noise=0.05, seed=0):
    """Two runs per mu of TMSD(t = 1): a plateau of 8e-3 up to mu = 1e-3, 8e-3 (mu /
    1e-3)^exponent beyond (the paper's shrinking cage) to its minimum at mu = 0.03,
    rising again above (2.5x and more the minimum of either law); ln TMSD scattered by
    ``noise``."""
    rng = np.random.default_rng(seed)
    rows = []
    for mu in (0.0, 0.0005, 0.001, 0.002, 0.004, 0.01, 0.03, 0.1, 0.5, 2.0):
        value = 8e-3 * min(1.0, (max(mu, 1e-9) / 1e-3) ** exponent) if mu <= 0.03 \
            else 1e-4 * (mu / 0.1)
        for run in (1, 2):
            rows.append(dict(mu=mu, seed=run, tmsd_1=value * np.exp(rng.normal(0, noise))))
    return pd.DataFrame(rows)


def test_the_cage_law_is_fitted_on_the_flank_only():
    # The flank: below half the plateau (from mu = 0.002, where 8e-3 2^-1.5 = 2.8e-3)
    # to the minimum at 0.03; the plateau's knee (mu = 1e-3) stays out. 8 points with
    # 5% scatter over 1.2 decades: the slope is known to about 0.05.
    table = cage_sweep(exponent=-1.5)
    cage = row(fits_table(table), "tmsd1_exponent", "tmsd_1")
    assert cage["mu"] == "0.002 0.004 0.01 0.03"
    assert cage["edge"] == 0.03 and cage["paper"] == -2.0 and cage["n_runs"] == 8
    assert cage["lo"] < -1.5 < cage["hi"]
    assert cage["value"] == pytest.approx(-1.5, abs=0.1)


def test_the_cage_law_needs_no_zone_and_three_mu_on_its_flank():
    table = cage_sweep()
    assert zone_edges(table) is None  # no TMSD slopes: no zone, the cage law still fitted
    cage = row(fits_table(table), "tmsd1_exponent")
    assert cage["lo"] < -2.0 < cage["hi"]
    flat = table.assign(tmsd_1=lambda t: np.where(t["mu"] < 0.005, 8e-3, 5e-3))
    assert (fits_table(flat)["quantity"] != "tmsd1_exponent").all()
