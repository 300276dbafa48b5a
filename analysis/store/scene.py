"""One call to open a scene: every run's file of one kind, stacked on a ``run``
dimension indexed by (mu, seed), sorted by mu (as a number) then seed.

    import analysis
    dyn = analysis.open_scene("results/default")            # dynamics.nc of every run
    dyn.tmsd.sel(mu=0.1)                                    # its seeds' curves
    d2 = analysis.open_scene("results/default", "d2min", variables=["d2min_cycle"])

Each run's mu and seed come from its file's attributes (every file of the contract
carries them). Time is the coordinate ``cycle`` (in cycles) for every kind: traj.nc and
traj_quarter.nc, read as stored (lengths in cm, time in cycles: ``open_traj``), count
``frame`` with a ``time`` in cycles, which becomes ``cycle`` here (t + 0.25 for the
quarter frames), so that a run's frames align with the
dynamics' per-cycle series (``dyn.tmsd_cycle.sel(cycle=traj.cycle)``). Dimensions
that differ between runs (the contacts of each run, the frames of runs of different
lengths) are padded with NaN to the longest (outer join); a dimension without a
coordinate gets its position (0, 1, ...) as one, so that runs align position by
position. The files are read as they are stacked: name the
``variables`` you need of the large ones (traj.nc, contacts.nc).
"""

from pathlib import Path

import numpy as np
import xarray as xr

from analysis.store.netcdf import open_run_file

RUN_GLOB = "runs/mu*/seed*/{kind}.nc"  # the per-run layout of docs/outputs.md


def run_files(scene_dir, kind: str = "dynamics") -> list[Path]:
    """The scene's run files of ``kind``; FileNotFoundError naming the pattern if none."""
    files = sorted(Path(scene_dir).glob(RUN_GLOB.format(kind=kind)))
    if not files:
        raise FileNotFoundError(f"no {RUN_GLOB.format(kind=kind)} under {scene_dir}: give a "
                                "scene's folder (results/<scene>) whose runs have that file")
    return files


def _one_run(path: Path, variables) -> xr.Dataset:
    with open_run_file(path) as opened:
        ds = (opened[variables] if variables else opened).load()
    mu, seed = float(ds.attrs["mu"]), int(ds.attrs["seed"])
    ds = ds.drop_vars([c for c in ("mu", "seed", "frame_cycle") if c in ds.coords])
    if "frame" in ds.dims and "time" in ds.coords and ds["time"].dims == ("frame",):
        ds = ds.swap_dims(frame="time").rename(time="cycle").drop_vars("frame", errors="ignore")
    ds = ds.assign_coords({d: np.arange(n) for d, n in ds.sizes.items() if d not in ds.indexes})
    return ds.expand_dims(run=1).assign_coords(mu=("run", [mu]), seed=("run", [seed]))


def open_scene(scene_dir, kind: str = "dynamics", variables=None) -> xr.Dataset:
    """Every run's ``kind`` file of the scene in ``scene_dir``, stacked (module docstring)."""
    runs = [_one_run(path, variables) for path in run_files(scene_dir, kind)]
    runs.sort(key=lambda ds: (float(ds.mu[0]), int(ds.seed[0])))
    stacked = xr.concat(runs, dim="run", join="outer", combine_attrs="drop_conflicts",
                        data_vars="all", coords="different", compat="equals")
    return stacked.set_xindex(["mu", "seed"]) if hasattr(stacked, "set_xindex") else stacked
