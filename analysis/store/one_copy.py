"""One copy of a run's per-cycle data (config sampling.keep_cycle_dumps: false).

Each chunk leaves its per-cycle frames (key ``strobe``) and contact records (key
``cycle_contacts``) as engine dumps, and the store turns them into traj.nc and
cycle_contacts.nc. Kept, the dumps are a second copy of those files. Not kept:
once a store file is written, it is hard-linked into the run's engine directory
(``stored.traj.nc``, ``stored.cycle_contacts.nc``) with a ledger of the chunk dumps
it holds (their digests, in chunk order), and those dumps go, with the restarts
of all but the last KEPT_RESTARTS chunks; their digest sidecars stay, since the
chunks' records and the next chunk's bookkeeping name them.

The link is what makes one copy possible: Snakemake deletes a store file before it
re-runs the store (a run extended to more cycles), and the engine's link keeps the
data. The next store then takes the frames of the chunks the ledger holds from the
linked file, as stored, and reads only the dumps of the chunks after them
(analysis.store.netcdf.Head). Each step is atomic and the dumps go last, so a store
killed at any point leaves either the old ledger or the new one, each true of the
file it names.

Only the chunks the ledger holds unchanged are taken: a chunk that ran again (a
changed setting) has a new digest, and it and every later chunk come from their
dumps, which must then be there.
"""

import json
import os
from dataclasses import dataclass
from pathlib import Path

from analysis.common import digests
from analysis.common.atomic import write_json
from analysis.store.netcdf import Head

STORE_NAMES = {"strobe": "traj", "cycle_contacts": "cycle_contacts"}
# The restarts a stored run keeps: its last chunk's, which an extension starts from,
# and the one before, from which a last chunk that an extension lengthens runs again.
KEPT_RESTARTS = 2


class DroppedDump(RuntimeError):
    """A chunk's dump is gone and no stored file holds its frames."""


def stored_path(engine_dir, key: str) -> Path:
    """The engine directory's link to the store file of dump ``key``."""
    return Path(engine_dir) / f"stored.{STORE_NAMES[key]}.nc"


def ledger_path(engine_dir, key: str) -> Path:
    return Path(engine_dir) / f"stored.{STORE_NAMES[key]}.json"


def _ledger(engine_dir, key: str) -> dict:
    path = ledger_path(engine_dir, key)
    return json.loads(path.read_text()) if path.exists() else {"chunks": [], "digest": ""}


def _dump_digest(engine_dir, record: dict, key: str) -> str:
    """The digest the chunk's dump was written with: its sidecar outlives the dump."""
    sidecar = digests.digest_path(Path(engine_dir) / record["files"][key])
    return sidecar.read_text().split()[0] if sidecar.exists() else ""


def held(engine_dir, record: dict, key: str) -> bool:
    """Whether the engine directory's store file holds the dump ``key`` of the chunk
    of ``record`` as that chunk last wrote it."""
    chunks = _ledger(engine_dir, key)["chunks"]
    k, digest = record["chunk"], _dump_digest(engine_dir, record, key)
    return (k < len(chunks) and bool(digest) and chunks[k] == digest
            and stored_path(engine_dir, key).exists())


def restart_dropped(engine_dir, record: dict) -> bool:
    """Whether the chunk's restart went with its frames: traj.nc holds the chunk and
    it is not one of the last KEPT_RESTARTS chunks traj.nc holds."""
    held_chunks = len(_ledger(engine_dir, "strobe")["chunks"])
    return record["chunk"] < held_chunks - KEPT_RESTARTS and held(engine_dir, record, "strobe")


def _held_prefix(engine_dir, records: list[dict], key: str) -> int:
    """How many of the run's first chunks the store file holds unchanged."""
    count = 0
    while count < len(records) and held(engine_dir, records[count], key):
        count += 1
    return count


@dataclass(frozen=True)
class Sources:
    """Where a store of the chunks ``records`` reads dump ``key`` from: ``head``, the
    frames a stored file holds, then the dumps of the chunks after it."""

    head: Head
    dumps: list[str]


def sources(engine_dir, records: list[dict], key: str, verify=None) -> Sources:
    """The Sources of a store of the run's chunks ``records`` (in chunk order, from 0):
    the stored file checked against its ledger, each dump read by ``verify(chunk,
    path)`` (default: against its digest) first."""
    verify = verify or (lambda _, path: digests.verify(path))
    engine_dir = Path(engine_dir)
    count = _held_prefix(engine_dir, records, key)
    head = Head(None, 0)
    if count:
        path = stored_path(engine_dir, key)
        if digests.digest(path) != _ledger(engine_dir, key)["digest"]:
            raise digests.DamagedFile(
                f"{path} does not hold what its ledger {ledger_path(engine_dir, key).name} "
                "says: the run's per-cycle dumps were not kept (sampling.keep_cycle_dumps: "
                "false), so its chunks must run again: delete the run's engine directory "
                f"{engine_dir} and run your snakemake command")
        head = Head(path, records[count - 1]["cycles"][1])
    dumps = []
    for record in records[count:]:
        path = engine_dir / record["files"][key]
        if not path.exists():
            raise DroppedDump(
                f"chunk {record['chunk']}'s dump {path} is gone (sampling.keep_cycle_dumps: "
                f"false) and {stored_path(engine_dir, key).name} does not hold it as that "
                "chunk wrote it: delete the run's engine directory to run it again")
        verify(record["chunk"], path)
        dumps.append(str(path))
    return Sources(head, dumps)


def keep_one_copy(store_file, engine_dir, records: list[dict], key: str) -> None:
    """After ``store_file`` was written from the chunks ``records``: link it into the
    engine directory, ledger what it holds, and remove the chunks' dumps ``key`` (and
    for traj.nc the restarts no extension needs)."""
    engine_dir = Path(engine_dir)
    link = stored_path(engine_dir, key)
    tmp = link.with_name(f".{link.name}.{os.getpid()}.part")
    tmp.unlink(missing_ok=True)
    os.link(store_file, tmp)
    os.replace(tmp, link)
    sidecar = digests.digest_path(store_file)  # the writer's, of the same bytes
    digest = sidecar.read_text().split()[0] if sidecar.exists() else digests.digest(link)
    write_json(ledger_path(engine_dir, key),
               {"chunks": [_dump_digest(engine_dir, r, key) for r in records],
                "digest": digest})
    for record in records:
        (engine_dir / record["files"][key]).unlink(missing_ok=True)
    if key == "strobe":
        for record in records[:-KEPT_RESTARTS]:
            (engine_dir / record["files"]["restart"]).unlink(missing_ok=True)
