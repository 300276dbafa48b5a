"""The cost a plan announces (shear_workflow/cost.py) against what the shipped scenes
took, and the budget that stops a scene too large to run by accident."""

import pytest

from shear_workflow import configuration, cost
from conftest import ROOT

# Measured (docs/cost.md, README): the default scene from scratch on 2 cores in
# 11 min 47 s, the relaxation scene in 1 h 37 min, both on this machine kind when it
# was quiet. The model is calibrated on the first; a shared machine's load alone moved
# such timings by up to 1.3x, so both must come within 1.5x.
MEASURED_WALL_HOURS = {"config.yaml": (11 * 60 + 47) / 3600, "configs/relaxation.yaml": 97 / 60}


@pytest.mark.parametrize("name", MEASURED_WALL_HOURS)
def test_the_estimate_of_a_shipped_scene_is_within_its_measured_time(name):
    cfg, _ = configuration.load(ROOT / name)
    estimate = cost.scene_cost(cfg, cores=2)
    ratio = estimate.wall_hours / MEASURED_WALL_HOURS[name]
    assert 1 / 1.5 < ratio < 1.5, (name, estimate)
    assert estimate.runs_left == estimate.runs == len(configuration.expand_runs(cfg))


def test_finished_runs_cost_nothing_and_more_cores_cost_less_time():
    cfg, _ = configuration.load(ROOT / "config.yaml")
    done = cost.scene_cost(cfg, cores=2, finished=lambda run: True)
    assert done.runs_left == 0 and done.wall_hours == 0
    assert done.line("default") == "scene default: all 8 runs finished, nothing to simulate"
    one, eight = (cost.scene_cost(cfg, cores=c) for c in (1, 8))
    assert one.cpu_hours == pytest.approx(eight.cpu_hours)
    # eight runs on eight cores: each run's own chain and the scene's jobs remain
    assert eight.wall_hours < one.wall_hours / 4


def test_a_sweep_left_to_the_paper_defaults_is_refused_with_the_key_to_raise():
    """The new user's three-mu sweep with no model or protocol: N = 10^4 at the paper's
    rate and timestep, about 38 h a run."""
    raw = {"scene": "mine", "sweep": {"mu": [0.05, 0.3, 3], "seeds": [1, 2], "cycles": 1800}}
    cfg, _ = configuration.validate(raw)
    estimate = cost.scene_cost(cfg, cores=2)
    assert 3 < estimate.wall_hours / 24 < 10  # days
    with pytest.raises(ValueError, match=r"scene mine would take about \d+ days on 2 core\(s\)"
                       r".*more than execution.max_hours = 8.*--config 'execution=\{max_hours: "):
        cost.check_budget(estimate, cfg["execution"]["max_hours"], "mine")
    cost.check_budget(estimate, 24 * 10, "mine")  # asked for: it runs
