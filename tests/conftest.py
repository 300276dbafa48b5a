"""Shared fixtures: one real end-to-end run of the tiny scene per test session."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "configs" / "tiny.yaml"


def snakemake(workdir, *args, config=TINY, check=True, **kw):
    """Run the workflow in ``workdir`` (results/ lands there), as a user would."""
    # options and targets first: --configfile would swallow a target after it
    cmd = [sys.executable, "-m", "snakemake", *args, "--cores", "2", "-s",
           str(ROOT / "Snakefile"), "--directory", str(workdir), "--configfile", str(config)]
    proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake failed ({proc.returncode}):\n{proc.stderr[-6000:]}")
    return proc


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """The tiny scene run once through the whole workflow; its working directory."""
    workdir = tmp_path_factory.mktemp("tiny")
    snakemake(workdir)
    return workdir


@pytest.fixture(scope="session")
def tiny_config():
    import configuration
    cfg, _ = configuration.load(TINY)
    return cfg
