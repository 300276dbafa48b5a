"""Contact states and dynamic constraints (Fig. 2, Fig. 3's networks, Fig. 4,
Extended Data Figs. 3a, 3b, 5): a streaming reduction of the intra-cycle contact
samples of ``contacts.nc`` into ``constraints.nc`` and the run's scalars.

Definitions (docs/physics.md, the paper's Methods and Supplementary Information):

- State of a contact at a sample (``contact_states``): broken (Fn = 0) C = 0,
  sliding |Ft| >= mu (1 - eps) |Fn| C = 1, locked |Ft| < mu (1 - eps) |Fn| C = 2,
  eps = 1e-6. A pair absent from a sample is broken there.
- Cycle average (left Riemann sum over the S samples at phases k / S, k = 0..S-1,
  the paper's 100 equal intervals): C-bar^ij = (1/S) sum_k C^ij(k). Every C-bar^ij
  is a multiple of 1/S. The closing sample at the end of a cycle is the next cycle's
  k = 0 sample; it enters only the cycle's eta (presence at the next start). For a
  periodic signal the left sum equals the trapezoid rule on the S + 1 samples.
- Events shorter than a sample interval (a contact opening and closing between two
  samples, a slip between two samples) are invisible: the reduction sees the sampled
  history only, as the paper's 100-interval integral does.
- C-bar^i = sum_j C-bar^ij; C^pp = (1/2N) sum_i C-bar^i (the SI's definition, each
  contact's constraints shared by its two particles); C(t) = sum C^ij(t) / (number
  of touching contacts at t); C-bar = (1/S) sum_k C(k); C' = sum_k sum C^ij(k) /
  sum_k (contacts at k); Z(t) = 2 (contacts at t) / N; Z-bar = (1/S) sum_k Z(k);
  so C^pp = Z-bar C' / 2 exactly, and the SI's mean-field check is Z-bar C-bar / 2.
- eta, per cycle, over the contacts touching at the cycle's start: eta_break =
  absent at the next cycle's start; eta_slide = present then and sliding at some
  sample k of the cycle; eta_lock = present then and never sliding (they sum to 1);
  eta_break_any (the stricter reading) = absent at some sample k = 1..S-1 or at the
  next start.

Wall contacts. The network analysed is that of the N mobile particles: wall-mobile
contacts are left out of every constraint and coordination observable (Z, C-bar^ij,
C-bar^i, C^pp, C-bar, C', eta, force PDFs, percolation), as docs/physics.md asks for Z,
so that C^pp = Z-bar C' / 2 holds on one contact set and the bulk statistics are not
mixed with the wall layers'. The only exception is the rattler fraction, where a
mobile disk's wall contacts count (it is held by them).

Units: forces in dyn, time in cycles, positions in cm.
"""

from typing import Iterable

import numpy as np
import xarray as xr

from analysis.common import packing
from analysis.constraints import outputs, percolation, structure
from analysis.common.contact_states import EPS, check_mu_eps, touching_locked
from analysis.common.declarations import variables
from analysis.store.netcdf import ContactFrames

# The two strain states of Fig. 2a and Extended Data Fig. 5: gamma = 0 at phase 0,
# gamma = gamma0 at phase 1/4 (sinusoidal drive).
PHASES = (0.0, 0.25)
# Force PDFs: |F| / <|F|>_sample in bins of 0.1 up to 10 (Gaussian and exponential
# tails are below 1e-4 there; the fraction beyond is stored).
FORCE_BIN_WIDTH = 0.1
FORCE_MAX = 10.0
# PDF of C-bar^i: one bin of width 1/S centred on each multiple of 1/S up to this.
CBAR_PARTICLE_MAX = 20.0
# Records read per block when counting a contacts Dataset's samples.
_SAMPLE_COUNT_BLOCK = 1 << 22
# Records per block inside a chunk: the per-record temporaries stay in cache.
_BLOCK = 1 << 16


def _segment_counts(mask, bounds):
    """Number of True values of ``mask`` in each range bounds[k]:bounds[k+1]."""
    csum = np.zeros(mask.size + 1, dtype=np.int64)
    np.cumsum(mask, out=csum[1:])
    return csum[bounds[1:]] - csum[bounds[:-1]]


class ConstraintReducer:
    """Streaming reduction of a contact history to the constraint observables.

    Feed ``ContactFrames`` chunks in sample order (``feed``), then ``finalize`` into the
    Dataset described there. The history covers W window cycles of S samples each
    plus the closing sample: W S + 1 samples, at times ``sample_time`` (cycles)
    with phases k / S. S must be divisible by 4 (the gamma = gamma0 sample).

    Algorithm: each record kept (touching, mobile-mobile) becomes one int64,
    (pair key i N_atoms + j, global sample, locked bit), computed in cache-sized
    blocks of whole samples. Once a cycle's S samples and the next start are in,
    its records are sorted once; every per-contact quantity (samples touching,
    samples locked, presence at the start and at the next start) then follows from
    run boundaries of the sorted keys: O(R log R) for the R records of a cycle, no
    Python loop over contacts. Memory: one cycle of records (8 bytes each) plus the
    chunk, independent of W; the per-contact output grows by 10 bytes per contact
    and cycle. Integer counts are exact, so any chunking gives identical results.
    """

    def __init__(self, wall, mu, samples_per_cycle, sample_time, sample_strain=None,
                 eps=EPS):
        self.wall = np.asarray(wall).astype(bool)
        self._mobile_atom = ~self.wall
        self.n_atoms = self.wall.size
        self.mobile = np.flatnonzero(self._mobile_atom)
        self.n_mobile = self.mobile.size
        self.mu, self.eps = float(mu), float(eps)
        check_mu_eps(self.mu, self.eps)
        S = self.S = int(samples_per_cycle)
        if S < 4 or S % 4:
            raise ValueError(f"samples_per_cycle = {S}: must be a multiple of 4 so that "
                             "phase 1/4 (gamma = gamma0) is a sample")
        self.sample_time = np.asarray(sample_time, dtype=float)
        self.sample_strain = (None if sample_strain is None
                              else np.asarray(sample_strain, dtype=float))
        n = self.n_samples = self.sample_time.size
        if n < S + 1 or (n - 1) % S:
            raise ValueError(f"{n} samples is not W * {S} + 1 for a whole number W >= 1 "
                             "of cycles (closing sample included)")
        self.W = (n - 1) // S
        steps = (self.sample_time - self.sample_time[0]) * S
        if not np.allclose(steps, np.arange(n), rtol=0, atol=1e-6):
            raise ValueError(f"sample times are not spaced by 1/{S} cycle")
        self._shift = (n - 1).bit_length() + 1  # bits of the sample and the locked bit
        if self.n_atoms ** 2 >= 2 ** (63 - self._shift):
            raise ValueError(f"{self.n_atoms} atoms and {n} samples overflow the int64 "
                             "record key")
        self._quarter = S // 4

        self._next = 0  # next sample to be fed
        self._cycle = 0  # next cycle to be reduced
        self._buffer = []  # (first sample, last sample, packed records) not yet reduced
        self._n_contacts = np.zeros(n, dtype=np.int64)
        self._n_locked = np.zeros(n, dtype=np.int64)
        self._row_keys, self._row_counts = [], []
        self._particle = np.zeros((self.W, self.n_mobile), dtype=np.int64)
        # per cycle: started, broke, slid, locked, broke at any sample
        self._eta_counts = np.zeros((self.W, 5), dtype=np.int64)
        self._rattler = np.full(self.W, np.nan)
        n_bins = round(FORCE_MAX / FORCE_BIN_WIDTH)
        # [phase, (fn, ft), bin + overflow], number of samples, sum of sample means
        self._force_hist = np.zeros((len(PHASES), 2, n_bins + 1), dtype=np.int64)
        self._force_samples = np.zeros((len(PHASES), 2), dtype=np.int64)
        self._force_mean_sum = np.zeros((len(PHASES), 2))

    # ----------------------------------------------------------------- feeding
    def feed(self, chunk: ContactFrames):
        """Add the records of samples [chunk.start, chunk.stop) (a chunk's frames are
        samples); reduces every cycle completed by them. Raises ValueError on
        out-of-order or malformed input."""
        start, stop = int(chunk.start), int(chunk.stop)
        if start != self._next or not start < stop <= self.n_samples:
            raise ValueError(f"chunk [{start}, {stop}) does not continue at sample "
                             f"{self._next} of {self.n_samples}")
        sample = np.asarray(chunk.frame)
        columns = [np.asarray(chunk.i), np.asarray(chunk.j),
                   np.asarray(chunk.fn, dtype=float), np.asarray(chunk.ft, dtype=float)]
        if any(c.shape != sample.shape for c in columns):
            raise ValueError("chunk columns differ in length")
        if sample.size and (sample[0] < start or sample[-1] >= stop
                            or np.any(sample[1:] < sample[:-1])):
            raise ValueError(f"records of chunk [{start}, {stop}) are not grouped by "
                             "increasing sample inside the chunk")
        for a, b in self._blocks(sample):
            self._feed_block(sample[a:b], *(c[a:b] for c in columns))
        self._next = stop
        while self._cycle < self.W and self._next > (self._cycle + 1) * self.S:
            self._reduce_cycle()

    def _blocks(self, sample):
        """Record ranges of whole samples, about _BLOCK records each, with every
        cycle-start sample alone in its block (it closes one cycle and opens the
        next, so it is kept for both)."""
        if not sample.size:
            return []
        lo, hi = int(sample[0]), int(sample[-1])
        first_start = lo + (-lo) % self.S
        starts = np.arange(first_start, hi + 1, self.S)
        cut_samples = np.concatenate((sample[_BLOCK::_BLOCK], starts, starts + 1))
        cuts = np.unique(np.concatenate(
            ([0, sample.size], np.searchsorted(sample, cut_samples))))
        return [(a, b) for a, b in zip(cuts[:-1], cuts[1:]) if b > a]

    def _feed_block(self, sample, i, j, fn, ft):
        if i.min() < 0 or j.max() >= self.n_atoms or np.any(i >= j):
            raise ValueError("contact records need 0 <= i < j < n_atoms")
        touching, locked = touching_locked(fn, ft, self.mu, self.eps)
        keep = touching & self._mobile_atom[i] & self._mobile_atom[j]
        s_lo, s_hi = int(sample[0]), int(sample[-1])
        bounds = np.searchsorted(sample, np.arange(s_lo, s_hi + 2))
        self._n_contacts[s_lo:s_hi + 1] = _segment_counts(keep, bounds)
        self._n_locked[s_lo:s_hi + 1] = _segment_counts(keep & locked, bounds)
        self._phase_samples(s_lo, s_hi, bounds, i, j, fn, ft, touching, keep)
        packed = i.astype(np.int64)
        packed *= self.n_atoms
        packed += j
        packed <<= self._shift
        packed |= sample.astype(np.int64) << 1
        packed |= locked
        self._buffer.append((s_lo, s_hi, packed[keep]))

    def _phase_samples(self, s_lo, s_hi, bounds, i, j, fn, ft, touching, keep):
        """Force histograms at phases 0 and 1/4 and the rattler fraction at phase 0,
        for the window cycles' samples in [s_lo, s_hi] (``bounds``: their records)."""
        for p, k in enumerate((0, self._quarter)):
            first = s_lo + (k - s_lo) % self.S
            for s in range(first, min(s_hi + 1, self.W * self.S), self.S):
                a, b = bounds[s - s_lo], bounds[s - s_lo + 1]
                if k == 0:
                    t = touching[a:b]
                    self._rattler[s // self.S] = structure.rattler_fraction(
                        i[a:b][t], j[a:b][t], self.wall)
                m = keep[a:b]
                for c, force in enumerate((fn, ft)):
                    f = force[a:b][m]
                    mean = f.mean() if f.size else 0.0
                    if mean > 0:
                        n_bins = self._force_hist.shape[2] - 1
                        idx = np.minimum((f * (1.0 / (mean * FORCE_BIN_WIDTH))).astype(np.int64),
                                         n_bins)
                        self._force_hist[p, c] += np.bincount(idx, minlength=n_bins + 1)
                        self._force_samples[p, c] += 1
                        self._force_mean_sum[p, c] += mean

    def _reduce_cycle(self):
        """Reduce cycle c from its samples cS..cS+S-1 and the next start (c+1)S."""
        c, S, shift = self._cycle, self.S, self._shift
        s0, s1 = c * S, (c + 1) * S
        pieces = [v for lo, hi, v in self._buffer if hi <= s1]
        self._buffer = [piece for piece in self._buffer if piece[0] >= s1]
        v = np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.int64)
        del pieces
        v.sort()
        # consecutive records differ only in the locked bit: same pair and sample;
        # in bits above the sample: a new pair
        change = v[1:] ^ v[:-1]
        if np.any(change < 2):
            raise ValueError(f"a pair is listed twice in one sample of cycle {c}")
        first = np.flatnonzero(np.concatenate(([True], change >= (1 << shift))))
        del change
        last = np.concatenate((first[1:], [v.size])) - 1
        sample_mask = (1 << (shift - 1)) - 1
        at_start = ((v[first] >> 1) & sample_mask) == s0
        at_next = ((v[last] >> 1) & sample_mask) == s1
        n_lock = (np.add.reduceat(v & 1, first) if v.size else np.zeros(0, np.int64))
        n_lock -= at_next & (v[last] & 1).astype(bool)  # samples k < S only
        n_touch = last - first + 1 - at_next

        listed = n_touch > 0
        row_key = (v[first] >> shift)[listed]
        row_count = (n_touch + n_lock)[listed]
        self._row_keys.append(row_key)
        self._row_counts.append(row_count.astype(np.int16 if S < 16384 else np.int32))
        ri, rj = np.divmod(row_key, self.n_atoms)
        per_atom = (np.bincount(ri, weights=row_count, minlength=self.n_atoms)
                    + np.bincount(rj, weights=row_count, minlength=self.n_atoms))
        self._particle[c] = per_atom[self.mobile].astype(np.int64)

        survived = at_start & at_next
        slid = n_touch > n_lock
        self._eta_counts[c] = (
            np.count_nonzero(at_start),
            np.count_nonzero(at_start & ~at_next),
            np.count_nonzero(survived & slid),
            np.count_nonzero(survived & ~slid),
            np.count_nonzero(at_start & ~(at_next & (n_touch == S))),
        )
        self._cycle += 1

    # ------------------------------------------------------------- finalising
    def finalize(self) -> xr.Dataset:
        """The reduction as a Dataset (every sample must have been fed).

        Dims: ``contact`` (one row per contact and window cycle with C-bar^ij > 0,
        grouped by cycle, then by (i, j)), ``cycle_start`` (W), ``atom`` (the N
        mobile atoms, coordinate = atom index), ``sample`` (W S + 1), ``phase``
        (0, 0.25), ``force_bin``, ``cbar_bin``.
        Per contact: i, j, cycle (its cycle's start time), cbar (C-bar^ij).
        Per particle: cbar_particle [cycle_start, atom] (C-bar^i).
        Per cycle: eta_break, eta_slide, eta_lock, eta_break_any, n_start, z (Z-bar
        of the cycle), cbar_system (C-bar), cpp (C^pp), cprime (C'),
        cpp_mean_field (Z-bar C-bar / 2), z_phase and cbar_phase [cycle_start,
        phase] (Z and C at gamma = 0 and gamma0), rattler_fraction (at gamma = 0).
        Per sample: time, strain (if given), n_contacts, n_constraints, z_t, c_t.
        PDFs: fn_pdf, ft_pdf [phase, force_bin] (density of |F| / <|F|>_sample,
        pooled over the window's samples at that phase), fn_mean, ft_mean [phase]
        (dyn), fn_outside, ft_outside (fraction beyond FORCE_MAX);
        cbar_particle_pdf [cbar_bin] (density of C-bar^i over particles and cycles)
        and cbar_particle_outside. Dims, units and long names: ``outputs.REDUCED_NC``.
        """
        if self._next != self.n_samples:
            raise ValueError(f"only {self._next} of {self.n_samples} samples were fed")
        S, W, N = self.S, self.W, self.n_mobile
        cycle_start = self.sample_time[: W * S : S]
        keys = np.concatenate(self._row_keys)
        counts = np.concatenate(self._row_counts)
        rows_per_cycle = [k.size for k in self._row_keys]
        ri, rj = np.divmod(keys, self.n_atoms)

        n_c = self._n_contacts
        n_q = n_c + self._n_locked
        with np.errstate(invalid="ignore", divide="ignore"):
            c_t = n_q / n_c
        win_c = n_c[: W * S].reshape(W, S)
        win_q = n_q[: W * S].reshape(W, S)
        z = 2.0 * win_c.sum(axis=1) / (N * S)
        cbar_system = c_t[: W * S].reshape(W, S).mean(axis=1)
        phase_idx = np.array([round(p * S) for p in PHASES])
        started = self._eta_counts[:, 0]
        with np.errstate(invalid="ignore", divide="ignore"):
            eta = self._eta_counts[:, 1:] / started[:, None]
            cprime = win_q.sum(axis=1) / win_c.sum(axis=1)

        hist = self._force_hist
        n_forces = hist.sum(axis=2)
        with np.errstate(invalid="ignore", divide="ignore"):
            force_pdf = hist[:, :, :-1] / (n_forces[:, :, None] * FORCE_BIN_WIDTH)
            force_outside = hist[:, :, -1] / n_forces
            force_mean = self._force_mean_sum / self._force_samples
        n_force_bins = hist.shape[2] - 1

        m_max = round(CBAR_PARTICLE_MAX * S)
        cbar_hist = np.bincount(np.minimum(self._particle.ravel(), m_max + 1),
                                minlength=m_max + 2)
        n_part = self._particle.size

        values = {
            "i": ri.astype(np.int32),
            "j": rj.astype(np.int32),
            "cycle": np.repeat(cycle_start, rows_per_cycle),
            "cbar": counts / S,
            "cbar_particle": self._particle / S,
            "eta_break": eta[:, 0],
            "eta_slide": eta[:, 1],
            "eta_lock": eta[:, 2],
            "eta_break_any": eta[:, 3],
            "n_start": started,
            "z": z,
            "cbar_system": cbar_system,
            "cpp": win_q.sum(axis=1) / (N * S),
            "cprime": cprime,
            "cpp_mean_field": z * cbar_system / 2,
            "z_phase": 2.0 * win_c[:, phase_idx] / N,
            "cbar_phase": c_t[: W * S].reshape(W, S)[:, phase_idx],
            "rattler_fraction": self._rattler,
            "n_contacts": n_c,
            "n_constraints": n_q,
            "z_t": 2.0 * n_c / N,
            "c_t": c_t,
            "fn_pdf": force_pdf[:, 0],
            "ft_pdf": force_pdf[:, 1],
            "fn_mean": force_mean[:, 0],
            "ft_mean": force_mean[:, 1],
            "fn_outside": force_outside[:, 0],
            "ft_outside": force_outside[:, 1],
            "cbar_particle_pdf": cbar_hist[:-1] * S / n_part,
            "cbar_particle_outside": cbar_hist[-1] / n_part,
        }
        coords = {
            "cycle_start": cycle_start,
            "atom": self.mobile,
            "sample": np.arange(self.n_samples),
            "time": self.sample_time,
            "phase": np.array(PHASES),
            "force_bin": (np.arange(n_force_bins) + 0.5) * FORCE_BIN_WIDTH,
            "cbar_bin": np.arange(m_max + 1) / S,
        }
        if self.sample_strain is not None:
            coords["strain"] = self.sample_strain
        bin_widths = {"force_bin": {"width": FORCE_BIN_WIDTH}, "cbar_bin": {"width": 1.0 / S}}
        attrs = {
            "mu": self.mu, "eps": self.eps, "samples_per_cycle": S, "window_cycles": W,
            "n_mobile": N, "n_atoms": self.n_atoms,
            "cycle_average": "left Riemann sum over the S samples k/S, k = 0..S-1",
            "wall_contacts": "excluded from every observable except rattler_fraction",
        }
        return xr.Dataset(
            variables(outputs.REDUCED_NC, values, force_max=FORCE_MAX,
                      cbar_particle_max=CBAR_PARTICLE_MAX),
            variables(outputs.REDUCED_NC, coords, bin_widths), attrs)


def reduce_contact_chunks(chunks: Iterable[ContactFrames], wall, mu, samples_per_cycle,
                          sample_time, sample_strain=None, eps=EPS) -> xr.Dataset:
    """Streaming entry: feed every chunk through a ``ConstraintReducer`` and finalise.
    See ``ConstraintReducer.finalize`` for the Dataset."""
    reducer = ConstraintReducer(wall, mu, samples_per_cycle, sample_time, sample_strain, eps)
    for chunk in chunks:
        reducer.feed(chunk)
    return reducer.finalize()


def iter_contact_chunks(contacts: xr.Dataset, chunk_samples: int):
    """Chunks of ``chunk_samples`` whole samples of a contacts.nc Dataset (in memory or
    lazily opened: the ``sample`` column is counted block by block and each chunk's
    records are read as one slice, so memory stays bounded by the chunk)."""
    if chunk_samples < 1:
        raise ValueError("chunk_samples must be >= 1")
    n_samples = contacts.sizes["sample"]
    column = contacts["sample"]
    counts = np.zeros(n_samples, dtype=np.int64)
    for a in range(0, column.size, _SAMPLE_COUNT_BLOCK):
        block = np.asarray(column[a:a + _SAMPLE_COUNT_BLOCK].values)
        if block.min() < 0 or block.max() >= n_samples:
            raise ValueError("record sample index outside the sample dimension")
        counts += np.bincount(block, minlength=n_samples)
    offsets = np.concatenate(([0], np.cumsum(counts)))
    for s0 in range(0, n_samples, chunk_samples):
        s1 = min(s0 + chunk_samples, n_samples)
        rec = slice(int(offsets[s0]), int(offsets[s1]))
        i, j, fn, ft, sample = (contacts[name][rec].values
                                for name in ("i", "j", "fn", "ft", "sample"))
        yield ContactFrames(start=s0, stop=s1, frame=sample, i=i, j=j, fn=fn, ft=ft)


def reduce_contacts(contacts: xr.Dataset, wall, mu, samples_per_cycle, eps=EPS,
                    chunk_samples=None) -> xr.Dataset:
    """In-memory (or lazily opened) contacts.nc through the same streaming reduction,
    in chunks of ``chunk_samples`` samples (default: one cycle). The result does not
    depend on the chunking."""
    strain = contacts["strain"].values if "strain" in contacts else None
    chunks = iter_contact_chunks(contacts, chunk_samples or samples_per_cycle)
    return reduce_contact_chunks(chunks, wall, mu, samples_per_cycle,
                                 contacts["cycle"].values, strain, eps)


def constraints_dataset(reduced: xr.Dataset, traj: xr.Dataset,
                        bulk_margin=packing.BULK_MARGIN) -> xr.Dataset:
    """constraints.nc: the reduction plus, for every window cycle, the structure of
    the stroboscopic frame at its start (the traj.nc frame whose ``time`` equals
    ``cycle_start``, gamma = 0).

    Adds per cycle: ``phi`` (``packing.bulk_packing_fraction`` with ``bulk_margin``
    cm) and, per ``cluster_class`` (le1, mid, gt199), ``cluster_fraction``,
    ``cluster_xextent``, ``cluster_dimension``, ``cluster_contacts`` of the cycle's
    C-bar^ij network (``percolation.percolation_statistics``, positions of that
    frame, reference width = x-span of the mobile centres). O(W (contacts + atoms)).
    """
    cycle_start = reduced["cycle_start"].values
    times = np.asarray(traj["time"].values, dtype=float)
    frames = np.minimum(np.searchsorted(times, cycle_start - 1e-6), times.size - 1)
    if not np.allclose(times[frames], cycle_start, rtol=0, atol=1e-6):
        raise ValueError("traj.nc has no frame at the start of every window cycle")
    wall = np.asarray(traj["wall"].values).astype(bool)
    radius = traj["radius"].values
    rows = reduced["cycle"].values
    lo = np.searchsorted(rows, cycle_start, side="left")
    hi = np.searchsorted(rows, cycle_start, side="right")
    i, j, cbar = (reduced[name].values for name in ("i", "j", "cbar"))
    classes = list(percolation.CONTACT_CLASSES)
    stats = {key: np.zeros((cycle_start.size, len(classes)))
             for key in outputs.CLUSTER_STATISTICS}
    phi = np.zeros(cycle_start.size)
    for c, frame in enumerate(frames):
        xy = np.asarray(traj["coordinates"][frame].values, dtype=float)[:, :2]
        phi[c] = packing.bulk_packing_fraction(xy, radius, wall, bulk_margin)
        x = xy[~wall, 0]
        cycle_stats = percolation.percolation_statistics(
            i[lo[c]:hi[c]], j[lo[c]:hi[c]], cbar[lo[c]:hi[c]], xy, x.max() - x.min())
        for k, cls in enumerate(classes):
            for key in stats:
                stats[key][c, k] = cycle_stats[cls][key]
    stats["n_contacts"] = stats["n_contacts"].astype(np.int64)
    values = {"phi": phi} | {
        quantity.name: stats[key] for key, quantity in outputs.CLUSTER_STATISTICS.items()}
    added = variables(outputs.STRUCTURE, values, {"phi": {"bulk_margin_cm": bulk_margin}})
    return reduced.assign(added).assign_coords(
        variables(outputs.STRUCTURE, {"cluster_class": classes}))


def _nanmean(values):
    """Mean over the cycles where the value is defined (NaN if none is)."""
    x = np.asarray(values, dtype=float).ravel()
    x = x[~np.isnan(x)]
    return float(x.mean()) if x.size else float("nan")


def _ratio(a, b):
    return float(a / b) if b else float("nan")


def constraints_scalars(ds: xr.Dataset) -> dict:
    """The run's scalars declared in ``outputs.SCALARS`` (outputs.md), as plain floats.

    Window averages: zbar = 2 sum_t contacts / (N W S), cpp = sum_t constraints /
    (N W S), cprime = sum_t constraints / sum_t contacts over the W S window samples
    (integer sums, so cpp = zbar cprime / 2 to rounding and, at mu = 0, cpp = zbar / 2
    exactly); every other scalar is the mean over the window cycles of the per-cycle
    value where it is defined: cbar (C-bar), the gamma = 0 / gamma0 values from
    z_phase and cbar_phase, the eta (the mean of per-cycle probabilities, as the
    paper averages over cycles), phi, rattler_fraction and the cluster statistics.
    """
    S, W, N = (int(ds.attrs[k]) for k in ("samples_per_cycle", "window_cycles", "n_mobile"))
    n_c = int(ds["n_contacts"].values[: W * S].sum())
    n_q = int(ds["n_constraints"].values[: W * S].sum())
    out = {
        "zbar": _ratio(2 * n_c, N * W * S),
        "z_gamma0": _nanmean(ds["z_phase"].sel(phase=PHASES[0])),
        "z_gammamax": _nanmean(ds["z_phase"].sel(phase=PHASES[1])),
        "cbar": _nanmean(ds["cbar_system"]),
        "cbar_gamma0": _nanmean(ds["cbar_phase"].sel(phase=PHASES[0])),
        "cbar_gammamax": _nanmean(ds["cbar_phase"].sel(phase=PHASES[1])),
        "cpp": _ratio(n_q, N * W * S),
        "cprime": _ratio(n_q, n_c),
    }
    for name in ("phi", "rattler_fraction", "eta_break", "eta_slide", "eta_lock",
                 "eta_break_any"):
        out[name] = _nanmean(ds[name])
    for m in ("fraction", "xextent", "dimension"):
        for cls in percolation.CONTACT_CLASSES:
            out[f"cluster_{m}_{cls}"] = _nanmean(ds[f"cluster_{m}"].sel(cluster_class=cls))
    return {name: float(value) for name, value in out.items()}

