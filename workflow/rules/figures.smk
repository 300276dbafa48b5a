# Stage 5: the paper's figures, the claims table and the report's provenance.
# `snakemake --report results/{scene}/report.html` gathers every output marked
# report() below, with its caption from workflow/report/.


report: "../report/workflow.rst"


FIGURE_FILES = [figure_path(name, ext) for name in registry.FIGURES for ext in ("png", "pdf")]
REPORT_FILES = [
    report_path(name)
    for name in ("claims.csv", "fits.csv", "claims.html", "provenance.html", "headline.rst")
]

for _figure in registry.FIGURES.values():

    rule:
        name:
            f"figure_{_figure.name}"
        input:
            **figure_inputs(_figure),
        output:
            png=report(
                figure_path(_figure.name, "png"),
                caption=f"../report/{_figure.caption}",
                category="Figures",
                subcategory=_figure.subcategory,
            ),
            pdf=figure_path(_figure.name, "pdf"),
        log:
            scene_log(f"figure_{_figure.name}"),
        benchmark:
            scene_benchmark_path(f"figure_{_figure.name}")
        params:
            figure=_figure.name,
        script:
            "../scripts/figures_draw.py"


rule claims:
    """The paper's claims evaluated on this scene's summary, with the fits of the
    relaxation branches that the headline claims test."""
    input:
        summary=SUMMARY,
    output:
        table=report_path("claims.csv"),
        fits=report(report_path("fits.csv"), caption="../report/fits.rst", category="Tables"),
        html=report(report_path("claims.html"), caption="../report/claims.rst", category="Claims"),
    log:
        scene_log("claims"),
    benchmark:
        scene_benchmark_path("claims")
    params:
        scene=SCENE,
    script:
        "../scripts/figures_report.py"


rule headline:
    """The report's first page: Fig. 1 and the claims' verdicts, which the report's
    front text (workflow/report/workflow.rst) includes."""
    input:
        claims=report_path("claims.csv"),
        fig1=figure_path("fig1", "png"),
    output:
        report_path("headline.rst"),
    log:
        scene_log("headline"),
    benchmark:
        scene_benchmark_path("headline")
    params:
        scene=SCENE,
    script:
        "../scripts/figures_report.py"


rule provenance:
    """Config and its hash, software versions, commit, seeds, runtimes, disk, claims.
    Runs last: it reads every benchmark file the scene's jobs wrote."""
    input:
        summary=SUMMARY,
        claims=report_path("claims.csv"),
        figures=FIGURE_FILES,
        traj=run_paths(run_path("traj.nc")),
    output:
        report(
            report_path("provenance.html"),
            caption="../report/provenance.rst",
            category="Provenance",
        ),
    log:
        scene_log("provenance"),
    params:
        scene=SCENE,
        # the directory whose disk use the page reports (a function: not an output prefix)
        scene_dir=lambda wildcards: layout.scene_dir(SCENE),
        benchmark_dir=layout.benchmark_dir(SCENE),
        config=SCENES[SCENE],
        config_sha256=CONFIG_SHA256,
        git_commit=GIT_COMMIT,
    script:
        "../scripts/figures_report.py"
