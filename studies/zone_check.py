"""Question: Does the glass-zone test (the aged pack's late TMSD slope and level)
    agree with plain displacements from single origins, run by run?
Command:  .venv/bin/python studies/zone_check.py CONFIG OUT.csv [--results results]
    (the headline scene: configs/headline.yaml docs/headline/zone_check.csv)
Answer:   OUT.csv, one row per run: the zone test's numbers from summary.csv beside
    the single-origin MSDs over ``--lag`` cycles (``analysis.report.zone_check``):
    their median, smallest and largest, the slope of log MSD from a quarter of the lag
    to the lag, and each run read as caged or not by both (the same thresholds: the
    cage size squared and a slope of 0.2).
"""

import argparse
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "workflow" / "lib"))

from analysis.common.atomic import write_csv  # noqa: E402
from analysis.report.tables import GLASS_SLOPE, caged  # noqa: E402
from analysis.report.zone_check import (caged_by_single_origins, mobile_positions,  # noqa: E402
                                        run_check)
from shear_workflow import configuration, layout  # noqa: E402

ZONE_COLUMNS = ["mu", "seed", "tmsd_aged_slope", "tmsd_aged_slope_hi", "tmsd_aged_late",
                "tmsd_cage"]


def check(config: Path, results: Path, lag: int) -> pd.DataFrame:
    cfg, _ = configuration.load(config)
    summary = pd.read_csv(layout.scene_file("summary.csv", cfg["scene"], results=results))
    rows = []
    for run in configuration.expand_runs(cfg):
        traj = Path(layout.run_file("traj.nc", cfg["scene"], run.mu_label, run.seed,
                                    results=results))
        if traj.exists():
            rows.append(dict(mu=run.mu, seed=run.seed,
                             **run_check(mobile_positions(traj), lag)))
    table = summary[ZONE_COLUMNS].merge(pd.DataFrame(rows), on=["mu", "seed"])
    table["caged_by_test"] = caged(table)
    table["caged_by_single_origins"] = caged_by_single_origins(table, GLASS_SLOPE)
    table["lag"] = lag
    return table


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--results", type=Path, default=ROOT / "results")
    parser.add_argument("--lag", type=int, default=100, help="cycles (default 100)")
    args = parser.parse_args(argv)
    table = check(args.config, args.results.resolve(), args.lag)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(table, args.out, digest=False)  # committed: no digest sidecar
    print(table.to_string(index=False))


if __name__ == "__main__":
    main()
