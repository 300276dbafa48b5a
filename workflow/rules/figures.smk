# Stage 5: the paper's figures, the claims table and the report's provenance.
# `snakemake --report results/{scene}/report.html` gathers every output marked
# report() below, with its caption from workflow/report/.

report: "../report/workflow.rst"

SUMMARY = scene_path("summary.csv")
RUN_MUS = [float(mu) for mu, _ in scene_runs()]  # aligned with run_paths()
# every run's file of each kind, e.g. RUN_FILES["dynamics"]
RUN_FILES = {name: run_paths(run_path(f"{name}.nc")) for name in (
    "traj", "traj_quarter", "cycle_contacts", "contacts", "constraints", "dynamics",
    "d2min")}
MAP_FILES = {name: RUN_FILES[name] for name in (
    "traj", "traj_quarter", "cycle_contacts", "constraints", "d2min")}
if CFG["sampling"]["keep_contact_samples"]:
    MAP_FILES["contacts"] = RUN_FILES["contacts"]

# figure -> (report subcategory, its input files)
FIGURES = {
    "fig1": ("Main", dict(summary=SUMMARY)),
    "fig2": ("Main", dict(summary=SUMMARY, constraints=RUN_FILES["constraints"])),
    "fig3": ("Main", dict(summary=SUMMARY, **MAP_FILES)),
    "fig4": ("Main", dict(summary=SUMMARY, **MAP_FILES)),
    "ed_msd": ("Extended Data", dict(dynamics=RUN_FILES["dynamics"])),
    "ed_persistence": ("Extended Data", dict(dynamics=RUN_FILES["dynamics"])),
    "ed_structure": ("Extended Data", dict(summary=SUMMARY)),
    "ed_chi4": ("Extended Data", dict(dynamics=RUN_FILES["dynamics"])),
    "ed_forces": ("Extended Data", dict(constraints=RUN_FILES["constraints"])),
    "ed_force_network": ("Extended Data", dict(summary=SUMMARY, **MAP_FILES)),
}
FIGURE_FILES = [scene_path(f"figures/{name}.{ext}") for name in FIGURES
                for ext in ("png", "pdf")]
REPORT_FILES = [scene_path(f"report/{name}")
                for name in ("claims.csv", "claims.html", "provenance.html")]

for _name, (_subcategory, _inputs) in FIGURES.items():

    rule:
        name:
            f"figure_{_name}"
        input:
            **_inputs,
        output:
            png=report(
                scene_path(f"figures/{_name}.png"),
                caption=f"../report/{_name}.rst",
                category="Figures",
                subcategory=_subcategory,
            ),
            pdf=scene_path(f"figures/{_name}.pdf"),
        params:
            figure=_name,
            mus=RUN_MUS,
        log:
            scene_path(f"logs/figure_{_name}.log"),
        benchmark:
            scene_path(f"benchmarks/figure_{_name}/scene.tsv")
        script:
            "../scripts/figures_draw.py"


rule claims:
    """The paper's qualitative claims evaluated on this scene's summary."""
    input:
        summary=SUMMARY,
    output:
        table=scene_path("report/claims.csv"),
        html=report(scene_path("report/claims.html"), caption="../report/claims.rst",
                    category="Claims"),
    log:
        scene_path("logs/claims.log"),
    benchmark:
        scene_path("benchmarks/claims/scene.tsv")
    script:
        "../scripts/figures_report.py"


rule provenance:
    """Config and its hash, software versions, commit, seeds, runtimes, disk, claims.
    Runs last: it reads every benchmark file the scene's jobs wrote."""
    input:
        summary=SUMMARY,
        claims=scene_path("report/claims.csv"),
        figures=FIGURE_FILES,
        traj=run_paths(run_path("traj.nc")),
    output:
        report(scene_path("report/provenance.html"), caption="../report/provenance.rst",
               category="Provenance"),
    params:
        config=SCENES[SCENE],
        config_sha256=CONFIG_SHA256,
        git_commit=GIT_COMMIT,
    log:
        scene_path("logs/provenance.log"),
    script:
        "../scripts/figures_report.py"
