"""The claims table: every claim holds on a paper-like synthetic sweep, fails on one
built to violate it, and is undecided when the sweep cannot decide it.

``paper_like_summary`` is also the synthetic summary.csv of tests/report/test_figures.py."""

import numpy as np
import pandas as pd
import pytest

from analysis.report import claims
from analysis.report.claims import FAILS, HOLDS, UNDECIDED, evaluate_claims
from analysis.common.statistics import aggregate_by_mu
from analysis.report.tables import GLASS_SLOPE, per_mu
from analysis.dynamics.outputs import TAUS
from analysis.report.summary import SCALARS

MU = np.array([0, 1e-4, 1e-3, 5e-3, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 10.0])


def paper_like_summary(mu=MU, seeds=(1, 2), noise=0.002, seed=0) -> pd.DataFrame:
    """summary.csv rows (every scalar of outputs.md) shaped like the paper's curves:
    Z-bar 4.1 -> 3.1, C-bar 1 -> 1.9, eta_slide falling, eta_lock rising, eta_break
    low with a rise at the largest mu, phi falling, a glass zone 0.02..0.2 (slope ~0)
    holding the minimum of TMSD(t=1) and the peak of every relaxation time (censored
    at 0.05), and the RMSD identically zero at mu = 0 (slope NaN)."""
    rng = np.random.default_rng(seed)
    rows = []
    mu = np.asarray(mu, dtype=float)
    glass = (mu >= 0.02) & (mu <= 0.2)
    for s in seeds:
        def jitter(x, scale=noise):
            return np.asarray(x, dtype=float) + scale * rng.standard_normal(mu.size)

        z = jitter(3.1 + 1.0 / (1 + (mu / 0.2) ** 2))
        c = jitter(1 + 0.9 * mu / (mu + 0.005))
        slide = jitter(0.9 / (1 + mu / 0.05))
        brk = jitter(np.where(mu == mu.max(), 0.06, 0.03), noise / 4)
        slope = np.where(glass, 0.05, 1.0) + jitter(np.zeros(mu.size), 0.01)
        with np.errstate(divide="ignore"):  # the plateau to 1e-3, mu^-2 to the minimum at 0.1
            cage = 0.1 * np.minimum(1.0, (mu / 1e-3) ** -2.0)
        tmsd_1 = np.exp(jitter(np.log(np.where(mu <= 0.1, cage,
                                               np.minimum(1e-5 * (mu / 0.1) ** 4, 0.05))),
                               0.05))
        with np.errstate(divide="ignore", over="ignore"):  # the paper's laws: exp(200 mu), (mu - 0.2)^-3
            flanks = np.where(mu < 0.02, 5.0 * np.exp(200 * mu), 0.3 * np.abs(mu - 0.2) ** -3.0)
        tau = np.where(glass, 500.0, flanks) * (1 + jitter(0 * mu, 0.02))
        row = {
            "mu": mu, "seed": s, "cycles": 1000,
            "tmsd_slope": slope, "tmsd_slope_lo": slope - 0.05, "tmsd_slope_hi": slope + 0.05,
            "rmsd_slope": np.where(mu == 0, np.nan, np.where(glass, 2.0, 1.0)),
            "tmsd_1": tmsd_1, "rmsd_1": np.where(mu == 0, 0.0, 0.02 * tmsd_1 / tmsd_1.max()),
            "zbar": z, "z_gamma0": z + 0.05, "z_gammamax": z - 0.05,
            "cbar": c, "cbar_gamma0": c - 0.02, "cbar_gammamax": c + 0.02,
            "cpp": z * c / 2 * 1.01, "cprime": c * 1.01,
            "phi": jitter(0.84 - 0.03 * mu / (mu + 0.1), noise / 4),
            "rattler_fraction": jitter(0.01 + 0.05 * mu / (mu + 0.3), noise / 4),
            "eta_break": brk, "eta_slide": slide, "eta_lock": 1 - slide - brk,
            "eta_break_any": brk + 0.1,
            "wall_pressure": 98100.0, "wall_seconds": 10.0, "atom_steps_per_second": 1e6,
        }
        row["rmsd_slope_lo"] = row["rmsd_slope"] - 0.1
        row["rmsd_slope_hi"] = row["rmsd_slope"] + 0.1
        for name in TAUS:
            censored = mu == 0.05
            row[name] = np.where(censored, 1000.0, tau)
            row[f"{name}_lo"] = np.where(censored, 1000.0, tau * 0.9)
            row[f"{name}_hi"] = np.where(censored, np.nan, tau * 1.1)
            row[f"{name}_censored"] = censored
        for k, cls in enumerate(("le1", "mid", "gt199")):
            centre = (1e-4, 0.02, 1.0)[k]
            frac = 0.8 * np.exp(-np.log10((mu + 1e-6) / centre) ** 2 / 2)
            row[f"cluster_fraction_{cls}"] = frac
            row[f"cluster_xextent_{cls}"] = np.minimum(1.0, 1.3 * frac)
            row[f"cluster_dimension_{cls}"] = 1.2 + 0.6 * frac
        rows.append(pd.DataFrame({k: (v if np.ndim(v) else np.repeat(v, mu.size))
                                  for k, v in row.items()}))
    table = pd.concat(rows, ignore_index=True)
    table["steady"] = True
    return table[["mu", "seed", "cycles", "steady"] + list(SCALARS)].sort_values(["mu", "seed"])


def verdicts(table) -> dict:
    result = evaluate_claims(table)
    return dict(zip(result["claim"], result["verdict"]))


def claim_text(start: str) -> str:
    (match,) = [c.claim for c in claims.CLAIMS if c.claim.startswith(start)]
    return match


def test_every_claim_holds_on_a_paper_like_sweep():
    result = evaluate_claims(paper_like_summary())
    assert list(result.columns) == ["claim", "verdict", "evidence", "tolerance"]
    assert len(result) == len(claims.CLAIMS)
    bad = result[result["verdict"] != HOLDS]
    assert bad.empty, bad.to_string()
    assert result["evidence"].str.len().min() > 10
    assert result["tolerance"].str.len().min() > 5


def test_summary_and_its_aggregate_give_the_same_table():
    # but for the fitted branches: from the rows each run is a point, from the
    # aggregate (summary_by_mu.csv, which counts each mu's caged runs) each mu's mean
    summary = paper_like_summary()
    fitted = [c.claim for c in claims.CLAIMS if c.uses_fits]
    by_run, by_mu = (evaluate_claims(t).set_index("claim")
                     for t in (summary, per_mu(summary)))
    pd.testing.assert_frame_equal(by_run.drop(fitted), by_mu.drop(fitted))
    assert (by_run.loc[fitted, "verdict"] == by_mu.loc[fitted, "verdict"]).all()


def _edit(**columns):
    """A paper-like summary with columns replaced by functions of (mu, old column)."""
    table = paper_like_summary()
    for name, change in columns.items():
        table[name] = change(table["mu"].to_numpy(), table[name].to_numpy())
    return table


VIOLATIONS = {
    "Every run is in steady": dict(steady=lambda mu, s: mu != 0.1),
    "Z-bar falls": dict(zbar=lambda mu, z: 4.0 + 0 * z),
    "Z-bar decreases": dict(zbar=lambda mu, z: z + np.where(mu == 0.02, 0.4, 0.0)),
    "C-bar rises": dict(cbar=lambda mu, c: 1.0 + 0 * c),
    "eta_slide falls": dict(eta_slide=lambda mu, s: s + np.where(mu == 0.1, 0.3, 0.0)),
    "eta_lock rises": dict(eta_lock=lambda mu, s: s[::-1].copy()),
    "C^pp ~": dict(cpp=lambda mu, c: c * np.where(mu == 1.0, 1.2, 1.0)),
    "TMSD(t=1) is non": dict(tmsd_1=lambda mu, y: 0.1 / (1 + 100 * mu)),
    # the cage shrinking half as fast: exponent -1 on the flank, the minimum kept
    "TMSD(t=1) falls": dict(tmsd_1=lambda mu, y: np.sqrt(0.1 * y)),
    "A glass zone": dict(tmsd_slope=lambda mu, s: 1.0 + 0 * s,
                         tmsd_slope_lo=lambda mu, s: 0.9 + 0 * s,
                         tmsd_slope_hi=lambda mu, s: 1.1 + 0 * s),
    "eta_break": dict(eta_break=lambda mu, b: np.where(mu == 0.01, 0.3, b)),
    "phi decreases": dict(phi=lambda mu, p: 0.80 + 0.03 * mu / (mu + 0.1)),
    "Relaxation times": {name: (lambda mu, t: 1.0 + 0 * t) for name in TAUS}
    | {f"{name}_censored": (lambda mu, c: np.zeros_like(c, dtype=bool)) for name in TAUS},
    # half the paper's rate below mu_min; a slower power law above mu_max
    "Below mu_min": {name: (lambda mu, t: np.where(mu < 0.02, t * np.exp(-100 * mu), t))
                     for name in TAUS},
    "Above mu_max": {name: (lambda mu, t: np.where(mu > 0.2, t * np.abs(mu - 0.2) ** 1.5, t))
                     for name in TAUS},
    # the maximum of C^pp at the smallest mu, falling from there (tau unchanged)
    "C^pp is non": dict(cpp=lambda mu, c: 4.0 - 0.1 * np.log10(mu + 1e-5)),
    # C^pp against the times: largest where they are shortest
    "C^pp predicts": dict(cpp=lambda mu, c: 3.0 + 0.5 * (np.abs(mu - 0.07) < 0.06)
                          - 0.5 * np.where((mu < 0.02) | (mu > 0.2), 0.0, 1.0)),
}


@pytest.mark.parametrize("start", VIOLATIONS)
def test_a_violated_claim_does_not_hold_and_only_it(start):
    got = verdicts(_edit(**VIOLATIONS[start]))
    assert got.pop(claim_text(start)) == FAILS
    # the other claims are untouched by the edit, except those built on the same data
    related = {"Z-bar falls": ["Z-bar decreases", "C^pp ~"], "Z-bar decreases": ["C^pp ~"],
               "C-bar rises": ["C^pp ~"],
               "TMSD(t=1) is non": ["TMSD(t=1) falls"],
               "A glass zone": ["TMSD(t=1) is non", "Below mu_min", "Above mu_max", "C^pp is non"],
               "Relaxation times": ["Below mu_min", "Above mu_max", "C^pp predicts"],
               "C^pp is non": ["C^pp ~", "C^pp predicts"],
               "C^pp predicts": ["C^pp ~", "C^pp is non"]}
    for other in related.get(start, []):
        got.pop(claim_text(other))
    assert set(got.values()) == {HOLDS}, got


def test_a_minimum_outside_the_glass_zone_does_not_hold():
    table = _edit(tmsd_1=lambda mu, y: np.where(mu == 0.5, 1e-6, y))
    assert verdicts(table)[claim_text("TMSD(t=1) is non")] == FAILS


def test_a_single_mu_decides_nothing_about_the_mu_dependence():
    # the steady state is each run's own: one mu decides it
    for mus in ([0.1], [0.0, 1.0]):
        got = verdicts(paper_like_summary(mu=mus))
        assert got.pop(claim_text("Every run is in steady")) == HOLDS
        assert set(got.values()) == {UNDECIDED}


def test_one_unsteady_seed_makes_its_mu_unsteady_and_an_undecided_one_cannot_tell():
    table = paper_like_summary(mu=[0.01, 0.1])
    steady = claim_text("Every run is in steady")
    one = table.copy()
    one["steady"] = ~((one["mu"] == 0.1) & (one["seed"] == 2))
    result = evaluate_claims(one).set_index("claim").loc[steady]
    assert result["verdict"] == FAILS and "not steady at mu 0.1" in result["evidence"]
    assert aggregate_by_mu(one)["steady"].tolist() == [True, False]
    short = table.astype({"steady": object})
    short.loc[short["mu"] == 0.1, "steady"] = None   # too short to tell
    assert verdicts(short)[steady] == UNDECIDED
    assert aggregate_by_mu(short)["steady"].tolist() == [True, None]


def test_missing_or_nan_data_is_not_enough_data():
    table = paper_like_summary()
    for name in ("zbar", "cbar", "cpp", "eta_slide", "eta_lock", "eta_break", "phi",
                 "tmsd_1", "tmsd_slope") + TAUS:
        table[name] = np.nan
    table["steady"] = None
    assert set(verdicts(table).values()) == {UNDECIDED}
    assert set(verdicts(pd.DataFrame({"mu": [], "seed": []})).values()) == {UNDECIDED}


def test_a_sweep_short_of_the_papers_ends_cannot_decide_the_end_values():
    got = verdicts(paper_like_summary(mu=[1e-3, 0.01, 0.05, 0.1]))
    assert got[claim_text("Z-bar falls")] == UNDECIDED
    assert got[claim_text("C-bar rises")] == UNDECIDED


def test_no_mu_in_the_papers_glass_zone_cannot_show_its_absence():
    got = verdicts(paper_like_summary(mu=[0, 1e-3, 0.01, 0.5, 1.0]))
    assert got[claim_text("A glass zone")] == UNDECIDED


def test_seeds_that_split_in_the_zone_leave_the_zone_undecided_and_say_where():
    # At each mu of the zone one seed is caged and the other diffuses: no mu has every
    # run caged, but that is not the zone's absence (longer runs may cage the others).
    # Every seed diffusing is.
    table = paper_like_summary()
    zone = (table["mu"] >= 0.02) & (table["mu"] <= 0.2)
    split = table.copy()
    diffusing = zone & (split["seed"] == 2)
    split.loc[diffusing, ["tmsd_slope", "tmsd_slope_lo", "tmsd_slope_hi"]] = (0.9, 0.8, 1.0)
    assert per_mu(split)["n_caged"].max() == 1
    assert claims.glass_zone(per_mu(split)) is None
    # nor does the per-mu bound of an old aggregate (no n_caged) read a mu as caged
    assert claims.glass_zone(aggregate_by_mu(split)) is None
    got = evaluate_claims(split).set_index("claim")
    row = got.loc[claim_text("A glass zone")]
    assert row["verdict"] == UNDECIDED
    assert ("its runs disagree at mu 0.02 (caged: seed 1 of 2), 0.05 (caged: seed 1 of 2), "
            "0.1 (caged: seed 1 of 2), 0.2 (caged: seed 1 of 2)") in row["evidence"]
    everywhere = split.copy()
    everywhere.loc[zone, ["tmsd_slope", "tmsd_slope_lo", "tmsd_slope_hi"]] = (0.9, 0.8, 1.0)
    assert verdicts(everywhere)[claim_text("A glass zone")] == FAILS
    # an aggregate has no runs to tell: the bound decides, as before
    assert verdicts(aggregate_by_mu(split))[claim_text("A glass zone")] == FAILS


def test_a_mu_is_in_the_zone_when_every_seed_is_caged_on_its_own():
    # The headline scene's case at mu = 0.05: both seeds caged, aged slopes -0.05 +- 0.1
    # and 0.15 +- 0.04 (bounds 0.05 and 0.19), yet the per-mu interval over the two
    # (their own errors and their spread, t with one degree of freedom) reaches past
    # 0.2. Every seed caged puts the mu in the zone; a mu where one seed of two
    # diffuses (0.2 here) is outside it, and the evidence says so.
    table = paper_like_summary()
    table.loc[table["mu"] == 0.05, ["tmsd_slope", "tmsd_slope_lo", "tmsd_slope_hi"]] = \
        np.array([[-0.05, -0.15, 0.05], [0.15, 0.11, 0.19]])
    table.loc[(table["mu"] == 0.2) & (table["seed"] == 2),
              ["tmsd_slope", "tmsd_slope_lo", "tmsd_slope_hi"]] = (0.9, 0.8, 1.0)
    agg = per_mu(table)
    at = agg.set_index("mu")
    assert at.loc[0.05, "tmsd_slope_hi"] > GLASS_SLOPE  # the per-mu bound cannot decide
    assert (at.loc[0.05, "n_caged"], at.loc[0.2, "n_caged"], at.loc[0.0, "n_caged"]) == (2, 1, 0)
    assert claims.glass_zone(agg) == (0.02, 0.1)
    row = evaluate_claims(table).set_index("claim").loc[claim_text("A glass zone")]
    assert row["verdict"] == HOLDS
    assert "glass zone (every run caged) mu = 0.02..0.1" in row["evidence"]
    assert "outside it, seeds split at mu 0.2 (caged: seed 1 of 2)" in row["evidence"]
    assert "0.05: 2 of 2" in row["evidence"]


def test_censored_times_are_lower_bounds():
    # every glass-zone time censored: the peak is a bound, the flanks are known and
    # smaller, so re-entrance still holds
    table = paper_like_summary()
    glass = (table["mu"] >= 0.02) & (table["mu"] <= 0.2)
    for name in TAUS:
        table.loc[glass, f"{name}_censored"] = True
    assert verdicts(table)[claim_text("Relaxation times")] == HOLDS
    # flanks censored as well: nothing can be shown smaller than the peak
    for name in TAUS:
        table[f"{name}_censored"] = True
    assert verdicts(table)[claim_text("Relaxation times")] == UNDECIDED


def test_monotonic_within_error_bars():
    assert claims.monotonic([1.0, 0.8, 0.81, 0.5], [0, 0, 0, 0], -1, 0.02)[0]
    assert not claims.monotonic([1.0, 0.8, 0.9, 0.5], [0, 0, 0, 0], -1, 0.02)[0]
    # the same rise is within two sigma of noisy points
    assert claims.monotonic([1.0, 0.8, 0.9, 0.5], [0, 0.05, 0.05, 0], -1, 0.02)[0]
    # flat is not a fall
    assert not claims.monotonic([1.0, 1.0, 1.0], [0, 0, 0], -1, 0.02)[0]


def test_glass_zone_uses_the_upper_bound_of_the_slope():
    agg = pd.DataFrame({"mu": [0.0, 0.1, 0.2, 1.0], "tmsd_slope": [1.0, 0.1, 0.15, 1.0],
                        "tmsd_slope_hi": [1.1, 0.18, 0.3, 1.1]})
    assert claims.glass_zone(agg) == (0.1, 0.1)
    assert claims.glass_zone(agg.assign(tmsd_slope_hi=np.nan)) == (0.1, 0.2)
    assert claims.glass_zone(agg.assign(tmsd_slope=1.0, tmsd_slope_hi=1.1)) is None


def test_concordance_counts_only_pairs_whose_order_is_known():
    score = np.array([1.0, 2.0, 3.0, 4.0])
    # exact 10 and 20; bounds >= 30 and >= 5: the bound 30 outlasts both exact times,
    # the bound 5 outlasts nothing known, and two bounds are never ordered
    time = np.array([10.0, 30.0, 20.0, 5.0])
    censored = np.array([False, True, False, True])
    (c,), pairs = claims.concordance(score, time, censored)
    # known: 30 > 10, 30 > 20, 20 > 10: scores 2 > 1 yes, 2 > 3 no, 3 > 1 yes
    assert pairs == 3 and c == pytest.approx(2 / 3)
    (c,), _ = claims.concordance(np.ones(4), time, censored)
    assert c == 0.5  # ties in score count half
    (c,), pairs = claims.concordance(score, time, np.ones(4, bool))
    assert pairs == 0 and np.isnan(c)


def test_caged_needs_a_flat_slope_and_a_late_tmsd_inside_the_cage():
    """Four mu: caged (slope bound 0.1, late TMSD 0.004 cm^2 < 0.01), creeping slowly
    (bound 0.15 but late TMSD 0.05: far past the cage), diffusing (bound 0.9), and an
    old summary without tmsd_late (judged by its slope, 0.1)."""
    from analysis.report.tables import caged, glass_zone
    agg = pd.DataFrame({"mu": [0.01, 0.03, 1.0, 2.0],
                        "tmsd_slope": [0.05, 0.1, 0.8, 0.05],
                        "tmsd_slope_hi": [0.1, 0.15, 0.9, 0.1],
                        "tmsd_late": [0.004, 0.05, 1.0, np.nan],
                        "tmsd_cage": [0.01, 0.01, 0.01, np.nan]})
    assert caged(agg).tolist() == [True, False, False, True]
    assert glass_zone(agg.iloc[:3]) == (0.01, 0.01)


def test_caged_reads_the_aged_pack_where_it_was_measured():
    """A run that flared early and froze: its all-origin slope bound is 0.9 and its
    late TMSD 0.05 (past the cage), its aged pack's 0.05 and 1e-4: caged. The same
    row without the aged columns is not; a row whose aged slope is NaN falls back."""
    from analysis.report.tables import caged
    agg = pd.DataFrame({"mu": [0.1, 0.2], "tmsd_slope": [0.8, 0.8],
                        "tmsd_slope_hi": [0.9, 0.9], "tmsd_late": [0.05, 0.05],
                        "tmsd_cage": [0.01, 0.01], "tmsd_aged_slope": [0.0, np.nan],
                        "tmsd_aged_slope_hi": [0.05, np.nan],
                        "tmsd_aged_late": [1e-4, np.nan]})
    assert caged(agg).tolist() == [True, False]
    assert caged(agg.drop(columns=[c for c in agg if "aged" in c])).tolist() == [False, False]
