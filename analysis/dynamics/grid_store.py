"""What a store on a period grid (config sampling.traj_period) reads off every frame
while it writes, so that the frames it drops cost the dynamics pass nothing:

- each cycle's ``aging.CycleSeries`` reading (phi, the one-cycle TMSD, the disks whose
  neighbour set changed): the aging series and the survival function p_voronoi;
- the sums over the pairs of frames that the pass cannot make from the kept ones
  (``streaming.OriginSchedule`` parts "short", every lag of stride below the period,
  and "tail", the run's last 2 m lags): ``streaming.PositionPairs.sums``;
- the frames those pairs still hold at the end (the first 2 m, the recent origins of
  the short lags), from which a store that extends the file goes on.

The positions it is given are those the file stores (rounded as the encoding rounds
them), so that every sum equals, lag by lag, that of the pass over a store of every
frame. What it makes is written into traj.nc beside the frames
(``variables``) and read back by ``streaming.stored_pairs`` and ``resume``.
"""

import functools

import numpy as np

from analysis.dynamics.aging import CycleSeries
from analysis.dynamics.correlations import BLOCK_GRID, spatial_blocks
from analysis.dynamics.observables import PAIR_SUMS
from analysis.dynamics.streaming import (DENSE_LAGS, OriginSchedule, PositionPairs,
                                         largest_magnitudes, stored_pairs, unlike_setting)
from analysis.dynamics.voronoi import hashed_ahead
from analysis.store.netcdf import SparseTraj
from analysis.store.run_files import frames_kept

# the sums over every disk, per lag; the others are per block and lag
PER_LAG = tuple(name for name, spec in PAIR_SUMS.items() if spec.per == "lag")


def sparse_traj(spec, cycles: int, traj_period: int, workers: int = 0,
                overlap_a: float | None = None) -> SparseTraj | None:
    """How traj.nc keeps the frames of a run's first ``cycles`` cycles at
    ``traj_period`` > 1 (``analysis.store.run_files.frames_kept``; None at 1): every
    frame read by a ``GridReader``, with ``workers`` tessellating processes, for the
    series and the sums of the pairs of frames not kept (at the self-overlap
    distance ``overlap_a``, cm)."""
    if traj_period == 1:
        return None
    if overlap_a is None:
        raise ValueError("a store on a period grid sums the self-overlap: give overlap_a")
    keep = frames_kept(cycles, spec.transient_cycles, spec.window, traj_period)
    reader = functools.partial(GridReader, period=traj_period, overlap_a=overlap_a,
                               workers=workers)
    return SparseTraj(keep, reader, traj_period)


def frames_held(n_frames: int, period: int, dense: int = DENSE_LAGS) -> int:
    """How many frames a GridReader holds at the end of a run of ``n_frames`` (traj.nc's
    ``held_*``): the first 2 ``dense`` and the origins of the short lags still to be
    paired by a longer run. At m = 16 and P = 256 about 170 of a long run."""
    schedule = OriginSchedule(n_frames, dense, period, "short")
    first = int(schedule.lags.max(initial=0))
    recent = {f for f in range(max(0, n_frames - first), n_frames)
              if schedule.last_use(f) >= n_frames}
    return len(recent | set(range(min(n_frames, 2 * dense))))


class GridReader:
    """Every frame of a run of ``n_frames`` kept cycles, in order, stored on the grid of
    ``period``: the series' reading of each, and the pairs' sums (module docstring).
    ``workers`` processes tessellate ahead (``voronoi.hashed_ahead``)."""

    def __init__(self, radius, wall, *, n_frames: int, period: int, overlap_a: float,
                 dense: int = DENSE_LAGS, block_grid: int = BLOCK_GRID, workers: int = 0):
        self.cycles = CycleSeries(radius, wall)
        self.mobile_index = np.flatnonzero(self.cycles.mobile)
        self.T, self.period, self.overlap_a = n_frames, period, overlap_a
        self.dense, self.block_grid, self.workers = dense, block_grid, workers
        self.frames = 0
        self.short = self.tail = None
        self.first = {}                 # the first 2 m frames: the tail's origins
        self.largest = np.zeros(2)

    def readings(self, blocks, xy_of, rotation_of):
        """(block, [the series' reading of each of its frames]) for each of ``blocks``
        in order: ``xy_of(block)`` its frames' (k, n, 2) positions as stored,
        ``rotation_of(block)`` their (k, n) rotations. A reading is (phi, the TMSD
        from the frame before, changed (n,) bool: the mobile disks whose neighbour set
        changed)."""
        framed = ((block, xy_of(block), rotation_of(block)) for block in blocks)
        for (block, xy, rot), labels in hashed_ahead(framed, lambda item: item[1],
                                                     self.cycles.radius, self.mobile_index,
                                                     self.workers):
            readings = []
            for xy_all, rot_all, frame_labels in zip(xy, rot, labels):
                readings.append(self._reading(xy_all, frame_labels))
                self._pair(xy_all[self.cycles.mobile], rot_all[self.cycles.mobile],
                           frame_labels)
            yield block, readings

    def _reading(self, xy_all, labels):
        phi, tmsd, changed = self.cycles.add(xy_all, labels)
        flags = np.zeros(xy_all.shape[0], dtype=bool)
        flags[self.mobile_index[changed]] = True
        return phi, tmsd, flags

    def _pair(self, xy, rot, labels) -> None:
        if self.short is None:
            self._start(spatial_blocks(xy, self.block_grid))
        self.largest = np.maximum(self.largest, largest_magnitudes(xy, rot))
        for pairs in (self.short, self.tail):
            pairs.add(self.frames, xy, rot, labels)
        if self.frames < 2 * self.dense:
            self.first[self.frames] = self.short.held.get(self.frames) or (xy, rot, labels)
        self.frames += 1

    def _start(self, blocks) -> None:
        self.short, self.tail = (
            PositionPairs(OriginSchedule(self.T, self.dense, self.period, part), blocks,
                          self.overlap_a) for part in ("short", "tail"))

    def variables(self) -> tuple[dict, dict]:
        """({name: (dims, values)}, attributes): the sums, the settings they were made
        with and the frames held, as traj.nc stores them."""
        if self.frames != self.T:
            raise ValueError(f"the pairs cover {self.frames} of {self.T} kept cycles")
        out = {}
        for part, pairs in (("short", self.short), ("tail", self.tail)):
            dim = f"{part}_lag"
            out[dim] = ((dim,), pairs.schedule.lags)
            for name, values in pairs.sums().items():
                out[f"{part}_{name}"] = ((dim,) if name in PER_LAG else ("block", dim), values)
        state = {**self.first, **self.short.held}
        held = sorted(state)
        out.update(
            held_cycle=(("held",), np.array(held, dtype=np.int64)),
            held_coordinates=(("held", "mobile", "xy"), np.stack([state[f][0] for f in held])),
            held_rotation=(("held", "mobile"), np.stack([state[f][1] for f in held])),
            held_labels=(("held", "mobile"), np.stack([state[f][2] for f in held])))
        attrs = dict(pair_overlap_a=self.overlap_a, pair_block_grid=self.block_grid,
                     pair_dense_lags=self.dense, pair_largest=self.largest,
                     pair_period=self.period)
        return out, attrs

    def resume(self, ds, frames: int) -> None:
        """Go on after the first ``frames`` kept cycles of ``ds`` (an open traj.nc on
        the same grid and settings, of a run of those cycles): its short-lag sums, and
        its held frames for the pairs still to come. The tail's sums are made anew
        for this run's length, from the held frames that end them."""
        stored = stored_pairs(ds)
        wanted = dict(overlap_a=self.overlap_a, block_grid=self.block_grid,
                      dense_lags=self.dense, period=self.period)
        name = unlike_setting(stored, wanted)
        if name:
            raise ValueError(f"{ds.filepath()}: its pairs were summed at {name} "
                             f"{stored.settings[name]:g}, this store's at {wanted[name]:g}: "
                             "it cannot head this store")
        held = {int(f): (xy, rot, labels) for f, xy, rot, labels in zip(
            ds["held_cycle"][:], np.asarray(ds["held_coordinates"][:], dtype=np.float64),
            np.asarray(ds["held_rotation"][:], dtype=np.float64),
            np.asarray(ds["held_labels"][:], dtype=np.uint64))}
        if any(f not in held for f in range(min(frames, 2 * self.dense))) or \
                frames - 1 not in held:
            raise ValueError(f"{ds.filepath()} holds no state of its pairs at its first and "
                             f"last kept cycles")
        self._start(spatial_blocks(held[0][0], self.block_grid))
        self.short.take(stored.short)
        self.largest = stored.largest
        self.frames = frames
        self.short.held = {f: held[f] for f in held
                           if self.short.schedule.last_use(f) >= frames}
        self.tail.held = {f: held[f] for f in held if f < 2 * self.dense}
        self.first = {f: held[f] for f in held if f < 2 * self.dense}
        for k in sorted(f for f in held if f >= self.T - 2 * self.dense):
            self.tail.add(k, *held[k])               # the tail's pairs that end there
        xy, _, labels = held[frames - 1]
        self.cycles.previous = xy, labels
