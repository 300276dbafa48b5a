"""Who a run is, recorded in its folder and checked before anything runs.

A run's identity is what fixes its trajectory: its scene, engine, mu, seed and every
physical and protocol number of its RunSpec (``physics``), not what only chooses
what is measured or how the work is cut (its length, window, sampling, chunks,
ranks). It is written to the run's folder (``run.json``, with its digest) when the
run is prepared, and again with the digest of the prepared restart once that exists.
Every chunk record carries the identity's digest and the digest of the restart the
chunk wrote (shear_job.py), so a chunk goes on only from a restart its own run wrote.

Before any job, whether or not Snakemake's ``.snakemake/`` holds anything, the plan
compares each run folder's record with what the config asks (``check_runs``): a
config that changes a scene's physics under runs that exist is refused, with the
keys that differ and how to name a new scene; a run is never re-run in place with
other physics. Folders made before identities were recorded have no ``run.json``;
their first job writes it (they are taken as what the config says, as before).
"""

import hashlib
import json
from pathlib import Path

from analysis.common import digests
from analysis.common.atomic import write_json

FILE = "run.json"
# RunSpec fields that do not change the trajectory: what is measured, how the work
# is cut into chunks and ranks, and the run's (extensible) length.
NOT_PHYSICS = ("cycles", "transient_cycles", "window_cycles", "window_start",
               "samples_per_cycle", "chunk_cycles", "ranks")
# RunSpec fields added after runs were recorded, with the value those runs had: an
# identity or trigger leaves such a field out at that value, so the older records, their
# digests and their chunks stay valid (a run of the old drive goes on with
# protocol.wall_drive: move, not from the start).
IMPLIED = {"wall_drive": "move"}
SHOWN = 5  # mismatching runs named in a refusal; the rest are counted


class IdentityError(RuntimeError):
    """A run's folder holds another run than the config asks for."""


def physics(spec) -> dict:
    """The RunSpec fields that fix the run's trajectory (the preparation's trigger)."""
    return explicit({k: v for k, v in vars(spec).items() if k not in NOT_PHYSICS})


def explicit(fields: dict) -> dict:
    """``fields`` without those at their IMPLIED value."""
    return {k: v for k, v in fields.items() if k not in IMPLIED or IMPLIED[k] != v}


def of(scene: str, engine: str, spec) -> dict:
    """The identity of the run ``spec`` of ``scene`` on ``engine``."""
    return {"scene": scene, "engine": engine, "physics": physics(spec)}


def digest(identity: dict) -> str:
    """A short, stable digest of an identity (what chunk records carry)."""
    text = json.dumps(identity, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def path(run_dir) -> Path:
    return Path(run_dir) / FILE


def recorded(run_dir) -> dict | None:
    """The run folder's record (identity, prepared restart's digest), None if it has
    none; a damaged or unreadable record is refused by name."""
    file = path(run_dir)
    if not file.exists():
        return None
    digests.verify_all([file])
    try:
        record = json.loads(file.read_text())
        record["identity"]["physics"]
    except (ValueError, KeyError, TypeError):
        raise IdentityError(f"{file} is not a run identity record: delete the run's "
                            "folder to run it again") from None
    return record


def differences(found: dict, wanted: dict) -> list[str]:
    """'key: recorded -> asked' for each field in which two identities differ."""
    flat = [({**{k: v for k, v in i.items() if k != "physics"}, **i["physics"]})
            for i in (found, wanted)]
    keys = sorted(set(flat[0]) | set(flat[1]))
    return [f"{k}: {flat[0].get(k)} -> {flat[1].get(k)}" for k in keys
            if flat[0].get(k) != flat[1].get(k)]


def record(run_dir, identity: dict, prepared_restart: str | None = None) -> None:
    """Write the run folder's record; IdentityError if it holds another run's."""
    check_runs({run_dir: identity})
    write_json(path(run_dir), {"identity": identity, "prepared_restart": prepared_restart})
    digests.record(path(run_dir))


def check_runs(wanted: dict) -> None:
    """Refuse a plan (IdentityError) in which some run folder holds another run than
    the config asks for. ``wanted``: run folder -> the identity the config gives it."""
    wrong = []
    for run_dir, identity in wanted.items():
        kept = recorded(run_dir)
        if kept is not None and kept["identity"] != identity:
            wrong.append((Path(run_dir), differences(kept["identity"], identity)))
    if wrong:
        raise IdentityError(_refusal(wrong))


def _refusal(wrong: list) -> str:
    lines = [f"{len(wrong)} run folder(s) hold runs made with other physics than this "
             "config asks for (recorded -> asked):"]
    lines += [f"  {run_dir}: {'; '.join(diff)}" for run_dir, diff in wrong[:SHOWN]]
    if len(wrong) > SHOWN:
        lines.append(f"  and {len(wrong) - SHOWN} more")
    if any(d.startswith("wall_drive: None") for _, diff in wrong for d in diff):
        lines.append("Runs recorded without wall_drive were driven by fix move: "
                     "`protocol: {wall_drive: move}` goes on with them.")
    scene = wrong[0][0].parents[2]
    lines.append(f"A run is never re-run in place with other physics. Name a new scene for "
                 f"these settings (`scene:` in the config, or --config scene=<new name>), "
                 f"or delete {scene}/runs to make the scene again.")
    return "\n".join(lines)
