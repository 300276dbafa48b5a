"""Print the state of every run of a scene (done, running, between jobs, waiting,
killed, failed, stopped), with progress and ETA.

    .venv/bin/shear-status [CONFIG | --configfile CONFIG] [--results DIR] [--json]

CONFIG defaults to config.yaml; DIR to ./results. Reads only files, so it works while
Snakemake runs (or after it was killed) and on a cluster's login node. The table ends
with the scene's total and ETA. ``--json`` prints the rows as a JSON list instead
(every field of each run's progress.json plus mu, seed, state, cycles_planned; an
unknown ETA is null), for scripts and monitors.
"""

import argparse
import json
import math
import os
import socket
import sys
import time
from pathlib import Path

from shear_workflow import configuration
from shear_workflow import layout
from analysis.simulate import progress_table, run_state
from shear_workflow import job_resources
from shear_workflow.shear_job import run_cycles


def process_alive(record: dict):
    """Whether the process that wrote ``record`` still runs; None from another host."""
    if record.get("host") != socket.gethostname() or "pid" not in record:
        return None
    try:
        os.kill(record["pid"], 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # A killed process stays a zombie until it is reaped: it is not running.
    stat = Path(f"/proc/{record['pid']}/stat")
    return not (stat.exists() and stat.read_text().rsplit(")", 1)[-1].split()[0] == "Z")


def run_manifests(cfg: dict, run, results=layout.RESULTS) -> list[Path]:
    """The manifests of the run's engine jobs, in order (existing or not)."""
    spec = configuration.run_spec(cfg, run)
    limit = cfg["execution"]["time_limit_minutes"]
    return [Path(layout.shear_job_file(".json", cfg["scene"], run.mu_label, run.seed,
                                       first, last, results=results))
            for first, last in job_resources.run_jobs(spec, limit)]


def run_finished(cfg: dict, run, results=layout.RESULTS) -> bool:
    """Whether the run's engine is done: its last engine job wrote its manifest (a
    self-extending run that stopped early has written its later jobs', empty, too)."""
    return run_manifests(cfg, run, results)[-1].exists()


def run_rows(cfg: dict, results: Path, now: float) -> list[dict]:
    rows = []
    for run in configuration.expand_runs(cfg):
        where = dict(scene=cfg["scene"], mu=run.mu_label, seed=run.seed, results=results)
        spec = configuration.run_spec(cfg, run)
        manifests = run_manifests(cfg, run, results)
        finished = manifests[-1].exists()
        path = Path(layout.run_file("progress.json", **where))
        record = json.loads(path.read_text()) if path.exists() else None
        row = dict(record or {}, mu=run.mu_label, seed=run.seed, cycles_planned=spec.cycles)
        row["state"] = run_state(record, finished, now, alive=process_alive)
        if finished:  # a self-extending run that stopped early is done at its length
            row["cycles_done"] = float(run_cycles(manifests))
            row["cycles_planned"] = int(row["cycles_done"])
        rows.append(row)
    return rows


def _finite(row: dict) -> dict:
    return {k: (v if not isinstance(v, float) or math.isfinite(v) else None)
            for k, v in row.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="State of every run of a scene.")
    parser.add_argument("config", nargs="?", help="the scene's config (default config.yaml)")
    parser.add_argument("--configfile", help="the same, spelt as for snakemake")
    parser.add_argument("--results", default=layout.RESULTS, type=Path)
    parser.add_argument("--json", action="store_true", help="machine-readable rows")
    args = parser.parse_args(argv)
    if args.config and args.configfile and args.config != args.configfile:
        parser.error("give the config once: as CONFIG or as --configfile")
    if not args.results.is_dir():
        print(f"{args.results}: no such results folder (run from the repository, or "
              "give --results)", file=sys.stderr)
        return 2
    try:
        cfg, _ = configuration.load(args.config or args.configfile or "config.yaml")
    except configuration.ConfigError as err:
        print(err, file=sys.stderr)
        return 2
    rows = run_rows(cfg, args.results, time.time())
    if args.json:
        text = json.dumps([_finite(row) for row in rows], indent=1)
    else:
        text = progress_table(rows)
    try:
        print(text, flush=True)
    except BrokenPipeError:  # `| head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


if __name__ == "__main__":
    sys.exit(main())
