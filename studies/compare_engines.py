"""Question: Do LAMMPS and LIGGGHTS give the same observables on the same scene, and at
    what cost per cycle?
Command:  .venv/bin/python studies/compare_engines.py --seeds 1 2 3 4
Answer:   Yes within the seed-to-seed noise on the tiny scene, both reading exact
    contact states (the table of docs/engines.md).

The tiny scene on both engines, several seeds each: Z-bar, C-bar, phi, the etas and
the engine's time per cycle per mu, and what the Coulomb cap difference does. The
LIGGGHTS samples are the force-time spring part (exact states, LIGGGHTS_NOTES.md), so
over_cap is 0 there by construction; ``misread`` is the fraction of LIGGGHTS samples
that the engine's own end-of-step dump would have given the wrong state (from the
chunk logs). The LAMMPS samples are whatever its templates read (on a branch without
the force-time reader, the end-of-step dump local: about half of its sliding samples
read as locked, engine-notes.md).

Run:  .venv/bin/python studies/compare_engines.py [--seeds 1 2 3 4] [--workdir DIR]

Each engine runs configs/tiny.yaml or configs/tiny-liggghts.yaml with the given seeds
through the real workflow (up to summary_scene, one job at a time on one core), in
DIR (a temporary directory unless given; a given one is reused, so a second call only
prints). Time per cycle is the engine's own loop time of the shear chunks over the
cycles run, measured while another engine job shares the machine.
"""

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from shear_workflow import layout
from analysis.constraints import reduction
from analysis.common.contact_states import EPS
from analysis.simulate.engines import adapter
from analysis.store.netcdf import open_traj

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {"lammps": ROOT / "configs" / "tiny.yaml",
           "liggghts": ROOT / "configs" / "tiny-liggghts.yaml"}
SCALARS = ["zbar", "cbar", "phi", "eta_break", "eta_slide", "eta_lock", "s_per_cycle",
           "over_cap", "over_cap_ratio", "cbar_sticking", "eta_slide_sticking", "misread"]


def scene_config(engine: str, seeds: list[int], workdir: Path) -> tuple[Path, dict]:
    cfg = yaml.safe_load(CONFIGS[engine].read_text())
    cfg.pop("speed_vs_error", None)
    cfg["scene"] = f"compare-{engine}"
    cfg["sweep"]["seeds"] = seeds
    path = workdir / f"{engine}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path, cfg


def run_scene(config: Path, workdir: Path) -> None:
    cmd = [sys.executable, "-m", "snakemake", "--cores", "1", "-s", str(ROOT / "Snakefile"),
           "--directory", str(workdir), "--configfile", str(config), "--until",
           "summary_scene", "--quiet"]
    subprocess.run(cmd, check=True, capture_output=True)


def over_cap(contacts_nc: Path, mu: float) -> tuple[float, float]:
    """(fraction of the window's contact samples with |Ft| > mu |Fn| (1 + eps), the
    median |Ft| / (mu |Fn|) of those); NaN at mu = 0, where the ratio is undefined.
    The contact states count such a sample as sliding (C = 1)."""
    if mu == 0:
        return np.nan, np.nan
    with xr.open_dataset(contacts_nc) as ds:
        fn, ft = ds["fn"].values, ds["ft"].values
    ratio = ft[fn > 0] / (mu * fn[fn > 0])
    over = ratio > 1 + EPS
    return float(np.mean(over)), float(np.median(ratio[over])) if over.any() else np.nan


def as_sticking(run_dir: Path, mu: float, samples_per_cycle: int) -> tuple[float, float]:
    """(C-bar, eta_slide) of the run's window with every sample over the cap counted
    as sticking (its |Ft| set to 0, so C = 2), through the workflow's own reduction:
    how much of the engines' difference is the classification of those samples."""
    with xr.open_dataset(run_dir / "contacts.nc") as ds, \
            open_traj(run_dir / "traj.nc") as traj:
        samples = ds.load()
        wall = traj["wall"].values.astype(bool)
    if mu > 0:
        over = samples["ft"].values > mu * samples["fn"].values * (1 + EPS)
        samples["ft"].values[over] = 0.0
    reduced = reduction.reduce_contacts(samples, wall, mu, samples_per_cycle, EPS)
    return float(reduced["cbar_system"].mean()), float(reduced["eta_slide"].mean())


def seconds_per_cycle(engine_dir: Path, engine: str, cycles: int) -> float:
    read = adapter(engine).loop_times
    return sum(read(p.read_text())[0] for p in engine_dir.glob(f"chunk*.log.{engine}")) / cycles


_MISREAD = re.compile(r"^# contact samples rebuilt at force time, mu = [^:]+: (\d+) records,"
                      r".*? misread ([0-9.]+) of them", re.M)


def misread_fraction(engine_dir: Path) -> float:
    """Record-weighted fraction of a LIGGGHTS run's samples that the end-of-step dump
    would have misread (NaN for LAMMPS or at mu = 0)."""
    found = [(int(n), float(f)) for p in engine_dir.glob("chunk*.log.liggghts")
             for n, f in _MISREAD.findall(p.read_text())]
    total = sum(n for n, _ in found)
    return sum(n * f for n, f in found) / total if total else np.nan


def run_table(engine: str, cfg: dict, workdir: Path) -> pd.DataFrame:
    table = pd.read_csv(workdir / layout.scene_file("summary.csv", cfg["scene"]))
    extra = []
    for mu, seed, cycles in table[["mu", "seed", "cycles"]].itertuples(index=False):
        label = next(str(m) for m in cfg["sweep"]["mu"] if float(m) == mu)
        run = workdir / layout.run_dir(cfg["scene"], label, seed)
        engine_dir = workdir / layout.engine_dir(cfg["scene"], label, seed)
        cap, cap_ratio = over_cap(run / "contacts.nc", mu)
        cbar, eta_slide = as_sticking(run, mu, cfg["sampling"]["samples_per_cycle"])
        extra.append(dict(s_per_cycle=seconds_per_cycle(engine_dir, engine, cycles),
                          over_cap=cap, over_cap_ratio=cap_ratio, cbar_sticking=cbar,
                          eta_slide_sticking=eta_slide,
                          misread=misread_fraction(engine_dir)))
    table = pd.concat([table, pd.DataFrame(extra)], axis=1)
    table["engine"] = engine
    return table[["engine", "mu", "seed", *SCALARS]]


def report(runs: pd.DataFrame) -> None:
    """Per mu and engine: mean and seed-to-seed standard deviation; then the
    LIGGGHTS - LAMMPS difference of the means in units of its standard error."""
    pd.set_option("display.width", 200)
    grouped = runs.groupby(["mu", "engine"])[SCALARS]
    print(grouped.mean().round(4).to_string(), "\n")
    print("seed-to-seed standard deviation:")
    print(grouped.std().round(4).to_string(), "\n")
    mean, err = grouped.mean(), grouped.std() / np.sqrt(grouped.count())
    diff = mean.xs("liggghts", level="engine") - mean.xs("lammps", level="engine")
    se = np.hypot(err.xs("liggghts", level="engine"), err.xs("lammps", level="engine"))
    print("LIGGGHTS - LAMMPS (difference of means / its standard error):")
    cols = ["zbar", "cbar", "phi", "eta_slide", "eta_lock", "cbar_sticking",
            "eta_slide_sticking"]
    print((diff[cols].round(4).astype(str) + " (" + (diff[cols] / se[cols]).round(1)
           .astype(str) + ")").to_string())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--workdir", type=Path)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        workdir = args.workdir or Path(tmp)
        workdir.mkdir(parents=True, exist_ok=True)
        tables = []
        for engine in CONFIGS:
            config, cfg = scene_config(engine, args.seeds, workdir)
            run_scene(config, workdir)
            tables.append(run_table(engine, cfg, workdir))
        report(pd.concat(tables, ignore_index=True))


if __name__ == "__main__":
    main()
