"""traj.nc + traj_quarter.nc -> d2min.nc."""

from analysis.dynamics.d2min import d2min_dataset, frame_at
from shear_workflow.scripting import script_log
from analysis.common.atomic import write_netcdf
from analysis.store.identity import stamped
from analysis.store.netcdf import open_traj

with script_log(snakemake.log[0], snakemake.input):
    with open_traj(snakemake.input.traj) as traj, \
            open_traj(snakemake.input.traj_quarter) as quarter:
        dataset = d2min_dataset(traj, quarter, frame_at(traj, snakemake.params.reference_cycle),
                                snakemake.params.cutoff)
        run = traj.attrs
    write_netcdf(stamped(dataset, run), snakemake.output[0])
