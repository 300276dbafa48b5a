"""D2min on deformations whose answer is known: affine (0), one displaced particle
in a square lattice (by hand), and neighbourhoods where the fit is undefined."""

import numpy as np
import pytest
import xarray as xr

from analysis.common.declarations import differences
from analysis.dynamics import outputs
from analysis.dynamics.d2min import CUTOFF, d2min, d2min_dataset


def _lattice(n=7, spacing=1.0):
    g = np.arange(n) * spacing
    return np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)


def test_affine_deformation_gives_zero():
    ref = _lattice(10) + np.random.default_rng(0).uniform(-0.2, 0.2, (100, 2))
    jac = np.array([[1.03, 0.05], [-0.02, 0.97]])
    cur = ref @ jac.T + [3.0, -1.5]
    got = d2min(ref, cur)
    assert not np.isnan(got).any()
    # residuals are differences of O(1) numbers: round-off ~1e-15 per bond squared
    assert np.max(got) < 1e-12


def test_one_displaced_particle_in_a_square_lattice_by_hand():
    # 7 x 7 lattice, spacing 1, cutoff 1.5: the 8 nearest (4 at 1, 4 at sqrt 2).
    # The centre particle 0 moves by u = (delta, 0).
    # * Particle 0: every bond d1 = d0 - u. X = sum (d0 - u) d0^T = Y - u sum(d0)^T = Y
    #   (the shell is symmetric, sum d0 = 0), so J = 1 and each bond leaves residual -u:
    #   D2min = 8 delta^2.
    # * Its right-hand neighbour R (shell also complete): only the bond to 0,
    #   d0 = e = (-1, 0), changes, by +u. Y = sum d0 d0^T = diag(2, 2) (axial) + diag(4, 4)
    #   (diagonal) = 6 I, X = Y + u e^T, J = 1 + u e^T / 6. Residual of bond j:
    #   u (delta_j0 - (e . d0_j) / 6), with e . d0_j = 1 for 0 and the two (-1, +-1),
    #   -1 for (1, 0) and (1, +-1), 0 for (0, +-1). Sum of squares:
    #   (5/6)^2 + 5 (1/6)^2 = 30/36, so D2min = (5/6) delta^2.
    # * A particle whose shell does not contain 0 does not move relative to any
    #   neighbour: 0.
    ref = _lattice(7)
    centre = 3 * 7 + 3
    right = 4 * 7 + 3                     # index i * 7 + j at (i, j); +x is the first axis
    delta = 0.1
    cur = ref.copy()
    cur[centre] += [delta, 0.0]
    got = d2min(ref, cur, cutoff=1.5)
    assert got[centre] == pytest.approx(8 * delta ** 2, rel=1e-12)
    assert got[right] == pytest.approx(5 / 6 * delta ** 2, rel=1e-12)
    far = 0 * 7 + 6
    assert got[far] == pytest.approx(0.0, abs=1e-14)


def test_too_few_neighbours_or_a_line_gives_nan():
    # Default cutoff 2.0. 0: isolated (rattler-like); 1-2-3: a bent triple, each with
    # 2 neighbours (2 neighbours fit J exactly, D2min would be 0 by construction);
    # 4..8: a straight chain, the middle one with 4 neighbours on a line (Y singular),
    # the others with 2 or 3 on a line; 9..12: a rhombus, 3 neighbours each, defined.
    pts = np.array([[50.0, 50.0],
                    [0.0, 0.0], [1.0, 0.0], [1.0, 1.0],
                    [10.0, 0.0], [11.0, 0.0], [12.0, 0.0], [13.0, 0.0], [14.0, 0.0],
                    [20.0, 0.0], [21.0, 0.0], [20.5, 0.8], [20.5, -0.8]])
    cur = pts + np.random.default_rng(1).normal(0, 0.05, pts.shape)
    got = d2min(pts, cur)
    assert np.isnan(got[:9]).all()
    assert np.isfinite(got[9:]).all() and (got[9:] > 0).all()


def test_nearly_collinear_neighbourhood_is_rejected_by_the_condition_number():
    # centre with neighbours at (+-1, 0) and (0, h): Y = diag(2, h^2), cond = 2 / h^2.
    def centre_value(h):
        pts = np.array([[0.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [0.0, h]])
        return d2min(pts, pts + [[0.01, 0], [0, 0], [0, 0], [0, 0]], cutoff=1.5)[0]
    assert np.isfinite(centre_value(0.1))     # cond 200
    assert np.isnan(centre_value(0.01))       # cond 2e4 > 1e4


def _traj(frames, times):
    frames = np.asarray(frames)
    n = frames.shape[1]
    coords = np.concatenate([frames, np.zeros(frames.shape[:2] + (1,))], axis=2)
    return xr.Dataset({"coordinates": (("frame", "atom", "spatial"), coords),
                       "wall": ("atom", np.zeros(n, np.int8))},
                      coords={"time": ("frame", np.asarray(times, float))})


def test_d2min_dataset_cycle_and_quarter():
    ref = _lattice(6) + np.random.default_rng(2).uniform(-0.1, 0.1, (36, 2))
    shear = ref @ np.array([[1.0, 0.05], [0.0, 1.0]]).T
    moved = ref.copy()
    moved[14] += [0.2, 0.1]
    traj = _traj([ref, ref, moved], [10, 11, 12])
    quarter = _traj([shear, shear], [11.25, 12.25])
    ds = d2min_dataset(traj, quarter, reference_frame=1)
    assert ds.attrs["reference_frame"] == 1 and ds.attrs["quarter_time"] == 11.25
    np.testing.assert_allclose(ds["d2min_cycle"].values, d2min(ref, moved))
    assert np.nanmax(ds["d2min_quarter"].values) < 1e-12          # affine shear
    assert differences(ds, outputs.D2MIN_NC) == []
    assert ds["d2min_cycle"].attrs["units"] == "centimeter^2"
    assert ds["d2min_quarter"].attrs["cutoff"] == CUTOFF


def test_d2min_dataset_without_quarter_frame_is_nan_with_a_reason():
    ref = _lattice(4)
    traj = _traj([ref, ref + 0.01], [3, 4])
    quarter = _traj([ref], [20.25])
    ds = d2min_dataset(traj, quarter, reference_frame=0)
    assert np.isnan(ds["d2min_quarter"].values).all()
    assert "3.25" in ds.attrs["d2min_quarter_missing"]
    with pytest.raises(ValueError, match="next frame"):
        d2min_dataset(traj, quarter, reference_frame=1)
