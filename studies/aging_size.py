"""Question: Is N = 1000 the paper's pack? Does a frictionless pack at 5 % strain age
    towards a reversible state, does size or drive rate change that, and does a
    creeping seed at mu = 0.05 cage once aged?
Command:  .venv/bin/python studies/aging_size.py run [--cores 2]; then
    .venv/bin/python studies/aging_size.py summarise [--results results]
Answer:   docs/studies/aging-size/README.md (its verdicts.csv and figures are what
    ``summarise`` writes).

``run`` runs each arm's scene (configs/studies/aging-size/<arm>.yaml) with Snakemake in
turn; a killed run resumes with the same command. ``summarise`` reads the arms' results
and writes docs/studies/aging-size/: runs.csv (``aging_study.run_row`` per run),
verdicts.csv (``aging_study.verdicts``), aging.png (the block series of every arm),
cbar_pdf.png (C-bar^i early against late), cbar_definitions.csv and .png (C-bar^i
with C-bar^ij read four ways: which reading gives the paper's peaks at 4 and 5), and
tau_by_age.csv (tau_cont re-measured in 400-cycle windows of increasing age).
"""

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "workflow" / "lib"))

from analysis.report import aging_study  # noqa: E402
from analysis.report.figures import aging as figures  # noqa: E402
from analysis.report.figures.style import save  # noqa: E402
from analysis.common.atomic import write_csv  # noqa: E402
from shear_workflow import configuration, layout  # noqa: E402

CONFIGS = ROOT / "configs" / "studies" / "aging-size"
OUT = ROOT / "docs" / "studies" / "aging-size"
# arm label -> config; the order is the figures'
ARMS = {"S1": "s1.yaml", "S1-early": "s1-early.yaml", "S2": "s2.yaml", "S3": "s3.yaml",
        "S4": "s4.yaml"}
ROLES = dict(long_arm="S1", small="S1", large="S2", rate="S3", zone="S4")


def run(cores: int) -> None:
    for arm, name in ARMS.items():
        print(f"arm {arm}: {name}", flush=True)
        subprocess.run([sys.executable, "-m", "snakemake", "--cores", str(cores),
                        "--configfile", str(CONFIGS / name)], cwd=ROOT, check=True)


def arm_files(arm: str, kind: str, results: Path) -> list:
    """The ``kind`` file (dynamics.nc, constraints.nc) of each run of the arm that has
    it, opened, and the arm's summary.csv rows in the same order."""
    cfg, _ = configuration.load(CONFIGS / ARMS[arm])
    summary = Path(layout.scene_file("summary.csv", cfg["scene"], results=results))
    if not summary.exists():  # an arm still running: its verdicts say "not enough data"
        print(f"arm {arm}: no {summary} yet", file=sys.stderr)
        return []
    table = pd.read_csv(summary)
    found = []
    for run in configuration.expand_runs(cfg):
        path = Path(layout.run_file(kind, cfg["scene"], run.mu_label, run.seed,
                                    results=results))
        row = table[(table.mu == run.mu) & (table.seed == run.seed)]
        if path.exists() and len(row):
            found.append((xr.load_dataset(path), row.iloc[0]))
    return found


def tau_by_age(results: Path) -> pd.DataFrame:
    """tau_cont re-measured in windows of 400 kept cycles at increasing age
    (``aging_study.tau_cont_by_age``), every run of every arm that has its files."""
    rows = []
    for arm, name in ARMS.items():
        cfg, _ = configuration.load(CONFIGS / name)
        for run in configuration.expand_runs(cfg):
            paths = [Path(layout.run_file(kind, cfg["scene"], run.mu_label, run.seed,
                                          results=results))
                     for kind in ("traj.nc", "cycle_contacts.nc")]
            if not all(p.exists() for p in paths):
                continue
            with xr.open_dataset(paths[0]) as traj, xr.open_dataset(paths[1]) as contacts:
                mobile = traj["wall"].values == 0
                found = aging_study.tau_cont_by_age(contacts.load(), mobile,
                                                    traj.sizes["frame"])
                first = float(traj["time"].values[0])
            rows += [{"arm": arm, "mu": run.mu, "seed": run.seed,
                      "first_cycle": first + r["first_frame"], **r} for r in found]
    return pd.DataFrame(rows)


def cbar_readings(constraints: dict) -> pd.DataFrame:
    """Per arm and reading of C-bar^ij (``aging_study.CBAR_DEFINITIONS``): the mean of
    C-bar^i over the window's disk-cycles and, for the whole-contact counts, its two
    most frequent values with their shares (the paper: peaks at 4 and 5 at mu = 0)."""
    rows = []
    for arm, runs in constraints.items():
        for definition, threshold in aging_study.CBAR_DEFINITIONS.items():
            if not runs:
                continue
            values = np.concatenate([aging_study.cbar_particle_as(ds, definition)
                                     for ds in runs])
            peaks = ([] if threshold is None else aging_study.integer_peaks(values))
            row = {"arm": arm, "definition": definition, "runs": len(runs),
                   "mean": float(values.mean())}
            for rank, (value, share) in enumerate(peaks, start=1):
                row[f"peak{rank}"], row[f"share{rank}"] = value, share
            rows.append(row)
    return pd.DataFrame(rows)


def summarise(results: Path) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    dynamics = {arm: arm_files(arm, "dynamics.nc", results) for arm in ARMS}
    rows = [aging_study.run_row(arm, summary, dyn)
            for arm, runs in dynamics.items() for dyn, summary in runs]
    table = pd.DataFrame(rows)
    write_csv(table, OUT / "runs.csv", digest=False)  # committed: no digest sidecars
    write_csv(aging_study.verdicts(table, **ROLES), OUT / "verdicts.csv", digest=False)
    save(figures.study_aging({arm: [d for d, _ in runs] for arm, runs in dynamics.items()
                              if runs and arm != "S1-early"}), OUT / "aging",
         formats=("png",))
    constraints = {arm: [c for c, _ in arm_files(arm, "constraints.nc", results)]
                   for arm in ("S1-early", "S1", "S4")}
    save(figures.cbar_early_late({r"$\mu$ = 0, N = 1000 (S1)":
                                  (constraints["S1-early"], constraints["S1"])}),
         OUT / "cbar_pdf", formats=("png",))
    # at mu = 0 only: there a contact is one constraint, so a whole-contact count is C-bar^i
    write_csv(cbar_readings({arm: constraints[arm] for arm in ("S1-early", "S1")}),
              OUT / "cbar_definitions.csv", digest=False)
    write_csv(tau_by_age(results), OUT / "tau_by_age.csv", digest=False)
    save(figures.cbar_definitions(constraints["S1"], list(aging_study.CBAR_DEFINITIONS)),
         OUT / "cbar_definitions", formats=("png",))
    print(pd.read_csv(OUT / "verdicts.csv").to_string(index=False))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="The aging-and-size study: run its arms, "
                                     "or summarise them into docs/studies/aging-size/.")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("run").add_argument("--cores", type=int, default=2)
    sub.add_parser("summarise").add_argument("--results", type=Path,
                                             default=ROOT / "results")
    args = parser.parse_args(argv)
    run(args.cores) if args.command == "run" else summarise(args.results.resolve())


if __name__ == "__main__":
    main()
