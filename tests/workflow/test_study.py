"""The speed-against-error study planned from a config's speed_vs_error section
(workflow/lib/shear_workflow/study.py): which scenes it runs, and its errors at the door."""

import copy

import pytest
import yaml

from shear_workflow import configuration
from shear_workflow import study
from shear_workflow.configuration import ConfigError
from conftest import ROOT, TINY


def tiny_with_study(**section):
    raw = yaml.safe_load(TINY.read_text())
    raw["speed_vs_error"] = dict(dict(reference=dict(sweep=dict(mu=[0.1], seeds=[1, 2])),
                                      knobs={}, scenes=[]), **section)
    cfg, _ = configuration.validate(raw)
    return cfg


def test_one_scene_per_knob_value_after_the_reference():
    plan = study.plan(tiny_with_study(knobs=dict(timestep=[2.5e-5], n_mobile=[100, 300])),
                      ROOT)
    assert [(v.knob, v.value) for v in plan.variants] == [
        ("reference", "reference"), ("timestep", 2.5e-5), ("n_mobile", 100),
        ("n_mobile", 300)]
    assert list(plan.scenes) == ["speed-vs-error/reference", "speed-vs-error/timestep-2.5e-05",
                                 "speed-vs-error/n_mobile-100", "speed-vs-error/n_mobile-300"]
    n300 = plan.scenes["speed-vs-error/n_mobile-300"]
    assert n300["model"]["n_mobile"] == 300 and n300["protocol"]["timestep"] == 5e-5


def test_variants_run_the_references_mu_seeds_and_exactly_transient_plus_window():
    plan = study.plan(tiny_with_study(knobs=dict(window_cycles=[7])), ROOT)
    runs = {scene: configuration.expand_runs(cfg) for scene, cfg in plan.scenes.items()}
    assert [(r.mu, r.seed, r.cycles) for r in runs["speed-vs-error/reference"]] == [
        (0.1, 1, 5), (0.1, 2, 5)]   # tiny: transient 2 + window 3
    assert [r.cycles for r in runs["speed-vs-error/window_cycles-7"]] == [9, 9]


def test_a_variant_equal_to_an_earlier_one_shares_its_runs():
    # the tiny scene's own knobs are the reference's: its row reads the reference
    plan = study.plan(tiny_with_study(knobs=dict(samples_per_cycle=[20]),
                                      scenes=["configs/tiny.yaml"]), ROOT)
    assert [v.scene for v in plan.variants] == ["speed-vs-error/reference"] * 3
    assert list(plan.scenes) == ["speed-vs-error/reference"]


def test_scene_rows_take_the_knobs_of_the_scene_file():
    plan = study.plan(tiny_with_study(scenes=["config.yaml"]), ROOT)
    default, _ = configuration.load(ROOT / "config.yaml")
    variant = plan.scenes["speed-vs-error/scene-default"]
    assert study.knob_values(variant) == study.knob_values(default)
    assert variant["sampling"]["transient_cycles"] == 2  # the reference's, not the scene's


def test_the_study_section_does_not_change_the_host_scenes_runs_or_hash():
    raw = yaml.safe_load(TINY.read_text())
    without = copy.deepcopy(raw)
    del without["speed_vs_error"]
    with_cfg, _ = configuration.validate(raw)
    without_cfg, _ = configuration.validate(without)
    own = study.scene_configs(with_cfg, ROOT)["tiny"]
    assert configuration.config_sha256(own) == configuration.config_sha256(without_cfg)
    assert study.plan(without_cfg, ROOT) is None
    assert list(study.scene_configs(without_cfg, ROOT)) == ["tiny"]


def test_a_knob_value_the_engine_cannot_run_names_the_study_key():
    with pytest.raises(ConfigError, match=r"speed_vs_error\.knobs\.timestep = 0\.0002: "
                                          r"config error at protocol\.timestep: .*t_c/4"):
        study.plan(tiny_with_study(knobs=dict(timestep=[2e-4])), ROOT)
    with pytest.raises(ConfigError, match=r"speed_vs_error\.knobs\.samples_per_cycle = 24: "
                                          r".*samples_per_cycle"):
        study.plan(tiny_with_study(knobs=dict(samples_per_cycle=[24])), ROOT)


def test_the_schema_refuses_an_unknown_knob_and_a_single_seed():
    with pytest.raises(ConfigError, match=r"speed_vs_error\.knobs: unknown key 'dt'"):
        tiny_with_study(knobs=dict(dt=[1e-5]))
    with pytest.raises(ConfigError, match=r"speed_vs_error\.reference\.sweep\.seeds"):
        tiny_with_study(reference=dict(sweep=dict(mu=[0.1], seeds=[1])))


def test_the_shipped_study_plans_and_every_variant_validates():
    cfg, _ = configuration.load(ROOT / "config.yaml")
    plan = study.plan(cfg, ROOT)
    knobs = {v.knob for v in plan.variants}
    assert knobs == {"reference", "scene", *study.KNOBS}
    ref = plan.scenes[plan.reference.scene]
    assert (ref["protocol"]["strain_rate"], ref["protocol"]["timestep"],
            ref["sampling"]["samples_per_cycle"]) == (0.1, 4e-5, 100)  # the paper's
    assert len(ref["sweep"]["seeds"]) >= 4


def test_table_variants_carry_the_inertial_number_of_their_drive():
    plan = study.plan(tiny_with_study(knobs=dict(strain_rate=[0.5])), ROOT)
    rows = study.table_variants(plan)
    assert [(r["knob"], r["value"]) for r in rows] == [("reference", "reference"),
                                                       ("strain_rate", 0.5)]
    # I = rate d_mean / sqrt(P / rho): halving the tiny scene's rate halves it
    assert rows[1]["inertial_number"] == pytest.approx(rows[0]["inertial_number"] / 2)
