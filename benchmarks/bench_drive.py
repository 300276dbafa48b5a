"""The walls' two drives side by side (protocol.wall_drive): what the oscillator drive
saves against fix move, how exactly it keeps the walls on the drive, and how far the
runs it makes are from fix move's.

Feeds: docs/cost.md ("The walls' drive") and docs/model-choices.md ("The walls' drive").

Run:  .venv/bin/python benchmarks/bench_drive.py [--n 1000] [--seeds 3] [--cycles 30]
      [--mu 0.1] [--engine liggghts]

For each seed one preparation (the default scene's protocol: 5000 steps a cycle) and,
from its restart, one chunk of ``--cycles`` cycles with each drive, in alternating
order. Printed:

1. the walls' orbit: the largest distance of a bottom or side wall disk from
   x0 + A sin(omega t) at the stroboscopic frames (t a whole cycle) and at the window's
   frame at maximal strain, per drive;
2. the first steps: the largest distance between the two drives' mobile disks after 1,
   10, 100 and 1000 steps from the seed-1 restart, beside the distance between fix
   move on one and on two MPI ranks (the same physics summed in another order: what
   round-off alone does to this chaotic system);
3. observables over the cycles after the first third: the wall pressure the pack
   exerts (over P), the mean contact number of the mobile disks and their one-cycle
   TMSD (d^2 units), mean and seed scatter per drive, and the difference of the drives
   (paired by seed) with its standard error over the seeds (with two seeds, one degree
   of freedom: read the s.e., not the ratio);
4. cost: the loop time and the share of Modify (every fix) in it (LAMMPS; LIGGGHTS's
   log has no such line), and the median ratio oscillator / move of the paired runs.
"""

import argparse
import re
import statistics
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from analysis.common import dumps
from analysis.simulate.engines import lammps, liggghts
from analysis.simulate.protocol import RunSpec, window_outputs
from shear_workflow.scripting import TEMPLATE_ROOT

ENGINES = {"lammps": lammps, "liggghts": liggghts}
DRIVES = ("oscillator", "move")
STEPS_SEEN = (1, 10, 100, 1000)
FULL_PRECISION = {"lammps": "format float %.17g", "liggghts": 'format "%d %.17g %.17g"'}
_MODIFY = re.compile(r"^Modify\s*\|.*\|\s*([0-9.]+)\s*$", re.M)
MOBILE, BOTTOM, SIDE = (1, 2), 3, 5


def spec(n_mobile: int, mu: float, seed: int, cycles: int) -> RunSpec:
    """The default scene's protocol; the window is the last cycle (4 samples)."""
    return RunSpec(mu=mu, seed=seed, cycles=cycles, n_mobile=n_mobile, d_small=1.0,
                   d_big=1.4, small_fraction=2 / 3, density=1.0, kn=2e8, gamma_n=11900.0,
                   pressure=98100.0, strain_amplitude=0.05, strain_rate=0.5, timestep=8e-5,
                   compaction_time=0.6, settle_time=0.1, compaction_mu=0.0, spin=0.25,
                   transient_cycles=cycles - 1, window_cycles=1, samples_per_cycle=4,
                   chunk_cycles=cycles)


def names(tag: str) -> dict:
    files = {key: f"{tag}.{key}" for key in (*lammps.CHUNK_OUTPUTS, "data", "input", "log",
                                             "atoms", "geometry")}
    files["previous_restart"] = "prepare.restart"
    return files


POSITIONS = {k: k for k in ("id", "xu", "yu")}


def frame(path, columns=POSITIONS) -> dict:
    """The one frame of a dump, {column: values in atom-id order}."""
    return dumps.read_frame(path, columns).columns


def frames(path, steps, n_atoms: int, columns=POSITIONS) -> list[dict]:
    """The dump's frames, one at each of ``steps`` (read_sequence checks it), each
    {column: values in atom-id order}."""
    return [block.frame(k)
            for block in dumps.read_sequence([path], columns, "atom", steps, rows=n_atoms)
            for k in range(len(block))]


def chunk_frames(workdir: Path, tag: str, s: RunSpec, n_atoms: int) -> tuple[list, list]:
    """The stroboscopic frames (every cycle, with contact counts) and the window's frames
    at maximal strain of a one-chunk run."""
    per_cycle = s.steps.per_cycle
    quarter = window_outputs((0, s.cycles), s.window, s.steps)[1]
    strobe = frames(workdir / f"{tag}.strobe", range(per_cycle, s.cycles * per_cycle + 1,
                                                     per_cycle), n_atoms,
                    dict(POSITIONS, c_ncontact="c_ncontact"))
    return strobe, frames(workdir / f"{tag}.quarter",
                          range(quarter.first, quarter.last + 1, per_cycle), n_atoms)


def orbit_error(frame: dict, rest: dict, types, amplitude) -> float:
    """Largest |x - (x0 + A sin(omega t))| of the driven wall disks in ``frame``, whose
    drive phase gives sin = ``amplitude`` (0 at a whole cycle, 1 at maximal strain)."""
    driven = np.isin(types, (BOTTOM, SIDE))
    a = np.where(types == BOTTOM, rest["shift_bottom"], rest["shift_side"])
    return float(np.abs(frame["xu"] - rest["xu"] - amplitude * a)[driven].max())


def rest_state(workdir: Path, s: RunSpec, geometry: dict) -> tuple[dict, np.ndarray]:
    """The prepared positions, each wall disk's drive amplitude, and the atom types."""
    atoms = frame(workdir / "prepare.atoms", dict(POSITIONS, type="type"))
    gamma0, pivot = s.strain_amplitude, geometry["pivot"]
    return {"xu": atoms["xu"], "shift_bottom": gamma0 * (pivot - 0.0),
            "shift_side": gamma0 * (pivot - atoms["yu"])}, atoms["type"].astype(int)


def observables(workdir: Path, tag: str, types, s: RunSpec, strobe: list) -> dict:
    mobile = np.isin(types, MOBILE)
    kept = strobe[len(strobe) // 3:]
    xy = np.stack([np.column_stack([f["xu"], f["yu"]])[mobile] for f in kept])
    tmsd = float((np.diff(xy, axis=0) ** 2).sum(-1).mean()) / s.d_small ** 2
    z = float(np.mean([f["c_ncontact"][mobile].mean() for f in kept]))
    wall = np.loadtxt(workdir / f"{tag}.wall", comments="#")
    pressure = float(wall[len(wall) // 3:, 1].mean()) / s.pressure
    log = (workdir / f"{tag}.log").read_text()
    loop, _ = lammps.loop_times(log)
    modify = _MODIFY.findall(log)
    return {"pressure / P": pressure, "Z (mobile)": z, "one-cycle TMSD": tmsd,
            "loop (s)": loop, "Modify %": float(modify[-1]) if modify else float("nan")}


def run_drive(engine, workdir: Path, s: RunSpec, geometry: dict, drive: str) -> str:
    tag = f"seed{s.seed}_{drive}"
    files = dict(names(tag), previous_restart="prepare.restart")
    ENGINES[engine].run_chunk(workdir, replace(s, wall_drive=drive), TEMPLATE_ROOT / engine,
                              0, geometry, files)
    return tag


def first_steps(engine, workdir: Path, s: RunSpec, geometry: dict) -> dict[str, list[float]]:
    """Mobile positions after STEPS_SEEN steps: each drive on one rank, move on two."""
    positions = {}
    for label, drive, ranks in (("oscillator", "oscillator", 1), ("move", "move", 1),
                                ("move, 2 ranks", "move", 2)):
        tag = "first_" + label.replace(", ", "_").replace(" ", "")
        files = dict(names(tag), previous_restart="prepare.restart")
        adapter = ENGINES[engine]
        params = adapter.chunk_params(replace(s, wall_drive=drive, ranks=ranks),
                                      lammps.box_width(s.n_mobile), 0, geometry, files, bare=True)
        text = adapter.render(TEMPLATE_ROOT / engine, "chunk.in.j2", params)
        run_line = re.search(r"^run\s+\d+ upto$", text, re.M)[0]
        text = text.replace(run_line, "".join(
            f"run             {k} upto\n"
            f"write_dump      all custom {tag}.{k}.dump id xu yu modify sort id {FULL_PRECISION[engine]}\n"
            for k in STEPS_SEEN))
        (workdir / f"{tag}.in").write_text(text)
        adapter.run(f"{tag}.in", f"{tag}.log", ranks=ranks, cwd=workdir)
        positions[label] = [frame(workdir / f"{tag}.{k}.dump") for k in STEPS_SEEN]
    types = frame(workdir / "prepare.atoms", dict(POSITIONS, type="type"))["type"].astype(int)
    mobile = np.isin(types, MOBILE)

    def distance(a, b):
        return [float(np.hypot(p["xu"] - q["xu"], p["yu"] - q["yu"])[mobile].max())
                for p, q in zip(positions[a], positions[b])]

    return {"oscillator - move": distance("oscillator", "move"),
            "move 1 rank - 2 ranks": distance("move", "move, 2 ranks")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--cycles", type=int, default=30)
    parser.add_argument("--mu", type=float, default=0.1)
    parser.add_argument("--engine", choices=ENGINES, default="lammps")
    args = parser.parse_args()
    found = {d: [] for d in DRIVES}
    orbit = {d: [0.0, 0.0] for d in DRIVES}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, args.seeds + 1):
            workdir = Path(tmp, f"seed{seed}")
            workdir.mkdir()
            s = spec(args.n, args.mu, seed, args.cycles)
            geometry = ENGINES[args.engine].run_preparation(workdir, s, TEMPLATE_ROOT / args.engine,
                                                            names("prepare"))
            rest, types = rest_state(workdir, s, geometry)
            if seed == 1:
                steps = first_steps(args.engine, workdir, s, geometry)
            for drive in DRIVES if seed % 2 else DRIVES[::-1]:
                tag = run_drive(args.engine, workdir, s, geometry, drive)
                strobe, quarter = chunk_frames(workdir, tag, s, len(types))
                found[drive].append(observables(workdir, tag, types, s, strobe))
                orbit[drive][0] = max(orbit[drive][0], *(orbit_error(f, rest, types, 0.0)
                                                          for f in strobe))
                orbit[drive][1] = max(orbit[drive][1], *(orbit_error(f, rest, types, 1.0)
                                                          for f in quarter))
    report(args, found, orbit, steps)


def report(args, found: dict, orbit: dict, steps: dict) -> None:
    print(f"N = {args.n}, mu = {args.mu}, {args.seeds} seeds x {args.cycles} cycles "
          f"(5000 steps a cycle), {args.engine} on one rank\n")
    print("Walls' orbit, largest |x - (x0 + A sin(omega t))| (cm):")
    print("| drive | whole cycles | maximal strain |\n|---|---|---|")
    for d in DRIVES:
        print(f"| {d} | {orbit[d][0]:.1e} | {orbit[d][1]:.1e} |")
    print("\nFirst steps, largest distance between mobile disks (cm):")
    print("| runs | " + " | ".join(f"{k} steps" for k in STEPS_SEEN) + " |")
    print("|---" * (len(STEPS_SEEN) + 1) + "|")
    for label, values in steps.items():
        print(f"| {label} | " + " | ".join(f"{v:.1e}" for v in values) + " |")
    print(f"\nObservables over cycles {args.cycles // 3} to {args.cycles}, mean (seed sd):")
    keys = list(found[DRIVES[0]][0])
    print("| quantity | " + " | ".join(DRIVES) + " | oscillator - move (s.e.) | / s.e. |")
    print("|---" * (len(DRIVES) + 3) + "|")
    for key in keys:
        values = {d: np.array([r[key] for r in found[d]]) for d in DRIVES}
        cells = [f"{v.mean():.6g} ({v.std(ddof=1):.2g})" for v in values.values()]
        diff = values["oscillator"] - values["move"]
        se = diff.std(ddof=1) / np.sqrt(len(diff))
        cells.append(f"{diff.mean():+.2g} ({se:.2g})")
        cells.append(f"{diff.mean() / se:+.2f}" if se > 0 else "-")
        print(f"| {key} | " + " | ".join(cells) + " |")
    ratio = statistics.median(o["loop (s)"] / m["loop (s)"]
                              for o, m in zip(found["oscillator"], found["move"]))
    print(f"\nLoop time oscillator / move, median of {args.seeds} pairs: {ratio:.3f}")


if __name__ == "__main__":
    main()
