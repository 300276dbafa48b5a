"""The contact sample records -> contacts.nc (thin: analysis.store.netcdf does the work)."""

from analysis.common import data_file
from analysis.common.dumps import RECORD_COLUMNS
from analysis.store import netcdf
from shear_workflow.scripting import job_run, script_log, store_attrs

with script_log(snakemake.log[0], snakemake.input):
    spec, engine = job_run(snakemake)
    netcdf.write_contacts(snakemake.output[0], snakemake.input.samples,
                         columns=RECORD_COLUMNS, steps_per_cycle=spec.steps.per_cycle,
                         samples_per_cycle=spec.samples_per_cycle, window=spec.window,
                         gamma0=spec.strain_amplitude,
                         n_atoms=data_file.atom_count(snakemake.input.data),
                         attrs=dict(store_attrs(snakemake),
                                    contact_reading=engine.CONTACT_READING))
