# Stage 2: the engine's text dumps of every chunk -> the netCDF files of the output
# contract. After this stage nothing knows which engine ran. The chunks' files are
# read from the run's engine-job manifests (shear_job.chunk_paths).


rule store_traj:
    """Stroboscopic frames at gamma = 0 of the kept cycles (AMBER convention)."""
    input:
        initial=engine_path("initial_atoms.dump"),
        jobs=shear_manifests,
        log=engine_path(PREPARE_LOG),
    output:
        run_path("traj.nc"),
    log:
        run_log("store_traj"),
    benchmark:
        benchmark_path("store_traj")
    threads: store_traj_threads_of
    resources:
        runtime=lambda wc, threads: job_resources.store_traj_minutes(
            spec_of(wc), scene_config(wc)["sampling"]["traj_period"], TIME_LIMIT, threads
        ),
        mem_mb=lambda wc, threads: job_resources.store_traj_mem_mb(threads),
    params:
        run=run_for_script,
        overlap_a=grid_overlap_a,
    script:
        "../scripts/store_traj.py"


rule store_quarter:
    """Frames at maximal strain, a quarter cycle after each window frame."""
    input:
        jobs=shear_manifests,
        traj=run_path("traj.nc"),
    output:
        run_path("traj_quarter.nc"),
    log:
        run_log("store_quarter"),
    benchmark:
        benchmark_path("store_quarter")
    params:
        run=run_for_script,
    script:
        "../scripts/store_quarter.py"


rule store_cycle_contacts:
    """The contact list at every frame of traj.nc."""
    input:
        jobs=shear_manifests,
        data=engine_path("scene.data"),
        log=engine_path(PREPARE_LOG),
    output:
        run_path("cycle_contacts.nc"),
    log:
        run_log("store_cycle_contacts"),
    benchmark:
        benchmark_path("store_cycle_contacts")
    params:
        run=run_for_script,
    script:
        "../scripts/store_cycle_contacts.py"


rule store_contacts:
    """The intra-cycle contact samples of the measurement window (scenes that keep them)."""
    input:
        samples=window_samples,
        data=engine_path("scene.data"),
        log=engine_path(PREPARE_LOG),
    output:
        run_path("contacts.nc"),
    log:
        run_log("store_contacts"),
    benchmark:
        benchmark_path("store_contacts")
    params:
        run=run_for_script,
    script:
        "../scripts/store_contacts.py"


rule store_scalars:
    """The run's wall pressure and engine cost, from the engine's logs and wall records."""
    input:
        jobs=shear_manifests,
        prepare_log=engine_path(PREPARE_LOG),
    output:
        run_path("scalars/store.json"),
    log:
        run_log("store_scalars"),
    params:
        run=run_for_script,
    script:
        "../scripts/store_scalars.py"
