"""The speed-against-error table (analysis/report/speed_vs_error.py) on hand-made run
records whose means, spreads and costs are known, and its Pareto figure."""

import math

import numpy as np
import pandas as pd
import pytest

from analysis.report.figures.pareto import pareto
from analysis.simulate.engines import lammps
from analysis.report.speed_vs_error import (COLUMNS, OBSERVABLES, best_knob, error_table,
                                     relative_error, scene_rows, speedups)

ISSUE_COLUMNS = ["knob", "value", "wall_seconds", "atom_steps_per_second", "observable",
                 "reference", "value_obs", "rel_error", "noise"]


def runs(scene, values, wall, throughput=1e7, mu=0.1):
    """One record per value: every observable set to it (tmsd_1 to a tenth)."""
    return [dict(scene=scene, mu=mu, seed=k + 1, wall_seconds=wall, cpu_seconds=wall / 2,
                 atom_steps_per_second=throughput,
                 **{name: v / 10 if name == "tmsd_1" else v for name in OBSERVABLES})
            for k, v in enumerate(values)]


VARIANTS = [dict(knob="reference", value="reference", scene="ref", inertial_number=3.6e-4),
            dict(knob="timestep", value=8e-5, scene="dt", inertial_number=3.6e-4),
            dict(knob="strain_rate", value=2.5, scene="fast", inertial_number=9e-3),
            dict(knob="scene", value="default", scene="dflt", inertial_number=1.8e-3)]


@pytest.fixture
def table():
    records = (runs("ref", [3.8, 4.0, 4.2], wall=100.0)         # mean 4, sd 0.2
               + runs("dt", [4.0, 4.0, 4.0], wall=50.0)          # no shift, no spread
               + runs("fast", [5.0, 5.1, 4.9], wall=4.0, throughput=2e7)
               + runs("dflt", [4.1, 4.3, 4.2], wall=30.0))
    return error_table(pd.DataFrame(records), VARIANTS)


def row(table, knob, observable="zbar"):
    return table[(table["knob"] == knob) & (table["observable"] == observable)].iloc[0]


def test_the_issues_columns_come_first_in_its_order(table):
    assert list(table.columns[:9]) == ISSUE_COLUMNS and list(table.columns) == COLUMNS
    assert len(table) == len(VARIANTS) * len(OBSERVABLES)


def test_means_errors_and_the_references_standard_error(table):
    ref, fast = row(table, "reference"), row(table, "strain_rate")
    assert ref["reference"] == ref["value_obs"] == 4.0 and ref["rel_error"] == 0.0
    assert ref["noise"] == pytest.approx(0.2 / math.sqrt(3) / 4)   # sd 0.2, 3 seeds
    assert fast["value_obs"] == pytest.approx(5.0)
    assert fast["rel_error"] == pytest.approx(0.25)
    assert fast["noise_value"] == pytest.approx(0.1 / math.sqrt(3) / 4)
    assert fast["seeds"] == 3 and fast["inertial_number"] == 9e-3
    # the error is relative: the same for tmsd_1, whose values are 10x smaller
    assert row(table, "strain_rate", "tmsd_1")["rel_error"] == pytest.approx(0.25)


def test_significance_weighs_the_shift_against_both_noises(table):
    # noises 2.9% (reference) and 1.4% (default): +5% is inside twice their
    # combination (6.5%), +25% far outside
    assert row(table, "strain_rate")["significant"]
    assert not row(table, "scene")["significant"]
    assert not row(table, "timestep")["significant"]


def test_costs_are_per_run_means_and_pooled_throughput(table):
    fast = row(table, "strain_rate")
    assert fast["wall_seconds"] == 4.0 and fast["atom_steps_per_second"] == pytest.approx(2e7)


@pytest.mark.parametrize("value, reference, expected", [
    (0.0, 0.0, 0.0), (0.1, 0.0, math.nan), (-1.0, 2.0, -1.5), (3.0, -2.0, 2.5)])
def test_relative_error_is_signed_and_undefined_over_a_zero_reference(value, reference,
                                                                      expected):
    np.testing.assert_equal(relative_error(value, reference), expected)


def test_an_observable_undefined_in_some_runs_is_averaged_over_the_others():
    records = runs("ref", [3.0, 5.0], wall=1.0) + runs("dt", [4.0, 6.0], wall=1.0)
    records[1]["tmsd_1"] = math.nan
    out = error_table(pd.DataFrame(records), VARIANTS[:2])
    ref = row(out, "reference", "tmsd_1")
    assert ref["reference"] == pytest.approx(0.3) and ref["seeds"] == 1
    assert math.isnan(ref["noise"])   # one seed: no spread


def test_a_variant_without_runs_is_an_error():
    with pytest.raises(ValueError, match="no runs of dt"):
        error_table(pd.DataFrame(runs("ref", [1.0, 2.0], wall=1.0)), VARIANTS[:2])


def test_ranking_puts_unbiased_speed_first(table):
    ranked = speedups(table)
    assert list(ranked["knob"]) == ["timestep", "scene", "strain_rate"]
    assert ranked.loc[0, "speedup"] == 2.0
    assert ranked.loc[0, "max_abs_error"] == pytest.approx(0, abs=1e-15)
    assert best_knob(table)["knob"] == "timestep"
    assert best_knob(table, min_speedup=10)["knob"] == "strain_rate"  # 25x, biased
    assert best_knob(table, min_speedup=100) is None


def test_scene_rows_select_a_scene_by_name(table):
    rows = scene_rows(table, "default")
    assert list(rows["observable"]) == list(OBSERVABLES)
    assert rows["rel_error"].iloc[0] == pytest.approx(0.05)
    assert scene_rows(table, "tiny").empty


def test_pareto_draws_one_panel_per_observable_at_the_tables_cost_and_error(table):
    fig = pareto(table, highlight="default")
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == len(OBSERVABLES)
    assert all(ax.get_xscale() == ax.get_yscale() == "log" for ax in visible)
    zbar = visible[0]
    assert zbar.get_ylabel() == r"|rel. error| of $\bar Z$"
    # the reference's cost line, a point per knob at (CPU s, |rel_error|), the scene's star
    cost_line, timestep, strain_rate, star = zbar.get_lines()
    assert list(cost_line.get_xdata()) == [50.0] * 2
    assert (list(strain_rate.get_xdata()), list(strain_rate.get_ydata())) == (
        [2.0], [pytest.approx(row(table, "strain_rate")["rel_error"])])
    # no error at all: drawn hollow at the floor, a decade below the smallest error
    assert list(timestep.get_xdata()) == [25.0] and timestep.get_markerfacecolor() == "none"
    scene_error = abs(row(table, "scene")["rel_error"])
    assert list(timestep.get_ydata()) == [pytest.approx(scene_error / 10)]
    assert (star.get_marker(), list(star.get_xdata()), list(star.get_ydata())) == (
        "*", [15.0], [pytest.approx(scene_error)])
    assert star.get_markersize() == 9     # the highlighted scene


LOG = """Loop time of 2.5 on 1 procs for 15000 steps with 766 atoms

Performance: 4.3 tau/day
32.0% CPU use with 1 MPI tasks x 1 OpenMP threads
...
Loop time of 1.0 on 1 procs for 100 steps with 766 atoms

Performance: 1.2 tau/day
99.5% CPU use with 1 MPI tasks x 1 OpenMP threads
"""


def test_cpu_seconds_are_loop_times_weighted_by_the_engines_cpu_use():
    assert lammps.cpu_seconds(LOG) == pytest.approx(2.5 * 0.32 + 0.995)
    assert lammps.loop_times(LOG) == (3.5, 15100 * 766)
    # a loop whose CPU line is missing: no total rather than an undercount
    assert math.isnan(lammps.cpu_seconds(LOG.replace("32.0% CPU use", "")))
