"""An independent check of the glass-zone test: plain displacements from single origins.

The zone test (``tables.caged``) reads the aged pack's TMSD curve (averaged over every
origin of the second half of the kept cycles on the lag grid of
``analysis.dynamics``) through a slope fitted over its last decade and its value
at the longest lag. Both could mislead: a slope over a short, noisy decade, an
average that one flaring stretch dominates. This check shares nothing with that
path but the stroboscopic positions: for origins spread over the aged half, the mean
squared displacement of the mobile disks over ``lag`` cycles from that one origin,
the pack's centre-of-mass displacement removed (the walls move the pack as a whole
by less than a disk's cage, but a drift would read as mobility). A caged run's
values all stay below the cage size squared; a diffusing one's lie near its lag
times the one-cycle TMSD.
"""

import numpy as np

from analysis.store.netcdf import open_traj


def mobile_positions(traj_path) -> np.ndarray:
    """(frames, mobile disks, 2) stroboscopic positions of one run's traj.nc, in cm:
    read as stored (``open_traj``), not through the AMBER convention's scale factor
    to angstrom that plain xarray applies (1e16 on every MSD: the headline scene's
    first check read every run as mobile)."""
    with open_traj(traj_path) as traj:
        mobile = traj["wall"].values == 0
        return traj["coordinates"].values[:, mobile, :2]


def single_origin_msd(xy: np.ndarray, origins: np.ndarray, lag: int) -> np.ndarray:
    """(len(origins),) mean over disks of |r(t0 + lag) - r(t0) - R|^2, R the mean
    displacement of all disks (the centre of mass of equal weights); ``xy`` is
    (frames, disks, 2) stroboscopic positions, ``origins`` frame indices with
    t0 + lag inside the run."""
    origins = np.asarray(origins, dtype=int)
    if origins.size and origins.max() + lag >= xy.shape[0]:
        raise ValueError(f"an origin + lag {lag} passes the run's {xy.shape[0]} frames")
    step = xy[origins + lag] - xy[origins]
    step -= step.mean(axis=1, keepdims=True)
    return (step ** 2).sum(axis=2).mean(axis=1)


def aged_origins(n_frames: int, lag: int, count: int = 8) -> np.ndarray:
    """Up to ``count`` evenly spread origins in the second half of ``n_frames`` whose
    lag ends inside the run (the aged pack the zone test reads); empty if none."""
    first, last = n_frames // 2, n_frames - 1 - lag
    if last < first:
        return np.zeros(0, dtype=int)
    return np.unique(np.linspace(first, last, count).round().astype(int))


def run_check(xy: np.ndarray, lag: int) -> dict:
    """One run's figures (cm^2): the single-origin MSDs over ``lag`` cycles from the
    ``aged_origins``, their median, smallest and largest, and their growth from a
    quarter of the lag (the slope of log MSD between the medians over the same
    origins); NaN where the run is too short for one origin."""
    origins = aged_origins(xy.shape[0], lag)
    if not origins.size:
        return dict(single_origin_median=np.nan, single_origin_min=np.nan,
                    single_origin_max=np.nan, single_origin_slope=np.nan, origins=0)
    values = single_origin_msd(xy, origins, lag)
    quarter = single_origin_msd(xy, origins, lag // 4)
    return dict(single_origin_median=float(np.median(values)),
                single_origin_min=float(values.min()), single_origin_max=float(values.max()),
                single_origin_slope=float(np.log(np.median(values) / np.median(quarter))
                                          / np.log(lag / (lag // 4))),
                origins=int(origins.size))


def caged_by_single_origins(table, slope_limit: float) -> np.ndarray:
    """The zone test's two thresholds on ``run_check``'s figures: every origin's MSD
    below the cage size squared (``tmsd_cage``) and their growth below ``slope_limit``."""
    return ((table["single_origin_max"] < table["tmsd_cage"])
            & (table["single_origin_slope"] < slope_limit)).to_numpy()
