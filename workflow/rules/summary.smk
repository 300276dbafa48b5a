# Stage 4: every run's scalars in summary.json, every scene's runs in summary.csv.

SCALAR_PARTS = ["constraints", "dynamics"]


rule summary_run:
    input:
        parts=expand(RUN_DIR + "/scalars/{part}.json", part=SCALAR_PARTS, allow_missing=True),
        wall=chunk_files(".wall.dat"),
        logs=lambda w: [ENGINE_DIR.format(**w) + "/log.prepare.lammps"]
        + chunk_files(".log.lammps")(w),
    output:
        RUN_DIR + "/summary.json",
    log:
        RUN_DIR + "/logs/summary_run.log",
    script:
        "../scripts/summary_run.py"


rule summary_scene:
    input:
        run_paths(RUN_DIR + "/summary.json"),
    output:
        RESULTS + "/summary.csv",
    log:
        RESULTS + "/logs/summary_scene.log",
    script:
        "../scripts/summary_scene.py"
