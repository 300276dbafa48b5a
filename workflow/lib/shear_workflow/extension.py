"""Assessing a self-extending run between chunks: its chunks so far stored as the
store stage would (in a scratch directory), the dynamics analysis run on them, and the
criteria of config extension.until judged (analysis.dynamics.aging.extension_verdict).
The analysis is the one the run's dynamics rule runs, so a run stops on the numbers
its summary will show."""

import tempfile
from pathlib import Path

import xarray as xr

from analysis.dynamics import aging, correlations
from analysis.dynamics.outputs import TAUS
from shear_workflow.scripting import store_cycle_contacts, store_traj

# The verdict needs the taus' censoring and the aging test, not their intervals: a few
# bootstrap replicates keep an assessment a few seconds on the default scene.
ASSESS_BOOT = 20


def assessor(spec, engine, *, initial, data, attrs: dict, overlap_a: float, until):
    """A StopRule's ``assess(job, k)``: the verdict on chunks 0..k-1 of ``job``'s run."""

    def assess(job, k: int) -> dict:
        files = [job.files(j) for j in range(k)]
        cycles = job.bounds[k - 1][1]
        with tempfile.TemporaryDirectory(dir=job.dir, prefix=".assess.") as tmp:
            traj_path, contacts_path = Path(tmp) / "traj.nc", Path(tmp) / "cycle_contacts.nc"
            store_traj(traj_path, initial, [job.dir / f["strobe"] for f in files], spec,
                       engine, cycles, attrs)
            store_cycle_contacts(contacts_path, [job.dir / f["cycle_contacts"] for f in files],
                                 spec, engine, cycles, data, attrs)
            with xr.open_dataset(traj_path) as traj, xr.open_dataset(contacts_path) as cc:
                dynamics = correlations.dynamics_dataset(traj.load(), cc.load(), overlap_a)
        scalars = correlations.dynamics_scalars(dynamics, n_boot=ASSESS_BOOT)
        verdict = aging.extension_verdict(scalars, until)
        verdict["scalars"] = {name: scalars[name] for name in
                              ("steady", *TAUS, *(f"{tau}_censored" for tau in TAUS))}
        return verdict

    return assess
