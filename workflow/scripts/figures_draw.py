"""summary.csv and the runs' netCDF files -> one of the paper's figures (PNG, PDF).

Every run file is opened lazily; the map figures open only the files of the runs
they show and read only one frame and its contacts (``figures.map_snapshot``)."""

import contextlib
from pathlib import Path

import pandas as pd
import xarray as xr

from analysis.report import figures
from scripting import script_log

SNAPSHOT_FILES = ("traj", "constraints", "d2min", "cycle_contacts", "traj_quarter",
                  "contacts")  # map_snapshot's arguments, in order


def by_mu(files, paths, mus):
    """{mu: [Dataset of each run]} for the runs' ``paths`` (aligned with ``mus``)."""
    out = {}
    for path, mu in zip(paths, mus):
        out.setdefault(float(mu), []).append(files.enter_context(xr.open_dataset(path)))
    return out


def snapshots(files, inp, mus, chosen):
    """{mu: map_snapshot} of the first run of each chosen mu."""
    first = {}
    for k, mu in enumerate(mus):
        first.setdefault(float(mu), k)

    def opened(name, k):
        if name not in inp.keys():
            return None
        return files.enter_context(xr.open_dataset(getattr(inp, name)[k]))
    return {mu: figures.map_snapshot(*(opened(name, first[mu]) for name in SNAPSHOT_FILES))
            for mu in chosen if mu in first}


with script_log(snakemake.log[0], snakemake.input) as log, contextlib.ExitStack() as files:
    inp, name, mus = snakemake.input, snakemake.params.figure, snakemake.params.mus
    summary = pd.read_csv(inp.summary) if "summary" in inp.keys() else None
    if name == "fig4":
        chosen = [m for m in [figures.fig4_map_mu(mus)] if m is not None]
        snaps = snapshots(files, inp, mus, chosen)
        fig = figures.fig4(summary, snaps[chosen[0]] if snaps else None)
    elif name in ("fig3", "ed_force_network"):
        chosen = figures.map_mus(summary, mus)
        fig = getattr(figures, name)(snapshots(files, inp, mus, chosen))
    elif name in ("fig1", "ed_structure"):
        fig = getattr(figures, name)(summary)
    elif name == "fig2":
        fig = figures.fig2(summary, by_mu(files, inp.constraints, mus))
    elif name == "ed_forces":
        fig = figures.ed_forces(by_mu(files, inp.constraints, mus))
    else:
        fig = getattr(figures, name)(by_mu(files, inp.dynamics, mus))
    written = figures.save(fig, Path(snakemake.output.png).with_suffix(""))
    log.info("%s written: %s", name, ", ".join(map(str, written)))
