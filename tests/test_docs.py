"""The README and docs/ pages: every relative link and image resolves to a file of
the repository (a page moved or renamed leaves no dangling link)."""

import re

import pytest

from conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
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


# Where the default scene's wall time is stated, and how (issue 33: it read 10, 11,
# 12 and 12-16 minutes in four places). The measurement is docs/cost.md's; the others
# round it.
DEFAULT_SCENE_TIME = [
    ("README.md", r"about (\d+) minutes on 2 cores and"),
    ("README.md", r"\| default \| `config.yaml` \| 1000 \| [^|]+ \| (\d+) min \|"),
    ("config.yaml", r"About (\d+) minutes on two cores"),
    ("docs/default-scene.md", r"runs in\s+about (\d+) minutes on two cores"),
    ("docs/cost.md", r"`scene default: 8 of 8 runs to simulate, about [0-9.]+\s+CPU-hours, (\d+) min"),
]


def test_the_default_scenes_wall_time_is_the_measured_one_everywhere():
    measured = re.search(r"\*\*Default scene\*\*: the whole `snakemake --cores 2` \(8 runs, "
                         r"figures, report pages\)\s+took (\d+) min (\d+) s",
                         (ROOT / "docs" / "cost.md").read_text())
    assert measured, "docs/cost.md no longer states the default scene's measured time"
    minutes = round(int(measured[1]) + int(measured[2]) / 60)
    for name, pattern in DEFAULT_SCENE_TIME:
        found = re.search(pattern, (ROOT / name).read_text())
        assert found, f"{name} no longer states the default scene's time as /{pattern}/"
        assert int(found[1]) == minutes, f"{name} says {found[1]} min, docs/cost.md {minutes}"
