"""traj.nc + cycle_contacts.nc -> dynamics.nc and its scalars."""

import xarray as xr

from analysis.dynamics import correlations
from shear_workflow.scripting import script_log
from analysis.store.atomic import write_json, write_netcdf
from analysis.store.identity import stamped

with script_log(snakemake.log[0], snakemake.input):
    with xr.open_dataset(snakemake.input.traj) as traj, \
            xr.open_dataset(snakemake.input.cycle_contacts) as cycle_contacts:
        dataset = correlations.dynamics_dataset(traj.load(), cycle_contacts.load(),
                                            snakemake.params.overlap_a)
        run = traj.attrs
    write_netcdf(stamped(dataset, run), snakemake.output.dataset)
    write_json(snakemake.output.scalars, correlations.dynamics_scalars(dataset))
