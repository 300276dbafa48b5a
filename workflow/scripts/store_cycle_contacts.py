"""Engine dumps -> cycle_contacts.nc (thin: analysis.store.netcdf does the work)."""

from analysis.store import netcdf
from shear_workflow.shear_job import chunk_inputs, run_cycles
from shear_workflow.scripting import job_run, script_log, store_attrs

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    contacts = chunk_inputs(snakemake.input.jobs, "cycle_contacts")
    netcdf.write_cycle_contacts(snakemake.output[0], contacts,
                               columns=engine.CONTACT_COLUMNS,
                               steps_per_cycle=spec.steps.per_cycle,
                               transient=spec.transient_cycles,
                               cycles=run_cycles(snakemake.input.jobs),
                               n_atoms=engine.atom_count(snakemake.input.data),
                               attrs=dict(store_attrs(snakemake),
                                          contact_reading=engine.CONTACT_READING))
