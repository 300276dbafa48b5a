# Stage 1: one engine run per (mu, seed), prepared once and sheared in restartable
# chunks. A killed chunk loses only itself: every finished chunk is the output of its
# own job, which Snakemake never deletes when a later job fails.

from shear_workflow import job_resources

TIME_LIMIT = CFG["execution"]["time_limit_minutes"]
# `mpi` marks an MPI job for the SLURM executor (the engine adapter picks the launcher).
# A one-rank job must not carry it at all: the executor refuses mpi with one task, and
# even an empty value would make it run the job as an MPI job. Each rank is one core
# (cpus_per_task; the executor's default would give every rank `threads` cores).
MPI = {"mpi": "mpirun", "cpus_per_task": 1} if RANKS > 1 else {}
# A chunk asking for more than the scheduler's limit would be killed at every attempt.
try:
    job_resources.check_chunk_fits(
        configuration.run_spec(CFG, next(iter(RUNS.values()))), TIME_LIMIT
    )
except ValueError as err:
    raise WorkflowError(str(err)) from None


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


rule simulate_chunk:
    """One restartable stretch of cyclic shear at constant pressure.

    The per-cycle frames are kept gzipped (a fifth of their size, smaller than the
    netCDF they become) and the per-cycle contacts as they come (record files of
    exact float64 on LAMMPS): a run extended later rebuilds its trajectory from them
    without re-running the engine. The contact samples, read only by window-only
    rules, are temporary. A ``.contacts`` file is whatever the engine's adapter
    writes: a record file or a text dump local (analysis.store.dumps reads both)."""
    input:
        restart=previous_restart,
        geometry=engine_path("geometry.json"),
    output:
        restart=chunk_path(".restart"),
        strobe=chunk_path(".strobe.dump.gz"),
        cycle_contacts=chunk_path(".cycle.contacts"),
        quarter=chunk_path(".quarter.dump.gz"),
        samples=maybe_temp(chunk_path(".samples.contacts")),
        wall=chunk_path(".wall.dat"),
        drive=chunk_path(".drive.dat"),
        input=chunk_path(".in"),
    log:
        engine=chunk_path(LOG_SUFFIX),
        script=chunk_path(".snakemake.log"),
    benchmark:
        chunk_benchmark_path("simulate_chunk")
    threads: RANKS
    resources:
        **MPI,
        tasks=RANKS,
        runtime=lambda wc, attempt: job_resources.chunk_minutes(
            spec_of(wc), int(wc.chunk), attempt, TIME_LIMIT
        ),
        mem_mb=lambda wc: job_resources.spec_mem_mb(spec_of(wc)),
    params:
        trigger=chunk_trigger,
        run=run_for_script,
        progress=run_path("progress.json"),
    script:
        "../scripts/simulate_chunk.py"
