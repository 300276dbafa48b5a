"""contacts.nc (or the contact sample records, streamed) -> constraints_reduced.nc.
Engine-neutral: the records are one format on every engine, the scene file another."""

import numpy as np
import xarray as xr

from analysis.common import data_file
from analysis.common.atom_types import WALL_TYPES
from analysis.common.atomic import write_netcdf
from analysis.common.dumps import RECORD_COLUMNS
from analysis.constraints import reduction
from analysis.store import netcdf
from shear_workflow.scripting import job_spec, script_log

with script_log(snakemake.log[0], snakemake.input):
    spec = job_spec(snakemake)
    inp, eps = snakemake.input, snakemake.params.eps
    wall = np.isin(data_file.atom_types(inp.data), WALL_TYPES)
    if "contacts" in inp.keys():
        with xr.open_dataset(inp.contacts) as samples:
            reduced = reduction.reduce_contacts(samples, wall, spec.mu, spec.samples_per_cycle,
                                               eps)
    else:
        blocks = netcdf.iter_contact_samples(
            inp.samples, columns=RECORD_COLUMNS, steps_per_cycle=spec.steps.per_cycle,
            samples_per_cycle=spec.samples_per_cycle, window=spec.window, n_atoms=wall.size)
        steps = netcdf.sample_steps(spec.steps.per_cycle, spec.samples_per_cycle, spec.window)
        reduced = reduction.reduce_contact_chunks(
            blocks, wall, spec.mu, spec.samples_per_cycle,
            np.asarray(steps) / spec.steps.per_cycle, eps=eps)
    write_netcdf(reduced, snakemake.output[0])
