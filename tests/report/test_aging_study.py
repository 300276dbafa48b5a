"""The aging-and-size study's measurements on hand-built runs with known answers."""

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from analysis.report import aging_study as study


def test_longest_below_counts_the_longest_stretch():
    values = np.array([1, 0, 0, 1, 0, 0, 0, np.nan, 0, 1.0])
    assert study.longest_below(values, 0.5) == 3      # NaN breaks the stretch of four
    assert study.longest_below(np.ones(5), 0.5) == 0
    assert study.longest_below(np.zeros(7), 0.5) == 7


def test_age_bins_average_what_the_run_reaches():
    cycle = np.arange(10, 400.0)
    got = study.in_bins(cycle, np.where(cycle < 100, 2.0, 1.0))
    assert got["10-100"] == 2.0 and got["100-300"] == 1.0 and got["300-800"] == 1.0
    assert np.isnan(got["800-1500"])


def _run(cycle, tmsd, moving, seed=1, n_mobile=1000):
    return xr.Dataset({"tmsd_cycle": ("cycle", tmsd), "moving_cycle": ("cycle", moving)},
                      coords={"cycle": cycle}, attrs={"n_mobile": n_mobile, "seed": seed})


def _summary(seed=1, slope=1.0, hi=1.1, late=0.5, mu=0.0):
    return pd.Series({"mu": mu, "seed": seed, "cycles": 3000, "tmsd_slope": slope,
                      "tmsd_slope_lo": slope - 0.1, "tmsd_slope_hi": hi, "tau_cont": 50,
                      "tau_cont_lo": 40, "tau_cont_hi": 60, "tau_tmsd": 30,
                      "tau_tmsd_lo": 20, "tau_tmsd_hi": 40, "tau_cont_censored": False,
                      "tau_tmsd_censored": False, "tmsd_1": 1e-2, "tmsd_late": late,
                      "tmsd_cage": 0.01, "eta_break": 0.1, "cbar": 1.0, "quiet_fraction": 0,
                      "drift_wall_height_cycle": 0.0, "drift_wall_height_cycle_se": 0.01})


def test_a_steady_run_and_one_that_goes_quiet_for_good():
    """Both 3000 cycles. The first keeps a one-cycle TMSD of 1e-2 (log-normal noise);
    the second decays from 1e-2 to 1e-5 by cycle 2000 and stays there: stuck for about
    a thousand cycles, not steady from cycle 1000."""
    rng = np.random.default_rng(4)
    cycle = np.arange(10, 3010.0)
    noise = 10 ** rng.normal(0, 0.2, cycle.size)
    steady = study.run_row("S1", _summary(), _run(cycle, 1e-2 * noise, np.full(cycle.size, 0.5)))
    decay = 1e-2 * 10 ** (-3 * np.clip((cycle - 10) / 1990, 0, 1)) * noise
    quiet = study.run_row("S1", _summary(seed=2), _run(cycle, decay, np.where(
        decay < 1e-4, 0.0, 0.5)))
    assert steady["steady_late"] is True and steady["longest_still"] == 0
    assert quiet["steady_late"] is False and quiet["longest_still"] > 900
    assert quiet["quiet_800-1500"] > 0.1 and steady["quiet_800-1500"] == 0
    table = pd.DataFrame([steady, quiet])
    row = study.verdicts(table, long_arm="S1", small="S1", large="S2", rate="S3",
                         zone="S4").set_index("question").iloc[0]
    assert row.verdict == "still ages"


def test_the_rate_verdict_uses_the_seeds_prediction_interval():
    """Three seeds at 1e-2, 1.2e-2, 0.9e-2 in a bin: a fourth at 1.1e-2 is inside, one
    at 1e-3 is far outside."""
    base = {f"tmsd_cycle_{c0}-{c1}": np.nan for c0, c1 in study.AGE_BINS}
    small = pd.DataFrame([dict(base, arm="S1", seed=s, **{"tmsd_cycle_100-300": v})
                          for s, v in ((1, 1e-2), (2, 1.2e-2), (3, 0.9e-2))])
    inside = pd.DataFrame([dict(base, arm="S3", seed=1, **{"tmsd_cycle_100-300": 1.1e-2})])
    outside = inside.assign(**{"tmsd_cycle_100-300": 1e-3})
    assert study._rate(small, inside)[1] == "inside"
    assert study._rate(small, outside)[1] == "outside"
    assert study._rate(small.iloc[:1], inside)[1] == "not enough data"


def test_the_zone_verdict_needs_every_seed_caged():
    runs = pd.DataFrame({"seed": [1, 2], "caged": [True, False], "tmsd_slope_hi": [0.1, 0.8],
                         "tmsd_aged_slope_hi": [0.05, 0.3], "tmsd_aged_late": [1e-4, 0.02],
                         "tmsd_late": [1e-3, 0.5], "tmsd_cage": [0.01, 0.01]})
    question, verdict, numbers = study._zone(runs)
    assert verdict == "some seeds creep"
    assert "upper bound seed 1: 0.05, seed 2: 0.3" in numbers   # the aged pack's, read first
    assert study._zone(runs.assign(caged=True))[1] == "cages"


def test_the_study_figures_draw_a_line_per_run():
    from analysis.report.figures import aging
    age = lambda seed, level: xr.Dataset(
        {"age_cycle": ("age", [15.0, 25, 35]), "age_tmsd": ("age", [level] * 3),
         "age_quiet": ("age", [0, 0.5, 1.0]), "age_wall_height": ("age", [30, 29.9, 29.8])},
        attrs={"seed": seed})
    fig = aging.study_aging({"S1": [age(11, 1e-2), age(12, 1e-3)], "S4": [age(11, 1e-5)]})
    assert sum(len(ax.get_lines()) for ax in fig.axes) == 3 * 3
    wall = [line.get_ydata() for ax in fig.axes if "wall" in ax.get_ylabel()
            for line in ax.get_lines()]
    np.testing.assert_allclose(wall[0], [0, -0.1, -0.2])
    pdf = lambda seed: xr.Dataset({"cbar_particle_pdf": ("cbar_bin", [0.2, 0.5, 0.3])},
                                  coords={"cbar_bin": [3.0, 4.0, 5.0]}, attrs={"seed": seed})
    fig = aging.cbar_early_late({"mu = 0": ([pdf(11)], [pdf(11), pdf(12)])})
    styles = [line.get_linestyle() for line in fig.axes[0].get_lines()]
    assert styles == ["--", "-", "-"]


def hand_drawn_window():
    """Four disks (0-3) and a wall atom (4) over two window cycles. Cycle 10: 0-1
    present at every sample (C-bar^ij 1), 1-2 at 60 % of them, 2-3 at 20 %; cycle 11:
    0-1 at 40 %, 0-2 at every sample."""
    return xr.Dataset({"i": ("contact", [0, 1, 2, 0, 0]), "j": ("contact", [1, 2, 3, 1, 2]),
                       "cycle": ("contact", [10, 10, 10, 11, 11]),
                       "cbar": ("contact", [1.0, 0.6, 0.2, 0.4, 1.0 - 1e-12])},
                      coords={"atom": np.arange(5)})


def test_cbar_particle_under_each_definition_of_a_contacts_constraint():
    window = hand_drawn_window()
    # per (cycle, disk), the disks that touch another: cycle 10 disks 0-3, cycle 11 0-2
    assert study.cbar_particle_as(window, "average").tolist() == pytest.approx(
        [1.0, 1.6, 0.8, 0.2, 1.4, 0.4, 1.0])
    assert study.cbar_particle_as(window, "throughout").tolist() == [1, 1, 0, 0, 1, 0, 1]
    assert study.cbar_particle_as(window, "majority").tolist() == [1, 2, 1, 0, 1, 0, 1]
    assert study.cbar_particle_as(window, "any").tolist() == [1, 2, 2, 1, 2, 1, 1]
    assert study.integer_peaks(np.array([4, 5, 4, 4.2, 5, 3, 6.4])) == [
        (4, pytest.approx(3 / 7)), (5, pytest.approx(2 / 7))]


def test_the_definitions_figure_draws_each_reading():
    from analysis.report.figures import aging as figures
    fig = figures.cbar_definitions([hand_drawn_window()], ["average", "majority", "any"])
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["average (the project's)", "present majority", "present at any sample"]


def test_tau_cont_by_age_measures_each_window_on_its_own():
    """Window 0 (frames 0-9): one contact present throughout, never relaxes (censored
    at 9). Window 1 (frames 10-19): a new contact every frame, each gone at the next:
    P(0) = 1, P(1) = 0, tau = 1 - 1/e. A contact with a wall atom (3) never counts, and
    a window the run does not hold (frames 20-29) is left out."""
    frames = np.arange(20)
    i = np.r_[np.zeros(10), np.ones(10), [0]].astype(int)
    j = np.r_[np.ones(10), np.full(10, 2), [3]].astype(int)
    # window 1: disk 1 meets disk 2 only at even frames, so no contact lasts two frames
    present = np.r_[np.ones(10, bool), frames[10:] % 2 == 0, [True]]
    contacts = xr.Dataset({"i": ("record", i[present]), "j": ("record", j[present]),
                           "frame": ("record", np.r_[frames, [5]][present])})
    mobile = np.array([True, True, True, False])
    rows = study.tau_cont_by_age(contacts, mobile, 20, starts=(0, 10, 20), width=10)
    assert [r["first_frame"] for r in rows] == [0, 10]
    assert rows[0]["tau_cont"] == 9 and rows[0]["censored"]
    assert rows[1]["tau_cont"] == pytest.approx(1 - np.exp(-1)) and not rows[1]["censored"]
    assert np.isnan(rows[0]["p_contact_100"])


def test_tau_cont_by_age_adds_the_runs_last_window_when_it_ends_between_starts():
    """Windows of 10 at starts 0 and 40: a run of 25 frames holds only the first, and
    its last window (frames 15-24) starts 15 frames, more than half a window, later;
    a run of 14 frames ends too close to the first window to add one."""
    contacts = xr.Dataset({"i": ("record", np.zeros(25, int)), "j": ("record", np.ones(25, int)),
                           "frame": ("record", np.arange(25))})
    mobile = np.array([True, True])
    rows = study.tau_cont_by_age(contacts, mobile, 25, starts=(0, 40), width=10)
    assert [r["first_frame"] for r in rows] == [0, 15]
    assert all(r["censored"] and r["tau_cont"] == 9 for r in rows)
    assert [r["first_frame"] for r in study.tau_cont_by_age(contacts, mobile, 14,
                                                            starts=(0, 40), width=10)] == [0]
