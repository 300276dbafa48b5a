"""Long runs survive being killed: SIGKILL of the whole Snakemake process group mid-chunk,
then the same command again, resumes from the last finished chunk; extending a run
reuses its chunks; the status table tells which runs are done, running or failed."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml

from shear_workflow import layout
from conftest import ROOT, snakemake

pytestmark = [pytest.mark.workflow, pytest.mark.engine]

CONFIG = {
    "scene": "resume",
    "sweep": {"mu": [0.1, 1.0], "seeds": [1], "cycles": 20},
    "model": {"n_mobile": 200},
    "protocol": {"strain_rate": 1.0, "timestep": 5.0e-5, "compaction_time": 0.4,
                 "settle_time": 0.05},
    "sampling": {"transient_cycles": 2, "window_cycles": 3, "samples_per_cycle": 20},
    "execution": {"chunk_cycles": 5},
}


def write_config(path, **sweep):
    cfg = dict(CONFIG, sweep=dict(CONFIG["sweep"], **sweep))
    path.write_text(yaml.safe_dump(cfg))
    return path


def engine_dir(workdir, mu):
    return workdir / layout.engine_dir(CONFIG["scene"], mu, 1)


def chunk_file(workdir, mu, k, suffix):
    return workdir / layout.chunk_file(suffix, CONFIG["scene"], mu, 1, k)


def chunks_named(proc, mu):
    """The chunk wildcards of the simulate_chunk jobs of run ``mu`` that Snakemake
    reported running (or, in a dry run, planning)."""
    lines = (proc.stdout + proc.stderr).splitlines()
    return sorted({line.split("chunk=")[1].split(",")[0].strip() for line in lines
                   if "wildcards:" in line and f"mu={mu}," in line and "chunk=" in line})


def status(workdir, config):
    proc = subprocess.run([sys.executable, "-m", "shear_workflow.status", str(config), "--results",
                           str(workdir / layout.RESULTS)], capture_output=True, text=True,
                          check=True)
    return {line.split()[0]: line.split()[2] for line in proc.stdout.splitlines()[2:-1]}


def start_and_kill(workdir, config, mu, when_chunk_done):
    """Start the workflow in its own process group (one core, so runs go one after
    another) and SIGKILL the whole group while the chunk after ``when_chunk_done`` of
    run ``mu`` is running."""
    cmd = [sys.executable, "-m", "snakemake", "--cores", "1", "-s", str(ROOT / "Snakefile"),
           "--directory", str(workdir), "--configfile", str(config)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    done = chunk_file(workdir, mu, when_chunk_done, ".restart")
    running = chunk_file(workdir, mu, when_chunk_done + 1, ".log.lammps")
    deadline = time.time() + 300
    while not (done.exists() and running.exists()):
        assert proc.poll() is None, "the workflow ended before it could be killed"
        assert time.time() < deadline, "the chunk to kill never started"
        time.sleep(0.05)
    time.sleep(0.3)  # mid-chunk
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The same sweep, never interrupted."""
    workdir = tmp_path_factory.mktemp("uninterrupted")
    snakemake(workdir, config=write_config(workdir / "config.yaml"))
    return workdir


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("killed")
    config = write_config(workdir / "config.yaml")
    start_and_kill(workdir, config, "0.1", when_chunk_done=1)
    finished = {p: p.stat().st_mtime_ns for p in engine_dir(workdir, "0.1").glob("*.restart")}
    return workdir, config, finished


def test_status_after_the_kill(killed):
    workdir, config, _ = killed
    states = status(workdir, config)
    assert states["0.1"] == "failed"  # its job's process is gone
    assert states["1.0"] in ("waiting", "done")  # one core: before or after mu = 0.1


def test_kill_and_resume_equals_an_uninterrupted_run(killed, reference):
    workdir, config, finished = killed
    assert set(finished) == {engine_dir(workdir, "0.1") / "prepared.restart",
                             chunk_file(workdir, "0.1", 0, ".restart"),
                             chunk_file(workdir, "0.1", 1, ".restart")}
    proc = snakemake(workdir, config=config)
    # Finished chunks were not redone: their restart files are untouched ...
    for path, mtime in finished.items():
        assert path.stat().st_mtime_ns == mtime, path.name
    # ... and the resumed run ran exactly the remaining chunks of mu = 0.1.
    assert chunks_named(proc, "0.1") == ["0002", "0003"]
    for mu in ("0.1", "1.0"):
        run = layout.run_file("traj.nc", CONFIG["scene"], mu, 1)
        with xr.open_dataset(workdir / run) as got, xr.open_dataset(reference / run) as want:
            np.testing.assert_array_equal(got["time"].values, np.arange(2, 21))
            np.testing.assert_array_equal(got["time"].values, want["time"].values)
            # The engine is deterministic from a restart: the redone chunk is the same.
            np.testing.assert_array_equal(got["coordinates"].values, want["coordinates"].values)
    assert status(workdir, config) == {"0.1": "done", "1.0": "done"}


def test_extending_a_run_reuses_its_chunks(reference, tmp_path):
    longer = write_config(tmp_path / "longer.yaml", cycles=28)
    proc = snakemake(reference, "--dry-run", config=longer)
    # Chunks [0, 5) .. [15, 20) are finished and unchanged; [20, 25) and [25, 28) are new.
    for mu in ("0.1", "1.0"):
        assert chunks_named(proc, mu) == ["0004", "0005"]
