"""constraints_reduced.nc + traj.nc -> constraints.nc and its scalars."""

import xarray as xr

from analysis import contacts
from scripting import script_log, write_json_atomic, write_netcdf_atomic

with script_log(snakemake.log[0], snakemake.input):
    with xr.open_dataset(snakemake.input.reduced) as reduced, \
            xr.open_dataset(snakemake.input.traj) as traj:
        dataset = contacts.constraints_dataset(reduced.load(), traj)
    write_netcdf_atomic(dataset, snakemake.output.dataset)
    write_json_atomic(snakemake.output.scalars, contacts.constraints_scalars(dataset))
