"""summary.json and summary.csv: the scalars the stages declare, in outputs.md's order."""

import math
from pathlib import Path

import pytest

from analysis.common.engine_cost import cost_scalars
from analysis.report.summary import (QUANTITIES, RUN_KEYS, SCALARS, column_dictionary,
                                     dictionaries, run_summary, scene_table)

# The contract: outputs.md, "Scalars", spelt out once here so that a change to any
# stage's declarations that renames, drops or reorders a column fails.
OUTPUTS_MD_SCALARS = [
    "tmsd_slope", "tmsd_slope_lo", "tmsd_slope_hi",
    "rmsd_slope", "rmsd_slope_lo", "rmsd_slope_hi",
    "tmsd_1", "rmsd_1",
    "tau_cont", "tau_cont_lo", "tau_cont_hi", "tau_cont_censored",
    "tau_vor", "tau_vor_lo", "tau_vor_hi", "tau_vor_censored",
    "tau_qs", "tau_qs_lo", "tau_qs_hi", "tau_qs_censored",
    "tau_tmsd", "tau_tmsd_lo", "tau_tmsd_hi", "tau_tmsd_censored",
    "zbar", "z_gamma0", "z_gammamax", "cbar", "cbar_gamma0", "cbar_gammamax",
    "cpp", "cprime", "phi", "rattler_fraction",
    "eta_break", "eta_slide", "eta_lock", "eta_break_any",
    "cluster_fraction_le1", "cluster_xextent_le1", "cluster_dimension_le1",
    "cluster_fraction_mid", "cluster_xextent_mid", "cluster_dimension_mid",
    "cluster_fraction_gt199", "cluster_xextent_gt199", "cluster_dimension_gt199",
    "wall_pressure", "wall_seconds", "atom_steps_per_second",
]
STEADY_STATE = ["steady"] + [f"drift_{name}{se}" for name in (
    "z_cycle", "phi_cycle", "tmsd_cycle", "contact_survival_cycle", "moving_cycle",
    "wall_height_cycle") for se in ("", "_se")]
EXTENSIONS = [*(f"{curve}_{name}" for curve in ("tmsd", "rmsd") for name in (
                  "slope_decades", "slope_lag_min", "slope_lag_max", "zero")),
              "tmsd_late", "tmsd_aged_slope", "tmsd_aged_slope_lo", "tmsd_aged_slope_hi",
              "tmsd_aged_late", "aged_from", "tmsd_late_decompacted", "tmsd_cage",
              "quiet_fraction",
              *STEADY_STATE, "cpu_seconds"]


def test_the_declared_scalars_are_the_contract_in_its_order():
    assert list(SCALARS) == OUTPUTS_MD_SCALARS
    assert list(QUANTITIES) == OUTPUTS_MD_SCALARS[:24] + EXTENSIONS[:-1] + \
        OUTPUTS_MD_SCALARS[24:] + EXTENSIONS[-1:]


def test_every_declared_scalar_has_units_and_a_long_name():
    for name, q in QUANTITIES.items():
        assert q.name == name and q.dims == ()
        assert q.units and q.long_name and "{" not in q.long_name, name
    assert QUANTITIES["tau_qs"].units == "cycle"
    assert QUANTITIES["tmsd_1"].units == "centimeter^2"
    assert QUANTITIES["tau_qs_hi"].units == "cycle"


def _parts(**engine):
    """Scalar dicts of the analyses and the store's, every declared scalar in them."""
    costs = {"wall_pressure", "wall_seconds", "atom_steps_per_second", "cpu_seconds"}
    values = {name: float(k) for k, name in enumerate(QUANTITIES) if name not in costs}
    names = list(values)
    store = dict(wall_pressure=98100.0, **cost_scalars(**(engine or dict(
        loop_seconds=4.0, atom_steps=100, cpu_seconds=3.5))))
    return [{n: values[n] for n in names[:20]}, {n: values[n] for n in names[20:]}, store]


def test_run_summary_holds_every_declared_scalar():
    record = run_summary(dict(mu=0.1, seed=2, cycles=30), _parts())
    assert list(record)[:3] == list(RUN_KEYS)
    assert set(record) == set(RUN_KEYS) | set(QUANTITIES)
    assert record["atom_steps_per_second"] == 25.0 and record["cpu_seconds"] == 3.5
    with pytest.raises(ValueError, match="tau_qs"):
        run_summary(dict(mu=0.1, seed=2, cycles=30),
                    [{k: v for k, v in part.items() if k != "tau_qs"} for part in _parts()])
    with pytest.raises(ValueError, match="twice"):
        run_summary(dict(mu=0.1, seed=2, cycles=30), _parts() + [{"zbar": 1.0}])


def test_scene_table_columns_runs_then_contract_then_extras_alphabetically():
    no_time = dict(loop_seconds=0.0, atom_steps=1, cpu_seconds=float("nan"))
    records = [run_summary(dict(mu=mu, seed=seed, cycles=30), _parts(**no_time))
               for mu, seed in ((0.2, 1), (0.1, 2), (0.1, 1))]
    table = scene_table(records)
    assert list(table.columns) == list(RUN_KEYS) + OUTPUTS_MD_SCALARS + sorted(EXTENSIONS)
    assert list(zip(table.mu, table.seed)) == [(0.1, 1), (0.1, 2), (0.2, 1)]
    assert math.isnan(table["atom_steps_per_second"].iloc[0])   # no engine time


def test_the_committed_column_dictionaries_are_current():
    # docs/summary-columns.md is made from the declarations; a scalar added, renamed or
    # re-described without re-making it fails here (the command is in its header).
    committed = (Path(__file__).resolve().parents[2] / "docs" / "summary-columns.md").read_text()
    assert committed == dictionaries()


def test_the_column_dictionary_lists_every_column_in_table_order_with_units():
    rows = [line.split(" | ") for line in column_dictionary().splitlines()[2:]]
    names = [row[0].strip("| `") for row in rows]
    assert names == list(RUN_KEYS) + OUTPUTS_MD_SCALARS + sorted(EXTENSIONS)
    units = dict(zip(names, (row[1] for row in rows)))
    assert units["tau_qs"] == "cycle" and units["tmsd_1"] == "centimeter^2"
    assert units["wall_pressure"] == "gram / second^2" and units["cpp"] == "1"
