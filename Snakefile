# Frictional disks under cyclic shear at constant pressure: simulation, trajectory
# store, dynamics and constraint analysis, figures and report, for a sweep over mu.
# Config: config.yaml (the default scene) or --configfile configs/<scene>.yaml.

# config.yaml is the default scene; a --configfile replaces it rather than being
# merged into it (a merge would mix two scenes' keys). --config KEY=VALUE overrides
# the keys of whichever scene is read (Snakemake applies it after the file).
if not workflow.overwrite_configfiles:

    configfile: f"{workflow.basedir}/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/store.smk"
include: "workflow/rules/dynamics.smk"
include: "workflow/rules/constraints.smk"
include: "workflow/rules/summary.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/speed_vs_error.smk"


rule all:
    input:
        scene_path("summary.csv"),
        FIGURE_FILES,
        REPORT_FILES,
        ERROR_FILES,
        run_paths(run_path("d2min.nc")),
