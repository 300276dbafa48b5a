# Stage 1: one engine run per (mu, seed), prepared once and sheared in restartable
# chunks, as few long engine jobs: each runs as many chunks as fit the scheduler's
# time limit (job_resources.run_jobs), and each chunk of the measurement window is a
# job of its own (its contact samples are its temporary output). A killed job loses
# only its running chunk: every finished chunk leaves its restart and a record, which
# the job's re-run finds (workflow/lib/shear_workflow/shear_job.py).

TIME_LIMIT = CFG["execution"]["time_limit_minutes"]
# `mpi` marks an MPI job for the SLURM executor (the engine adapter picks the launcher).
# A one-rank job must not carry it at all: the executor refuses mpi with one task, and
# even an empty value would make it run the job as an MPI job. Each rank is one core
# (cpus_per_task; the executor's default would give every rank `threads` cores).
MPI = {"mpi": "mpirun", "cpus_per_task": 1} if RANKS > 1 else {}
# A chunk asking for more than the scheduler's limit would be killed at every attempt.
# Checked on one run: every run of a scene has the same chunk size and atom count.
try:
    job_resources.check_chunk_fits(
        configuration.run_spec(CFG, next(iter(RUNS.values()))), TIME_LIMIT
    )
except ValueError as err:
    refuse(str(err))


rule simulate_prepare:
    """Scene generation, frictionless compaction under P, settling at the run's mu."""
    output:
        restart=engine_path("prepared.restart"),
        geometry=engine_path("geometry.json"),
        atoms=engine_path("initial_atoms.dump"),
        data=engine_path("scene.data"),
        input=engine_path("prepare.in"),
    log:
        engine=engine_path(PREPARE_LOG),
        script=engine_path("prepare.snakemake.log"),
    benchmark:
        benchmark_path("simulate_prepare")
    threads: RANKS
    resources:
        **MPI,
        tasks=RANKS,
        runtime=lambda wc: job_resources.prepare_minutes(spec_of(wc)),
        mem_mb=lambda wc: job_resources.spec_mem_mb(spec_of(wc)),
    params:
        trigger=prepare_trigger,
        run=run_for_script,
    script:
        "../scripts/simulate_prepare.py"


rule simulate_shear:
    """Chunks first..last of one run's cyclic shear at constant pressure, one after
    another, each from the previous one's restart.

    Every chunk keeps its files (engine/chunk{k}.*): the per-cycle frames gzipped,
    the per-cycle contacts as they come (record files of exact float64 on LAMMPS),
    its restart; a run extended later goes on from them without re-running the
    engine. The job's outputs are its manifest, which later jobs read the chunks'
    files from, and its contact samples: those of its one chunk for a window job
    (read only by window-only rules, so temporary), empty for the others."""
    input:
        previous=previous_job,
        geometry=engine_path("geometry.json"),
        # read only to assess a self-extending run (and for its provenance)
        initial=engine_path("initial_atoms.dump"),
        data=engine_path("scene.data"),
        log=engine_path(PREPARE_LOG),
    output:
        manifest=shear_job_path(".json"),
        samples=maybe_temp(shear_job_path(".samples.contacts")),
    log:
        script=shear_job_path(".snakemake.log"),
    benchmark:
        shear_job_benchmark_path("simulate_shear")
    threads: RANKS
    resources:
        **MPI,
        tasks=RANKS,
        runtime=lambda wc, attempt: job_resources.job_minutes(
            spec_of(wc), int(wc.first), int(wc.last), attempt, TIME_LIMIT
        ),
        mem_mb=lambda wc: job_resources.spec_mem_mb(spec_of(wc)),
    params:
        trigger=shear_trigger,
        run=run_for_script,
        progress=run_path("progress.json"),
        log_suffix=LOG_SUFFIX,
        stop=stop_policy,
    script:
        "../scripts/simulate_shear.py"
