"""Clear the locks a killed Snakemake left behind, and only those.

Snakemake locks its working directory (``.snakemake/locks/``) while it runs and
removes the locks when it ends; a SIGKILL (a node lost, a time limit) leaves them, and
re-running the same command would then fail with "Directory cannot be locked". So the
main process of every real (not dry) run writes an owner record next to Snakemake's
locks: host, boot id, PID namespace, pid and the process's start time (from
/proc/<pid>/stat). Snakemake removes the whole lock directory, record included, when
the run ends; a run that exits without having held the locks (refused them, failed
before taking them) removes its record on exit. Only a killed run's record stays.
The check happens while the Snakefile is read, before Snakemake takes its locks.

At start-up, locks are removed only when every owner recorded for them is provably
gone: on this host (same host name and boot id), in this PID namespace, and its pid
no longer exists or now belongs to a process that started at another time. Locks
whose owner is alive, on another host, in another PID namespace (a container,
``unshare``), or unknown (no record) are left in place, with a message that says who
holds them and how to unlock by hand. A dry run only reports; it never removes or
records anything.

Snakemake's own locks are not enough where two runs share a working directory: when
one ends, Snakemake removes the whole lock directory, the other's locks with it. So
every run also holds a lock of its own on each folder under results/ that its jobs
write (``hold_folders``, from the Snakefile's onstart hook): an flock on
``results/<scene>/.workflow.lock``, which only the holding process's end releases
(a SIGKILL too) and no other run can remove. A run that needs a folder another live
run holds is refused before its first job, with who holds it.
"""

import atexit
import fcntl
import json
import os
import socket
import sys
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

from analysis.common import atomic

LOCK_DIR = Path(".snakemake") / "locks"
RECORD_PREFIX = "owner."  # Snakemake reads only <n>.input.lock / <n>.output.lock
RECORD_SUFFIX = ".json"


def _boot_id() -> str | None:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return None


def _proc_is_ours() -> bool:
    """Whether /proc shows this process's PID namespace (it does not after
    ``unshare --pid`` without remounting /proc)."""
    try:
        return int(os.readlink("/proc/self")) == os.getpid()
    except (OSError, ValueError):
        return False


def _pid_namespace() -> str | None:
    try:
        return os.readlink("/proc/self/ns/pid")
    except OSError:
        return None


def _start_ticks(pid: int | str) -> int | None:
    """Start time of process ``pid`` (clock ticks after boot, field 22 of stat);
    None if there is no such process."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return int(stat.rsplit(")", 1)[1].split()[19])


def this_process() -> dict:
    """The owner record of this process."""
    return {
        "host": socket.gethostname(),
        "boot_id": _boot_id(),
        "pid_namespace": _pid_namespace() if _proc_is_ours() else None,
        "pid": os.getpid(),
        "start_ticks": _start_ticks("self"),
        "started": time.strftime("%Y-%m-%d %H:%M:%S %z"),
        "user": _user(),
        "command": _command(),
    }


def _command() -> str:
    argv = list(sys.argv)
    if argv and Path(argv[0]).name == "__main__.py" and Path(argv[0]).parent.name == "snakemake":
        argv[:1] = ["python", "-m", "snakemake"]
    return " ".join(argv)


def _user() -> str:
    try:
        import pwd
        return pwd.getpwuid(os.getuid()).pw_name
    except (ImportError, KeyError):
        return str(os.getuid())


@dataclass(frozen=True)
class Owner:
    """A recorded owner of the locks and what this process can tell about it:
    state is 'gone', 'alive', 'mine' or 'unknown' (with the reason)."""

    record: dict
    state: str
    reason: str

    def describe(self) -> str:
        r = self.record
        if not r:
            return self.reason
        return (f"pid {r.get('pid')} on host {r.get('host')} (user {r.get('user')}, "
                f"started {r.get('started')}, `{r.get('command')}`): {self.reason}")


def judge(record: dict, me: dict | None = None) -> Owner:
    """What this process can prove about the owner in ``record``."""
    me = me or this_process()
    if not isinstance(record, dict) or not isinstance(record.get("pid"), int):
        return Owner({}, "unknown", "an unreadable owner record")
    if record.get("host") != me["host"]:
        return Owner(record, "unknown", f"on another host than this one ({me['host']}), "
                     "where this process cannot see whether it still runs")
    if record.get("boot_id") is None or record.get("boot_id") != me["boot_id"]:
        return Owner(record, "unknown", "recorded under another boot id: another "
                     "machine of the same name, or this one before a reboot")
    if me["pid_namespace"] is None or record.get("pid_namespace") != me["pid_namespace"]:
        return Owner(record, "unknown", "in another PID namespace than this process "
                     "(a container, `unshare`), which cannot see whether it still runs")
    if record["pid"] == me["pid"] and record.get("start_ticks") == me["start_ticks"]:
        return Owner(record, "mine", "this process")
    ticks = _start_ticks(record["pid"])
    if ticks is None:
        return Owner(record, "gone", "no such process any more")
    if ticks != record.get("start_ticks"):
        return Owner(record, "gone", "its pid now belongs to a process started later")
    return Owner(record, "alive", "still running on this host")


def _read_record(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _records(locks: Path) -> dict[Path, dict]:
    return {p: _read_record(p) for p in sorted(locks.glob(f"{RECORD_PREFIX}*{RECORD_SUFFIX}"))}


def _lock_files(locks: Path) -> list[Path]:
    return sorted(p for p in locks.iterdir()
                  if p.name.endswith(".lock") and not p.name.startswith(RECORD_PREFIX))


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


def other_snakemake_running(directory: Path) -> int | None:
    """The pid of another Snakemake process visible here whose working directory is
    ``directory`` (an owner that recorded nothing, e.g. run with another Snakefile);
    None if there is none or /proc cannot tell."""
    proc = Path("/proc")
    if not _proc_is_ours():
        return None
    mine = _ancestors(os.getpid())
    for entry in proc.iterdir():
        if not entry.name.isdigit() or int(entry.name) in mine:
            continue
        try:
            argv = (entry / "cmdline").read_bytes().decode(errors="replace").split("\0")
            if _is_snakemake(argv) and Path(os.readlink(entry / "cwd")) == directory:
                return int(entry.name)
        except OSError:
            continue
    return None


def _unlock_by_hand(locks: Path) -> str:
    return (f"if you are sure no Snakemake run works in this directory any more, unlock "
            f"by hand: re-run this command with --unlock added, or `rm -r '{locks}'`")


def check_locks(directory=".", dryrun=False) -> list[str]:
    """Clear the locks in ``directory`` if every owner recorded for them is provably
    gone. Returns the messages to show: what was removed, or what holds the locks
    left in place and how to unlock them by hand. A dry run removes nothing."""
    directory = Path(directory).resolve()
    locks = directory / LOCK_DIR
    messages = []
    if locks.is_dir():
        me = this_process()
        owners = {path: judge(rec, me) for path, rec in _records(locks).items()}
        held = _lock_files(locks)
        blocking = [o for o in owners.values() if o.state in ("alive", "unknown")]
        if held and not owners:
            blocking.append(Owner({}, "unknown", "no owner record: a Snakemake run that "
                                  "did not record itself (another Snakefile, an older "
                                  "version of this workflow, --nolock)"))
        if held and not blocking:
            other = other_snakemake_running(directory)
            if other is not None:
                blocking.append(Owner({}, "alive", f"another Snakemake process (pid {other}) "
                                      f"is running in {directory}"))
        gone = [o for o in owners.values() if o.state == "gone"]
        if held and blocking:
            alive = [o for o in blocking if o.state == "alive"]
            lines = [f"the locks in {locks} are left in place: they may belong to a live run"]
            lines += [f"  held by {o.describe()}" for o in blocking]
            if alive and len(alive) == len(blocking):
                lines.append("  wait for that run to end, or stop it; its locks go with it")
            else:
                lines.append("  " + _unlock_by_hand(locks))
            messages.append("\n".join(lines))
        elif held and dryrun:
            messages.append(f"the locks in {locks} were left by a run that is gone ("
                            + "; ".join(o.describe() for o in gone)
                            + "); a dry run leaves them, the next real run removes them")
        elif held:
            for path in held:
                path.unlink(missing_ok=True)
            messages.append("removed the stale locks of a killed Snakemake run in this "
                            "directory (" + "; ".join(o.describe() for o in gone) + ")")
        if not dryrun:  # records of owners provably gone mean nothing any more
            for path, owner in owners.items():
                if owner.state == "gone":
                    path.unlink(missing_ok=True)
    return messages


def write_record(directory=".") -> Path:
    """Record this process as an owner of the locks in ``directory`` (atomically),
    and forget it when the process exits: a run that ends without being killed holds
    no locks any more (Snakemake removes its own, record included, when it ends; one
    that was refused the locks never held any), so only a killed run's record stays.
    The name carries a random part: two PID namespaces can give the same pid."""
    locks = Path(directory).resolve() / LOCK_DIR
    locks.mkdir(parents=True, exist_ok=True)
    me = this_process()
    path = locks / f"{RECORD_PREFIX}{me['host']}.{me['pid']}.{uuid.uuid4().hex[:8]}{RECORD_SUFFIX}"
    tmp = locks / f".{path.name}.tmp"
    tmp.write_text(json.dumps(me, indent=1) + "\n")
    os.replace(tmp, path)
    atexit.register(path.unlink, missing_ok=True)
    return path


def is_dry_run(workflow) -> bool:
    """Whether this Snakemake only plans. ``workflow.dryrun`` is not yet known while
    the Snakefile is read (it is False until the execution starts); the output
    settings already say it. Where this Snakemake cannot tell: a dry run, so that
    nothing is cleared or refused on a guess."""
    return getattr(getattr(workflow, "output_settings", None), "dryrun", True) is not False


def guard(workflow, logger) -> None:
    """The start-up check of a Snakefile (main process only): clear the locks of a
    killed run, report locks that may be live, and record this run as an owner."""
    if not workflow.is_main_process:
        return
    dryrun = is_dry_run(workflow)
    for message in check_locks(".", dryrun=dryrun):
        logger.warning(message)
    if not dryrun:
        write_record(".")


FOLDER_LOCK = ".workflow.lock"
_HELD: dict[Path, int] = {}  # folder -> the open descriptor that holds its flock


class FolderBusy(RuntimeError):
    """A results folder this run would write is held by another live run."""


def top_folders(paths, results="results") -> set[Path]:
    """The folders right under ``results`` that ``paths`` (a run's outputs) lie in:
    one per scene, one per study (its variants' scenes are inside)."""
    root = Path(results)
    found = set()
    for path in map(Path, paths):
        if len(path.parts) > len(root.parts) + 1 and path.parts[:len(root.parts)] == root.parts:
            found.add(root / path.parts[len(root.parts)])
    return found


def hold_folders(folders) -> None:
    """Hold the lock of each folder for the life of this process (module docstring);
    FolderBusy naming the holder if another live process holds one."""
    for folder in sorted(map(Path, folders)):
        if folder in _HELD:
            continue
        folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(folder / FOLDER_LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_record(folder / FOLDER_LOCK)
            os.close(fd)
            who = Owner(holder, "alive", "holds it").describe() if holder else "another run"
            raise FolderBusy(f"{folder} is in use by {who}: this run would write there. Wait "
                             "for that run to end, or stop it; its lock goes with it") from None
        os.ftruncate(fd, 0)
        os.write(fd, (json.dumps(this_process(), indent=1) + "\n").encode())
        _HELD[folder] = fd


def hold_run_folders(workflow) -> list[str]:
    """The onstart hook: hold the folders of every job this run will execute, then
    remove the temporaries that killed writers left there (no live writer can use a
    held folder). Returns what was removed, to be logged."""
    outputs = (f for job in workflow.dag.needrun_jobs() for f in job.output)
    folders = top_folders(outputs)
    hold_folders(folders)
    messages = []
    for folder in sorted(folders):
        files, size = atomic.remove_temporaries(folder)
        if files:
            messages.append(f"removed {files} temporary file(s) ({size / 1e6:.1f} MB) that "
                            f"killed writers left in {folder}")
    return messages
