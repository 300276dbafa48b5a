"""Engine dumps -> traj.nc (thin: analysis.store.netcdf does the work)."""

from analysis.store import netcdf
from analysis.simulate.engines import adapter
from scripting import run_from_wildcards, script_log, store_attrs

with script_log(snakemake.log[0], snakemake.input):
    cfg, spec = run_from_wildcards(snakemake)
    engine = adapter(cfg["engine"])
    netcdf.write_traj(snakemake.output[0], snakemake.input.initial, snakemake.input.strobe,
                     static_columns=engine.STATIC_COLUMNS,
                     strobe_columns=engine.STROBE_COLUMNS,
                     steps_per_cycle=spec.steps.per_cycle, transient=spec.transient_cycles,
                     cycles=spec.cycles, period=spec.period, attrs=store_attrs(snakemake))
