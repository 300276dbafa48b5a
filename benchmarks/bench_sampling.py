"""Engine time of the force-time contact sampler against the end-of-step dump it
replaced, on the same window chunk of the default scene (N = 1000, T = 5000 steps,
100 contact samples a cycle), with a bare input (no output) as the floor.

Feeds: docs/cost.md (the contact sampler's cost against the dump it replaced).

Run:  .venv/bin/python benchmarks/bench_sampling.py [--cycles 2] [--repeats 3]

The chunk is rendered by the adapter (templates/lammps/chunk.in.j2 with its sampler);
the "dump" variant is the same input with the sampler's lines replaced by the two
`dump local` commands the templates used before (contacts every cycle and every
sample, %.12g text), so the two differ only in how the same records are taken. The
variants run interleaved, `--repeats` times each, because the machine is shared and
noisy; the ratios printed are of the medians. Times are LAMMPS's own "Loop time" and
the CPU time of the same loop (loop time x its "% CPU use"), which a shared machine
inflates far less.
"""

import argparse
import statistics
import tempfile
from pathlib import Path

from analysis.simulate.engines import lammps, shared
from analysis.simulate.protocol import RunSpec
from analysis.simulate.scene import box_width
from shear_workflow.scripting import TEMPLATE_ROOT

TEMPLATES = TEMPLATE_ROOT / "lammps"
SAMPLER_START = "# ---- Contact records at force time"
SAMPLER_END = "post_force sample_contacts\n"
END_OF_STEP_DUMPS = """# ---- Contact records by end-of-step dumps (the replaced reading)
compute         pair_ids all property/local patom1 patom2 cutoff radius
compute         pair_forces all pair/local force p4 cutoff radius
dump            cycle_contacts all local {P} {cycle} c_pair_ids[1] c_pair_ids[2] c_pair_forces[1] c_pair_forces[2]
dump_modify     cycle_contacts delay {start} format float %.12g
dump            samples all local {S} {samples} c_pair_ids[1] c_pair_ids[2] c_pair_forces[1] c_pair_forces[2]
dump_modify     samples delay {first} format float %.12g
"""


def spec(cycles: int) -> RunSpec:
    """The default scene's window (config.yaml), one chunk of ``cycles`` cycles."""
    return RunSpec(mu=0.1, seed=1, cycles=cycles, n_mobile=1000, d_small=1.0, d_big=1.4,
                   small_fraction=2 / 3, density=1.0, kn=2e8, gamma_n=11900.0,
                   pressure=98100.0, strain_amplitude=0.05, strain_rate=0.5, timestep=8e-5,
                   compaction_time=1.0, settle_time=0.1, compaction_mu=0.0, spin=0.0,
                   transient_cycles=0, window_cycles=cycles, samples_per_cycle=100,
                   chunk_cycles=cycles)


def render(workdir: Path, s: RunSpec, geometry: dict, variant: str) -> str:
    """Write the chunk input of ``variant`` (bare, sampler, dump); return its name."""
    files = {key: f"{variant}.{key}" for key in lammps.CHUNK_OUTPUTS}
    files.update(previous_restart="prepare.restart", sampler=f"{variant}.sampler.py")
    p = lammps.chunk_params(s, box_width(s.n_mobile), 0, geometry, files,
                            bare=variant == "bare")
    text = lammps.render(TEMPLATES, "chunk.in.j2", p)
    if variant == "dump":
        start = text.index(SAMPLER_START)
        end = text.index(SAMPLER_END) + len(SAMPLER_END)
        text = text[:start] + END_OF_STEP_DUMPS.format(
            P=s.steps.per_cycle, S=s.steps.per_sample, start=p.start_step + 1,
            first=p.samples.first, cycle=files["cycle_contacts"],
            samples=files["samples"]) + text[end:]
    (workdir / files["sampler"]).write_text(
        lammps.render(TEMPLATES, "contact_sampler.py.j2", lammps.sampler_params(p)))
    (workdir / f"{variant}.in").write_text(text)
    return variant


def loop_seconds(workdir: Path, variant: str, s: RunSpec) -> tuple[float, float]:
    """(loop, CPU) seconds of one run of ``variant``."""
    for key in lammps.RECORD_OUTPUTS:
        shared.rank_record_path(workdir / f"{variant}.{key}", 0).unlink(missing_ok=True)
    lammps.run(f"{variant}.in", f"{variant}.log", cwd=workdir)
    if variant == "sampler":
        for key in lammps.RECORD_OUTPUTS:
            shared.merge_rank_records(workdir / f"{variant}.{key}", 1)
    log = (workdir / f"{variant}.log").read_text()
    return lammps.loop_times(log)[0], lammps.cpu_seconds(log)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    s = spec(args.cycles)
    variants = ("bare", "sampler", "dump")
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        prepare = {k: f"prepare.{k}" for k in ("data", "atoms", "geometry", "restart")}
        prepare.update(input="prepare.in", log="prepare.log")
        geometry = lammps.run_preparation(workdir, s, TEMPLATES, prepare)
        for v in variants:
            render(workdir, s, geometry, v)
        times = {v: [] for v in variants}
        for _ in range(args.repeats):
            for v in variants:
                times[v].append(loop_seconds(workdir, v, s))
        sizes = {v: sum(f.stat().st_size for f in workdir.glob(f"{v}.*")
                        if f.suffix in (".cycle_contacts", ".samples"))
                 for v in ("sampler", "dump")}
    print(f"default-scene window chunk: N = 1000, {args.cycles} cycles of "
          f"{s.steps.per_cycle} steps, 100 samples a cycle, {args.repeats} repeats each")
    for k, clock in enumerate(("loop", "CPU")):
        median = {v: statistics.median(t[k] for t in times[v]) for v in variants}
        for v in variants:
            print(f"  {clock:>4} {v:>7}: {median[v]:6.2f} s (median of "
                  f"{', '.join(f'{t[k]:.2f}' for t in times[v])})")
        print(f"  {clock:>4} force-time sampler / end-of-step dump: "
              f"{median['sampler'] / median['dump']:.3f}; over bare: sampler "
              f"{median['sampler'] / median['bare'] - 1:+.1%}, dump "
              f"{median['dump'] / median['bare'] - 1:+.1%}")
    print(f"  contact files: sampler {sizes['sampler'] / 1e6:.1f} MB (binary float64), "
          f"dump {sizes['dump'] / 1e6:.1f} MB (%.12g text)")


if __name__ == "__main__":
    main()
