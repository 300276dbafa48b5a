"""Where the workflow's files live: the one spelling of the results layout
(docs/outputs.md), for the rules (workflow/rules/common.smk builds every path it
gives them from here) and for whatever reads results without Snakemake
(python -m shear_workflow.status, benchmarks/, tests/).

A path is relative to the directory the workflow runs in (Snakemake's
--directory), or to ``results`` where a tool keeps its results elsewhere. A field
left out stays a wildcard ("{scene}", "{mu}", "{seed}", "{first}", "{last}"), so the
rules take their patterns from the same functions that give a tool one run's files.
``mu`` is the mu label as the config writes it (``configuration.Run.mu_label``),
``chunk``, ``first`` and ``last`` chunk indices (an engine job runs chunks first to
last; its own files carry both, each chunk's files its own index).
"""

import re

RESULTS = "results"
# The default study's table as committed, relative to the repository (not to the
# directory the workflow runs in): every scene's error page reads it until a study
# has been run.
COMMITTED_TABLE = "docs/speed-vs-error/table.csv"


def _field(name: str, value) -> str:
    return "{" + name + "}" if value is None else str(value)


def _chunk(k, field="chunk") -> str:
    return _field(field, None) if k is None else chunk_name(k)


def _run_job(mu, seed) -> str:
    """A run's part of its jobs' benchmark file names."""
    return f"mu{_field('mu', mu)}_seed{_field('seed', seed)}"


def _log(rule: str) -> str:
    return f"logs/{rule}.log"


def chunk_name(k: int) -> str:
    """The chunk wildcard's value for chunk index ``k``: four digits."""
    return f"{k:04d}"


def scene_dir(scene=None, *, results=RESULTS) -> str:
    """results/{scene}: every file of one scene. A study's variants are scenes
    under the study's own directory (study.plan names them '{study}/{variant}')."""
    return f"{results}/{_field('scene', scene)}"


def scene_file(name: str, scene=None, *, results=RESULTS) -> str:
    return f"{scene_dir(scene, results=results)}/{name}"


def figure_file(name: str, ext: str, scene=None) -> str:
    """One of a scene's figures: results/{scene}/figures/{name}.{ext}."""
    return scene_file(f"figures/{name}.{ext}", scene)


def report_file(name: str, scene=None) -> str:
    """A page or table of a scene's report: results/{scene}/report/{name}."""
    return scene_file(f"report/{name}", scene)


def scene_log(rule: str, scene=None) -> str:
    return scene_file(_log(rule), scene)


def run_dir(scene=None, mu=None, seed=None, *, results=RESULTS) -> str:
    """results/{scene}/runs/mu{mu}/seed{seed}: every file of one run."""
    return (f"{scene_dir(scene, results=results)}/runs/mu{_field('mu', mu)}"
            f"/seed{_field('seed', seed)}")


def run_file(name: str, scene=None, mu=None, seed=None, *, results=RESULTS) -> str:
    return f"{run_dir(scene, mu, seed, results=results)}/{name}"


def run_log(rule: str, scene=None, mu=None, seed=None) -> str:
    return run_file(_log(rule), scene, mu, seed)


def engine_dir(scene=None, mu=None, seed=None, *, results=RESULTS) -> str:
    """A run's engine directory: the rendered inputs, logs, restarts, dumps."""
    return run_file("engine", scene, mu, seed, results=results)


def engine_file(name: str, scene=None, mu=None, seed=None, *, results=RESULTS) -> str:
    return f"{engine_dir(scene, mu, seed, results=results)}/{name}"


def chunk_basename(suffix: str, chunk=None) -> str:
    """The name of a shear chunk's file in its engine directory: chunk{chunk}<suffix>."""
    return f"chunk{_chunk(chunk)}{suffix}"


def chunk_file(suffix: str, scene=None, mu=None, seed=None, chunk=None, *,
               results=RESULTS) -> str:
    """A file of one shear chunk: engine/chunk{chunk}<suffix>, e.g. chunk0003.restart."""
    return engine_file(chunk_basename(suffix, chunk), scene, mu, seed, results=results)


SHEAR_JOB_GLOB = "shear*-*"  # every engine job's files: shear_job_basename's names
_SHEAR_JOB = re.compile(r"shear(\d{4})-(\d{4})\.")


def shear_job_basename(suffix: str, first=None, last=None) -> str:
    """The name of an engine job's file in its engine directory: shear{first}-{last}<suffix>."""
    return f"shear{_chunk(first, 'first')}-{_chunk(last, 'last')}{suffix}"


def shear_job_chunks(name: str) -> range | None:
    """The chunks of the engine job whose file is ``name`` (shear_job_basename's
    inverse), None for another name."""
    match = _SHEAR_JOB.match(name)
    return range(int(match[1]), int(match[2]) + 1) if match else None


def shear_job_file(suffix: str, scene=None, mu=None, seed=None, first=None, last=None, *,
                   results=RESULTS) -> str:
    """A file of the engine job that runs chunks first..last: engine/shear{first}-{last}<suffix>
    (its manifest .json, the contact samples of a window job, its script log)."""
    return engine_file(shear_job_basename(suffix, first, last), scene, mu, seed,
                       results=results)


def previous_restart_basename(k: int) -> str:
    """The restart chunk ``k`` starts from, in its engine directory: the preparation's
    for the first chunk, the previous chunk's after."""
    return "prepared.restart" if k == 0 else chunk_basename(".restart", k - 1)


def previous_restart(k: int, scene=None, mu=None, seed=None, *, results=RESULTS) -> str:
    """previous_restart_basename's file, under results."""
    return engine_file(previous_restart_basename(k), scene, mu, seed, results=results)


def benchmark_dir(scene=None) -> str:
    """results/{scene}/benchmarks: the Snakemake benchmark files of the scene's jobs,
    one directory a rule."""
    return scene_file("benchmarks", scene)


def _benchmark(rule: str, job: str, scene) -> str:
    return f"{benchmark_dir(scene)}/{rule}/{job}.tsv"


def run_benchmark(rule: str, scene=None, mu=None, seed=None) -> str:
    """The Snakemake benchmark file of a run's job of ``rule``."""
    return _benchmark(rule, _run_job(mu, seed), scene)


def shear_job_benchmark(rule: str, scene=None, mu=None, seed=None, first=None,
                        last=None) -> str:
    """The Snakemake benchmark file of the engine job of chunks first..last."""
    job = f"{_run_job(mu, seed)}_chunks{_chunk(first, 'first')}-{_chunk(last, 'last')}"
    return _benchmark(rule, job, scene)


def scene_benchmark(rule: str, scene=None) -> str:
    """The Snakemake benchmark file of a scene's one job of ``rule``."""
    return _benchmark(rule, "scene", scene)


def study_file(name: str, study: str) -> str:
    """A file of a speed-against-error study: results/{study}/<name>, beside its
    variants' scenes."""
    return scene_file(name, study)


def study_table(study: str) -> str:
    return study_file("table.csv", study)


def study_pareto(ext: str, study: str) -> str:
    return study_file(f"pareto.{ext}", study)


def study_log(rule: str, study: str) -> str:
    return study_file(_log(rule), study)
