# Stage 3a: MSDs, persistence functions, relaxation times, chi4; D2min.


rule dynamics:
    input:
        traj=run_path("traj.nc"),
        cycle_contacts=run_path("cycle_contacts.nc"),
    output:
        dataset=run_path("dynamics.nc"),
        scalars=run_path("scalars/dynamics.json"),
    log:
        run_log("dynamics"),
    benchmark:
        benchmark_path("dynamics")
    threads: 1  # a cluster profile gives it more: processes that tessellate ahead
    resources:
        mem_mb=lambda wc, threads: job_resources.dynamics_mem_mb(
            scene_config(wc)["analysis"]["memory_gb"], threads
        ),
        runtime=lambda wc, threads: job_resources.dynamics_minutes(
            spec_of(wc), TIME_LIMIT, threads, scene_config(wc)["sampling"]["traj_period"]
        ),
    params:
        overlap_a=scene_setting("analysis", "overlap_a", scale=("model", "d_small")),
        lag_grid=scene_setting("analysis", "lag_grid"),
        memory_gb=scene_setting("analysis", "memory_gb"),
        slope_decades=scene_setting("analysis", "slope_decades"),
        cage_size=scene_setting("analysis", "cage_size", scale=("model", "d_small")),
        age_block=scene_setting("analysis", "age_block"),
    script:
        "../scripts/dynamics.py"


rule d2min:
    """Non-affine displacement from the first window frame: after one cycle and at
    maximal strain a quarter cycle later."""
    input:
        traj=run_path("traj.nc"),
        traj_quarter=run_path("traj_quarter.nc"),
    output:
        run_path("d2min.nc"),
    log:
        run_log("d2min"),
    benchmark:
        benchmark_path("d2min")
    params:
        cutoff=scene_setting("analysis", "d2min_cutoff", scale=("model", "d_small")),
        reference_cycle=lambda wildcards: spec_of(wildcards).window[0],
    script:
        "../scripts/d2min.py"
