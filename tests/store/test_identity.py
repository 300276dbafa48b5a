"""A run's analysis files carry its identity: they merge on atom with traj.nc and
stack across runs with their mu and seed."""

import numpy as np
import xarray as xr

from analysis.common.atomic import write_netcdf
from analysis.store.identity import PROVENANCE, read_identity, stamped

TRAJ_ATTRS = dict(scene="tiny", mu=0.1, seed=2, engine="lammps", engine_version="v",
                  physics='{"mu": 0.1, "seed": 2}', identity_digest="0123456789abcdef",
                  config_sha256="ab" * 32, git_commit="abc123", Conventions="AMBER")


def test_stamped_adds_identity_without_changing_the_input():
    ds = xr.Dataset({"d2min": (("atom",), np.ones(5))}, attrs={"cutoff": 2.0})
    out = stamped(ds, TRAJ_ATTRS)
    assert "mu" not in ds.coords and "atom" not in ds.coords  # the input is untouched
    assert float(out.mu) == 0.1 and int(out.seed) == 2 and out.mu.attrs["units"] == "1"
    np.testing.assert_array_equal(out.atom.values, np.arange(5))
    assert out.attrs["Conventions"] == "CF-1.8" and out.attrs["cutoff"] == 2.0
    assert {k: out.attrs[k] for k in PROVENANCE} == {k: TRAJ_ATTRS[k] for k in PROVENANCE}


def test_a_file_s_identity_is_read_from_its_header(tmp_path):
    path = tmp_path / "dynamics.nc"
    write_netcdf(stamped(xr.Dataset({"tmsd": (("t",), np.arange(3.0))}), TRAJ_ATTRS), path)
    assert read_identity(path) == {k: TRAJ_ATTRS[k] for k in PROVENANCE}
    older = tmp_path / "older.nc"  # stored before physics and identity_digest were kept
    xr.Dataset(attrs=dict(mu=0.5, seed=1)).to_netcdf(older)
    assert read_identity(older) == dict(mu=0.5, seed=1)


def test_an_existing_atom_coordinate_is_kept():
    ds = xr.Dataset({"cbar_i": (("atom",), np.ones(3))}, coords={"atom": [0, 1, 2]})
    np.testing.assert_array_equal(stamped(ds, TRAJ_ATTRS).atom.values, [0, 1, 2])


def test_per_atom_files_merge_and_runs_stack(tmp_path):
    # traj.nc has every atom (walls too), constraints.nc the mobile ones only
    traj = xr.Dataset({"radius": (("atom",), np.full(5, 0.5))}, coords={"atom": np.arange(5)})
    mobile = stamped(xr.Dataset({"cbar_i": (("atom",), [1.0, 2.0, 3.0])}), TRAJ_ATTRS)
    merged = xr.merge([traj, mobile], join="outer", compat="no_conflicts")
    assert merged.sizes["atom"] == 5 and np.isnan(merged.cbar_i.values[3:]).all()
    paths = []
    for seed in (1, 2):
        run = stamped(xr.Dataset({"tmsd": (("t",), np.arange(4.0) * seed)},
                                 coords={"t": np.arange(4)}), dict(TRAJ_ATTRS, seed=seed))
        paths.append(tmp_path / f"dynamics{seed}.nc")
        write_netcdf(run, paths[-1])
    # what xr.open_mfdataset(paths, combine="nested", concat_dim="run") does, without
    # the dask it needs
    runs = xr.combine_nested([xr.load_dataset(p) for p in paths], concat_dim="run")
    assert list(runs.seed.values) == [1, 2] and runs.tmsd.dims == ("run", "t")
    assert float(runs.mu) == 0.1  # the same in both: combine_nested keeps it scalar
