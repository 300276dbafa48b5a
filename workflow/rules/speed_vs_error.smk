# Stage 6, on demand: the speed-against-error study of the config's speed_vs_error
# section (`snakemake --cores 2 speed_vs_error`). Its variants are scenes of their
# own, results/{study}/{variant}/, run by the same rules as every other run; this
# file only gathers their summaries into the table and the Pareto figure.
#
# Every scene's report states its own error (report/error.html and
# figures/speed_vs_error.png) from the freshest table there is: this config's
# study's if it has been run, else the committed one of the default study
# (docs/speed-vs-error/table.csv). Which one is read is part of the page.

if STUDY:
    # (scene, summary.json) of every study run: the table is read by scene
    STUDY_SUMMARIES = [
        (scene, path)
        for scene in STUDY.scenes
        for path in run_paths(run_path("summary.json"), scene=scene)
    ]

    rule speed_vs_error:
        """The whole study: every variant's runs, the table and the Pareto figure."""
        input:
            STUDY_TABLE,
            study_pareto("png"),

    rule speed_vs_error_table:
        input:
            [path for _, path in STUDY_SUMMARIES],
        output:
            STUDY_TABLE,
        log:
            study_log("speed_vs_error_table"),
        params:
            variants=study.table_variants(STUDY),
            scenes=[scene for scene, _ in STUDY_SUMMARIES],  # of each input
        script:
            "../scripts/speed_vs_error_table.py"

    rule speed_vs_error_pareto:
        input:
            table=STUDY_TABLE,
        output:
            png=report(
                study_pareto("png"), caption="../report/pareto.rst", category="Speed against error"
            ),
            pdf=study_pareto("pdf"),
        log:
            study_log("speed_vs_error_pareto"),
        params:
            highlight=None,
        script:
            "../scripts/speed_vs_error_figure.py"


ERROR_FILES = [report_path("error.html"), figure_path("speed_vs_error", "png")]


rule scene_error:
    """This scene's knob combination against the reference (the rows knob = scene)."""
    output:
        html=report(
            report_path("error.html"),
            caption="../report/error.rst",
            category="Speed against error",
        ),
        png=report(
            figure_path("speed_vs_error", "png"),
            caption="../report/pareto.rst",
            category="Speed against error",
        ),
        pdf=figure_path("speed_vs_error", "pdf"),
    log:
        scene_log("scene_error"),
    params:
        highlight=SCENE,
        # Where the table is (an absolute path for the committed one) is no trigger: a
        # moved clone must not re-run the page. A param of the job's threads is left
        # out of Snakemake's params trigger; the table's digest is the trigger.
        table=lambda wildcards, threads: measured_table(),
        table_digest=measured_table_digest,
    script:
        "../scripts/speed_vs_error_figure.py"
