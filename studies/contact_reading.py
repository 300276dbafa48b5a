"""Question: How much did the end-of-step contact reading misread the states, against the
    force-time reading that replaced it?
Command:  .venv/bin/python studies/contact_reading.py --configfile config.yaml
Answer:   49-52 % of the sliding samples read as locked at every mu > 0 on the default
    scene, C^pp 3.09 instead of about 2 at mu = 1e-3 (docs/contact-reading/default-
    scene.txt, docs/default-scene.md).

The force-time contact reading against the end-of-step one it replaced, on the same
trajectory: per run of a finished scene, the misread fraction and every constraint
scalar both ways.

Run:  .venv/bin/python studies/contact_reading.py [--configfile config.yaml]

For each run of the scene (its results must exist), the measurement window is sheared
again from the chunk restart at or before its start (the window's cycles after its
first are compared: the first sample falls on the replay's setup step), with the run's own rendered
input plus an end-of-step `dump local` of the same contacts
(lammps.end_of_step_reading): an output only, so the trajectory is the run's own, bit
for bit, and both readings see the same steps. Printed per mu: the fraction of
samples each reading calls sliding, the misread fraction (force-time sliding samples
that the end-of-step reading calls locked, over all force-time sliding samples), and
C-bar, C^pp, the etas and the cluster fractions by each reading, through the same
reduction the workflow uses (analysis.constraints.reduction). LAMMPS scenes only: the LIGGGHTS
reading is measured by studies/compare_engines.py.
"""

import argparse
import dataclasses
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow/lib"))

from shear_workflow import configuration  # noqa: E402
from analysis.common import contact_states as states  # noqa: E402
from analysis.common import data_file  # noqa: E402
from analysis.common.dumps import RECORD_COLUMNS  # noqa: E402
from analysis.constraints import reduction  # noqa: E402
from analysis.store import netcdf  # noqa: E402
from analysis.simulate.engines import lammps, shared  # noqa: E402
from analysis.simulate.protocol import StepRange, chunk_bounds  # noqa: E402
from analysis.common.atom_types import WALL_TYPES  # noqa: E402
from analysis.simulate.scene import box_width  # noqa: E402
from analysis.store.netcdf import open_traj
from shear_workflow import layout  # noqa: E402

TEMPLATES = ROOT / "templates/lammps"
SCALARS = ("cbar", "cpp", "eta_break", "eta_slide", "eta_lock", "cluster_fraction_le1",
           "cluster_fraction_mid", "cluster_fraction_gt199")


def window_chunk(spec):
    """(chunk index, spec ending at the window's end) of the chunk holding the
    window's start, whose restart (or the preparation's) begins the replay."""
    w0, w1 = spec.window
    starts = [c0 for c0, _ in chunk_bounds(spec.cycles, spec.chunk_cycles)]
    k = max(i for i, c0 in enumerate(starts) if c0 <= w0)
    return k, dataclasses.replace(spec, cycles=w1)


def replay(run: dict, spec, work: Path):
    """Shear the window of ``run`` (its layout fields) again in ``work``; (force-time
    record file, end-of-step dump)."""
    k, short = window_chunk(spec)
    previous = ROOT / layout.previous_restart(k, **run)
    geometry = ROOT / layout.engine_file("geometry.json", **run)
    for path in (previous, geometry):
        shutil.copy(path, work / path.name)
    geometry = json.loads(geometry.read_text())
    files = {key: f"replay.{key}" for key in lammps.CHUNK_OUTPUTS}
    files.update(previous_restart=previous.name, sampler="replay.sampler.py")
    p = lammps.chunk_params(short, box_width(spec.n_mobile), k, geometry, files)
    # Both readings from the second window cycle on (see ``reading``).
    p.samples = StepRange((spec.window[0] + 1) * spec.steps.per_cycle, p.samples.last)
    extra = lammps.end_of_step_reading(spec.steps.per_sample, p.samples.first, "eos.dump")
    text = lammps.render(TEMPLATES, "chunk.in.j2", p).replace("# ---- Run", extra + "# ---- Run")
    (work / "replay.in").write_text(text)
    (work / files["sampler"]).write_text(
        lammps.render(TEMPLATES, "contact_sampler.py.j2", lammps.sampler_params(p)))
    lammps.run("replay.in", "replay.log", cwd=work)
    shared.merge_rank_records(work / files["samples"], 1)
    return work / files["samples"], work / "eos.dump"


def reading(samples: Path, columns, spec, wall, traj):
    """The constraint scalars and per-record states of one reading of the window's
    cycles after its first: the sample at the window's first step is the replayed
    chunk's setup step, which neither reading has."""
    spec = dataclasses.replace(spec, transient_cycles=spec.transient_cycles + 1,
                               window_cycles=spec.window_cycles - 1)
    kw = dict(steps_per_cycle=spec.steps.per_cycle, samples_per_cycle=spec.samples_per_cycle,
              window=spec.window, n_atoms=wall.size)
    steps = netcdf.sample_steps(spec.steps.per_cycle, spec.samples_per_cycle, spec.window)
    blocks = list(netcdf.iter_contact_samples([samples], columns=columns, **kw))
    reduced = reduction.reduce_contact_chunks(
        blocks, wall, spec.mu, spec.samples_per_cycle, np.asarray(steps) / spec.steps.per_cycle)
    scalars = reduction.constraints_scalars(reduction.constraints_dataset(reduced, traj))
    fn = np.concatenate([b.fn for b in blocks])
    ft = np.concatenate([b.ft for b in blocks])
    pairs = np.concatenate([np.stack([b.frame, b.i, b.j], 1) for b in blocks])
    order = np.lexsort(pairs.T[::-1])  # by sample, then pair: the two files' orders differ
    return scalars, states.contact_states(fn, ft, spec.mu)[order], pairs[order]


def measure(cfg, run) -> dict:
    spec = configuration.run_spec(cfg, run)
    where = dict(scene=cfg["scene"], mu=run.mu_label, seed=run.seed)
    wall = np.isin(data_file.atom_types(ROOT / layout.engine_file("scene.data", **where)),
                   WALL_TYPES)
    with tempfile.TemporaryDirectory() as tmp, \
            open_traj(ROOT / layout.run_file("traj.nc", **where)) as traj:
        forces, eos = replay(where, spec, Path(tmp))
        traj = traj.load()
        exact, s_exact, p_exact = reading(forces, RECORD_COLUMNS, spec, wall, traj)
        old, s_old, p_old = reading(eos, lammps.END_OF_STEP_COLUMNS, spec, wall, traj)
    if not np.array_equal(p_exact, p_old):
        raise RuntimeError(f"mu = {run.mu_label}: the two readings list different pairs")
    sliding = s_exact == 1
    row = {"mu": spec.mu, "samples": s_exact.size,
           "sliding_force_time": sliding.mean(), "sliding_end_of_step": (s_old == 1).mean(),
           "misread": (s_old[sliding] == 2).mean() if sliding.any() else np.nan}
    for name in SCALARS:
        row[f"{name}_end_of_step"], row[f"{name}_force_time"] = old[name], exact[name]
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configfile", default=str(ROOT / "config.yaml"))
    args = parser.parse_args()
    cfg, _ = configuration.load(args.configfile)
    if cfg["engine"] != "lammps":
        parser.error("a LAMMPS scene is needed (the replay renders the LAMMPS templates)")
    rows = [measure(cfg, run) for run in configuration.expand_runs(cfg)]
    table = pd.DataFrame(rows).set_index("mu")
    with pd.option_context("display.width", 200, "display.max_columns", 40,
                           "display.float_format", "{:.4g}".format):
        print(table[["samples", "sliding_end_of_step", "sliding_force_time", "misread"]])
        for name in SCALARS:
            print(table[[f"{name}_end_of_step", f"{name}_force_time"]].T)


if __name__ == "__main__":
    main()
