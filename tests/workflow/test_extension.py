"""Self-extending runs on real LAMMPS runs of a tiny scene (config extension): a run
goes on past its cycles until its criteria hold, or to its cap; it stops on the
numbers its own analysis then shows; new criteria keep the chunks it has.
(tests/workflow/test_shear_job.py has the stop logic case by case.)"""

import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from shear_workflow import layout
from conftest import SMALL_CHUNKED_SCENE, snakemake

pytestmark = [pytest.mark.workflow, pytest.mark.engine]

CAP = 25
# The fix move drive's realisation: the one whose numbers the tests below read (mu = 0
# steady after 20 cycles, mu = 1 at the cap); the oscillators' stops at once at mu = 0.
# What is tested, when a run goes on and stops, does not depend on the drive.
CONFIG = dict(SMALL_CHUNKED_SCENE, scene="extension",
              protocol=dict(SMALL_CHUNKED_SCENE["protocol"], wall_drive="move"),
              sweep={"mu": [0, 1.0], "seeds": [1], "cycles": 10},
              extension={"max_cycles": CAP, "until": ["steady"]})
SUMMARY = layout.scene_file("summary.csv", CONFIG["scene"])


def run(workdir, until):
    config = workdir / f"config-{'-'.join(until)}.yaml"
    config.write_text(yaml.safe_dump(dict(CONFIG, extension=dict(CONFIG["extension"],
                                                                until=until))))
    snakemake(workdir, SUMMARY, config=config)
    return pd.read_csv(workdir / SUMMARY).set_index("mu")


def verdicts(workdir, mu):
    """The assessments the run kept, by the cycle they were made at."""
    engine = workdir / layout.engine_dir(CONFIG["scene"], mu, 1)
    found = (json.loads(p.read_text()) for p in engine.glob("chunk*.verdict.json"))
    return {v["cycles"]: v for v in found}


@pytest.fixture(scope="module")
def steady_runs(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("extension")
    return workdir, run(workdir, ["steady"])


def test_a_run_goes_on_until_its_criteria_hold_and_no_further(steady_runs):
    workdir, summary = steady_runs
    for mu in ("0", "1.0"):
        cycles = int(summary.loc[float(mu), "cycles"])
        made = verdicts(workdir, mu)
        # assessed at every chunk boundary from its cycles (10) to where it stopped
        assert sorted(made) == list(range(10, min(cycles, CAP - 1) + 1, 5))
        assert all(not made[c]["met"] for c in made if c < cycles)
        if cycles < CAP:
            assert made[cycles]["met"] and made[cycles]["checks"] == {"steady": True}
        with xr.open_dataset(workdir / layout.run_file("traj.nc", CONFIG["scene"], mu, 1)) as t:
            np.testing.assert_array_equal(t["frame_cycle"].values, np.arange(2, cycles + 1))
    # this scene's runs: at least one steady only after more cycles, before the cap
    # (mu = 0 at 20 cycles; mu = 1, whose wall still comes down, goes to the cap)
    assert any(10 < cycles < CAP for cycles in summary["cycles"])


def test_a_run_stops_on_the_numbers_its_analysis_shows(steady_runs):
    workdir, summary = steady_runs
    stopped = [mu for mu in ("0", "1.0") if summary.loc[float(mu), "cycles"] < CAP]
    assert stopped  # a run at the cap was not assessed at its length
    for mu in stopped:
        cycles = int(summary.loc[float(mu), "cycles"])
        assessed = verdicts(workdir, mu)[cycles]["scalars"]
        scalars = json.loads((workdir / layout.run_file("scalars/dynamics.json",
                                                       CONFIG["scene"], mu, 1)).read_text())
        for name, value in assessed.items():
            if isinstance(value, float):
                assert scalars[name] == pytest.approx(value, nan_ok=True), name
            else:  # the verdicts: steady, censored
                assert scalars[name] == value, name


def test_new_criteria_keep_the_chunks_and_a_run_that_never_meets_them_stops_at_the_cap(
        steady_runs):
    workdir, _ = steady_runs
    engine = workdir / layout.engine_dir(CONFIG["scene"], "1.0", 1)
    kept = {p: p.stat().st_mtime_ns for p in engine.glob("chunk*.restart")}
    # the self-overlap never decays to 1/e in 25 cycles of this scene: to the cap
    summary = run(workdir, ["steady", "tau_qs"])
    assert list(summary["cycles"]) == [CAP, CAP]
    for path, mtime in kept.items():
        assert path.stat().st_mtime_ns == mtime, path.name
