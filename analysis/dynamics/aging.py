"""Is a run in steady state? An aging test over the kept cycles.

The paper ran up to 9e5 cycles "to reach the steady state"; a scene of a few hundred
cycles must show that it is there. Every run has, at the start of each kept cycle k:

- ``z_cycle``: Z(k) = 2 (mobile-mobile contacts at frame k) / N_mobile;
- ``phi_cycle``: the bulk packing fraction (``analysis.common.packing.bulk_packing_fraction``);
- ``tmsd_cycle``: the one-cycle TMSD from frame k, mean over mobile particles of
  |r_i(k + 1) - r_i(k)|^2 (NaN at the last frame);
- ``contact_survival_cycle``: the fraction of the mobile-mobile contacts of frame k
  still present at frame k + 1, the one-cycle decay of the contact persistence (NaN at
  the last frame and where frame k has no contact);
- ``moving_cycle``: the fraction of the mobile disks that move more than ``MOVE_DS``
  small diameters from frame k to k + 1 (NaN at the last frame). A cycle is *quiet*
  when fewer than ``QUIET_MOVING`` of them move: at N = 1000 the whole pack goes quiet
  and flares up together, which the mean one-cycle TMSD alone does not show;
- ``wall_height_cycle``: the top wall's mean height above the bottom wall's, the
  pack's compaction under the constant pressure.

For the eye (and the aging figure) the series are also averaged over blocks of
``AGE_BLOCK`` cycles (``age_series``), the quiet cycles counted as a fraction of each
block's cycles.

For the verdict each series is cut into ``BLOCKS`` successive blocks of cycles and a straight line is
fitted to the block means against the blocks' mid-cycles (ordinary least squares). The
drift is the line's change over the kept cycles, its standard error that of the slope
times the span, from the residual scatter of the block means: batch means, so
correlations shorter than a block are absorbed, and a run that ages shows a drift
many standard errors from 0. A run is steady when every observable's |drift| is within
``T_LIMIT`` standard errors (Student t, BLOCKS - 2 degrees of freedom, two-sided 99 %:
with the four series a stationary run is called unsteady about 4 % of the time).
An observable with a constant series (a frozen pack's Z) has drift 0 and is steady;
one with fewer than ``BLOCKS`` finite values makes no verdict (``steady`` None); an
undefined series (phi of a pack too small for a bulk) is left out of it.
"""

import numpy as np
import xarray as xr
from scipy import stats

from analysis.common.packing import bulk_packing_fraction
from analysis.common.declarations import variables
from analysis.dynamics.outputs import AGING_SERIES, DYNAMICS_NC

BLOCKS = 8
CONFIDENCE = 0.99
T_LIMIT = float(stats.t.ppf(0.5 + CONFIDENCE / 2, BLOCKS - 2))
MOVE_DS = 0.05       # a disk moved in a cycle: its displacement exceeds 0.05 d_s
QUIET_MOVING = 0.05  # a quiet cycle: fewer than 5 % of the mobile disks moved
AGE_BLOCK = 10       # cycles a block of the aging figure's series averages over


def moving_fraction(x: np.ndarray, d_small: float) -> np.ndarray:
    """(T,) fraction of the particles of ``x`` (T, N, 2) that move more than
    ``MOVE_DS`` d_small from frame k to k + 1; NaN at k = T-1."""
    out = np.full(len(x), np.nan)
    if len(x) > 1:
        step2 = np.sum((x[1:] - x[:-1]) ** 2, axis=-1)
        out[:-1] = np.mean(step2 > (MOVE_DS * d_small) ** 2, axis=-1)
    return out


def wall_rows(atom_type: np.ndarray, flag_values, flag_meanings: str) -> tuple:
    """(top, bottom) masks of the wall atoms, read off traj.nc's ``type`` variable by
    its CF flag meanings (``top_wall``, ``bottom_wall``), not by the engine's numbers."""
    meaning = dict(zip(flag_meanings.split(), np.asarray(flag_values).tolist()))
    atom_type = np.asarray(atom_type)
    return atom_type == meaning["top_wall"], atom_type == meaning["bottom_wall"]


def wall_height(y: np.ndarray, top: np.ndarray, bottom: np.ndarray) -> np.ndarray:
    """(T,) the top wall's mean height above the bottom wall's, for heights ``y``
    (T, n_atoms) or (n_atoms,) (then a scalar array)."""
    y = np.asarray(y, dtype=np.float64)
    return y[..., top].mean(axis=-1) - y[..., bottom].mean(axis=-1)


def one_cycle_tmsd(x: np.ndarray) -> np.ndarray:
    """(T,) mean over particles of |x(k + 1) - x(k)|^2 for ``x`` (T, N, 2); NaN at k = T-1."""
    out = np.full(len(x), np.nan)
    if len(x) > 1:
        out[:-1] = np.mean(np.sum((x[1:] - x[:-1]) ** 2, axis=-1), axis=-1)
    return out


def contacts_per_frame(i, j, frame, n_frames: int) -> tuple[np.ndarray, np.ndarray]:
    """(contacts at each frame, of those, the ones also present at the next frame), for
    contact records (i, j, frame); a record listed twice counts once."""
    i, j, frame = (np.asarray(v, dtype=np.int64) for v in (i, j, frame))
    if i.size == 0:
        return np.zeros(n_frames, np.int64), np.zeros(n_frames, np.int64)
    width = int(max(i.max(), j.max())) + 1
    code = np.unique((i * width + j) * n_frames + frame)
    at = code % n_frames
    # The same pair at the next frame is code + 1, unless this is the last frame; the
    # codes are sorted and unique, so it can only be the next code (no np.isin: its
    # sort of both arrays was this analysis's largest step in time and memory).
    kept = np.zeros(code.size, dtype=bool)
    kept[:-1] = np.diff(code) == 1
    kept &= at < n_frames - 1
    return (np.bincount(at, minlength=n_frames),
            np.bincount(at, weights=kept, minlength=n_frames).astype(np.int64))


def cycle_series(xy: np.ndarray, radius: np.ndarray, wall: np.ndarray, walls: tuple,
                 i, j, frame) -> dict:
    """The per-cycle series of the module docstring, {name: (T,) array}.

    ``xy`` (T, n, 2) positions of all atoms at the kept cycles' starts, ``radius`` and
    ``wall`` (n,) (wall True for wall particles), ``walls`` the (top, bottom) masks of
    ``wall_rows``, and the mobile-mobile contact records (i, j, frame) of
    cycle_contacts.nc."""
    mobile = ~np.asarray(wall, dtype=bool)
    present, kept = contacts_per_frame(i, j, frame, len(xy))
    with np.errstate(divide="ignore", invalid="ignore"):
        survival = np.where(present > 0, kept / present, np.nan)
    survival[-1:] = np.nan
    return {
        "z_cycle": 2.0 * present / mobile.sum(),
        "phi_cycle": np.array([bulk_phi(f, radius, wall) for f in xy]),
        "tmsd_cycle": one_cycle_tmsd(xy[:, mobile]),
        "contact_survival_cycle": survival,
        "moving_cycle": moving_fraction(xy[:, mobile], 2 * np.min(radius[mobile])),
        "wall_height_cycle": wall_height(xy[..., 1], *walls),
    }


def bulk_phi(positions, radius, wall) -> float:
    """The bulk packing fraction, NaN for a pack too small to have a bulk."""
    try:
        return bulk_packing_fraction(positions, radius, wall)
    except ValueError:  # the wall margin leaves no bulk region
        return float("nan")


class CycleSeries:
    """The readings of one cycle that need the frame before it, taken one frame at a
    time in cycle order: the frame's bulk phi, the one-cycle TMSD of the frame before
    (``tmsd_cycle``) and the mobile disks whose Voronoi neighbour set differs from
    theirs in the frame before (what the survival function p_voronoi counts). The
    streamed analysis takes them frame by frame; a store that keeps frames on a
    sparse grid takes them from every frame while it writes, and stores them
    (analysis.dynamics.grid_store)."""

    def __init__(self, radius: np.ndarray, wall: np.ndarray):
        self.radius, self.wall = np.asarray(radius, float), np.asarray(wall, dtype=bool)
        self.mobile = ~self.wall
        self.previous = None                     # (mobile xy, their neighbour-set hashes)

    def add(self, xy_all: np.ndarray, labels: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(phi, the TMSD from the frame before to this one (NaN at the first), the
        indices among the mobile disks of those whose hash ``labels`` changed)."""
        phi = bulk_phi(xy_all, self.radius, self.wall)
        xy = xy_all[self.mobile]
        tmsd, changed = float("nan"), np.empty(0, np.int64)
        if self.previous is not None:
            xy0, labels0 = self.previous
            tmsd = ((xy - xy0) ** 2).sum(axis=1).mean()
            changed = np.flatnonzero(labels != labels0)
        self.previous = xy, labels
        return phi, tmsd, changed


def age_series(cycle: np.ndarray, series: dict, block: int = AGE_BLOCK) -> dict:
    """The aging figure's series in blocks of ``block`` successive kept cycles (the
    last block may be shorter), {name: (n_blocks,) array}: ``age_cycle``, the block's
    mean cycle; ``age_tmsd``, its mean one-cycle TMSD; ``age_quiet``, the fraction of
    its cycles that are quiet (of those with a ``moving_cycle``); ``age_broken``, the
    mobile-mobile contacts broken per cycle and mobile disk, Z (1 - survival) / 2;
    ``age_z`` and ``age_wall_height``, its mean Z and wall height. NaN values are left
    out of each mean; a block without any gives NaN."""
    cycle = np.asarray(cycle, dtype=np.float64)
    starts = np.arange(0, cycle.size, block)
    moving = np.asarray(series["moving_cycle"], dtype=np.float64)
    quiet = np.where(np.isfinite(moving), moving < QUIET_MOVING, np.nan)
    broken = 0.5 * series["z_cycle"] * (1.0 - series["contact_survival_cycle"])
    columns = {"age_cycle": cycle, "age_tmsd": series["tmsd_cycle"], "age_quiet": quiet,
               "age_broken": broken, "age_z": series["z_cycle"],
               "age_wall_height": series["wall_height_cycle"]}
    return {name: _block_means(np.asarray(values, dtype=np.float64), starts)
            for name, values in columns.items()}


def with_age_series(dyn: xr.Dataset, block: int = AGE_BLOCK) -> xr.Dataset:
    """dynamics.nc's dataset with the ``age_series`` of its per-cycle series (dim
    ``age``), in blocks of ``block`` cycles (config ``analysis.age_block``)."""
    series = {name: dyn[name].values for name in AGING_SERIES}
    values = age_series(dyn["cycle"].values, series, block)
    return dyn.assign(variables(DYNAMICS_NC, values)).assign_attrs(age_block=block)


def _block_means(values: np.ndarray, starts: np.ndarray) -> np.ndarray:
    if not starts.size:
        return np.empty(0)
    finite = np.isfinite(values)
    sums = np.add.reduceat(np.where(finite, values, 0.0), starts)
    counts = np.add.reduceat(finite.astype(np.int64), starts)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(counts > 0, sums / counts, np.nan)


def quiet_fraction(moving: np.ndarray) -> float:
    """The fraction of the cycles with a ``moving_cycle`` that are quiet."""
    moving = np.asarray(moving, dtype=np.float64)
    moving = moving[np.isfinite(moving)]
    return float(np.mean(moving < QUIET_MOVING)) if moving.size else float("nan")


def compaction_msd(height: np.ndarray, lag: int) -> float:
    """The TMSD at ``lag`` cycles that the pack's mean affine compaction alone gives:
    in an affine compaction a disk at height y above the bottom wall moves by
    (y / h) dh when the wall height h changes by dh, so over disks spread evenly
    between the walls (<(y / h)^2> = 1/3) and every origin k it is
    (1/3) <(h(k + lag) - h(k))^2>. NaN where no origin has both heights."""
    height = np.asarray(height, dtype=np.float64)
    if lag < 1 or lag >= height.size:
        return float("nan")
    change = height[lag:] - height[:-lag]
    change = change[np.isfinite(change)]
    return float(np.mean(change ** 2) / 3.0) if change.size else float("nan")


def drift(cycle: np.ndarray, values: np.ndarray, blocks: int = BLOCKS) -> tuple[float, float]:
    """(drift, standard error) of a series over its span, from the line fitted to its
    ``blocks`` block means (module docstring). NaN values are left out; (NaN, NaN)
    with fewer than ``blocks`` finite values."""
    finite = np.isfinite(values)
    cycle, values = np.asarray(cycle, float)[finite], np.asarray(values, float)[finite]
    if values.size < blocks:
        return float("nan"), float("nan")
    parts = np.array_split(np.arange(values.size), blocks)
    mid = np.array([cycle[p].mean() for p in parts])
    mean = np.array([values[p].mean() for p in parts])
    if np.ptp(mean) == 0:   # a constant series: no drift, exactly
        return 0.0, 0.0
    fit = stats.linregress(mid, mean)
    span = cycle[-1] - cycle[0]
    return float(fit.slope * span), float(fit.stderr * span)


def steady_state(cycle: np.ndarray, series: dict, leave_out=()) -> dict:
    """The verdict and its figures: ``drift_<name>``, ``drift_<name>_se`` per
    observable, ``steady`` (True, False, or None when a series is too short). The
    series in ``leave_out`` (those read off frames a period grid did not keep) have
    NaN figures and no say."""
    out, verdicts = {}, []
    for name in AGING_SERIES:
        if name in leave_out:
            out[f"drift_{name}"] = out[f"drift_{name}_se"] = float("nan")
            continue
        d, se = drift(cycle, series[name])
        out[f"drift_{name}"], out[f"drift_{name}_se"] = d, se
        if np.isfinite(series[name]).any():   # an undefined series (no bulk) has no say
            verdicts.append(None if np.isnan(d) else abs(d) <= T_LIMIT * se)
    out["steady"] = None if None in verdicts else bool(all(verdicts))
    return out


def extension_verdict(scalars: dict, until) -> dict:
    """Whether a self-extending run has what it goes on for (config extension.until):
    ``steady`` the aging test passes (steady_state's verdict True: a verdict that
    cannot be made yet is not a pass), ``tau_*`` that relaxation time is measured
    within the run (not censored). Returns {"met": bool, "checks": {name: bool}}."""
    checks = {name: (scalars["steady"] is True if name == "steady"
                     else scalars[f"{name}_censored"] is False) for name in until}
    return {"met": all(checks.values()), "checks": checks}


# ---------------------------------------------------------------- aged TMSD

AGED_LAGS = 12      # lags of the aged TMSD, log-spaced over the last decade of its span
AGED_ORIGINS = 64   # origins a lag averages over at most, spread evenly over the aged half
AGED_READ = 1 << 22  # mobile-disk positions read at once (64 MB of float64 pairs)


def aged_pairs(cycles: np.ndarray, stride: int = 1, n_lags: int = AGED_LAGS,
               max_origins: int = AGED_ORIGINS) -> tuple[float, list]:
    """The frame pairs of the aged TMSD of a run whose stored frames are at ``cycles``
    (increasing integers): origins in the second half of the kept cycles, lags
    log-spaced over the last decade of that half's span and multiples of ``stride``
    (a period grid's, so that both frames of a pair are stored), at most
    ``max_origins`` origins a lag, evenly spread. Returns (the aged half's first
    cycle, [(lag, origin indices, end indices)] for every lag with a pair)."""
    cycles = np.asarray(cycles, dtype=np.int64)
    start = int(cycles[0] + (cycles[-1] - cycles[0]) // 2)
    span = int(cycles[-1]) - start
    if span < 1:
        return float(start), []
    lags = np.unique(np.maximum(np.rint(np.geomspace(span / 10, span, n_lags) / stride),
                                1).astype(np.int64) * stride)
    pairs = []
    for lag in lags[lags <= span]:
        origins = np.flatnonzero((cycles >= start) & np.isin(cycles + lag, cycles))
        if origins.size > max_origins:
            origins = origins[np.rint(np.linspace(0, origins.size - 1,
                                                  max_origins)).astype(np.int64)]
        if origins.size:
            pairs.append((int(lag), origins, np.searchsorted(cycles, cycles[origins] + lag)))
    return float(start), pairs


def aged_tmsd(read_xy, cycles: np.ndarray, blocks: np.ndarray, stride: int = 1) -> dict:
    """The TMSD of the aged pack: from origins in the second half of the kept cycles
    only (``aged_pairs``), where the all-origin TMSD's longest lags reach the youngest
    origins alone. ``read_xy(indices)`` gives the mobile disks' positions (k, n, 2) at
    the stored frames ``indices``; ``blocks`` their spatial blocks (those of the
    dynamics' bootstrap). Returns lag (0 first), block (n_blocks, lags), the curve
    (the blocks' mean weighted by their disks) and start (the aged half's first cycle)."""
    blocks = np.asarray(blocks, dtype=np.int64)
    n_blocks = int(blocks.max()) + 1 if blocks.size else 1
    members = np.bincount(blocks, minlength=n_blocks)
    start, pairs = aged_pairs(cycles, stride)
    lags, per_block = [0], [np.zeros(n_blocks)]
    frames = max(1, AGED_READ // max(blocks.size, 1))  # per read: bounded at any N
    for lag, origins, ends in pairs:
        per_disk = np.zeros(blocks.size)
        for a in range(0, origins.size, frames):
            d = read_xy(ends[a:a + frames]) - read_xy(origins[a:a + frames])
            per_disk += np.einsum("knd,knd->n", d, d)
        per_disk /= origins.size
        with np.errstate(invalid="ignore", divide="ignore"):
            per_block.append(np.bincount(blocks, per_disk, minlength=n_blocks) / members)
        lags.append(lag)
    block = np.array(per_block).T
    curve = np.nansum(block * members[:, None], axis=0) / max(members.sum(), 1)
    return dict(lag=np.array(lags, dtype=np.int64), block=block, curve=curve, start=start)
