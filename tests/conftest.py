"""Shared fixtures: one real end-to-end run of the tiny scene per test session.

Tiers (pytest.ini): a test that starts LAMMPS or LIGGGHTS is marked ``engine``, one that
starts Snakemake ``workflow``, by hand; every other test is marked ``fast`` here, and a
fast test that starts an engine, its MPI launcher or Snakemake fails at that call.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "configs" / "tiny.yaml"
# A small real scene in chunks of 5 cycles, whose window (cycles 2 to 5) chunk 0 alone
# writes: the multi-chunk tests' runs (resume, extension) add scene and sweep to it.
SMALL_CHUNKED_SCENE = {
    "model": {"n_mobile": 200},
    "protocol": {"strain_rate": 1.0, "timestep": 5.0e-5, "compaction_time": 0.4,
                 "settle_time": 0.05},
    "sampling": {"transient_cycles": 2, "window_cycles": 3, "samples_per_cycle": 20,
                 "window_at": "start"},
    "execution": {"chunk_cycles": 5},
}

@pytest.fixture(autouse=True, scope="session")
def _checkpoint_key(tmp_path_factory):
    """The dynamics checkpoints' signing key in a folder of the session's, not the
    user's own (analysis.dynamics.streaming.checkpoint_key_file)."""
    os.environ["XDG_DATA_HOME"] = str(tmp_path_factory.mktemp("xdg-data"))


# The tiers a test is put in by hand; a test in none of them is fast.
TIERS = frozenset({"engine", "workflow", "setup", "slow", "slurm"})
# What a fast test must not start (matched on a program's or an argument's file name, so
# `python -m snakemake` counts): the engines as the environment names them (read now,
# before a test can change it), Debian's names, their MPI launchers, Snakemake.
FORBIDDEN = frozenset({
    Path(os.environ.get("SHEAR_LAMMPS", "lmp")).name, "lmp",
    Path(os.environ.get("SHEAR_LIGGGHTS", "liggghts")).name, "liggghts",
    "mpirun", "mpiexec", "srun", "snakemake"})


def snakemake(workdir, *args, config=TINY, check=True, **kw):
    """Run the workflow in ``workdir`` (results/ lands there), as a user would."""
    # options and targets first: --configfile would swallow a target after it
    cmd = [sys.executable, "-m", "snakemake", *args, "--cores", "2", "-s",
           str(ROOT / "Snakefile"), "--directory", str(workdir), "--configfile", str(config)]
    proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake failed ({proc.returncode}):\n{proc.stderr[-6000:]}")
    return proc


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """The tiny scene run once through the whole workflow; its working directory."""
    workdir = tmp_path_factory.mktemp("tiny")
    snakemake(workdir)
    return workdir


@pytest.fixture(scope="session")
def tiny_config():
    from shear_workflow import configuration
    cfg, _ = configuration.load(TINY)
    return cfg


@pytest.hookimpl(tryfirst=True)  # before -m selects on the marks
def pytest_collection_modifyitems(config, items):
    for item in items:
        tiers = {mark.name for mark in item.iter_markers()} & TIERS
        # tiny_run is made once per session: a fast test using it after a workflow test
        # would not start Snakemake itself, so the guard below could not see it.
        if "tiny_run" in item.fixturenames and "workflow" not in tiers:
            raise pytest.UsageError(f"{item.nodeid} uses tiny_run: mark it workflow and engine")
        if not tiers:
            item.add_marker(pytest.mark.fast)


def forbidden_program(args):
    """The name in a Popen ``args`` (a list, or a string for shell=True) that a fast test
    must not start, or None."""
    args = [args] if isinstance(args, (str, bytes, os.PathLike)) else args
    for arg in args:
        for word in os.fsdecode(arg).split():
            if Path(word).name in FORBIDDEN:
                return Path(word).name
    return None


@pytest.hookimpl(wrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """Around a fast test's set-up (fixtures of any scope it makes), call and tear-down:
    starting a forbidden program fails the test. pytest.fail is a BaseException, so the
    code under test's ``except Exception`` does not swallow it."""
    if item.get_closest_marker("fast") is None:
        return (yield)
    popen_init = subprocess.Popen.__init__

    def guarded_init(self, *args, **kw):
        command = args[0] if args else kw.get("args")
        program = forbidden_program(command)
        if program is not None:
            pytest.fail(f"{item.nodeid} is in the fast tier but starts {program} "
                        f"({command!r}): mark it engine or workflow (pytest.ini)")
        popen_init(self, *args, **kw)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(subprocess.Popen, "__init__", guarded_init)
        return (yield)
