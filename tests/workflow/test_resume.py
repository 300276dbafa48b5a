"""Long runs survive being killed: SIGKILL of the whole Snakemake process group mid-chunk,
in the middle of a multi-chunk engine job, then the same command again, resumes from
the last finished chunk; extending a run reuses its chunks; the status table tells
which runs are done, running or failed. (tests/workflow/test_shear_job.py has the
bookkeeping case by case, with a stand-in engine.)"""

import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from shear_workflow import layout
from conftest import ROOT, SMALL_CHUNKED_SCENE, snakemake

pytestmark = [pytest.mark.workflow, pytest.mark.engine]

CONFIG = dict(SMALL_CHUNKED_SCENE, scene="resume",
              sweep={"mu": [0.1, 1.0], "seeds": [1], "cycles": 20})


def write_config(path, base=CONFIG, **sweep):
    cfg = dict(base, sweep=dict(base["sweep"], **sweep))
    path.write_text(yaml.safe_dump(cfg))
    return path


def engine_dir(workdir, mu):
    return workdir / layout.engine_dir(CONFIG["scene"], mu, 1)


def chunk_file(workdir, mu, k, suffix):
    return workdir / layout.chunk_file(suffix, CONFIG["scene"], mu, 1, k)


def jobs_named(proc, mu):
    """The chunks 'first-last' of the simulate_shear jobs of run ``mu`` that Snakemake
    reported running (or, in a dry run, planning)."""
    lines = (proc.stdout + proc.stderr).splitlines()
    found = set()
    for line in lines:
        if "wildcards:" in line and f"mu={mu}," in line and "first=" in line:
            fields = dict(kv.strip().split("=") for kv in line.split("wildcards:")[1].split(","))
            found.add(f"{fields['first']}-{fields['last']}")
    return sorted(found)


def job_log(workdir, mu, job):
    return (engine_dir(workdir, mu) / f"shear{job}.snakemake.log").read_text()


def status(workdir, config):
    proc = subprocess.run([sys.executable, "-m", "shear_workflow.status", str(config), "--results",
                           str(workdir / layout.RESULTS)], capture_output=True, text=True,
                          check=True)
    # the rows, between the header and the counts and scene-total lines
    return {line.split()[0]: line.split()[2] for line in proc.stdout.splitlines()[2:-2]}


def start_and_kill(workdir, config, mu, when_chunk_done):
    """Start the workflow in its own process group (one core, so runs go one after
    another) and SIGKILL the whole group while the chunk after ``when_chunk_done`` of
    run ``mu`` is running."""
    cmd = [sys.executable, "-m", "snakemake", "--cores", "1", "-s", str(ROOT / "Snakefile"),
           "--directory", str(workdir), "--configfile", str(config)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    done = chunk_file(workdir, mu, when_chunk_done, ".restart")
    running = chunk_file(workdir, mu, when_chunk_done + 1, ".log.lammps")
    deadline = time.time() + 300
    while not (done.exists() and running.exists()):
        assert proc.poll() is None, "the workflow ended before it could be killed"
        assert time.time() < deadline, "the chunk to kill never started"
        time.sleep(0.05)
    time.sleep(0.3)  # mid-chunk
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The same sweep, never interrupted."""
    workdir = tmp_path_factory.mktemp("uninterrupted")
    snakemake(workdir, config=write_config(workdir / "config.yaml"))
    return workdir


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("killed")
    config = write_config(workdir / "config.yaml")
    start_and_kill(workdir, config, "0.1", when_chunk_done=1)
    finished = {p: p.stat().st_mtime_ns for p in engine_dir(workdir, "0.1").glob("*.restart")}
    return workdir, config, finished


def test_status_after_the_kill(killed):
    workdir, config, _ = killed
    states = status(workdir, config)
    assert states["0.1"] == "killed"  # its job's process is gone
    # one core: before mu = 0.1, between its jobs, or after it
    assert states["1.0"] in ("waiting", "between", "done")


def test_kill_and_resume_equals_an_uninterrupted_run(killed, reference):
    workdir, config, finished = killed
    # Chunk 0 writes the window (cycles 2 to 5) and is a job of its own; chunks 1 to 3
    # are one job, killed while it ran chunk 2.
    assert set(finished) == {engine_dir(workdir, "0.1") / "prepared.restart",
                             chunk_file(workdir, "0.1", 0, ".restart"),
                             chunk_file(workdir, "0.1", 1, ".restart")}
    proc = snakemake(workdir, config=config)
    # Finished chunks were not redone: their restart files are untouched ...
    for path, mtime in finished.items():
        assert path.stat().st_mtime_ns == mtime, path.name
    # ... the killed job ran again and went on from its last finished chunk ...
    assert jobs_named(proc, "0.1") == ["0001-0003"]
    assert "chunk 1: finished before, kept" in job_log(workdir, "0.1", "0001-0003")
    for mu in ("0.1", "1.0"):
        run = layout.run_file("traj.nc", CONFIG["scene"], mu, 1)
        with xr.open_dataset(workdir / run) as got, xr.open_dataset(reference / run) as want:
            # ... with no cycle lost or doubled
            np.testing.assert_array_equal(got["frame_cycle"].values, np.arange(2, 21))
            np.testing.assert_array_equal(got["time"].values, want["time"].values)
            # The engine is deterministic from a restart: the redone chunk is the same.
            np.testing.assert_array_equal(got["coordinates"].values, want["coordinates"].values)
    assert status(workdir, config) == {"0.1": "done", "1.0": "done"}


@pytest.fixture(scope="module")
def extended(reference, tmp_path_factory):
    """The reference sweep extended from 20 to 28 cycles: (its directory, the restarts
    before, Snakemake's output)."""
    workdir = tmp_path_factory.mktemp("extended")
    shutil.copytree(reference, workdir, dirs_exist_ok=True)  # copy2: mtimes kept
    finished = {p: p.stat().st_mtime_ns for p in engine_dir(workdir, "0.1").glob("*.restart")}
    proc = snakemake(workdir, config=write_config(workdir / "longer.yaml", cycles=28))
    return workdir, finished, proc


def test_extending_a_run_reuses_its_chunks(extended):
    workdir, finished, proc = extended
    # Chunks [0, 5) .. [15, 20) are finished and unchanged; [20, 25) and [25, 28) are
    # new, run by the grown last job, which keeps the chunks it shares with the old one.
    for mu in ("0.1", "1.0"):
        assert jobs_named(proc, mu) == ["0001-0005"]
        log = job_log(workdir, mu, "0001-0005")
        assert all(f"chunk {k}: finished before, kept" in log for k in (1, 2, 3))
        with xr.open_dataset(workdir / layout.run_file("traj.nc", CONFIG["scene"], mu, 1)) as traj:
            np.testing.assert_array_equal(traj["frame_cycle"].values, np.arange(2, 29))
    for path, mtime in finished.items():
        assert path.stat().st_mtime_ns == mtime, path.name


# One copy of the per-cycle data: the store files, which an extension appends to; as
# configs/paper.yaml stores them, but for the rounding (tests/store/test_store.py).
ONE_COPY = dict(CONFIG, sampling=dict(CONFIG["sampling"], keep_cycle_dumps=False,
                                      cycle_forces="window", traj_format="compressed"),
                sweep=dict(CONFIG["sweep"], mu=[0.1]))
STORED = {"traj.nc": ("strobe.dump.gz", "stored.traj.nc"),
          "cycle_contacts.nc": ("cycle.contacts", "stored.cycle_contacts.nc")}


def assert_one_copy(workdir):
    engine = engine_dir(workdir, "0.1")
    for name, (dump, link) in STORED.items():
        assert not list(engine.glob(f"chunk*.{dump}")), f"no second copy of {name}"
        store = workdir / layout.run_file(name, CONFIG["scene"], "0.1", 1)
        assert store.samefile(engine / link), f"{name} is hard-linked into engine/"
    assert len(list(engine.glob("chunk*.restart"))) == 2, "the last two restarts stay"


def one_copy_run_extended(workdir, config):
    """The one-copy run of 20 cycles in ``workdir``, then extended to 28: only its last
    engine job runs again, and one copy remains."""
    snakemake(workdir, config=write_config(workdir.with_suffix(".short.yaml"), config))
    assert_one_copy(workdir)
    # Snakemake deletes traj.nc and cycle_contacts.nc before it stores the longer run:
    # the engine's links keep their frames, and only the new chunks' dumps are read.
    long = write_config(workdir.with_suffix(".long.yaml"), config, cycles=28)
    proc = snakemake(workdir, config=long)
    assert jobs_named(proc, "0.1") == ["0001-0005"]
    assert_one_copy(workdir)
    return workdir


@pytest.mark.slow  # 3 min each: a run stored and extended twice over
def test_an_extended_one_copy_run_stores_what_a_run_with_every_dump_stores(extended,
                                                                          tmp_path):
    workdir = one_copy_run_extended(tmp_path / "one-copy", ONE_COPY)
    reference = extended[0]
    run = lambda name: layout.run_file(name, CONFIG["scene"], "0.1", 1)
    with xr.open_dataset(workdir / run("traj.nc")) as got, \
            xr.open_dataset(reference / run("traj.nc")) as want:
        assert got.attrs["config_sha256"] != want.attrs["config_sha256"]
        xr.testing.assert_equal(got, want)  # every value; the provenance differs
    with xr.open_dataset(workdir / run("cycle_contacts.nc")) as got, \
            xr.open_dataset(reference / run("cycle_contacts.nc")) as want:
        window = got["frame"] <= CONFIG["sampling"]["window_cycles"]
        assert got.force_frames == CONFIG["sampling"]["window_cycles"] + 1
        xr.testing.assert_equal(got.drop_vars(["fn", "ft"]), want.drop_vars(["fn", "ft"]))
        xr.testing.assert_equal(got[["fn", "ft"]].where(window, drop=True),
                                want[["fn", "ft"]].where(window, drop=True))
        assert got["fn"].where(~window, drop=True).isnull().all()
    # ... and every scalar of the run is what the run with every dump and force gives
    timings = ["wall_seconds", "cpu_seconds", "atom_steps_per_second"]
    got, want = (pd.read_csv(d / layout.scene_file("summary.csv", CONFIG["scene"]))
                 .query("mu == 0.1").drop(columns=timings).reset_index(drop=True)
                 for d in (workdir, reference))
    pd.testing.assert_frame_equal(got, want)
    plan = snakemake(workdir, "--dry-run", "--quiet", config=workdir.with_suffix(".long.yaml"))
    assert plan.stdout.count("simulate_shear") == 0


# On a period grid (sampling.traj_period), as configs/paper.yaml may store a long run.
ON_GRID = dict(ONE_COPY, sampling=dict(ONE_COPY["sampling"], traj_period=64))
FRAME_VARIABLES = ["coordinates", "time", "rotation", "ncontacts", "cell_lengths"]


@pytest.mark.slow  # 3 min each: a run stored and extended twice over
def test_an_extended_run_on_a_period_grid_stores_and_gives_what_every_frame_does(extended,
                                                                                tmp_path):
    """The one-copy run of 20 cycles extended to 28, at P = 64: of its 27 kept cycles
    traj.nc holds the frames of the first (the grid's one multiple of 64), of the
    window and the last, and beside them every cycle's series and the sums of every
    pair of frames, which the store read from the dumps before and after the
    extension; the run's scalars are those of the run stored whole and analysed on
    every lag."""
    from analysis.dynamics import aging
    from analysis.dynamics.outputs import FRAME_READ_SERIES
    from analysis.dynamics.voronoi import neighbour_set_hashes
    from analysis.store.run_files import frames_kept
    workdir = one_copy_run_extended(tmp_path / "on-grid", ON_GRID)
    reference = extended[0]
    run = lambda name: layout.run_file(name, CONFIG["scene"], "0.1", 1)
    sampling = CONFIG["sampling"]
    w0 = sampling["transient_cycles"]  # the window at the start (window_at: start)
    keep = frames_kept(28, w0, (w0, w0 + sampling["window_cycles"]), 64)
    with xr.open_dataset(workdir / run("traj.nc")) as got, \
            xr.open_dataset(reference / run("traj.nc")) as want:
        assert got.attrs["traj_period"] == 64
        assert got.sizes["frame"] == keep.sum() < want.sizes["frame"]
        xr.testing.assert_equal(got[FRAME_VARIABLES],
                                want[FRAME_VARIABLES].isel(frame=np.flatnonzero(keep)))
        np.testing.assert_array_equal(got["cycle"], np.arange(2, 29))
        mobile = np.flatnonzero(want["wall"].values == 0)
        xy = want["coordinates"].values[:, :, :2]
        series = aging.CycleSeries(want["radius"].values, want["wall"].values == 1)
        labels = neighbour_set_hashes(xy, want["radius"].values, mobile)
        phi, tmsd, changed = zip(*(series.add(*frame) for frame in zip(xy, labels)))
        np.testing.assert_array_equal(got["phi_cycle"], phi)
        np.testing.assert_array_equal(got["tmsd_cycle"], np.r_[tmsd[1:], np.nan])
        flags = np.zeros(xy.shape[:2], dtype=np.int8)
        for k, moved in enumerate(changed):
            flags[k, mobile[moved]] = 1
        np.testing.assert_array_equal(got["voronoi_changed"], flags)
        assert flags.any()
        assert got["short_origins"].values[1] == 26       # lag 1: every origin
    with xr.open_dataset(workdir / run("dynamics.nc")) as dynamics:
        assert (dynamics.attrs["lag_grid"], dynamics.attrs["origin_period"]) == ("banded", 64)
    timings = ["wall_seconds", "cpu_seconds", "atom_steps_per_second"]
    # read off the frames alone: not at every cycle on a grid, so NaN there
    frame_read = ["quiet_fraction", *(f"drift_{name}{se}" for name in FRAME_READ_SERIES
                                      for se in ("", "_se"))]
    got, want = (pd.read_csv(d / layout.scene_file("summary.csv", CONFIG["scene"]))
                 .query("mu == 0.1").drop(columns=timings).reset_index(drop=True)
                 for d in (workdir, reference))
    assert got[frame_read].isna().all(axis=None) and want[frame_read].notna().all(axis=None)
    pd.testing.assert_frame_equal(got.drop(columns=frame_read), want.drop(columns=frame_read))
