"""The dynamics analysis of a run too long to hold in memory: one pass over the frames
of traj.nc and cycle_contacts.nc, in bounded memory, on a banded lag grid.

``correlations.dynamics_dataset`` averages every lag 0 .. T-1 over every time origin
and holds the whole trajectory (about 450 bytes an atom a frame, plus two (T, T) int32
arrays for the self-overlap): 4 GB is reached near 800 frames of 10^4 disks, and the
paper's 9e5-cycle runs would need terabytes. Here the frames are read in blocks and
forgotten, and what each observable needs is kept:

- **Survival functions** (``p_contact``, ``p_voronoi``), exact at every lag: a pair of
  frames (t0, t0 + t) survives when both lie in one run of constant neighbour set (or
  one uninterrupted run of a contact), and a run of L frames holds max(L - t, 0) such
  pairs. So the histogram of run lengths, per spatial block, gives the numerator at
  every lag: S(t) = sum_{L > t} (L - t) h(L). Only the open runs (one per particle or
  present contact) are held. The denominators are the per-frame counts.
- **Two-time correlations** (``tmsd``, ``rmsd``, ``overlap``, ``chi4`` and the "present
  again" readings) on the banded grid of ``banded_lags``, the multiple-origin scheme
  of the order-n algorithm (Frenkel & Smit; Dubbeldam et al., Mol. Simul. 35, 1084
  (2009)): lags 0 .. 2m - 1 averaged over every origin, then bands of m lags per
  octave, [m 2^b, m 2^(b+1)) in steps of 2^b, averaged over the origins that are
  multiples of 2^b; the longest lags, those within 2m of the run's length, take
  every origin (the first 2m frames are held to the end for them) and are exact as
  well: a lag near T has few origins in any scheme, and dropping some of them would
  make its error the largest. Every (origin, lag) pair is evaluated exactly, from the stored
  positions themselves (no block averaging); what is given up is origins, never
  precision. A lag t of band b >= 1 keeps one origin in every t/m to t/(2m) frames;
  displacements over t from origins that close overlap by more than 1 - 1/m, so
  they are nearly the same sample, and the statistical error barely grows (measured
  on the default scene, docs/long-runs.md). The frames held are those that origins
  still need: about m per band and the first 2m, m (3 + log2(T / 2m)) frames in all.
- **The aging series** (``z_cycle`` .. ``contact_survival_cycle``), exact: each is a
  function of one frame or of two consecutive ones.

Memory: the held origins (positions, rotations, neighbour-set hashes and contact keys
of the mobile particles, about 50 bytes a disk), one block of frames, and a few
(n_blocks, T) integer arrays (per-frame counts and run-length histograms): at 10^4
disks, T = 9e5 and m = 16, about 0.6 GB (benchmarks/analysis_memory.py measures it).
Time: one tessellation per frame, as in the exact analysis, and 3 m pair evaluations
a frame: about 7.6e-6 s an atom a frame on one quiet core at N = 10^4, two thirds of it the
tessellation, which ``workers`` processes can take off the main one (each another
interpreter, a few hundred MB).

Frames on a period grid: a store at config sampling.traj_period P keeps only the
frames that the banded lags reach from origins at multiples of P
(``frames_on_period_grid``), and every cycle's ``aging.CycleSeries`` reading beside
them. The pass then takes the series from the file, pairs the stored frames on the
grid (``OriginPairs`` with the period: fewer origins for the lags below P) and gives
what it gives from every frame with the same ``period``.

Resuming: a 9e5-frame run of 10^4 disks takes about a day on one core, longer than
many schedulers let a job run. With ``checkpoint``, the pass's whole state (the
accumulators and the frames read) is pickled there every ``checkpoint_seconds``, and a
pass that finds a checkpoint of the same files and settings goes on from its frame:
the result is the one uninterrupted pass gives, bit for bit.
"""

import pickle
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from analysis import statistics
from analysis.declarations import variables
from analysis.dynamics import aging, correlations, outputs
from analysis.dynamics.correlations import BLOCK_GRID, OVERLAP_A, spatial_blocks
from analysis.dynamics.voronoi import hashed_ahead
from analysis.store import digests
from analysis.store.atomic import atomic_path

DENSE_LAGS = 16            # m: lags per octave of the banded grid
FRAMES_PER_READ = 64       # traj.nc frames read at once
RECORDS_PER_READ = 1 << 21  # cycle_contacts.nc records read at once
# The exact analysis's memory, measured (benchmarks/analysis_memory.py, N = 10^4):
# 4.4 MB a frame, i.e. about 450 bytes an atom, plus the self-overlap's two (T, T)
# int32 arrays.
EXACT_BYTES_PER_ATOM_FRAME = 450
EXACT_BYTES_PER_FRAME_PAIR = 8
ORIGIN_ZERO = 1 << 62      # the stride no frame but 0 is a multiple of
CHECKPOINT_SECONDS = 1800  # a killed pass loses at most this much, plus one save


def exact_analysis_bytes(n_frames: int, n_atoms: int) -> int:
    """Peak memory the exact (all lags, all origins) analysis needs, from its
    measured scaling: what decides between it and this module."""
    return (EXACT_BYTES_PER_ATOM_FRAME * n_frames * n_atoms
            + EXACT_BYTES_PER_FRAME_PAIR * n_frames * n_frames)


def banded_lags(n_frames: int, dense: int = DENSE_LAGS) -> tuple[np.ndarray, np.ndarray]:
    """(lags, strides) of the banded grid below ``n_frames``: every lag under 2 ``dense``
    with stride 1, then for b = 1, 2, ... the lags dense 2^b + k 2^b (k = 0 .. dense-1)
    with stride 2^b: lag t is averaged over the origins that are multiples of its
    stride, or over every origin within 2 ``dense`` of the run's length
    (``OriginPairs``). The grid is exact (every origin) below 2 ``dense``. It ends at
    the run's longest lag, n_frames - 1, whose one origin is frame 0 (stride
    ``ORIGIN_ZERO``), so that a curve is censored at the same lag as on every lag."""
    lags = list(range(min(2 * dense, n_frames)))
    strides = [1] * len(lags)
    stride = 2
    while dense * stride < n_frames:
        band = range(dense * stride, min(2 * dense * stride, n_frames), stride)
        lags += band
        strides += [stride] * len(band)
        stride *= 2
    if n_frames > 1 and lags[-1] != n_frames - 1:
        lags.append(n_frames - 1)
        strides.append(ORIGIN_ZERO)
    return np.array(lags, dtype=np.int64), np.array(strides, dtype=np.int64)


def check_period(period: int) -> None:
    if period < 1 or period & (period - 1):
        raise ValueError(f"the origin period must be a power of 2, got {period}")


def period_residues(period: int, dense: int = DENSE_LAGS) -> np.ndarray:
    """The frames k (as k mod ``period``) that the lags of stride below ``period``
    reach from origins at multiples of ``period``: 0 .. 2 dense - 1 and dense per
    octave beyond, up to dense x period. About dense (1 + log2(period / 2 dense)) of
    the ``period``; every residue when period <= 2 dense."""
    check_period(period)
    lags, strides = banded_lags(dense * period + 1, dense)
    return np.unique(lags[strides < period] % period) if period > 1 else np.zeros(1, np.int64)


def frames_on_period_grid(n_frames: int, dense: int = DENSE_LAGS,
                          period: int = 1) -> np.ndarray:
    """(n_frames,) bool: the frames k with k mod ``period`` in ``period_residues``,
    and the run's first 2 ``dense`` (the tail's origins) and last. A trajectory stored
    on this grid keeps the pairs of the banded lags below ``period`` from the origins
    at multiples of it, and every pair of the longer lags; ``OriginPairs`` with the
    period reads nothing else. Its mean is the fraction of the frames kept."""
    k = np.arange(n_frames)
    on = np.isin(k % period, period_residues(period, dense)) | (k < 2 * dense)
    on[-1:] = True
    return on


LAG_GRIDS = ("auto", "all", "banded")


def dynamics_of_run(traj_path, contacts_path, overlap_a: float = OVERLAP_A, *,
                    lag_grid: str = "auto", memory_gb: float = 4.0,
                    workers: int = 0, checkpoint=None, period: int | None = None) -> xr.Dataset:
    """dynamics.nc's content for a run's traj.nc and cycle_contacts.nc: on every lag
    (``correlations.dynamics_dataset``, the whole run in memory) or on the banded grid
    (``streamed_dynamics_dataset``). ``lag_grid`` "auto" takes every lag when the exact
    analysis fits ``memory_gb`` (``exact_analysis_bytes``), the banded grid otherwise;
    on the banded grid ``workers`` processes tessellate ahead and the pass saves its
    state to ``checkpoint`` and resumes from it. A trajectory stored on a period grid
    (config sampling.traj_period), or a ``period`` above 1 (the pairs of such a grid
    from a trajectory of every frame), takes the banded grid."""
    if lag_grid not in LAG_GRIDS:
        raise ValueError(f"lag_grid must be one of {LAG_GRIDS}, got {lag_grid!r}")
    with netCDF4.Dataset(traj_path) as ds:
        need = exact_analysis_bytes(ds.dimensions["frame"].size, ds.dimensions["atom"].size)
        sparse = "cycle" in ds.dimensions or (period or 1) > 1
    if lag_grid == "auto":
        lag_grid = "all" if need <= memory_gb * 1e9 and not sparse else "banded"
    if lag_grid == "all" and sparse:
        raise ValueError(f"{traj_path}: frames on a period grid (sampling.traj_period) "
                         "only the banded lag grid can analyse: set analysis.lag_grid to "
                         "auto or banded")
    if lag_grid == "banded":
        return streamed_dynamics_dataset(traj_path, contacts_path, overlap_a, workers=workers,
                                         checkpoint=checkpoint, period=period)
    with xr.open_dataset(traj_path) as traj, xr.open_dataset(contacts_path) as contacts:
        dataset = correlations.dynamics_dataset(traj.load(), contacts.load(), overlap_a)
    dataset.attrs["lag_grid"] = "all"
    return dataset


# ------------------------------------------------------------------ reading

@dataclass(frozen=True)
class RunStatics:
    """What a run's analysis needs from traj.nc besides the frames. A trajectory
    stored on a period grid (config sampling.traj_period) holds the frames of some
    kept cycles only, and the per-cycle series of every one (``aging.CycleSeries``:
    variables ``phi_cycle``, ``tmsd_cycle``, ``voronoi_changed`` on dim ``cycle``)."""
    n_frames: int           # T: kept cycles
    time: np.ndarray        # (T,) cycles
    radius: np.ndarray      # (n_atoms,)
    mobile: np.ndarray      # (n_atoms,) bool
    attrs: dict
    stored: np.ndarray | None = None   # the kept cycles of the frames, if not every one
    period: int = 1


def read_statics(traj_path) -> RunStatics:
    with netCDF4.Dataset(traj_path) as ds:
        time = np.asarray(ds["time"][:], dtype=np.float64)
        stored, period = None, 1
        if "cycle" in ds.dimensions:
            frame_time, time = time, np.asarray(ds["cycle"][:], dtype=np.float64)
            stored = np.rint(frame_time - time[0]).astype(np.int64)
            period = int(ds.getncattr("traj_period"))
        correlations.check_one_cycle_apart(time, str(traj_path))
        return RunStatics(time.size, time, np.asarray(ds["radius"][:], dtype=np.float64),
                          np.asarray(ds["wall"][:]) == 0,
                          {k: ds.getncattr(k) for k in ds.ncattrs()}, stored, period)


def stored_series(traj_path, mobile: np.ndarray, first: int = 0,
                  read: int = FRAMES_PER_READ) -> Iterator[tuple[float, float, np.ndarray]]:
    """The ``aging.CycleSeries`` readings that a trajectory on a period grid stores,
    cycle by cycle from cycle ``first``: (phi, the TMSD from the cycle before, the
    indices among the ``mobile`` disks of those whose neighbour set changed)."""
    with netCDF4.Dataset(traj_path) as ds:
        variables = ds["phi_cycle"], ds["tmsd_cycle"], ds["voronoi_changed"]
        for var in variables:
            var.set_auto_maskandscale(False)
        phi, tmsd, changed = variables
        n_cycles = ds.dimensions["cycle"].size
        for start in range(first, n_cycles, read):
            stop = min(start + read, n_cycles)
            phi_block = np.asarray(phi[start:stop], dtype=np.float64)
            before = np.full(stop - start, np.nan)
            before[start == 0:] = tmsd[max(start - 1, 0):stop - 1]
            flags = np.asarray(changed[start:stop])[:, mobile] != 0
            for i in range(stop - start):
                yield float(phi_block[i]), float(before[i]), np.flatnonzero(flags[i])


def traj_frames(traj_path, read: int = FRAMES_PER_READ,
                first: int = 0) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """(xy (k, n_atoms, 2), rotation (k, n_atoms)) blocks of consecutive frames from
    frame ``first`` on, float64."""
    with netCDF4.Dataset(traj_path) as ds:
        coordinates, rotation = ds["coordinates"], ds["rotation"]
        for var in (coordinates, rotation):
            var.set_auto_maskandscale(False)
        for start in range(first, coordinates.shape[0], read):
            stop = min(start + read, coordinates.shape[0])
            yield (np.asarray(coordinates[start:stop, :, :2], dtype=np.float64),
                   np.asarray(rotation[start:stop], dtype=np.float64))


def first_record(frames, frame: int) -> int:
    """The index of the first record of frame ``frame`` or later in ``frames`` (a
    netCDF variable of non-decreasing frame numbers), by bisection: a few dozen
    single reads however many records."""
    lo, hi = 0, frames.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if int(frames[mid]) < frame:
            lo = mid + 1
        else:
            hi = mid
    return lo


def contact_keys(contacts_path, mobile: np.ndarray, n_frames: int,
                 read: int = RECORDS_PER_READ, first: int = 0) -> Iterator[np.ndarray]:
    """For each frame first .. n_frames-1 in turn, the sorted unique keys i n + j of
    its contacts between two mobile particles (n atoms). The records must be in frame
    order, as the store writes them."""
    n = mobile.size
    with netCDF4.Dataset(contacts_path) as ds:
        names = ("i", "j", "frame")
        for name in names:
            ds[name].set_auto_maskandscale(False)
        frame, pending = first, []
        for start in range(first_record(ds["frame"], first), ds.dimensions["record"].size,
                           read):
            i, j, at = (np.asarray(ds[v][start:start + read], dtype=np.int64) for v in names)
            if at.size and (np.any(np.diff(at) < 0) or at[0] < frame or at[-1] >= n_frames):
                raise ValueError(f"{contacts_path}: records are not in frame order within "
                                 f"0 .. {n_frames - 1} (records {start} ..)")
            keep = mobile[i] & mobile[j]
            key, at = i[keep] * n + j[keep], at[keep]
            while at.size and at[-1] > frame:      # frame ends within this read
                ends = np.searchsorted(at, frame, "right")
                pending.append(key[:ends])
                yield np.unique(np.concatenate(pending))
                key, at, pending, frame = key[ends:], at[ends:], [], frame + 1
            pending.append(key)
    while frame < n_frames:
        yield np.unique(np.concatenate(pending)) if pending else np.empty(0, np.int64)
        pending, frame = [], frame + 1


# ------------------------------------------------------------------ accumulators

class RunLengths:
    """Histogram of the lengths of runs of presence, per block: the survival
    numerators at every lag (module docstring)."""

    def __init__(self, n_blocks: int, n_frames: int):
        self.T = n_frames
        self.hist = np.zeros(n_blocks * (n_frames + 1), dtype=np.int64)

    def close(self, blocks: np.ndarray, lengths: np.ndarray) -> None:
        self.hist += np.bincount(blocks * (self.T + 1) + lengths, minlength=self.hist.size)

    def surviving_pairs(self) -> np.ndarray:
        """(n_blocks, T) sum over runs of max(L - t, 0): frame pairs t apart in one run."""
        h = self.hist.reshape(-1, self.T + 1)
        lengths = np.arange(self.T + 1)
        longer = np.cumsum(h[:, ::-1], axis=1)[:, ::-1]            # sum_{L >= t} h(L)
        weight = np.cumsum((h * lengths)[:, ::-1], axis=1)[:, ::-1]
        t = lengths[:self.T]
        return weight[:, 1:] - t * longer[:, 1:]                    # sum_{L > t} (L - t) h(L)


class LabelSurvival:
    """Runs of constant label per particle (Voronoi neighbour sets), from the
    particles whose label changed at each frame."""

    def __init__(self, blocks: np.ndarray, n_frames: int):
        self.blocks, self.runs = blocks, RunLengths(int(blocks.max()) + 1, n_frames)
        self.start = np.zeros(blocks.size, dtype=np.int64)

    def add(self, k: int, changed: np.ndarray) -> None:
        """Frame k: ``changed`` the indices of the particles whose label differs from
        frame k - 1's (none at frame 0)."""
        self.runs.close(self.blocks[changed], k - self.start[changed])
        self.start[changed] = k

    def counts(self) -> np.ndarray:
        self.runs.close(self.blocks, self.runs.T - self.start)
        return self.runs.surviving_pairs()


class ContactSurvival:
    """Runs of presence per contact, and the per-frame counts behind the pooled
    denominators and the aging series. Every contact (pair of disks) seen gets a
    number for the run, ``ids`` for the present ones and ``is_present`` over all: so
    whether an origin's contacts are present again is an indexing, not a search."""

    def __init__(self, atom_blocks: np.ndarray, n_blocks: int, n_frames: int):
        self.atom_blocks, self.n = atom_blocks, atom_blocks.size
        self.runs = RunLengths(n_blocks, n_frames)
        self.present = np.zeros((n_blocks, n_frames), dtype=np.int64)
        self.kept_next = np.zeros(n_frames, dtype=np.int64)   # of frame k's, at k + 1
        self.keys, self.start = np.empty(0, np.int64), np.empty(0, np.int64)
        self.ids = np.empty(0, np.int64)
        self.number = {}                                    # key -> id, every key seen
        self.is_present = np.zeros(1024, dtype=bool)

    def _block(self, keys):
        return self.atom_blocks[keys // self.n]

    def add(self, k: int, keys: np.ndarray) -> None:
        self.present[:, k] = np.bincount(self._block(keys), minlength=self.present.shape[0])
        at = np.searchsorted(keys, self.keys)
        found = at < keys.size
        found[found] = keys[at[found]] == self.keys[found]
        self.runs.close(self._block(self.keys[~found]), k - self.start[~found])
        if k > 0:
            self.kept_next[k - 1] = found.sum()
        start = np.full(keys.size, k, dtype=np.int64)
        start[at[found]] = self.start[found]
        self._number(keys, at[found], self.ids[found])
        self.keys, self.start = keys, start

    def _number(self, keys, continuing, their_ids) -> None:
        """ids of ``keys``: those at positions ``continuing`` keep theirs, the others
        (new since the previous frame: a few a frame) are looked up or numbered."""
        ids = np.empty(keys.size, dtype=np.int64)
        ids[continuing] = their_ids
        arriving = np.ones(keys.size, dtype=bool)
        arriving[continuing] = False
        for position in np.flatnonzero(arriving):
            ids[position] = self.number.setdefault(int(keys[position]), len(self.number))
        if len(self.number) > self.is_present.size:
            self.is_present = np.zeros(2 * len(self.number), dtype=bool)
        else:
            self.is_present[self.ids] = False
        self.is_present[ids] = True
        self.ids = ids

    def counts(self) -> np.ndarray:
        self.runs.close(self._block(self.keys), self.runs.T - self.start)
        return self.runs.surviving_pairs()


class OriginPairs:
    """The two-time correlations on the banded grid: every frame is an origin of the
    lags whose stride divides it, and the first 2 ``dense`` frames are origins of the
    lags within 2 ``dense`` of the run's length too (only of those: more origins early
    in the run than later would weigh its start more); a frame is held until its
    longest such lag has passed.

    With ``period`` P > 1 (a power of 2) only the frames of ``frames_on_period_grid``
    take part, all that a trajectory stored on that grid would hold: a lag keeps the
    origins that its stride divides and whose pair ends on the grid. The grid repeats
    every P frames, so these origins are evenly spread over the run and the time
    average stays unbiased in a run that ages; a lag below 2 ``dense`` has 2 dense - t
    of them in every P frames (the run of frames at the start of each period), a lag
    of stride P or more all of its own."""

    def __init__(self, n_frames: int, blocks: np.ndarray, overlap_a: float, dense: int,
                 period: int = 1):
        self.lags, self.strides = banded_lags(n_frames, dense)
        self.on_grid = frames_on_period_grid(n_frames, dense, period)
        n_lags, self.n_blocks = self.lags.size, int(blocks.max()) + 1
        self.members = np.eye(self.n_blocks)[blocks]        # (n, n_blocks) one-hot
        self.a2 = overlap_a * overlap_a
        self.early = 2 * dense                  # origins of every lag of the tail
        self.tail = self.lags >= n_frames - self.early
        # the longest lag an origin serves, by the largest power of 2 dividing it
        self.reach = np.array([self.lags[self.strides <= 2 ** v].max()
                               for v in range(63)])
        self.held = {}                                # frame -> (xy, rot, hashes, contact ids)
        self.origins = np.zeros(n_lags, dtype=np.int64)
        self.tmsd = np.zeros((self.n_blocks, n_lags))
        self.rmsd = np.zeros((self.n_blocks, n_lags))
        self.hits = np.zeros((self.n_blocks, n_lags), dtype=np.int64)
        self.q2 = np.zeros(n_lags, dtype=np.int64)          # sum over origins of (N Q)^2
        self.same_set = np.zeros(n_lags, dtype=np.int64)
        self.contacts_again = np.zeros(n_lags, dtype=np.int64)
        self.contacts_origin = np.zeros(n_lags, dtype=np.int64)

    def _reach(self, frame: int) -> int:
        """The last frame that frame ``frame`` is an origin for."""
        if frame < self.early:                  # frame 0 among them
            return frame + int(self.lags[-1])
        trailing_zeros = (frame & -frame).bit_length() - 1
        return frame + int(self.reach[min(trailing_zeros, 62)])

    def add(self, k: int, xy, rot, labels, contacts: ContactSurvival) -> None:
        """Frame k, after ``contacts`` has taken its contacts."""
        if not self.on_grid[k]:
            return
        self.held[k] = (xy, rot, labels.copy(), contacts.ids)
        origin = k - self.lags
        due = np.flatnonzero((origin >= 0) & (self.tail | (
            (origin % self.strides == 0) & self.on_grid[np.maximum(origin, 0)])))
        frames = origin[due]
        xy0 = np.stack([self.held[f][0] for f in frames])          # (p, n, 2)
        d2 = ((xy[None] - xy0) ** 2).sum(axis=2)                    # (p, n)
        dr2 = (rot[None] - np.stack([self.held[f][1] for f in frames])) ** 2
        near = d2 < self.a2
        self.origins[due] += 1
        self.tmsd[:, due] += (d2 @ self.members).T
        self.rmsd[:, due] += (dr2 @ self.members).T
        self.hits[:, due] += np.rint(near.astype(np.float64) @ self.members).astype(np.int64).T
        q = near.sum(axis=1)
        self.q2[due] += q * q
        for lag_index, f in zip(due, frames):
            _, _, labels0, ids0 = self.held[f]
            self.same_set[lag_index] += np.count_nonzero(labels0 == labels)
            self.contacts_again[lag_index] += np.count_nonzero(contacts.is_present[ids0])
            self.contacts_origin[lag_index] += ids0.size
        for f in [f for f in self.held if self._reach(f) <= k]:
            del self.held[f]


# ------------------------------------------------------------------ the analysis

def tessellated_frames(traj_path, radius, mobile_index, workers: int = 0, first: int = 0):
    """(xy, rotation, neighbour-set hashes of the mobile disks) blocks of traj.nc's
    frames in order, from frame ``first`` on, the tessellation about 2/3 of the
    analysis's time at N = 10^4: ``workers`` processes take it
    (``voronoi.hashed_ahead``)."""
    for (xy, rot), hashes in hashed_ahead(traj_frames(traj_path, first=first),
                                          lambda frames: frames[0], radius, mobile_index,
                                          workers):
        yield xy, rot, hashes


class OnePass:
    """The pass's state after its first ``frames`` frames: the accumulators, made at
    the first frame (its positions place the spatial blocks), and what is read off
    each frame. A checkpoint pickles it whole."""

    def __init__(self, n_frames: int, overlap_a: float, block_grid: int, dense: int,
                 period: int = 1):
        self.T, self.overlap_a, self.block_grid, self.dense = n_frames, overlap_a, block_grid, dense
        self.period, self.frames = period, 0
        self.pairs = self.voronoi = self.contact_runs = self.blocks = None
        self.series = None                  # aging.CycleSeries, when read off the frames
        self.phi = np.empty(n_frames)
        self.tmsd_cycle = np.full(n_frames, np.nan)
        self.largest = np.zeros(2)                          # max |x|, max |rotation|

    def _start(self, xy_all, mobile) -> None:
        self.blocks = spatial_blocks(xy_all[mobile], self.block_grid)
        n_blocks = int(self.blocks.max()) + 1
        atom_blocks = np.zeros(mobile.size, dtype=np.int64)
        atom_blocks[mobile] = self.blocks
        self.pairs = OriginPairs(self.T, self.blocks, self.overlap_a, self.dense, self.period)
        self.voronoi = LabelSurvival(self.blocks, self.T)
        self.contact_runs = ContactSurvival(atom_blocks, n_blocks, self.T)

    def add(self, keys, series, frame, run: RunStatics) -> None:
        """The next cycle: the keys of its mobile disks' contacts, its
        ``aging.CycleSeries`` reading (phi, the TMSD from the cycle before, the
        disks whose neighbour set changed) and, if the trajectory holds its frame,
        ``frame``: (all atoms' positions and rotations, the mobile disks'
        neighbour-set hashes), else None. Frame 0 is always held."""
        mobile, k = run.mobile, self.frames
        phi, tmsd_before, changed = series
        self.phi[k] = phi
        if k >= 1:
            self.tmsd_cycle[k - 1] = tmsd_before
        if self.blocks is None:
            self._start(frame[0], mobile)
        self.contact_runs.add(k, keys)
        if frame is not None and self.pairs.on_grid[k]:
            xy_all, rot_all, labels = frame
            xy, rot = xy_all[mobile], rot_all[mobile]
            self.largest = np.maximum(self.largest, [np.abs(xy).max(initial=0.0),
                                                     np.abs(rot).max(initial=0.0)])
            self.pairs.add(k, xy, rot, labels, self.contact_runs)
        self.voronoi.add(k, changed)
        self.frames += 1


def _file_identity(path) -> str:
    """A stored file's recorded digest, or its size and modification time where none
    is recorded."""
    recorded = digests.recorded(path)
    if recorded:
        return recorded
    stat = Path(path).stat()
    return f"{stat.st_size}:{stat.st_mtime_ns}"


def checkpoint_key(traj_path, contacts_path, **settings) -> dict:
    """What a checkpoint was made from: the two files and the pass's settings."""
    return {"traj": _file_identity(traj_path), "contacts": _file_identity(contacts_path),
            **settings}


def save_checkpoint(path, key: dict, state: OnePass) -> None:
    with atomic_path(path, digest=False) as tmp, open(tmp, "wb") as fh:
        pickle.dump({"key": key, "state": state}, fh, protocol=pickle.HIGHEST_PROTOCOL)


def resumed(path, key: dict) -> OnePass | None:
    """The state a checkpoint at ``path`` holds if it was made from ``key``'s files and
    settings, else None (no checkpoint, another run's or an unreadable one: the pass
    starts over, and its next save replaces it). The checkpoint is the workflow's own
    file: unpickling runs what it says."""
    if path is None or not Path(path).exists():
        return None
    try:
        with open(path, "rb") as fh:
            saved = pickle.load(fh)
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError):
        return None
    return saved["state"] if isinstance(saved, dict) and saved.get("key") == key else None


def streamed_dynamics_dataset(traj_path, contacts_path, overlap_a: float = OVERLAP_A, *,
                              block_grid: int = BLOCK_GRID, dense: int = DENSE_LAGS,
                              period: int | None = None, workers: int = 0, checkpoint=None,
                              checkpoint_seconds: float = CHECKPOINT_SECONDS) -> xr.Dataset:
    """The content of ``dynamics.nc`` from the files, in one pass: the variables of
    ``correlations.dynamics_dataset`` with ``t`` the banded lags (module docstring;
    attribute ``lag_grid`` "banded", ``dense_lags`` m). Exact at every lag where the
    exact analysis is: the survival functions, their block curves and origins, and the
    aging series; the two-time correlations are exact below 2 m lags and within 2 m
    of the run's length, and averaged over the band's origins between. With
    ``period`` P > 1 no pair has a frame off ``frames_on_period_grid``, fewer origins
    to the lags below P (``OriginPairs``; attribute ``origin_period``): what a
    trajectory stored on that grid gives, the survival functions and aging series
    still exact. A trajectory stored on that grid (``RunStatics``) gives its own P
    (``period`` None, or equal to it). ``workers`` processes tessellate ahead (``tessellated_frames``); the result does not depend
    on their number. With ``checkpoint`` (a path), the state is saved there every
    ``checkpoint_seconds`` and a pass goes on from a checkpoint of the same files and
    settings; the caller removes it once the result is kept."""
    run = read_statics(traj_path)
    T = run.n_frames
    if T == 0:
        raise ValueError(f"{traj_path}: no frames")
    period = run_period(run, traj_path, dense, period)
    key = checkpoint_key(traj_path, contacts_path, overlap_a=overlap_a,
                         block_grid=block_grid, dense=dense, period=period)
    state = resumed(checkpoint, key) or OnePass(T, overlap_a, block_grid, dense, period)
    contacts = contact_keys(contacts_path, run.mobile, T, first=state.frames)
    saved = time.monotonic()
    for series, frame in cycles_of_run(traj_path, run, state, workers):
        state.add(next(contacts), series, frame, run)
        if (checkpoint and state.frames < T and state.frames % FRAMES_PER_READ == 0
                and time.monotonic() - saved >= checkpoint_seconds):
            save_checkpoint(checkpoint, key, state)
            saved = time.monotonic()
    return _dataset(run, state)


def run_period(run: RunStatics, traj_path, dense: int, period: int | None) -> int:
    """The origin period of the pass: ``period``, or the trajectory's own grid's (1
    when it holds every frame), which must then hold every frame of that grid."""
    if run.stored is None:
        period = 1 if period is None else period
        check_period(period)
        return period
    if period not in (None, run.period):
        raise ValueError(f"{traj_path} holds frames on the grid of period {run.period}, "
                         f"not {period}")
    missing = np.setdiff1d(np.flatnonzero(frames_on_period_grid(run.n_frames, dense,
                                                                run.period)), run.stored)
    if missing.size:
        raise ValueError(f"{traj_path} lacks {missing.size} frames of its period-"
                         f"{run.period} grid at m = {dense}, from the kept cycle "
                         f"{run.time[missing[0]]:g}")
    return run.period


def cycles_of_run(traj_path, run: RunStatics, state: OnePass, workers: int = 0):
    """(``aging.CycleSeries`` reading, frame or None) of each kept cycle from
    ``state.frames`` on, as ``OnePass.add`` takes them: read off the frames when the
    trajectory holds every one (the series' state kept in ``state``), else the stored
    series, and the frames that are stored."""
    mobile_index = np.flatnonzero(run.mobile)
    if run.stored is None:
        if state.series is None:
            state.series = aging.CycleSeries(run.radius, ~run.mobile)
        for block in tessellated_frames(traj_path, run.radius, mobile_index, workers,
                                        first=state.frames):
            for xy_all, rot_all, labels in zip(*block):
                yield state.series.add(xy_all, labels), (xy_all, rot_all, labels)
        return
    first = int(np.searchsorted(run.stored, state.frames))
    frames = (frame for block in tessellated_frames(traj_path, run.radius, mobile_index,
                                                    workers, first=first)
              for frame in zip(*block))
    cycles = iter(run.stored[first:])
    next_stored = next(cycles, None)
    for k, series in enumerate(stored_series(traj_path, run.mobile, state.frames),
                               start=state.frames):
        if k == next_stored:
            yield series, next(frames)
            next_stored = next(cycles, None)
        else:
            yield series, None


def _dataset(run: RunStatics, state: OnePass) -> xr.Dataset:
    pairs, voronoi, contact_runs, blocks = (state.pairs, state.voronoi, state.contact_runs,
                                            state.blocks)
    overlap_a, block_grid, dense = state.overlap_a, state.block_grid, state.dense
    T, lags, n_blocks = run.n_frames, pairs.lags, pairs.n_blocks
    n_mobile = blocks.size
    members = np.bincount(blocks, minlength=n_blocks)
    per_block = members[:, None] * pairs.origins[None, :]
    curves = {"tmsd": pairs.tmsd / per_block, "rmsd": pairs.rmsd / per_block,
              "overlap": pairs.hits / per_block,
              "p_voronoi": (voronoi.counts() / (members[:, None] * (T - np.arange(T))))[:, lags]}
    cum = np.concatenate([np.zeros((n_blocks, 1), np.int64),
                          np.cumsum(contact_runs.present, axis=1)], axis=1)
    contact_origins = cum[:, T - lags]
    with np.errstate(divide="ignore", invalid="ignore"):
        curves["p_contact"] = np.where(contact_origins > 0,
                                       contact_runs.counts()[:, lags] / contact_origins, np.nan)
        again = pairs.contacts_again / np.where(pairs.contacts_origin > 0,
                                                pairs.contacts_origin, np.nan)
    q1 = pairs.hits.sum(axis=0)
    n_origins = pairs.origins.astype(np.float64)
    values = {"chi4": (n_origins * pairs.q2 - q1 * q1) / (n_origins ** 2 * n_mobile),
              "p_voronoi_again": pairs.same_set / (n_mobile * n_origins),
              "p_contact_again": again, "n_mobile_block": members,
              "p_contact_origins_block": contact_origins}
    for name, block_curves in curves.items():
        weights = contact_origins if name == "p_contact" else members
        values[name] = statistics.block_means(np.ones((1, n_blocks)), block_curves, weights)[0]
        values[f"{name}_block"] = block_curves
    present = contact_runs.present.sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        survival = np.where(present > 0, contact_runs.kept_next / present, np.nan)
    survival[-1:] = np.nan
    values.update(z_cycle=2.0 * present / n_mobile, phi_cycle=state.phi,
                  tmsd_cycle=state.tmsd_cycle, contact_survival_cycle=survival)
    floors = {"tmsd": correlations.precision_floor(state.largest[0], 2),
              "rmsd": correlations.precision_floor(state.largest[1], 1)}
    extra = {key: {"zero_floor": floor} for name, floor in floors.items()
             for key in (name, f"{name}_block")}
    attrs = {k: run.attrs[k] for k in ("mu", "seed", "scene") if k in run.attrs}
    attrs.update(n_mobile=n_mobile, overlap_a=overlap_a, block_grid=block_grid,
                 first_cycle=float(run.time[0]), lag_grid="banded", dense_lags=dense,
                 origin_period=state.period)
    coords = {"t": lags, "block": np.arange(n_blocks), "cycle": run.time}
    return xr.Dataset(variables(outputs.DYNAMICS_NC, values, extra, overlap_a=overlap_a),
                      coords=variables(outputs.DYNAMICS_NC, coords), attrs=attrs)
