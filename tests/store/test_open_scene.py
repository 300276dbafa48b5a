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


def test_frames_align_on_the_cycle_that_every_kind_names_the_same(tmp_path):
    # traj.nc counts frames with a time in cycles; two runs whose kept frames start at
    # other cycles align on the cycle, not the frame's position, and so do the dynamics'
    # per-cycle series
    for seed, first in ((1, 2), (2, 4)):
        folder = tmp_path / "runs" / "mu0.1" / f"seed{seed}"
        folder.mkdir(parents=True)
        cycles = np.arange(first, 8.0)
        xr.Dataset({"rotation": (("frame", "atom"), np.outer(cycles, [1.0, 2.0]))},
                   coords={"time": ("frame", cycles)},
                   attrs={"mu": 0.1, "seed": seed}).to_netcdf(folder / "traj.nc")
        xr.Dataset({"tmsd_cycle": ("cycle", cycles * 10)}, coords={"cycle": cycles},
                   attrs={"mu": 0.1, "seed": seed}).to_netcdf(folder / "dynamics.nc")
    traj = analysis.open_scene(tmp_path, "traj")
    assert traj.rotation.dims == ("run", "cycle", "atom") and "frame" not in traj.coords
    np.testing.assert_array_equal(traj.cycle, np.arange(2.0, 8.0))
    late = traj.rotation.sel(seed=2).values[0, :, 0]
    np.testing.assert_array_equal(late, [np.nan, np.nan, 4, 5, 6, 7])  # padded before 4
    dyn = analysis.open_scene(tmp_path, "dynamics")
    np.testing.assert_array_equal(dyn.tmsd_cycle.sel(cycle=traj.cycle, seed=1).values[0],
                                  10 * traj.rotation.sel(seed=1).values[0, :, 0])
