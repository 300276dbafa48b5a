"""Engine dumps -> traj.nc (thin: analysis.store does the work)."""

from analysis import store
from analysis.engines import lammps
from scripting import run_from_wildcards, script_log, store_attrs

with script_log(snakemake.log[0]):
    _, spec = run_from_wildcards(snakemake)
    store.write_traj(snakemake.output[0], snakemake.input.initial, snakemake.input.strobe,
                     static_columns=lammps.STATIC_COLUMNS,
                     strobe_columns=lammps.STROBE_COLUMNS,
                     steps_per_cycle=spec.steps.per_cycle, transient=spec.transient_cycles,
                     cycles=spec.cycles, period=spec.period, attrs=store_attrs(snakemake))
