"""How long planning the paper's sweep takes: wall time and peak memory of a dry run of
configs/paper.yaml as shipped (eight ranks) and at fewer ranks, with the jobs planned.

Feeds: docs/cluster.md (the time and memory of planning the paper's sweep).

Run:  .venv/bin/python benchmarks/plan_paper.py [--ranks 8 1] [--repeats 1]

Each dry run is a fresh Snakemake process in an empty directory (nothing is done yet,
so every job is planned); its peak resident memory is the child's ru_maxrss. Runs at
different ranks alternate, so a ratio between them is measured side by side.
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper.yaml"


def dry_run(ranks: int) -> tuple[float, float, dict]:
    """(wall seconds, peak MB, {rule: jobs}) of one dry run at ``ranks``."""
    with tempfile.TemporaryDirectory() as tmp:
        site = Path(tmp) / "site.yaml"
        site.write_text(f"execution: {{ranks: {ranks}}}\n")
        output = Path(tmp) / "output.txt"
        cmd = [sys.executable, "-m", "snakemake", "-n", "--quiet", "rules", "-s",
               str(ROOT / "Snakefile"), "--directory", tmp, "--configfile", str(PAPER),
               str(site)]
        start = time.perf_counter()
        with open(output, "w") as out:
            proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
            _, status, usage = os.wait4(proc.pid, 0)  # this child's own peak memory
        seconds = time.perf_counter() - start
        text = output.read_text()
    if os.waitstatus_to_exitcode(status):
        sys.exit(f"dry run at {ranks} rank(s) failed:\n{text[-3000:]}")
    counts = {rule: int(n) for rule, n in re.findall(r"^(\w+)\s+(\d+)$", text, re.M)}
    return seconds, usage.ru_maxrss / 1024, counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 8])
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    ranks = sorted(args.ranks)
    seconds = {r: [] for r in ranks}
    for _ in range(args.repeats):
        for r in ranks:
            s, peak, counts = dry_run(r)
            seconds[r].append(s)
            print(f"ranks {r}: {s:6.1f} s, peak {peak:6.0f} MB, "
                  f"{counts.get('simulate_shear', 0):,} engine jobs, "
                  f"{counts.get('total', 0):,} jobs in all", flush=True)
    for r in ranks:
        print(f"ranks {r}: median {statistics.median(seconds[r]):.1f} s over "
              f"{len(seconds[r])} dry run(s)")


if __name__ == "__main__":
    main()
