"""The dynamics analysis of a run too long to hold in memory: one pass over the frames
of traj.nc and cycle_contacts.nc, in bounded memory, on a banded lag grid.

``exact.dynamics_dataset`` averages every lag 0 .. T-1 over every time origin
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

Frames on a period grid: a store at config sampling.traj_period P reads every frame
and keeps few: the multiples of P (``frames_on_period_grid``) and those the workflow
needs for other reasons. While it reads them it sums the pairs of the lags of stride
below P and those of the run's last 2 m lags (``OriginSchedule`` parts "short" and
"tail", analysis.dynamics.grid_store), and stores the sums and every cycle's
``aging.CycleSeries`` reading beside the frames. The pass then takes the series from
the file, pairs the stored frames for the remaining lags (part "long": strides of P
and more, whose origins and ends are multiples of P) and adds the stored sums: it
gives what it gives from every frame (equal sums, lag by lag), nothing given up.

Resuming: a 9e5-frame run of 10^4 disks takes about a day on one core, longer than
many schedulers let a job run. With ``checkpoint``, the pass's whole state (the
accumulators and the frames read) is pickled there every ``checkpoint_seconds``, signed
with a key of the user's kept outside results/ (``checkpoint_key_file``), and a pass
that finds a checkpoint it signed, of the same files and settings, goes on from its
frame: the result is the one uninterrupted pass gives, bit for bit.
"""

import hashlib
import hmac
import os
import pickle
import secrets
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from analysis.common.declarations import variables
from analysis.dynamics import aging, correlations, exact, outputs
from analysis.dynamics.observables import (OBSERVABLES, PAIR_SUMS, FramePairs, StreamedRun,
                                           with_curves)
from analysis.dynamics.correlations import BLOCK_GRID, OVERLAP_A, spatial_blocks
from analysis.dynamics.voronoi import hashed_ahead
from analysis.common import digests
from analysis.common.atomic import atomic_path
from analysis.store.netcdf import open_traj
from analysis.store.run_files import check_period, frames_on_period_grid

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
SIGNATURE_BYTES = 32       # a checkpoint starts with its HMAC-SHA256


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
    (``OriginSchedule``). The grid is exact (every origin) below 2 ``dense``. It ends at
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


def short_lags(dense: int, period: int) -> tuple[np.ndarray, np.ndarray]:
    """(lags, strides) of the banded grid's lags of stride below ``period``, whatever
    the run's length: those a store on the grid of ``period`` pairs over every frame
    while it writes (part "short" of ``OriginSchedule``). None at period 1."""
    check_period(period)
    lags, strides = banded_lags(dense * period, dense)
    short = strides < period
    return lags[short], strides[short]


LAG_GRIDS = ("auto", "all", "banded")


def dynamics_of_run(traj_path, contacts_path, overlap_a: float = OVERLAP_A, *,
                    lag_grid: str = "auto", memory_gb: float = 4.0,
                    workers: int = 0, checkpoint=None) -> xr.Dataset:
    """dynamics.nc's content for a run's traj.nc and cycle_contacts.nc: on every lag
    (``exact.dynamics_dataset``, the whole run in memory) or on the banded grid
    (``streamed_dynamics_dataset``). ``lag_grid`` "auto" takes every lag when the exact
    analysis fits ``memory_gb`` (``exact_analysis_bytes``), the banded grid otherwise;
    on the banded grid ``workers`` processes tessellate ahead and the pass saves its
    state to ``checkpoint`` and resumes from it. A trajectory stored on a period grid
    (config sampling.traj_period) takes the banded grid."""
    if lag_grid not in LAG_GRIDS:
        raise ValueError(f"lag_grid must be one of {LAG_GRIDS}, got {lag_grid!r}")
    with netCDF4.Dataset(traj_path) as ds:
        need = exact_analysis_bytes(ds.dimensions["frame"].size, ds.dimensions["atom"].size)
        sparse = "cycle" in ds.dimensions
    if lag_grid == "auto":
        lag_grid = "all" if need <= memory_gb * 1e9 and not sparse else "banded"
    if lag_grid == "all" and sparse:
        raise ValueError(f"{traj_path}: frames on a period grid (sampling.traj_period) "
                         "only the banded lag grid can analyse: set analysis.lag_grid to "
                         "auto or banded")
    if lag_grid == "banded":
        dataset = streamed_dynamics_dataset(traj_path, contacts_path, overlap_a,
                                            workers=workers, checkpoint=checkpoint)
    else:
        with open_traj(traj_path) as traj, xr.open_dataset(contacts_path) as contacts:
            dataset = exact.dynamics_dataset(traj.load(), contacts.load(), overlap_a)
        dataset.attrs["lag_grid"] = "all"
    return with_aged_tmsd(dataset, traj_path)


def with_aged_tmsd(dataset: xr.Dataset, traj_path) -> xr.Dataset:
    """``dataset`` (a run's dynamics) with the aged TMSD (``aging.aged_tmsd``) read off
    the frames stored in ``traj_path``, pair by pair (a few hundred frames at most,
    whichever pass made the rest), on the dynamics' own spatial blocks."""
    with netCDF4.Dataset(traj_path) as ds:
        ds.set_auto_maskandscale(False)  # cm and cycles, as stored
        mobile = np.asarray(ds["wall"][:]) == 0
        cycles = np.rint(np.asarray(ds["time"][:])).astype(np.int64)
        coordinates = ds["coordinates"]

        def read_xy(frames):
            return np.asarray(coordinates[frames, :, :2], dtype=np.float64)[:, mobile]

        blocks = spatial_blocks(read_xy([0])[0], int(dataset.attrs["block_grid"]))
        aged = aging.aged_tmsd(read_xy, cycles, blocks, int(getattr(ds, "traj_period", 1)))
    floor = {"zero_floor": dataset["tmsd"].attrs["zero_floor"]}
    values = variables(outputs.DYNAMICS_NC, {"tmsd_aged": aged["curve"],
                                             "tmsd_aged_block": aged["block"]},
                       {"tmsd_aged": floor, "tmsd_aged_block": floor})
    coords = variables(outputs.DYNAMICS_NC, {"aged_t": aged["lag"]})
    out = dataset.assign_coords(coords).assign(values)
    out.attrs["aged_from"] = aged["start"]
    return out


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
    walls: tuple            # (top, bottom) wall masks (aging.wall_rows)
    stored: np.ndarray | None = None   # the kept cycles of the frames, if not every one
    period: int = 1


def read_statics(traj_path) -> RunStatics:
    with netCDF4.Dataset(traj_path) as ds:
        ds.set_auto_maskandscale(False)  # time in cycles, radii in cm: as stored
        time = np.asarray(ds["time"][:], dtype=np.float64)
        stored, period = None, 1
        if "cycle" in ds.dimensions:
            frame_time, time = time, np.asarray(ds["cycle"][:], dtype=np.float64)
            stored = np.rint(frame_time - time[0]).astype(np.int64)
            period = int(ds.getncattr("traj_period"))
        correlations.check_one_cycle_apart(time, str(traj_path))
        kind = ds["type"]
        walls = aging.wall_rows(kind[:], kind.getncattr("flag_values"),
                                kind.getncattr("flag_meanings"))
        return RunStatics(time.size, time, np.asarray(ds["radius"][:], dtype=np.float64),
                          np.asarray(ds["wall"][:]) == 0,
                          {k: ds.getncattr(k) for k in ds.ncattrs()}, walls, stored, period)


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


PARTS = ("all", "short", "tail", "long")


class OriginSchedule:
    """Which (origin, lag) pairs of the banded grid each frame ends, and how long an
    origin must be held for them. Every frame is an origin of the lags whose stride
    divides it, and the first 2 ``dense`` frames are origins of the lags within 2
    ``dense`` of the run's length too (only of those: more origins early in the run
    than later would weigh its start more).

    ``part`` "all" is that rule. A trajectory stored on the grid of ``period`` P splits
    it in three, whose sums add up to "all"'s: "short", the pairs of the lags of stride
    below P (``short_lags``, every such lag whatever the run's length) from origins
    the stride divides, and "tail", the pairs of the lags within 2 ``dense`` of the
    run's length that "short" does not have, are summed by the store, which reads
    every frame; "long", the rest (lags of stride P or more, origins and ends on
    multiples of P), by the pass over the stored frames."""

    def __init__(self, n_frames: int, dense: int, period: int = 1, part: str = "all"):
        if part not in PARTS:
            raise ValueError(f"part must be one of {PARTS}, got {part!r}")
        self.part = part
        if part == "short":
            self.lags, self.strides = short_lags(dense, period)
            self.tail = np.zeros(self.lags.size, dtype=bool)
        else:
            self.lags, self.strides = banded_lags(n_frames, dense)
            self.tail = self.lags >= n_frames - 2 * dense
        self.short = self.strides < period
        self.early = 0 if part in ("short", "long") else 2 * dense   # the tail's origins
        served = {"all": ~self.tail, "short": self.short, "tail": np.zeros_like(self.tail),
                  "long": ~self.tail & ~self.short}[part]
        # the longest lag a later origin serves, by the largest power of 2 dividing it
        self.reach = np.array([self.lags[served & (self.strides <= 2 ** v)].max(initial=-1)
                               for v in range(63)])

    def due(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(lag indices, origin frames) of the pairs that end at frame k."""
        origin = k - self.lags
        valid = origin >= 0
        divides = valid & (np.maximum(origin, 0) % self.strides == 0)
        if self.part == "all":
            rule = valid & (self.tail | divides)
        elif self.part == "short":
            rule = divides
        elif self.part == "tail":
            rule = valid & self.tail & ~(self.short & divides)
        else:
            rule = divides & ~self.tail & ~self.short
        due = np.flatnonzero(rule)
        return due, origin[due]

    def release(self, held: dict, k: int) -> None:
        """Forget the frames of ``held`` (frame -> data) whose last pair ended by k."""
        for frame in [f for f in held if self.last_use(f) <= k]:
            del held[frame]

    def last_use(self, frame: int) -> int:
        """The last frame that ends a pair from origin ``frame`` (below ``frame``
        itself when there is none)."""
        if frame < self.early:
            return frame + int(self.lags[-1])
        trailing_zeros = (frame & -frame).bit_length() - 1 if frame else 62
        reach = int(self.reach[min(trailing_zeros, 62)])
        return frame + reach if reach >= 0 else -1


SUMS = tuple(PAIR_SUMS)  # what a pass sums over frame pairs: traj.nc's names on a grid


class PositionPairs:
    """The sums over the pairs of a schedule that the observables' ``pair_sums`` name
    (``observables.PAIR_SUMS``, from positions, rotations and neighbour-set hashes),
    per lag (and spatial block), and the pairs each lag counted (``origins``). Each
    (origin, frame) pair is evaluated exactly, and each (block, lag)'s sum runs over
    the disks in their order whichever other lags a frame ends, so that the parts of
    a schedule add up to its whole bit for bit. The frames are held until their last
    pair."""

    def __init__(self, schedule: OriginSchedule, blocks: np.ndarray, overlap_a: float):
        self.schedule, self.blocks = schedule, blocks
        self.n_blocks = int(blocks.max()) + 1
        self.overlap_a = overlap_a
        n_lags = schedule.lags.size
        self.totals = {name: np.zeros((self.n_blocks, n_lags) if spec.per == "block"
                                      else n_lags, dtype=spec.dtype)
                       for name, spec in PAIR_SUMS.items()}
        self.held = {}                                # frame -> (xy, rot, hashes)

    def add(self, k: int, xy, rot, labels) -> None:
        """Frame k's mobile disks' positions, rotations and neighbour-set hashes."""
        self.held[k] = (xy, rot, labels.copy())
        due, frames = self.schedule.due(k)
        if due.size:
            missing = [int(f) for f in frames if int(f) not in self.held]
            if missing:
                raise ValueError(f"frame {k} pairs with frame {missing[0]}, which was not "
                                 "given (a stored trajectory lacks it)")
            pairs = FramePairs([self.held[int(f)] for f in frames], xy, rot, labels,
                               self.overlap_a)
            self.totals["origins"][due] += 1
            for observable in OBSERVABLES:
                for name, terms in observable.pair_values(pairs).items():
                    self._add(name, due, terms)
        self.schedule.release(self.held, k)

    def _add(self, name: str, due: np.ndarray, terms: np.ndarray) -> None:
        if PAIR_SUMS[name].per == "lag":
            self.totals[name][due] += terms
        elif terms.dtype == bool:
            self.totals[name][:, due] += self._block_counts(terms)
        else:
            self.totals[name][:, due] += self._block_sums(terms)

    def _bins(self, rows: int) -> np.ndarray:
        return (np.arange(rows)[:, None] * self.n_blocks + self.blocks[None, :]).ravel()

    def _block_sums(self, values: np.ndarray) -> np.ndarray:
        """(n_blocks, p) sums over each block's disks of ``values`` (p, n), in order."""
        rows = values.shape[0]
        return np.bincount(self._bins(rows), weights=values.ravel(),
                           minlength=rows * self.n_blocks).reshape(rows, -1).T

    def _block_counts(self, flags: np.ndarray) -> np.ndarray:
        rows = flags.shape[0]
        return np.bincount(self._bins(rows)[flags.ravel()],
                           minlength=rows * self.n_blocks).reshape(rows, -1).T

    def sums(self) -> dict:
        return self.totals

    def take(self, sums: dict) -> None:
        """Go on from ``sums`` (another PositionPairs' ``sums``, of the same lags)."""
        for name in SUMS:
            np.copyto(self.totals[name], sums[name], casting="same_kind")


class ContactPairs:
    """Of the pairs of a schedule, the contacts of the origin frame and those of them
    present again at the later one (p_contact_again): from the contact records, which
    hold every frame whatever traj.nc stores."""

    def __init__(self, schedule: OriginSchedule):
        self.schedule = schedule
        self.again = np.zeros(schedule.lags.size, dtype=np.int64)
        self.at_origin = np.zeros(schedule.lags.size, dtype=np.int64)
        self.held = {}                                # frame -> its contacts' ids

    def add(self, k: int, contacts: ContactSurvival) -> None:
        """Frame k, after ``contacts`` has taken its contacts."""
        self.held[k] = contacts.ids
        due, frames = self.schedule.due(k)
        for lag_index, f in zip(due, frames):
            ids0 = self.held[f]
            self.again[lag_index] += np.count_nonzero(contacts.is_present[ids0])
            self.at_origin[lag_index] += ids0.size
        self.schedule.release(self.held, k)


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
        self.pairs = self.contact_pairs = self.voronoi = self.contact_runs = None
        self.blocks = None
        self.series = None                  # aging.CycleSeries, when read off the frames
        self.phi = np.empty(n_frames)
        self.tmsd_cycle = np.full(n_frames, np.nan)
        # read off the held frames: on a period grid, NaN at the cycles it dropped
        self.moving = np.full(n_frames, np.nan)
        self.wall_height = np.full(n_frames, np.nan)
        self.held_before = None                             # (k, mobile xy) of the last
        self.largest = np.zeros(2)                          # max |x|, max |rotation|

    def _start(self, xy_all, mobile) -> None:
        self.blocks = spatial_blocks(xy_all[mobile], self.block_grid)
        n_blocks = int(self.blocks.max()) + 1
        atom_blocks = np.zeros(mobile.size, dtype=np.int64)
        atom_blocks[mobile] = self.blocks
        every_pair = OriginSchedule(self.T, self.dense)
        # on a period grid the store summed the pairs the stored frames cannot give
        positions = (every_pair if self.period == 1 else
                     OriginSchedule(self.T, self.dense, self.period, "long"))
        self.pairs = PositionPairs(positions, self.blocks, self.overlap_a)
        self.contact_pairs = ContactPairs(every_pair)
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
        self.contact_pairs.add(k, self.contact_runs)
        if frame is not None:
            xy_all, rot_all, labels = frame
            xy, rot = xy_all[mobile], rot_all[mobile]
            self.largest = np.maximum(self.largest, largest_magnitudes(xy, rot))
            self.pairs.add(k, xy, rot, labels)
            self._motion(k, xy, xy_all, run)
        self.voronoi.add(k, changed)
        self.frames += 1


    def _motion(self, k: int, xy, xy_all, run: RunStatics) -> None:
        """The wall height at frame k and the disks that moved since frame k - 1, if
        that frame was held too (``aging.moving_fraction``, ``aging.wall_height``)."""
        self.wall_height[k] = aging.wall_height(xy_all[:, 1], *run.walls)
        if self.held_before is not None and self.held_before[0] == k - 1:
            d_small = 2 * run.radius[run.mobile].min()
            self.moving[k - 1] = aging.moving_fraction(
                np.stack([self.held_before[1], xy]), d_small)[0]
        self.held_before = k, xy


def _file_identity(path) -> str:
    """A stored file's recorded digest, or its size and modification time where none
    is recorded."""
    recorded = digests.recorded(path)
    if recorded:
        return recorded
    stat = Path(path).stat()
    return f"{stat.st_size}:{stat.st_mtime_ns}"


def checkpoint_key(traj_path, contacts_path, **settings) -> dict:
    """What a checkpoint was made from: the two files, the pass's settings and the sums
    its accumulators make (a checkpoint of another list of observables is not taken)."""
    return {"traj": _file_identity(traj_path), "contacts": _file_identity(contacts_path),
            "sums": SUMS, **settings}


def checkpoint_key_file() -> Path:
    """The secret that signs this user's checkpoints, made on first use (32 random
    bytes, readable by the user alone), outside results/: whoever may write a shared
    results folder cannot forge a checkpoint the pass would unpickle."""
    base = Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share")
    path = base / "frictional-disk-shear" / "checkpoint.key"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path, digest=False) as tmp:
            tmp.write_bytes(secrets.token_bytes(32))
            tmp.chmod(0o600)
    return path


def _signature(body: bytes) -> bytes:
    return hmac.new(checkpoint_key_file().read_bytes(), body, hashlib.sha256).digest()


def save_checkpoint(path, key: dict, state: OnePass) -> None:
    """The pass's state, pickled and signed (HMAC-SHA256 with ``checkpoint_key_file``)."""
    body = pickle.dumps({"key": key, "state": state}, protocol=pickle.HIGHEST_PROTOCOL)
    with atomic_path(path, digest=False) as tmp:
        tmp.write_bytes(_signature(body) + body)


def resumed(path, key: dict) -> OnePass | None:
    """The state a checkpoint at ``path`` holds if it was made from ``key``'s files and
    settings, else None (no checkpoint, another run's or an unreadable one: the pass
    starts over, and its next save replaces it). Only a checkpoint this user's key
    signed is unpickled: a file planted in results/ is never run."""
    if path is None or not Path(path).exists():
        return None
    try:
        data = Path(path).read_bytes()
    except OSError:
        return None
    signature, body = data[:SIGNATURE_BYTES], data[SIGNATURE_BYTES:]
    if not hmac.compare_digest(signature, _signature(body)):
        return None
    try:
        saved = pickle.loads(body)
    except (EOFError, pickle.UnpicklingError, AttributeError, ImportError):
        return None
    return saved["state"] if isinstance(saved, dict) and saved.get("key") == key else None


def streamed_dynamics_dataset(traj_path, contacts_path, overlap_a: float = OVERLAP_A, *,
                              block_grid: int = BLOCK_GRID, dense: int = DENSE_LAGS,
                              workers: int = 0, checkpoint=None,
                              checkpoint_seconds: float = CHECKPOINT_SECONDS) -> xr.Dataset:
    """The content of ``dynamics.nc`` from the files, in one pass: the variables of
    ``exact.dynamics_dataset`` with ``t`` the banded lags (module docstring;
    attribute ``lag_grid`` "banded", ``dense_lags`` m). Exact at every lag where the
    exact analysis is: the survival functions, their block curves and origins, and the
    aging series; the two-time correlations are exact below 2 m lags and within 2 m
    of the run's length, and averaged over the band's origins between. A trajectory
    stored on a period grid (``RunStatics``; attribute ``origin_period``) gives the
    same, its store's sums taking the place of the frames it did not keep
    (``StoredPairs``). ``workers`` processes tessellate ahead
    (``tessellated_frames``); the result does not depend on their number. With
    ``checkpoint`` (a path), the state is saved there every ``checkpoint_seconds`` and
    a pass goes on from a checkpoint of the same files and settings; the caller
    removes it once the result is kept."""
    run = read_statics(traj_path)
    T = run.n_frames
    if T == 0:
        raise ValueError(f"{traj_path}: no frames")
    stored = checked_grid(run, traj_path, overlap_a, block_grid, dense)
    key = checkpoint_key(traj_path, contacts_path, overlap_a=overlap_a,
                         block_grid=block_grid, dense=dense)
    state = resumed(checkpoint, key) or OnePass(T, overlap_a, block_grid, dense, run.period)
    contacts = contact_keys(contacts_path, run.mobile, T, first=state.frames)
    saved = time.monotonic()
    for series, frame in cycles_of_run(traj_path, run, state, workers):
        state.add(next(contacts), series, frame, run)
        if (checkpoint and state.frames < T and state.frames % FRAMES_PER_READ == 0
                and time.monotonic() - saved >= checkpoint_seconds):
            save_checkpoint(checkpoint, key, state)
            saved = time.monotonic()
    return _dataset(run, state, stored)


def largest_magnitudes(xy: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """(max |coordinate|, max |rotation|): what the precision floors scale with."""
    return np.array([np.abs(xy).max(initial=0.0), np.abs(rot).max(initial=0.0)])


@dataclass(frozen=True)
class StoredPairs:
    """The sums a store on a period grid made while it read every frame
    (``OriginSchedule`` parts "short" and "tail", ``PositionPairs.sums``) and the
    settings they were made with: traj.nc's variables ``short_*`` (dim ``short_lag``)
    and ``tail_*`` (dim ``tail_lag``, the run's banded lags) and attributes
    ``pair_*``."""

    short_lags: np.ndarray
    short: dict
    tail_lags: np.ndarray
    tail: dict
    largest: np.ndarray
    settings: dict


PAIR_SETTINGS = ("overlap_a", "block_grid", "dense_lags", "period")


def stored_pairs(ds) -> StoredPairs:
    """The StoredPairs of an open traj.nc on a period grid."""
    def sums(part):
        return {name: np.asarray(ds[f"{part}_{name}"][:]) for name in SUMS}
    settings = {name: ds.getncattr(f"pair_{name}") for name in PAIR_SETTINGS}
    return StoredPairs(np.asarray(ds["short_lag"][:]), sums("short"),
                       np.asarray(ds["tail_lag"][:]), sums("tail"),
                       np.asarray(ds.getncattr("pair_largest"), dtype=np.float64), settings)


def unlike_setting(stored: StoredPairs, wanted: dict) -> str | None:
    """The first of ``wanted`` ({PAIR_SETTINGS name: value}) that ``stored`` was made
    at another value of, else None."""
    return next((name for name, value in wanted.items()
                 if not np.isclose(float(stored.settings[name]), value, rtol=1e-12, atol=0)),
                None)


def checked_grid(run: RunStatics, traj_path, overlap_a: float, block_grid: int,
                 dense: int) -> StoredPairs | None:
    """A trajectory on a period grid's StoredPairs, once it is clear they serve this
    pass: made with its settings, the trajectory holding every frame the rest
    of the pairs need (``frames_on_period_grid``). None for every frame."""
    if run.stored is None:
        return None
    with netCDF4.Dataset(traj_path) as ds:
        if "short_lag" not in ds.variables:
            raise ValueError(f"{traj_path} holds frames on a period grid without the sums "
                             "of the pairs its store read (a store before they were "
                             "kept): store it again")
        stored = stored_pairs(ds)
    wanted = dict(overlap_a=overlap_a, block_grid=block_grid, dense_lags=dense,
                  period=run.period)
    name = unlike_setting(stored, wanted)
    if name:
        raise ValueError(
            f"{traj_path}: its store summed the pairs of the frames it did not keep "
            f"at {name} {stored.settings[name]:g}, and this analysis asks for "
            f"{wanted[name]:g}; on a period grid "
            "(sampling.traj_period) that setting is the store's: store the run again "
            "(analysis.overlap_a is in cm times model.d_small)")
    if not (np.array_equal(stored.tail_lags, banded_lags(run.n_frames, dense)[0])
            and np.array_equal(stored.short_lags, short_lags(dense, run.period)[0])):
        raise ValueError(f"{traj_path}: its store's sums are of another run length than "
                         f"its {run.n_frames} kept cycles")
    missing = np.setdiff1d(np.flatnonzero(frames_on_period_grid(run.n_frames, run.period)),
                           run.stored)
    if missing.size:
        raise ValueError(f"{traj_path} lacks {missing.size} frames of its period-"
                         f"{run.period} grid, from the kept cycle "
                         f"{run.time[missing[0]]:g}")
    return stored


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


def all_pairs(state: OnePass, stored: StoredPairs | None) -> tuple[dict, np.ndarray]:
    """The sums over every pair of the banded grid (``PositionPairs.sums``) and the
    largest magnitudes: the pass's own, and on a period grid its store's added, lag by
    lag (a lag summed in one part only gets exact zeros from the others)."""
    sums = {name: value.copy() for name, value in state.pairs.sums().items()}
    if stored is None:
        return sums, state.largest
    schedule = state.pairs.schedule
    short = np.flatnonzero(schedule.short)
    at = np.searchsorted(stored.short_lags, schedule.lags[short])
    for name in SUMS:
        sums[name] = sums[name] + stored.tail[name]
        sums[name][..., short] += stored.short[name][..., at]
    return sums, np.maximum(state.largest, stored.largest)


def _dataset(run: RunStatics, state: OnePass, stored: StoredPairs | None = None) -> xr.Dataset:
    contact_runs, blocks = state.contact_runs, state.blocks
    overlap_a, block_grid, dense = state.overlap_a, state.block_grid, state.dense
    pairs, largest = all_pairs(state, stored)
    n_blocks, n_mobile = state.pairs.n_blocks, blocks.size
    members = np.bincount(blocks, minlength=n_blocks)
    streamed = StreamedRun(run.n_frames, state.pairs.schedule.lags, members, pairs, largest,
                           state.voronoi, contact_runs, state.contact_pairs)
    made = {"n_mobile_block": members}
    attributes = {}
    for observable in OBSERVABLES:
        made.update(observable.streamed(streamed))
        attributes.update(observable.streamed_attributes(streamed))
    values = with_curves(made)
    present = contact_runs.present.sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        survival = np.where(present > 0, contact_runs.kept_next / present, np.nan)
    survival[-1:] = np.nan
    values.update(z_cycle=2.0 * present / n_mobile, phi_cycle=state.phi,
                  tmsd_cycle=state.tmsd_cycle, contact_survival_cycle=survival,
                  moving_cycle=state.moving, wall_height_cycle=state.wall_height)
    attrs = {k: run.attrs[k] for k in ("mu", "seed", "scene") if k in run.attrs}
    attrs.update(n_mobile=n_mobile, overlap_a=overlap_a, block_grid=block_grid,
                 first_cycle=float(run.time[0]), lag_grid="banded", dense_lags=dense,
                 origin_period=state.period)
    coords = {"t": streamed.lags, "block": np.arange(n_blocks), "cycle": run.time}
    return xr.Dataset(variables(outputs.DYNAMICS_NC, values, attributes, overlap_a=overlap_a),
                      coords=variables(outputs.DYNAMICS_NC, coords), attrs=attrs)
