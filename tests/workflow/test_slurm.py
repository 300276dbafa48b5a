"""The SLURM profile for real: a one-node SLURM cluster on localhost (Debian's
slurm-wlm and munge, installed if missing), a reduced tiny scene through
snakemake-executor-plugin-slurm with its engine jobs as 2-rank MPI jobs, and its
summary.csv against a local run's. Needs root and a few minutes:

    .venv/bin/python -m pytest -m slurm
"""

import contextlib
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from shear_workflow import layout
from conftest import ROOT, TINY, snakemake

pytestmark = [pytest.mark.slurm, pytest.mark.workflow, pytest.mark.engine]

# libpmix-dev: Debian's srun --mpi=pmix opens pmix2/lib/libpmix.so, which only the
# -dev package links (libpmix2 ships libpmix.so.2).
PACKAGES = ("slurm-wlm", "munge", "libpmix-dev")
NODE = "localnode"
PARTITION = "debug"
SYSTEM_CONF = Path("/etc/slurm/slurm.conf")

SLURM_CONF = """\
ClusterName=sheartest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={dir}/munge.socket
StateSaveLocation={dir}/state
SlurmdSpoolDir={dir}/spool
SlurmctldPidFile={dir}/slurmctld.pid
SlurmdPidFile={dir}/slurmd.pid
SlurmctldLogFile={dir}/slurmctld.log
SlurmdLogFile={dir}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
# Finished jobs stay visible to squeue and scontrol for the status checks and the test.
MinJobAge=3600
NodeName={node} NodeHostname={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=8000 State=UNKNOWN
PartitionName={partition} Nodes={node} Default=YES MaxTime=INFINITE State=UP
"""


def install() -> None:
    """Debian's packages, only those missing (as workflow/setup.sh does)."""
    missing = [p for p in PACKAGES if subprocess.run(
        ["dpkg-query", "-W", "-f=${Status}", p], capture_output=True, text=True
    ).stdout != "install ok installed"]
    if missing:
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(["apt-get", "update", "-qq"], check=True, env=env)
        subprocess.run(["apt-get", "install", "-y", "-qq", "--no-install-recommends", *missing],
                       check=True, env=env, stdout=subprocess.DEVNULL)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what: str, ready, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while not ready():
        if time.monotonic() > deadline:
            raise TimeoutError(f"{what} not ready after {timeout} s")
        time.sleep(0.5)


@contextlib.contextmanager
def daemon(cmd: list[str], log_path):
    """A daemon in the foreground, stopped (by its own pid) when the block ends."""
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    try:
        yield proc
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def node_state() -> str:
    out = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], capture_output=True, text=True)
    return out.stdout.strip()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A running one-node cluster, its daemons stopped and its config removed after."""
    if os.geteuid() != 0:
        pytest.skip("starts SLURM daemons: needs root")
    install()
    # Where srun inside a job finds it: the executor strips SLURM_CONF from a job's
    # environment, as it does every SLURM_* variable but the allocation's id.
    if SYSTEM_CONF.exists():
        pytest.skip(f"{SYSTEM_CONF} exists: this machine has a SLURM set-up of its own")
    d = tmp_path_factory.mktemp("slurm")
    for sub in ("state", "spool"):
        (d / sub).mkdir()
    SYSTEM_CONF.write_text(SLURM_CONF.format(
        host=socket.gethostname(), dir=d, node=NODE, partition=PARTITION,
        cpus=os.cpu_count(), ctld_port=free_port(), slurmd_port=free_port()))
    conf = str(SYSTEM_CONF)
    munge = ["munged", "--foreground", "--force", f"--socket={d}/munge.socket",
             f"--pid-file={d}/munged.pid", f"--log-file={d}/munged.log",
             f"--seed-file={d}/munged.seed"]
    with contextlib.ExitStack() as stack:
        stack.callback(SYSTEM_CONF.unlink)
        stack.enter_context(daemon(munge, d / "munged.out"))
        wait_for("munged", (d / "munge.socket").exists)
        stack.enter_context(daemon(["slurmctld", "-D", "-i", "-f", conf],
                                   d / "slurmctld.out"))
        stack.enter_context(daemon(["slurmd", "-D", "-N", NODE, "-f", conf],
                                   d / "slurmd.out"))
        wait_for("the SLURM node", lambda: node_state() == "idle")
        yield


def scene_config(path):
    """The tiny scene reduced to one run, its engine jobs on two MPI ranks: the
    config file, the scene's summary.csv and the run's first engine log."""
    cfg = yaml.safe_load(TINY.read_text())
    cfg["sweep"]["mu"] = [0.1]
    cfg["execution"]["ranks"] = 2
    path.write_text(yaml.safe_dump(cfg))
    return (path, layout.scene_file("summary.csv", cfg["scene"]),
            layout.chunk_file(".log.lammps", cfg["scene"], "0.1", cfg["sweep"]["seeds"][0], 0))


def slurm_jobs() -> list[dict]:
    """Every job slurmctld remembers, as scontrol's key=value records."""
    out = subprocess.run(["scontrol", "-o", "show", "job"], capture_output=True, text=True,
                         check=True).stdout
    return [dict(field.split("=", 1) for field in line.split() if "=" in field)
            for line in out.splitlines() if line.strip()]


def test_tiny_scene_through_slurm_equals_a_local_run(cluster, tmp_path):
    config, target, engine_log = scene_config(tmp_path / "scene.yaml")
    snakemake(tmp_path / "local", target, config=config)
    workdir = tmp_path / "slurm"
    env = dict(os.environ, SHEAR_SLURM_ACCOUNT="", SHEAR_SLURM_PARTITION=PARTITION)
    cmd = [sys.executable, "-m", "snakemake", "--profile", str(ROOT / "workflow/profiles/slurm"),
           "-s", str(ROOT / "Snakefile"), "--directory", str(workdir),
           # the cluster's size: a group job's parallel analyses are run in series
           # rather than asking for more than the node has
           "--cores", "2", "--resources", "mem_mb=8000",
           "--slurm-init-seconds-before-status-checks", "2",
           # no slurmdbd here, so no sacct: squeue sees finished jobs for MinJobAge
           "--slurm-status-command", "squeue", target, "--configfile", str(config)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    assert proc.returncode == 0, proc.stderr[-6000:]

    chunks = [job for job in slurm_jobs() if "simulate_shear" in job.get("Comment", "")]
    assert chunks and all(job["NumTasks"] == "2" and job["JobState"] == "COMPLETED"
                          for job in chunks), chunks
    assert "on 2 procs" in (workdir / engine_log).read_text()
    local, remote = (pd.read_csv(w / target) for w in (tmp_path / "local", workdir))
    timing = [c for c in local if "second" in c]  # wall_seconds, cpu_seconds, ...
    pd.testing.assert_frame_equal(remote.drop(columns=timing), local.drop(columns=timing))

