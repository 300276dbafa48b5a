# Config validation, sweep expansion and every path the rules use: no path is
# spelt anywhere else.
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(workflow.basedir)))
sys.path.insert(0, str(Path(workflow.basedir) / "workflow" / "lib"))

import configuration
import layout
from analysis.protocol import chunk_bounds
from locks import clear_stale_locks
from scripting import git_commit

# A killed run left its locks: re-running the same command must resume, not fail.
if workflow.is_main_process and clear_stale_locks():
    logger.warning("removed the stale locks of a killed Snakemake run in this directory")


def _validated(raw):
    try:
        cfg, warnings = configuration.validate(raw)
    except configuration.ConfigError as err:
        raise WorkflowError(str(err)) from None
    for message in warnings:
        logger.warning(f"config warning: {message}")
    return cfg


CFG = _validated(config)
SCENE = CFG["scene"]
RUNS = {(run.mu_label, str(run.seed)): run for run in configuration.expand_runs(CFG)}
CONFIG_SHA256 = configuration.config_sha256(CFG)
GIT_COMMIT = git_commit()  # for the report only: never a rule param of a run's job
RANKS = CFG["execution"]["ranks"]
# The engine's logs carry its name (log.prepare.lammps, chunk0001.log.liggghts).
LOG_SUFFIX = f".log.{CFG['engine']}"
PREPARE_LOG = f"log.prepare.{CFG['engine']}"

RESULTS = f"results/{SCENE}"


def scene_path(name):
    """A file of the scene: results/{scene}/<name>."""
    return f"{RESULTS}/{name}"


def run_path(name):
    """A file of one run (wildcards mu, seed): results/{scene}/runs/mu{mu}/seed{seed}/<name>."""
    return scene_path(f"{layout.RUN_DIR}/{name}")


def engine_path(name):
    """A file of a run's engine directory: the rendered inputs, logs, restarts, dumps."""
    return scene_path(f"{layout.ENGINE_DIR}/{name}")


def chunk_path(suffix):
    """A file of one shear chunk (wildcard chunk, four digits): engine/chunk{chunk}<suffix>."""
    return scene_path(f"{layout.CHUNK_STEM}{suffix}")


def chunk_file(mu, seed, k, suffix):
    return chunk_path(suffix).format(mu=mu, seed=seed, chunk=layout.chunk_name(k))


wildcard_constraints:
    mu=r"[0-9.eE+-]+",
    seed=r"\d+",
    chunk=r"\d{4}",


def run_of(wildcards):
    return RUNS[(wildcards.mu, wildcards.seed)]


def spec_of(wildcards):
    return configuration.run_spec(CFG, run_of(wildcards))


def n_chunks(run):
    return len(chunk_bounds(run.cycles, CFG["execution"]["chunk_cycles"]))


def previous_restart(wildcards):
    k = int(wildcards.chunk)
    if k == 0:
        return engine_path("prepared.restart").format(**wildcards)
    return chunk_file(wildcards.mu, wildcards.seed, k - 1, ".restart")


def chunk_files(suffix):
    """Input function: one file per chunk of the run, e.g. chunk_files('.strobe.dump')."""
    def files(wildcards):
        return [chunk_file(wildcards.mu, wildcards.seed, k, suffix)
                for k in range(n_chunks(run_of(wildcards)))]
    return files


def run_paths(pattern):
    """``pattern`` (with {mu}, {seed}) for every run of the sweep."""
    return [pattern.format(mu=mu, seed=seed) for mu, seed in RUNS]


def benchmark_path(rule_name):
    chunk = "_chunk{chunk}" if rule_name == "simulate_chunk" else ""
    return scene_path(f"benchmarks/{rule_name}/mu{{mu}}_seed{{seed}}{chunk}.tsv")


def maybe_temp(path):
    """The raw contact-sample dumps are temporary unless the scene keeps them."""
    return path if CFG["sampling"]["keep_dumps"] else temp(path)


def window_chunk_files(suffix):
    """Input function: the files of the chunks that overlap the measurement window
    (the only chunks that write contact samples and quarter-cycle frames)."""
    def files(wildcards):
        spec = spec_of(wildcards)
        w0, w1 = spec.window
        return [chunk_file(wildcards.mu, wildcards.seed, k, suffix)
                for k, (c0, c1) in enumerate(chunk_bounds(spec.cycles, spec.chunk_cycles))
                if c1 >= w0 and c0 < w1]
    return files


def prepare_trigger(wildcards):
    """What the preparation depends on (a change re-runs it and everything after)."""
    spec = spec_of(wildcards)
    return {k: v for k, v in vars(spec).items()
            if k not in ("cycles", "transient_cycles", "window_cycles",
                         "samples_per_cycle", "chunk_cycles", "ranks")}


def chunk_trigger(wildcards):
    """What one chunk depends on: not the run's total length, so that extending a
    run re-runs only its last, partial chunk."""
    spec = spec_of(wildcards)
    bounds = chunk_bounds(spec.cycles, spec.chunk_cycles)[int(wildcards.chunk)]
    trigger = {k: v for k, v in vars(spec).items() if k not in ("cycles", "ranks")}
    return dict(trigger, bounds=list(bounds))


def constraint_samples(wildcards):
    """contacts.nc where the scene keeps it; otherwise the window's raw sample dumps,
    reduced while streaming."""
    if CFG["sampling"]["keep_contact_samples"]:
        return {"contacts": run_path("contacts.nc").format(**wildcards)}
    return {"samples": window_chunk_files(".samples.dump")(wildcards)}
