"""Is a run in steady state? An aging test over the kept cycles.

The paper ran up to 9e5 cycles "to reach the steady state"; a scene of a few hundred
cycles must show that it is there. Every run has, at the start of each kept cycle k:

- ``z_cycle``: Z(k) = 2 (mobile-mobile contacts at frame k) / N_mobile;
- ``phi_cycle``: the bulk packing fraction (``structure.bulk_packing_fraction``);
- ``tmsd_cycle``: the one-cycle TMSD from frame k, mean over mobile particles of
  |r_i(k + 1) - r_i(k)|^2 (NaN at the last frame);
- ``contact_survival_cycle``: the fraction of the mobile-mobile contacts of frame k
  still present at frame k + 1, the one-cycle decay of the contact persistence (NaN at
  the last frame and where frame k has no contact).

Each series is cut into ``BLOCKS`` successive blocks of cycles and a straight line is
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
from scipy import stats

from analysis.constraints.structure import bulk_packing_fraction
from analysis.dynamics.outputs import AGING_SERIES

BLOCKS = 8
CONFIDENCE = 0.99
T_LIMIT = float(stats.t.ppf(0.5 + CONFIDENCE / 2, BLOCKS - 2))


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


def cycle_series(xy: np.ndarray, radius: np.ndarray, wall: np.ndarray, i, j, frame) -> dict:
    """The four per-cycle series of the module docstring, {name: (T,) array}.

    ``xy`` (T, n, 2) positions of all atoms at the kept cycles' starts, ``radius`` and
    ``wall`` (n,) (wall True for wall particles), and the mobile-mobile contact records
    (i, j, frame) of cycle_contacts.nc."""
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


def steady_state(cycle: np.ndarray, series: dict) -> dict:
    """The verdict and its figures: ``drift_<name>``, ``drift_<name>_se`` per
    observable, ``steady`` (True, False, or None when a series is too short)."""
    out, verdicts = {}, []
    for name in AGING_SERIES:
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
