"""The one way a file of the workflow is written: under a temporary name beside its
target, flushed to disk, its digest recorded (``digests``), then renamed onto the
target. A reader, or a kill, never sees half a file; a failed write leaves nothing
that looks complete; a full disk says so, naming the target."""

import contextlib
import errno
import json
import math
import os
import secrets
import shutil
from pathlib import Path

from analysis.common import digests

# Below this much free space after a failed write, the failure is the full disk (the
# netCDF library reports ENOSPC only as "NetCDF: HDF error").
DISK_FULL_BYTES = 16 << 20


class DiskFull(OSError):
    """The disk filled up while a file was written."""


@contextlib.contextmanager
def disk_full_named(target):
    """Re-raise a write failure on a (nearly) full disk as DiskFull, naming ``target``."""
    try:
        yield
    except (OSError, RuntimeError) as err:
        free = shutil.disk_usage(Path(target).parent).free
        if getattr(err, "errno", None) == errno.ENOSPC or free < DISK_FULL_BYTES:
            raise DiskFull(errno.ENOSPC, f"the disk is full: {target} could not be written "
                           f"({free / 1e6:.1f} MB free on its file system; the partial file "
                           f"was removed). Free some space and re-run ({err})") from None
        raise


def remove_temporaries(folder) -> tuple[int, int]:
    """Remove every writer's temporary (hidden ``.*.part``) under ``folder``; (files,
    bytes) removed. Only for a folder no live writer uses: a killed writer leaves its
    temporary (a paper-scale traj.nc's is up to about 100 GB), and nothing else does."""
    files = size = 0
    for tmp in Path(folder).rglob(".*.part"):
        if tmp.is_file():
            size += tmp.stat().st_size
            tmp.unlink(missing_ok=True)
            files += 1
    return files, size


@contextlib.contextmanager
def atomic_path(path, digest: bool = True):
    """Yield a hidden temporary path beside ``path``; when the block completes, fsync
    it, record its digest (unless ``digest`` is False: figures, which no job reads)
    and rename it onto ``path``. If the block raises, the temporary goes. The name
    carries the PID and a random token, so two writers never share a temporary."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.part")
    try:
        with disk_full_named(path):
            yield tmp
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            if digest:
                digests.record(tmp, path)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(path, obj) -> None:
    """JSON, atomically. Non-finite floats are written as null."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_strict(obj), indent=1, allow_nan=False) + "\n")


# Lossless compression of the analysis files' numeric arrays (byte shuffle, zlib 1):
# the default scene's constraints.nc to 0.33 of its bytes, dynamics.nc to 0.77.
COMPRESSION = {"zlib": True, "complevel": 1, "shuffle": True}


def write_netcdf(dataset, path) -> None:
    """An xarray Dataset as netCDF-4, atomically, its numeric arrays compressed
    (``COMPRESSION``; strings and scalars as they are)."""
    encoding = {name: COMPRESSION for name, var in dataset.variables.items()
                if var.ndim and var.dtype.kind in "biuf"}
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, format="NETCDF4", encoding=encoding)


def write_csv(table, path, digest: bool = True) -> None:
    """A pandas DataFrame without its index, atomically (``digest`` as for
    ``atomic_path``: False for a table no job reads, such as one written into docs/)."""
    with atomic_path(path, digest=digest) as tmp:
        table.to_csv(tmp, index=False)


def write_text(path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def _strict(obj):
    """NaN and infinities become null: strict JSON, readable by any tool. A null
    scalar means undefined; its companion flags (e.g. _censored) say why."""
    if isinstance(obj, dict):
        return {k: _strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_strict(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj
