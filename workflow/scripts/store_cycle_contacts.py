"""Engine dumps -> cycle_contacts.nc (thin: analysis.store.netcdf does the work)."""

from shear_workflow.shear_job import chunk_sources, keep_one_copy, run_cycles
from shear_workflow.scripting import job_run, script_log, store_attrs, store_cycle_contacts

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    jobs = snakemake.input.jobs
    store_cycle_contacts(snakemake.output[0], chunk_sources(jobs, "cycle_contacts"), spec,
                         engine, run_cycles(jobs), snakemake.input.data,
                         dict(store_attrs(snakemake), contact_reading=engine.CONTACT_READING),
                         snakemake.params.run["cycle_forces"])
    if not snakemake.params.run["keep_cycle_dumps"]:
        keep_one_copy(snakemake.output[0], jobs, "cycle_contacts")
