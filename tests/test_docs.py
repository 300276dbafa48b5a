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
