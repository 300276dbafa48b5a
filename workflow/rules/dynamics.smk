# Stage 3a: MSDs, persistence functions, relaxation times, chi4; D2min.


rule dynamics:
    input:
        traj=RUN_DIR + "/traj.nc",
        cycle_contacts=RUN_DIR + "/cycle_contacts.nc",
    output:
        dataset=RUN_DIR + "/dynamics.nc",
        scalars=RUN_DIR + "/scalars/dynamics.json",
    params:
        overlap_a=CFG["analysis"]["overlap_a"] * CFG["model"]["d_small"],
    log:
        RUN_DIR + "/logs/dynamics.log",
    benchmark:
        benchmark_path("dynamics")
    script:
        "../scripts/dynamics.py"


rule d2min:
    """Non-affine displacement from the first window frame: after one cycle and at
    maximal strain a quarter cycle later."""
    input:
        traj=RUN_DIR + "/traj.nc",
        traj_quarter=RUN_DIR + "/traj_quarter.nc",
    output:
        RUN_DIR + "/d2min.nc",
    params:
        cutoff=CFG["analysis"]["d2min_cutoff"] * CFG["model"]["d_small"],
        reference_frame=0,  # traj.nc starts at the first window cycle
    log:
        RUN_DIR + "/logs/d2min.log",
    benchmark:
        benchmark_path("d2min")
    script:
        "../scripts/d2min.py"
