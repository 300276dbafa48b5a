"""What each fix and monitor of the LAMMPS shear chunk costs: the rendered chunk run
side by side with copies that each leave one part out, from the same restart.

Feeds: docs/cost.md (the cost of each fix and monitor of the shear chunk).

Run:  .venv/bin/python benchmarks/bench_fixes.py [--n 1000 10000] [--repeats 3]
      [--only "move drive" ...]
      .venv/bin/python benchmarks/bench_fixes.py --callgrind 1000 [--n 1000]

``--callgrind STEPS`` counts instructions instead of timing (valgrind's callgrind,
STEPS steps of each variant): the same count on a loaded machine as on a quiet one,
so small savings are seen that the timings' noise hides, and each fix's own count
(inclusive, of the engine's functions) is printed beside the loop's.

The chunk is an ordinary (not a measurement-window) chunk of the default scene's
protocol: 5000 steps a cycle, 100 samples a cycle, two cycles. Each variant removes
one part from the rendered input (a variant that leaves out the drive or the top wall
is not the physics; it only measures what that part costs the loop):

- drive: the walls' drive (the oscillators' springs, force reset and integrator);
- spin average: `fix ave/atom` of omega at every step (the strobe dump takes omega);
- wall and drive logs: the two `fix ave/time` of the wall height and pressure and the
  drive's position (group reductions);
- thermo and halt: the thermo output and the blow-up check;
- top wall: its push and `fix rigid` (the wall is left in place);
- sampler: the Python contact sampler and its computes;
- bare: the benchmark input with the same physics and no output at all;
- move drive (not left out: the same motion another way): the drive of earlier
  versions, `fix move variable` with formulas of t (protocol.wall_drive: move), from
  the same restart (at a whole cycle the walls are at rest positions either way).

`fix enforce2d` cannot be left out: without it the Debian LAMMPS (29 Sep 2021)
segfaults in the neighbour-list build within the chunk.

The variants run in a rotating order, `--repeats` times; each variant's figure is the
median of its loop times, and its saving the median of its ratios to the full input
of the same round (the machine is shared: ratios within a round, not across). The
engine's own breakdown gives the share of "Modify" (every fix) in the loop.
"""

import argparse
import re
import shutil
import statistics
import subprocess
import tempfile
from dataclasses import replace
from pathlib import Path

from analysis.simulate.engines import lammps, shared
from analysis.simulate.protocol import RunSpec, protocol_steps
from shear_workflow.scripting import TEMPLATE_ROOT

TEMPLATES = TEMPLATE_ROOT / "lammps"
_MODIFY = re.compile(r"^Modify\s*\|.*\|\s*([0-9.]+)\s*$", re.M)


def spec(n_mobile: int) -> RunSpec:
    """The default scene's protocol; chunk 1 (cycles 2 to 4) lies outside the window."""
    return RunSpec(mu=0.1, seed=1, cycles=4, n_mobile=n_mobile, d_small=1.0, d_big=1.4,
                   small_fraction=2 / 3, density=1.0, kn=2e8, gamma_n=11900.0,
                   pressure=98100.0, strain_amplitude=0.05, strain_rate=0.5, timestep=8e-5,
                   compaction_time=0.6, settle_time=0.1, compaction_mu=0.0, spin=0.25,
                   transient_cycles=0, window_cycles=1, samples_per_cycle=100,
                   chunk_cycles=2)


def drop(text: str, *patterns: str) -> str:
    """``text`` without the lines that start with any of ``patterns`` (a command and its
    id, e.g. "fix drive_hold")."""
    lines = text.splitlines()
    kept = [line for line in lines if not any(line.startswith(p) for p in patterns)]
    if len(kept) == len(lines):
        raise ValueError(f"none of {patterns} is in the chunk input: the template changed")
    return "\n".join(kept) + "\n"


def variants(full: str, bare: str, move: str) -> dict[str, str]:
    no_spin = drop(full, "fix             omega_cycle").replace("f_omega_cycle", "c_omega_z")
    return {
        "full": full,
        "drive": drop(full, "fix             drive_hold", "if              \"$(count(driven_",
                      "fix             drive_integrate"),
        "spin average": no_spin,
        "wall and drive logs": drop(full, "fix             wall_log", "fix             drive_log"),
        "thermo and halt": drop(full, "thermo ", "fix             blowup"),
        "top wall": drop(full, "fix             push", "fix             top_wall"),
        "sampler": drop(full, "python          sample_contacts", "fix             sample_contacts",
                        "compute         sampled_ids", "compute         sampled_forces"),
        "bare": bare,
        "move drive": move,
    }


def names(tag: str) -> dict:
    files = {key: f"{tag}.{key}" for key in (*lammps.CHUNK_OUTPUTS, "data", "input", "log",
                                             "atoms", "geometry")}
    files["previous_restart"] = "prepare.restart"
    return files


def inputs(workdir: Path, s: RunSpec) -> dict[str, str]:
    """Prepare, run chunk 0, and render chunk 1 (full and bare) from its restart."""
    geometry = lammps.run_preparation(workdir, s, TEMPLATES, names("prepare"))
    first = names("chunk0")
    lammps.run_chunk(workdir, s, TEMPLATES, 0, geometry, first)
    rendered = {}
    for name, bare, drive in (("full", False, s.wall_drive), ("bare", True, s.wall_drive),
                              ("move", False, "move")):
        files = dict(names("chunk1"), previous_restart=first["restart"])
        params = lammps.chunk_params(replace(s, wall_drive=drive), lammps.box_width(s.n_mobile),
                                     1, geometry, dict(files, sampler="chunk1.sampler.py"),
                                     bare=bare)
        rendered[name] = lammps.render(TEMPLATES, "chunk.in.j2", params)
        if name == "full":
            (workdir / "chunk1.sampler.py").write_text(
                lammps.render(TEMPLATES, "contact_sampler.py.j2", lammps.sampler_params(params)))
    return variants(**rendered)


def run_variant(workdir: Path, name: str, text: str) -> tuple[float, float]:
    """(loop seconds, Modify's share of the loop in %) of one run of a variant."""
    tag = name.replace(" ", "_")
    (workdir / f"{tag}.in").write_text(text)
    lammps.run(f"{tag}.in", f"{tag}.log", cwd=workdir)
    log = (workdir / f"{tag}.log").read_text()
    loop, _ = lammps.loop_times(log)
    modify = _MODIFY.findall(log)
    return loop, float(modify[-1]) if modify else float("nan")


def measure(n_mobile: int, repeats: int, only: list[str] | None) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        texts = inputs(workdir, spec(n_mobile))
        if only:
            unknown = sorted(set(only) - set(texts))
            if unknown:
                raise SystemExit(f"--only: no variant {unknown}; the variants: {list(texts)}")
            texts = {name: texts[name] for name in dict.fromkeys(["full", *only])}
        order = list(texts)
        loops = {name: [] for name in order}
        modify = {name: [] for name in order}
        ratios = {name: [] for name in order}
        for round_ in range(repeats):
            turn = order[round_ % len(order):] + order[:round_ % len(order)]
            found = {name: run_variant(workdir, name, texts[name]) for name in turn}
            for name, (loop, share) in found.items():
                loops[name].append(loop)
                modify[name].append(share)
                ratios[name].append(loop / found["full"][0])
        print(f"N = {n_mobile}: two cycles of 5000 steps, medians of {repeats}")
        print("| left out | loop (s) | loop / full | saves | Modify % of loop |")
        print("|---|---|---|---|---|")
        for name in order:
            ratio = statistics.median(ratios[name])
            print(f"| {name} | {statistics.median(loops[name]):.2f} | {ratio:.3f} | "
                  f"{1 - ratio:+.1%} | {statistics.median(modify[name]):.1f} |")


# The engine's functions whose inclusive instruction counts --callgrind prints.
COUNTED = {"loop": "Verlet::run", "fix move": "FixMove::", "springs": "FixSpringSelf::",
           "setforce": "FixSetForce::", "nve (walls)": "FixNVE::", "nve/sphere": "FixNVESphere::",
           "rigid top wall": "FixRigid::", "enforce2d": "FixEnforce2D::",
           "spin average": "FixAveAtom::", "pair": "PairGranHertzHistory::compute"}


def instructions(workdir: Path, name: str, text: str, start: int,
                 steps: int) -> dict[str, int]:
    """Inclusive instruction counts (``COUNTED``) of a variant's ``steps`` steps from
    its chunk's first step ``start``."""
    tag = name.replace(" ", "_")
    run_line = re.search(r"^run\s+\d+ upto$", text, re.M)[0]
    (workdir / f"{tag}.in").write_text(text.replace(run_line, f"run {start + steps} upto"))
    out = workdir / f"{tag}.cg"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                    shutil.which(lammps.BINARY), "-in", f"{tag}.in", "-log", f"{tag}.log",
                    "-screen", "none"], cwd=workdir, env=shared.engine_env(), check=True,
                   capture_output=True)
    table = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100",
                            str(out)], capture_output=True, text=True, check=True).stdout
    counts = {}
    for line in table.splitlines():
        found = re.match(r"\s*([\d,]+) \(.*\)\s+\?\?\?:LAMMPS_NS::(\S+)\(", line)
        if not found:
            continue
        function = found[2]
        for label, prefix in COUNTED.items():
            if function.startswith(prefix) and (
                    label == "loop" or function.split("::")[1] in INTEGRATION_HOOKS):
                counts[label] = counts.get(label, 0) + int(found[1].replace(",", ""))
    return counts


# The per-step entry points of a fix: summing them counts its whole cost once.
INTEGRATION_HOOKS = {"initial_integrate", "final_integrate", "post_force", "end_of_step",
                     "compute"}


def count(n_mobile: int, steps: int) -> None:
    if shutil.which("valgrind") is None or shutil.which("callgrind_annotate") is None:
        raise SystemExit("--callgrind needs valgrind and callgrind_annotate "
                         "(Debian: apt-get install valgrind)")
    s = spec(n_mobile)
    start = s.chunk_cycles * protocol_steps(s.period, s.timestep, s.samples_per_cycle).per_cycle
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        texts = inputs(workdir, s)
        found = {name: instructions(workdir, name, text, start, steps)
                 for name, text in texts.items()}
    full = found["full"]["loop"]
    print(f"N = {n_mobile}: {steps} steps under callgrind, instructions (millions)")
    print("| variant | loop | loop / full | " + " | ".join(list(COUNTED)[1:]) + " |")
    print("|---" * (len(COUNTED) + 2) + "|")
    for name, counts in found.items():
        cells = " | ".join(f"{counts.get(label, 0) / 1e6:.0f}" for label in list(COUNTED)[1:])
        print(f"| {name} | {counts['loop'] / 1e6:.0f} | {counts['loop'] / full:.3f} | {cells} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[1000])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", nargs="+", metavar="VARIANT",
                        help="time only these variants beside the full input")
    parser.add_argument("--callgrind", type=int, metavar="STEPS",
                        help="count instructions of STEPS steps instead of timing")
    args = parser.parse_args()
    for n in args.n:
        count(n, args.callgrind) if args.callgrind else measure(n, args.repeats, args.only)


if __name__ == "__main__":
    main()
