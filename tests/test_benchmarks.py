"""benchmarks/ and studies/ say what they are (docs/testing.md): a maintained benchmark
names at its top the constant or doc table it feeds, which must exist; a one-off
study gives its question, its command and its answer."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = sorted((ROOT / "benchmarks").glob("*.py"))
STUDIES = sorted((ROOT / "studies").glob("*.py"))


def docstring(path: Path) -> str:
    return ast.get_docstring(ast.parse(path.read_text())) or ""


@pytest.mark.parametrize("path", BENCHMARKS, ids=lambda p: p.stem)
def test_a_benchmark_says_what_it_feeds_and_that_exists(path):
    match = re.search(r"^Feeds: (.+?)(?:\n\n|\Z)", docstring(path), re.M | re.S)
    assert match, f"{path.name} does not say what it feeds (a 'Feeds:' paragraph)"
    feeds = " ".join(match.group(1).split())
    for doc in re.findall(r"docs/[\w./-]+\.md", feeds):
        assert (ROOT / doc).exists(), f"{path.name} feeds {doc}, which is not there"
    for module, constant in re.findall(r"\b(job_resources|statistics)\.([A-Z_]+)", feeds):
        source = {"job_resources": "workflow/lib/shear_workflow/job_resources.py",
                  "statistics": "analysis/common/statistics.py"}[module]
        assert re.search(rf"^{constant} = ", (ROOT / source).read_text(), re.M), (
            f"{path.name} feeds {module}.{constant}, which {source} does not define")


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_a_study_gives_its_question_command_and_answer(path):
    text = docstring(path)
    assert text.startswith("Question: "), f"{path.name} does not begin with its question"
    for head in ("Command:", "Answer:"):
        assert re.search(rf"^{head} +\S", text, re.M), f"{path.name} lacks its {head}"
    command = re.search(r"^Command: +(\S+ \S+)", text, re.M).group(1)
    assert command == f".venv/bin/python studies/{path.name}", command


def test_the_split_found_both_kinds():
    assert len(BENCHMARKS) >= 10 and len(STUDIES) >= 5
