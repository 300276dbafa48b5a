"""What storing a run's frames on a period grid (config sampling.traj_period) changes in
every dynamics scalar, in units of its seed noise, on a finished scene's runs.

    .venv/bin/python benchmarks/period_precision.py [--results results/default]
        [--periods 64 128 256] [--dense 16] [--reference banded|as-run] [--jobs 2]

For every run under ``--results``: the dynamics analysis a store of every frame
gives, the reference, and the one a store at period P would give
(``dynamics_of_run(period=P)``: the banded pass pairing only the frames of the
period grid, with the survival functions and aging series from every frame, as the
store keeps them; ``tests/dynamics/test_streaming.py`` shows the two equal), at each
P of ``--periods`` and m of ``--dense`` (the workflow's is 16; a smaller m stands in
for a run with more periods at the same fraction of frames kept). The reference
(``--reference``) is by default the same banded pass at period 1 and the same m, so
that only the period's difference is measured (a long run, whose every frame would
not fit the exact analysis, is analysed so); ``as-run`` takes the analysis as the
workflow ran it (``streaming.dynamics_of_run`` with the run's lag grid, from its
dynamics.nc: the exact one for a short run), which adds the banded grid's own
difference from it. Each scalar's difference is given in units of its seed noise as
``storage_precision.py`` measures it (the standard deviation over the seeds of its
mu, or with one seed the half-width of its 95 % interval), '*' above 1: outside the
noise; the noise is taken from the runs' own analyses as run, so a scene still
running can be measured on its finished runs (those with a dynamics.nc). The
fraction of frames each grid keeps is printed. The runs are measured ``--jobs`` at a
time, each in its own process.
Prints plain-text tables, asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis.dynamics import correlations, streaming  # noqa: E402
from storage_precision import compare_scalars, print_table, seed_noise  # noqa: E402

OUTSIDE = 1.0  # seed-noise units: outside the noise


def run_scalars(run: Path, period: int | None, dense: int):
    """(dynamics dataset, scalars) of a run: as the workflow ran it (``period`` None)
    or the banded pass over the frames of the period grid (1: every frame)."""
    traj, contacts = run / "traj.nc", run / "cycle_contacts.nc"
    with xr.open_dataset(run / "dynamics.nc") as dyn:
        overlap_a, lag_grid = float(dyn.attrs["overlap_a"]), dyn.attrs["lag_grid"]
    if period is None:
        dataset = streaming.dynamics_of_run(traj, contacts, overlap_a, lag_grid=lag_grid)
    else:
        dataset = streaming.streamed_dynamics_dataset(traj, contacts, overlap_a, dense=dense,
                                                      period=period)
    return dataset, correlations.dynamics_scalars(dataset)


def measure_run(run: Path, variants, reference: str) -> tuple:
    """(the run's dynamics dataset as run, its scalars, {(m, P): (reference scalars,
    scalars at P)}, {(m, P): fraction of frames on the grid})."""
    ref, ref_scalars = run_scalars(run, None, streaming.DENSE_LAGS)
    banded = {m: run_scalars(run, 1, m)[1] for m in {m for m, _ in variants}}
    scalars = {(m, p): (banded[m] if reference == "banded" else ref_scalars,
                        run_scalars(run, p, m)[1]) for m, p in variants}
    kept = {(m, p): streaming.frames_on_period_grid(ref.sizes["cycle"], m, p).mean()
            for m, p in variants}
    return ref, ref_scalars, scalars, kept


def cell(diffs) -> str:
    """max over runs of |diff| / noise, '*' above OUTSIDE, and how many runs are."""
    units = [d.units for d in diffs if d.units is not None and np.isfinite(d.units)]
    if diffs[0].rel is None:                     # a flag
        flips = sum(bool(d.units) for d in diffs)
        return f"{flips} flip" if flips else "="
    worst = max(units, default=0.0)
    over = sum(u > OUTSIDE for u in units)
    return ("0" if worst == 0 else f"{worst:.2f}") + (f" * ({over})" if over else "")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results" / "default")
    parser.add_argument("--periods", type=int, nargs="+", default=[64, 128, 256])
    parser.add_argument("--dense", type=int, nargs="+", default=[streaming.DENSE_LAGS])
    parser.add_argument("--reference", choices=("banded", "as-run"), default="banded")
    parser.add_argument("--jobs", type=int, default=2)
    opts = parser.parse_args()
    runs = sorted(p.parent for p in opts.results.glob("runs/*/*/dynamics.nc"))
    if not runs:
        raise SystemExit(f"no analysed runs (dynamics.nc) under {opts.results}/runs")
    variants = [(m, p) for m in opts.dense for p in opts.periods if p > 2 * m]
    print(f"{len(runs)} runs of {opts.results}; (m, P) = {variants}; reference "
          f"{opts.reference}; load "
          f"{os.getloadavg()[0]:.2f}")
    with ProcessPoolExecutor(opts.jobs) as pool:
        measured = dict(zip(runs, pool.map(measure_run, runs, [variants] * len(runs),
                                           [opts.reference] * len(runs))))
    as_run = pd.DataFrame([{"mu": float(ref.attrs["mu"]), **scalars}
                           for ref, scalars, *_ in measured.values()])
    diffs, kept, sources = {v: [] for v in variants}, {v: [] for v in variants}, set()
    for run, (ref, ref_scalars, scalars, fractions) in measured.items():
        noise, source = seed_noise(as_run[np.isclose(as_run["mu"], float(ref.attrs["mu"]))],
                                   ref)
        sources.add(source)
        for v in variants:
            diffs[v].append(compare_scalars(*scalars[v], noise))
            kept[v].append(fractions[v])
        print(f"  {run.relative_to(opts.results)}: {ref.sizes['cycle']} kept cycles, "
              f"lag grid {ref.attrs['lag_grid']}")
    names = list(diffs[variants[0]][0])
    columns = [f"m {m} P {p} ({np.mean(kept[m, p]):.0%})" for m, p in variants]
    print_table(f"Dynamics scalars: max over runs of |period grid - {opts.reference}| / seed "
                f"noise "
                f"({'; '.join(sorted(sources))}; '*' above {OUTSIDE}, with the number "
                f"of runs)",
                ["scalar", *columns],
                [[name, *(cell([d[name] for d in diffs[v]]) for v in variants)]
                 for name in names])
    for v, label in zip(variants, columns):
        units = [d[name].units for d in diffs[v] for name in names
                 if d[name].rel is not None and d[name].units is not None
                 and np.isfinite(d[name].units)]
        print(f"{label}: {sum(u > OUTSIDE for u in units)} of {len(units)} run scalars "
              f"outside their seed noise, median {np.median(units):.3f} noise units")
    print(f"load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
