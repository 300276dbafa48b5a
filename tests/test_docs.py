"""The README and docs/ pages: every relative link and image resolves to a file of
the repository (a page moved or renamed leaves no dangling link)."""

import re
import subprocess
import sys

import pytest
import yaml

from conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    for target in LINK.findall(page.read_text()):
        if re.match(r"[a-z]+://", target) or target.startswith("#"):
            continue
        path = target.split("#", 1)[0]
        assert (page.parent / path).exists(), f"{page.name}: link to {target} goes nowhere"


def test_the_readme_stays_a_five_minute_read():
    # The brief: the two commands, what comes out, how to change a sweep, how to go
    # to a cluster, the limits; the rest lives under docs/.
    assert len((ROOT / "README.md").read_text().splitlines()) <= 200


def test_ci_runs_exactly_the_readmes_test_command():
    readme = (ROOT / "README.md").read_text()
    (command,) = [line for line in (ROOT / ".ci" / "run").read_text().splitlines()
                  if line.startswith("bash ")]
    assert f"\n{command}\n" in readme
    assert command.endswith(".venv/bin/python -m pytest")


# Where a measured number is quoted, and how it is rounded there (issue 33: the default
# scene's time read 10, 11, 12 and 12-16 minutes in four places). The measurements are
# docs/measurements.yaml's; each quote is a page, a pattern whose groups are the
# numbers, and what they must read.
MEASURED = yaml.safe_load((ROOT / "docs" / "measurements.yaml").read_text())


def _minutes(seconds):
    return str(round(seconds / 60))


def _hours_minutes(seconds):
    return (str(int(seconds // 3600)), str(round(seconds % 3600 / 60)))


def _min_s(seconds):
    return (str(int(seconds // 60)), str(int(seconds % 60)))


DEFAULT, RELAXATION = MEASURED["default_scene"], MEASURED["relaxation_scene"]
HEADLINE = MEASURED["headline_scene"]
TESTS, PAPER = MEASURED["tests"], MEASURED["paper_sweep"]
QUOTES = [
    ("README.md", r"about (\d+) minutes on 2 cores and ([0-9.]+) GB in `results/default/`",
     (_minutes(DEFAULT["wall_s"]), str(DEFAULT["disk_gb"]))),
    ("README.md", r"\| default \| `config.yaml` \| 1000 \| [^|]+ \| (\d+) min \|",
     (_minutes(DEFAULT["wall_s"]),)),
    ("config.yaml", r"About (\d+) minutes on two cores", (_minutes(DEFAULT["wall_s"]),)),
    ("docs/default-scene.md", r"runs in\s+about (\d+) minutes on two cores",
     (_minutes(DEFAULT["wall_s"]),)),
    ("docs/cost.md", r"\*\*Default scene\*\*: the whole `snakemake --cores 2` \(8 runs, "
     r"figures, report pages\)\s+took (\d+) min (\d+) s", _min_s(DEFAULT["wall_s"])),
    # the estimate, rounded, is the measured time (the resource model's test says how near)
    ("docs/cost.md", r"`scene default: 8 of 8 runs to simulate, about [0-9.]+\s+CPU-hours, "
     r"(\d+) min", (_minutes(DEFAULT["wall_s"]),)),
    ("README.md", r"\(([0-9,]+) CPU-s, ([0-9.]+) GB\):\n\n!\[Fig. 1 on the headline",
     (f"{HEADLINE['cpu_s']:,}", str(HEADLINE["disk_gb"]))),
    ("docs/headline/README.md", r"Cost: ([0-9,]+) CPU-s over every job, ([0-9.]+) GB",
     (f"{HEADLINE['cpu_s']:,}", str(HEADLINE["disk_gb"]))),
    ("README.md", r"\| headline \| [^|]+ \| 1000 \| [^|]+ \| (\d+) h (\d+) min \|",
     _hours_minutes(HEADLINE["wall_s"])),
    ("docs/relaxation/README.md", r"Cost: ([0-9,]+) CPU-s over every job, ([0-9.]+) GB",
     (f"{RELAXATION['cpu_s']:,}", str(RELAXATION["disk_gb"]))),
    ("README.md", r"\| relaxation \| [^|]+ \| 1000 \| [^|]+ \| (\d+) h (\d+) min \|",
     _hours_minutes(RELAXATION["wall_s"])),
    ("README.md", r"\(second command\): (\d+) tests in (\d+) to (\d+) minutes",
     (str(TESTS["default_count"]), *map(str, TESTS["default_minutes"]))),
    ("README.md", r"checks\s+the library alone in about (\d+) minutes",
     (str(TESTS["fast_minutes"]),)),
    ("docs/testing.md", r"`slurm`: (\d+) tests in (\d+) to (\d+) minutes",
     (str(TESTS["default_count"]), *map(str, TESTS["default_minutes"]))),
    ("docs/testing.md", r"\(about (\d+) tests, (\d+) minutes on 2 cores\)",
     (str(TESTS["fast_count"]), str(TESTS["fast_minutes"]))),
    ("README.md", r"the sweep's dry run takes (\d+) s", (str(PAPER["dry_run_s"]),)),
    ("docs/cluster.md", r"no site file\) takes (\d+) s", (str(PAPER["dry_run_s"]),)),
    ("README.md", r"run in ([0-9.]+) GB and a 9e5-cycle one in (\d+) GB \(the sweep ([0-9.]+) "
     r"TB\)", (str(PAPER["disk_gb_6e4_cycles"]), _minutes(PAPER["disk_gb_9e5_cycles"] * 60),
               str(PAPER["disk_tb"]))),
    ("docs/cluster.md", r"([0-9.]+) GB per run of 6e4 cycles, ([0-9.]+) GB for a 9e5-cycle run, "
     r"([0-9.]+) TB for the sweep", (str(PAPER["disk_gb_6e4_cycles"]),
                                     str(PAPER["disk_gb_9e5_cycles"]), str(PAPER["disk_tb"]))),
]


@pytest.mark.parametrize("name, pattern, want", QUOTES,
                         ids=[f"{q[0]}:{i}" for i, q in enumerate(QUOTES)])
def test_a_quoted_measurement_reads_as_measured(name, pattern, want):
    found = re.search(pattern, (ROOT / name).read_text())
    assert found, f"{name} no longer quotes it as /{pattern}/ (docs/measurements.yaml)"
    assert found.groups() == want, (f"{name} says {found.groups()}, docs/measurements.yaml "
                                    f"{want}")


def test_the_test_counts_are_todays():
    # Counted without running: a new test changes the quoted count only by a few, so
    # the file is kept within 3 % (a big change of the suite updates it).
    counted = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                              "-p", "no:cacheprovider"], cwd=ROOT, capture_output=True,
                             text=True).stdout.splitlines()[-1]
    default = int(re.match(r"(\d+)(/\d+)? tests? collected", counted)[1])
    assert abs(default - TESTS["default_count"]) <= 0.03 * default, counted


def test_no_file_points_outside_the_repository():
    # A user who clones the project has only the project: the physics, the contract and
    # the paper's values are its own pages (docs/physics.md, docs/outputs.md).
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    outside = [name for name in tracked if (ROOT / name).is_file()
               and name != "tests/test_docs.py"
               and re.search(r"\.\./shared|/work/shared", (ROOT / name).read_text(errors="ignore"))]
    assert outside == []
    assert (ROOT / "docs" / "physics.md").exists()
