"""Locks only their owner clears: a live run's locks survive a second invocation that
cannot see it (another PID namespace) and a dry run; a killed run's locks are cleared
by the plain re-run, which then finishes and leaves no lock or owner record behind."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from shear_workflow import locks
from conftest import ROOT, TINY

LIB = ROOT / "workflow" / "lib"

# The same start-up call as workflow/rules/common.smk, in front of one slow job.
SNAKEFILE = f"""
import sys
sys.path.insert(0, {str(LIB)!r})
from shear_workflow import locks
locks.guard(workflow, logger)

rule all:
    input: "done"

rule slow:
    output: "done"
    shell: "sleep {{config[sleep]}}; touch {{output}}"
"""


def smk(workdir, *args, prefix=(), sleep=0, timeout=50):
    cmd = [*prefix, sys.executable, "-m", "snakemake", "--cores", "1", "-s",
           str(workdir / "Snakefile"), "--directory", str(workdir), "--config",
           f"sleep={sleep}", *args]
    proc = subprocess.run(cmd, cwd=workdir, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=timeout)
    proc.stderr = proc.stdout  # Snakemake's log, wherever a profile sends it
    return proc


def lock_dir(workdir):
    return workdir / ".snakemake" / "locks"


def lock_files(workdir):
    d = lock_dir(workdir)
    return sorted(p.name for p in d.glob("*.lock")) if d.is_dir() else []


def owner_records(workdir):
    d = lock_dir(workdir)
    return [json.loads(p.read_text()) for p in d.glob("owner.*.json")] if d.is_dir() else []


def can_unshare():
    if os.geteuid() != 0 or shutil.which("unshare") is None:
        return False
    probe = subprocess.run(["unshare", "--pid", "--fork", "--mount-proc", "true"],
                           capture_output=True)
    return probe.returncode == 0


@pytest.fixture
def live_run(tmp_path):
    """A Snakemake run in tmp_path, alive in its slow job (its locks taken)."""
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    cmd = [sys.executable, "-m", "snakemake", "--cores", "1", "-s", str(tmp_path / "Snakefile"),
           "--directory", str(tmp_path), "--config", "sleep=120"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 30
    while not (lock_files(tmp_path) and owner_records(tmp_path)):
        assert proc.poll() is None and time.time() < deadline, "the first run never locked"
        time.sleep(0.2)
    yield tmp_path, proc
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def kill(proc):
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


@pytest.mark.skipif(not can_unshare(), reason="needs root and unshare --pid")
@pytest.mark.workflow
def test_a_run_in_another_pid_namespace_leaves_a_live_runs_locks(live_run):
    workdir, first = live_run
    held = lock_files(workdir)
    [owner] = owner_records(workdir)
    assert owner["pid"] == first.pid

    # The old check looked only at this PID namespace's /proc, saw no Snakemake
    # running here, and removed the first run's locks.
    second = smk(workdir, prefix=["unshare", "--pid", "--fork", "--mount-proc"])
    assert second.returncode != 0
    assert f"the locks in {workdir}/.snakemake/locks are left in place" in second.stderr
    assert f"held by pid {first.pid} on host" in second.stderr
    assert "in another PID namespace" in second.stderr
    assert f"unlock by hand: re-run this command with --unlock added, or `rm -r '{workdir}/.snakemake/locks'`" in second.stderr
    assert "Directory cannot be locked" in second.stderr
    assert first.poll() is None and lock_files(workdir) == held
    # The refused run held nothing: it took its own owner record with it.
    assert [r["pid"] for r in owner_records(workdir)] == [first.pid]
    assert not (workdir / "done").exists()


@pytest.mark.workflow
def test_a_second_run_and_a_dry_run_on_this_host_leave_a_live_runs_locks(live_run):
    workdir, first = live_run
    held = lock_files(workdir)
    for args in ((), ("-n",)):
        other = smk(workdir, *args)
        assert f"held by pid {first.pid} on host" in other.stderr
        assert "still running on this host" in other.stderr
        assert "wait for that run to end, or stop it" in other.stderr
        assert lock_files(workdir) == held and first.poll() is None
    assert [r["pid"] for r in owner_records(workdir)] == [first.pid]


@pytest.mark.workflow
def test_a_killed_runs_locks_stay_for_a_dry_run_and_go_with_the_plain_rerun(live_run):
    workdir, first = live_run
    held = lock_files(workdir)
    kill(first)
    assert lock_files(workdir) == held

    dry = smk(workdir, "-n")
    assert dry.returncode == 0
    assert (f"were left by a run that is gone (pid {first.pid} on host" in dry.stderr
            and "no such process any more" in dry.stderr
            and "a dry run leaves them, the next real run removes them" in dry.stderr)
    assert lock_files(workdir) == held and len(owner_records(workdir)) == 1

    rerun = smk(workdir)
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    assert "removed the stale locks of a killed Snakemake run in this directory" in rerun.stderr
    assert (workdir / "done").exists()
    assert lock_files(workdir) == [] and owner_records(workdir) == []


def record(directory, **changes):
    """A lock and an owner record of this process, changed as asked."""
    d = directory / ".snakemake" / "locks"
    d.mkdir(parents=True, exist_ok=True)
    (d / "0.output.lock").write_text("done\n")
    rec = dict(locks.this_process(), **changes)
    (d / "owner.test.json").write_text(json.dumps(rec))
    return rec


def dead_pid():
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


@pytest.mark.parametrize("changes, reason", [
    ({"host": "login2"}, "on another host than this one"),
    ({"boot_id": "00000000-0000-0000-0000-000000000000"}, "recorded under another boot id"),
    ({"pid_namespace": "pid:[1]"}, "in another PID namespace"),
])
def test_an_owner_this_process_cannot_see_keeps_its_locks(tmp_path, changes, reason):
    record(tmp_path, pid=dead_pid(), **changes)
    messages = locks.check_locks(tmp_path)
    assert len(messages) == 1 and reason in messages[0] and "unlock by hand" in messages[0]
    assert lock_files(tmp_path) == ["0.output.lock"]
    assert len(owner_records(tmp_path)) == 1


def test_locks_without_an_owner_record_are_left(tmp_path):
    d = tmp_path / ".snakemake" / "locks"
    d.mkdir(parents=True)
    (d / "0.input.lock").write_text("x\n")
    (d / "owner.bad.json").write_text("{not json")
    [message] = locks.check_locks(tmp_path)
    assert "an unreadable owner record" in message and "unlock by hand" in message
    (d / "owner.bad.json").unlink()
    [message] = locks.check_locks(tmp_path)
    assert "no owner record" in message
    assert lock_files(tmp_path) == ["0.input.lock"]


def test_a_reused_pid_is_gone(tmp_path):
    rec = record(tmp_path)
    (tmp_path / ".snakemake" / "locks" / "owner.test.json").write_text(
        json.dumps(dict(rec, start_ticks=rec["start_ticks"] - 1)))
    [message] = locks.check_locks(tmp_path)
    assert "removed the stale locks" in message and "started later" in message
    assert lock_files(tmp_path) == [] and owner_records(tmp_path) == []


@pytest.mark.workflow
@pytest.mark.engine
def test_the_workflows_dry_run_never_clears(tmp_path):
    """The real Snakefile: a dry run is told apart while the Snakefile is read
    (``workflow.dryrun`` is still False then) and leaves a gone owner's locks."""
    record(tmp_path, pid=dead_pid())
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--cores", "1", "-s", str(ROOT / "Snakefile"),
         "--directory", str(tmp_path), "--configfile", str(TINY)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert "a dry run leaves them, the next real run removes them" in proc.stdout
    assert lock_files(tmp_path) == ["0.output.lock"] and len(owner_records(tmp_path)) == 1


# -- the workflow's own lock on each results folder a run writes (issue 31, fault 5)

TWO_SCENES = f"""
import sys
sys.path.insert(0, {str(LIB)!r})
from shear_workflow import locks
locks.guard(workflow, logger)

onstart:
    for message in locks.hold_run_folders(workflow):
        logger.info(message)

rule slow:
    output: "results/a/x"
    shell: "sleep {{config[sleep]}}; touch {{output}}"

rule fast:
    output: "results/b/y"
    shell: "touch {{output}}"
"""


def test_the_folders_a_run_writes_are_the_ones_right_under_results():
    assert locks.top_folders(["results/tiny/runs/mu0/seed1/traj.nc", "results/tiny/summary.csv",
                              "results/study/fine/summary.csv", "results", "elsewhere/x"]) == {
        locks.Path("results/tiny"), locks.Path("results/study")}


def test_a_folder_held_by_a_live_process_is_refused_with_its_holder(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", (
        f"import sys, time; sys.path.insert(0, {str(LIB)!r}); from shear_workflow import locks; "
        f"locks.hold_folders([{str(tmp_path / 'a')!r}]); print('held', flush=True); "
        "time.sleep(60)")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(locks.FolderBusy, match=f"is in use by pid {holder.pid} on host"):
            locks.hold_folders([tmp_path / "a"])
    finally:
        holder.kill()
        holder.wait()
    locks.hold_folders([tmp_path / "a"])  # a killed holder's lock went with it
    assert tmp_path / "a" in locks._HELD
    os.close(locks._HELD.pop(tmp_path / "a"))


@pytest.mark.workflow
def test_another_scenes_run_ending_leaves_a_live_runs_folder_locked(tmp_path):
    """Run A (slow, results/a) and run B (results/b) side by side: B's end removes
    Snakemake's lock directory, A's included; a second run of A is still refused,
    by the lock A holds on results/a, before it runs anything."""
    (tmp_path / "Snakefile").write_text(TWO_SCENES)

    def run(target, *args, sleep=0, wait=True):
        cmd = [sys.executable, "-m", "snakemake", target, *args, "--cores", "1", "-s",
               str(tmp_path / "Snakefile"), "--directory", str(tmp_path), "--config",
               f"sleep={sleep}"]
        if not wait:
            return subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
        return subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=50)

    first = run("results/a/x", sleep=30, wait=False)
    try:
        for _ in range(200):
            if lock_files(tmp_path) and (tmp_path / "results" / "a" / locks.FOLDER_LOCK).exists():
                break
            time.sleep(0.1)
        leftover = tmp_path / "results" / "b" / "runs" / ".traj.nc.4242.0badc0de.part"
        leftover.parent.mkdir(parents=True)
        leftover.write_bytes(b"half a file of a killed store")
        ended = run("results/b/y")
        assert ended.returncode == 0
        assert not leftover.exists(), "a killed writer's temporary goes with the next run"
        assert "removed 1 temporary file(s)" in ended.stdout + ended.stderr
        assert not lock_files(tmp_path), "B's end took A's Snakemake locks with it"
        second = run("results/a/x", "--forcerun", "slow")
        said = second.stdout + second.stderr
        assert second.returncode != 0
        assert f"results/a is in use by pid {first.pid}" in said, said
        assert not (tmp_path / "results" / "a" / "x").exists()
    finally:
        kill(first)
