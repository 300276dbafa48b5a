"""The results layout as workflow/lib/shear_workflow/layout.py spells it: the paths of
docs/outputs.md, and wildcards where a field is left out."""

from shear_workflow import layout


def test_a_runs_files_are_where_the_output_contract_says():
    assert layout.run_file("traj.nc", "tiny", "0.1", 1) == "results/tiny/runs/mu0.1/seed1/traj.nc"
    assert (layout.engine_file("prepare.in", "tiny", "0", 2)
            == "results/tiny/runs/mu0/seed2/engine/prepare.in")
    assert (layout.chunk_file(".restart", "tiny", "1.0", 1, 3)
            == "results/tiny/runs/mu1.0/seed1/engine/chunk0003.restart")
    assert (layout.shear_job_file(".json", "tiny", "1.0", 1, 1, 9)
            == "results/tiny/runs/mu1.0/seed1/engine/shear0001-0009.json")
    assert (layout.run_log("dynamics", "tiny", "0", 1)
            == "results/tiny/runs/mu0/seed1/logs/dynamics.log")


def test_a_field_left_out_is_the_rules_wildcard():
    assert layout.run_file("traj.nc") == "results/{scene}/runs/mu{mu}/seed{seed}/traj.nc"
    assert (layout.chunk_file(".in")
            == "results/{scene}/runs/mu{mu}/seed{seed}/engine/chunk{chunk}.in")
    assert (layout.shear_job_file(".samples.contacts") == "results/{scene}/runs/mu{mu}/"
            "seed{seed}/engine/shear{first}-{last}.samples.contacts")
    assert layout.run_file("scalars/{part}.json").endswith("/seed{seed}/scalars/{part}.json")


def test_scene_files_and_benchmarks():
    assert layout.scene_file("summary.csv", "tiny") == "results/tiny/summary.csv"
    assert layout.figure_file("fig1", "png", "tiny") == "results/tiny/figures/fig1.png"
    assert layout.report_file("claims.csv", "tiny") == "results/tiny/report/claims.csv"
    assert layout.scene_log("claims", "tiny") == "results/tiny/logs/claims.log"
    assert (layout.run_benchmark("dynamics", "tiny", "0.1", 1)
            == "results/tiny/benchmarks/dynamics/mu0.1_seed1.tsv")
    assert (layout.shear_job_benchmark("simulate_shear", "tiny", "0.1", 1, 2, 4)
            == "results/tiny/benchmarks/simulate_shear/mu0.1_seed1_chunks0002-0004.tsv")
    assert layout.scene_benchmark("claims", "tiny") == "results/tiny/benchmarks/claims/scene.tsv"


def test_a_chunk_starts_from_the_preparation_then_from_the_chunk_before():
    assert layout.previous_restart(0, "tiny", "0", 1) == layout.engine_file(
        "prepared.restart", "tiny", "0", 1)
    assert layout.previous_restart(2, "tiny", "0", 1) == layout.chunk_file(
        ".restart", "tiny", "0", 1, 1)


def test_the_study_sits_beside_its_variants_scenes():
    assert layout.study_table("speed-vs-error") == "results/speed-vs-error/table.csv"
    assert layout.study_pareto("pdf", "speed-vs-error") == "results/speed-vs-error/pareto.pdf"
    variant = layout.run_dir("speed-vs-error/reference", "0.1", 1)
    assert variant.startswith(layout.scene_dir("speed-vs-error") + "/")


def test_a_tool_may_keep_its_results_elsewhere():
    assert (layout.run_file("progress.json", "tiny", "0", 1, results="/data/r")
            == "/data/r/tiny/runs/mu0/seed1/progress.json")
