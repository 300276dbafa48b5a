"""Digests of stored files: a digest recorded beside a file when it is written and
checked before a later job reads it, so a file damaged on disk never flows into results.

Why: NetCDF-3 (traj.nc) has no checksums at all, and a gzip or record file shows a
truncation only where a reader happens to reach it. The digest is XXH3-128 (the
xxhash library): it guards against damage, not against an adversary, and at about
9 GB/s against SHA-256's 1.2 GB/s on this machine it costs what reading the file
costs. It goes into ``<file>.xxh128`` in xxhsum's format (``xxhsum -c`` checks it as
well). It is written before the file is moved into place, so a file under its real
name always has its digest. A data file a job reads without one (its sidecar deleted,
or the file put there by hand) is refused like a damaged one (``verify_all``); only
files that carry no results are read without (``UNDIGESTED``: logs, figures, pages,
rendered inputs).

A file that fails the check is moved aside to ``<file>.damaged`` (kept for a look,
never read again), and ``DamagedFile`` says so and how to make it again: the user's
command plus ``--force <file>`` (Snakemake does not remake a missing intermediate
file on its own while the files made from it exist), then the command as usual.

This module has side effects by design (it reads whole files and renames them); the
rest of the library stays pure.
"""

import fnmatch
import mmap
import os
from pathlib import Path

import xxhash


class DamagedFile(RuntimeError):
    """A stored file does not hold what was written to it."""


# What a job may read without a recorded digest: files that carry no results (the
# engine's and Snakemake's logs, figures, report pages, rendered inputs).
UNDIGESTED = ("*.log", "log.*", "*.log.*", "*.png", "*.pdf", "*.html", "*.in", "*.py")


def digest_path(path) -> Path:
    path = Path(path)
    return path.with_name(path.name + ".xxh128")


def recorded(path) -> str | None:
    """The digest recorded beside ``path`` when it was written (None if none);
    DamagedFile for a sidecar that holds none."""
    sidecar = digest_path(path)
    if not sidecar.exists():
        return None
    try:
        fields = sidecar.read_text().split()
    except (OSError, UnicodeDecodeError) as err:
        raise DamagedFile(f"{sidecar} cannot be read ({err}): the digest of {Path(path).name} "
                          "is lost; make the file again with --force") from None
    if len(fields) != 2 or len(fields[0]) != 32:
        raise DamagedFile(f"{sidecar} holds no digest of {Path(path).name} (empty or not "
                          "xxhsum's format): make the file again with --force")
    return fields[0]


def digest(path) -> str:
    """XXH3-128 of the file's bytes, hashed from a memory map (no copies: about twice
    as fast as reading it in blocks)."""
    with open(path, "rb") as fh:
        if os.fstat(fh.fileno()).st_size == 0:
            return xxhash.xxh3_128(b"").hexdigest()
        with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mapped:
            return xxhash.xxh3_128(mapped).hexdigest()


def record(path, name=None) -> None:
    """Write the digest of ``path`` beside the file ``name`` (default: ``path``
    itself; a writer passes its temporary file as ``path`` and the target as
    ``name``, and records before renaming)."""
    target = Path(name or path)
    line = f"{digest(path)}  {target.name}\n"
    sidecar = digest_path(target)
    tmp = sidecar.with_name(f".{sidecar.name}.{os.getpid()}.part")
    try:
        tmp.write_text(line)
        os.replace(tmp, sidecar)
    finally:
        tmp.unlink(missing_ok=True)


def verify(path, on_damage=None) -> None:
    """Check ``path`` against its recorded digest, if it has one; on a mismatch move
    it aside and raise DamagedFile naming it and what to do: by default, make it
    again with Snakemake's --force; ``on_damage()``, called first, may do what
    re-making the file takes and return the sentence that says so instead."""
    path = Path(path)
    want = recorded(path)
    if want is None or not path.is_file():
        return
    found = digest(path)
    if found == want:
        return
    aside = path.with_name(path.name + ".damaged")
    os.replace(path, aside)
    digest_path(path).unlink()
    remedy = on_damage() if on_damage else (
        f"Make it again from its inputs with your snakemake command plus `--force {path}`, "
        "then run your command as usual to bring what is made from it up to date.")
    raise DamagedFile(
        f"{path} is damaged: its digest is {found[:16]}..., not the {want[:16]}... "
        f"recorded when it was written. It was moved to {aside.name}. {remedy}")


def verify_all(paths) -> None:
    """``verify`` each of a job's inputs, and refuse a data file that has no recorded
    digest (it was not written by a job of this workflow, or its digest went)."""
    for path in paths:
        path = Path(path)
        if path.is_file() and recorded(path) is None and not any(
                fnmatch.fnmatch(path.name, pattern) for pattern in UNDIGESTED):
            raise DamagedFile(
                f"{path} has no recorded digest ({digest_path(path).name}): it was not "
                "written by a job of this workflow, or its digest was removed, so what it "
                f"holds cannot be trusted. Make it again with `--force {path}`.")
        verify(path)
