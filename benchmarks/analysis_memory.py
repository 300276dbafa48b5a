"""Peak memory and wall time of the per-run dynamics and constraint analyses against
the number of frames, on synthetic run files written to disk by the project's own
netCDF layout code; the fitted scaling and its extrapolation to the paper's 9e5-frame
runs (issue 16, item 3: peak <= 4 GB for 10^4 disks and 9e5 frames).

Feeds: streaming.py's memory model of the exact analysis, the default of
    analysis.memory_gb; docs/long-runs.md and docs/cluster.md (memory at the paper's
    size).

    .venv/bin/python benchmarks/analysis_memory.py [--frames 500 1000 2000]
        [--atoms 10000] [--dir D] [--keep] [--limit-gb 20] [--breakdown T]
        [--analyses dynamics banded reduction constraints]

Per size T (frames) one directory holds
- ``traj.nc``: T stroboscopic frames (netCDF-3, frame-major, the AMBER layout of
  ``analysis.store.netcdf``: ``_traj_layout``, ``_static_variables``, ``_FrameWriter``),
- ``cycle_contacts.nc``: the contacts at every frame (``_record_layout``,
  ``_write_records``: netCDF-4, zlib, 2^15-record chunks),
- ``contacts.nc``: the intra-cycle samples of a window of W = T / 100 cycles at
  S = 100 samples a cycle, i.e. W S + 1 ~ T contact frames, laid out as
  ``write_contacts`` does.
The writers are fed arrays instead of parsed engine dumps: dump text for 10^4 atoms x
8000 frames would take longer to write and parse than the analyses take to run.

Synthetic physics, so that the analyses take their normal paths: N mobile disks
(2:1 small:big, d_s = 1 cm, d_b = 1.4 cm) on a jittered triangular lattice at the
paper's 120 cm width and packing fraction ~0.84, closed by four rows of wall disks.
Mobile disks random-walk, D = 2.5e-4 cm^2/cycle (TMSD(1) = 1e-3 cm^2, the glass
zone's one-cycle TMSD; the self-overlap decays at ~90 cycles), and rotate by a random
walk of 0.1 rad a cycle. Contacts are the Delaunay edges of the first frame (~3 per
atom, wall-wall edges dropped), each a two-state Markov chain: at the stroboscopic
frames on -> off with probability 0.02 a cycle and off -> on 0.04 (2/3 present: Z ~ 4,
~2 contacts per disk per frame, lifetime 50 cycles); in the intra-cycle samples 2e-3
and 4e-3 a sample (lifetime 5 cycles, eta_break ~ 0.2), a touching contact sliding
(|Ft| = mu |Fn|) at 1/6 of the samples. Forces |Fn| exponential, mean 1e4 dyn.

Each analysis runs in its own subprocess, as its workflow script does:
- dynamics: ``workflow/scripts/dynamics.py`` (traj.nc and cycle_contacts.nc opened and
  loaded whole, ``exact.dynamics_dataset``, ``dynamics_scalars``, written);
- reduction: ``workflow/scripts/constraint_reduction.py``'s contacts.nc branch
  (``reduction.reduce_contacts`` over the lazily opened contacts.nc);
- constraints: ``workflow/scripts/constraints.py`` (``constraints_dataset`` of the
  reduction and the lazily opened traj.nc).
Peak memory: the child's own peak resident set (VmHWM at its end, interpreter and
libraries included; the baseline after the imports is printed separately). Not
``ru_maxrss``: Linux carries the parent's high-water mark over the exec into it, so a
small child of a parent that has generated gigabytes reports the parent's peak
(``ru_maxrss`` from ``os.wait4`` is the fallback for a child killed before reporting). Wall time: the child's, imports included. A watchdog kills a child whose
resident set exceeds ``--limit-gb`` (the machine's RAM bounds the sizes), and the
size is reported as killed.

Scaling: peak and time are fitted by least squares in log-log over the sizes
(exponent), and the peak also as baseline + a T + b T^2 (the dynamics analysis holds
two (T, T) int32 arrays in the self-overlap), both extrapolated to 9e5 frames; the
constraint analysis reads only its window (the paper's: 700 cycles, 70001 samples),
so it is extrapolated to that and to 9e5 samples.

``--breakdown T`` runs ``dynamics_dataset``'s steps one by one in a child on the
size-T files, resetting the peak resident set (``/proc/self/clear_refs``) between
steps, and prints each step's peak above the memory held before it.
``banded`` is the dynamics analysis streamed on the banded lag grid
(``analysis.dynamics.streaming``, config ``analysis.lag_grid: banded``), run as the
script runs it; ``checkpointed`` the same saving its state after every block read,
with the checkpoint's size and a save's time; with ``dynamics`` beside it, their
slopes and relaxation times are printed side by side at each size. Its peak does not grow with T but for a few
(n_blocks, T) integer arrays, so it is extrapolated to 9e5 frames by the same fits.

Prints figures, asserts nothing. Default: four sizes, about 15 minutes on two cores,
~10 GB of disk at the largest size (each size's files are removed after it unless
``--keep``), peak ~12 GB.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

WIDTH = 120.0          # cm, the paper's box at 10^4 disks
D_SMALL, D_BIG = 1.0, 1.4
PHI = 0.84
D_DIFF = 2.5e-4        # cm^2 / cycle: TMSD(1) = 4 D = 1e-3 cm^2
ROT_STEP = 0.1         # rad / cycle, rms
FRAME_OFF, FRAME_ON = 0.02, 0.04      # per stroboscopic frame
SAMPLE_OFF, SAMPLE_ON = 2e-3, 4e-3    # per intra-cycle sample
SLIDE = 1 / 6
FN_MEAN = 1e4          # dyn
S = 100                # samples per cycle
MU = 0.3
OVERLAP_A = 0.3        # cm, 0.3 d_s
TRANSIENT = 1000       # traj.nc starts here (cycles)
PAPER_FRAMES = 900_000
PAPER_WINDOW = 700
BLOCK_FRAMES = 50      # frames generated at a time
ATTRS = dict(mu=MU, seed=1, scene="analysis-memory", engine="synthetic",
             engine_version="none", config_sha256="0" * 64, git_commit="bench",
             pressure=98100.0, strain_amplitude=0.05, strain_rate=0.1, timestep=8e-5)


# ------------------------------------------------------------------ synthetic run

def pack(n_mobile: int, rng):
    """Positions, radii, types and wall flags of a dense pack in four wall rows."""
    from analysis.common.atom_types import BIG, BOTTOM, SIDE, SMALL, TOP
    width = WIDTH * np.sqrt(n_mobile / 1e4)
    small = rng.permutation(np.arange(n_mobile) < round(2 * n_mobile / 3))
    mean_area = np.pi / 4 * (2 / 3 * D_SMALL ** 2 + 1 / 3 * D_BIG ** 2)
    height = n_mobile * mean_area / (PHI * width)
    a = np.sqrt(width * height / n_mobile / (np.sqrt(3) / 2))
    per_row = int(np.ceil(width / a))
    k = np.arange(n_mobile)
    row, col = divmod(k, per_row)
    x = (col + 0.5 * (row % 2) + 0.25) * a
    y = (row + 0.5) * a * np.sqrt(3) / 2
    x, y = x + rng.uniform(-0.1, 0.1, n_mobile) * a, y + rng.uniform(-0.1, 0.1, n_mobile) * a
    height = y.max() + 0.5 * a
    step = 0.85 * D_SMALL
    bottom = np.arange(-D_BIG, width + D_BIG, step)
    side = np.arange(0.0, height + D_BIG, step)
    wx = np.concatenate([bottom, bottom, np.full(side.size, -D_BIG), np.full(side.size, width + D_BIG)])
    wy = np.concatenate([np.full(bottom.size, -D_BIG), np.full(bottom.size, height + D_BIG), side, side])
    types = np.concatenate([np.where(small, SMALL, BIG), np.full(bottom.size, BOTTOM),
                            np.full(bottom.size, TOP), np.full(2 * side.size, SIDE)])
    radius = np.concatenate([np.where(small, D_SMALL / 2, D_BIG / 2), np.full(wx.size, D_SMALL / 2)])
    xy = np.column_stack([np.r_[x, wx], np.r_[y, wy]])
    wall = np.r_[np.zeros(n_mobile, bool), np.ones(wx.size, bool)]
    return xy, radius, types.astype(np.int32), wall


def contact_pairs(xy, wall):
    """Delaunay edges of the first frame (i < j), wall-wall edges dropped."""
    from scipy.spatial import Delaunay
    tri = Delaunay(xy).simplices
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [0, 2]]]), axis=1)
    e = np.unique(e, axis=0)
    return e[~(wall[e[:, 0]] & wall[e[:, 1]])].astype(np.int32)


class Markov:
    """Two-state chains, one per contact slot, stepped in vectorised blocks."""

    def __init__(self, n, off, on, rng):
        self.off, self.on, self.rng = off, on, rng
        self.state = rng.random(n) < on / (on + off)

    def steps(self, k):
        out = np.empty((k, self.state.size), bool)
        for s in range(k):
            u = self.rng.random(self.state.size)
            self.state = np.where(self.state, u >= self.off, u < self.on)
            out[s] = self.state
        return out


def records(present, pairs, first, rng, slide=None):
    """ContactFrames of the frames first .. first + len(present) - 1."""
    from analysis.store.netcdf import ContactFrames
    frame, slot = np.nonzero(present)
    n = slot.size
    fn = rng.exponential(FN_MEAN, n)
    if slide is None:
        ft = MU * fn * rng.uniform(0, 1, n)
    else:
        ft = np.where(rng.random(n) < slide, MU * fn, MU * fn * rng.uniform(0, 0.9, n))
    return ContactFrames(start=first, stop=first + len(present),
                         frame=frame.astype(np.int32) + first, i=pairs[slot, 0],
                         j=pairs[slot, 1], fn=fn, ft=ft)


def write_run(out: Path, n_mobile: int, n_frames: int, window: int, seed: int = 0):
    """traj.nc, cycle_contacts.nc and contacts.nc of a synthetic run in ``out``."""
    from analysis.store import netcdf as nc
    rng = np.random.default_rng(seed)
    xy0, radius, types, wall = pack(n_mobile, rng)
    n = xy0.shape[0]
    pairs = contact_pairs(xy0, wall)
    attrs = dict(ATTRS, n_mobile=n_mobile)
    mobile = ~wall
    lo, hi = xy0.min(axis=0) - 5, xy0.max(axis=0) + 5
    box = np.array([[lo[0], hi[0]], [lo[1], hi[1]], [-0.5, 0.5]])
    mass = np.pi * radius ** 2
    chains = Markov(len(pairs), FRAME_OFF, FRAME_ON, rng)

    def contact_blocks(sink):
        xy, theta = xy0.copy(), np.zeros(n)
        for f0 in range(0, n_frames, BLOCK_FRAMES):
            k = min(BLOCK_FRAMES, n_frames - f0)
            steps = rng.normal(0, np.sqrt(2 * D_DIFF), (k, n_mobile, 2))
            rot = rng.normal(0, ROT_STEP, (k, n_mobile))
            if f0 == 0:
                steps[0], rot[0] = 0, 0
            frames = np.broadcast_to(xy, (k, n, 2)).copy()
            frames[:, mobile] += np.cumsum(steps, axis=0)
            angles = np.broadcast_to(theta, (k, n)).copy()
            angles[:, mobile] += np.cumsum(rot, axis=0)
            xy, theta = frames[-1].copy(), angles[-1].copy()
            present = chains.steps(k)
            block = records(present, pairs, f0, rng)
            nct = np.zeros((k, n), np.int32)
            for f in range(k):
                on = pairs[present[f]]
                nct[f] = np.bincount(on.ravel(), minlength=n)
            sink.add(TRANSIENT + f0 + np.arange(k), np.broadcast_to(box, (k, 3, 2)),
                     frames[..., 0], frames[..., 1], nct, angles)
            yield block

    with nc._atomic_dataset(out / "traj.nc", nc.TRAJ_FORMAT) as ds, \
            nc._atomic_dataset(out / "cycle_contacts.nc", nc.RECORD_FORMAT) as cc:
        nc._global_attrs(ds, attrs, "stroboscopic frames at zero strain, one per shear cycle",
                         **nc._amber_attrs(attrs), steps_per_cycle=1,
                         transient_cycles=TRANSIENT, period=10.0)
        nc._traj_layout(ds, n, 10.0)
        nc._static_variables(ds, radius, mass, types, wall)
        nc._global_attrs(cc, attrs, "contacts at every stroboscopic frame of traj.nc",
                         Conventions=nc.CF_CONVENTIONS, steps_per_cycle=1,
                         transient_cycles=TRANSIENT, first_cycle=TRANSIENT)
        nc._record_layout(cc, "frame", "index into traj.nc's frame dim")
        writer = nc._FrameWriter(ds, n, 1)
        nc._write_records(cc, contact_blocks(writer), "frame")
        writer.flush()

    # contacts.nc: the window = the first `window` cycles of traj.nc, S samples a cycle
    n_samples = window * S + 1
    cycle = TRANSIENT + np.arange(n_samples) / S
    samples = Markov(len(pairs), SAMPLE_OFF, SAMPLE_ON, rng)

    def sample_blocks():
        for s0 in range(0, n_samples, S):
            k = min(S, n_samples - s0)
            yield records(samples.steps(k), pairs, s0, rng, slide=SLIDE)

    with nc._atomic_dataset(out / "contacts.nc", nc.RECORD_FORMAT) as ds:
        nc._global_attrs(ds, attrs, "contact samples over the measurement window",
                         Conventions=nc.CF_CONVENTIONS, steps_per_cycle=S,
                         samples_per_cycle=S, window_first_cycle=TRANSIENT,
                         window_last_cycle=TRANSIENT + window)
        ds.createDimension("sample", n_samples)
        nc._variable(ds, "cycle", "f8", ("sample",), "cycle", "time of the sample")[:] = cycle
        strain = nc._variable(ds, "strain", "f8", ("sample",), "1", "shear strain")
        strain[:] = 0.05 * np.sin(2 * np.pi * cycle)
        strain.coordinates = "cycle"
        nc._record_layout(ds, "sample", "index into the sample dim")
        nc._write_records(ds, sample_blocks(), "sample")
    return n, len(pairs)


# ------------------------------------------------------------------ children

def _rss_kb(field="VmRSS"):
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


def child_dynamics(d: Path):
    import xarray as xr
    from analysis.dynamics import exact, scalars
    from analysis.common.atomic import write_json, write_netcdf
    from analysis.store.identity import stamped
    from analysis.store.netcdf import open_traj
    base = _rss_kb("VmHWM")
    t = time.perf_counter()
    with open_traj(d / "traj.nc") as traj, \
            xr.open_dataset(d / "cycle_contacts.nc") as cycle_contacts:
        dataset = exact.dynamics_dataset(traj.load(), cycle_contacts.load(), OVERLAP_A)
        run = traj.attrs
    write_netcdf(stamped(dataset, run), d / "dynamics.nc")
    write_json(d / "dynamics.json", scalars.dynamics_scalars(dataset))
    return dict(baseline_kb=base, seconds=time.perf_counter() - t)


def child_reduction(d: Path):
    import xarray as xr
    from analysis.constraints import reduction
    from analysis.common.contact_states import EPS
    from analysis.common.atomic import write_netcdf
    from analysis.store.netcdf import open_traj
    base = _rss_kb("VmHWM")
    t = time.perf_counter()
    with open_traj(d / "traj.nc") as traj:
        wall = traj["wall"].values.astype(bool)
    with xr.open_dataset(d / "contacts.nc") as samples:
        reduced = reduction.reduce_contacts(samples, wall, MU, S, EPS)
    write_netcdf(reduced, d / "constraints_reduced.nc")
    return dict(baseline_kb=base, seconds=time.perf_counter() - t)


def child_constraints(d: Path):
    import xarray as xr
    from analysis.constraints import reduction
    from analysis.common.atomic import write_json, write_netcdf
    from analysis.store.identity import stamped
    from analysis.store.netcdf import open_traj
    base = _rss_kb("VmHWM")
    t = time.perf_counter()
    with xr.open_dataset(d / "constraints_reduced.nc") as reduced, \
            open_traj(d / "traj.nc") as traj:
        dataset = reduction.constraints_dataset(reduced.load(), traj)
        run = traj.attrs
    write_netcdf(stamped(dataset, run), d / "constraints.nc")
    write_json(d / "constraints.json", reduction.constraints_scalars(dataset))
    return dict(baseline_kb=base, seconds=time.perf_counter() - t)


class Stages:
    """Peak resident set of each step above the resident set before it."""

    def __init__(self):
        self.rows = []

    def __call__(self, label, fn, *args, **kwargs):
        Path("/proc/self/clear_refs").write_text("5")   # reset VmHWM to the current RSS
        before, t = _rss_kb(), time.perf_counter()
        out = fn(*args, **kwargs)
        self.rows.append(dict(step=label, seconds=time.perf_counter() - t,
                              before_mb=before / 1024, peak_mb=_rss_kb("VmHWM") / 1024,
                              after_mb=_rss_kb() / 1024))
        return out


def child_breakdown(d: Path):
    """dynamics_dataset's steps one by one (same calls, same order)."""
    import xarray as xr
    from analysis.dynamics import aging
    from analysis.dynamics import correlations as c
    from analysis.store.netcdf import open_traj
    st = Stages()
    traj = st("open + load traj.nc", lambda: open_traj(d / "traj.nc").load())
    cyc = st("open + load cycle_contacts.nc",
             lambda: xr.open_dataset(d / "cycle_contacts.nc").load())
    mobile = np.asarray(traj["wall"].values) == 0
    xy = traj["coordinates"].values[:, :, :2]
    x = st("x = xy[:, mobile] (copy)", lambda: xy[:, mobile])
    rotation = st("rotation[:, mobile] (copy)", lambda: traj["rotation"].values[:, mobile])
    blocks = c.spatial_blocks(x[0])
    atom_blocks = np.zeros(mobile.size, dtype=np.int64)
    atom_blocks[mobile] = blocks
    st("msd(x) TMSD", c.msd, x, blocks)
    st("msd(rotation) RMSD", c.msd, rotation, blocks)
    st("self_overlap + chi4", c.self_overlap, x, OVERLAP_A, blocks)
    hashes = st("voronoi_hashes (T x N uint64)", c.voronoi_hashes, xy,
                traj["radius"].values, mobile)
    st("label_persistence", c.label_persistence, hashes, blocks)
    st("label_persistence returns", c.label_persistence, hashes, returns=True)

    def contact_arrays():
        ci, cj = (cyc[v].values.astype(np.int64) for v in ("i", "j"))
        keep = mobile[ci] & mobile[cj]
        return ci[keep], cj[keep], cyc["frame"].values[keep], len(x)
    contacts = st("contact records int64 + mobile mask", contact_arrays)
    st("contact_persistence", c.contact_persistence, *contacts, atom_blocks)
    st("contact_persistence returns", c.contact_persistence, *contacts, returns=True)
    # aging.cycle_series, its three parts
    st("aging: contacts_per_frame", aging.contacts_per_frame, *contacts)
    radius = traj["radius"].values
    st("aging: bulk phi, frame by frame",
       lambda: [aging.bulk_phi(f, radius, ~mobile) for f in xy])
    st("aging: one_cycle_tmsd", aging.one_cycle_tmsd, xy[:, mobile])
    return dict(stages=st.rows, records=int(cyc.sizes["record"]), frames=len(x))


def child_banded(d: Path):
    """The streamed analysis, as the dynamics script runs it for lag_grid banded."""
    from analysis.dynamics import scalars, streaming
    from analysis.common.atomic import write_json, write_netcdf
    from analysis.store.identity import stamped
    from analysis.store.netcdf import open_traj
    base = _rss_kb("VmHWM")
    t = time.perf_counter()
    dataset = streaming.dynamics_of_run(d / "traj.nc", d / "cycle_contacts.nc", OVERLAP_A,
                                        lag_grid="banded")
    with open_traj(d / "traj.nc") as traj:
        run = dict(traj.attrs)
    write_netcdf(stamped(dataset, run), d / "dynamics_banded.nc")
    write_json(d / "dynamics_banded.json", scalars.dynamics_scalars(dataset))
    return dict(baseline_kb=base, seconds=time.perf_counter() - t)


def child_checkpointed(d: Path):
    """The streamed analysis saving its state after every block of frames read (the
    workflow saves every CHECKPOINT_SECONDS): how large a checkpoint is, how long a
    save takes, and what saving adds to the peak."""
    from analysis.dynamics import streaming
    base = _rss_kb("VmHWM")
    path, saves = d / "resume.pickle", []
    save = streaming.save_checkpoint

    def timed_save(*args):
        t0 = time.perf_counter()
        save(*args)
        saves.append((time.perf_counter() - t0, path.stat().st_size))
    streaming.save_checkpoint = timed_save
    t = time.perf_counter()
    streaming.streamed_dynamics_dataset(d / "traj.nc", d / "cycle_contacts.nc", OVERLAP_A,
                                        checkpoint=path, checkpoint_seconds=0)
    path.unlink(missing_ok=True)
    return dict(baseline_kb=base, seconds=time.perf_counter() - t, saves=len(saves),
                save_seconds=float(np.median([s for s, _ in saves])) if saves else 0.0,
                checkpoint_mb=saves[-1][1] / 2 ** 20 if saves else 0.0)


CHILDREN = dict(dynamics=child_dynamics, reduction=child_reduction,
                constraints=child_constraints, breakdown=child_breakdown,
                banded=child_banded, checkpointed=child_checkpointed)


def scalar_agreement(d: Path) -> list:
    """(name, exact, banded) for the slopes and relaxation times of the two analyses."""
    exact = json.loads((d / "dynamics.json").read_text()) if (d / "dynamics.json").exists() else {}
    banded = (json.loads((d / "dynamics_banded.json").read_text())
              if (d / "dynamics_banded.json").exists() else {})
    names = ("tmsd_slope", "rmsd_slope", "tmsd_1", "tau_cont", "tau_vor", "tau_qs", "tau_tmsd")
    return [(n, exact.get(n, float("nan")), banded.get(n, float("nan"))) for n in names
            if exact or banded]


# ------------------------------------------------------------------ parent

def run_child(kind: str, d: Path, limit_kb: int) -> dict:
    """Run a child; its own ru_maxrss (os.wait4), wall time, and what it reports."""
    result = d / f"{kind}.result.json"
    result.unlink(missing_ok=True)
    t = time.perf_counter()
    proc = subprocess.Popen([sys.executable, __file__, "--child", kind, str(d)],
                            stdout=sys.stderr)
    killed = []

    def watch():
        status = Path(f"/proc/{proc.pid}/status")
        while proc.returncode is None:
            try:
                rss = next(int(l.split()[1]) for l in status.read_text().splitlines()
                           if l.startswith("VmRSS:"))
            except (OSError, StopIteration):
                return
            if rss > limit_kb:
                killed.append(rss)
                os.kill(proc.pid, signal.SIGKILL)
                return
            time.sleep(0.2)

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t
    out = dict(kind=kind, maxrss_mb=usage.ru_maxrss / 1024, wall=wall,
               cpu=usage.ru_utime + usage.ru_stime, rc=proc.returncode, killed=bool(killed))
    if result.exists():
        out.update(json.loads(result.read_text()))
        # ru_maxrss also counts the parent's peak at the exec (the kernel carries the
        # old image's high-water mark over); the child's own VmHWM does not.
        out["maxrss_mb"] = out["peak_kb"] / 1024
    return out


def fit_power(x, y):
    """(exponent, prefactor) of y = A x^b by least squares in log-log."""
    b, a = np.polyfit(np.log(x), np.log(y), 1)
    return float(b), float(np.exp(a))


def report(label, sizes, rows, target, unit_name, quadratic=0):
    if not rows:
        return
    ok = [(n, r) for n, r in zip(sizes, rows) if r["rc"] == 0]
    print(f"\n{label}")
    print(f"  {unit_name:>8} {'peak RSS MB':>12} {'above base MB':>13} {'wall s':>8} {'cpu s':>8}")
    for n, r in zip(sizes, rows):
        base = r.get("baseline_kb", 0) / 1024
        state = "" if r["rc"] == 0 else ("  KILLED at the memory limit" if r["killed"]
                                         else f"  FAILED rc={r['rc']}")
        print(f"  {n:>8} {r['maxrss_mb']:>12.0f} {r['maxrss_mb'] - base:>13.0f} "
              f"{r['wall']:>8.1f} {r['cpu']:>8.1f}{state}")
    if len(ok) < 2:
        return
    n = np.array([o[0] for o in ok], float)
    peak = np.array([o[1]["maxrss_mb"] for o in ok])
    base = np.array([o[1].get("baseline_kb", 0) / 1024 for o in ok])
    wall = np.array([o[1]["wall"] for o in ok])
    bm, _ = fit_power(n, peak)
    bx, ax = fit_power(n, np.maximum(peak - base, 1.0))
    bt, at = fit_power(n, wall)
    bc, ac = fit_power(n, np.array([o[1]["cpu"] for o in ok]))
    bm2 = fit_power(n[-2:], np.maximum(peak - base, 1.0)[-2:])[0]
    bt2 = fit_power(n[-2:], wall[-2:])[0]
    print(f"  exponent, peak RSS: {bm:.2f} (all sizes); above the baseline: {bx:.2f} "
          f"(all), {bm2:.2f} (largest two); wall time: {bt:.2f} (all), {bt2:.2f} (largest two); "
          f"cpu time: {bc:.2f}")
    c1, c0 = np.polyfit(n, peak, 1)
    print(f"  linear fit: peak = {c0:.0f} MB + {c1 * 1e3:.1f} MB per 1000 {unit_name}")
    for tgt, name in target:
        mem = base.mean() + ax * tgt ** bx
        line = c0 + c1 * tgt + quadratic * tgt * tgt / 2 ** 20
        print(f"  extrapolated to {name} = {tgt:.0e}: peak {mem / 1024:.3g} GB (power law "
              f"above baseline), {line / 1024:.3g} GB (linear fit"
              + (f" + the self-overlap's two (T, T) int32 arrays, {quadratic:g} T^2 bytes"
                 if quadratic else "") + f"); wall {at * tgt ** bt / 3600:.3g} h, cpu "
              f"{ac * tgt ** bc / 3600:.3g} h")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, nargs="+", default=[500, 1000, 2000])
    parser.add_argument("--atoms", type=int, default=10_000, help="mobile disks")
    parser.add_argument("--dir", type=Path, default=None, help="scratch (default: a temp dir "
                        "beside the repository, on /work)")
    parser.add_argument("--keep", action="store_true", help="keep each size's files")
    parser.add_argument("--limit-gb", type=float, default=20.0,
                        help="kill a child whose resident set exceeds this")
    parser.add_argument("--breakdown", type=int, default=None, metavar="T",
                        help="also break the dynamics peak down by step at size T")
    parser.add_argument("--analyses", nargs="+", default=["dynamics", "banded", "reduction",
                        "constraints"], choices=["dynamics", "banded", "checkpointed",
                                                 "reduction", "constraints"],
                        help="which analyses to run (banded: the streamed dynamics; "
                        "checkpointed: it saving its state after every block)")
    parser.add_argument("--child", nargs=2, metavar=("KIND", "DIR"), help=argparse.SUPPRESS)
    opts = parser.parse_args()
    if opts.child:
        kind, d = opts.child
        d = Path(d)
        out = CHILDREN[kind](d)
        out["peak_kb"] = _rss_kb("VmHWM")   # this process image's own peak
        (d / f"{kind}.result.json").write_text(json.dumps(out))
        return

    scratch = opts.dir or Path(tempfile.mkdtemp(prefix="analysis-memory-", dir=ROOT.parent))
    scratch.mkdir(parents=True, exist_ok=True)
    limit_kb = int(opts.limit_gb * 2 ** 20)
    print(f"analysis memory benchmark: {opts.atoms} mobile disks, frames {opts.frames}, "
          f"window W = frames / {S} cycles at S = {S}; scratch {scratch}; "
          f"{os.cpu_count()} cores, numpy {np.__version__}", flush=True)
    rows = {k: [] for k in ("dynamics", "banded", "checkpointed", "reduction", "constraints")}
    extra = {}
    for T in opts.frames:
        d = scratch / f"T{T}"
        d.mkdir(exist_ok=True)
        window = max(1, T // S)
        t = time.perf_counter()
        n_atoms, n_pairs = write_run(d, opts.atoms, T, window)
        sizes = {p.name: p.stat().st_size / 2 ** 30 for p in d.glob("*.nc")}
        print(f"T = {T}: wrote {n_atoms} atoms, {n_pairs} contact slots, W = {window} in "
              f"{time.perf_counter() - t:.0f} s; " + ", ".join(
                  f"{k} {v:.2f} GB" for k, v in sorted(sizes.items())), flush=True)
        for kind in opts.analyses:
            r = run_child(kind, d, limit_kb)
            rows[kind].append(r)
            print(f"  {kind:12s} peak {r['maxrss_mb']:8.0f} MB  wall {r['wall']:7.1f} s"
                  f"  rc {r['rc']}{'  KILLED' if r['killed'] else ''}", flush=True)
        if opts.breakdown == T:
            extra["breakdown"] = (T, run_child("breakdown", d, limit_kb))
        if {"dynamics", "banded"} <= set(opts.analyses):
            extra.setdefault("agreement", []).append((T, scalar_agreement(d)))
        if not opts.keep:
            shutil.rmtree(d)

    windows = [max(1, T // S) * S + 1 for T in opts.frames]
    report("dynamics (traj.nc + cycle_contacts.nc -> dynamics.nc), against traj frames T",
           opts.frames, rows["dynamics"], [(PAPER_FRAMES, "T")], "frames", quadratic=8)
    report("dynamics streamed on the banded lag grid (lag_grid banded), against traj "
           "frames T", opts.frames, rows["banded"], [(PAPER_FRAMES, "T")], "frames")
    report("dynamics streamed, saving its state after every block of frames (a "
           "checkpoint), against traj frames T", opts.frames, rows["checkpointed"],
           [(PAPER_FRAMES, "T")], "frames")
    for T, r in zip(opts.frames, rows["checkpointed"]):
        if r["rc"] == 0:
            print(f"  T = {T}: {r['saves']} saves, median {r['save_seconds']:.2f} s, "
                  f"checkpoint {r['checkpoint_mb']:.0f} MB at the last")
    report("constraint reduction (contacts.nc -> constraints_reduced.nc), against window "
           "samples W S + 1", windows, rows["reduction"],
           [(PAPER_WINDOW * S + 1, "the paper's window, samples"),
            (PAPER_FRAMES, "samples")], "samples")
    report("constraints (constraints_reduced.nc + traj.nc -> constraints.nc), against "
           "window samples (traj.nc of T = samples - 1 frames, read lazily)", windows,
           rows["constraints"], [(PAPER_WINDOW * S + 1, "the paper's window, samples"),
                                 (PAPER_FRAMES, "samples")], "samples")
    if "breakdown" in extra:
        T, r = extra["breakdown"]
        print(f"\ndynamics_dataset step by step at T = {T} ({r.get('records', 0):.3g} "
              f"contact records): peak of each step above the RSS before it")
        for s in r.get("stages", []):
            print(f"  {s['step']:38s} before {s['before_mb']:7.0f} MB  peak +"
                  f"{s['peak_mb'] - s['before_mb']:7.0f} MB  held after {s['after_mb']:7.0f} MB"
                  f"  {s['seconds']:7.1f} s")
    for T, rows_ in extra.get("agreement", []):
        print(f"\nscalars at T = {T}, every lag and origin (exact) against the banded grid")
        for name, exact, banded in rows_:
            print(f"  {name:14s} {exact:12.5g} {banded:12.5g}")

if __name__ == "__main__":
    main()
