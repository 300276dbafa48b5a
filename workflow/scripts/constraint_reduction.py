"""contacts.nc (or the raw sample dumps, streamed) -> constraints_reduced.nc."""

import numpy as np
import xarray as xr

from analysis import contacts, store
from analysis.engines import adapter
from analysis.scene import WALL_TYPES
from scripting import run_from_wildcards, script_log, write_netcdf_atomic

with script_log(snakemake.log[0], snakemake.input):
    cfg, spec = run_from_wildcards(snakemake)
    engine = adapter(cfg["engine"])
    inp, eps = snakemake.input, snakemake.params.eps
    wall = np.isin(engine.atom_types(inp.data), WALL_TYPES)
    if "contacts" in inp.keys():
        with xr.open_dataset(inp.contacts) as samples:
            reduced = contacts.reduce_contacts(samples, wall, spec.mu, spec.samples_per_cycle,
                                               eps)
    else:
        blocks = store.iter_contact_samples(
            inp.samples, columns=engine.CONTACT_COLUMNS, steps_per_cycle=spec.steps.per_cycle,
            samples_per_cycle=spec.samples_per_cycle, window=spec.window, n_atoms=wall.size)
        steps = store.sample_steps(spec.steps.per_cycle, spec.samples_per_cycle, spec.window)
        reduced = contacts.reduce_contact_chunks(
            contacts.chunks_from_blocks(blocks), wall, spec.mu, spec.samples_per_cycle,
            np.asarray(steps) / spec.steps.per_cycle, eps=eps)
    write_netcdf_atomic(reduced, snakemake.output[0])
