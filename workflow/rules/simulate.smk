# Stage 1: one engine run per (mu, seed), prepared once and sheared in restartable
# chunks. A killed chunk loses only itself: every finished chunk is the output of its
# own job, which Snakemake never deletes when a later job fails.


def _prepare_trigger(wildcards):
    """What the preparation depends on (a change re-runs it and everything after)."""
    spec = spec_of(wildcards)
    return {k: v for k, v in vars(spec).items()
            if k not in ("cycles", "transient_cycles", "window_cycles",
                         "samples_per_cycle", "chunk_cycles", "ranks")}


def _chunk_trigger(wildcards):
    """What one chunk depends on: not the run's total length, so that extending a
    run re-runs only its last, partial chunk."""
    spec = spec_of(wildcards)
    bounds = chunk_bounds(spec.cycles, spec.chunk_cycles)[int(wildcards.chunk)]
    trigger = {k: v for k, v in vars(spec).items() if k not in ("cycles", "ranks")}
    return dict(trigger, bounds=list(bounds))


rule simulate_prepare:
    """Scene generation, frictionless compaction under P, settling at the run's mu."""
    output:
        restart=ENGINE_DIR + "/prepared.restart",
        geometry=ENGINE_DIR + "/geometry.json",
        atoms=ENGINE_DIR + "/initial_atoms.dump",
        contacts=ENGINE_DIR + "/initial_contacts.dump",
        data=ENGINE_DIR + "/scene.data",
        input=ENGINE_DIR + "/prepare.in",
    log:
        engine=ENGINE_DIR + "/log.prepare.lammps",
        script=ENGINE_DIR + "/prepare.snakemake.log",
    params:
        trigger=_prepare_trigger,
    threads: RANKS
    resources:
        tasks=RANKS,
        mpi=("mpirun" if RANKS > 1 else ""),
    benchmark:
        benchmark_path("simulate_prepare")
    script:
        "../scripts/simulate_prepare.py"


rule simulate_chunk:
    """One restartable stretch of cyclic shear at constant pressure.

    The per-cycle dumps are kept gzipped (a fifth of their size, smaller than the
    netCDF they become): a run extended later rebuilds its trajectory from them
    without re-running the engine. The contact samples, read only by window-only
    rules, are temporary."""
    input:
        restart=previous_restart,
        geometry=ENGINE_DIR + "/geometry.json",
    output:
        restart=CHUNK + ".restart",
        strobe=CHUNK + ".strobe.dump.gz",
        cycle_contacts=CHUNK + ".cycle_contacts.dump.gz",
        quarter=CHUNK + ".quarter.dump.gz",
        samples=maybe_temp(CHUNK + ".samples.dump"),
        wall=CHUNK + ".wall.dat",
        drive=CHUNK + ".drive.dat",
        input=CHUNK + ".in",
    log:
        engine=CHUNK + ".log.lammps",
        script=CHUNK + ".snakemake.log",
    params:
        trigger=_chunk_trigger,
        progress=RUN_DIR + "/progress.json",
    threads: RANKS
    resources:
        tasks=RANKS,
        mpi=("mpirun" if RANKS > 1 else ""),
    benchmark:
        benchmark_path("simulate_chunk")
    script:
        "../scripts/simulate_chunk.py"
