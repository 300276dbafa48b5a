"""Question: How far does the banded lag grid (one streamed pass, bounded memory) move the
    dynamics curves and scalars from the exact all-lag analysis?
Command:  .venv/bin/python studies/banded_vs_exact.py --results results/default
Answer:   Not beyond the statistics: on the default scene's 8 runs every survival
    function and aging series is equal, the banded curves lie within 0.42 standard
    errors of the exact ones (0.83 at mu = 0.05) and all 48 slopes and relaxation times
    inside the exact 95 % intervals (docs/long-runs.md, "Agreement on the default
    scene").

The banded lag grid against every lag, on a scene's real runs: how far the streamed
dynamics analysis (analysis.dynamics.streaming) moves each curve and scalar from the
exact one, in units of the exact one's statistical error, and what it costs.

    .venv/bin/python studies/banded_vs_exact.py [--results results/default]
        [--dense 16 4] [--boot 1000]

For every run under ``--results`` (its traj.nc and cycle_contacts.nc), side by side
in one process: the exact analysis (``exact.dynamics_dataset``, every lag and
origin) and the streamed one at each m of ``--dense`` (m = 16 is what
``analysis.lag_grid: banded`` runs; a smaller m keeps fewer origins, a harder test).
(A trajectory stored on a period grid gives what the pass gives from every frame:
``store_period.py`` measures that.) Printed:
- per curve (TMSD, RMSD, Q_s), the largest |banded - exact| over the lags where the
  grid averages fewer origins (>= 2 m), in standard errors of the
  exact curve (the spread of its spatial-block curves over sqrt(n_blocks)); the
  survival functions and the aging series are compared for equality (the grid claims
  them exact);
- per scalar (slopes, tau_*), the exact value with its 95 % bootstrap interval and the
  banded value, and whether the banded value lies inside that interval;
- the wall time of each analysis (median of one run each; the machine is shared).
Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis.dynamics import exact, scalars, streaming  # noqa: E402

CURVES = ("tmsd", "rmsd", "overlap")
EXACT = ("p_contact", "p_voronoi", "p_contact_block", "p_voronoi_block", "z_cycle",
         "phi_cycle", "tmsd_cycle", "contact_survival_cycle")
SCALARS = ("tmsd_slope", "rmsd_slope", "tau_cont", "tau_vor", "tau_qs", "tau_tmsd")


def standard_errors(exact: xr.Dataset, name: str, lags) -> np.ndarray:
    blocks = exact[f"{name}_block"].sel(t=lags).values
    return blocks.std(axis=0, ddof=1) / math.sqrt(len(blocks))


def compare_curves(exact, banded, first: int) -> dict:
    """The largest |banded - exact| at lags >= ``first`` in standard errors, per curve;
    whether each claimed-exact variable is equal."""
    lags = banded["t"].values
    far = lags[lags >= first]
    out = {}
    for name in CURVES:
        diff = np.abs(banded[name].sel(t=far).values - exact[name].sel(t=far).values)
        se = standard_errors(exact, name, far)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(se > 0, diff / se, np.where(diff > 0, np.inf, 0.0))
        out[name] = float(ratio.max()) if ratio.size else 0.0
    for name in EXACT:
        a = banded[name].values
        b = exact[name].sel(t=lags).values if "t" in exact[name].dims else exact[name].values
        out[name] = bool(np.allclose(a, b, rtol=1e-12, atol=0, equal_nan=True))
    return out


def compare_scalars(exact_scalars: dict, scalars: dict, inside: list) -> None:
    """Print each scalar beside the exact one's 95 % interval; count it in ``inside``
    ([inside, of]) when it lies in it (or is censored alike)."""
    for name in SCALARS:
        value, lo, hi = (exact_scalars[name], exact_scalars.get(f"{name}_lo"),
                         exact_scalars.get(f"{name}_hi"))
        censored = exact_scalars.get(f"{name}_censored", False)
        b = scalars[name]
        ok = (censored == scalars.get(f"{name}_censored", False) if censored
              else (lo is not None and hi is not None and not math.isnan(lo)
                    and lo <= b <= (hi if not math.isnan(hi) else math.inf)))
        inside[0] += bool(ok)
        inside[1] += 1
        print(f"    {name:10s} exact {value:10.4g} [{lo:10.4g}, {hi:10.4g}]"
              f"{' censored' if censored else '         '}  banded {b:10.4g}"
              f"  {'inside' if ok else 'OUTSIDE'}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results" / "default")
    parser.add_argument("--dense", type=int, nargs="+", default=[16, 4])
    parser.add_argument("--boot", type=int, default=1000)
    opts = parser.parse_args()
    runs = sorted(p.parent for p in opts.results.glob("runs/*/*/traj.nc"))
    if not runs:
        raise SystemExit(f"no runs with a traj.nc under {opts.results}/runs")
    chosen = opts.dense
    print(f"banded lag grid against every lag: {len(runs)} runs of {opts.results}, "
          f"m = {chosen}, {opts.boot} bootstrap replicates; load "
          f"{os.getloadavg()[0]:.2f}")
    times = {"exact": []} | {v: [] for v in chosen}
    inside = {v: [0, 0] for v in chosen}
    for run in runs:
        traj, contacts = run / "traj.nc", run / "cycle_contacts.nc"
        with xr.open_dataset(run / "dynamics.nc") as stored:   # the run's own threshold
            overlap_a = float(stored.attrs["overlap_a"])
        t = time.perf_counter()
        with xr.open_dataset(traj) as tr, xr.open_dataset(contacts) as cc:
            whole = exact.dynamics_dataset(tr.load(), cc.load(), overlap_a)
        times["exact"].append(time.perf_counter() - t)
        exact_scalars = scalars.dynamics_scalars(whole, n_boot=opts.boot)
        T = whole.sizes["t"]
        print(f"\n{run.relative_to(opts.results)}: {T} lags")
        for m in chosen:
            t = time.perf_counter()
            banded = streaming.streamed_dynamics_dataset(traj, contacts, overlap_a, dense=m)
            times[m].append(time.perf_counter() - t)
            banded_scalars = scalars.dynamics_scalars(banded, n_boot=opts.boot)
            first = 2 * m
            curves = compare_curves(whole, banded, first)
            print(f"  m = {m:2d}: {banded.sizes['t']} "
                  f"lags; largest |banded - exact| from lag {first}, in standard errors: "
                  + ", ".join(f"{n} {curves[n]:.2f}" for n in CURVES)
                  + "; exact where claimed: " + ("yes" if all(curves[n] for n in EXACT)
                                                 else "NO: " + ", ".join(n for n in EXACT
                                                                          if not curves[n])))
            compare_scalars(exact_scalars, banded_scalars, inside[m])
    print("\nmedian wall time per run: exact {:.2f} s; ".format(np.median(times["exact"]))
          + "; ".join(f"m = {m}: {np.median(times[m]):.2f} s" for m in chosen))
    for m in chosen:
        got, of = inside[m]
        print(f"m = {m}: {got} of {of} scalars inside the exact 95 % interval "
              "(or censored alike)")
    print(f"load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
