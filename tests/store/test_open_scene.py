"""analysis.open_scene on hand-built run files: stacked on (mu, seed), sorted by mu as
a number, runs of different lengths padded, the missing kind named."""

import numpy as np
import pytest
import xarray as xr

import analysis


def write_run(scene, mu_label, seed, frames):
    folder = scene / "runs" / f"mu{mu_label}" / f"seed{seed}"
    folder.mkdir(parents=True)
    ds = xr.Dataset({"tmsd": ("t", np.arange(frames) * float(mu_label) + seed),
                     "n_contacts": ("contact", np.ones(frames + 1))},
                    coords={"t": np.arange(frames)},
                    attrs={"mu": float(mu_label), "seed": seed, "scene": "hand"})
    ds.assign_coords(mu=float(mu_label), seed=seed).to_netcdf(folder / "dynamics.nc")


def test_runs_stack_sorted_by_mu_as_a_number_and_pad_to_the_longest(tmp_path):
    for mu, seed, frames in (("1.0", 1, 4), ("0", 2, 3), ("0.1", 1, 3), ("1e-08", 1, 3),
                             ("0", 1, 3)):
        write_run(tmp_path, mu, seed, frames)
    ds = analysis.open_scene(tmp_path)
    # by the folders' names 1e-08 would come after 0.1
    assert list(zip(ds.mu.values, ds.seed.values)) == [
        (0.0, 1), (0.0, 2), (1e-8, 1), (0.1, 1), (1.0, 1)]
    assert ds.sizes["t"] == 4 and np.isnan(ds.tmsd.values[0, 3])  # padded
    np.testing.assert_array_equal(ds.tmsd.sel(mu=1.0).values[0], [1, 2, 3, 4])
    assert ds.sizes["contact"] == 5  # a dimension without coordinates, by position
    assert ds.attrs["scene"] == "hand"


def test_a_kind_no_run_has_is_named(tmp_path):
    write_run(tmp_path, "0", 1, 3)
    with pytest.raises(FileNotFoundError, match=r"no runs/mu\*/seed\*/d2min.nc under"):
        analysis.open_scene(tmp_path, "d2min")
