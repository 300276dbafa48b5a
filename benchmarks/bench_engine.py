"""Engine throughput of the rendered shear chunk against a bare input with the same
physics and no output (the engine's own limit), at N = 1000 on one rank and N = 10^4
on one and two ranks.

Run:  .venv/bin/python benchmarks/bench_engine.py [--big]   (--big adds N = 10^4)

The chunk is a measurement-window chunk, the most output-heavy kind: contact samples
every 500 steps (the paper's 100 a cycle of 50,000 steps), a quarter-cycle frame and
a stroboscopic frame plus contact list every cycle. To keep the benchmark short the
drive is 10x faster than the paper's (a cycle of 5,000 steps at 10 samples a cycle),
so the per-step output density of the samples is the paper's and the per-cycle outputs
are 10x denser than the paper's: the overhead printed is an upper bound.

Each configuration runs the bare and the full input back to back, and the ratio is
taken within that pair, since the machine is shared and noisy. Times are LAMMPS's own
"Loop time" (start-up and file set-up excluded) and the wall time of the process.
"""

import argparse
import tempfile
import time
from pathlib import Path

from analysis.simulate.engines import lammps
from analysis.simulate.protocol import RunSpec
from shear_workflow.scripting import TEMPLATE_ROOT

TEMPLATES = TEMPLATE_ROOT / "lammps"


def spec(n_mobile: int, ranks: int) -> RunSpec:
    return RunSpec(mu=0.3, seed=1, cycles=2, n_mobile=n_mobile, d_small=1.0, d_big=1.4,
                   small_fraction=2 / 3, density=1.0, kn=2e8, gamma_n=11900.0,
                   pressure=98100.0, strain_amplitude=0.05, strain_rate=1.0,
                   timestep=4e-5, compaction_time=1.0, settle_time=0.1, compaction_mu=0.0,
                   spin=0.0, transient_cycles=0, window_cycles=2, samples_per_cycle=10,
                   chunk_cycles=2, ranks=ranks)


def names(tag: str) -> dict:
    """File names of one preparation or chunk run in the benchmark's directory."""
    files = {key: f"{tag}.{key}" for key in (*lammps.CHUNK_OUTPUTS, "data", "input", "log",
                                             "atoms", "geometry")}
    files["previous_restart"] = "prepare.restart"
    return files


def chunk(workdir: Path, s: RunSpec, geometry: dict, bare: bool) -> tuple[float, float, int]:
    """(loop seconds, wall seconds, atom-steps) of one window chunk."""
    files = names("bare" if bare else "full")
    start = time.perf_counter()
    lammps.run_chunk(workdir, s, TEMPLATES, 0, geometry, files, bare=bare)
    wall = time.perf_counter() - start
    loop, atom_steps = lammps.loop_times((workdir / files["log"]).read_text())
    return loop, wall, atom_steps


def measure(n_mobile: int, ranks_list: list[int]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        geometry = lammps.run_preparation(workdir, spec(n_mobile, 1), TEMPLATES,
                                          names("prepare"))
        for ranks in ranks_list:
            s = spec(n_mobile, ranks)
            bare = chunk(workdir, s, geometry, bare=True)
            full = chunk(workdir, s, geometry, bare=False)
            for name, (loop, wall, atom_steps) in (("bare", bare), ("scene", full)):
                print(f"N={n_mobile:>6} ranks={ranks} {name:>5}: loop {loop:7.2f} s  "
                      f"wall {wall:7.2f} s  {atom_steps / loop:.3e} atom-steps/s")
            print(f"N={n_mobile:>6} ranks={ranks} output and control cost: "
                  f"{full[0] / bare[0] - 1:+.1%} (loop), {full[1] / bare[1] - 1:+.1%} (wall)")
            yield ranks, bare, full


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--big", action="store_true", help="also N = 10^4 on 1 and 2 ranks")
    args = parser.parse_args()
    list(measure(1000, [1]))
    if args.big:
        results = dict((r, (b, f)) for r, b, f in measure(10_000, [1, 2]))
        for kind, index in (("bare", 0), ("scene", 1)):
            one, two = results[1][index][0], results[2][index][0]
            print(f"N=10000 two-rank speed-up ({kind}): {one / two:.2f}x")


if __name__ == "__main__":
    main()
