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
import json
import tempfile
import time
from pathlib import Path

from analysis.engines import lammps
from analysis.protocol import RunSpec
from analysis.scene import build_scene
from scripting import TEMPLATE_ROOT

TEMPLATES = TEMPLATE_ROOT / "lammps"


def spec(n_mobile: int, ranks: int) -> RunSpec:
    return RunSpec(mu=0.3, seed=1, cycles=2, n_mobile=n_mobile, d_small=1.0, d_big=1.4,
                   small_fraction=2 / 3, density=1.0, kn=2e8, gamma_n=11900.0,
                   pressure=98100.0, strain_amplitude=0.05, strain_rate=1.0,
                   timestep=4e-5, compaction_time=1.0, settle_time=0.1, compaction_mu=0.0,
                   spin=0.0, transient_cycles=0, window_cycles=2, samples_per_cycle=10,
                   chunk_cycles=2, ranks=ranks)


def prepare(workdir: Path, s: RunSpec) -> dict:
    scene = build_scene(s.n_mobile, s.seed)
    lammps.write_data(scene, workdir / "scene.data")
    files = dict(atoms="atoms.dump", contacts="contacts.dump", geometry="geometry.json",
                 restart="prepared.restart")
    params = lammps.prepare_params(s, scene.width, files)
    params.data_file = "scene.data"
    (workdir / "prepare.in").write_text(lammps.render(TEMPLATES, "prepare.in.j2", params))
    lammps.run("prepare.in", "log.prepare", ranks=s.ranks, cwd=workdir)
    return dict(width=scene.width, geometry=json.loads((workdir / "geometry.json").read_text()))


def chunk(workdir: Path, s: RunSpec, setup: dict, bare: bool) -> tuple[float, float, int]:
    """(loop seconds, wall seconds, atom-steps) of one window chunk."""
    tag = "bare" if bare else "full"
    files = {key: f"{tag}.{key}" for key in
             ("restart", "strobe", "cycle_contacts", "quarter", "samples", "wall", "drive")}
    files["previous_restart"] = "prepared.restart"
    params = lammps.chunk_params(s, setup["width"], 0, setup["geometry"], files, bare=bare)
    (workdir / f"{tag}.in").write_text(lammps.render(TEMPLATES, "chunk.in.j2", params))
    start = time.perf_counter()
    lammps.run(f"{tag}.in", f"log.{tag}", ranks=s.ranks, cwd=workdir)
    wall = time.perf_counter() - start
    loop, atom_steps = lammps.loop_times((workdir / f"log.{tag}").read_text())
    return loop, wall, atom_steps


def measure(n_mobile: int, ranks_list: list[int]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        setup = prepare(workdir, spec(n_mobile, 1))
        for ranks in ranks_list:
            s = spec(n_mobile, ranks)
            bare = chunk(workdir, s, setup, bare=True)
            full = chunk(workdir, s, setup, bare=False)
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
