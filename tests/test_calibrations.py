"""The shipped constants and doc tables are what the committed calibrations give: a
constant changed without its calibration, or a calibration re-run (and committed)
without its constant or table, fails here. benchmarks/calibrations/ holds the output
of the calibrations whose figures the code ships; benchmarks/paper_cost.py is re-run
(it is arithmetic over the resource model, 7 s)."""

import re
import subprocess
import sys

from analysis.common import statistics
from conftest import ROOT

CALIBRATIONS = ROOT / "benchmarks" / "calibrations"


def test_the_agreement_quantiles_are_the_committed_calibration():
    text = (CALIBRATIONS / "seed_coverage.txt").read_text()
    found = {int(n): float(q) for n, q in re.findall(r"^  (\d+) seeds: q = ([0-9.]+)", text, re.M)}
    shipped = statistics.AGREEMENT_QUANTILE
    assert {n: found[n] for n in shipped} == shipped
    # from the first number of runs the table leaves out, the normal quantile covers
    assert all(q <= statistics.NORMAL_QUANTILE for n, q in found.items() if n > max(shipped))


def test_the_cluster_page_quotes_what_paper_cost_prints():
    printed = subprocess.run([sys.executable, "benchmarks/paper_cost.py"], cwd=ROOT, check=True,
                             capture_output=True, text=True).stdout
    page = (ROOT / "docs" / "cluster.md").read_text()
    rows = [line for line in printed.splitlines() if line.startswith("|")]
    assert len(rows) > 40  # the per-mu table of the paper's 44 mu
    missing = [row for row in rows if row not in page]
    assert not missing, ("docs/cluster.md is not what benchmarks/paper_cost.py prints "
                         f"(re-run it and update the page): {missing[:3]}")
    jobs = re.search(r"([0-9,]+) engine jobs under", printed)[1]
    assert f"{jobs} engine jobs" in page
