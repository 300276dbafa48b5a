"""Print the state of every run of a scene: done / running / waiting / failed, with
progress and ETA.

    .venv/bin/python -m status [CONFIG] [--results DIR]

CONFIG defaults to config.yaml; DIR to ./results. Reads only files, so it works while
Snakemake runs (or after it was killed) and on a cluster's login node.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import configuration
from analysis.progress import progress_table, run_state
from analysis.protocol import chunk_bounds


def run_rows(cfg: dict, results: Path, now: float) -> list[dict]:
    rows = []
    for run in configuration.expand_runs(cfg):
        run_dir = results / cfg["scene"] / "runs" / f"mu{run.mu_label}" / f"seed{run.seed}"
        last = len(chunk_bounds(run.cycles, cfg["execution"]["chunk_cycles"])) - 1
        finished = (run_dir / "engine" / f"chunk{last:04d}.restart").exists()
        path = run_dir / "progress.json"
        record = json.loads(path.read_text()) if path.exists() else None
        row = dict(record or {}, mu=run.mu_label, seed=run.seed, cycles_planned=run.cycles)
        row["state"] = run_state(record, finished, now)
        if finished:
            row["cycles_done"] = float(run.cycles)
        rows.append(row)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="State of every run of a scene.")
    parser.add_argument("config", nargs="?", default="config.yaml")
    parser.add_argument("--results", default="results", type=Path)
    args = parser.parse_args(argv)
    try:
        cfg, _ = configuration.load(args.config)
    except configuration.ConfigError as err:
        print(err, file=sys.stderr)
        return 2
    print(progress_table(run_rows(cfg, args.results, time.time())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
