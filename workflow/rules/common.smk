# Config validation, sweep expansion and the helpers that give the rules every path
# they use, built from workflow/lib/shear_workflow/layout.py (the one spelling of the layout).
import dataclasses
import functools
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
from shear_workflow import job_resources
from analysis.simulate.protocol import chunk_span, writes_window
from analysis.common import digests
from shear_workflow import locks
from shear_workflow import run_identity
from shear_workflow import cost
from shear_workflow import status
from shear_workflow.scripting import git_commit

# A killed run left its locks: re-running the same command must resume, not fail;
# locks whose owner may be alive stay, with who holds them and how to unlock by hand.
locks.guard(workflow, logger)


onstart:
    # Before the first job: hold every results folder this run writes, for its life
    # (another run's end cannot remove these locks, as it does Snakemake's own).
    try:
        for message in locks.hold_run_folders(workflow):
            logger.info(message)
    except locks.FolderBusy as err:
        raise WorkflowError(str(err)) from None


def refuse(message):
    """Stop the plan, before any job, with ``message`` alone: a WorkflowError would
    add the Snakefile's own lines (file, line, frames) to what is the user's to fix."""
    print(f"error: {message}", file=sys.stderr)
    sys.exit(1)


def _validated(raw):
    try:
        cfg, warnings = configuration.validate(raw)
    except configuration.ConfigError as err:
        refuse(str(err))
    for message in warnings:
        logger.warning(f"config warning: {message}")
    return cfg


def _read_strictly(paths):
    """Snakemake read the config files already, taking the last of a key given twice;
    read each again so that a duplicate key or an alias is named with its line."""
    for path in paths:
        try:
            configuration.read_yaml(path)
        except configuration.ConfigError as err:
            refuse(str(err))


_read_strictly(workflow.overwrite_configfiles or [f"{workflow.basedir}/config.yaml"])
CFG = _validated(config)
SCENE = CFG["scene"]
# The engine found must be able to run the templates: say so now, not in a job.
try:
    for message in adapter(CFG["engine"]).check_installation():
        logger.warning(f"engine warning: {message}")
except EngineError as err:
    refuse(str(err))
# Every scene this config defines: its own, then its speed-vs-error study's
# variants (results/{study}/{variant}/). Run-level rules take the scene as a
# wildcard; scene-level rules (tables, figures, report) are this config's scene's.
SCENES = study.scene_configs(CFG, workflow.basedir)
STUDY = study.plan(CFG, workflow.basedir)


def _check_results_folders(scenes):
    """results/ writable, and each scene's folder its own: a folder under results/
    that is a link to another (results/tiny2 -> results/tiny) would hand one scene's
    runs to another. results/ itself may be a link (to a scratch disk)."""
    root = Path(layout.RESULTS)
    if root.exists() and not os.access(root, os.W_OK | os.X_OK):
        refuse(
            f"{root.absolute()} is not writable: the workflow writes every "
            "output there (make it writable, or run from a copy)"
        )
    for scene in scenes:
        folder = Path(layout.scene_dir(scene))
        own = root.resolve() / folder.relative_to(root)
        if folder.exists() and folder.resolve() != own:
            refuse(
                f"{folder} is a link to {folder.resolve()}: a scene's runs "
                "must be its own; remove the link or name another scene"
            )


_check_results_folders(SCENES)
RUNS = {
    (scene, run.mu_label, str(run.seed)): run
    for scene, scene_cfg in SCENES.items()
    for run in configuration.expand_runs(scene_cfg)
}


def _check_identities():
    """Each run folder that exists holds the run the config asks for, before any job
    and whether or not .snakemake/ remembers (shear_workflow/run_identity.py)."""
    wanted = {
        layout.run_dir(scene, mu, seed): run_identity.of(
            scene, SCENES[scene]["engine"], configuration.run_spec(SCENES[scene], run)
        )
        for (scene, mu, seed), run in RUNS.items()
        if os.path.isdir(layout.run_dir(scene, mu, seed))
    }
    try:
        run_identity.check_runs(wanted)
    except (run_identity.IdentityError, digests.DamagedFile) as err:
        refuse(str(err))


if workflow.is_main_process:
    _check_identities()


def _announce_cost():
    """Before any job: what is left of this scene will cost (shear_workflow/cost.py);
    a real run estimated above execution.max_hours of wall time is refused."""
    resources = workflow.resource_settings
    cores = resources.cores or resources.nodes or 1
    estimate = cost.scene_cost(CFG, cores, lambda run: status.run_finished(CFG, run))
    logger.info(estimate.line(SCENE))
    for section in ("model", "protocol"):
        if section not in config:
            logger.warning(
                f"config warning: the config gives no `{section}`, so it takes the paper's "
                f"defaults for it ({_defaults(section)}): see docs/config.md"
            )
    try:
        cost.check_budget(estimate, CFG["execution"]["max_hours"], SCENE)
    except ValueError as err:
        if not locks.is_dry_run(workflow):
            refuse(str(err))
        logger.warning(f"a real run would stop here: {err}")


def _defaults(section):
    shown = {"model": ("n_mobile",), "protocol": ("strain_rate", "timestep")}[section]
    return ", ".join(f"{key} {CFG[section][key]:g}" for key in shown)


# (Not for --lint, which reads the Snakefile to check it, plans nothing and would
# print the cost among its findings; Snakemake tells the Snakefile only by argv.)
if workflow.is_main_process and "--lint" not in sys.argv:
    _announce_cost()
CONFIG_SHA256 = configuration.config_sha256(SCENES[SCENE])
GIT_COMMIT = git_commit()  # for the report only: never a rule param of a run's job
RANKS = CFG["execution"]["ranks"]
# The engine's logs carry its name (log.prepare.lammps, chunk0001.log.liggghts).
LOG_SUFFIX = f".log.{CFG['engine']}"
PREPARE_LOG = f"log.prepare.{CFG['engine']}"


# A run's paths are patterns in its wildcards scene, mu and seed (and an engine job's
# chunks first and last).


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


def shear_job_path(suffix):
    """A file of one engine job (wildcards first and last, its chunks, four digits
    each): engine/shear{first}-{last}<suffix>."""
    return layout.shear_job_file(suffix)


def benchmark_path(rule_name):
    """The benchmark file of a run's job."""
    return layout.run_benchmark(rule_name)


def shear_job_benchmark_path(rule_name):
    return layout.shear_job_benchmark(rule_name)


wildcard_constraints:
    scene=r"[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)?",
    mu=r"[0-9.eE+-]+",
    seed=r"\d+",
    first=r"\d{4}",
    last=r"\d{4}",


def run_of(wildcards):
    return RUNS[(wildcards.scene, wildcards.mu, wildcards.seed)]


def scene_config(wildcards):
    return SCENES[wildcards.scene]


def store_traj_threads_of(wildcards):
    # On a period grid every frame is tessellated, in threads - 1 processes beside the
    # store; --cores caps them.
    return job_resources.store_traj_threads(scene_config(wildcards)["sampling"]["traj_period"])


def grid_overlap_a(wildcards):
    """The self-overlap distance (cm) a store on a period grid sums its pairs at; None
    for a store of every frame, whose traj.nc the analysis settings do not touch."""
    cfg = scene_config(wildcards)
    if cfg["sampling"]["traj_period"] == 1:
        return None
    return cfg["analysis"]["overlap_a"] * cfg["model"]["d_small"]


def spec_of(wildcards):
    return _spec(wildcards.scene, wildcards.mu, wildcards.seed)


@functools.lru_cache(maxsize=None)
def _spec(scene, mu, seed):
    # Every job's input, param and resource functions ask for it: the paper's sweep
    # plans thousands of jobs, so it is built once per run.
    return configuration.run_spec(SCENES[scene], RUNS[(scene, mu, seed)])


@functools.lru_cache(maxsize=None)
def _jobs(scene, mu, seed):
    limit = SCENES[scene]["execution"]["time_limit_minutes"]
    return job_resources.run_jobs(_spec(scene, mu, seed), limit)


def engine_jobs(wildcards):
    """The run's engine jobs: [(first chunk, last chunk), ...]."""
    return _jobs(wildcards.scene, wildcards.mu, wildcards.seed)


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
        identity=run_identity.of(cfg["scene"], cfg["engine"], spec_of(wildcards)),
        keep_cycle_dumps=cfg["sampling"]["keep_cycle_dumps"],
        cycle_forces=cfg["sampling"]["cycle_forces"],
        traj_format=cfg["sampling"]["traj_format"],
        traj_bits=cfg["sampling"].get("traj_bits"),
        traj_period=cfg["sampling"]["traj_period"],
    )


def scene_setting(section, key, scale=None):
    """Param function: a setting of the job's scene, times another one (section, key)."""

    def value(wildcards):
        cfg = scene_config(wildcards)
        return cfg[section][key] * (cfg[scale[0]][scale[1]] if scale else 1)

    return value


def _job_file(wildcards, job, suffix):
    first, last = job
    return layout.shear_job_file(suffix, wildcards.scene, wildcards.mu, wildcards.seed, first, last)


def previous_job(wildcards):
    """What an engine job starts from: the preparation's restart for the first job,
    the previous job's manifest (its chunks finished) after."""
    jobs = engine_jobs(wildcards)
    job = (int(wildcards.first), int(wildcards.last))
    if job not in jobs:
        raise WorkflowError(
            f"engine job chunks {wildcards.first}-{wildcards.last} is not "
            f"one of run mu={wildcards.mu} seed={wildcards.seed}'s: {jobs}"
        )
    index = jobs.index(job)
    if index == 0:
        return layout.engine_file("prepared.restart", wildcards.scene, wildcards.mu, wildcards.seed)
    return _job_file(wildcards, jobs[index - 1], ".json")


def shear_manifests(wildcards):
    """Input function: the manifests of every engine job of the run, in order."""
    return [_job_file(wildcards, job, ".json") for job in engine_jobs(wildcards)]


def scene_runs(scene=SCENE):
    """[(mu label, seed), ...] of a scene's runs, in config order."""
    return [(mu, seed) for s, mu, seed in RUNS if s == scene]


def run_paths(pattern, scene=SCENE):
    """``pattern`` (with {scene}, {mu}, {seed}) for every run of a scene."""
    return [pattern.format(scene=scene, mu=mu, seed=seed) for mu, seed in scene_runs(scene)]


def maybe_temp(path):
    """The raw contact-sample dumps are temporary unless the scene keeps them."""
    return path if CFG["sampling"]["keep_dumps"] else temp(path)


def window_samples(wildcards):
    """Input function: the contact samples of the run's window jobs (one chunk each)."""
    spec = spec_of(wildcards)
    return [
        _job_file(wildcards, job, ".samples.contacts")
        for job in engine_jobs(wildcards)
        if writes_window(chunk_span(spec.cycles, spec.chunk_cycles, job[0]), spec.window)
    ]


def prepare_trigger(wildcards):
    """What the preparation depends on (a change re-runs it and everything after):
    the run's physics, which its identity holds."""
    return run_identity.physics(spec_of(wildcards))


def stop_policy(wildcards):
    """When a self-extending run stops (configuration.stop_rule) and the dynamics
    settings its assessment uses (self-overlap threshold in cm, lag grid, memory); None
    for a fixed length, so that analysis settings never re-run a fixed run's engine
    jobs, and for a job whose chunks all start before the run's shortest length."""
    cfg = scene_config(wildcards)
    policy = configuration.stop_rule(cfg, run_of(wildcards))
    spec = spec_of(wildcards)
    last_start = chunk_span(spec.cycles, spec.chunk_cycles, int(wildcards.last))[0]
    if policy is None or last_start < policy["min_cycles"]:
        return None  # a job that cannot stop early; new criteria must not re-run it
    analysis, traj_period = cfg["analysis"], cfg["sampling"]["traj_period"]
    return dict(
        policy,
        overlap_a=analysis["overlap_a"] * cfg["model"]["d_small"],
        lag_grid=analysis["lag_grid"],
        memory_gb=analysis["memory_gb"],
        # only where set: a new key would re-run every self-extending run's jobs
        **({"traj_period": traj_period} if traj_period > 1 else {}),
    )


def shear_trigger(wildcards):
    """What an engine job depends on: the run's settings but not its total length
    (extending a run re-runs only its last job, which keeps its finished chunks) or
    its ranks, and the job's chunks' cycles. The settings alone are what each chunk's
    record holds (shear_job.py); the window's place is in the records of the chunks
    that write its outputs, so that a window at the end of a run that is extended
    re-runs only those."""
    spec = spec_of(wildcards)
    settings = run_identity.explicit(
        {k: v for k, v in vars(spec).items() if k not in ("cycles", "ranks", "window_start")}
    )
    chunks = range(int(wildcards.first), int(wildcards.last) + 1)
    return dict(
        settings=settings,
        cycles=[list(chunk_span(spec.cycles, spec.chunk_cycles, k)) for k in chunks],
    )


def constraint_samples(wildcards):
    """contacts.nc where the scene keeps it; otherwise the window's raw sample dumps,
    reduced while streaming."""
    if scene_config(wildcards)["sampling"]["keep_contact_samples"]:
        return {"contacts": run_path("contacts.nc").format(**wildcards)}
    return {"samples": window_samples(wildcards)}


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
