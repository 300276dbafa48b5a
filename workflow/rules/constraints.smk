# Stage 3b: contact states, dynamic constraints, eta, Z, phi, percolation, force PDFs.


def constraint_samples(wildcards):
    """contacts.nc where the scene keeps it; otherwise the window's raw sample dumps,
    reduced while streaming."""
    if CFG["sampling"]["keep_contact_samples"]:
        return {"contacts": RUN_DIR.format(**wildcards) + "/contacts.nc"}
    return {"samples": window_chunk_files(".samples.dump")(wildcards),
            "data": ENGINE_DIR.format(**wildcards) + "/scene.data"}


rule constraints:
    input:
        unpack(constraint_samples),
        traj=RUN_DIR + "/traj.nc",
    output:
        dataset=RUN_DIR + "/constraints.nc",
        scalars=RUN_DIR + "/scalars/constraints.json",
    params:
        eps=CFG["analysis"]["eps"],
    log:
        RUN_DIR + "/logs/constraints.log",
    benchmark:
        benchmark_path("constraints")
    script:
        "../scripts/constraints.py"
