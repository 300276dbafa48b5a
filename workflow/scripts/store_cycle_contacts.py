"""Engine dumps -> cycle_contacts.nc (thin: analysis.store.run_files does the work)."""

from analysis.store.run_files import store_cycle_contacts
from shear_workflow.shear_job import chunk_sources, keep_one_copy, run_cycles
from shear_workflow.scripting import job_run, script_log, store_attrs

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    jobs = snakemake.input.jobs
    store_cycle_contacts(snakemake.output[0], chunk_sources(jobs, "cycle_contacts"), spec,
                         engine, run_cycles(jobs), snakemake.input.data,
                         dict(store_attrs(snakemake), contact_reading=engine.CONTACT_READING),
                         snakemake.params.run["cycle_forces"])
    if not snakemake.params.run["keep_cycle_dumps"]:
        keep_one_copy(snakemake.output[0], jobs, "cycle_contacts")
