"""traj.nc + cycle_contacts.nc -> dynamics.nc and its scalars."""

import xarray as xr

from analysis import dynamics
from scripting import script_log, write_json_atomic, write_netcdf_atomic

with script_log(snakemake.log[0], snakemake.input):
    with xr.open_dataset(snakemake.input.traj) as traj, \
            xr.open_dataset(snakemake.input.cycle_contacts) as cycle_contacts:
        dataset = dynamics.dynamics_dataset(traj.load(), cycle_contacts.load(),
                                            snakemake.params.overlap_a)
    write_netcdf_atomic(dataset, snakemake.output.dataset)
    write_json_atomic(snakemake.output.scalars, dynamics.dynamics_scalars(dataset))
