"""contacts.nc (or the raw sample dumps) + traj.nc -> constraints.nc and its scalars."""

import xarray as xr

from analysis import contacts, store
from analysis.engines import lammps
from scripting import run_from_wildcards, script_log, write_json_atomic, write_netcdf_atomic

with script_log(snakemake.log[0]):
    _, spec = run_from_wildcards(snakemake)
    inp = snakemake.input
    with xr.open_dataset(inp.traj) as traj:
        wall = traj["wall"].values.astype(bool)
        if "contacts" in inp.keys():
            with xr.open_dataset(inp.contacts) as samples:
                reduced = contacts.reduce_contacts(samples, wall, spec.mu,
                                                   spec.samples_per_cycle, snakemake.params.eps)
        else:
            blocks = store.iter_contact_samples(
                inp.samples, columns=lammps.CONTACT_COLUMNS,
                steps_per_cycle=spec.steps.per_cycle, samples_per_cycle=spec.samples_per_cycle,
                window=spec.window, n_atoms=lammps.atom_count(inp.data))
            steps = store.sample_steps(spec.steps.per_cycle, spec.samples_per_cycle, spec.window)
            time = [s / spec.steps.per_cycle for s in steps]
            reduced = contacts.reduce_contact_chunks(
                contacts.chunks_from_blocks(blocks), wall, spec.mu, spec.samples_per_cycle,
                time, eps=snakemake.params.eps)
        dataset = contacts.constraints_dataset(reduced, traj)
    write_netcdf_atomic(dataset, snakemake.output.dataset)
    write_json_atomic(snakemake.output.scalars, contacts.constraints_scalars(dataset))
