# Frictional disks under cyclic shear at constant pressure: simulation, trajectory
# store, dynamics and constraint analysis, figures and report, for a sweep over mu.
# Config: config.yaml (the default scene) or --configfile configs/<scene>.yaml.

configfile: "config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"


rule all:
    input:
        [last_restart(mu, seed) for mu, seed in RUNS],
