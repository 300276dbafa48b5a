"""traj.nc + cycle_contacts.nc -> dynamics.nc and its scalars."""

import xarray as xr

from analysis.dynamics import correlations, streaming
from shear_workflow.scripting import script_log
from analysis.store.atomic import write_json, write_netcdf
from analysis.store.identity import stamped

with script_log(snakemake.log[0], snakemake.input):
    params = snakemake.params
    dataset = streaming.dynamics_of_run(snakemake.input.traj, snakemake.input.cycle_contacts,
                                        params.overlap_a, lag_grid=params.lag_grid,
                                        memory_gb=params.memory_gb,
                                        workers=snakemake.threads - 1)
    with xr.open_dataset(snakemake.input.traj) as traj:   # lazily: its attributes
        run = dict(traj.attrs)
    write_netcdf(stamped(dataset, run), snakemake.output.dataset)
    write_json(snakemake.output.scalars, correlations.dynamics_scalars(dataset))
