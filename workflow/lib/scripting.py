"""What every workflow script needs from Snakemake's ``snakemake`` object, in one place,
so the scripts themselves stay a few lines that call analysis/."""

import contextlib
import dataclasses
import logging
import os
import socket
import subprocess
import sys
import time
import traceback
from pathlib import Path

import configuration
import study
from analysis.store import digests
from analysis.store.atomic import write_json
from analysis.simulate.progress import progress_record

ROOT = Path(__file__).resolve().parents[2]
TEMPLATE_ROOT = ROOT / "templates"


def run_from_wildcards(smk):
    """(validated config of its scene, RunSpec) of the run named by the job's scene, mu
    and seed wildcards."""
    host, _ = configuration.validate(smk.config)
    cfg = study.scene_configs(host, ROOT)[smk.wildcards.scene]
    runs = {(r.mu_label, str(r.seed)): r for r in configuration.expand_runs(cfg)}
    run = runs[(smk.wildcards.mu, smk.wildcards.seed)]
    # Snakemake may give the job fewer cores than execution.ranks asks for.
    return cfg, dataclasses.replace(configuration.run_spec(cfg, run), ranks=smk.threads)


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
    """Provenance of a run's netCDF files: the config (hash) and workflow commit that
    made them, the protocol, and the engine's version from its own log.

    Computed here rather than passed as rule params, so that a new commit or a
    config that only adds runs does not re-run the store of the existing ones."""
    from analysis.simulate.engines import adapter
    cfg, spec = run_from_wildcards(smk)
    return dict(mu=spec.mu, seed=spec.seed, scene=cfg["scene"], engine=cfg["engine"],
                config_sha256=configuration.config_sha256(cfg), git_commit=git_commit(),
                pressure=spec.pressure, strain_amplitude=spec.strain_amplitude,
                strain_rate=spec.strain_rate, timestep=spec.timestep,
                n_mobile=spec.n_mobile,
                engine_version=adapter(cfg["engine"]).engine_version(Path(smk.input.log).read_text()))
