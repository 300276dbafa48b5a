"""What storing a run's frames on a period grid (config sampling.traj_period) costs the
store, saves on disk and changes in the dynamics analysis, measured on a finished
scene's runs through the workflow's own store (analysis.store.run_files.store_traj,
from the runs' chunk dumps) and its own pass (streaming.streamed_dynamics_dataset).

Feeds: job_resources.GRID_STORE_SERIAL, GRID_STORE_MAIN, GRID_STORE_TESSELLATION and
    GRID_DYNAMICS_CYCLE; docs/long-runs.md ("Frames on a period grid").

    .venv/bin/python benchmarks/store_period.py [--config config.yaml]
        [--periods 256] [--workers 0 1] [--bits 23] [--repeat 2]

For every run of ``--config`` whose chunk dumps are kept (the default and relaxation
scenes keep them), side by side in one process: traj.nc stored compressed with
coordinates at ``--bits`` bits, with every frame (period 1) and at each of
``--periods``, at each of ``--workers`` tessellating processes (the store rule's
threads - 1; each such file is checked to hold what the one of the first holds), and
the banded pass (m = 16, one process) over each. Printed per period, medians over
the runs: the frames kept, the file's bytes against period 1's and a disk a kept
cycle, the store's wall time against period 1's (the difference is a tessellation
and the short-lag pairs of every frame), the pass's wall time against its time over
the file of every frame, and how far the pass's result lies from that over every
frame: the variables of dynamics.nc equal bit for bit, and the largest relative
difference of the others; the same for the run's dynamics scalars (bootstrap of
``--boot`` replicates, seed 0). Times are medians of ``--repeat``, interleaved.
Prints figures, asserts nothing; the machine may be shared: the load average is
printed before and after.
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import netCDF4  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "workflow" / "lib"))

from analysis.simulate.engines import adapter  # noqa: E402
from analysis.dynamics import scalars, streaming  # noqa: E402
from analysis.store import netcdf  # noqa: E402
from shear_workflow import configuration, layout  # noqa: E402
from analysis.dynamics.grid_store import sparse_traj  # noqa: E402
from analysis.store.run_files import frames_kept, store_traj  # noqa: E402
from shear_workflow.shear_job import chunk_sources, run_cycles  # noqa: E402


def finished_runs(cfg: dict):
    """(spec, engine directory, its job manifests) of each run whose dumps are kept."""
    for run in configuration.expand_runs(cfg):
        engine_dir = ROOT / layout.engine_dir(cfg["scene"], run.mu_label, run.seed)
        manifests = sorted(str(p) for p in engine_dir.glob("shear*.json"))
        if manifests and list(engine_dir.glob("chunk*.strobe.dump.gz")):
            yield configuration.run_spec(cfg, run), engine_dir, manifests


def store(out, spec, engine_dir, manifests, engine, encoding, period, workers=0,
          overlap_a=None) -> float:
    """Store the run's traj.nc at ``period`` with ``workers``; the wall time."""
    with netCDF4.Dataset(engine_dir.parent / "traj.nc") as ds:
        attrs = {k: ds.getncattr(k) for k in netcdf.REQUIRED_ATTRS}
    start = time.perf_counter()
    cycles = run_cycles(manifests)
    store_traj(out, engine_dir / "initial_atoms.dump", chunk_sources(manifests, "strobe"),
               spec, engine, cycles, attrs, encoding,
               sparse_traj(spec, cycles, period, workers, overlap_a))
    return time.perf_counter() - start


def same_values(a: Path, b: Path) -> bool:
    """Whether two netCDF files hold the same variables with the same values."""
    with netCDF4.Dataset(a) as x, netCDF4.Dataset(b) as y:
        return x.variables.keys() == y.variables.keys() and all(
            np.array_equal(x[name][:], y[name][:], equal_nan=x[name].dtype.kind == "f")
            for name in x.variables)


def analysed(traj: Path, contacts: Path, overlap_a: float):
    """(dynamics.nc's content from the banded pass, its wall time)."""
    start = time.perf_counter()
    dataset = streaming.streamed_dynamics_dataset(traj, contacts, overlap_a)
    return dataset, time.perf_counter() - start


def relative_difference(a, b) -> float:
    """max |a - b| / max |b| over the finite values (0 where both are equal, NaN alike)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if np.array_equal(a, b, equal_nan=True):
        return 0.0
    finite = np.isfinite(a) & np.isfinite(b)
    if not np.array_equal(np.isfinite(a), np.isfinite(b)):
        return float("inf")
    scale = np.abs(b[finite]).max(initial=0.0)
    return float(np.abs(a[finite] - b[finite]).max(initial=0.0) / (scale or 1.0))


def agreement(grid, every, boot: int) -> tuple[int, int, float, int, int, float]:
    """(variables equal, variables, largest relative difference of the others; the same
    for the scalars)."""
    names = [n for n in every.data_vars]
    diffs = [relative_difference(grid[n].values, every[n].values) for n in names]
    got, want = (scalars.dynamics_scalars(d, n_boot=boot) for d in (grid, every))
    numeric = [k for k, v in want.items() if isinstance(v, (int, float, np.number))
               and not isinstance(v, bool)]
    scalar_diffs = [relative_difference(got[k], want[k]) for k in numeric]
    return (sum(d == 0 for d in diffs), len(diffs), max(diffs),
            sum(d == 0 for d in scalar_diffs), len(scalar_diffs), max(scalar_diffs))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(ROOT / "config.yaml"))
    parser.add_argument("--periods", type=int, nargs="+", default=[256])
    parser.add_argument("--workers", type=int, nargs="+", default=[0])
    parser.add_argument("--bits", type=int, default=23)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--boot", type=int, default=200)
    opts = parser.parse_args()
    cfg, _ = configuration.load(opts.config)
    encoding = netcdf.TrajEncoding(compressed=True, significant_bits=opts.bits)
    engine = adapter(cfg["engine"])
    overlap_a = cfg["analysis"]["overlap_a"] * cfg["model"]["d_small"]
    runs = list(finished_runs(cfg))
    if not runs:
        raise SystemExit(f"no run of {opts.config} with its chunk dumps kept")
    print(f"traj.nc of {len(runs)} runs of {opts.config}, {encoding}; load "
          f"{os.getloadavg()[0]:.2f}")
    variants = [(p, w) for p in opts.periods for w in opts.workers]
    rows = {v: {"kept": [], "bytes": [], "per_cycle": [], "store": [], "same": []}
            for v in variants}
    passes = {p: {"time": [], "agreement": []} for p in opts.periods}
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        for spec, engine_dir, manifests in runs:
            cycles = run_cycles(manifests)
            kept_cycles = cycles - spec.transient_cycles + 1
            contacts = engine_dir.parent / "cycle_contacts.nc"
            stores = {v: [] for v in [(1, 0), *variants]}
            pass_times = {p: [] for p in [1, *opts.periods]}
            for _ in range(opts.repeat):  # interleaved: the machine is shared
                for period, workers in stores:
                    stores[period, workers].append(store(
                        scratch / f"p{period}w{workers}.nc", spec, engine_dir, manifests,
                        engine, encoding, period, workers, overlap_a))
                results = {}
                for period in pass_times:
                    results[period], seconds = analysed(
                        scratch / f"p{period}w{opts.workers[0]}.nc"
                        if period > 1 else scratch / "p1w0.nc", contacts, overlap_a)
                    pass_times[period].append(seconds)
            base = (scratch / "p1w0.nc").stat().st_size
            with netCDF4.Dataset(scratch / "p1w0.nc") as ds:
                atoms = ds.dimensions["atom"].size
            for period, workers in variants:
                path, row = scratch / f"p{period}w{workers}.nc", rows[period, workers]
                row["kept"].append(frames_kept(cycles, spec.transient_cycles,
                                               spec.window, period).mean())
                row["bytes"].append(path.stat().st_size / base)
                row["per_cycle"].append(path.stat().st_size / (atoms * kept_cycles))
                row["store"].append(np.median(stores[period, workers])
                                    / np.median(stores[1, 0]))
                row["same"].append(same_values(path, scratch / f"p{period}w{opts.workers[0]}.nc"))
            for period in opts.periods:
                passes[period]["time"].append(np.median(pass_times[period])
                                              / np.median(pass_times[1]))
                passes[period]["agreement"].append(agreement(results[period], results[1],
                                                             opts.boot))
            print(f"  {engine_dir.parent.relative_to(ROOT)}: period 1 {base / 1e6:.1f} MB, "
                  f"store {np.median(stores[1, 0]):.2f} s, pass {np.median(pass_times[1]):.2f} s; "
                  + "; ".join(f"P = {p}: variables equal {a[0]} of {a[1]} (others within "
                              f"{a[2]:.1e}), scalars {a[3]} of {a[4]} (within {a[5]:.1e})"
                              for p in opts.periods for a in [passes[p]["agreement"][-1]]))
    for (period, workers), row in rows.items():
        print(f"period {period}, {workers} tessellating processes: "
              f"{np.median(row['kept']):.1%} of the frames kept, the file "
              f"{np.median(row['bytes']):.3f} of period 1's ({np.median(row['per_cycle']):.3f} "
              f"bytes a disk a kept cycle), store time {np.median(row['store']):.2f}x period "
              f"1's (medians over the runs); values as with {opts.workers[0]} processes: "
              f"{'yes' if all(row['same']) else 'NO'}")
    for period, row in passes.items():
        worst = np.array(row["agreement"])
        print(f"period {period}: pass time {np.median(row['time']):.2f}x that over every "
              f"frame; over the runs, variables equal bit for bit {int(worst[:, 0].min())} to "
              f"{int(worst[:, 0].max())} of {int(worst[0, 1])}, the others within "
              f"{worst[:, 2].max():.1e}; scalars equal {int(worst[:, 3].min())} to "
              f"{int(worst[:, 3].max())} of {int(worst[0, 4])}, within {worst[:, 5].max():.1e}")
    print(f"load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
