"""The SLURM profile without a cluster: it parses, selects the slurm executor, names
only rules the workflow has, and a dry run of the paper's scene plans one run's jobs
with the resources workflow/lib/shear_workflow/job_resources.py derives."""

import os
import re
import subprocess
import sys

import pytest
import yaml

from shear_workflow import configuration
from shear_workflow import job_resources
from shear_workflow import layout
from analysis.simulate.engines import shared
from conftest import ROOT

PROFILE = ROOT / "workflow" / "profiles" / "slurm"
PAPER = ROOT / "configs" / "paper.yaml"
RUN = layout.run_file("summary.json", "paper", "0", 1)  # mu = 0, 6e4 cycles: 600 chunks
SITE = {"SHEAR_SLURM_ACCOUNT": "dummy_account", "SHEAR_SLURM_PARTITION": "dummy_partition"}


@pytest.fixture(scope="module")
def profile():
    return yaml.safe_load((PROFILE / "config.yaml").read_text())


def dry_run(workdir, *configs, target=RUN, cores=None):
    # A dry run caps every job's threads at its --cores (1 unless given); a submission
    # to SLURM without --cores does not.
    cores = ["--cores", str(cores)] if cores else []
    cmd = [sys.executable, "-m", "snakemake", "-n", *cores, "--profile", str(PROFILE),
           "-s", str(ROOT / "Snakefile"), "--directory", str(workdir), target,
           "--configfile", str(PAPER), *map(str, configs)]
    return subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, **SITE))


def jobs(output: str) -> list[dict]:
    """(rule, resources) of every job a dry run prints, grouped ones included."""
    blocks = re.findall(r"^\s*rule (\w+):\n(.*?)(?=^\s*\[|\Z)", output, re.M | re.S)
    found = []
    for rule, body in blocks:
        line = re.search(r"^\s*resources: (.*)$", body, re.M)
        resources = dict(kv.split("=", 1) for kv in line.group(1).split(", ")) if line else {}
        found.append({"rule": rule, **resources})
    return found


def site_config(tmp_path, **execution):
    path = tmp_path / "site.yaml"
    path.write_text(yaml.safe_dump({"execution": execution}))
    return path


def test_profile_selects_the_slurm_executor_and_holds_no_site_value(profile):
    assert profile["executor"] == "slurm"
    defaults = profile["default-resources"]
    assert defaults["slurm_account"] == "'$SHEAR_SLURM_ACCOUNT'"
    assert defaults["slurm_partition"] == "'$SHEAR_SLURM_PARTITION'"


@pytest.mark.workflow
@pytest.mark.engine
def test_profile_names_only_rules_of_the_workflow(profile, tmp_path):
    listed = subprocess.run([sys.executable, "-m", "snakemake", "--list-rules", "-s",
                             str(ROOT / "Snakefile"), "--directory", str(tmp_path),
                             "--configfile", str(PAPER)], capture_output=True, text=True)
    rules = set(listed.stdout.split())
    named = set(profile["set-resources"]) | set(profile["groups"])
    assert named <= rules, named - rules


@pytest.mark.workflow
@pytest.mark.engine
def test_dry_run_plans_one_paper_run_with_sane_resources(tmp_path):
    proc = dry_run(tmp_path, cores=8)
    assert proc.returncode == 0, proc.stderr[-4000:]
    planned = jobs(proc.stdout + proc.stderr)
    counts = {rule: sum(j["rule"] == rule for j in planned) for rule in
              {j["rule"] for j in planned}}
    # 600 chunks at eight ranks: the 592 before the window (the run's last 700 cycles)
    # in jobs of 66 (9), the 8 window chunks alone; docs/cluster.md works the 66 out
    assert counts["simulate_prepare"] == 1 and counts["simulate_shear"] == 9 + 8
    assert (proc.stdout + proc.stderr).count("Group job run_analysis") == 1
    cfg, _ = configuration.load(PAPER)
    spec = configuration.run_spec(cfg, configuration.expand_runs(cfg)[0])
    asked = sorted(int(j["runtime"]) for j in planned if j["rule"] == "simulate_shear")
    # a job of 66 chunks fills the day; a window chunk alone asks for twice its time
    assert asked[-1] == job_resources.job_minutes(spec, 0, 65, 1, 1440) == 1423
    assert asked[0] == job_resources.job_minutes(spec, 99, 99, 1, 1440) == 40
    chunk = next(j for j in planned if j["rule"] == "simulate_shear")
    assert chunk["mem_mb"] == str(job_resources.spec_mem_mb(spec))
    assert chunk["mpi"] == "mpirun" and chunk["tasks"] == "8"
    assert chunk["cpus_per_task"] == "1"  # eight cores, not 64
    assert chunk["slurm_account"] == "dummy_account"
    assert chunk["slurm_partition"] == "dummy_partition"
    # the dynamics analysis on the profile's eight threads: its memory budget, the
    # interpreter and seven tessellating processes, and on paper.yaml's period grid
    # its stored frames with the tessellation beside the rest and its other cycles
    # (test_resources.py works both out); the store of traj.nc on the grid with its
    # eight threads, seven tessellating
    dynamics = next(j for j in planned if j["rule"] == "dynamics")
    assert dynamics["mem_mb"] == "7124" and dynamics["runtime"] == "22"
    store = next(j for j in planned if j["rule"] == "store_traj")
    assert store["mem_mb"] == "6100" and store["runtime"] == "70"


@pytest.mark.workflow
@pytest.mark.engine
def test_dry_run_with_one_rank_asks_for_a_plain_job(tmp_path):
    proc = dry_run(tmp_path, site_config(tmp_path, ranks=1))
    assert proc.returncode == 0, proc.stderr[-4000:]
    planned = [j for j in jobs(proc.stdout) if j["rule"] == "simulate_shear"]
    assert len(planned) == 11 + 8 + 55  # jobs of 9 chunks (test_resources.py)
    assert planned[0]["tasks"] == "1"
    assert "mpi" not in planned[0]  # the executor rejects mpi with one task


@pytest.mark.workflow
@pytest.mark.engine
def test_a_chunk_over_the_time_limit_stops_the_dry_run(tmp_path):
    proc = dry_run(tmp_path, site_config(tmp_path, chunk_cycles=5000, time_limit_minutes=2880,
                                         ranks=1))
    assert proc.returncode != 0
    assert "set execution.chunk_cycles to" in proc.stdout + proc.stderr


def test_mpi_launcher(monkeypatch):
    monkeypatch.delenv("SLURM_JOB_ID", raising=False)
    assert shared.mpi_launcher(1) == []
    assert shared.mpi_launcher(2)[:3] == ["mpirun", "-np", "2"]
    monkeypatch.setenv("SLURM_JOB_ID", "7")
    assert shared.mpi_launcher(1) == []
    assert shared.mpi_launcher(2) == ["srun", "--mpi=pmix", "--ntasks", "2"]


class _Resources(dict):
    __getattr__ = dict.__getitem__


def submit_command(threads, **resources):
    """The plugin's own sbatch line for a job with these resources."""
    from snakemake_executor_plugin_slurm.submit_string import get_submit_command
    job = type("Job", (), {"resources": _Resources(resources), "threads": threads})()
    params = dict(run_uuid="run", slurm_logfile="log", comment_str="rule", account="",
                  partition="", workdir="")
    return get_submit_command(job, params)


def test_the_executor_refuses_mpi_with_one_task_and_places_one_core_per_rank():
    from snakemake_interface_common.exceptions import WorkflowError
    with pytest.raises(WorkflowError, match="'tasks' must be greater than 1"):
        submit_command(1, tasks=1, mpi="mpirun")
    mpi_job = submit_command(4, tasks=4, mpi="mpirun", cpus_per_task=1, runtime=60)
    assert "--ntasks=4" in mpi_job and "--cpus-per-task=1" in mpi_job
    assert "--ntasks=1" in submit_command(1, tasks=1, runtime=60)


def paper_jobs_by_hand(cycles: int) -> int:
    """Engine jobs of one paper run at eight ranks under 24 h: 100-cycle chunks, 66 to a
    job (docs/cluster.md); the window, the run's last 700 cycles, is written by its
    last 8 chunks, each alone (8 jobs), and the chunks before them go 66 at a time."""
    return -(-(cycles // 100 - 8) // 66) + 8


@pytest.mark.workflow
@pytest.mark.engine
def test_the_shipped_paper_config_plans_its_table(tmp_path):
    cfg, _ = configuration.load(PAPER)
    table = [c for cycles in cfg["sweep"]["runs"].values() for c in cycles]
    assert len(table) == 71 and sum(table) == 18_730_000  # Extended Data Table I x 10^4
    assert paper_jobs_by_hand(60_000) == 17 and paper_jobs_by_hand(900_000) == 145
    cmd = [sys.executable, "-m", "snakemake", "-n", "--quiet", "rules", "-s",
           str(ROOT / "Snakefile"), "--directory", str(tmp_path), "--configfile", str(PAPER)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-4000:]
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", proc.stdout + proc.stderr, re.M))
    assert int(counts["simulate_prepare"]) == 71
    assert int(counts["simulate_shear"]) == sum(map(paper_jobs_by_hand, table)) == 3424
    for rule in ("store_traj", "dynamics", "constraints", "summary_run"):
        assert int(counts[rule]) == 71, rule
