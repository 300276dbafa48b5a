# Config validation, sweep expansion and the helpers that give the rules every path
# they use, built from workflow/lib/shear_workflow/layout.py (the one spelling of the layout).
import dataclasses
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(workflow.basedir)))
sys.path.insert(0, str(Path(workflow.basedir) / "workflow" / "lib"))

from shear_workflow import configuration
from shear_workflow import layout
from shear_workflow import study
from analysis.report.figures import registry
from analysis.simulate.engines import EngineError, adapter
from analysis.simulate.protocol import chunk_bounds
from analysis.store import digests
from shear_workflow import locks
from shear_workflow.scripting import git_commit

# A killed run left its locks: re-running the same command must resume, not fail;
# locks whose owner may be alive stay, with who holds them and how to unlock by hand.
locks.guard(workflow, logger)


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
# The engine found must be able to run the templates: say so now, not in a job.
try:
    for message in adapter(CFG["engine"]).check_installation():
        logger.warning(f"engine warning: {message}")
except EngineError as err:
    raise WorkflowError(str(err)) from None
# Every scene this config defines: its own, then its speed-vs-error study's
# variants (results/{study}/{variant}/). Run-level rules take the scene as a
# wildcard; scene-level rules (tables, figures, report) are this config's scene's.
SCENES = study.scene_configs(CFG, workflow.basedir)
STUDY = study.plan(CFG, workflow.basedir)
RUNS = {
    (scene, run.mu_label, str(run.seed)): run
    for scene, scene_cfg in SCENES.items()
    for run in configuration.expand_runs(scene_cfg)
}
CONFIG_SHA256 = configuration.config_sha256(SCENES[SCENE])
GIT_COMMIT = git_commit()  # for the report only: never a rule param of a run's job
RANKS = CFG["execution"]["ranks"]
# The engine's logs carry its name (log.prepare.lammps, chunk0001.log.liggghts).
LOG_SUFFIX = f".log.{CFG['engine']}"
PREPARE_LOG = f"log.prepare.{CFG['engine']}"


# A run's paths are patterns in its wildcards scene, mu and seed (and chunk).


def scene_path(name, scene=SCENE):
    """A file of a scene (by default this config's): results/{scene}/<name>."""
    return layout.scene_file(name, scene)


def figure_path(name, ext):
    """One of this config's scene's figures: results/{scene}/figures/{name}.{ext}."""
    return layout.figure_file(name, ext, SCENE)


def report_path(name):
    """A page or table of this config's scene's report: results/{scene}/report/<name>."""
    return layout.report_file(name, SCENE)


def scene_log(rule_name):
    return layout.scene_log(rule_name, SCENE)


def scene_benchmark_path(rule_name):
    return layout.scene_benchmark(rule_name, SCENE)


def run_path(name):
    """A file of one run: results/{scene}/runs/mu{mu}/seed{seed}/<name>."""
    return layout.run_file(name)


def run_log(rule_name):
    return layout.run_log(rule_name)


def engine_path(name):
    """A file of a run's engine directory: the rendered inputs, logs, restarts, dumps."""
    return layout.engine_file(name)


def chunk_path(suffix):
    """A file of one shear chunk (wildcard chunk, four digits): engine/chunk{chunk}<suffix>."""
    return layout.chunk_file(suffix)


def chunk_file(wildcards, k, suffix):
    return layout.chunk_file(suffix, wildcards.scene, wildcards.mu, wildcards.seed, k)


def benchmark_path(rule_name):
    """The benchmark file of a run's job."""
    return layout.run_benchmark(rule_name)


def chunk_benchmark_path(rule_name):
    return layout.chunk_benchmark(rule_name)


wildcard_constraints:
    scene=r"[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)?",
    mu=r"[0-9.eE+-]+",
    seed=r"\d+",
    chunk=r"\d{4}",


def run_of(wildcards):
    return RUNS[(wildcards.scene, wildcards.mu, wildcards.seed)]


def scene_config(wildcards):
    return SCENES[wildcards.scene]


def spec_of(wildcards):
    return configuration.run_spec(scene_config(wildcards), run_of(wildcards))


def run_for_script(wildcards, threads):
    """Param ``run`` of a run's jobs: what their script needs of the run, from the
    config validated and the study planned here, once (workflow/lib/shear_workflow/scripting.py's
    job_run reads it): the RunSpec as a dict, its ranks the cores Snakemake gave the
    job (it may give fewer than execution.ranks), the engine, the scene and the
    scene's config hash (a provenance attribute of the netCDF files).

    Being a function of the job's threads, it is a param Snakemake derives from the
    job's resources and leaves out of its params rerun trigger, as it must: a
    config that only adds runs changes the hash, extending a run changes its
    cycles, and neither may re-run a finished job. What a job's outputs depend on
    is in its rule's other params (trigger and the like) and inputs."""
    cfg = scene_config(wildcards)
    spec = dataclasses.replace(spec_of(wildcards), ranks=threads)
    return dict(
        spec=dataclasses.asdict(spec),
        engine=cfg["engine"],
        scene=cfg["scene"],
        config_sha256=configuration.config_sha256(cfg),
    )


def scene_setting(section, key, scale=None):
    """Param function: a setting of the job's scene, times another one (section, key)."""

    def value(wildcards):
        cfg = scene_config(wildcards)
        return cfg[section][key] * (cfg[scale[0]][scale[1]] if scale else 1)

    return value


def previous_restart(wildcards):
    return layout.previous_restart(
        int(wildcards.chunk), wildcards.scene, wildcards.mu, wildcards.seed
    )


def chunk_files(suffix):
    """Input function: one file per chunk of the run, e.g. chunk_files('.strobe.dump')."""

    def files(wildcards):
        spec = spec_of(wildcards)
        return [
            chunk_file(wildcards, k, suffix)
            for k in range(len(chunk_bounds(spec.cycles, spec.chunk_cycles)))
        ]

    return files


def scene_runs(scene=SCENE):
    """[(mu label, seed), ...] of a scene's runs, in config order."""
    return [(mu, seed) for s, mu, seed in RUNS if s == scene]


def run_paths(pattern, scene=SCENE):
    """``pattern`` (with {scene}, {mu}, {seed}) for every run of a scene."""
    return [pattern.format(scene=scene, mu=mu, seed=seed) for mu, seed in scene_runs(scene)]


def maybe_temp(path):
    """The raw contact-sample dumps are temporary unless the scene keeps them."""
    return path if CFG["sampling"]["keep_dumps"] else temp(path)


def window_chunk_files(suffix):
    """Input function: the files of the chunks that overlap the measurement window
    (the only chunks that write contact samples and quarter-cycle frames)."""

    def files(wildcards):
        spec = spec_of(wildcards)
        w0, w1 = spec.window
        return [
            chunk_file(wildcards, k, suffix)
            for k, (c0, c1) in enumerate(chunk_bounds(spec.cycles, spec.chunk_cycles))
            if c1 >= w0 and c0 < w1
        ]

    return files


def prepare_trigger(wildcards):
    """What the preparation depends on (a change re-runs it and everything after)."""
    spec = spec_of(wildcards)
    return {
        k: v
        for k, v in vars(spec).items()
        if k
        not in (
            "cycles",
            "transient_cycles",
            "window_cycles",
            "samples_per_cycle",
            "chunk_cycles",
            "ranks",
        )
    }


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
    if scene_config(wildcards)["sampling"]["keep_contact_samples"]:
        return {"contacts": run_path("contacts.nc").format(**wildcards)}
    return {"samples": window_chunk_files(".samples.contacts")(wildcards)}


# The speed-against-error study's results, and the table a scene's error page reads.
# Without a study of its own, a config reads the default study's, when run here.
STUDY_NAME = STUDY.name if STUDY else study.default_name()
STUDY_TABLE = layout.study_table(STUDY_NAME)


def study_pareto(ext):
    return layout.study_pareto(ext, STUDY_NAME)


def study_log(rule_name):
    return layout.study_log(rule_name, STUDY_NAME)


def measured_table():
    """The study table this scene's error is read from: a run one, else the
    committed one, else "" (the page then says how to measure it). A param, not an
    input: as an input it would pull the study's hour of runs into every scene's DAG
    whenever the code they depend on changes."""
    for path in (STUDY_TABLE, os.path.join(workflow.basedir, layout.COMMITTED_TABLE)):
        if os.path.exists(path):
            return path
    return ""


def measured_table_digest(wildcards):
    """The table's digest: a new table re-runs the scene's error page (params trigger)."""
    path = measured_table()
    return digests.digest(path) if path else ""


# The figures' inputs (figures.smk): Snakemake's linter wants no functions beside rules.
SUMMARY = scene_path("summary.csv")
RUN_MUS = [float(mu) for mu, _ in scene_runs()]  # aligned with run_paths()


def figure_inputs(figure):
    """The rule's input files: summary.csv and every run's file of each kind the
    figure reads; contacts.nc only where the scene keeps its contact samples."""
    inputs = {}
    for kind in figure.reads:
        if kind == registry.SUMMARY:
            inputs[kind] = SUMMARY
        elif kind != "contacts" or CFG["sampling"]["keep_contact_samples"]:
            inputs[kind] = run_paths(run_path(f"{kind}.nc"))
    return inputs
