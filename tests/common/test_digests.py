"""Nothing wrong gets through: stored files carry a digest that readers check (a damaged
file is named, moved aside, and made again by the command the message gives), and a
full disk says so and leaves no partial file."""

import os
import shutil
import subprocess

import netCDF4
import numpy as np
import pandas as pd
import pytest
import xxhash

from shear_workflow import layout
from analysis.common import atomic
from analysis.common import digests
from analysis.store import netcdf
from conftest import snakemake


def flip(path, n_bytes=16):
    """Damage ``path`` in the middle, as a faulty disk would."""
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid:mid + n_bytes] = bytes(b ^ 0xFF for b in data[mid:mid + n_bytes])
    path.write_bytes(bytes(data))


def test_a_recorded_digest_is_xxhsums_own(tmp_path):
    f = tmp_path / "traj.nc"
    data = os.urandom(5_000_000)  # more than one read block
    f.write_bytes(data)
    digests.record(f)
    assert (tmp_path / "traj.nc.xxh128").read_text() == (
        f"{xxhash.xxh3_128(data).hexdigest()}  traj.nc\n")  # `xxhsum -c` reads this
    digests.verify(f)  # intact: nothing happens


def test_a_damaged_file_is_named_and_moved_aside(tmp_path):
    f = tmp_path / "traj.nc"
    f.write_bytes(os.urandom(5000))
    digests.record(f)
    flip(f)
    with pytest.raises(digests.DamagedFile, match=r"traj.nc is damaged: .* moved to "
                                                   r"traj.nc.damaged. Make it again .*"
                                                   r"plus `--force .*traj.nc`"):
        digests.verify(f)
    assert not f.exists() and not digests.digest_path(f).exists()
    assert (tmp_path / "traj.nc.damaged").exists()


def test_a_data_file_without_a_digest_is_refused_as_input(tmp_path):
    """verify alone checks what is recorded; a job's inputs (verify_all) must have a
    digest unless they carry no results (a log, a figure): a traj.nc edited and its
    sidecar deleted no longer flows into dynamics.nc."""
    f = tmp_path / "made_by_hand.nc"
    f.write_bytes(b"anything")
    digests.verify(f)
    with pytest.raises(digests.DamagedFile, match=r"made_by_hand\.nc has no recorded digest "
                                                  r".*`--force .*made_by_hand\.nc`"):
        digests.verify_all([f])
    for name in ("log.prepare.lammps", "chunk0001.log.lammps", "fig1.png", "dynamics.log",
                 "prepare.in", "report.html"):
        (tmp_path / name).write_text("no results")
        digests.verify_all([tmp_path / name])
    assert f.exists()


@pytest.mark.parametrize("content", ["", "not a digest\n", "abc  traj.nc\n"])
def test_a_sidecar_without_a_digest_is_named(tmp_path, content):
    f = tmp_path / "traj.nc"
    f.write_bytes(b"frames")
    digests.digest_path(f).write_text(content)
    with pytest.raises(digests.DamagedFile, match=r"traj\.nc\.xxh128 holds no digest"):
        digests.verify_all([f])


def test_a_killed_writers_temporaries_and_only_they_are_removed(tmp_path):
    run = tmp_path / "runs" / "mu0" / "seed1"
    run.mkdir(parents=True)
    with pytest.raises(KeyboardInterrupt):  # a writer interrupted mid-way cleans up ...
        with atomic.atomic_path(run / "traj.nc") as tmp:
            tmp.write_bytes(b"x" * 10)
            raise KeyboardInterrupt
    assert not list(run.iterdir())
    # ... but a SIGKILL leaves its temporary behind, beside what must stay
    (run / ".traj.nc.4242.0badc0de.part").write_bytes(b"x" * 1000)
    (run / "engine").mkdir()
    (run / "engine" / ".chunk0001.strobe.dump.gz.part").write_bytes(b"x" * 24)
    kept = [run / "traj.nc", run / "a.part", run / ".hidden"]
    for path in kept:
        path.write_text("complete")
    assert atomic.remove_temporaries(tmp_path) == (2, 1024)
    assert sorted(p.name for p in run.rglob("*") if p.is_file()) == sorted(p.name for p in kept)


def test_store_writers_record_the_digest_of_what_they_wrote(tmp_path):
    out = tmp_path / "x.nc"
    with netcdf._atomic_dataset(out, "NETCDF4") as ds:
        ds.createDimension("n", 10)
        ds.createVariable("v", "f8", ("n",))[:] = np.arange(10.0)
    assert digests.digest_path(out).read_text().split()[0] == digests.digest(out)


@pytest.fixture
def small_disk(tmp_path):
    """A 4 MB tmpfs (root only)."""
    mount = tmp_path / "disk"
    mount.mkdir()
    if os.geteuid() != 0 or subprocess.run(
            ["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(mount)]).returncode:
        pytest.skip("needs root to mount a small tmpfs")
    yield mount
    # lazy: a netCDF handle that failed to close may hold the removed file open
    subprocess.run(["umount", "-l", str(mount)], check=True)


def test_a_full_disk_names_the_file_and_leaves_nothing(small_disk):
    out = small_disk / "contacts.nc"
    with pytest.raises(atomic.DiskFull, match=r"the disk is full: .*contacts.nc could not "
                                             r"be written .* Free some space and re-run"):
        with netcdf._atomic_dataset(out, "NETCDF4") as ds:
            ds.createDimension("record", None)
            v = ds.createVariable("fn", "f8", ("record",))
            for k in range(20):  # 8 MB in all, twice the disk
                v[k * 50_000:(k + 1) * 50_000] = np.random.default_rng(k).random(50_000)
    assert list(small_disk.iterdir()) == []  # no partial file, no temporary, no digest


def test_a_full_disk_in_an_analysis_writer_too(small_disk):
    out = small_disk / "summary.csv"
    table = pd.DataFrame({"x": np.random.default_rng(0).random(400_000)})
    with pytest.raises(atomic.DiskFull, match=r"summary.csv could not be written"):
        with atomic.atomic_path(out) as tmp:
            table.to_csv(tmp, index=False)
    assert list(small_disk.iterdir()) == []


@pytest.mark.workflow
@pytest.mark.engine
def test_a_damaged_store_fails_the_rerun_and_the_next_one_rebuilds_it(tiny_run, tmp_path):
    """16 bytes flipped in a finished traj.nc: a re-run no longer computes on it."""
    work = tmp_path / "work"
    shutil.copytree(tiny_run, work, symlinks=True)
    run = work / layout.run_dir("tiny", "0.1", 1)
    summary = work / layout.scene_file("summary.csv", "tiny")
    before = pd.read_csv(summary)
    flip(run / "traj.nc")  # newer now: the jobs that read it run again, and check it
    first = snakemake(work, check=False)
    assert first.returncode != 0
    assert "traj.nc is damaged" in first.stderr and "--force" in first.stderr
    assert (run / "traj.nc.damaged").exists() and not (run / "traj.nc").exists()
    snakemake(work, "--force", str((run / "traj.nc").relative_to(work)))  # as the message says
    snakemake(work)
    pd.testing.assert_frame_equal(before, pd.read_csv(summary))
    with netCDF4.Dataset(run / "traj.nc") as ds:
        assert ds.dimensions["frame"].size > 0


@pytest.mark.workflow
@pytest.mark.engine
def test_a_truncated_chunk_file_is_named_and_made_again(tiny_run, tmp_path):
    """A kept per-cycle file of a finished chunk cut short: named by the store job that
    reads it, which removes the chunk's record and its engine job's manifest; the same
    command then re-runs that chunk (deterministic from its restart) and everything
    after it, to the same summary."""
    work = tmp_path / "work"
    shutil.copytree(tiny_run, work, symlinks=True)
    summary = work / layout.scene_file("summary.csv", "tiny")
    before = pd.read_csv(summary)
    strobe = work / layout.chunk_file(".strobe.dump.gz", "tiny", "0.1", 1, 0)
    strobe.write_bytes(strobe.read_bytes()[:-100])
    # A chunk's files are no Snakemake inputs (its job's manifest is): the damage shows
    # when a job reads them, here the store, made to run again.
    first = snakemake(work, "--forcerun", "store_traj", check=False)
    assert first.returncode != 0 and f"{strobe.name} is damaged" in first.stderr
    assert "Chunk 0's record and the engine-job manifest" in first.stderr
    assert not (work / layout.shear_job_file(".json", "tiny", "0.1", 1, 0, 0)).exists()
    snakemake(work)
    timing = ["wall_seconds", "atom_steps_per_second", "cpu_seconds"]  # the engine ran again
    after = pd.read_csv(summary)
    pd.testing.assert_frame_equal(before.drop(columns=timing), after.drop(columns=timing))
