"""traj.nc + cycle_contacts.nc -> dynamics.nc and its scalars. A long (banded) pass
saves its state beside dynamics.nc, so that a job killed at the scheduler's limit
goes on where it was when run again; the checkpoint goes once the outputs are kept."""

from pathlib import Path

import xarray as xr

from analysis.dynamics import aging, scalars, streaming
from shear_workflow.scripting import script_log
from analysis.common.atomic import write_json, write_netcdf
from analysis.store.identity import stamped

with script_log(snakemake.log[0], snakemake.input):
    params = snakemake.params
    checkpoint = Path(snakemake.output.dataset).with_name(".dynamics.resume.pickle")
    dataset = streaming.dynamics_of_run(snakemake.input.traj, snakemake.input.cycle_contacts,
                                        params.overlap_a, lag_grid=params.lag_grid,
                                        memory_gb=params.memory_gb,
                                        workers=snakemake.threads - 1, checkpoint=checkpoint)
    with xr.open_dataset(snakemake.input.traj) as traj:   # lazily: its attributes
        run = dict(traj.attrs)
    dataset = aging.with_age_series(dataset, params.age_block)
    write_netcdf(stamped(dataset, run), snakemake.output.dataset)
    write_json(snakemake.output.scalars, scalars.dynamics_scalars(
        dataset, decades=params.slope_decades, cage=params.cage_size ** 2))
    checkpoint.unlink(missing_ok=True)
