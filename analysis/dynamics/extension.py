"""Assessing a self-extending run between chunks: its chunks so far stored as the
store stage would (in a scratch directory), the dynamics analysis run on them, and the
criteria of config extension.until judged (analysis.dynamics.aging.extension_verdict).
The analysis is the one the run's dynamics rule runs, so a run stops on the numbers
its summary will show."""

import tempfile
from pathlib import Path

from analysis.dynamics import aging, scalars, streaming
from analysis.dynamics.outputs import TAUS
from analysis.store.run_files import store_cycle_contacts, store_traj

# The verdict needs the taus' censoring and the aging test, not their intervals: a few
# bootstrap replicates keep an assessment a few seconds on the default scene.
ASSESS_BOOT = 20


def assessor(spec, engine, *, initial, data, attrs: dict, overlap_a: float, until,
             lag_grid: str = "auto", memory_gb: float = 4.0, traj_period: int = 1):
    """A StopRule's ``assess(job, k)``: the verdict on chunks 0..k-1 of ``job``'s run.
    Its scratch traj.nc holds every frame; with ``traj_period`` (config
    sampling.traj_period) above 1 the analysis takes the banded lag grid, as that of
    the run's own store on the grid does, so that it gives the run's numbers."""

    def assess(job, k: int) -> dict:
        cycles = job.bounds[k - 1][1]
        with tempfile.TemporaryDirectory(dir=job.dir, prefix=".assess.") as tmp:
            traj_path, contacts_path = Path(tmp) / "traj.nc", Path(tmp) / "cycle_contacts.nc"
            store_traj(traj_path, initial, job.sources(k, "strobe"), spec, engine, cycles,
                       attrs)
            store_cycle_contacts(contacts_path, job.sources(k, "cycle_contacts"), spec,
                                 engine, cycles, data, attrs)
            dynamics = streaming.dynamics_of_run(traj_path, contacts_path, overlap_a,
                                                 lag_grid="banded" if traj_period > 1
                                                 else lag_grid, memory_gb=memory_gb)
        found = scalars.dynamics_scalars(dynamics, n_boot=ASSESS_BOOT)
        verdict = aging.extension_verdict(found, until)
        verdict["scalars"] = {name: found[name] for name in
                              ("steady", *TAUS, *(f"{tau}_censored" for tau in TAUS))}
        return verdict

    return assess
