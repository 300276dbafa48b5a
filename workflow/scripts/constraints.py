"""constraints_reduced.nc + traj.nc -> constraints.nc and its scalars."""

import xarray as xr

from analysis.constraints import reduction
from shear_workflow.scripting import script_log
from analysis.common.atomic import write_json, write_netcdf
from analysis.store.identity import stamped
from analysis.store.netcdf import open_traj

with script_log(snakemake.log[0], snakemake.input):
    with xr.open_dataset(snakemake.input.reduced) as reduced, \
            open_traj(snakemake.input.traj) as traj:
        dataset = reduction.constraints_dataset(reduced.load(), traj)
        run = traj.attrs
    write_netcdf(stamped(dataset, run), snakemake.output.dataset)
    write_json(snakemake.output.scalars, reduction.constraints_scalars(dataset))
