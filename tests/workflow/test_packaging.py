"""The project installs as two packages into .venv (pyproject.toml, workflow/setup.sh):
this clone's code is what runs, the console command exists, and the lock holds every
direct dependency."""

import importlib.util
import re
import subprocess
import sys
import sysconfig
from pathlib import Path

from conftest import ROOT


def test_both_packages_are_this_clones():
    for name in ("analysis", "shear_workflow"):
        origin = Path(importlib.util.find_spec(name).origin).resolve()
        assert origin.is_relative_to(ROOT.resolve()), (name, origin)
    site = Path(sysconfig.get_paths()["purelib"])
    assert not (site / "shear_cell_workflow.pth").exists(), "the old set-up's path file"


def test_the_status_command_is_installed():
    command = Path(sys.executable).parent / "shear-status"
    assert command.exists()
    proc = subprocess.run([str(command), "--help"], capture_output=True, text=True)
    assert proc.returncode == 0 and "--json" in proc.stdout


def test_the_lock_pins_every_direct_dependency():
    def names(path):
        rows = (line.split("#")[0].strip() for line in path.read_text().splitlines())
        return {re.split(r"[=<>\[ ]", row)[0].lower().replace("_", "-") for row in rows if row}
    direct, locked = names(ROOT / "requirements.in"), names(ROOT / "requirements.txt")
    assert direct <= locked, direct - locked
    assert all("==" in line for line in (ROOT / "requirements.txt").read_text().splitlines()
               if line and not line.startswith("#"))
