"""Question: Does splitting the shear into several LAMMPS runs (in one process, or across
    restarts, as the chunks do) change the trajectory or the observables?
Command:  .venv/bin/python studies/run_splitting.py traj; then observables SCENE_A
    SCENE_B
Answer:   The trajectory, yes (a different realisation within 1-2 cycles, chaotic growth
    of about 13 e-folds a cycle); the observables, no (within the seed-to-seed noise):
    trajectories are reproducible for the same chunk_cycles only (docs/model-choices.md,
    "Chunks").

Does splitting the shear into several LAMMPS `run`s (in one process, or across
processes through restart files, as the chunks do) change the trajectory?

Every `run` without `pre no` starts with Verlet::setup(): atoms are re-sorted, the
neighbour lists rebuilt and the pair forces evaluated once more with the *full-step*
velocities v(n) (the step's own force used the half-step v(n-1/2)); with
update->setupflag set, gran/hertz/history does not advance the shear history but
still applies the Coulomb rescaling, i.e. re-clips every capped history with v(n).
A new process (read_restart) always runs that setup.

The script takes the physics of the rendered chunk input of a finished tiny-scene run
(everything above "# ---- Monitors"), starts from the same prepared.restart, and shears
10 cycles (40000 steps) in several ways:

  A      one `run 40000`                              (reference)
  A2     the same again                               (determinism)
  Aeps   split at S with `pre no` plus a 1e-14 cm/s kick on one disk's vx
         (a round-off-size perturbation, for the growth rate)
  C      `run S`, `run 40000 upto`                    (in-process split, plain)
  Cpre   `run S`, `run 40000 upto pre no`             (in-process split, no setup)
  B      `run S`, write_restart | read_restart, `run 40000 upto`   (restart split)
  Bfix   as B, but the restart carries the last step's forces and torques
         (fix property/atom); the next process rebuilds the half-step velocities
         v - dt/2 f/m, runs its setup (`run 0`) with them, restores v(n) and continues
         with `pre no`
  proj   the chunk mechanics the templates had until the force-time sampler (a
         chunk is one `run` since) at chunk_cycles 5 for this scene:
         `run 17000`, `run 20000 upto` (the undump split), write_restart |
         read_restart, `run 40000 upto`
  projpre  proj with `pre no` on the in-process segment (after
         an `undump`, as the chunks do)
  projfix  proj with `pre no` on the in-process segment and the Bfix restart

S = 20000 (cycle 5). Dumps (x, v, omega, f, torque at %.17g) every 400 steps, every
step for 10 steps after S, and at each setup. Prints: the force change at the split's
setup, the state difference one step later, the divergence max/rms |dr| against A
over the cycles after S, and whether each run is bitwise equal to A.

Run: .venv/bin/python studies/run_splitting.py traj [--scene tiny-split3]
         [--mu 0 0.1 1.0] [--seed 1]
     .venv/bin/python studies/run_splitting.py observables SCENE_A SCENE_B [SCENE_C ...]
         (compares summary.csv of finished scenes against the seed-to-seed spread)
One core, sequential runs. Work files go to studies/run_splitting/work/ (ignored).
"""

import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

from shear_workflow import layout

ROOT = Path(__file__).resolve().parent.parent
WORK = ROOT / "studies" / "run_splitting" / "work"
TOTAL, SPLIT, PER_CYCLE = 40000, 20000, 4000
EVERY, KICK_STEPS = 400, 10
COLUMNS = "id type x y vx vy omegaz fx fy tqz"


def physics(run: dict, restart: str) -> str:
    """The physics of the first chunk input of ``run`` (its layout fields), from ``restart``."""
    text = (ROOT / layout.chunk_file(".in", chunk=0, **run)).read_text()
    head = text.split("# ---- Monitors")[0]
    lines = [f"read_restart    {restart}" if ln.startswith("read_restart") else ln
             for ln in head.splitlines()]
    return "\n".join(lines) + "\n"


def traj_dump(name: str) -> str:
    # every EVERY steps, and every step for KICK_STEPS steps after SPLIT
    m = f"(floor(step/{EVERY})+1)*{EVERY}"
    return (f"variable        next equal {m}+(step>={SPLIT})*(step<{SPLIT + KICK_STEPS})"
            f"*(step+1-{m})\n"
            f"dump            traj all custom 1 {name} {COLUMNS}\n"
            f"dump_modify     traj every v_next sort id format float %.17g\n")


def setup_dump(tag: str) -> str:
    """Writes once, on the setup step of the next run (forces as setup computed them)."""
    return (f"dump            setup_{tag} all custom 100000000 setup_{tag}.dump {COLUMNS}\n"
            f"dump_modify     setup_{tag} first yes sort id format float %.17g\n")


# The last step's forces and torques (half-step velocities) ride in the restart file:
# fix store/state N = 0 archives them when defined; re-defined with the same ID after
# read_restart it gets the archived values back.
SAVE_FORCES = ""
STORE_FORCES = """fix             saved_f all store/state 0 fx fy tqz
"""
# Rebuild half-step velocities of the mobile disks (I = m r^2 / 2), evaluate the
# setup with them, then restore the full-step ones and continue without setup.
HALF_STEP_SETUP = """fix             saved_f all store/state 0 fx fy tqz
fix             full_v all store/state 0 vx vy omegaz radius
variable        vx_full atom f_full_v[1]
variable        vy_full atom f_full_v[2]
variable        wz_full atom f_full_v[3]
variable        vx_half atom f_full_v[1]-0.5*dt*f_saved_f[1]/mass
variable        vy_half atom f_full_v[2]-0.5*dt*f_saved_f[2]/mass
variable        wz_half atom f_full_v[3]-0.5*dt*f_saved_f[3]/(0.5*mass*f_full_v[4]*f_full_v[4])
set             group mobile vx v_vx_half vy v_vy_half omega 0.0 0.0 v_wz_half
run             0 post no
set             group mobile vx v_vx_full vy v_vy_full omega 0.0 0.0 v_wz_full
"""


def variants():
    """name -> list of processes; a process is (restart in, body, restart out)."""
    P, S, T = "prepared.restart", SPLIT, TOTAL
    kick = ("variable        vkick atom vx+1e-14*(id==7)\n"
            "set             group mobile vx v_vkick\n")
    return {
        "A": [(P, traj_dump("traj0.dump") + f"run {T}\n", None)],
        "A2": [(P, traj_dump("traj0.dump") + f"run {T}\n", None)],
        "Aeps": [(P, traj_dump("traj0.dump") + f"run {S}\n" + kick
                  + f"run {T} upto pre no\n", None)],
        "C": [(P, traj_dump("traj0.dump") + f"run {S}\n" + setup_dump("c")
               + f"run {T} upto\n", None)],
        "Cpre": [(P, traj_dump("traj0.dump") + f"run {S}\nrun {T} upto pre no\n", None)],
        "B": [(P, traj_dump("traj0.dump") + f"run {S}\nwrite_restart split.restart\n", None),
              ("split.restart", traj_dump("traj1.dump") + setup_dump("b")
               + f"run {T} upto\n", None)],
        "Bfix": [(P, SAVE_FORCES + traj_dump("traj0.dump") + f"run {S}\n" + STORE_FORCES
                  + "write_restart split.restart\n", None),
                 ("split.restart", SAVE_FORCES + traj_dump("traj1.dump") + setup_dump("b")
                  + HALF_STEP_SETUP + f"run {T} upto pre no\n", None)],
        "proj": [(P, traj_dump("traj0.dump") + "run 17000\n" + setup_dump("p")
                  + f"run {S} upto\nwrite_restart split.restart\n", None),
                 ("split.restart", traj_dump("traj1.dump") + setup_dump("b")
                  + f"run {T} upto\n", None)],
        "projpre": [(P, traj_dump("traj0.dump")
                     + "dump            extra all custom 200 extra.dump id x y\n"
                     + f"run 17000\nundump extra\nrun {S} upto pre no\n"
                     + "write_restart split.restart\n", None),
                    ("split.restart", traj_dump("traj1.dump") + setup_dump("b")
                     + f"run {T} upto\n", None)],
        "projfix": [(P, SAVE_FORCES + traj_dump("traj0.dump") + "run 17000\n"
                     + f"run {S} upto pre no\n" + STORE_FORCES
                     + "write_restart split.restart\n", None),
                    ("split.restart", SAVE_FORCES + traj_dump("traj1.dump")
                     + setup_dump("b") + HALF_STEP_SETUP + f"run {T} upto pre no\n", None)],
    }


def run_variant(run: dict, workdir: Path, processes) -> None:
    workdir.mkdir(parents=True, exist_ok=True)
    for f in workdir.glob("*"):
        f.unlink()
    prepared = ROOT / layout.engine_file("prepared.restart", **run)
    (workdir / prepared.name).symlink_to(prepared.resolve())
    for k, (restart, body, _) in enumerate(processes):
        inp = workdir / f"in.{k}"
        inp.write_text(physics(run, restart) + "thermo 4000\n" + body)
        r = subprocess.run(["lmp", "-in", inp.name, "-log", f"log.{k}", "-screen", "none",
                            "-nocite"], cwd=workdir, capture_output=True, text=True)
        if r.returncode:
            log = (workdir / f"log.{k}").read_text()
            sys.exit(f"{workdir}: lmp failed\n{log[-2000:]}")


def read_dump(path: Path) -> dict:
    """{step: array (natoms, ncol)} of a LAMMPS custom dump, rows sorted by id."""
    frames, lines = {}, path.read_text().splitlines()
    i = 0
    while i < len(lines):
        step, n = int(lines[i + 1]), int(lines[i + 3])
        rows = np.array([ln.split() for ln in lines[i + 9: i + 9 + n]], dtype=float)
        frames[step] = rows
        i += 9 + n
    return frames


def trajectory(workdir: Path) -> dict:
    frames = {}
    for f in sorted(workdir.glob("traj*.dump")):
        frames.update(read_dump(f))
    return frames


def setup_frames(workdir: Path) -> dict:
    out = {}
    for f in workdir.glob("setup_*.dump"):
        out.update(read_dump(f))
    return out


COL = {c: k for k, c in enumerate(COLUMNS.split())}


def mobile(frame):
    return frame[:, COL["type"]] <= 2


def vec(frame, a, b):
    return frame[:, [COL[a], COL[b]]]


def diff_stats(fa, fb, what):
    """max and rms |difference| of a 2-vector (or scalar) column over mobile disks,
    and the rms of the reference value, for scale."""
    m = mobile(fa)
    if what == "r":
        d, ref = vec(fb, "x", "y") - vec(fa, "x", "y"), vec(fa, "x", "y")
    elif what == "v":
        d, ref = vec(fb, "vx", "vy") - vec(fa, "vx", "vy"), vec(fa, "vx", "vy")
    elif what == "f":
        d, ref = vec(fb, "fx", "fy") - vec(fa, "fx", "fy"), vec(fa, "fx", "fy")
    elif what == "w":
        d = (fb[:, COL["omegaz"]] - fa[:, COL["omegaz"]])[:, None]
        ref = fa[:, COL["omegaz"]][:, None]
    elif what == "t":
        d = (fb[:, COL["tqz"]] - fa[:, COL["tqz"]])[:, None]
        ref = fa[:, COL["tqz"]][:, None]
    mag = np.linalg.norm(d[m], axis=1)
    return mag.max(), math.sqrt((mag**2).mean()), math.sqrt((np.linalg.norm(ref[m], axis=1)**2).mean())


def traj(args):
    names = list(variants())
    table_kick, table_div, all_frames = [], [], {}
    for mu in args.mu:
        tag = "0" if float(mu) == 0 else (str(float(mu)) if "." in mu else mu)
        run = dict(scene=args.scene, mu=tag, seed=args.seed)
        if not (ROOT / layout.engine_dir(**run)).exists():
            sys.exit(f"{layout.engine_dir(**run)}: no finished run (run the workflow on the "
                     "scene first)")
        frames = {}
        for name in names:
            wd = WORK / f"mu{tag}_seed{args.seed}" / name
            run_variant(run, wd, variants()[name])
            frames[name] = (trajectory(wd), setup_frames(wd))
        all_frames[mu] = frames
        ref, _ = frames["A"]
        for name in names[1:]:
            tr, st = frames[name]
            bitwise = all(np.array_equal(ref[s], tr[s]) for s in ref)
            first_diff = next((s for s in sorted(ref) if not np.array_equal(ref[s], tr[s])), None)
            row = dict(mu=mu, run=name, bitwise=bitwise, first_diff=first_diff)
            if SPLIT in st:
                fmax, frms, fref = diff_stats(ref[SPLIT], st[SPLIT], "f")
                tmax, trms, tref = diff_stats(ref[SPLIT], st[SPLIT], "t")
                row.update(setup_df_max=fmax / fref, setup_df_rms=frms / fref,
                           setup_dt_max=tmax / tref)
            s1 = SPLIT + 1
            for what in "rvf":
                mx, rms, sc = diff_stats(ref[s1], tr[s1], what)
                row[f"d{what}1_max"] = mx / (sc if what != "r" else 1.0)
            table_kick.append(row)
            for s in sorted(ref):
                if s < SPLIT or (s - SPLIT) % EVERY:
                    continue
                mx, rms, _ = diff_stats(ref[s], tr[s], "r")
                table_div.append(dict(mu=mu, run=name, cycles=(s - SPLIT) / PER_CYCLE,
                                      max=mx, rms=rms))
    print("## Bitwise equal pairs (whole trajectory, every dumped step)")
    for mu in args.mu:
        for a, b in (("B", "C"), ("projpre", "B"), ("Cpre", "A")):
            fa, fb = all_frames[mu][a][0], all_frames[mu][b][0]
            same = all(np.array_equal(fa[s], fb[s]) for s in fa if s in fb)
            print(f"mu {mu}: {a} == {b}: {same}")
    print()
    print("## The split step (S = 20000): setup force change and the state one step later")
    print("setup_df: |f_setup - f_A(S)| / rms f_A(S) over mobile disks (force), "
          "setup_dt: same for torque;")
    print("d*1: difference at step S+1 (dr in cm; dv, df relative to their rms).")
    hdr = ["mu", "run", "bitwise", "first_diff", "setup_df_max", "setup_df_rms",
           "setup_dt_max", "dr1_max", "dv1_max", "df1_max"]
    print(" | ".join(hdr))
    for row in table_kick:
        print(" | ".join(_fmt(row.get(h, "")) for h in hdr))
    print()
    print("## Divergence from A after the split: max / rms |dr| over mobile disks (cm; "
          "d_small = 1)")
    cyc = [0, 0.1, 0.5, 1, 2, 3, 4, 5]
    print("mu | run | " + " | ".join(f"{c:g} cyc" for c in cyc))
    for mu in args.mu:
        for name in names[1:]:
            rows = {round(r["cycles"], 3): r for r in table_div
                    if r["mu"] == mu and r["run"] == name}
            cells = [(f"{rows[c]['max']:.1e}/{rows[c]['rms']:.1e}" if c in rows else "-")
                     for c in cyc]
            print(f"{mu} | {name} | " + " | ".join(cells))
    print()
    print("## Growth rate of rms |dr| (e-folds per cycle, fit where 1e-13 < rms < 1e-3 cm)")
    for mu in args.mu:
        for name in names[1:]:
            pts = [(r["cycles"], r["rms"]) for r in table_div
                   if r["mu"] == mu and r["run"] == name and 1e-13 < r["rms"] < 1e-3]
            if len(pts) >= 3:
                c, v = np.array(pts).T
                rate = np.polyfit(c, np.log(v), 1)[0]
                print(f"{mu} | {name} | {rate:.2f} e-folds/cycle over {c.min():g}-{c.max():g} cycles")


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.2e}"
    return str(v)


OBSERVABLES = ["zbar", "phi", "tmsd_1", "cbar", "eta_break", "eta_slide", "eta_lock",
               "wall_pressure"]


def observables(args):
    import pandas as pd

    tables = {s: pd.read_csv(ROOT / layout.scene_file("summary.csv", s)) for s in args.scenes}
    base_name = args.scenes[0]
    base = tables[base_name]
    print(f"## Observables: mean (sd over seeds) of {base_name}, and each other scene's "
          "per-seed difference to it")
    for other in args.scenes[1:]:
        t = tables[other]
        print(f"\n### {other} - {base_name}")
        print("mu | observable | base mean | base sd(seeds) | mean diff | max |diff| | "
              "max|diff|/sd")
        for mu, g in base.groupby("mu"):
            h = t[t.mu == mu].set_index("seed")
            g = g.set_index("seed")
            seeds = g.index.intersection(h.index)
            for obs in OBSERVABLES:
                a, b = g.loc[seeds, obs].astype(float), h.loc[seeds, obs].astype(float)
                sd = a.std(ddof=1)
                d = b - a
                ratio = abs(d).max() / sd if sd > 0 else float("nan")
                print(f"{mu:g} | {obs} | {a.mean():.5g} | {sd:.3g} | {d.mean():+.3g} | "
                      f"{abs(d).max():.3g} | {ratio:.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("traj")
    t.add_argument("--scene", default="tiny-split3")
    t.add_argument("--mu", nargs="+", default=["0", "0.1", "1.0"])
    t.add_argument("--seed", type=int, default=1)
    o = sub.add_parser("observables")
    o.add_argument("scenes", nargs="+")
    args = ap.parse_args()
    traj(args) if args.cmd == "traj" else observables(args)


if __name__ == "__main__":
    main()
