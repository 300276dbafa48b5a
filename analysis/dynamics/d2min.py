"""Non-affine displacement D2min (Falk & Langer 1998) of disks in 2D.

For particle i with neighbours j (centre-to-centre distance <= cutoff in the reference
frame), d_ij = r_j - r_i in the reference frame (d0) and in the deformed frame (d1).
The best local affine map J minimises sum_j |d1_ij - J d0_ij|^2, which gives
J = X Y^-1 with X = sum_j d1 d0^T and Y = sum_j d0 d0^T (2 x 2), and

    D2min_i = sum_j |d1_ij - J d0_ij|^2    (cm^2: the *sum*, not the mean, over j)

Where the fit is undefined the result is NaN, never a crash or a silent 0:

- fewer than ``MIN_NEIGHBOURS`` = 3 neighbours: J has 4 parameters, so with 2
  neighbours it fits their 4 coordinates exactly and D2min would be 0 by
  construction; with 0 or 1 Y is singular. Rattlers and isolated particles land here.
- Y ill-conditioned, cond(Y) = lambda_max / lambda_min > ``MAX_CONDITION`` = 1e4: the
  neighbours lie on a line. For two unit bonds an angle theta apart cond = 4 / theta^2
  at small theta, so 1e4 means the neighbourhood spans less than ~1 degree, comparable
  to the relative contact overlap delta/d ~ 1e-2 of this pack (Hertz at P = 98100
  g s^-2, kn = 2e8): a line within the resolution of the packing geometry, along whose
  normal the map is fixed by noise. Real neighbourhoods within 2 d_s have cond ~ 1-3,
  so the threshold only flags chains and lines.

Every atom, wall particles included, serves as a neighbour and gets a value (a wall
particle's D2min describes its neighbourhood at the boundary; mask with ``wall``).
Cost: one cKDTree pair query and a handful of bincounts, O(n log n + pairs).
"""

import numpy as np
import xarray as xr
from scipy.spatial import cKDTree

from analysis.common.declarations import variables
from analysis.dynamics import outputs

CUTOFF = 2.0           # cm, 2.0 d_s centre to centre, in the reference frame
MIN_NEIGHBOURS = 3
MAX_CONDITION = 1e4
QUARTER_MATCH = 0.1    # cycle: a quarter frame is the one within this of t + 0.25


def d2min(reference: np.ndarray, current: np.ndarray, cutoff: float = CUTOFF,
          max_condition: float = MAX_CONDITION) -> np.ndarray:
    """D2min of every particle from ``reference`` (n, 2) to ``current`` (n, 2) positions
    (unwrapped, cm); neighbours within ``cutoff`` in the reference frame. Returns (n,)
    cm^2, NaN where the local fit is undefined (module docstring)."""
    reference = np.asarray(reference, dtype=np.float64)
    current = np.asarray(current, dtype=np.float64)
    n = len(reference)
    pairs = cKDTree(reference).query_pairs(cutoff, output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    d0 = reference[j] - reference[i]
    d1 = current[j] - current[i]

    def per_particle(w):
        return np.bincount(i, weights=w, minlength=n)

    yxx, yxy, yyy = (per_particle(d0[:, a] * d0[:, b]) for a, b in ((0, 0), (0, 1), (1, 1)))
    x = [[per_particle(d1[:, a] * d0[:, b]) for b in (0, 1)] for a in (0, 1)]
    det = yxx * yyy - yxy * yxy
    lam_max = 0.5 * (yxx + yyy) + np.sqrt(0.25 * (yxx - yyy) ** 2 + yxy ** 2)
    ok = ((np.bincount(i, minlength=n) >= MIN_NEIGHBOURS) & (det > 0)
          & (lam_max * lam_max <= max_condition * det))      # cond = lam_max^2 / det
    det = np.where(ok, det, np.nan)
    y_inv = [[yyy / det, -yxy / det], [-yxy / det, yxx / det]]
    jac = [[x[a][0] * y_inv[0][b] + x[a][1] * y_inv[1][b] for b in (0, 1)] for a in (0, 1)]
    residual = sum((d1[:, a] - jac[a][0][i] * d0[:, 0] - jac[a][1][i] * d0[:, 1]) ** 2
                   for a in (0, 1))
    return np.where(ok, per_particle(residual), np.nan)


def frame_at(traj: xr.Dataset, cycle: int) -> int:
    """The index of traj.nc's frame at the start of ``cycle`` (the D2min reference:
    the first window cycle), on every frame or a period grid alike; ValueError if the
    file has no frame there."""
    found = np.flatnonzero(np.asarray(traj["time"].values) == cycle)
    if not found.size:
        raise ValueError(f"traj.nc has no frame at cycle {cycle} (its frames run "
                         f"{float(traj['time'][0]):g} .. {float(traj['time'][-1]):g})")
    return int(found[0])


def d2min_dataset(traj: xr.Dataset, traj_quarter: xr.Dataset, reference_frame: int,
                  cutoff: float = CUTOFF) -> xr.Dataset:
    """The content of ``d2min.nc`` for one run.

    ``d2min_cycle`` [atom]: D2min from traj.nc frame ``reference_frame`` to the next
    frame, one cycle later. ``d2min_quarter`` [atom]: from the same frame to the
    traj_quarter.nc frame a quarter cycle later (maximal strain), the one whose time is
    within 0.1 cycle of time + 0.25; if there is none (the quarter frames cover only the
    measurement window) it is all NaN and the attribute ``d2min_quarter_missing`` says
    why. Positions are the unwrapped x, y (z = 0); units and long names as
    ``outputs.D2MIN_NC`` declares them. Raises ValueError if
    ``reference_frame`` has no next frame.
    """
    n_frames = traj.sizes["frame"]
    if not 0 <= reference_frame < n_frames - 1:
        raise ValueError(f"reference_frame {reference_frame} needs a next frame; traj "
                         f"has frames 0 .. {n_frames - 1}")
    coords = traj["coordinates"]
    reference = coords[reference_frame, :, :2].values
    t_ref = float(traj["time"].values[reference_frame])
    attrs = {"reference_frame": int(reference_frame), "reference_time": t_ref,
             "cutoff": cutoff}
    cycle = d2min(reference, coords[reference_frame + 1, :, :2].values, cutoff)
    q_times = np.asarray(traj_quarter["time"].values, dtype=np.float64)
    match = np.flatnonzero(np.abs(q_times - (t_ref + 0.25)) < QUARTER_MATCH)
    if match.size:
        quarter = d2min(reference, traj_quarter["coordinates"][match[0], :, :2].values, cutoff)
        attrs["quarter_time"] = float(q_times[match[0]])
    else:
        quarter = np.full(len(reference), np.nan)
        attrs["d2min_quarter_missing"] = (f"traj_quarter.nc has no frame at time "
                                          f"{t_ref + 0.25} (reference {t_ref} + 0.25)")
    values = {"d2min_cycle": cycle, "d2min_quarter": quarter}
    extra = dict.fromkeys(values, {"cutoff": cutoff})
    return xr.Dataset(variables(outputs.D2MIN_NC, values, extra), attrs=attrs)
