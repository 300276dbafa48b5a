"""Engine throughput of the rendered shear chunk against a bare input with the same
physics and no output (the engine's own limit), at N = 1000 on one rank and N = 10^4
on one and two ranks.

Feeds: job_resources.MEASURED_RATE, OUTPUT_COST and MPI_EFFICIENCY; docs/cost.md
    ("Engine throughput") and docs/cluster.md.

Run:  .venv/bin/python benchmarks/bench_engine.py [--big] [--engine liggghts]
      (--big adds N = 10^4; the engine is LAMMPS unless given)

The chunk is a measurement-window chunk, the most output-heavy kind: contact samples
every 500 steps (the paper's 100 a cycle of 50,000 steps), a quarter-cycle frame and
a stroboscopic frame plus contact list every cycle. To keep the benchmark short the
drive is 10x faster than the paper's (a cycle of 5,000 steps at 10 samples a cycle),
so the per-step output density of the samples is the paper's and the per-cycle outputs
are 10x denser than the paper's: the overhead printed is an upper bound.

Each configuration runs the bare and the full input back to back, and the ratio is
taken within that pair, since the machine is shared and noisy. Times are the engine's
own "Loop time" (start-up and file set-up excluded), the wall time of the process (for
LIGGGHTS that includes the adapter's rebuilding of the contact samples) and CPU time,
which depends least on the load: the loop's (loop time times LAMMPS's "% CPU use"),
or on LIGGGHTS, whose log has no such line, that of the engine's processes, start-up
included.
"""

import argparse
import math
import resource
import tempfile
import time
from pathlib import Path

from analysis.simulate.engines import lammps, liggghts
from analysis.simulate.protocol import RunSpec
from shear_workflow.scripting import TEMPLATE_ROOT

# The adapters share run_preparation, run_chunk and loop_times.
ENGINES = {"lammps": lammps, "liggghts": liggghts}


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


def chunk(engine: str, workdir: Path, s: RunSpec, geometry: dict,
          bare: bool) -> tuple[float, float, float, int]:
    """(loop seconds, wall seconds, CPU seconds, atom-steps) of one window chunk."""
    files = names("bare" if bare else "full")
    start, cpu_start = time.perf_counter(), _children_cpu()
    ENGINES[engine].run_chunk(workdir, s, TEMPLATE_ROOT / engine, 0, geometry, files,
                              bare=bare)
    wall, process_cpu = time.perf_counter() - start, _children_cpu() - cpu_start
    log = (workdir / files["log"]).read_text()
    loop, atom_steps = ENGINES[engine].loop_times(log)
    cpu = ENGINES[engine].cpu_seconds(log)
    return loop, wall, process_cpu if math.isnan(cpu) else cpu, atom_steps


def _children_cpu() -> float:
    """User and system seconds of the finished child processes (the engine, its ranks)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def measure(n_mobile: int, ranks_list: list[int], engine: str = "lammps") -> None:
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        geometry = ENGINES[engine].run_preparation(workdir, spec(n_mobile, 1),
                                                   TEMPLATE_ROOT / engine, names("prepare"))
        for ranks in ranks_list:
            s = spec(n_mobile, ranks)
            bare = chunk(engine, workdir, s, geometry, bare=True)
            full = chunk(engine, workdir, s, geometry, bare=False)
            for name, (loop, wall, cpu, atom_steps) in (("bare", bare), ("scene", full)):
                print(f"N={n_mobile:>6} ranks={ranks} {name:>5}: loop {loop:7.2f} s  "
                      f"wall {wall:7.2f} s  cpu {cpu:7.2f} s  "
                      f"{atom_steps / loop:.3e} atom-steps/s")
            print(f"N={n_mobile:>6} ranks={ranks} output and control cost: "
                  f"{full[0] / bare[0] - 1:+.1%} (loop), {full[1] / bare[1] - 1:+.1%} "
                  f"(wall), {full[2] / bare[2] - 1:+.1%} (cpu)")
            yield ranks, bare, full


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--big", action="store_true", help="also N = 10^4 on 1 and 2 ranks")
    parser.add_argument("--engine", choices=sorted(ENGINES), default="lammps")
    args = parser.parse_args()
    list(measure(1000, [1], args.engine))
    if args.big:
        results = dict((r, (b, f)) for r, b, f in measure(10_000, [1, 2], args.engine))
        for kind, index in (("bare", 0), ("scene", 1)):
            one, two = results[1][index][0], results[2][index][0]
            print(f"N=10000 two-rank speed-up ({kind}): {one / two:.2f}x")


if __name__ == "__main__":
    main()
