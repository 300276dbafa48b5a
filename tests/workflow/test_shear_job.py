"""An engine job's chunk bookkeeping (workflow/lib/shear_workflow/shear_job.py) with a
stand-in engine that writes each chunk's files as text naming the chunk and its cycles:
which chunks a job runs, which it keeps, and what a killed, extended, re-configured or
damaged run does. The real engine's resume is tests/workflow/test_resume.py."""

import dataclasses
import gzip
import json
import logging
import re
from pathlib import Path

import pytest

from analysis.simulate.protocol import RunSpec, chunk_bounds, engine_jobs
from analysis.common import digests
from analysis.common.atomic import atomic_path
from analysis.store import one_copy as stored
from analysis.store.netcdf import Head
from shear_workflow import configuration, job_resources, layout, run_identity, shear_job, status
from shear_workflow.shear_job import ShearJob
from conftest import TINY

SETTINGS = {"timestep": 5e-5}
LOG = logging.getLogger("test")


def spec(cycles=20):
    # chunks of 5 cycles; the window, cycles 2 to 5, is written by chunk 0 alone
    return RunSpec(mu=0.1, seed=1, cycles=cycles, n_mobile=200, d_small=1.0, d_big=1.4,
                   small_fraction=2 / 3, density=1.0, kn=2e8, gamma_n=11900.0,
                   pressure=98100.0, strain_amplitude=0.05, strain_rate=1.0, timestep=5e-5,
                   compaction_time=0.4, settle_time=0.05, compaction_mu=0.0, spin=0.0,
                   transient_cycles=2, window_cycles=3, samples_per_cycle=20,
                   chunk_cycles=5)


class StandInEngine:
    """Writes every output of a chunk as one line: the chunk, its cycles, and the restart
    it started from; ``fail_at`` makes the run of that chunk die half-way."""

    class EngineError(RuntimeError):
        pass

    def __init__(self, fail_at=None):
        self.ran, self.fail_at = [], fail_at

    def run_chunk(self, workdir, spec, templates, chunk, geometry, names, on_step=None):
        c0, c1 = chunk_bounds(spec.cycles, spec.chunk_cycles)[chunk]
        start = (workdir / names["previous_restart"]).read_text().strip()
        line = f"chunk {chunk} cycles {c0}-{c1} from [{start}]\n"
        if chunk == self.fail_at:
            (workdir / names["strobe"]).write_text("half a chunk")
            raise self.EngineError("killed")
        self.ran.append(chunk)
        for key in ("restart", "strobe", "cycle_contacts", "quarter", "wall", "drive",
                    "input", "log"):
            (workdir / names[key]).write_text(line)
        (workdir / names["samples"]).write_text(line if c1 >= 2 and c0 < 5 else "")


@pytest.fixture
def engine_dir(tmp_path):
    (tmp_path / "prepared.restart").write_text("prepared")
    digests.record(tmp_path / "prepared.restart")
    return tmp_path


def identity_of(spec):
    return run_identity.of("stand-in", "stand-in", spec)


def run_job(engine_dir, spec, job, engine, settings=SETTINGS):
    """Run one engine job as simulate_shear.py does; return its manifest's path."""
    first, last = job
    manifest = engine_dir / layout.shear_job_basename(".json", first, last)
    samples = engine_dir / layout.shear_job_basename(".samples.contacts", first, last)
    records = ShearJob(engine_dir, spec, engine, first, last, settings, ".log.stand-in",
                       identity=identity_of(spec)).run(
        None, {}, samples, engine_dir / "progress.json", LOG)
    shear_job.write_manifest(manifest, first, last, records)
    return manifest


def run_all(engine_dir, spec, engine, settings=SETTINGS):
    return [run_job(engine_dir, spec, job, engine, settings)
            for job in engine_jobs(spec.cycles, spec.chunk_cycles, spec.window, 3)]


def strobe_lines(manifests):
    return [gzip.open(p, "rt").read() for p in shear_job.chunk_inputs(manifests, "strobe")]


def test_jobs_run_every_chunk_once_in_order_each_from_the_restart_before(engine_dir):
    engine = StandInEngine()
    manifests = run_all(engine_dir, spec(), engine)
    assert [m.name for m in manifests] == ["shear0000-0000.json", "shear0001-0003.json"]
    assert engine.ran == [0, 1, 2, 3]
    assert strobe_lines(manifests) == [
        "chunk 0 cycles 0-5 from [prepared]\n",
        "chunk 1 cycles 5-10 from [chunk 0 cycles 0-5 from [prepared]]\n",
        "chunk 2 cycles 10-15 from [chunk 1 cycles 5-10 from [chunk 0 cycles 0-5 from "
        "[prepared]]]\n",
        "chunk 3 cycles 15-20 from [chunk 2 cycles 10-15 from [chunk 1 cycles 5-10 from "
        "[chunk 0 cycles 0-5 from [prepared]]]]\n"]
    assert shear_job.chunk_paths(manifests, "quarter", window_only=True) == [
        str(engine_dir / "chunk0000.quarter.dump.gz")]


def test_a_killed_job_loses_only_its_running_chunk(engine_dir):
    s = spec()
    run_job(engine_dir, s, (0, 0), StandInEngine())
    with pytest.raises(StandInEngine.EngineError):
        run_job(engine_dir, s, (1, 3), StandInEngine(fail_at=3))
    assert not (engine_dir / "shear0001-0003.json").exists()
    assert not (engine_dir / "chunk0003.done.json").exists()
    kept = {k: (engine_dir / f"chunk{k:04d}.restart").stat().st_mtime_ns for k in (1, 2)}
    resumed = StandInEngine()
    manifest = run_job(engine_dir, s, (1, 3), resumed)
    assert resumed.ran == [3]  # chunks 1 and 2 were finished: not redone
    for k, mtime in kept.items():
        assert (engine_dir / f"chunk{k:04d}.restart").stat().st_mtime_ns == mtime
    again = engine_dir / "again"
    again.mkdir()
    (again / "prepared.restart").write_text("prepared")
    assert strobe_lines([engine_dir / "shear0000-0000.json", manifest]) == strobe_lines(
        run_all(again, s, StandInEngine()))  # the same as a run never killed


def test_extending_a_run_runs_only_its_new_and_grown_chunks(engine_dir):
    run_all(engine_dir, spec(cycles=18), StandInEngine())  # chunk 3 is cycles 15 to 18
    longer = StandInEngine()
    manifests = run_all(engine_dir, spec(cycles=28), longer)
    assert [m.name for m in manifests] == ["shear0000-0000.json", "shear0001-0003.json",
                                           "shear0004-0005.json"]
    assert longer.ran == [3, 4, 5]
    assert [line.split(" from")[0] for line in strobe_lines(manifests)] == [
        "chunk 0 cycles 0-5", "chunk 1 cycles 5-10", "chunk 2 cycles 10-15",
        "chunk 3 cycles 15-20", "chunk 4 cycles 20-25", "chunk 5 cycles 25-28"]


def test_a_window_at_the_end_moves_with_an_extension_and_runs_only_its_new_chunks(
        engine_dir):
    """sampling.window_at end: 20 cycles, window 17-20 (chunk 3); extended to 30,
    window 27-30 (chunk 5). Chunk 3 wrote the old window's outputs and stays finished,
    its record now saying it writes none, so that the window's readers take chunk 5
    alone."""
    at_end = lambda cycles, base: dataclasses.replace(spec(cycles), window_start=base - 3)
    run_all(engine_dir, at_end(20, 20), StandInEngine())
    longer = StandInEngine()
    manifests = run_all(engine_dir, at_end(30, 30), longer)
    assert longer.ran == [4, 5]
    assert shear_job.chunk_paths(manifests, "quarter", window_only=True) == [
        str(engine_dir / "chunk0005.quarter.dump.gz")]
    records = [json.loads((engine_dir / f"chunk{k:04d}.done.json").read_text())
               for k in range(6)]
    assert [r["window"] for r in records] == [False] * 5 + [[27, 30]]


def test_a_rerun_chunk_removes_the_manifests_that_listed_it(engine_dir):
    run_all(engine_dir, spec(cycles=18), StandInEngine())
    stale = engine_dir / "shear0001-0003.json"  # lists chunk 3 as cycles 15 to 18
    # A longer run whose jobs are grouped otherwise (more ranks, say) runs chunk 3 anew:
    # a shorter run asked for again must not find a manifest that still claims it.
    engine = StandInEngine()
    run_job(engine_dir, spec(cycles=28), (3, 5), engine)
    assert engine.ran == [3, 4, 5]
    assert not stale.exists()
    assert json.loads((engine_dir / "shear0000-0000.json").read_text())["chunks"][0][
        "cycles"] == [0, 5]  # untouched


def test_changed_settings_rerun_every_chunk(engine_dir):
    run_all(engine_dir, spec(), StandInEngine())
    engine = StandInEngine()
    run_all(engine_dir, spec(), engine, settings={"timestep": 4e-5})
    assert engine.ran == [0, 1, 2, 3]


def test_a_chunk_rerun_from_a_different_restart_reruns_those_after_it(engine_dir):
    run_all(engine_dir, spec(), StandInEngine())
    (engine_dir / "prepared.restart").write_text("prepared again")  # a new preparation
    digests.record(engine_dir / "prepared.restart")
    engine = StandInEngine()
    run_all(engine_dir, spec(), engine)
    assert engine.ran == [0, 1, 2, 3]


def test_a_window_chunk_whose_samples_are_gone_is_run_again(engine_dir):
    run_all(engine_dir, spec(), StandInEngine())
    (engine_dir / "shear0000-0000.samples.contacts").unlink()  # temporary, consumed
    engine = StandInEngine()
    run_all(engine_dir, spec(), engine)
    assert engine.ran == [0]  # its restart is the same, so chunks 1 to 3 stay finished


def test_a_damaged_chunk_file_names_itself_and_makes_its_job_run_again(engine_dir):
    manifests = run_all(engine_dir, spec(), StandInEngine())
    (engine_dir / "chunk0002.strobe.dump.gz").write_text("flipped bits")
    with pytest.raises(digests.DamagedFile, match="chunk0002.strobe.dump.gz is damaged.*"
                       "Chunk 2's record and the engine-job manifest"):
        shear_job.chunk_inputs(manifests, "strobe")
    assert not manifests[1].exists() and not (engine_dir / "chunk0002.done.json").exists()
    engine = StandInEngine()
    run_job(engine_dir, spec(), (1, 3), engine)
    assert engine.ran == [2]


def test_manifests_with_a_gap_are_refused(engine_dir):
    manifests = run_all(engine_dir, spec(), StandInEngine())
    with pytest.raises(ValueError, match="do not hold consecutive chunks: chunk 1"):
        shear_job.chunk_paths(manifests[1:], "strobe")


# -- run identity: a chunk goes on only from a restart its own run wrote

def put_other_runs_restart(engine_dir, k=0):
    """Chunk k's restart replaced by another run's, its digest with it (a copy by hand)."""
    restart = engine_dir / f"chunk{k:04d}.restart"
    restart.write_text("chunk 0 cycles 0-5 from [the mu = 1 run]\n")
    digests.record(restart)


def test_another_runs_restart_in_a_job_makes_the_chunk_that_wrote_it_run_again(engine_dir):
    s = spec()
    run_job(engine_dir, s, (0, 0), StandInEngine())
    put_other_runs_restart(engine_dir)  # chunk 1, in the next job, is not run yet
    with pytest.raises(run_identity.IdentityError, match="not the restart chunk 0 of this run"):
        run_job(engine_dir, s, (1, 3), StandInEngine())
    assert not (engine_dir / "shear0000-0000.json").exists()
    engine = StandInEngine()
    manifests = run_all(engine_dir, s, engine)
    assert engine.ran == [0, 1, 2, 3]
    again = engine_dir / "again"
    again.mkdir()
    (again / "prepared.restart").write_text("prepared")
    digests.record(again / "prepared.restart")
    assert strobe_lines(manifests) == strobe_lines(run_all(again, s, StandInEngine()))


def test_another_runs_restart_within_a_job_is_rerun_there(engine_dir):
    s = spec(cycles=28)
    run_job(engine_dir, s, (0, 0), StandInEngine())
    run_job(engine_dir, s, (1, 1), StandInEngine())
    put_other_runs_restart(engine_dir, k=1)
    engine = StandInEngine()
    run_job(engine_dir, s, (1, 3), engine)  # chunk 1's record no longer holds: it runs
    assert engine.ran == [1, 2, 3]


def test_a_chunk_record_of_another_run_is_not_finished(engine_dir):
    run_all(engine_dir, spec(), StandInEngine())
    engine = StandInEngine()  # the same settings and files, another seed's identity
    run_job(engine_dir, dataclasses.replace(spec(), seed=2), (0, 0), engine)
    assert engine.ran == [0]


def test_a_preparation_restart_that_is_not_the_runs_own_is_refused(tmp_path):
    run_dir = tmp_path / "run"
    engine_dir = run_dir / "engine"
    engine_dir.mkdir(parents=True)
    (engine_dir / "prepared.restart").write_text("prepared")
    digests.record(engine_dir / "prepared.restart")
    run_identity.record(run_dir, identity_of(spec()),
                        prepared_restart=digests.recorded(engine_dir / "prepared.restart"))
    (engine_dir / "prepared.restart").write_text("another run's preparation")
    digests.record(engine_dir / "prepared.restart")
    with pytest.raises(run_identity.IdentityError, match="not the restart this run's prep"):
        run_job(engine_dir, spec(), (0, 0), StandInEngine())


def test_runs_recorded_before_the_wall_drive_go_on_as_fix_move_runs(tmp_path):
    """A record without wall_drive is a fix move run: the same identity and digest as
    wall_drive: move (its chunks stay valid), refused under the oscillator with the
    config that goes on with it."""
    legacy = identity_of(dataclasses.replace(spec(), wall_drive="move"))
    assert "wall_drive" not in legacy["physics"]
    oscillator = identity_of(spec())
    assert oscillator["physics"]["wall_drive"] == "oscillator"
    assert run_identity.digest(oscillator) != run_identity.digest(legacy)
    run_dir = tmp_path / "scene" / "runs" / "mu0.1" / "seed1"
    run_dir.mkdir(parents=True)
    run_identity.record(run_dir, legacy)
    run_identity.check_runs({run_dir: legacy})
    with pytest.raises(run_identity.IdentityError,
                       match=r"(?s)wall_drive: None -> oscillator.*wall_drive: move"):
        run_identity.check_runs({run_dir: oscillator})


def test_a_manifest_missing_a_chunk_record_is_refused(engine_dir):
    manifests = run_all(engine_dir, spec(), StandInEngine())
    manifest = json.loads(manifests[1].read_text())
    manifest["chunks"] = manifest["chunks"][:1] + manifest["chunks"][2:]  # chunk 2 gone
    manifests[1].write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match=r"incomplete: it holds chunks \[1, 3\] of its 1 to 3"):
        shear_job.chunk_paths(manifests, "strobe")
    manifest["chunks"] = manifest["chunks"][:1]  # the last ones gone: not a stopped run
    manifests[1].write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match=r"incomplete: it holds chunks \[1\]"):
        shear_job.chunk_paths(manifests, "strobe")


class Assessor:
    """A stand-in assessment: the criteria hold from chunk ``met_from`` on (never if
    None); it counts its calls."""

    def __init__(self, met_from=None):
        self.met_from, self.calls = met_from, []

    def __call__(self, job, k):
        self.calls.append(k)
        met = self.met_from is not None and k >= self.met_from
        return {"met": met, "checks": {"steady": met}}


def run_extending(engine_dir, assess, min_cycles=10, cap=40, until=("steady",)):
    """A run of at least ``min_cycles``, planned up to ``cap`` (chunks of 5, jobs of 3)."""
    s = spec(cycles=cap)
    stop = shear_job.StopRule(min_cycles, until, assess)
    manifests = []
    for first, last in engine_jobs(s.cycles, s.chunk_cycles, s.window, 3):
        manifest = engine_dir / layout.shear_job_basename(".json", first, last)
        samples = engine_dir / layout.shear_job_basename(".samples.contacts", first, last)
        records = ShearJob(engine_dir, s, StandInEngine(), first, last, SETTINGS,
                           ".log.stand-in", identity=identity_of(s)).run(
            None, {}, samples, engine_dir / "p.json", LOG, stop=stop)
        shear_job.write_manifest(manifest, first, last, records)
        manifests.append(manifest)
    return manifests


def test_an_extending_run_stops_where_its_criteria_first_hold(engine_dir):
    assess = Assessor(met_from=4)
    manifests = run_extending(engine_dir, assess)
    # assessed before each chunk from cycle 10 on: chunks 2, 3, 4; met before chunk 4
    assert assess.calls == [2, 3, 4]
    assert shear_job.run_cycles(manifests) == 20
    assert [len(json.loads(m.read_text())["chunks"]) for m in manifests] == [1, 3, 0, 0]


def test_an_extending_run_that_never_meets_its_criteria_stops_at_the_cap(engine_dir):
    assess = Assessor(met_from=None)
    manifests = run_extending(engine_dir, assess)
    assert assess.calls == [2, 3, 4, 5, 6, 7]
    assert shear_job.run_cycles(manifests) == 40


def test_an_extending_run_is_never_shorter_than_its_cycles(engine_dir):
    assess = Assessor(met_from=0)  # met from the start
    manifests = run_extending(engine_dir, assess, min_cycles=12)
    assert assess.calls == [3]  # the first chunk boundary at or after cycle 12 is 15
    assert shear_job.run_cycles(manifests) == 15


def test_verdicts_are_kept_so_a_rerun_does_not_assess_again(engine_dir):
    run_extending(engine_dir, Assessor(met_from=4))
    again = Assessor(met_from=4)
    manifests = run_extending(engine_dir, again)
    assert again.calls == [] and shear_job.run_cycles(manifests) == 20
    # new criteria are a new question: assessed anew, the chunks kept
    other = Assessor(met_from=6)
    manifests = run_extending(engine_dir, other, until=("steady", "tau_cont"))
    assert other.calls == [2, 3, 4, 5, 6] and shear_job.run_cycles(manifests) == 30


def test_a_damaged_restart_of_an_earlier_job_makes_that_job_run_again(engine_dir):
    manifests = run_all(engine_dir, spec(), StandInEngine())
    (engine_dir / "chunk0000.restart").write_text("flipped bits")
    (engine_dir / "chunk0001.done.json").unlink()  # chunk 1 must run from it again
    with pytest.raises(digests.DamagedFile, match="Chunk 0's record"):
        run_job(engine_dir, spec(), (1, 3), StandInEngine())
    assert not manifests[0].exists()  # so the next invocation re-runs the window job
    engine = StandInEngine()
    run_all(engine_dir, spec(), engine)
    assert engine.ran == [0, 1]  # chunk 0's new restart is the same: 2 and 3 are kept


def test_the_status_table_shows_a_run_that_stopped_early_as_done_at_its_length(tmp_path):
    cfg, _ = configuration.load(TINY)
    cfg = dict(cfg, sweep=dict(cfg["sweep"], mu=[0.1]), extension={"max_cycles": 25,
                                                                    "until": ["steady"]})
    cfg, _ = configuration.validate(cfg)
    run = configuration.expand_runs(cfg)[0]
    jobs = job_resources.run_jobs(configuration.run_spec(cfg, run), 1440)
    # planned to the cap: chunks of 5 up to 25 cycles, the window (cycles 7-10, the end
    # of the shortest length) a job of its own
    assert jobs == [(0, 0), (1, 1), (2, 4)]
    engine = Path(layout.engine_dir("tiny", "0.1", 1, results=tmp_path))
    engine.mkdir(parents=True)
    for (first, last), chunks in zip(jobs, ([(0, 5)], [(5, 10)], [(10, 15)])):
        records = [{"chunk": k, "cycles": list(c), "window": [7, 10] if k == 1 else False,
                    "files": {}}
                   for k, c in enumerate(chunks, start=first)]
        shear_job.write_manifest(engine / layout.shear_job_basename(".json", first, last),
                                 first, last, records)
    (row,) = status.run_rows(cfg, tmp_path, now=0.0)
    assert row["state"] == "done" and row["cycles_done"] == 15 == row["cycles_planned"]


# -- one copy of the per-cycle data (config sampling.keep_cycle_dumps false)

def store_one_copy(engine_dir, manifests, key="strobe"):
    """What a store job does when the dumps are not kept: write a store file (here a
    stand-in with its digest) from the chunks' sources, then keep it as the one copy."""
    found = shear_job.chunk_sources(manifests, key)
    store = engine_dir / f"{key}.store"
    store.unlink(missing_ok=True)  # Snakemake deletes a store file before re-running it
    with atomic_path(store) as tmp:
        tmp.write_text(f"store through chunk {len(shear_job.manifest_chunks(manifests)) - 1}")
    shear_job.keep_one_copy(store, manifests, key)
    return found


def test_one_copy_drops_the_dumps_and_keeps_the_chunks_finished(engine_dir):
    manifests = run_all(engine_dir, spec(), StandInEngine())
    first = store_one_copy(engine_dir, manifests)
    assert first.head == Head(None, 0) and len(first.dumps) == 4
    assert not list(engine_dir.glob("chunk*.strobe.dump.gz")), "the dumps went"
    assert len(list(engine_dir.glob("chunk*.strobe.dump.gz.xxh128"))) == 4, "not their digests"
    assert list(engine_dir.glob("chunk*.cycle.contacts")), "only the stored key's"
    link = stored.stored_path(engine_dir, "strobe")
    assert link.samefile(engine_dir / "strobe.store"), "a hard link: no second copy"
    assert sorted(p.name for p in engine_dir.glob("chunk*.restart")) == [
        "chunk0002.restart", "chunk0003.restart"], "the last two restarts stay"
    again = StandInEngine()
    run_all(engine_dir, spec(), again)
    assert again.ran == [], "held chunks are finished"
    assert shear_job.chunk_sources(manifests, "strobe") == stored.Sources(Head(link, 20), [])


def test_a_run_extended_after_one_copy_reads_only_its_new_dumps(engine_dir):
    store_one_copy(engine_dir, run_all(engine_dir, spec(), StandInEngine()))
    longer = StandInEngine()
    manifests = run_all(engine_dir, spec(cycles=28), longer)
    assert longer.ran == [4, 5]
    found = store_one_copy(engine_dir, manifests)
    assert found.head == Head(stored.stored_path(engine_dir, "strobe"), 20)
    assert [Path(p).name for p in found.dumps] == ["chunk0004.strobe.dump.gz",
                                                  "chunk0005.strobe.dump.gz"]
    assert json.loads(stored.ledger_path(engine_dir, "strobe").read_text())["chunks"] == [
        shear_job.recorded_digest(engine_dir / f"chunk{k:04d}.strobe.dump.gz")
        for k in range(6)]


def test_chunks_run_again_are_read_from_their_new_dumps(engine_dir):
    store_one_copy(engine_dir, run_all(engine_dir, spec(), StandInEngine()))
    (engine_dir / "prepared.restart").write_text("prepared again")
    digests.record(engine_dir / "prepared.restart")
    engine = StandInEngine()
    manifests = run_all(engine_dir, spec(), engine)
    assert engine.ran == [0, 1, 2, 3]
    assert shear_job.chunk_sources(manifests, "strobe").head == Head(None, 0)


def test_a_dropped_dump_that_no_store_holds_is_named(engine_dir):
    manifests = run_all(engine_dir, spec(), StandInEngine())
    store_one_copy(engine_dir, manifests)
    stored.ledger_path(engine_dir, "strobe").unlink()
    with pytest.raises(stored.DroppedDump, match=r"chunk 0's dump .*chunk0000.strobe.dump.gz "
                       r"is gone \(sampling.keep_cycle_dumps: false\)"):
        shear_job.chunk_sources(manifests, "strobe")


def test_a_damaged_stored_file_is_named(engine_dir):
    manifests = run_all(engine_dir, spec(), StandInEngine())
    store_one_copy(engine_dir, manifests)
    stored.stored_path(engine_dir, "strobe").write_text("flipped bits")
    with pytest.raises(digests.DamagedFile, match=r"stored.traj.nc does not hold what its "
                       r"ledger stored.traj.json says"):
        shear_job.chunk_sources(manifests, "strobe")


def test_a_last_chunk_that_an_extension_lengthens_runs_again_from_the_restart_kept(engine_dir):
    store_one_copy(engine_dir, run_all(engine_dir, spec(cycles=18), StandInEngine()))
    longer = StandInEngine()
    manifests = run_all(engine_dir, spec(cycles=28), longer)  # chunk 3: 15-18 -> 15-20
    assert longer.ran == [3, 4, 5]
    found = shear_job.chunk_sources(manifests, "strobe")
    assert found.head == Head(stored.stored_path(engine_dir, "strobe"), 15)
    assert [Path(p).name[:9] for p in found.dumps] == ["chunk0003", "chunk0004", "chunk0005"]


def test_a_chunk_whose_restart_went_with_the_store_cannot_run_again_and_says_so(engine_dir):
    store_one_copy(engine_dir, run_all(engine_dir, spec(), StandInEngine()))
    (engine_dir / "chunk0002.done.json").unlink()  # chunk 2 must run again, from chunk 1
    with pytest.raises(stored.DroppedDump, match=r"chunk 2 cannot run: the restart it starts "
                       r"from, .*chunk0001.restart, went when the run was stored"):
        run_all(engine_dir, spec(), StandInEngine())


def test_a_job_sent_sigterm_says_stopped_and_takes_its_engine_with_it(tmp_path):
    """SIGTERM (Snakemake's Ctrl-C, a scheduler's cancel) in the job's process, while
    its engine (here `sleep 30`) runs: the engine is killed at once, JobStopped is
    raised, and the chunk's progress record says "stopped"."""
    import os
    import signal
    import threading
    import time
    from analysis.simulate.engines.shared import run_process
    from shear_workflow.scripting import JobStopped, stop_on_sigterm
    started = time.monotonic()
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGTERM)).start()
    with stop_on_sigterm(), pytest.raises(JobStopped):
        run_process(["sleep", "30"], "stand-in", re.compile("ERROR.*"), "in", "log",
                    cwd=tmp_path, poll_seconds=0.1)
    assert time.monotonic() - started < 5
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # put back

    class Stopping(StandInEngine):
        def run_chunk(self, workdir, spec, templates, chunk, geometry, names, on_step=None):
            raise JobStopped("stopped by SIGTERM")
    (tmp_path / "prepared.restart").write_text("prepared")
    digests.record(tmp_path / "prepared.restart")
    with pytest.raises(JobStopped):
        run_job(tmp_path, spec(), (0, 0), Stopping())
    record = json.loads((tmp_path / "progress.json").read_text())
    assert record["state"] == "stopped" and record["message"] == "stopped by SIGTERM"
    assert not (tmp_path / "chunk0000.done.json").exists()
