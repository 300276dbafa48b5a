"""Largest stable timestep of the shear cell at the friction extremes, against the
config guard (refuse above t_c / 4, warn above t_c / 6).

Feeds: the timestep guard of analysis/simulate/protocol.py (refuse above t_c / 4, warn
    above t_c / 6); docs/cost.md ("Timestep").

Run:  .venv/bin/python benchmarks/stability.py [--n 300] [--cycles 3]

For mu = 0 and mu = 10 it runs the preparation (compaction under P, where overlaps
are largest: the top wall hits the loose pack) and a few shear cycles at a ladder of
timesteps, and prints which survive. A run fails when LAMMPS loses atoms or the
kinetic-energy check of the templates stops it. The strain rate is chosen per
timestep so that a cycle is a whole number of steps.
"""

import argparse
import tempfile

from analysis.simulate.engines import lammps
from analysis.simulate.protocol import (DT_REFUSE_FRACTION, DT_WARN_FRACTION, RunSpec,
                               hertz_contact_time)
from shear_workflow.scripting import TEMPLATE_ROOT

TEMPLATES = TEMPLATE_ROOT / "lammps"
LADDER = (4e-5, 8e-5, 1.2e-4, 1.4e-4, 1.6e-4, 1.8e-4, 2.0e-4, 2.5e-4)


def spec(mu: float, dt: float, n: int, cycles: int) -> RunSpec:
    steps_per_cycle = 4000
    rate = 4 * 0.05 / (steps_per_cycle * dt)
    return RunSpec(mu=mu, seed=1, cycles=cycles, n_mobile=n, d_small=1.0, d_big=1.4,
                   small_fraction=2 / 3, density=1.0, kn=2e8, gamma_n=11900.0,
                   pressure=98100.0, strain_amplitude=0.05, strain_rate=rate, timestep=dt,
                   compaction_time=0.4, settle_time=0.05, compaction_mu=0.0, spin=0.0,
                   transient_cycles=cycles, window_cycles=0, samples_per_cycle=20,
                   chunk_cycles=cycles)


def survives(s: RunSpec) -> tuple[bool, str]:
    with tempfile.TemporaryDirectory() as tmp:
        files = {key: f"run.{key}" for key in (*lammps.CHUNK_OUTPUTS, "data", "input",
                                                "log", "atoms", "geometry")}
        files["previous_restart"] = "run.restart"
        try:
            geometry = lammps.run_preparation(tmp, s, TEMPLATES, files)
            lammps.run_chunk(tmp, s, TEMPLATES, 0, geometry,
                             dict(files, input="chunk.in", log="chunk.log",
                                  restart="chunk.restart"))
        except lammps.EngineError as err:
            lines = str(err).splitlines()
            phase = "preparation" if "run.input" in lines[0] else "shear"
            return False, f"{phase}: {lines[-1]}"
    return True, ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300, help="mobile disks")
    parser.add_argument("--cycles", type=int, default=3)
    args = parser.parse_args()
    t_c = hertz_contact_time(98100.0, 2e8, 1.0, 1.0)
    print(f"t_c = {t_c:.3g} s: guard warns above {DT_WARN_FRACTION * t_c:.3g} s, "
          f"refuses above {DT_REFUSE_FRACTION * t_c:.3g} s")
    for mu in (0.0, 10.0):
        largest = None
        for dt in LADDER:
            ok, why = survives(spec(mu, dt, args.n, args.cycles))
            print(f"mu = {mu:>4}: dt = {dt:.2e} s (t_c / {t_c / dt:4.1f}) "
                  f"{'stable' if ok else 'UNSTABLE: ' + why}")
            if not ok:
                break
            largest = dt
        print(f"mu = {mu}: largest stable dt on the ladder {largest:.2e} s = t_c / "
              f"{t_c / largest:.1f}")


if __name__ == "__main__":
    main()
