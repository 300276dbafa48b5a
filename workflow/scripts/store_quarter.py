"""Engine dumps -> traj_quarter.nc (thin: analysis.store does the work)."""

from analysis import store
from analysis.engines import lammps
from scripting import run_from_wildcards, script_log

with script_log(snakemake.log[0]):
    _, spec = run_from_wildcards(snakemake)
    store.write_traj_quarter(snakemake.output[0], snakemake.input.quarter,
                             snakemake.input.traj, columns=lammps.QUARTER_COLUMNS,
                             steps_per_cycle=spec.steps.per_cycle, window=spec.window,
                             period=spec.period)
