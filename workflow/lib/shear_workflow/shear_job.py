"""One engine job: chunks first..last of a run, one after another.

Each chunk leaves its files under its own name (engine/chunk{k}.*), their digests, and
last a record of what it ran (engine/chunk{k}.done.json: its cycles, the settings it
depends on, its run's identity (run_identity.py), the digest of the restart it started
from and of the one it wrote). A chunk with a record that still matches is finished and
never run again, so:

- a job killed mid-way (SIGKILL, time limit, node lost) loses only its running chunk:
  its re-run, with the same command or as Snakemake's retry, starts from the last
  finished chunk's restart;
- a run extended to more cycles gets a new last job, which finds the chunks it shares
  with the old one finished and runs only the rest;
- a changed setting (a params trigger) invalidates every record, a moved measurement
  window the records of the chunks that must now write its outputs (a chunk that wrote
  the old window's stays finished), and a chunk re-run from a restart that differs
  invalidates those after it;
- a chunk starts only from a restart its own run wrote: one put in its place (another
  run's, with its digest) is not the one the chunk before recorded, so that chunk runs
  again (a chunk 0 whose prepared restart is not the run's is refused).

Records written before run identities (no "run" or "restart_digest" field) are taken
as their run's.

The job's own output is its manifest (engine/shear{first}-{last}.json, the records of
its chunks, written when all are finished), which is what Snakemake tracks and later
jobs read; and its contact samples, which only a job of one window chunk has.
"""

import gzip
import hashlib
import json
import shutil
from pathlib import Path

from analysis.simulate import chunk_bounds, writes_window
from analysis.store import one_copy as stored
from analysis.common import digests
from analysis.common.atomic import write_json
from shear_workflow import layout, run_identity
from shear_workflow.scripting import ChunkProgress, JobStopped

# The files a chunk keeps, by the engine adapter's output key. The per-cycle frames
# are kept gzipped (a fifth of their size); the contact records as they come.
CHUNK_SUFFIXES = {"restart": ".restart", "strobe": ".strobe.dump.gz",
                  "cycle_contacts": ".cycle.contacts", "quarter": ".quarter.dump.gz",
                  "wall": ".wall.dat", "drive": ".drive.dat"}
GZIPPED = ("strobe", "quarter")


def trigger_digest(trigger: dict) -> str:
    """A short, stable digest of a chunk's settings (a params trigger, JSON-able)."""
    text = json.dumps(trigger, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def recorded_digest(path: Path) -> str:
    """The digest recorded beside ``path`` when it was written ('' if none)."""
    return digests.recorded(path) or ""


class ShearJob:
    """The chunks first..last of one run, in its engine directory ``engine_dir``."""

    def __init__(self, engine_dir, spec, engine, first: int, last: int, trigger: dict,
                 log_suffix: str, *, identity: dict):
        self.dir, self.spec, self.engine = Path(engine_dir), spec, engine
        self.run_digest = run_identity.digest(identity)
        self.log_suffix = log_suffix  # the engine's logs carry its name (.log.lammps)
        self.first, self.last = first, last
        self.trigger = trigger_digest(trigger)
        self.bounds = chunk_bounds(spec.cycles, spec.chunk_cycles)

    # -- names -------------------------------------------------------------------

    def files(self, k: int) -> dict:
        """Output key -> file name (in the engine directory) of chunk ``k``'s kept files:
        its outputs, its rendered input and the engine's log."""
        suffixes = dict(CHUNK_SUFFIXES, input=".in", log=self.log_suffix)
        return {key: layout.chunk_basename(suffix, k) for key, suffix in suffixes.items()}

    def previous_restart(self, k: int) -> Path:
        return self.dir / layout.previous_restart_basename(k)

    def record_path(self, k: int) -> Path:
        return self.dir / layout.chunk_basename(".done.json", k)

    def in_window(self, k: int) -> bool:
        return writes_window(self.bounds[k], self.spec.window)

    def window_of(self, k: int) -> list[int] | bool:
        """What chunk ``k``'s record says of the window: the window [w0, w1) whose
        outputs it writes, or False. Not the job's trigger: a window that moves (a run
        with its window at the end, extended) re-runs only the chunks it touches."""
        return list(self.spec.window) if self.in_window(k) else False

    # -- what is finished ----------------------------------------------------------

    def expected_record(self, k: int) -> dict:
        return {"chunk": k, "cycles": list(self.bounds[k]), "trigger": self.trigger,
                "run": self.run_digest, "previous_restart": recorded_digest(self.previous_restart(k)),
                "window": self.window_of(k), "files": self.files(k)}

    def finished(self, k: int, samples: Path) -> bool:
        """Whether chunk ``k`` is finished as this job would run it: its record matches
        and its files (and, for a window chunk, its samples) are there."""
        path = self.record_path(k)
        if not path.exists():
            return False
        written = json.loads(path.read_text())
        if not _same_run(written, self.expected_record(k)) or not self._wrote_restart(written):
            return False
        record = self.expected_record(k)
        kept = [self.dir / name for key, name in record["files"].items()
                if not (stored.held(self.dir, record, key) if key in stored.STORE_NAMES
                        else key == "restart" and stored.restart_dropped(self.dir, record))]
        if self.in_window(k):
            kept.append(samples)
        return all(p.exists() and digests.digest_path(p).exists() for p in kept)

    def _wrote_restart(self, record: dict) -> bool:
        """Whether the chunk's restart (where it is kept) is the one it recorded."""
        restart = self.dir / record["files"]["restart"]
        want = record.get("restart_digest")
        return want is None or not restart.exists() or recorded_digest(restart) == want

    def _check_start(self, k: int) -> None:
        """Refuse to start chunk ``k`` from a restart its run did not write."""
        start = self.previous_restart(k)
        if k == 0:
            kept = run_identity.recorded(self.dir.parent)
            want = kept and kept.get("prepared_restart")
            if want and recorded_digest(start) != want:
                raise run_identity.IdentityError(
                    f"{start} is not the restart this run's preparation wrote (its digest "
                    f"differs from the one in {run_identity.path(self.dir.parent)}): delete "
                    f"the run's folder {self.dir.parent} to make it again")
            return
        path = self.record_path(k - 1)
        before = json.loads(path.read_text()) if path.exists() else None
        if before is None or before.get("run", self.run_digest) != self.run_digest or not (
                self._wrote_restart(before)):
            raise run_identity.IdentityError(
                f"{start} is not the restart chunk {k - 1} of this run wrote (another "
                f"run's, or put there by hand). {_rerun_chunk(self.dir, k - 1)}")

    def sources(self, k: int, key: str) -> stored.Sources:
        """Where a store of the chunks before ``k`` reads their dumps ``key`` from."""
        records = [json.loads(self.record_path(j).read_text()) for j in range(k)]
        return stored.sources(self.dir, records, key, self._verify)

    def _verify(self, k: int, path) -> None:
        _verify_chunk_file(self.dir, k, path)

    # -- running -------------------------------------------------------------------

    def run(self, templates, geometry: dict, samples: Path, progress_path, log,
            stop=None) -> list[dict]:
        """Run every chunk of the job that is not finished; return their records.

        ``stop`` (a StopRule) makes a self-extending run end early: before each chunk
        that starts at or after its shortest length, the run so far is assessed, and
        where the criteria hold no chunk from there on runs, in this job or a later one.
        """
        records = []
        stopped = stop.stop_point(self) if stop else None
        for k in range(self.first, self.last + 1):
            if stopped is not None and k >= stopped:
                log.info("chunk %d: not run, the run stopped at cycle %d", k,
                         self.bounds[stopped][0])
                break
            if stop and stop.applies(self, k) and stop.verdict(self, k, log)["met"]:
                log.info("chunk %d: not run, the run has what it was extended for", k)
                break
            if self.finished(k, samples):
                log.info("chunk %d: finished before, kept", k)
                self._settle_window(k)
            else:
                log.info("chunk %d: cycles %d to %d", k, *self.bounds[k])
                self._run_chunk(k, templates, geometry, samples, progress_path)
            records.append(json.loads(self.record_path(k).read_text()))
        return records

    def _settle_window(self, k: int) -> None:
        """A kept chunk that wrote the outputs of a window no longer its own records
        that it writes none: later jobs that read the window's files by the records
        (chunk_paths, window_only) must not take its old ones."""
        written = json.loads(self.record_path(k).read_text())
        settled = {**written, **self.expected_record(k)}
        if written != settled:
            write_json(self.record_path(k), settled)

    def _run_chunk(self, k, templates, geometry, samples: Path, progress_path):
        # Unfinished until its record is rewritten; and no other job's manifest (one of a
        # shorter run, say) may go on listing what this chunk is about to overwrite.
        invalidate(self.dir, k)
        if k > 0:  # a damaged restart makes its chunk (in this job or before) run again
            if not self.previous_restart(k).exists():
                raise stored.DroppedDump(
                    f"chunk {k} cannot run: the restart it starts from, "
                    f"{self.previous_restart(k)}, went when the run was stored "
                    "(sampling.keep_cycle_dumps: false); delete the run's engine directory "
                    "to run it again")
            _verify_chunk_file(self.dir, k - 1, self.previous_restart(k))
        else:
            digests.verify(self.previous_restart(k))
        self._check_start(k)
        kept = self.files(k)
        names = {key: name.removesuffix(".gz") for key, name in kept.items()}
        names.update(samples=samples.name, previous_restart=self.previous_restart(k).name)
        first_cycle, last_cycle = self.bounds[k]
        progress = ChunkProgress(progress_path, self.spec, k, first_cycle)
        progress.write(first_cycle, "running")
        try:
            self.engine.run_chunk(self.dir, self.spec, templates, k, geometry, names,
                                  on_step=progress.on_step)
        except self.engine.EngineError as err:
            progress.write(first_cycle, "failed", str(err))
            raise
        except JobStopped as err:
            progress.write(first_cycle, "stopped", str(err))
            raise
        # An engine that had nothing to write (no contacts, a chunk outside the window)
        # leaves an empty file, not a missing one.
        for name in (samples.name, names["cycle_contacts"], *(names[k] for k in GZIPPED)):
            (self.dir / name).touch()
        for key in GZIPPED:
            _gzip_into_place(self.dir / names[key], self.dir / kept[key])
        for name in kept.values():  # what later jobs read is checked before they do
            digests.record(self.dir / name)
        if self.in_window(k):
            digests.record(samples)
        write_json(self.record_path(k), dict(
            self.expected_record(k), restart_digest=recorded_digest(self.dir / kept["restart"])))
        progress.write(last_cycle, "done")


def job_manifests(engine_dir) -> dict[Path, range]:
    """Every job manifest in a run's engine directory, with the chunks it holds."""
    manifests = Path(engine_dir).glob(f"{layout.SHEAR_JOB_GLOB}.json")
    return {path: chunks for path in manifests
            if (chunks := layout.shear_job_chunks(path.name)) is not None}


def invalidate(engine_dir, k: int) -> None:
    """Make chunk ``k`` unfinished: remove its record and the manifests that list it, so
    that Snakemake re-runs the job holding it and what was made from that."""
    (Path(engine_dir) / layout.chunk_basename(".done.json", k)).unlink(missing_ok=True)
    for manifest, chunks in job_manifests(engine_dir).items():
        if k in chunks:
            manifest.unlink(missing_ok=True)


def _verify_chunk_file(engine_dir, k: int, path) -> None:
    """digests.verify for a file of chunk ``k``; a damaged one also makes the chunk
    unfinished, so that the same command re-runs it (from the restart before it)."""

    digests.verify(path, on_damage=lambda: _rerun_chunk(engine_dir, k))


def _rerun_chunk(engine_dir, k: int) -> str:
    """Make chunk ``k`` unfinished (``invalidate``) and say how it is made again."""
    invalidate(engine_dir, k)
    return (f"Chunk {k}'s record and the engine-job manifest that lists it were removed: "
            "your snakemake command, run again, re-runs that chunk and what is made from it.")


class StopRule:
    """When a self-extending run stops (config extension; configuration.stop_rule):
    at the first chunk boundary at or after ``min_cycles`` where ``assess(job, k)``,
    the criteria on the run's chunks before chunk k, says "met".

    Each verdict is kept beside the chunk it precedes (chunk{k}.verdict.json) with what
    it was made from (the criteria, the digest of the restart chunk k would start
    from), so a re-run or a later job reads it instead of assessing again, and a run
    that changed before k (or new criteria) is assessed anew."""

    def __init__(self, min_cycles: int, until, assess):
        self.min_cycles, self.until, self.assess = min_cycles, list(until), assess

    def applies(self, job: ShearJob, k: int) -> bool:
        return k > 0 and job.bounds[k][0] >= self.min_cycles

    def _path(self, job: ShearJob, k: int) -> Path:
        return job.dir / layout.chunk_basename(".verdict.json", k)

    def _key(self, job: ShearJob, k: int) -> dict:
        return {"until": self.until, "previous_restart": recorded_digest(job.previous_restart(k))}

    def kept_verdict(self, job: ShearJob, k: int) -> dict | None:
        path = self._path(job, k)
        if not path.exists():
            return None
        kept = json.loads(path.read_text())
        key = self._key(job, k)
        return kept if {name: kept.get(name) for name in key} == key else None

    def verdict(self, job: ShearJob, k: int, log) -> dict:
        kept = self.kept_verdict(job, k)
        if kept is None:
            kept = dict(self.assess(job, k), cycles=job.bounds[k][0], **self._key(job, k))
            write_json(self._path(job, k), kept)
        checks = (f"{name} {'yes' if ok else 'no'}" for name, ok in kept["checks"].items())
        log.info("at cycle %d: %s", kept["cycles"], ", ".join(checks))
        return kept

    def stop_point(self, job: ShearJob) -> int | None:
        """The chunk before which the run stopped, from the verdicts kept (None if it
        has not)."""
        for k in range(1, job.first + 1):
            if self.applies(job, k):
                kept = self.kept_verdict(job, k)
                if kept is not None and kept["met"]:
                    return k
        return None


def _gzip_into_place(raw: Path, target: Path) -> None:
    tmp = target.with_name(f".{target.name}.part")
    with open(raw, "rb") as src, gzip.open(tmp, "wb", compresslevel=1) as dst:
        shutil.copyfileobj(src, dst, length=1 << 20)
    tmp.replace(target)
    raw.unlink()


def write_manifest(path, first: int, last: int, records: list[dict]) -> None:
    """The job's manifest: its chunks' records, fewer than first..last only where a
    self-extending run stopped ("stopped")."""
    stopped = len(records) < last - first + 1
    write_json(path, {"first": first, "last": last, "stopped": stopped, "chunks": records})


def _manifest_records(path) -> list[dict]:
    """A manifest's chunk records; ValueError unless they are its chunks first..last
    (up to where its run stopped; a manifest written before "stopped" was recorded may
    end early)."""
    manifest = json.loads(Path(path).read_text())
    records, first, last = manifest["chunks"], manifest["first"], manifest["last"]
    chunks = [r["chunk"] for r in records]
    whole = list(range(first, last + 1))
    if chunks != (whole[:len(chunks)] if manifest.get("stopped", True) else whole):
        raise ValueError(f"the job manifest {path} is incomplete: it holds chunks {chunks} "
                         f"of its {first} to {last}; delete it and run your command again")
    return records


def manifest_chunks(manifests) -> list[dict]:
    """The chunk records of a run's job manifests, in chunk order; ValueError unless
    each manifest is complete and together they cover the run's cycles from 0 without
    gap or overlap (no cycle lost or doubled)."""
    records = sorted((r for m in manifests for r in _manifest_records(m)),
                     key=lambda r: r["chunk"])
    if len({r["run"] for r in records if "run" in r}) > 1:
        raise ValueError(f"the job manifests {[str(m) for m in manifests]} hold chunks of "
                         "different runs")
    cycle = 0
    for index, record in enumerate(records):
        c0, c1 = record["cycles"]
        if record["chunk"] != index or c0 != cycle:
            raise ValueError(f"the job manifests {[str(m) for m in manifests]} do not hold "
                             f"consecutive chunks: chunk {record['chunk']} (cycles {c0} to "
                             f"{c1}) follows cycle {cycle}")
        cycle = c1
    return records


def run_cycles(manifests) -> int:
    """The cycles the run's chunks hold: its length, which a self-extending run decides."""
    return manifest_chunks(manifests)[-1]["cycles"][1]


def _same_run(recorded: dict, expected: dict) -> bool:
    """Whether a chunk's record is what this job would write: every field alike, but
    a chunk that wrote window outputs no longer asked of it (the window moved on when
    its run was extended) is finished all the same: its other files are the same."""
    window, wrote = expected["window"], recorded.get("window")
    recorded = {"run": expected["run"], **recorded}  # an older record: its run's
    rest = {k: v for k, v in recorded.items() if k not in ("window", "restart_digest")}
    return rest == {k: v for k, v in expected.items() if k != "window"} and (
        wrote == window or (window is False and wrote not in (None, False)))


def chunk_paths(manifests, key: str, *, window_only: bool = False) -> list[str]:
    """The files ``key`` (e.g. "strobe") of a run's chunks, from its job manifests;
    ``window_only``: of the chunks that write window outputs only."""
    return [path for _, path in _chunk_files(manifests, key, window_only)]


def chunk_inputs(manifests, key: str, *, window_only: bool = False) -> list[str]:
    """chunk_paths, each checked against its recorded digest before a job reads it."""
    found = _chunk_files(manifests, key, window_only)
    for k, path in found:
        _verify_chunk_file(Path(path).parent, k, path)
    return [path for _, path in found]


def chunk_sources(manifests, key: str) -> stored.Sources:
    """Where the store reads the dumps ``key`` (strobe or cycle_contacts) of a run's
    chunks from: the dumps, or a stored file for the chunks it holds (shear_workflow.
    stored), each checked before it is read."""
    engine_dir = Path(manifests[0]).parent
    return stored.sources(engine_dir, manifest_chunks(manifests), key,
                          lambda k, path: _verify_chunk_file(engine_dir, k, path))


def keep_one_copy(store_file, manifests, key: str) -> None:
    """stored.keep_one_copy for the store file of dumps ``key`` of a run's chunks."""
    stored.keep_one_copy(store_file, Path(manifests[0]).parent, manifest_chunks(manifests),
                         key)


def _chunk_files(manifests, key: str, window_only: bool) -> list[tuple[int, str]]:
    engine_dir = Path(manifests[0]).parent
    return [(r["chunk"], str(engine_dir / r["files"][key])) for r in manifest_chunks(manifests)
            if r["window"] or not window_only]
