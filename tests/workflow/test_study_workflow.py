"""The speed-against-error target end to end on the tiny scene's two-point study
(configs/tiny.yaml: the reference over two seeds and one variant with twice the
contact samples), on real LAMMPS runs."""

import pandas as pd
import pytest

from shear_workflow import layout
from conftest import snakemake
from analysis.report.speed_vs_error import COLUMNS

pytestmark = [pytest.mark.workflow, pytest.mark.engine]

STUDY, SCENE = "speed-vs-error-tiny", "tiny"  # configs/tiny.yaml's


@pytest.fixture(scope="module")
def study_run(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("study")
    snakemake(workdir, "speed_vs_error")
    return workdir


@pytest.fixture(scope="module")
def table(study_run):
    return pd.read_csv(study_run / layout.study_table(STUDY))


def rows(table, knob):
    return table[table["knob"] == knob].set_index("observable")


def test_the_table_has_every_variant_and_observable(table):
    assert list(table.columns) == COLUMNS  # the contract's columns: tests/report/test_speed_vs_error.py
    assert sorted(set(table["knob"])) == ["reference", "samples_per_cycle", "scene"]
    assert len(table) == 3 * 6 and (table["seeds"] == 2).all()
    assert (table["wall_seconds"] > 0).all() and (table["atom_steps_per_second"] > 1e5).all()
    assert table[["reference", "value_obs", "rel_error", "noise"]].notna().all().all()


def test_more_contact_samples_leave_the_trajectory_bit_identical(table):
    # samples are outputs only: the engine's trajectory, hence phi (Voronoi of the
    # stroboscopic frames) and the TMSD, cannot move at all
    s40 = rows(table, "samples_per_cycle")
    assert s40.loc["phi", "rel_error"] == 0.0 and s40.loc["tmsd_1", "rel_error"] == 0.0
    # while the sampled contact states do (Z-bar within 1%: the same contacts, seen at
    # twice as many instants)
    assert s40.loc["zbar", "rel_error"] != 0.0 and abs(s40.loc["zbar", "rel_error"]) < 0.01


def test_the_tiny_scene_is_the_reference_and_reads_its_runs(table):
    scene = rows(table, "scene")
    assert set(scene["value"]) == {"tiny"} and (scene["rel_error"] == 0.0).all()
    pd.testing.assert_series_equal(scene["value_obs"], rows(table, "reference")["value_obs"])


def test_the_pareto_figure_and_the_scenes_error_page(study_run):
    png = study_run / layout.study_pareto("png", STUDY)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    error_page = layout.report_file("error.html", SCENE)
    snakemake(study_run, error_page)
    page = (study_run / error_page).read_text()
    assert layout.study_table(STUDY) in page and "eta_lock" in page
    assert (study_run / layout.figure_file("speed_vs_error", "png", SCENE)).exists()


def test_a_scenes_error_page_does_not_pull_the_study_into_its_dag(study_run):
    # The page reads the study's table when there is one, as a param: were the table
    # an input, any change upstream of the study (a template, a script) would re-run
    # its hour of runs with the scene's default target. --forceall lists every job
    # of the target's DAG, whatever is done.
    proc = snakemake(study_run, "--dry-run", "--quiet", "rules", "--forceall",
                     layout.report_file("error.html", SCENE))
    planned = {line.split()[0] for line in proc.stdout.splitlines()
               if len(line.split()) == 2 and line.split()[1].isdigit()}
    assert planned - {"total"} == {"scene_error"}
