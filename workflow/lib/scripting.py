"""What every workflow script needs from Snakemake's ``snakemake`` object, in one place,
so the scripts themselves stay a few lines that call analysis/."""

import contextlib
import dataclasses
import json
import logging
import math
import os
import socket
import subprocess
import sys
import time
import traceback
from pathlib import Path

import configuration
import study
from analysis import digests, store
from analysis.progress import progress_record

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


@contextlib.contextmanager
def atomic_path(path):
    """A temporary name beside ``path``, renamed onto it (with its digest recorded,
    analysis.digests) when the block completes and removed if it raises: a reader
    (or a kill) never sees half a file, and a full disk says so, naming ``path``."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        with store.disk_full_named(path):
            yield tmp
            digests.record(tmp, path)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json_atomic(path, obj) -> None:
    """JSON, atomically. Non-finite floats are written as null."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_strict(obj), indent=1, allow_nan=False) + "\n")


def write_netcdf_atomic(dataset, path) -> None:
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp)


def write_csv_atomic(table, path) -> None:
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False)


def _strict(obj):
    """NaN and infinities become null: strict JSON, readable by any tool. A null
    scalar means undefined; its companion flags (e.g. _censored) say why."""
    if isinstance(obj, dict):
        return {k: _strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_strict(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


class ChunkProgress:
    """Keeps ``progress.json`` of a run up to date while one of its chunks runs."""

    def __init__(self, path, spec, chunk: int, first_cycle: int):
        self.path, self.spec, self.chunk = Path(path), spec, chunk
        self.first_cycle = first_cycle
        self.started = time.time()

    def write(self, cycles_done: float, state: str, message: str = "") -> None:
        write_json_atomic(self.path, progress_record(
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
    from analysis.engines import adapter
    cfg, spec = run_from_wildcards(smk)
    return dict(mu=spec.mu, seed=spec.seed, scene=cfg["scene"], engine=cfg["engine"],
                config_sha256=configuration.config_sha256(cfg), git_commit=git_commit(),
                pressure=spec.pressure, strain_amplitude=spec.strain_amplitude,
                strain_rate=spec.strain_rate, timestep=spec.timestep,
                n_mobile=spec.n_mobile,
                engine_version=adapter(cfg["engine"]).engine_version(Path(smk.input.log).read_text()))
