"""Question: How much does reading persistence as survival (intact at every cycle since the
    origin) rather than present again move tau_cont and tau_vor?
Command:  .venv/bin/python studies/persistence_survival.py --scene default
Answer:   Enough to matter: present-again curves plateau above 1/e, so the taus were
    censored at 140 cycles at mu = 0, 1e-3 and 1; as survival they are finite there
    (tau_cont 36.5 / 31.0 / 109.9 / 21.0 cycles at mu = 0, 1e-3, 0.01, 1; commit
    a3044b3).

How much reading persistence as survival moves tau_cont and tau_vor, on a finished
scene: per run, the contact and Voronoi persistence from its traj.nc and
cycle_contacts.nc both ways (survival: intact at every cycle since the origin, the
paper's captions; present again: equal at the two ends), and the 1/e crossing of
each. Prints a table, asserts nothing.

Run:  .venv/bin/python studies/persistence_survival.py [--scene default]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "workflow" / "lib"))

from shear_workflow import layout  # noqa: E402
from analysis.dynamics import exact  # noqa: E402
from analysis.common.statistics import crossing_time  # noqa: E402
from analysis.store.netcdf import open_traj

LEVEL = np.exp(-1.0)


def taus(run_dir: Path) -> dict:
    """{(tau, reading): (tau, censored)} of one run."""
    with open_traj(run_dir / "traj.nc") as traj, \
            xr.open_dataset(run_dir / "cycle_contacts.nc") as contacts:
        dyn = exact.dynamics_dataset(traj.load(), contacts.load())
    t = dyn["t"].values
    out = {}
    for tau, curve in (("tau_cont", "p_contact"), ("tau_vor", "p_voronoi")):
        for reading, name in (("survival", curve), ("again", f"{curve}_again")):
            value, censored = crossing_time(t, dyn[name].values, LEVEL)
            out[tau, reading] = (float(value), bool(censored))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="default")
    parser.add_argument("--results", default=layout.RESULTS)
    args = parser.parse_args()
    runs = sorted(Path(args.results, args.scene, "runs").glob("mu*/seed*"),
                  key=lambda p: (float(p.parent.name[2:]), p.name))
    print(f"{'run':>18} {'tau_cont surv':>14} {'again':>8} {'ratio':>6} "
          f"{'tau_vor surv':>13} {'again':>8} {'ratio':>6}   (> : censored, a lower bound)")
    for run in runs:
        got = taus(run)
        cells = []
        for tau in ("tau_cont", "tau_vor"):
            (s, sc), (a, ac) = got[tau, "survival"], got[tau, "again"]
            bound = "<" if ac and not sc else ""  # the again tau is only a lower bound
            ratio = "-" if sc and ac else f"{bound}{s / a:.2f}"
            cells += [f"{'>' if sc else ''}{s:.2f}", f"{'>' if ac else ''}{a:.2f}", ratio]
        print(f"{run.parent.name + '/' + run.name:>18} {cells[0]:>14} {cells[1]:>8} {cells[2]:>6} "
              f"{cells[3]:>13} {cells[4]:>8} {cells[5]:>6}")


if __name__ == "__main__":
    main()
