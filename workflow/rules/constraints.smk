# Stage 3b: contact states, dynamic constraints, eta, Z, phi, percolation, force PDFs.


rule constraint_reduction:
    """Contact states and their cycle averages over the window. It reads only the
    window, so a run extended later does not need its samples again."""
    input:
        unpack(constraint_samples),
        data=engine_path("scene.data"),
    output:
        run_path("constraints_reduced.nc"),
    log:
        run_log("constraint_reduction"),
    benchmark:
        benchmark_path("constraint_reduction")
    params:
        eps=scene_setting("analysis", "eps"),
        run=run_for_script,
    script:
        "../scripts/constraint_reduction.py"


rule constraints:
    """The reduction plus the structure of each window cycle's first frame."""
    input:
        reduced=run_path("constraints_reduced.nc"),
        traj=run_path("traj.nc"),
    output:
        dataset=run_path("constraints.nc"),
        scalars=run_path("scalars/constraints.json"),
    log:
        run_log("constraints"),
    benchmark:
        benchmark_path("constraints")
    script:
        "../scripts/constraints.py"
