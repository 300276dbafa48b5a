"""What storing a run's frames on a period grid (config sampling.traj_period) costs the
store and saves on disk, measured on a finished scene's runs through the workflow's
own store (shear_workflow.scripting.store_traj, from the runs' chunk dumps).

    .venv/bin/python benchmarks/store_period.py [--config config.yaml]
        [--periods 64] [--workers 0 1] [--bits 23] [--repeat 3]

For every run of ``--config`` whose chunk dumps are kept (the default scene keeps
them), side by side in one process: traj.nc stored compressed with coordinates at
``--bits`` bits, with every frame (period 1) and at each of ``--periods``. Printed
per period, medians over the runs: the frames kept, the file's bytes a disk a kept
cycle against period 1's, the bytes of the per-cycle series (the file less the same
file stored without them), and the store's wall time against period 1's (median of
``--repeat``; the difference is a tessellation of every frame, which the dynamics
pass then does for the stored frames only), at each of ``--workers`` tessellating
processes (the store rule's threads - 1; each such file is checked to hold what the
one of no process holds). The default scene's runs have 141 kept
cycles, so at the workflow's m = 16 a period keeps more of them than of a long run
(frames_on_period_grid: 31 % of a long run at P = 256).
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
from analysis.store import netcdf  # noqa: E402
from shear_workflow import configuration, layout  # noqa: E402
from shear_workflow.scripting import sparse_traj, store_traj  # noqa: E402
from shear_workflow.shear_job import chunk_sources, run_cycles  # noqa: E402


def finished_runs(cfg: dict):
    """(spec, engine directory, its job manifests) of each run whose dumps are kept."""
    for run in configuration.expand_runs(cfg):
        engine_dir = ROOT / layout.engine_dir(cfg["scene"], run.mu_label, run.seed)
        manifests = sorted(str(p) for p in engine_dir.glob("shear*.json"))
        if manifests and list(engine_dir.glob("chunk*.strobe.dump.gz")):
            yield configuration.run_spec(cfg, run), engine_dir, manifests


def store(out, spec, engine_dir, manifests, engine, encoding, period, workers=0) -> float:
    """Store the run's traj.nc at ``period`` with ``workers``; the wall time."""
    with netCDF4.Dataset(engine_dir.parent / "traj.nc") as ds:
        attrs = {k: ds.getncattr(k) for k in netcdf.REQUIRED_ATTRS}
    start = time.perf_counter()
    store_traj(out, engine_dir / "initial_atoms.dump", chunk_sources(manifests, "strobe"),
               spec, engine, run_cycles(manifests), attrs, encoding, period, workers)
    return time.perf_counter() - start


def same_values(a: Path, b: Path) -> bool:
    """Whether two netCDF files hold the same variables with the same values."""
    with netCDF4.Dataset(a) as x, netCDF4.Dataset(b) as y:
        return x.variables.keys() == y.variables.keys() and all(
            np.array_equal(x[name][:], y[name][:], equal_nan=x[name].dtype.kind == "f")
            for name in x.variables)


def series_bytes(path: Path, scratch: Path) -> int:
    """The file's bytes less those of a copy without the per-cycle series."""
    out = scratch / "without-series.nc"
    with netCDF4.Dataset(path) as src, netCDF4.Dataset(out, "w", format=src.data_model) as ds:
        for name, dim in src.dimensions.items():
            if name != "cycle":
                ds.createDimension(name, None if dim.isunlimited() else dim.size)
        for name, var in src.variables.items():
            if "cycle" not in var.dimensions:
                filters = var.filters() or {}
                chunks = var.chunking()
                copy = ds.createVariable(
                    name, var.dtype, var.dimensions, zlib=bool(filters.get("zlib")),
                    complevel=filters.get("complevel", 4), shuffle=bool(filters.get("shuffle")),
                    chunksizes=None if chunks == "contiguous" else chunks)
                copy.set_auto_maskandscale(False)
                var.set_auto_maskandscale(False)
                copy[:] = var[:]
    size = path.stat().st_size - out.stat().st_size
    out.unlink()
    return size


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(ROOT / "config.yaml"))
    parser.add_argument("--periods", type=int, nargs="+", default=[64])
    parser.add_argument("--workers", type=int, nargs="+", default=[0])
    parser.add_argument("--bits", type=int, default=23)
    parser.add_argument("--repeat", type=int, default=3)
    opts = parser.parse_args()
    cfg, _ = configuration.load(opts.config)
    encoding = netcdf.TrajEncoding(compressed=True, significant_bits=opts.bits)
    engine = adapter(cfg["engine"])
    runs = list(finished_runs(cfg))
    if not runs:
        raise SystemExit(f"no run of {opts.config} with its chunk dumps kept")
    print(f"traj.nc of {len(runs)} runs of {opts.config}, {encoding}; load "
          f"{os.getloadavg()[0]:.2f}")
    variants = [(p, w) for p in opts.periods for w in opts.workers]
    rows = {v: {"kept": [], "bytes": [], "series": [], "time": [], "same": []}
            for v in variants}
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        for spec, engine_dir, manifests in runs:
            cycles = run_cycles(manifests)
            kept_cycles = cycles - spec.transient_cycles + 1
            times = {v: [] for v in [(1, 0), *variants]}
            for _ in range(opts.repeat):  # interleaved: the machine is shared
                for period, workers in times:
                    times[period, workers].append(store(
                        scratch / f"p{period}w{workers}.nc", spec, engine_dir, manifests,
                        engine, encoding, period, workers))
            base = (scratch / "p1w0.nc").stat().st_size
            with netCDF4.Dataset(scratch / "p1w0.nc") as ds:
                atoms = ds.dimensions["atom"].size
            for period, workers in variants:
                path, row = scratch / f"p{period}w{workers}.nc", rows[period, workers]
                row["kept"].append(sparse_traj(spec, cycles, period).keep.mean())
                row["bytes"].append(path.stat().st_size / base)
                row["series"].append(series_bytes(path, scratch) / (atoms * kept_cycles))
                row["time"].append(np.median(times[period, workers]) / np.median(times[1, 0]))
                row["same"].append(same_values(path, scratch / f"p{period}w{opts.workers[0]}.nc"))
            print(f"  {engine_dir.parent.relative_to(ROOT)}: period 1 {base / 1e6:.1f} MB, "
                  f"{np.median(times[1, 0]):.2f} s")
    for (period, workers), row in rows.items():
        print(f"period {period}, {workers} tessellating processes: "
              f"{np.median(row['kept']):.0%} of the frames kept, the file "
              f"{np.median(row['bytes']):.2f} of period 1's, its per-cycle series "
              f"{np.median(row['series']):.3f} bytes a disk a kept cycle, store time "
              f"{np.median(row['time']):.2f}x period 1's (medians over the runs); values "
              f"as with {opts.workers[0]} processes: {'yes' if all(row['same']) else 'NO'}")
    print(f"load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
