"""What every workflow script needs from Snakemake's ``snakemake`` object, in one place,
so the scripts themselves stay a few lines that call analysis/."""

import contextlib
import json
import logging
import os
import signal
import socket
import subprocess
import sys
import time
import traceback
from pathlib import Path

from analysis.simulate import RunSpec, adapter, progress_record
from analysis.store import TrajEncoding
from analysis.common import digests
from analysis.common.atomic import write_json
from shear_workflow import run_identity

ROOT = Path(__file__).resolve().parents[3]
TEMPLATE_ROOT = ROOT / "templates"


def job_spec(smk) -> RunSpec:
    """The RunSpec of the job's run, from its rule's ``run`` param
    (workflow/rules/common.smk's run_for_script): all a job after the store needs."""
    return RunSpec(**smk.params.run["spec"])


def job_run(smk):
    """(RunSpec, engine adapter) of the job's run: for the engine's and the store's
    jobs, the only ones that read the engine's files."""
    return job_spec(smk), adapter(smk.params.run["engine"])


def engine_templates(smk) -> Path:
    """The templates of the job's engine (templates/<engine>/)."""
    return TEMPLATE_ROOT / smk.params.run["engine"]


@contextlib.contextmanager
def script_log(path, inputs=()):
    """Log to ``path``; an exception is written there in full and re-raised, so the
    Snakemake log shows the message that names the problem. ``inputs`` (the job's
    input files) are checked against their recorded digests first."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    logging.basicConfig(filename=path, level=logging.INFO, force=True,
                        format="%(asctime)s %(levelname)s %(message)s")
    try:
        digests.verify_all(inputs)
        yield logging.getLogger("workflow")
    except Exception as err:
        logging.error("%s\n%s", err, traceback.format_exc())
        print(f"error: {err}", file=sys.stderr)
        raise


class JobStopped(Exception):
    """The job was sent SIGTERM (Snakemake's Ctrl-C, a scheduler's cancel)."""


@contextlib.contextmanager
def stop_on_sigterm():
    """SIGTERM raises JobStopped in the job's process, so that it can say so in the
    run's progress record and stop its engine, rather than vanish mid-write."""
    def stop(signum, frame):
        raise JobStopped("stopped by SIGTERM")
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class ChunkProgress:
    """Keeps ``progress.json`` of a run up to date while one of its chunks runs."""

    def __init__(self, path, spec, chunk: int, first_cycle: int):
        self.path, self.spec, self.chunk = Path(path), spec, chunk
        self.first_cycle = first_cycle
        self.started = time.time()

    def write(self, cycles_done: float, state: str, message: str = "") -> None:
        write_json(self.path, progress_record(
            cycles_done=cycles_done, cycles_planned=self.spec.cycles, chunk=self.chunk,
            chunk_start_cycle=self.first_cycle, chunk_started_at=self.started,
            now=time.time(), state=state, host=socket.gethostname(), pid=os.getpid(),
            message=message))

    def on_step(self, step: int) -> None:
        self.write(step / self.spec.steps.per_cycle, "running")


def git_commit() -> str:
    """The workflow's commit, '-dirty' when tracked files differ from it."""
    def git(*args):
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True,
                              text=True).stdout.strip()
    commit = git("rev-parse", "HEAD") or "unknown"
    return commit + ("-dirty" if git("status", "--porcelain", "--untracked-files=no") else "")


def store_attrs(smk) -> dict:
    """Identity and provenance of a run's netCDF files: the run (scene, engine, mu,
    seed), the keys that fix its trajectory (``physics``, as JSON) and the digest of
    that identity (``identity_digest``, the one its run.json and chunk records carry),
    the config (hash) and workflow commit that made them, the protocol, and the
    engine's version from its own log.

    The commit is read here and the hash comes in the job's ``run`` param, which
    is no rerun trigger: a new commit or a config that only adds runs does not
    re-run the store of the existing ones."""
    run = smk.params.run
    spec, engine = job_run(smk)
    identity = run["identity"]  # as the run's run.json records it
    return dict(mu=spec.mu, seed=spec.seed, scene=run["scene"], engine=run["engine"],
                physics=json.dumps(identity["physics"], sort_keys=True),
                identity_digest=run_identity.digest(identity),
                config_sha256=run["config_sha256"], git_commit=git_commit(),
                pressure=spec.pressure, strain_amplitude=spec.strain_amplitude,
                strain_rate=spec.strain_rate, timestep=spec.timestep,
                n_mobile=spec.n_mobile,
                engine_version=engine.engine_version(Path(smk.input.log).read_text()))


def traj_encoding(smk) -> TrajEncoding:
    """The encoding of the job's traj files (config sampling.traj_format, traj_bits)."""
    run = smk.params.run
    return TrajEncoding(compressed=run["traj_format"] == "compressed",
                               significant_bits=run["traj_bits"])
