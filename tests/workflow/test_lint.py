"""The workflow's source passes Snakemake's linter and is formatted as snakefmt formats it;
its Python has no undefined or unused names (pyflakes)."""

import os
import re
import subprocess
import sys

import pytest

from conftest import ROOT, snakemake

# The one lint accepted: the rules name no conda environment or container because
# workflow/setup.sh installs the engines from Debian and everything else into a pinned
# .venv (README, Quickstart), the same for every rule.
ACCEPTED_LINTS = {"Specify a conda environment or container for each rule."}
# What `snakemake --lint` prints besides its lints (text; Snakemake 9.27 drops --lint json).
LINT_FRAME = re.compile(r"Using workflow specific profile .*|Lints for (rule|snakefile) .+:|"
                        r"Congratulations, your workflow is in a good condition!|\s{6}.*|")
LINT = re.compile(r"\s{4}\* (.+):")

SNAKEFILES = [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]
# The repository's width (~100 columns); snakefmt's other settings are its defaults.
SNAKEFMT = [sys.executable, "-m", "snakefmt", "--line-length", "100"]


@pytest.mark.workflow
@pytest.mark.engine
def test_snakemake_lint_finds_nothing_but_the_accepted_lint(tmp_path):
    proc = snakemake(tmp_path, "--lint", check=False)
    out = proc.stdout + proc.stderr
    lints = {m.group(1) for m in map(LINT.fullmatch, out.splitlines()) if m}
    other = [line for line in out.splitlines()
             if not LINT.fullmatch(line) and not LINT_FRAME.fullmatch(line)]
    assert not other, "snakemake --lint printed:\n" + "\n".join(other[:40])
    assert lints <= ACCEPTED_LINTS, f"new lints: {lints - ACCEPTED_LINTS}\n{out[-6000:]}"
    assert proc.returncode == (1 if lints else 0), out[-6000:]


def test_snakefiles_are_formatted_by_snakefmt():
    assert len(SNAKEFILES) > 1  # the Snakefile and its rules
    proc = subprocess.run([*SNAKEFMT, "--check", "--diff", *map(str, SNAKEFILES)],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, (
        f"snakefmt would change the files (run `.venv/bin/snakefmt --line-length 100 "
        f"Snakefile workflow/rules/`):\n{proc.stderr[-2000:]}\n{proc.stdout[-8000:]}")


# Every Python directory of the repository; the scripts get Snakemake's injected name.
PYTHON = ["analysis", "workflow/lib", "workflow/scripts", "benchmarks", "studies", "tests"]


def test_the_python_has_no_undefined_or_unused_names():
    # A name used but not defined (an import moved away) fails only on the path that
    # reaches it, perhaps hours into a run; an unused one is dead code.
    env = dict(os.environ, PYFLAKES_BUILTINS="snakemake")
    proc = subprocess.run([sys.executable, "-m", "pyflakes", *PYTHON], cwd=ROOT, env=env,
                          capture_output=True, text=True)
    assert proc.stdout + proc.stderr == "", proc.stdout + proc.stderr
