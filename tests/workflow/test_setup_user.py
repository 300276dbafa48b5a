"""`workflow/setup.sh --user` as a user without root, as on a cluster's login node: no
apt, the pinned .venv built, and the engines the site provides checked by name.

The test needs root to make that user, and the network (PyPI) to build the venv (about
90 s); CI runs it as root on a clean machine.
"""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
USER = "shear-setup-test"

pytestmark = [
    pytest.mark.setup,
    pytest.mark.skipif(os.geteuid() != 0 or shutil.which("useradd") is None
                       or shutil.which("runuser") is None,
                       reason="making a user without root needs root, useradd, runuser"),
]


@pytest.fixture(scope="module")
def clone():
    """The repository's tracked files in a folder the user owns (outside root's tmp)."""
    if subprocess.run(["id", USER], capture_output=True).returncode != 0:
        subprocess.run(["useradd", "--create-home", USER], check=True)
    files = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True,
                           check=True).stdout.decode().split("\0")
    folder = Path(tempfile.mkdtemp(prefix="shear-setup-", dir="/tmp"))
    for name in filter(None, files):
        if (REPO / name).is_file():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, folder / name)
    subprocess.run(["chown", "-R", f"{USER}:{USER}", str(folder)], check=True)
    yield folder
    shutil.rmtree(folder)


def as_user(folder, *args, path_first=None, **env):
    """Run setup.sh as the user, with a login node's plain environment."""
    path = ":".join(filter(None, [path_first, "/usr/local/bin:/usr/bin:/bin"]))
    variables = [f"{k}={v}" for k, v in dict(HOME=f"/home/{USER}", PATH=path, **env).items()]
    return subprocess.run(["runuser", "-u", USER, "--", "env", "-i", *variables, "bash",
                           "workflow/setup.sh", *args], cwd=folder, capture_output=True,
                          text=True, timeout=1200)


def test_user_setup_builds_the_venv_and_checks_the_sites_engines(clone):
    proc = as_user(clone, "--user", SHEAR_LIGGGHTS="/site/none/liggghts")
    assert proc.returncode == 0, proc.stderr
    assert f"lammps: {shutil.which('lmp')} passes" in proc.stdout
    assert ("liggghts: note: LIGGGHTS: no executable '/site/none/liggghts'" in proc.stdout
            and "only scenes with engine: liggghts need it" in proc.stdout)
    venv = clone / ".venv"
    assert (venv / "bin" / "snakemake").exists() and (venv / "bin" / "shear-status").exists()
    assert venv.stat().st_uid != 0
    # Idempotent, and a site's LAMMPS that is not there is an error naming it.
    again = as_user(clone, "--user", SHEAR_LAMMPS="/site/none/lmp")
    assert again.returncode == 2
    assert "installing" not in again.stderr
    assert "lammps: error: LAMMPS: no executable '/site/none/lmp'" in again.stdout


def test_without_root_missing_debian_packages_point_at_user_setup(clone):
    # A dpkg-query that finds nothing: the plain set-up would need apt, so it stops.
    bin_dir = Path(tempfile.mkdtemp(prefix="shear-bin-", dir="/tmp"))
    (bin_dir / "dpkg-query").write_text("#!/bin/sh\nexit 1\n")
    (bin_dir / "dpkg-query").chmod(0o755)
    bin_dir.chmod(0o755)
    try:
        proc = as_user(clone, path_first=str(bin_dir))
    finally:
        shutil.rmtree(bin_dir)
    assert proc.returncode == 1
    assert "missing Debian packages: lammps python3-lammps" in proc.stderr
    assert "installing them needs root" in proc.stderr
    assert "bash workflow/setup.sh --user" in proc.stderr
