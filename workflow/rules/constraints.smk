# Stage 3b: contact states, dynamic constraints, eta, Z, phi, percolation, force PDFs.


def constraint_samples(wildcards):
    """contacts.nc where the scene keeps it; otherwise the window's raw sample dumps,
    reduced while streaming."""
    if CFG["sampling"]["keep_contact_samples"]:
        return {"contacts": RUN_DIR.format(**wildcards) + "/contacts.nc"}
    return {"samples": window_chunk_files(".samples.dump")(wildcards)}


rule constraint_reduction:
    """Contact states and their cycle averages over the window. It reads only the
    window, so a run extended later does not need its samples again."""
    input:
        unpack(constraint_samples),
        data=ENGINE_DIR + "/scene.data",
    output:
        RUN_DIR + "/constraints_reduced.nc",
    params:
        eps=CFG["analysis"]["eps"],
    log:
        RUN_DIR + "/logs/constraint_reduction.log",
    benchmark:
        benchmark_path("constraint_reduction")
    script:
        "../scripts/constraint_reduction.py"


rule constraints:
    """The reduction plus the structure of each window cycle's first frame."""
    input:
        reduced=RUN_DIR + "/constraints_reduced.nc",
        traj=RUN_DIR + "/traj.nc",
    output:
        dataset=RUN_DIR + "/constraints.nc",
        scalars=RUN_DIR + "/scalars/constraints.json",
    log:
        RUN_DIR + "/logs/constraints.log",
    benchmark:
        benchmark_path("constraints")
    script:
        "../scripts/constraints.py"
