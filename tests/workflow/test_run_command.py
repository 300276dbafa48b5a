"""shear-run: the arguments it hands Snakemake, the scene's report after the run."""

import pytest

from shear_workflow import configuration, run


@pytest.fixture
def configs(tmp_path):
    (tmp_path / "config.yaml").write_text("scene: default\nsweep: {mu: [0.1]}\n")
    (tmp_path / "mine.yaml").write_text("scene: mine\nsweep: {mu: [0.1]}\n")
    (tmp_path / "site.yaml").write_text("execution: {ranks: 4}\n")
    return tmp_path


def argv_for(configs, *args):
    return run.snakemake_argv(list(args), default_config=str(configs / "config.yaml"))


def test_the_report_is_the_selected_scenes_after_the_run(configs):
    assert argv_for(configs, "--cores", "2") == [
        "--cores", "2", "--report", "results/default/report.html", "--report-after-run"]
    mine, site = str(configs / "mine.yaml"), str(configs / "site.yaml")
    # the last file that names a scene; a site file without one does not change it
    assert argv_for(configs, "--cores", "2", "--configfile", mine, site)[-2] == \
        "results/mine/report.html"
    assert argv_for(configs, "--configfile", mine, "--config", "scene=other", "x=1")[-2] == \
        "results/other/report.html"


@pytest.mark.parametrize("flag", ["-n", "--dry-run", "--report", "--lint", "--unlock",
                                  "--summary"])
def test_a_call_that_makes_no_run_is_passed_on_unchanged(configs, flag):
    assert argv_for(configs, "--cores", "2", flag) == ["--cores", "2", flag]


def test_a_config_without_a_scene_is_named(configs):
    with pytest.raises(configuration.ConfigError, match=r"scene: no config file names the "
                                                         r"scene \(.*site.yaml\)"):
        argv_for(configs, "--configfile", str(configs / "site.yaml"))
