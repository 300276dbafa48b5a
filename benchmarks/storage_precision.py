"""What the product's traj.nc encodings (config sampling.traj_format and traj_bits)
cost and change on a finished scene's runs: bytes, write and read time and, for the
rounded coordinates, how far every dynamics scalar, dynamics curve, D2min and the
traj-dependent constraint scalars move.

Feeds: docs/cost.md (what sampling.traj_format and traj_bits cost and change).

    .venv/bin/python benchmarks/storage_precision.py [--results results/default]
        [--bits 30 23 16] [--repeat 3] [--lag-grid as-run|all|banded]

Variants, each an ``analysis.store.netcdf.TrajEncoding``:

- ``amber``: ``netcdf.AMBER``, the default netCDF-3: the reference;
- ``compressed``: netCDF-4, byte shuffle + zlib 1, one chunk per spatial component,
  lossless: checked to read back bit for bit;
- ``compressed-<b>b`` (``--bits``): the same with the coordinates kept to b
  significant mantissa bits (netCDF BitRound); the rotation stays exact, as the
  product keeps it.

For the compressed variants the bytes of each per-frame variable are given apart
(each written alone with the encoding's options, less an empty file's), with the
rotation also rounded to the coordinates' bits: what rounding it would save, which
the product does not do.

Every run's traj.nc and traj_quarter.nc are rewritten, in a temporary directory,
through the product's own code: ``netcdf._atomic_dataset`` (fsync and digest
included) in the encoding's format, ``netcdf._traj_layout`` with the encoding, the
original's static variables and global attributes, and ``netcdf._FrameWriter.copy``
of its frames (held in memory), a slab at a time. Write and full read (every
variable, through netCDF4, file in the page cache) are timed, median of
``--repeat``; every variant is read back: its encoding (``netcdf._encoding_of``),
bit for bit but for the coordinates, and their largest error.

For each rounded variant the run's analyses are re-run as the workflow runs them, on
the variant and on the original files in the same process:
``streaming.dynamics_of_run`` with the run's overlap_a and lag grid (from its
dynamics.nc) and ``scalars.dynamics_scalars`` with its default n_boot and seed,
on the unchanged cycle_contacts.nc; ``d2min.d2min_dataset`` with the run's reference
frame and cutoff (from its d2min.nc); ``reduction.constraints_dataset`` on the run's
constraints_reduced.nc and ``constraints_scalars``. A dynamics scalar's difference is
given in units of its seed noise: the standard deviation over the seeds of its mu in
summary.csv or, with one seed per mu, the half-width of its 95 % interval
(_hi - _lo) / 2 (tau - _lo where the upper bound is beyond the run); for tmsd_1 /
rmsd_1 (no interval) the half-width of the same block bootstrap of the curve at
t = 1; for drift_* its standard error drift_*_se; _lo / _hi take their scalar's
noise. A scalar fixed by construction, whose noise is below FIXED of its value
(rmsd_slope = 2 at mu = 0), is given as its relative change instead ("rel").
Flags (censored, zero, steady) are compared for equality.

Prints plain-text tables, asserts nothing. The machine may be shared: the load
average is printed before and after; compare the times side by side, as ratios.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import netCDF4  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis.common import statistics  # noqa: E402
from analysis.constraints import reduction  # noqa: E402
from analysis.dynamics import d2min, scalars, streaming  # noqa: E402
from analysis.store import netcdf  # noqa: E402
from analysis.store.netcdf import open_traj

CURVES = ("tmsd", "rmsd", "overlap", "p_contact", "p_voronoi")
D2MIN = ("d2min_cycle", "d2min_quarter")
FLAG = 0.1     # seed-noise units worth a flag
FIXED = 1e-9   # noise below this fraction of a scalar's value: fixed by construction
STATIC = ("radius", "mass", "type", "wall")   # _static_variables' arguments
PER_ATOM_FRAME = ("coordinates", "rotation", "ncontacts")   # what a traj.nc's bytes are


def encodings(bits) -> dict[str, netcdf.TrajEncoding]:
    return {"amber": netcdf.AMBER, "compressed": netcdf.TrajEncoding(compressed=True),
            **{f"compressed-{b}b": netcdf.TrajEncoding(compressed=True, significant_bits=b)
               for b in bits}}


# ------------------------------------------------------------------ files

def read_all(path) -> tuple[dict, dict, netcdf.TrajEncoding]:
    """Every variable of a traj file as stored, its global attributes, its encoding."""
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_maskandscale(False)
        return ({name: v[:] for name, v in ds.variables.items()},
                {k: ds.getncattr(k) for k in ds.ncattrs()}, netcdf._encoding_of(ds))


def write(variables: dict, attrs: dict, out, encoding: netcdf.TrajEncoding) -> None:
    """A traj file of ``variables`` and ``attrs`` in ``encoding``, as the store writes."""
    n = variables["atom"].size
    with netcdf._atomic_dataset(out, encoding.format) as ds:
        ds.setncatts(attrs)
        netcdf._traj_layout(ds, n, float(attrs["period"]), encoding)
        netcdf._static_variables(ds, *(variables[k] for k in STATIC))
        writer = netcdf._FrameWriter(ds, n, int(attrs["steps_per_cycle"]))
        writer.copy(variables, variables["time"].size)


def variable_bytes(variables: dict, encoding: netcdf.TrajEncoding, tmp: Path) -> dict:
    """Bytes of each per-atom per-frame variable of a traj file in ``encoding``
    (compressed), each written alone, and of the rotation rounded as the coordinates
    ("rotation rounded")."""
    n = variables["atom"].size
    dims = {"coordinates": ("frame", "atom", "spatial"), "rotation": ("frame", "atom"),
            "ncontacts": ("frame", "atom")}

    def alone(name: str, bits: int | None) -> int:
        path, empty = tmp / "variable.nc", tmp / "empty.nc"
        for out, with_variable in ((path, True), (empty, False)):
            with netCDF4.Dataset(out, "w", format=encoding.format) as ds:
                for dim, size in zip(dims[name], variables[name].shape):
                    ds.createDimension(dim, size)
                if with_variable:
                    options = encoding.options(name, dims[name], n)
                    if bits:
                        options.update(quantize_mode="BitRound", significant_digits=bits)
                    ds.createVariable(name, variables[name].dtype, dims[name],
                                      **options)[:] = variables[name]
        return path.stat().st_size - empty.stat().st_size

    sizes = {name: alone(name, None) for name in PER_ATOM_FRAME}
    sizes["coordinates"] = alone("coordinates", encoding.significant_bits)
    sizes["rotation rounded"] = alone("rotation", encoding.significant_bits)
    return sizes


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def read_back(variables: dict, path, encoding) -> tuple[float, str]:
    """The largest error of the coordinates read back, and what else is amiss ("" if
    the file reads as ``encoding`` and every other variable bit for bit)."""
    back, _, stored = read_all(path)
    changed = [k for k in variables
               if k != "coordinates" and not np.array_equal(back[k], variables[k])]
    amiss = "" if stored == encoding else f"READ AS {stored} "
    if changed:
        amiss += f"CHANGED {changed}"
    return float(np.abs(back["coordinates"] - variables["coordinates"]).max()), amiss


# ------------------------------------------------------------------ analyses

class Analysis(NamedTuple):
    dynamics: xr.Dataset
    scalars: dict
    d2min: xr.Dataset
    constraints: dict


def analyse(traj, quarter, run: Path, lag_grid: str) -> Analysis:
    """The workflow's dynamics, D2min and constraints analyses of ``traj`` (and
    ``quarter``) with the run's other files and settings."""
    with xr.open_dataset(run / "dynamics.nc") as dyn, xr.open_dataset(run / "d2min.nc") as d2:
        overlap_a, as_run = float(dyn.attrs["overlap_a"]), dyn.attrs["lag_grid"]
        reference = int(d2.attrs["reference_frame"])
        cutoff = float(d2["d2min_cycle"].attrs["cutoff"])
    dyn = streaming.dynamics_of_run(traj, run / "cycle_contacts.nc", overlap_a,
                                    lag_grid=as_run if lag_grid == "as-run" else lag_grid)
    with open_traj(traj) as tr, open_traj(quarter) as q, \
            xr.open_dataset(run / "constraints_reduced.nc") as reduced:
        d2 = d2min.d2min_dataset(tr, q, reference, cutoff).load()
        cons = reduction.constraints_scalars(reduction.constraints_dataset(reduced.load(), tr))
    return Analysis(dyn, scalars.dynamics_scalars(dyn), d2, cons)


def max_relative(a, b) -> float:
    """max |a - b| / |b| over the entries (NaN alike count as equal; NaN on one side
    only, or a difference where b = 0, is infinite)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    diff = np.where(np.isnan(a) & np.isnan(b), 0.0, np.abs(a - b))
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(diff == 0, 0.0, diff / np.abs(b))
    return float(np.nan_to_num(rel, nan=np.inf).max(initial=0.0))


def t1_half_width(dyn: xr.Dataset, name: str) -> float:
    """Half-width of the 95 % block-bootstrap interval of ``name`` at t = 1, drawn as
    dynamics_scalars draws its intervals (n_boot, seed: its defaults)."""
    values = dyn[f"{name}_block"].values[:, 1:2]
    multiplicity = statistics.resample_blocks(len(values), statistics.N_BOOT, 0)
    reps = statistics.block_means(multiplicity, values, dyn["n_mobile_block"].values)[:, 0]
    tail = (1 - statistics.CONFIDENCE) / 2
    lo, hi = np.quantile(reps[~np.isnan(reps)], [tail, 1 - tail])
    return float(hi - lo) / 2


def seed_noise(seeds: pd.DataFrame, dyn: xr.Dataset) -> tuple[dict, str]:
    """{scalar: noise} of a run from the summary.csv rows of its mu (module docstring),
    and how it was measured."""
    numeric = [c for c in seeds if pd.api.types.is_numeric_dtype(seeds[c])
               and not pd.api.types.is_bool_dtype(seeds[c])]
    if len(seeds) > 1:
        return ({c: float(seeds[c].std(ddof=1)) for c in numeric},
                f"std over {len(seeds)} seeds")
    row, noise = seeds.iloc[0], {}
    for name in numeric:
        if f"{name}_lo" in row and row.get(f"{name}_censored") not in (True,):
            lo, hi = float(row[f"{name}_lo"]), float(row[f"{name}_hi"])
            noise[name] = (hi - lo) / 2 if math.isfinite(hi) else float(row[name]) - lo
        elif f"{name}_se" in row:
            noise[name] = float(row[f"{name}_se"])
    for name in ("tmsd_1", "rmsd_1"):
        noise[name] = t1_half_width(dyn, name[:-2])
    return noise, "one seed: 95 % half-widths, t = 1 bootstrap, drift se"


class ScalarDiff(NamedTuple):
    """A scalar of a variant against the original: |diff| / noise (NaN: no noise
    measure; None: fixed by construction; for a flag, whether it flipped),
    |diff| / |original| (None for a flag), both values and the noise."""
    units: float | bool | None
    rel: float | None
    original: object
    variant: object
    noise: float | None


def compare_scalars(ref: dict, new: dict, noise: dict) -> dict[str, ScalarDiff]:
    out = {}
    for name, a in ref.items():
        b = new[name]
        if a is None or isinstance(a, bool):
            out[name] = ScalarDiff(a != b, None, a, b, None)
            continue
        rel = max_relative(b, a)
        base = name.removesuffix("_lo").removesuffix("_hi").removesuffix("_se")
        scale = noise.get(base, noise.get(name))
        if rel == 0:
            units = 0.0
        elif scale is None or not math.isfinite(scale):
            units = math.nan
        elif scale < FIXED * abs(a):
            units = None
        else:
            units = abs(b - a) / scale if math.isfinite(a) and math.isfinite(b) else math.inf
        out[name] = ScalarDiff(units, rel, a, b, scale)
    return out


def compare(ref: Analysis, new: Analysis, noise: dict, mobile: np.ndarray) -> dict:
    out = {"scalars": compare_scalars(ref.scalars, new.scalars, noise),
           "curves": {name: max_relative(new.dynamics[name], ref.dynamics[name])
                      for name in CURVES},
           "d2min": {},
           "constraints": {name: max_relative(new.constraints[name], value)
                           for name, value in ref.constraints.items()}}
    for name in D2MIN:        # the mobile disks': a wall disk's D2min is round-off
        a, b = ref.d2min[name].values[mobile], new.d2min[name].values[mobile]
        both = np.isfinite(a) & np.isfinite(b)
        out["d2min"][name] = max_relative(b[both], a[both])
        out["d2min"][f"{name} mean"] = max_relative(np.nanmean(b), np.nanmean(a))
        out["d2min"][f"{name} NaN changed"] = int((np.isnan(a) != np.isnan(b)).sum())
    return out


def same_scalars(computed: dict, stored_path: Path) -> bool:
    """Whether ``computed`` is the run's stored scalar file (JSON null for NaN)."""
    stored = json.loads(stored_path.read_text())
    return stored.keys() == computed.keys() and all(
        stored[k] == v or (stored[k] is None and isinstance(v, float) and math.isnan(v))
        for k, v in computed.items())


# ------------------------------------------------------------------ a run

def measure_run(run: Path, summary: pd.DataFrame, chosen: dict, opts, tmp: Path):
    """(per-variant storage figures, per-rounded-variant comparisons, a line) of a run."""
    traj, attrs, _ = read_all(run / "traj.nc")
    quarter, quarter_attrs, _ = read_all(run / "traj_quarter.nc")
    atom_frames = traj["coordinates"].shape[0] * traj["coordinates"].shape[1]
    ref = analyse(run / "traj.nc", run / "traj_quarter.nc", run, opts.lag_grid)
    noise, noise_source = seed_noise(summary[np.isclose(summary["mu"], float(attrs["mu"]))],
                                     ref.dynamics)
    storage, comparisons = {}, {}
    for name, encoding in chosen.items():
        path, quarter_path = tmp / f"{name}.nc", tmp / f"{name}_quarter.nc"
        write_time = median_time(lambda: write(traj, attrs, path, encoding), opts.repeat)
        read_time = median_time(lambda: read_all(path), opts.repeat)
        storage[name] = dict(bytes=path.stat().st_size, atom_frames=atom_frames,
                             write=write_time, read=read_time,
                             check=read_back(traj, path, encoding),
                             variables=(variable_bytes(traj, encoding, tmp)
                                        if encoding.compressed else None))
        if encoding.significant_bits:
            write(quarter, quarter_attrs, quarter_path, encoding)
            new = analyse(path, quarter_path, run, opts.lag_grid)
            comparisons[name] = compare(ref, new, noise, traj["wall"] == 0)
    stored = (run / "traj.nc").stat().st_size
    line = (f"traj.nc {stored / atom_frames:.2f} B/disk/frame as stored, amber rewrite "
            f"{'the same size' if storage['amber']['bytes'] == stored else 'DIFFERS'}")
    if opts.lag_grid == "as-run":   # then the original's analysis is the workflow's
        same = (same_scalars(ref.scalars, run / "scalars" / "dynamics.json")
                and same_scalars(ref.constraints, run / "scalars" / "constraints.json"))
        line += f"; original's scalars = stored scalars/*.json: {'yes' if same else 'NO'}"
    return storage, comparisons, f"{line}; seed noise: {noise_source}"


# ------------------------------------------------------------------ tables

def print_table(title: str, header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    print(f"\n{title}")
    for row in [header, *rows]:
        print("  ".join(str(c).rjust(w) if i else str(c).ljust(w)
                        for i, (c, w) in enumerate(zip(row, widths))))


def _rel(values) -> str:
    worst = max(values)
    return "0" if worst == 0 else f"{worst:.2g}"


def _units(diffs: list[ScalarDiff]) -> str:
    """max over runs of |diff| / noise ('*' above FLAG), the relative change of the
    runs where the scalar is fixed by construction ('rel'), '+n/a' for a change
    without a noise measure; for a flag '=' or the runs whose flag flipped."""
    if diffs[0].rel is None:
        flips = sum(bool(d.units) for d in diffs)
        return f"{flips} flip" if flips else "="
    units = [d.units for d in diffs if d.units is not None and not math.isnan(d.units)]
    worst = max(units, default=0.0)
    cell = "0" if worst == 0 else f"{worst:.3g}" + (" *" if worst > FLAG else "")
    fixed = [d.rel for d in diffs if d.units is None]
    if fixed:
        cell += f" rel {_rel(fixed)}"
    return cell + (" +n/a" if any(d.units is not None and math.isnan(d.units)
                                  for d in diffs) else "")


def storage_table(chosen: dict, storage_by_run: list) -> None:
    rows = []
    for name in chosen:
        per_run = [(s[name], s["amber"]) for s in storage_by_run]
        size = sum(r["bytes"] for r, _ in per_run) / sum(r["atom_frames"] for r, _ in per_run)
        ratio = [r["bytes"] / a["bytes"] for r, a in per_run]
        error = max(r["check"][0] for r, _ in per_run)
        amiss = " ".join(sorted({r["check"][1] for r, _ in per_run}))
        check = amiss or ("bit-exact" if error == 0 else
                          f"coordinates max err {error:.2g} cm, rest exact")
        times = [f"{np.median([r[k] for r, _ in per_run]) * 1e3:.1f}  "
                 f"{np.median([r[k] / a[k] for r, a in per_run]):.2f}"
                 for k in ("write", "read")]
        rows.append([name, f"{size:.2f}", f"{min(ratio):.3f}-{max(ratio):.3f}", *times,
                     check])
    print_table("Storage: bytes per disk per frame (all runs), size / amber (min-max over "
                "runs), write and full read (median over runs of the median of the repeats; "
                "x amber: median of the per-run ratios), read back (max over runs)",
                ["variant", "B/disk/frame", "size/amber", "write ms  x amber",
                 "read ms  x amber", "read back"], rows)


def variable_table(chosen: dict, storage_by_run: list) -> None:
    compressed = [name for name, e in chosen.items() if e.compressed]
    if not compressed:
        return
    columns = [*PER_ATOM_FRAME, "rotation rounded"]
    rows = []
    for name in compressed:
        frames = sum(s[name]["atom_frames"] for s in storage_by_run)
        total = sum(s[name]["bytes"] for s in storage_by_run)
        parts = {c: sum(s[name]["variables"][c] for s in storage_by_run) / frames
                 for c in columns}
        rest = total / frames - sum(parts[c] for c in PER_ATOM_FRAME)
        rows.append([name, *(f"{parts[c]:.2f}" for c in columns), f"{rest:.2f}"])
    print_table("Bytes per disk per frame of each per-frame variable (all runs; each written "
                "alone in the variant's encoding); 'rotation rounded': the rotation kept to "
                "the coordinates' bits, which the product does not do; rest: the file less "
                "the three (time, box, static variables, metadata)",
                ["variant", *columns, "rest"], rows)


def comparison_tables(names: list, runs: list, comparisons_by_run: list) -> None:
    scalars = comparisons_by_run[0][names[0]]["scalars"]
    diffs = {(n, s): [c[n]["scalars"][s] for c in comparisons_by_run]
             for n in names for s in scalars}
    print_table(f"Dynamics scalars: max over runs of |variant - original| / seed noise ('*' "
                f"above {FLAG}; rel: relative change where fixed by construction; '=' flag "
                f"unchanged; n/a: no noise measure)",
                ["scalar", *names],
                [[s, *(_units(diffs[n, s]) for n in names)] for s in scalars])
    flagged = [[n, s, run, f"{d.original:.12g}", f"{d.variant:.12g}", f"{d.noise:.3g}",
                "fixed" if d.units is None else f"{d.units:.3g}", f"{d.rel:.2g}"]
               for (n, s), ds in diffs.items() for run, d in zip(runs, ds)
               if d.rel is not None and d.rel > 0 and (
                   d.units is None or math.isnan(d.units) or d.units > FLAG)]
    if flagged:
        print_table(f"Above {FLAG} seed-noise units, fixed by construction, or without a "
                    f"noise measure", ["variant", "scalar", "run", "original", "variant value",
                                       "noise", "units", "relative"], flagged)
    print_table("Dynamics scalars: max over runs of |variant - original| / |original|",
                ["scalar", *names],
                [[s, *(_rel([d.rel for d in diffs[n, s]]) for n in names)]
                 for s in scalars if diffs[names[0], s][0].rel is not None])
    for group, title in (("curves", "Dynamics curves (dynamics.nc): max relative difference "
                          "over lags and runs"),
                         ("d2min", "D2min of the mobile disks: max relative difference over "
                          "the disks defined in both, and of the mean over them; disks "
                          "whose NaN changed (sum over runs)"),
                         ("constraints", "Constraint scalars: max relative difference "
                          "over runs")):
        rows = []
        for key in comparisons_by_run[0][names[0]][group]:
            values = [[c[n][group][key] for c in comparisons_by_run] for n in names]
            rows.append([key, *(str(sum(v)) if key.endswith("changed") else _rel(v)
                                for v in values)])
        print_table(title, [group, *names], rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results" / "default")
    parser.add_argument("--bits", type=int, nargs="*", default=[30, 23, 16],
                        help="significant bits of the rounded coordinates")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--lag-grid", choices=("as-run", "all", "banded"), default="as-run")
    opts = parser.parse_args()
    runs = sorted(p.parent for p in opts.results.glob("runs/*/*/summary.json"))
    if not runs:
        raise SystemExit(f"no finished runs (summary.json) under {opts.results}/runs")
    summary = pd.read_csv(opts.results / "summary.csv")
    chosen = encodings(opts.bits)
    print(f"traj.nc encodings: {len(runs)} runs of {opts.results}; netCDF "
          f"{netCDF4.__netcdf4libversion__}, HDF5 {netCDF4.__hdf5libversion__}; lag grid "
          f"{opts.lag_grid}; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    storage_by_run, comparisons_by_run = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for run in runs:
            start = time.perf_counter()
            storage, comparisons, line = measure_run(run, summary, chosen, opts, Path(tmp))
            storage_by_run.append(storage)
            comparisons_by_run.append(comparisons)
            seconds = time.perf_counter() - start
            print(f"{run.relative_to(opts.results)}: {line}; {seconds:.0f} s")
    storage_table(chosen, storage_by_run)
    variable_table(chosen, storage_by_run)
    rounded = [name for name, e in chosen.items() if e.significant_bits]
    if rounded:
        comparison_tables(rounded, [str(r.relative_to(opts.results / "runs")) for r in runs],
                          comparisons_by_run)
    print(f"\nload average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
