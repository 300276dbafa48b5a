"""Clear the locks a killed Snakemake left behind, so that re-running the same command
resumes the work instead of failing with "Directory cannot be locked".

Snakemake locks its working directory while it runs and removes the locks when it
ends; a SIGKILL (or a node lost, a time limit) leaves them. They are stale when no
other Snakemake main process is running in the same directory on this machine,
which is what ``clear_stale_locks`` checks through /proc before Snakemake takes its
own locks. Where /proc cannot tell (not Linux), nothing is removed.
"""

import os
from pathlib import Path


def _is_snakemake(argv: list[str]) -> bool:
    if not argv:
        return False
    if Path(argv[0]).name == "snakemake":
        return True
    return any(a == "-m" and b == "snakemake" for a, b in zip(argv, argv[1:])) or (
        len(argv) > 1 and Path(argv[1]).name == "snakemake")


def _ancestors(pid: int) -> set[int]:
    seen = set()
    while pid > 1 and pid not in seen:
        seen.add(pid)
        try:
            stat = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            break
        pid = int(stat.rsplit(")", 1)[1].split()[1])
    return seen


def other_snakemake_running(directory: Path) -> bool | None:
    """True if another Snakemake main process runs in ``directory``; None if /proc
    is not available to tell."""
    proc = Path("/proc")
    if not (proc / "self" / "cwd").exists():
        return None
    mine = _ancestors(os.getpid())
    for entry in proc.iterdir():
        if not entry.name.isdigit() or int(entry.name) in mine:
            continue
        try:
            argv = (entry / "cmdline").read_bytes().decode(errors="replace").split("\0")
            if _is_snakemake(argv) and Path(os.readlink(entry / "cwd")) == directory:
                return True
        except OSError:
            continue
    return False


def clear_stale_locks(directory=".") -> bool:
    """Remove .snakemake/locks in ``directory`` if no other Snakemake runs there.
    Returns whether locks were removed."""
    directory = Path(directory).resolve()
    locks = directory / ".snakemake" / "locks"
    if not locks.is_dir() or not any(locks.iterdir()):
        return False
    if other_snakemake_running(directory) is not False:
        return False
    for lock in locks.iterdir():
        lock.unlink()
    return True
