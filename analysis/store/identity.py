"""What makes a run's analysis files combine with each other and across runs: the
run's identity and provenance on every file, as CF asks.

``stamped(dataset, traj_attrs)`` gives a dataset about to be written (dynamics.nc,
constraints.nc, d2min.nc) the provenance attributes of its run's traj.nc, ``mu`` and
``seed`` as scalar coordinates (so that ``xr.open_mfdataset(files,
combine="nested", concat_dim="run")`` stacks runs with their mu and seed), an
``atom`` coordinate where it has that dimension (the 0-based atom index, as in
traj.nc, so that per-atom files merge on it), and ``Conventions``. traj.nc keeps
the AMBER convention's own ``Conventions`` (its readers test it).
"""

import netCDF4
import numpy as np
import xarray as xr

from analysis.store.netcdf import ATOM_INDEX_DOC, CF_CONVENTIONS

# traj.nc's global attributes every analysis file repeats.
PROVENANCE = ("scene", "mu", "seed", "engine", "physics", "identity_digest",
              "engine_version", "config_sha256", "git_commit")
RUN_COORDS = {"mu": "friction coefficient", "seed": "the run's seed"}


def read_identity(path) -> dict:
    """The identity and provenance attributes (PROVENANCE) a run's netCDF file carries,
    read from its header alone: who the run is, for a stage that reads its files."""
    with netCDF4.Dataset(path) as ds:
        return {name: ds.getncattr(name) for name in PROVENANCE if name in ds.ncattrs()}


def stamped(dataset: xr.Dataset, traj_attrs) -> xr.Dataset:
    """``dataset`` with its run's identity (module docstring); the input is unchanged."""
    out = dataset.assign_coords({name: traj_attrs[name] for name in RUN_COORDS})
    for name, long_name in RUN_COORDS.items():
        out[name].attrs = {"units": "1", "long_name": long_name}
    if "atom" in out.dims:
        if "atom" not in out.coords:
            out = out.assign_coords(atom=np.arange(out.sizes["atom"], dtype=np.int32))
        out["atom"].attrs = {"units": "1", "long_name": ATOM_INDEX_DOC}
    out.attrs = {**dataset.attrs, **{k: traj_attrs[k] for k in PROVENANCE if k in traj_attrs},
                 "Conventions": CF_CONVENTIONS}
    return out
