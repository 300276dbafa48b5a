# Config validation, sweep expansion and every path the rules use: no path is
# spelt anywhere else.
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(workflow.basedir)))
sys.path.insert(0, str(Path(workflow.basedir) / "workflow" / "lib"))

import configuration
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
TEMPLATES = Path(workflow.basedir) / "templates" / CFG["engine"]
RANKS = CFG["execution"]["ranks"]

RESULTS = f"results/{SCENE}"
RUN_DIR = RESULTS + "/runs/mu{mu}/seed{seed}"
ENGINE_DIR = RUN_DIR + "/engine"
CHUNK = ENGINE_DIR + "/chunk{chunk}"

wildcard_constraints:
    mu=r"[0-9.eE+-]+",
    seed=r"\d+",
    chunk=r"\d{4}",


def run_of(wildcards):
    return RUNS[(wildcards.mu, wildcards.seed)]


def spec_of(wildcards):
    return configuration.run_spec(CFG, run_of(wildcards))


def chunk_ids(wildcards):
    spec = spec_of(wildcards)
    return [f"{k:04d}" for k in range(len(chunk_bounds(spec.cycles, spec.chunk_cycles)))]


def previous_restart(wildcards):
    k = int(wildcards.chunk)
    if k == 0:
        return ENGINE_DIR.format(**wildcards) + "/prepared.restart"
    return CHUNK.format(mu=wildcards.mu, seed=wildcards.seed, chunk=f"{k - 1:04d}") + ".restart"


def chunk_files(suffix):
    """Input function: one file per chunk of the run, e.g. chunk_files('.strobe.dump')."""
    def files(wildcards):
        return [CHUNK.format(mu=wildcards.mu, seed=wildcards.seed, chunk=k) + suffix
                for k in chunk_ids(wildcards)]
    return files


def run_paths(pattern):
    """``pattern`` (with {mu}, {seed}) for every run of the sweep."""
    return [pattern.format(mu=mu, seed=seed) for mu, seed in RUNS]


def benchmark_path(rule_name):
    return f"{RESULTS}/benchmarks/{rule_name}/mu{{mu}}_seed{{seed}}" + (
        "_chunk{chunk}.tsv" if rule_name == "simulate_chunk" else ".tsv")


def maybe_temp(path):
    """The raw contact-sample dumps are temporary unless the scene keeps them."""
    return path if CFG["sampling"]["keep_dumps"] else temp(path)


def last_restart(mu, seed):
    """The restart file written by the last chunk of a run: the run is simulated."""
    run = RUNS[(mu, seed)]
    n = len(chunk_bounds(run.cycles, CFG["execution"]["chunk_cycles"]))
    return CHUNK.format(mu=mu, seed=seed, chunk=f"{n - 1:04d}") + ".restart"


def window_chunk_files(suffix):
    """Input function: the files of the chunks that overlap the measurement window
    (the only chunks that write contact samples and quarter-cycle frames)."""
    def files(wildcards):
        spec = spec_of(wildcards)
        w0, w1 = spec.window
        return [CHUNK.format(mu=wildcards.mu, seed=wildcards.seed, chunk=f"{k:04d}") + suffix
                for k, (c0, c1) in enumerate(chunk_bounds(spec.cycles, spec.chunk_cycles))
                if c1 >= w0 and c0 < w1]
    return files
