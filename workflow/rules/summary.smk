# Stage 4: every run's scalars in summary.json, every scene's runs in summary.csv.

SCALAR_PARTS = ["constraints", "dynamics", "store"]


rule summary_run:
    input:
        parts=expand(run_path("scalars/{part}.json"), part=SCALAR_PARTS, allow_missing=True),
        jobs=shear_manifests,
        traj=run_path("traj.nc"),
    output:
        run_path("summary.json"),
    log:
        run_log("summary_run"),
    script:
        "../scripts/summary_run.py"


rule summary_scene:
    input:
        run_paths(run_path("summary.json")),
    output:
        runs=report(scene_path("summary.csv"), caption="../report/summary.rst", category="Tables"),
        by_mu=report(
            scene_path("summary_by_mu.csv"),
            caption="../report/summary_by_mu.rst",
            category="Tables",
        ),
    log:
        scene_log("summary_scene"),
    script:
        "../scripts/summary_scene.py"
