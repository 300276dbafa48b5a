"""The trajectory store: a run's engine dumps streamed into the netCDF files of the
output contract (docs: outputs.md), and the time-averaged wall pressure.

Files and what they hold (time t in cycles = step / steps_per_cycle):

``traj.nc``
    Stroboscopic frames at gamma = 0, t = transient .. cycles (the transient is
    dropped; the frame at t = cycles closes the last cycle). The AMBER NetCDF
    trajectory convention 1.0 (https://ambermd.org/netcdf/nctraj.xhtml): 64-bit-offset
    netCDF-3 encoding (the convention forbids the HDF5 one), dims ``frame``
    (unlimited), ``atom``, ``spatial`` = 3, ``cell_spatial``, ``cell_angular``,
    ``label``; char labels ``spatial`` 'xyz', ``cell_spatial`` 'abc', ``cell_angular``
    alpha/beta/gamma; ``coordinates`` [frame, atom, spatial] unwrapped with z = 0,
    ``time`` [frame], ``cell_lengths`` / ``cell_angles`` [frame, 3] (the engine's
    simulation box, 90 degree angles). Units are the convention's, which its readers
    (MDAnalysis) require by name: angstrom and picosecond, each as the ``scale_factor``
    (the convention's and CF's) over the values stored, which are the analysis's own,
    cm and cycles (AMBER_SCALED): so nothing is rounded, and the workflow reads them
    as stored (``open_traj``). ``frame_cycle`` [frame] is the frame's cycle unscaled.
    OVITO ignores scale factors and so reads every length in cm; MDAnalysis refuses a
    scale factor on any variable but the convention's, so the extra lengths below
    (cell_origin, radius) stay cm, their units attributes say so.
    Extra variables (the convention allows any): ``cell_origin`` [frame, cell_spatial]
    (the box's lower corner, cm: read by OVITO), ``radius`` [atom] (cm), ``mass``
    [atom] (g), ``type`` [atom], ``wall`` [atom] (1 wall, 0 mobile), ``rotation``
    [frame, atom] (rad) and ``ncontacts`` [frame, atom]. Atom index = engine id - 1.
    Global attributes: the convention's (Conventions, ConventionVersion, program,
    programVersion = the workflow's git commit, title), the caller's provenance and
    protocol (REQUIRED_ATTRS), and steps_per_cycle, transient_cycles, period (s).
    The convention's own attributes are strings of at most 80 characters; the
    contract's numbers (mu, pressure, ...) stay numbers, which its readers ignore.

``traj_quarter.nc``
    The same layout, one frame at maximal strain a quarter cycle after each traj.nc
    frame of the measurement window cycles; ``time`` = t + 0.25.

``cycle_contacts.nc``, ``contacts.nc``
    Flat contact records (netCDF-4, dim ``record`` unlimited and chunked): ``i`` <
    ``j`` (atom indices), ``fn`` = |normal force incl. damping| and ``ft`` = |tangential
    force| (dyn, float64), and ``frame`` (index into traj.nc) or ``sample`` (index into
    dim ``sample``, which carries ``cycle`` and ``strain`` = gamma0 sin(2 pi cycle)).
    Records come grouped by frame / sample in increasing order. cycle_contacts.nc's
    attribute ``frames`` is the number of traj.nc frames it covers.

Extending. A store of a run extended beyond an earlier store of it may take the
earlier file's frames as they are stored (``Head``) and read only the dumps of the
cycles after them: the result is the same, value for value, as a store of every dump.

Precision. The dumps carry 12 significant digits (``format float %.12g``), which
float32 (7 digits) cannot hold: a disk's position would be rounded to ~1e-6 of the
box, the size of the displacements the dynamics analysis measures. Every real
variable is therefore float64; the convention says float, but its readers (VMD's and
OVITO's netCDF plugins read through the netCDF library, which converts on read) take
double, and the convention tells readers to be permissive.

Rotation. The engine dumps, at the end of each cycle, the mean angular velocity over
that cycle (rad/s); the rotation angle is integrated from it exactly:
theta(transient) = 0 and theta(t) = theta(t - 1) + omega_cycle(t) * T with T the cycle
period in seconds. A quarter frame adds the mean over the quarter cycle:
theta(k + 1/4) = theta(k) + omega_quarter(k) * T / 4.

Streaming and integrity. Dumps are read block by block (analysis.common.dumps) and appended
in slabs along the unlimited dimension, so memory does not grow with the run. Every
writer checks that the dumps hold exactly the frames the protocol says (steps,
atom counts, ids) and raises ``analysis.common.dumps.DumpError`` naming the file and line
otherwise. Output goes to a hidden temporary file in the target's directory, which is
flushed to disk and renamed onto the target only when complete; on any failure it is
removed, so a file under the target name is always whole.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from analysis.common import atomic
from analysis.common.dumps import DumpError, read_ave_time, read_frame, read_sequence
from analysis.common.atom_types import ATOM_TYPE_NAMES, WALL_TYPES

REQUIRED_ATTRS = ("mu", "seed", "scene", "engine", "engine_version", "config_sha256",
                  "git_commit", "pressure", "strain_amplitude", "strain_rate", "timestep",
                  "n_mobile")
PROGRAM = "frictional-disk shear workflow, analysis.store.netcdf"
CF_CONVENTIONS = "CF-1.8"  # of every file but traj.nc, whose Conventions is AMBER's
ATOM_INDEX_DOC = "atom index, 0-based: the engine's atom id - 1 (every file's i, j)"
TRAJ_FORMAT = "NETCDF3_64BIT_OFFSET"  # the AMBER convention's encoding
TRAJ_CHUNK_BYTES = 1 << 20  # float64 bytes of a per-atom variable per HDF5 chunk (compressed)
RECORD_FORMAT = "NETCDF4"  # several dims, chunked appends of large flat records
RECORD_CHUNK = 1 << 15  # records per HDF5 chunk of a record variable (256 kB float64)
# Lossless: byte shuffle and zlib level 1 halve the contact records (0.50 of the bytes
# on the default scene's contacts.nc) and read at 350 MB/s; level 4 saves 1 % more and
# reads 3x slower. traj.nc cannot: the AMBER convention is netCDF-3.
RECORD_COMPRESSION = dict(zlib=True, complevel=1, shuffle=True)
WRITE_RECORDS = 1 << 18  # records gathered before a write to the contact files
READ_RECORDS = 1 << 21  # records read at a time from a stored contact file
WRITE_FRAME_BYTES = 1 << 22  # per-atom frame data gathered before a write to traj files
ANGSTROM_PER_CM = 1e8
PICOSECONDS_PER_SECOND = 1e12
# The traj files' variables stored in the analysis's units (value) and scaled to the
# AMBER convention's by their scale_factor; time's is the cycle period in ps.
AMBER_SCALED = {"coordinates": "centimeter", "cell_lengths": "centimeter", "time": "cycle"}


# ---------------------------------------------------------------- plumbing

@contextmanager
def _atomic_dataset(out, fmt: str):
    """A netCDF4.Dataset written through ``atomic.atomic_path``: complete, with its
    digest, under ``out`` once the block completes, and nothing there if it raises."""
    with atomic.atomic_path(out) as tmp:
        ds = netCDF4.Dataset(tmp, "w", format=fmt)
        try:
            ds.set_fill_off()  # every value is written: no pre-filling with fill values
            yield ds
        except BaseException:
            _close_after_failure(ds)
            raise
        ds.close()


def _close_after_failure(ds) -> None:
    """Close ``ds`` after a failed write; on a full disk closing fails too, and the
    failure that matters is the first one."""
    if not ds.isopen():
        return
    try:
        ds.close()
    except (OSError, RuntimeError):
        pass


def _global_attrs(ds, attrs: Mapping, title: str, **extra) -> None:
    """Provenance attributes of the caller plus the file's own; refuse a file
    without the contract's attributes."""
    missing = [k for k in REQUIRED_ATTRS if k not in attrs]
    if missing:
        raise ValueError(f"attrs lacks the contract's global attribute(s): {missing}")
    values = {**extra, "title": title, **dict(attrs)}
    for key, value in values.items():
        if value is None:
            raise ValueError(f"attrs[{key!r}] is None: netCDF has no null attribute")
        ds.setncattr(key, int(value) if isinstance(value, (bool, np.bool_)) else value)


def _variable(ds, name, dtype, dims, units=None, long_name=None, scale_factor=None,
              **kwargs):
    """A new variable; with ``scale_factor``, written and read as stored (the
    library's packing off)."""
    var = ds.createVariable(name, dtype, dims, **kwargs)
    if units is not None:
        var.units = units
    if long_name is not None:
        var.long_name = long_name
    if scale_factor is not None:
        var.scale_factor = float(scale_factor)
        var.set_auto_maskandscale(False)
    return var


def open_traj(path):
    """A traj.nc or traj_quarter.nc opened lazily (xarray) with its values as stored,
    lengths in cm and time in cycles, and units attributes that say so: the scale
    factors to the AMBER convention's angstrom and picosecond left unapplied."""
    ds = xr.open_dataset(path, mask_and_scale=False)
    for name, units in AMBER_SCALED.items():
        if name in ds.variables and "scale_factor" in ds.variables[name].attrs:
            attrs = ds.variables[name].attrs
            del attrs["scale_factor"]
            attrs["units"] = units
    return ds


def open_run_file(path):
    """A per-run file of the contract opened lazily: a traj file as stored
    (``open_traj``), any other as xarray opens it."""
    return open_traj(path) if Path(path).name.startswith("traj") else xr.open_dataset(path)


def quarter_steps(steps_per_cycle: int, window: tuple[int, int]) -> range:
    """Steps of the quarter-cycle frames k P + P/4 of the window cycles k."""
    P, (w0, w1) = steps_per_cycle, window
    return range(w0 * P + P // 4, (w1 - 1) * P + P // 4 + 1, P)


def sample_steps(steps_per_cycle: int, samples_per_cycle: int,
                 window: tuple[int, int]) -> range:
    """Steps of the contact samples: the window's first to its last step inclusive,
    samples_per_cycle a cycle (W * S + 1 samples)."""
    P, (w0, w1) = steps_per_cycle, window
    if P % samples_per_cycle:
        raise ValueError(f"{P} steps per cycle are not divisible by {samples_per_cycle} "
                         "samples per cycle")
    return range(w0 * P, w1 * P + 1, P // samples_per_cycle)


# ---------------------------------------------------------------- trajectories

@dataclass(frozen=True)
class Head:
    """The frames of a run through cycle ``cycles`` as an earlier store of the run
    (``path``: its traj.nc or cycle_contacts.nc) holds them, so that a store of the
    run extended beyond them reads only the dumps of the cycles after (``path`` None,
    cycles 0: nothing)."""

    path: object
    cycles: int

    def frames(self, transient: int) -> int:
        """How many of the stored frames (t = transient, transient + 1, ...) it takes."""
        return max(0, self.cycles - transient + 1) if self.cycles else 0

    @contextmanager
    def opened(self, kind: str, n_atoms: int, steps_per_cycle: int, transient: int,
               force_frames: range | None = None, encoding: TrajEncoding | None = None,
               traj_period: int = 1):
        """The file open for reading (None if there is no head), checked to be a
        ``kind`` store of the same run layout holding the frames it gives, as the
        store it heads keeps them: a contact store with forces at the frames
        ``force_frames`` (of those it gives), a traj store in ``encoding`` on the grid of
        ``traj_period`` (1: every frame)."""
        if self.path is None or not self.frames(transient):
            yield None
            return
        with netCDF4.Dataset(self.path) as ds:
            ds.set_auto_maskandscale(False)
            frames = (_records_frames(ds) if kind != "traj" else
                      ds.dimensions["cycle" if "cycle" in ds.dimensions else "frame"].size)
            layout = (int(ds.steps_per_cycle), int(ds.transient_cycles),
                      ds.dimensions["atom"].size if kind == "traj" else n_atoms)
            if layout != (steps_per_cycle, transient, n_atoms):
                raise ValueError(f"{self.path}: stored with steps_per_cycle, "
                                 f"transient_cycles, atoms {layout}, not "
                                 f"{(steps_per_cycle, transient, n_atoms)}: it cannot head "
                                 "this run's store")
            taken = self.frames(transient)
            if frames < taken:
                raise ValueError(f"{self.path} holds {frames} frames, not the "
                                 f"{taken} through cycle {self.cycles}")
            # exact frames head any encoding (rounded as they are written); rounded ones
            # only a store rounded alike
            stored_bits = _encoding_of(ds).significant_bits if kind == "traj" else None
            if stored_bits not in (None, encoding and encoding.significant_bits):
                raise ValueError(f"{self.path} holds coordinates rounded to {stored_bits} "
                                 f"bits, which a store in {encoding} cannot take: it "
                                 "cannot head this run's store")
            stored_period = int(getattr(ds, "traj_period", 1)) if kind == "traj" else None
            if stored_period not in (None, traj_period):
                raise ValueError(f"{self.path} holds frames on the grid of period "
                                 f"{stored_period}, not {traj_period} "
                                 "(sampling.traj_period): it cannot head this run's store")
            if traj_period > 1 and stored_bits != (encoding and encoding.significant_bits):
                # its pairs' sums and held frames are of the coordinates as stored
                raise ValueError(f"{self.path} is on a period grid with coordinates at "
                                 f"{stored_bits or 52} bits, and a store on a grid goes on "
                                 f"only at the same (sampling.traj_bits): it cannot head "
                                 "this run's store")
            if kind == "contacts" and (_force_range(ds)[:taken]
                                       != force_frames[:taken]):
                raise ValueError(f"{self.path} keeps the forces of its frames "
                                 f"{_force_range(ds)[:taken]}, not {force_frames[:taken]} "
                                 f"of the {taken} it would give")
            yield ds


@dataclass(frozen=True)
class TrajEncoding:
    """How traj.nc and traj_quarter.nc are encoded (config sampling.traj_format and
    sampling.traj_bits). By default the AMBER convention's netCDF-3, which every
    trajectory reader opens. ``compressed``: netCDF-4 (HDF5), every per-frame variable
    byte-shuffled and zlib-compressed in chunks of a few frames, lossless; the
    layout, names and dtypes stay, so xarray and the netCDF library read it alike.
    ``significant_bits`` (compressed only): the coordinates keep that many bits of
    their float64 mantissa (netCDF BitRound), which compresses further and is lossy.
    The rotation is not rounded: it is integrated frame by frame, and a store that
    extends an earlier one goes on from its last stored angle, which must be exact
    for the two to agree."""

    compressed: bool = False
    significant_bits: int | None = None

    def __post_init__(self):
        if self.significant_bits is not None and not (
                self.compressed and 1 <= self.significant_bits <= 52):
            raise ValueError("significant_bits needs the compressed encoding and 1..52 "
                             f"bits, got {self.significant_bits}")

    @property
    def format(self) -> str:
        return RECORD_FORMAT if self.compressed else TRAJ_FORMAT

    def options(self, name: str, dims: tuple, n_atoms: int) -> dict:
        """createVariable's keyword arguments for the per-frame variable ``name``."""
        if not self.compressed:
            return {}
        # a chunk per spatial component: the z = 0 column then compresses to nothing
        # (0.04 against 2.2 bytes a disk a frame in chunks of whole frames)
        frames = max(1, TRAJ_CHUNK_BYTES // (8 * max(n_atoms, 1)))
        sizes = {"frame": frames if "atom" in dims else 1024, "atom": n_atoms, "spatial": 1}
        options = dict(RECORD_COMPRESSION, chunksizes=tuple(sizes.get(d, 3) for d in dims))
        if self.significant_bits and name == "coordinates":
            options.update(quantize_mode="BitRound", significant_digits=self.significant_bits)
        return options

    def stored(self, coordinates: np.ndarray) -> np.ndarray:
        """``coordinates`` (float64) as the file stores them: rounded as netCDF's
        BitRound rounds them (half an ulp of the kept bits added to the magnitude,
        then the dropped bits cleared), so that what is computed from them while they
        are written equals what is computed from them when they are read."""
        drop = 52 - (self.significant_bits or 52)
        if drop <= 0:
            return coordinates
        bits = np.ascontiguousarray(coordinates, dtype=np.float64).view(np.uint64)
        half, cleared = np.uint64(1 << (drop - 1)), ~np.uint64((1 << drop) - 1)
        return ((bits + half) & cleared).view(np.float64)


AMBER = TrajEncoding()


def _encoding_of(ds) -> TrajEncoding:
    """The TrajEncoding an open traj file was written with."""
    quantized = ds["coordinates"].quantization() if ds.data_model == RECORD_FORMAT else None
    return TrajEncoding(compressed=ds.data_model == RECORD_FORMAT,
                        significant_bits=quantized[0] if quantized else None)


def _traj_layout(ds, n_atoms: int, period: float, encoding: TrajEncoding = AMBER) -> None:
    """The AMBER dims and label variables, and the per-frame variables (float64 but
    for the integer ``ncontacts``), encoded as ``encoding`` says; ``period`` (s) scales
    time to picoseconds."""
    ds.createDimension("frame", None)
    ds.createDimension("spatial", 3)
    ds.createDimension("atom", n_atoms)
    ds.createDimension("cell_spatial", 3)
    ds.createDimension("cell_angular", 3)
    ds.createDimension("label", 5)
    _variable(ds, "spatial", "S1", ("spatial",))[:] = np.array(list("xyz"), "S1")
    _variable(ds, "cell_spatial", "S1", ("cell_spatial",))[:] = np.array(list("abc"), "S1")
    _variable(ds, "cell_angular", "S1", ("cell_angular", "label"))[:] = \
        netCDF4.stringtochar(np.array(["alpha", "beta", "gamma"], "S5"))
    ps_per_cycle = period * PICOSECONDS_PER_SECOND
    per_frame = dict(
        time=("f8", ("frame",), "picosecond", "time since the start of the shear "
              "(stored in cycles; scale_factor: the cycle period in ps)", ps_per_cycle),
        frame_cycle=("f8", ("frame",), "cycle", "the frame's time in shear cycles"),
        coordinates=("f8", ("frame", "atom", "spatial"), "angstrom",
                     "unwrapped position (z = 0; stored in cm)", ANGSTROM_PER_CM),
        cell_lengths=("f8", ("frame", "cell_spatial"), "angstrom",
                      "edges of the engine's simulation box (stored in cm)", ANGSTROM_PER_CM),
        cell_angles=("f8", ("frame", "cell_angular"), "degree", "angles of the box"),
        cell_origin=("f8", ("frame", "cell_spatial"), "centimeter",
                     "lower corner of the simulation box"),
        rotation=("f8", ("frame", "atom"), "radian",
                  "rotation angle integrated from the mean angular velocity, 0 at the "
                  "first stroboscopic frame"),
        ncontacts=("i4", ("frame", "atom"), "1", "number of contacts"),
    )
    for name, (dtype, dims, units, long_name, *scale) in per_frame.items():
        var = _variable(ds, name, dtype, dims, units, long_name, *scale,
                        **encoding.options(name, dims, n_atoms))
        if name not in ("time", "frame_cycle"):
            # CF: makes them coordinates of frame in xarray
            var.coordinates = "time frame_cycle"


def _static_variables(ds, radius, mass, atom_type, wall) -> None:
    # The atom index as a coordinate, so that every per-run file merges on it.
    index = _variable(ds, "atom", "i4", ("atom",), "1", ATOM_INDEX_DOC)
    index[:] = np.arange(len(radius), dtype=np.int32)
    _variable(ds, "radius", "f8", ("atom",), "centimeter", "disk radius")[:] = radius
    _variable(ds, "mass", "f8", ("atom",), "gram", "disk mass")[:] = mass
    var = _variable(ds, "type", "i4", ("atom",), "1", "engine atom type")
    var.flag_values = np.array(list(ATOM_TYPE_NAMES), "i4")  # the CF flags of type
    var.flag_meanings = " ".join(ATOM_TYPE_NAMES.values())
    var[:] = atom_type
    var = _variable(ds, "wall", "i1", ("atom",), "1", "1 for wall particles, 0 mobile")
    var.flag_values, var.flag_meanings = np.array([0, 1], "i1"), "mobile wall"
    var[:] = wall


class _FrameWriter:
    """Appends per-atom frames to a traj file in slabs of about WRITE_FRAME_BYTES.

    The blocks the reader yields hold one or two frames; gathered into preallocated
    slab buffers (``coordinates`` with its z column zeroed once), they reach the
    netCDF library as a few large contiguous writes instead of many small ones, and
    no per-block temporaries are made. ``flush`` writes the frames still pending."""

    def __init__(self, ds, n_atoms: int, steps_per_cycle: int):
        self.ds, self.P, self.index, self.fill = ds, steps_per_cycle, 0, 0
        cap = max(1, WRITE_FRAME_BYTES // (36 * max(n_atoms, 1)))
        self.xyz = np.zeros((cap, n_atoms, 3))
        self.rotation = np.empty((cap, n_atoms))
        self.ncontacts = np.empty((cap, n_atoms), np.int32)
        self.time = np.empty(cap)
        self.lo = np.empty((cap, 3))
        self.hi = np.empty((cap, 3))
        self.vars = {name: ds[name] for name in ("coordinates", "time", "frame_cycle",
                                                 "cell_lengths", "cell_angles",
                                                 "cell_origin", "rotation", "ncontacts")}
        for var in self.vars.values():  # plain arrays: no mask or scale handling
            var.set_auto_maskandscale(False)

    def add(self, steps, boxes, x, y, ncontacts, rotation) -> None:
        """Frames [frame, atom] (boxes [frame, xyz, lo/hi])."""
        k, done, cap = x.shape[0], 0, self.time.size
        while done < k:
            a, take = self.fill, min(k - done, cap - self.fill)
            src, dst = slice(done, done + take), slice(a, a + take)
            self.xyz[dst, :, 0] = x[src]
            self.xyz[dst, :, 1] = y[src]
            self.rotation[dst] = rotation[src]
            np.rint(ncontacts[src], out=self.ncontacts[dst], casting="unsafe")
            self.time[dst] = np.asarray(steps[done:done + take]) / self.P
            self.lo[dst] = boxes[src, :, 0]
            self.hi[dst] = boxes[src, :, 1]
            self.fill += take
            done += take
            if self.fill == cap:
                self.flush()

    def copy(self, source, frames: int, select: np.ndarray | None = None) -> np.ndarray:
        """Append the first ``frames`` frames of ``source`` (an open traj file of the
        same layout) as they are stored, a slab at a time, or of them those where
        ``select`` (frames,) is True; return the last one's rotation (zeros if none),
        which the frames after them continue from."""
        self.flush()
        taken = np.arange(frames) if select is None else np.flatnonzero(select[:frames])
        cap = self.time.size
        for a in range(0, taken.size, cap):
            chosen = taken[a:a + cap]
            where = slice(self.index + a, self.index + a + chosen.size)
            read = slice(chosen[0], chosen[-1] + 1) if select is None else chosen
            for name, var in self.vars.items():
                # frame_cycle is time as stored (a head from before it lacks it)
                var[where] = source["time" if name == "frame_cycle" else name][read]
        self.index += taken.size
        if not frames:
            return np.zeros(self.rotation.shape[1])
        return np.asarray(source["rotation"][frames - 1], dtype=np.float64)

    def flush(self) -> None:
        k = self.fill
        if not k:
            return
        v, where = self.vars, slice(self.index, self.index + k)
        v["coordinates"][where] = self.xyz[:k]
        v["time"][where] = self.time[:k]
        v["frame_cycle"][where] = self.time[:k]
        v["cell_lengths"][where] = self.hi[:k] - self.lo[:k]
        v["cell_angles"][where] = np.full((k, 3), 90.0)
        v["cell_origin"][where] = self.lo[:k]
        v["rotation"][where] = self.rotation[:k]
        v["ncontacts"][where] = self.ncontacts[:k]
        self.index, self.fill = self.index + k, 0


@dataclass(frozen=True)
class SparseTraj:
    """A traj.nc that keeps the frames of some kept cycles only (config
    sampling.traj_period): ``keep`` (n_kept,) bool, True for the cycles whose frame
    is stored, the last among them; ``series`` reads every kept cycle's frame, in
    cycle order, to the cycle's (phi, TMSD from the cycle before, changed (n,) bool),
    which the file stores on dim ``cycle`` for every kept cycle (``phi_cycle``,
    ``tmsd_cycle``, ``voronoi_changed``), and to whatever else an analysis of the
    frames needs from every one. ``series`` is made by calling it with the disks'
    radii and wall flags and ``n_frames``, the kept cycles, as
    analysis.dynamics.grid_store.GridReader; what it makes has
    ``readings(blocks, xy_of, rotation_of)``, which yields each block with the
    readings of its frames, ``variables()``, the other variables it stores and their
    attributes at the end, and ``resume(ds, cycles)``, which goes on from the first
    ``cycles`` of a file it wrote. ``period`` is recorded (attribute
    ``traj_period``)."""

    keep: np.ndarray
    series: object
    period: int


SERIES_CHUNK = 64  # kept cycles per write (and HDF5 chunk) of voronoi_changed


def _series_layout(ds, n_cycles: int, n_atoms: int) -> None:
    ds.createDimension("cycle", n_cycles)
    _variable(ds, "cycle", "f8", ("cycle",), "cycle",
              "every kept cycle, of which traj.nc's time holds some")
    _variable(ds, "phi_cycle", "f8", ("cycle",), "1", "bulk packing fraction at the cycle's start",
              **RECORD_COMPRESSION)
    _variable(ds, "tmsd_cycle", "f8", ("cycle",), "centimeter^2",
              "one-cycle TMSD of the mobile disks from the cycle's start (NaN at the last)",
              **RECORD_COMPRESSION)
    _variable(ds, "voronoi_changed", "i1", ("cycle", "atom"), "1",
              "1 where a mobile disk's radical Voronoi neighbour set differs from the "
              "cycle before's", chunksizes=(max(1, min(SERIES_CHUNK, n_cycles)), max(n_atoms, 1)),
              **RECORD_COMPRESSION)


class _SeriesWriter:
    """The per-cycle series of a SparseTraj, cycle by cycle: phi and TMSD held (16
    bytes a cycle) and written at the end, the flags written SERIES_CHUNK cycles at a
    time. ``copy`` takes a head's cycles as stored."""

    def __init__(self, ds, sparse: SparseTraj, radius, wall, first_time: int,
                 encoding: TrajEncoding):
        self.ds, self.keep, self.next, self.first = ds, sparse.keep, 0, first_time
        n_cycles, n_atoms = ds.dimensions["cycle"].size, ds.dimensions["atom"].size
        self.series = sparse.series(radius, wall, n_frames=n_cycles)
        self.encoding = encoding
        ds["cycle"][:] = first_time + np.arange(n_cycles)
        self.phi, self.tmsd = np.full(n_cycles, np.nan), np.full(n_cycles, np.nan)
        self.flags = np.zeros((SERIES_CHUNK, n_atoms), np.int8)
        self.fill = 0

    def copy(self, source, cycles: int) -> None:
        """The first ``cycles`` cycles of ``source`` (a traj file on the same grid, of
        those cycles), as stored; the series goes on from them."""
        self.phi[:cycles] = source["phi_cycle"][:cycles]
        self.tmsd[:cycles] = source["tmsd_cycle"][:cycles]
        for a in range(0, cycles, SERIES_CHUNK):
            b = min(a + SERIES_CHUNK, cycles)
            self.ds["voronoi_changed"][a:b] = source["voronoi_changed"][a:b]
        self.next = cycles
        if cycles:
            self.series.resume(source, cycles)

    def write(self, blocks, writer, steps_per_cycle: int) -> None:
        """Every frame of ``blocks`` (_FrameWriter.add's arguments) to the series, and
        to ``writer`` those the series keeps."""
        def stored_xy(block):
            return self.encoding.stored(_positions(block))
        for block, readings in self.series.readings(blocks, stored_xy, _rotations):
            for reading in readings:
                self.add(reading)
            kept = self.keep[np.asarray(block[0]) // steps_per_cycle - self.first]
            if kept.any():
                writer.add(*(np.asarray(field)[kept] for field in block))

    def add(self, reading) -> None:
        """The next cycle's (phi, TMSD from the cycle before, changed) reading."""
        phi, tmsd_before, changed = reading
        k = self.next
        self.phi[k] = phi
        if k:
            self.tmsd[k - 1] = tmsd_before
        self.flags[self.fill] = changed
        self.fill += 1
        self.next += 1
        if self.fill == SERIES_CHUNK:
            self.flush()

    def flush(self) -> None:
        if self.fill:
            start = self.next - self.fill
            self.ds["voronoi_changed"][start:self.next] = self.flags[:self.fill]
            self.fill = 0

    def close(self) -> None:
        self.flush()
        if self.next != self.phi.size:
            raise ValueError(f"the series cover {self.next} of {self.phi.size} kept cycles")
        self.ds["phi_cycle"][:] = self.phi
        self.ds["tmsd_cycle"][:] = self.tmsd
        values, attrs = self.series.variables()
        for name, (dims, value) in values.items():
            for dim, size in zip(dims, np.shape(value)):
                if dim not in self.ds.dimensions:
                    self.ds.createDimension(dim, size)
            self.ds.createVariable(name, np.asarray(value).dtype, dims,
                                   **RECORD_COMPRESSION)[:] = value
        self.ds.setncatts(attrs)


def _amber_attrs(attrs: Mapping) -> dict:
    return dict(Conventions="AMBER", ConventionVersion="1.0", program=PROGRAM,
                programVersion=str(attrs.get("git_commit", "unknown"))[:80])


def write_traj(out, initial, strobe: Sequence, *, static_columns: Mapping[str, str],
               strobe_columns: Mapping[str, str], steps_per_cycle: int, transient: int,
               cycles: int, period: float, attrs: Mapping,
               wall_types: Sequence[int] = WALL_TYPES, head: Head | None = None,
               encoding: TrajEncoding = AMBER, sparse: SparseTraj | None = None) -> None:
    """Write ``traj.nc``: the stroboscopic frames t = transient .. cycles.

    ``initial`` is the per-atom dump of the state at the start of the shear (t = 0,
    whatever its TIMESTEP), with the static columns (id, type, radius, mass, x, y,
    ncontacts); ``strobe`` the per-atom dumps of the chunks in order, holding the
    frames at steps P, 2P, ..., cycles P with columns id, x, y, ncontacts and
    omega_mean (mean angular velocity over the cycle just ended, rad/s). ``period``
    is the cycle period T in seconds. ``attrs`` are the global attributes (see
    REQUIRED_ATTRS). With ``head``, the frames through ``head.cycles`` are those of
    an earlier traj.nc of the run, taken as stored, and ``strobe`` holds the frames
    after them only. ``encoding``: see TrajEncoding. With ``sparse`` (a SparseTraj,
    compressed encoding only), only the frames it keeps are written, and the series
    of every kept cycle beside them.
    """
    if not 0 <= transient <= cycles:
        raise ValueError(f"need 0 <= transient <= cycles, got {transient}, {cycles}")
    if sparse is not None and not encoding.compressed:
        raise ValueError("a traj.nc on a period grid needs the compressed encoding")
    P = steps_per_cycle
    static = read_frame(initial, static_columns, "atom")
    col = static.columns
    n = int(static.counts[0])
    head = head or Head(None, 0)
    with _atomic_dataset(out, encoding.format) as ds, \
            head.opened("traj", n, P, transient, encoding=encoding,
                        traj_period=sparse.period if sparse else 1) as src:
        extra = {"traj_period": sparse.period} if sparse else {}
        _global_attrs(ds, attrs, "stroboscopic frames at zero strain, one per shear cycle",
                      **_amber_attrs(attrs), steps_per_cycle=P, transient_cycles=transient,
                      period=period, **extra)
        _traj_layout(ds, n, period, encoding)
        wall = np.isin(np.rint(col["type"]), wall_types)
        _static_variables(ds, col["radius"], col["mass"], np.rint(col["type"]), wall)
        writer = _FrameWriter(ds, n, P)
        series = None
        if sparse:
            _series_layout(ds, cycles - transient + 1, n)
            series = _SeriesWriter(ds, sparse, col["radius"], wall, transient, encoding)
        theta = _copy_head(writer, series, src, head, transient) if src else np.zeros(n)
        blocks = _frame_blocks(static, strobe, strobe_columns, head.cycles, transient, cycles,
                               P, period, theta)
        if series:
            series.write(blocks, writer, P)
            series.close()
        else:
            for block in blocks:
                writer.add(*block)
        writer.flush()


def _frame_blocks(static, strobe: Sequence, strobe_columns: Mapping[str, str],
                  head_cycles: int, transient: int, cycles: int, steps_per_cycle: int,
                  period: float, theta: np.ndarray):
    """The frames of traj.nc after the head's, in blocks of _FrameWriter.add's
    arguments (steps, boxes, x, y, ncontacts, rotation): the initial state ``static``
    (read_frame's) when the kept cycles start at 0, then those of the ``strobe``
    dumps, the rotation going on from ``theta``, the head's last."""
    P, col = steps_per_cycle, static.columns
    n = int(static.counts[0])
    if transient == 0 and not head_cycles:
        yield ([0], static.boxes, col["x"][None], col["y"][None], col["ncontacts"][None],
               theta[None])
    for frames in read_sequence(strobe, strobe_columns, "atom",
                                range((head_cycles + 1) * P, cycles * P + 1, P), rows=n):
        frames = frames.take(frames.steps >= transient * P)
        if not len(frames):
            continue
        k = len(frames)
        c = {name: v.reshape(k, n) for name, v in frames.columns.items()}
        rotation = c["omega_mean"] * period  # the increments, summed up in place
        rotation[frames.steps <= transient * P] = 0.0
        for i in range(1, k):  # = np.cumsum(axis=0), which strides and is 10x slower
            np.add(rotation[i - 1], rotation[i], out=rotation[i])
        rotation += theta
        theta = rotation[-1]
        yield frames.steps, frames.boxes, c["x"], c["y"], c["ncontacts"], rotation


def _positions(block) -> np.ndarray:
    """The (k, n, 2) positions of a block of _FrameWriter.add's arguments."""
    return np.stack([block[2], block[3]], axis=2)


def _rotations(block) -> np.ndarray:
    return block[5]


def _copy_head(writer, series, src, head: Head, transient: int) -> np.ndarray:
    """Copy the frames (and series) ``head`` gives from ``src``; return the rotation
    of its last cycle, which the next frame goes on from."""
    if series is None:
        return writer.copy(src, head.frames(transient))
    times = np.asarray(src["time"][:])
    stored = int(np.searchsorted(times, head.cycles, side="right"))
    if not stored or times[stored - 1] != head.cycles:
        raise ValueError(f"{head.path} holds no frame at cycle {head.cycles}, where this "
                         "store would go on from it")
    cycles = head.frames(transient)
    if src.dimensions["cycle"].size != cycles:
        raise ValueError(f"{head.path} holds the series of {src.dimensions['cycle'].size} "
                         f"kept cycles, not of the {cycles} this store would go on from")
    kept_cycles = np.rint(times[:stored] - transient).astype(np.int64)
    theta = writer.copy(src, stored, series.keep[kept_cycles])
    series.copy(src, cycles)
    return theta


def write_traj_quarter(out, quarter: Sequence, traj, *, columns: Mapping[str, str],
                       steps_per_cycle: int, window: tuple[int, int], period: float,
                       encoding: TrajEncoding = AMBER) -> None:
    """Write ``traj_quarter.nc``: a frame at maximal strain, t = k + 1/4, for every
    window cycle k = window[0] .. window[1] - 1.

    ``quarter`` are the per-atom dumps of the chunks in order (chunks outside the
    window may be absent or empty), columns id, x, y, ncontacts and omega_mean (mean
    angular velocity over the quarter cycle, rad/s). ``traj`` is the traj.nc written
    by write_traj: the rotation at t = k comes from it, and so do the static
    variables and global attributes.
    """
    P = steps_per_cycle
    steps = quarter_steps(P, window)
    with netCDF4.Dataset(traj) as src, _atomic_dataset(out, encoding.format) as ds:
        src.set_auto_maskandscale(False)
        n = src.dimensions["atom"].size
        times = src["time"][:]
        first = int(np.searchsorted(times, window[0]))
        want = np.arange(window[0], window[1], dtype=float)
        if not np.array_equal(times[first:first + want.size], want):
            raise ValueError(f"{traj} lacks stroboscopic frames t = {window[0]} .. "
                             f"{window[1] - 1} of the window (it has t = {times[0]:g} .. "
                             f"{times[-1]:g})")
        attrs = {k: src.getncattr(k) for k in src.ncattrs()}
        attrs["title"] = "frames at maximal strain, a quarter cycle after the window frames"
        ds.setncatts(attrs)
        _traj_layout(ds, n, period, encoding)
        _static_variables(ds, src["radius"][:], src["mass"][:], src["type"][:],
                          src["wall"][:])
        done, writer = 0, _FrameWriter(ds, n, P)
        for frames in read_sequence(quarter, columns, "atom", steps, rows=n):
            k = len(frames)
            c = {name: v.reshape(k, n) for name, v in frames.columns.items()}
            theta = src["rotation"][first + done:first + done + k]
            done += k
            writer.add(frames.steps, frames.boxes, c["x"], c["y"], c["ncontacts"],
                       theta + c["omega_mean"] * period / 4)
        writer.flush()


# ---------------------------------------------------------------- contacts

@dataclass(frozen=True)
class ContactFrames:
    """The contact records of the consecutive frames [start, stop) of a contact
    sequence: what the store streams from the engine's dumps and the constraint
    reduction consumes, from the dumps or from contacts.nc.

    A frame is a sample of contacts.nc (``start``, ``stop`` index its ``sample`` dim)
    or a frame of cycle_contacts.nc (traj.nc's ``frame`` dim). Per record, grouped by
    frame in increasing order: ``frame`` (its frame's index, start <= frame < stop),
    ``i`` < ``j`` (atom indices), ``fn`` (|normal force|) and ``ft`` (|tangential
    force|), dyn. A frame without records has no listed pair.
    """

    start: int
    stop: int
    frame: np.ndarray
    i: np.ndarray
    j: np.ndarray
    fn: np.ndarray
    ft: np.ndarray


def _check_pair_ids(frames, n_atoms: int) -> None:
    """Every record of a local-dump block names two different atoms of 1..n_atoms."""
    id1, id2 = frames.columns["id1"], frames.columns["id2"]
    bad = ((id1 < 1) | (id1 > n_atoms) | (id2 < 1) | (id2 > n_atoms) | (id1 == id2)
           | (id1 != np.rint(id1)) | (id2 != np.rint(id2)))
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        raise frames.error(frames.line_of(r), f"expected two different atom ids in "
                           f"1..{n_atoms}, found {id1[r]:g} and {id2[r]:g}")


def _magnitude(columns, name: str) -> np.ndarray:
    """|force| from a dump that gives it as a number (``name``) or, for an engine that
    dumps vectors (LIGGGHTS), as its in-plane components ``name`` and ``name_y``."""
    if f"{name}_y" in columns:
        return np.hypot(columns[name], columns[f"{name}_y"])
    return np.abs(columns[name])


def _contact_frames(frames, start: int) -> ContactFrames:
    """The records of a (checked) Frames block of a local dump, its frames numbered
    from ``start``."""
    c = frames.columns
    a, b = c["id1"].astype(np.int32) - 1, c["id2"].astype(np.int32) - 1
    stop = start + len(frames)
    return ContactFrames(start=start, stop=stop,
                         frame=np.repeat(np.arange(start, stop), np.diff(frames.offsets)),
                         i=np.minimum(a, b), j=np.maximum(a, b), fn=_magnitude(c, "fn"),
                         ft=_magnitude(c, "ft"))


def _iter_contacts(dumps: Sequence, steps: range, *, columns, n_atoms, initial,
                   keep_from: int, index: int = 0) -> Iterator[ContactFrames]:
    """The contact records of the frames of ``dumps`` at ``steps``, keeping those at
    steps >= keep_from (numbered from ``index``). A sequence that starts at step 0
    takes that frame from ``initial`` (the local dump at the start of the shear,
    whatever its TIMESTEP)."""
    if steps and steps[0] == 0:
        if initial is None:
            raise ValueError("the sequence starts at step 0: pass the initial contact dump")
        frame = read_frame(initial, columns, "local")
        _check_pair_ids(frame, n_atoms)
        if keep_from <= 0:
            yield _contact_frames(frame, 0)
            index = 1
        steps = steps[1:]
    for frames in read_sequence(dumps, columns, "local", steps):
        _check_pair_ids(frames, n_atoms)
        frames = frames.take(frames.steps >= keep_from)
        if len(frames):
            yield _contact_frames(frames, index)
            index += len(frames)


def iter_contact_samples(samples: Sequence, *, columns: Mapping[str, str],
                         steps_per_cycle: int, samples_per_cycle: int,
                         window: tuple[int, int], n_atoms: int,
                         initial=None) -> Iterator[ContactFrames]:
    """Stream the contact samples of the measurement window as ContactFrames (a few
    MB of dump text each, frames numbered as contacts.nc's samples), checked like
    write_contacts checks them, for a reduction that does without contacts.nc.

    ``samples`` are the local dumps of the chunks in order (chunks outside the window
    may be absent or empty), columns id1, id2, fn, ft; ``initial`` the local dump at
    the start of the shear, needed only when the window starts at cycle 0.
    """
    steps = sample_steps(steps_per_cycle, samples_per_cycle, window)
    yield from _iter_contacts(samples, steps, columns=columns, n_atoms=n_atoms,
                              initial=initial, keep_from=steps[0])


def _records_frames(ds) -> int:
    """The frames a cycle_contacts file covers (its ``frames`` attribute)."""
    if "frames" not in ds.ncattrs():
        raise ValueError(f"{ds.filepath()} has no attribute 'frames' (written before the "
                         "store could extend a file): it cannot head a store")
    return int(ds.frames)


def _stored_records(ds, frames: int) -> Iterator[ContactFrames]:
    """The records of a cycle_contacts file's first ``frames`` frames, as stored, in
    slabs of READ_RECORDS."""
    for a in range(0, ds.dimensions["record"].size, READ_RECORDS):
        frame = ds["frame"][a:a + READ_RECORDS]
        keep = int(np.searchsorted(frame, frames))
        if keep:
            part = slice(a, a + keep)
            yield ContactFrames(start=int(frame[0]), stop=int(frame[keep - 1]) + 1,
                                frame=frame[:keep], i=ds["i"][part], j=ds["j"][part],
                                fn=ds["fn"][part], ft=ds["ft"][part])
        if keep < frame.size:
            return


def _record_layout(ds, index_name: str, index_doc: str) -> None:
    """The flat record variables, chunked along the unlimited ``record`` dim.

    Appends touch one chunk at a time, so each variable's HDF5 chunk cache holds two
    chunks: the library's default (megabytes per variable) would make the memory
    grow with the file up to that size."""
    ds.createDimension("record", None)
    variables = dict(
        i=("i4", "1", "atom index of the first disk (i < j)"),
        j=("i4", "1", "atom index of the second disk"),
        fn=("f8", "dyn", "magnitude of the normal contact force, damping included"),
        ft=("f8", "dyn", "magnitude of the tangential contact force"),
    )
    variables[index_name] = ("i4", "1", index_doc)
    for name, (dtype, units, doc) in variables.items():
        var = _variable(ds, name, dtype, ("record",), units, doc,
                        chunksizes=(RECORD_CHUNK,), **RECORD_COMPRESSION)
        var.set_var_chunk_cache(size=2 * RECORD_CHUNK * np.dtype(dtype).itemsize,
                                nelems=7, preemption=1.0)


def _write_records(ds, blocks: Iterator[ContactFrames], index_name: str) -> None:
    """Append the blocks' records, gathered into writes of about WRITE_RECORDS."""
    start, pending, n_pending = 0, [], 0

    def flush():
        nonlocal start, pending, n_pending
        stop = start + n_pending
        for name in ("i", "j", "fn", "ft"):
            ds[name][start:stop] = np.concatenate([getattr(b, name) for b in pending])
        ds[index_name][start:stop] = np.concatenate([b.frame for b in pending])
        start, pending, n_pending = stop, [], 0

    for block in blocks:
        pending.append(block)
        n_pending += block.i.size
        if n_pending >= WRITE_RECORDS:
            flush()
    if pending:
        flush()


def write_cycle_contacts(out, dumps: Sequence, *, columns: Mapping[str, str],
                         steps_per_cycle: int, transient: int, cycles: int, n_atoms: int,
                         attrs: Mapping, initial=None, head: Head | None = None,
                         force_frames: range | None = None) -> None:
    """Write ``cycle_contacts.nc``: the contacts at every traj.nc frame (t =
    transient .. cycles), ``frame`` indexing traj.nc; its attribute ``frames`` says
    how many.

    ``dumps`` are the chunks' local dumps in order, with the frames at steps P, ...,
    cycles P (columns id1, id2, fn, ft); ``initial`` the local dump at the start of
    the shear, needed when transient = 0. ``head`` as for write_traj. With
    ``force_frames`` (a range of frame indices), only those frames keep their forces:
    ``fn`` and ``ft`` are NaN at the others (attributes ``force_first_frame`` and
    ``force_frames``, the first and the count; all frames by default).
    """
    P = steps_per_cycle
    head = head or Head(None, 0)
    first = 0 if transient == 0 and not head.cycles else (head.cycles + 1) * P
    steps = range(first, cycles * P + 1, P)
    frames = max(0, cycles - transient + 1)
    kept = range(frames) if force_frames is None else force_frames[:frames]
    with _atomic_dataset(out, RECORD_FORMAT) as ds, \
            head.opened("contacts", n_atoms, P, transient, kept) as src:
        _global_attrs(ds, attrs, "contacts at every stroboscopic frame of traj.nc",
                      Conventions=CF_CONVENTIONS,
                      steps_per_cycle=P, transient_cycles=transient, first_cycle=transient)
        _record_layout(ds, "frame", "index into traj.nc's frame dim (t = first_cycle + "
                                    "frame)")
        stored = head.frames(transient) if src else 0
        blocks = _iter_contacts(dumps, steps, columns=columns, n_atoms=n_atoms,
                                initial=initial, keep_from=transient * P, index=stored)
        blocks = (_forces_within(block, kept) for block in blocks)
        if src:
            blocks = itertools.chain(_stored_records(src, stored), blocks)
        _write_records(ds, blocks, "frame")
        ds.frames, ds.force_first_frame, ds.force_frames = frames, kept.start, len(kept)


def _force_range(ds) -> range:
    """The frames whose forces a stored cycle_contacts.nc keeps (a file from before
    ``force_first_frame`` keeps its first ``force_frames``)."""
    first = int(getattr(ds, "force_first_frame", 0))
    return range(first, first + int(ds.force_frames))


def _forces_within(block: ContactFrames, frames: range) -> ContactFrames:
    """The block with NaN forces at its frames outside ``frames`` (they are not kept)."""
    drop = (block.frame < frames.start) | (block.frame >= frames.stop)
    block.fn[drop] = np.nan
    block.ft[drop] = np.nan
    return block


def write_contacts(out, samples: Sequence, *, columns: Mapping[str, str],
                   steps_per_cycle: int, samples_per_cycle: int, window: tuple[int, int],
                   gamma0: float, n_atoms: int, attrs: Mapping, initial=None) -> None:
    """Write ``contacts.nc``: the intra-cycle contact samples of the measurement
    window, samples_per_cycle a cycle from its first step to its last inclusive.

    Arguments as for iter_contact_samples; ``gamma0`` is the strain amplitude.
    """
    P = steps_per_cycle
    steps = sample_steps(P, samples_per_cycle, window)
    with _atomic_dataset(out, RECORD_FORMAT) as ds:
        _global_attrs(ds, attrs, "contact samples over the measurement window",
                      Conventions=CF_CONVENTIONS,
                      steps_per_cycle=P, samples_per_cycle=samples_per_cycle,
                      window_first_cycle=window[0], window_last_cycle=window[1])
        ds.createDimension("sample", len(steps))
        cycle = np.asarray(steps) / P
        _variable(ds, "cycle", "f8", ("sample",), "cycle", "time of the sample in shear "
                  "cycles since the start of the shear")[:] = cycle
        strain = _variable(ds, "strain", "f8", ("sample",), "1",
                           "shear strain gamma0 sin(2 pi cycle)")
        strain[:] = gamma0 * np.sin(2 * np.pi * cycle)
        strain.coordinates = "cycle"  # CF: makes cycle a coordinate of sample in xarray
        _record_layout(ds, "sample", "index into the sample dim")
        _write_records(ds, _iter_contacts(samples, steps, columns=columns, n_atoms=n_atoms,
                                          initial=initial, keep_from=steps[0]), "sample")


# ---------------------------------------------------------------- wall pressure

def wall_pressure(paths: Sequence, *, steps_per_cycle: int, samples_per_cycle: int,
                  transient: int, cycles: int, column: str = "v_wall_pressure") -> float:
    """Time-averaged pressure the pack exerts on the top wall over the kept cycles
    (transient, cycles], g s^-2.

    ``paths`` are the chunks' ``fix ave/time`` files in order: each row is the mean
    over the sample interval ending at its step, rows at every P / samples_per_cycle
    steps from the first interval to step cycles P. All intervals are equally long,
    so the time average is the mean of the rows after step transient P. Raises
    DumpError when a row is missing, doubled or out of order.
    """
    every = steps_per_cycle // samples_per_cycle
    steps = range(every, cycles * steps_per_cycle + 1, every)
    total, count, pos, previous = 0.0, 0, 0, None
    for path in paths:
        row_steps, values, lines = read_ave_time(path, {"p": column})
        want = np.asarray(steps[pos:pos + row_steps.size])
        same = row_steps[:want.size] == want
        good = want.size if same.all() else int(np.argmin(same))
        if good < row_steps.size:
            expected = f"step {steps[pos + good]}" if pos + good < len(steps) else "no more rows"
            raise DumpError(path, int(lines[good]), f"expected {expected}, found a row at "
                            f"step {row_steps[good]} (the previous row was at step "
                            f"{row_steps[good - 1] if good else previous})")
        kept = row_steps > transient * steps_per_cycle
        total += float(values["p"][kept].sum())
        count += int(kept.sum())
        pos += row_steps.size
        previous = int(row_steps[-1]) if row_steps.size else previous
    if pos < len(steps):
        raise DumpError(paths[-1], None, f"expected a row at step {steps[pos]} next, the "
                        f"files end after step {previous} ({len(steps) - pos} rows missing)")
    if count == 0:
        raise ValueError("no wall-pressure rows after the transient")
    return total / count
