"""Streaming reader of LAMMPS-format text dumps (``dump custom`` per-atom frames and
``dump local`` entries), with the integrity checks the trajectory store relies on.

A dump is a sequence of frames, each a nine-line header and N data lines::

    ITEM: TIMESTEP
    <step>
    ITEM: NUMBER OF ATOMS          (local dumps: ITEM: NUMBER OF ENTRIES)
    <N>
    ITEM: BOX BOUNDS ff ff pp
    <xlo> <xhi>                    (triclinic boxes: a third number, the tilt)
    <ylo> <yhi>
    <zlo> <zhi>
    ITEM: ATOMS id xu yu ...       (local dumps: ITEM: ENTRIES c_a c_b ...)
    <N lines of numbers>

LIGGGHTS writes the same format, so the reader knows no engine: the caller passes the
columns it wants as ``{common name: dump column}`` (analysis.simulate.engines.lammps has the
maps for LAMMPS) and gets the values back under the common names.

Contact record files. Where a text dump cannot carry what was measured (the contact
forces at force time: LAMMPS takes them by a callback, templates/lammps/
contact_sampler.py.j2, LIGGGHTS's adapter rebuilds them, ``liggghts.exact_samples``),
contacts come in a binary file of the same frames, which both write: ``RECORD_MAGIC``, then per frame an int64 step and an int64 count followed by
that many ``RECORD_DTYPE`` rows (atom ids, normal and tangential force, exact
float64). A reader asked for a ``local`` dump takes either form, by the file's first
bytes, and returns the same ``Frames`` (its ``lines`` then count frames, not lines).

Parser strategy. The file is read in blocks of ``block_bytes`` (a frame larger than
a block grows the buffer to that one frame), so memory is bounded by the block and
the largest frame, never by the file. In each block a fast path finds the frames by
their headers: the nine header lines of a frame are checked in Python (a few
microseconds a frame), its data run to the next ``ITEM: TIMESTEP`` line and must hold
exactly the announced number of lines (a vectorised count). The data lines of all
such frames of the block are joined into one buffer and parsed by a single
``pandas.read_csv`` call (C engine, one space as separator, as LAMMPS writes them).
At the first doubt (a bad header, a miscount, a failed parse) the rest of the block
goes to the general path, which indexes every newline of the block, accepts the same
frames and words the errors below. The ``read_csv`` call is the bulk of the cost, so
reading takes about the time ``read_csv`` alone takes on the file. Values come back as
float64, which holds the dumps' ``%.12g`` numbers and integer ids exactly.

Integrity. Whatever is wrong, a ``DumpError`` names the file, the line and what was
expected there: a header line that is not the expected ``ITEM:``, a non-integer step
or count, a missing column, a data line with a missing, extra or non-numeric value
(the fast parse fails or yields NaN, and a line-by-line pass then finds the first
offending line), a file cut in the middle of a frame or of a line. ``read_sequence``
adds the checks across the dumps of consecutive chunks: the frames must come at
exactly the expected steps (a frame duplicated, out of order or missing, a file
missing or empty, frames beyond the end), with the expected number of rows, and
per-atom frames must hold each atom id 1..N exactly once (they are returned in id
order whatever order the engine wrote them in).
"""

from __future__ import annotations

import bisect
import gzip
import io
import itertools
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

DEFAULT_BLOCK_BYTES = 1 << 20
HEADER_LINES = 9
RECORD_MAGIC = b"CONTACT-RECORDS-1\n"
RECORD_DTYPE = np.dtype([("id1", "<i4"), ("id2", "<i4"), ("fn", "<f8"), ("ft", "<f8")])
RECORD_HEADER = np.dtype([("step", "<i8"), ("count", "<i8")])
# The column map that reads a record file (its fields by their own names).
RECORD_COLUMNS = {name: name for name in RECORD_DTYPE.names}

# Per-dump-kind header lines: the count line and the prefix of the column line.
_KIND_ITEMS = {
    "atom": (b"ITEM: NUMBER OF ATOMS", b"ITEM: ATOMS"),
    "local": (b"ITEM: NUMBER OF ENTRIES", b"ITEM: ENTRIES"),
}
_SHOW = 80  # characters of an offending line quoted in a message
_ONE_PIECE = 8 << 20  # bodies up to this size are parsed by read_csv in one piece


class DumpError(ValueError):
    """A dump does not hold what it should. ``path`` and ``line`` (1-based) locate the
    problem (in a record file ``line`` is the frame's number: ``unit`` says which);
    the message says what was expected there."""

    def __init__(self, path, line: int | None, message: str, unit: str = "line"):
        self.path = os.fspath(path)
        self.line = line
        self.detail = message
        self.unit = unit
        where = f"{self.path}, {unit} {line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")

    def __reduce__(self):  # picklable, e.g. across a process pool
        return type(self), (self.path, self.line, self.detail, self.unit)


@dataclass(frozen=True)
class Frames:
    """Consecutive frames of one dump, parsed together.

    ``steps``, ``counts`` (data rows per frame), ``lines`` (1-based line of each
    frame's ``ITEM: TIMESTEP``) and ``boxes`` ([frame, xyz, lo/hi], cm) have one entry
    per frame; every array of ``columns`` (keyed by the caller's common names) holds
    the rows of all frames one after the other, frame k at
    ``offsets[k]:offsets[k + 1]``.
    """

    path: str
    steps: np.ndarray
    counts: np.ndarray
    lines: np.ndarray
    boxes: np.ndarray
    columns: dict[str, np.ndarray]
    unit: str = "line"  # what ``lines`` count: "frame" in a record file

    def __len__(self) -> int:
        return self.steps.size

    @property
    def offsets(self) -> np.ndarray:
        return np.concatenate([[0], np.cumsum(self.counts)])

    def frame(self, k: int) -> dict[str, np.ndarray]:
        """Frame ``k``'s rows, {common name: values}."""
        a, b = self.offsets[k], self.offsets[k + 1]
        return {name: values[a:b] for name, values in self.columns.items()}

    def line_of(self, row: int) -> int:
        """The file line that holds data row ``row`` (an index into ``columns``); in a
        record file, the number of the frame that holds it."""
        offsets = self.offsets
        k = int(np.searchsorted(offsets, row, side="right")) - 1
        if self.unit != "line":
            return int(self.lines[k])
        return int(self.lines[k]) + HEADER_LINES + int(row - offsets[k])

    def step_line(self, k: int) -> int:
        """Where frame ``k``'s step is written: the line after its ``ITEM: TIMESTEP``."""
        return int(self.lines[k]) + (self.unit == "line")

    def error(self, line: int | None, message: str) -> DumpError:
        return DumpError(self.path, line, message, self.unit)

    def take(self, keep) -> Frames:
        """The frames selected by the boolean mask ``keep``, with their rows."""
        keep = np.asarray(keep, dtype=bool)
        if keep.all():
            return self
        rows = np.repeat(keep, self.counts)
        return Frames(self.path, self.steps[keep], self.counts[keep], self.lines[keep],
                      self.boxes[keep], {k: v[rows] for k, v in self.columns.items()},
                      self.unit)


def open_dump(path):
    """A dump opened for binary reading; ``.gz`` files are decompressed on the fly
    (the workflow keeps each chunk's per-cycle dumps gzipped, so that extending a run
    can rebuild its trajectory without re-running the engine)."""
    return gzip.open(path, "rb") if str(path).endswith(".gz") else open(path, "rb")


def _text(raw: bytes) -> str:
    text = raw.decode("utf-8", errors="replace")
    return text if len(text) <= _SHOW else text[:_SHOW] + "..."


class _Buffer:
    """A block of whole lines and where they start, with line numbers in the file.

    ``known`` are the newline positions of the first ``known_bytes`` bytes, when
    they were found already (the carried-over start of a frame): only the rest is
    scanned."""

    def __init__(self, data: bytes, first_line: int, known=None, known_bytes: int = 0):
        self.data = data
        self.first_line = first_line  # file line number of the buffer's line 0
        new = np.flatnonzero(np.frombuffer(data, np.uint8, offset=known_bytes) == 10)
        ends = new + known_bytes if known is None else np.concatenate([known, new + known_bytes])
        self.ends = ends
        self.starts = np.concatenate([[0], ends[:-1] + 1]) if ends.size else ends

    def rest(self, i: int):
        """Newline positions of the lines from line ``i`` on, relative to its start."""
        return self.ends[i:] - self.offset(i)

    @property
    def n_lines(self) -> int:
        return self.ends.size

    def offset(self, i: int) -> int:
        """Byte offset of line ``i``; ``n_lines`` gives the end of the last whole line."""
        if i < self.n_lines:
            return int(self.starts[i])
        return int(self.ends[-1]) + 1 if self.n_lines else 0

    def line(self, i: int) -> bytes:
        return self.data[self.starts[i]:self.ends[i]].rstrip(b"\r")

    def number(self, i: int) -> int:
        return self.first_line + i


def _frame_header(path, buf: _Buffer, i: int, kind: str):
    """Check the nine header lines of the frame starting at buffer line ``i``;
    return (step, count, box, column names)."""
    count_item, columns_item = _KIND_ITEMS[kind]

    def expect(offset, what, ok):
        raw = buf.line(i + offset)
        if not ok(raw):
            raise DumpError(path, buf.number(i + offset),
                            f"expected {what}, found {_text(raw)!r}")
        return raw

    def integer(offset, what):
        raw = expect(offset, what, lambda r: r.strip().isdigit())
        return int(raw)

    expect(0, "'ITEM: TIMESTEP' (start of a frame)", lambda r: r == b"ITEM: TIMESTEP")
    step = integer(1, "the timestep (an integer)")
    expect(2, f"{count_item.decode()!r}", lambda r: r == count_item)
    count = integer(3, "the number of rows (an integer)")
    expect(4, "'ITEM: BOX BOUNDS ...'", lambda r: r.startswith(b"ITEM: BOX BOUNDS"))
    box = np.empty((3, 2))
    for axis in range(3):
        raw = buf.line(i + 5 + axis)
        try:
            values = [float(v) for v in raw.split()]
        except ValueError:
            values = []
        if len(values) not in (2, 3):
            raise DumpError(path, buf.number(i + 5 + axis),
                            f"expected the box bounds of axis {'xyz'[axis]} "
                            f"(two or three numbers), found {_text(raw)!r}")
        box[axis] = values[:2]
    raw = expect(8, f"'{columns_item.decode()} <column names>'",
                 lambda r: r.startswith(columns_item + b" "))
    names = tuple(raw[len(columns_item):].decode().split())
    return step, count, box, names


def _is_number(token: bytes) -> bool:
    try:
        value = float(token)
    except ValueError:
        return False
    return value == value  # a "nan" is no value: the fast parse rejects it too


def _diagnose(path, buf: _Buffer, line_indices, names, where=None) -> DumpError | None:
    """The error for the first of these buffer lines that is not ``len(names)``
    numbers (None if they all are); ``where(i)`` may say where line i belongs."""
    for i in line_indices:
        raw = buf.line(i)
        tokens = raw.split()
        if len(tokens) != len(names) or not all(map(_is_number, tokens)):
            context = where(i) if where else ""
            return DumpError(path, buf.number(i),
                             f"expected {len(names)} numbers ({' '.join(names)}){context}, "
                             f"found {_text(raw)!r}")
    return None


def _data_lines(frame_lines):
    """Buffer line indices of the data lines of frames [(first buffer line, rows)]."""
    return itertools.chain.from_iterable(range(i0 + HEADER_LINES, i0 + HEADER_LINES + n)
                                         for i0, n in frame_lines)


def _parse_rows(path, buf: _Buffer, frame_lines, names) -> list[np.ndarray]:
    """The data lines of ``frame_lines`` [(first buffer line, rows)] as one float64
    array per column, parsed in one read_csv call."""
    spans = [(i0 + HEADER_LINES, n) for i0, n in frame_lines if n]
    firsts = [i0 for i0, _ in frame_lines]

    def where(i):
        k = bisect.bisect_right(firsts, i) - 1
        i0, n = frame_lines[k]
        step = buf.line(i0 + 1).decode(errors="replace")
        return (f" on data line {i - i0 - HEADER_LINES + 1} of the {n} announced by the "
                f"frame of step {step} (line {buf.number(i0)})")

    return _parse_lines(path, buf, spans, names,
                        lambda: _data_lines(frame_lines), where)


def _parse_lines(path, buf: _Buffer, spans, names, line_indices,
                 where=None) -> list[np.ndarray]:
    """Parse the buffer's line runs ``spans`` [(first line, count)], each line
    ``len(names)`` numbers separated by single spaces, into one float64 array per
    column. ``line_indices()`` lists the same lines, and ``where(i)`` says where line
    i belongs, for the diagnosis of a failure."""
    n_rows = sum(n for _, n in spans)
    if n_rows == 0:
        return [np.empty(0) for _ in names]
    mv = memoryview(buf.data)
    body = b"".join(mv[buf.starts[i]:buf.ends[i + n - 1] + 1] for i, n in spans)
    # LAMMPS ends local-dump lines with a space: one more, empty, field.
    first = spans[0][0]
    trailing = buf.data[buf.ends[first] - 1:buf.ends[first]] == b" "
    n_fields = len(names) + trailing
    try:
        # Without a trailing field no value may be missing: na_filter=False skips the
        # NA-string matching of every field (~15% of the parse), and an empty or "nan"
        # field then fails the float64 conversion instead of becoming NaN. A block is
        # parsed in one piece (low_memory=False: no chunks to concatenate, ~4%) unless
        # it is a huge frame, where chunks bound the tokenizer's memory.
        frame = pd.read_csv(io.BytesIO(body), sep=" ", header=None, names=range(n_fields),
                            dtype=np.float64, engine="c", na_filter=trailing,
                            low_memory=len(body) > _ONE_PIECE)
        if len(frame) != n_rows:
            raise ValueError(f"{len(frame)} rows parsed, {n_rows} expected")
    except (ValueError, pd.errors.ParserError) as exc:
        raise (_diagnose(path, buf, line_indices(), names, where) or
               DumpError(path, buf.number(first), f"unreadable data: {exc}")) from None
    # One array per column (no copy into a 2D array). A short line leaves NaN in its
    # last columns, a long one a value in the trailing field.
    values = [frame[k].to_numpy() for k in range(len(names))]
    if any(np.isnan(v).any() for v in values) or (
            trailing and not np.isnan(frame[n_fields - 1].to_numpy()).all()):
        raise _diagnose(path, buf, line_indices(), names, where) or DumpError(
            path, buf.number(first), f"expected {len(names)} numbers on every data line")
    return values


def read_blocks(path, columns: Mapping[str, str], kind: str = "atom", *,
                block_bytes: int = DEFAULT_BLOCK_BYTES) -> Iterator[Frames]:
    """Stream the frames of one dump as ``Frames`` blocks of about ``block_bytes``.

    ``kind`` is "atom" (``dump custom``) or "local" (``dump local``). ``columns`` maps
    the common names wanted to the dump's column names; each must be in every frame's
    column header. Checks the format of every frame (see the module docstring), not
    the sequence of steps (``read_sequence`` does). A missing file raises
    FileNotFoundError.
    """
    if kind not in _KIND_ITEMS:
        raise ValueError(f"kind must be one of {sorted(_KIND_ITEMS)}, got {kind!r}")
    path = os.fspath(path)
    if kind == "local" and is_record_file(path):
        yield from _record_blocks(path, columns, block_bytes)
        return
    with open_dump(path) as fh:
        carry, known, first_line, size = b"", None, 1, block_bytes
        line_bytes = [0.0]
        while True:
            chunk = fh.read(size)
            eof = not chunk
            data = carry + chunk
            if eof and data and not data.endswith(b"\n"):
                raise DumpError(path, first_line + data.count(b"\n"),
                                "expected the line to end with a newline: the file is cut "
                                "in the middle of a line (truncated dump)")
            # A short read is the end of the file (buffered and gzip files read until
            # the size or the end): the last frame then needs no following header.
            fast = _quick_frames(path, data, first_line, kind, columns,
                                 len(chunk) < size and data.endswith(b"\n"), line_bytes)
            if fast is not None:  # at eof, the next round takes what is left
                frames, used_bytes, used_lines = fast
                yield frames
                carry, known, size = data[used_bytes:], None, block_bytes
                first_line += used_lines
                continue
            buf = _Buffer(data, first_line, known, 0 if known is None else len(carry))
            used, yielded = 0, False
            while True:  # one round per column layout met in the buffer
                frames, used_next = _complete_frames(path, buf, used, kind, columns)
                if frames is None:
                    break
                yield frames
                used, yielded = used_next, True
            if eof:
                if used < buf.n_lines:
                    raise _truncated(path, buf, used, kind)
                return
            # A frame larger than the buffer: read as much again (no quadratic rescans).
            size = block_bytes if yielded else max(block_bytes, len(data))
            carry, known = data[buf.offset(used):], buf.rest(used)
            first_line += used


def is_record_file(path) -> bool:
    """Whether ``path`` is a contact record file (else a text dump)."""
    with open_dump(path) as fh:
        return fh.read(len(RECORD_MAGIC)) == RECORD_MAGIC


def write_record_magic(fh) -> None:
    """Begin a contact record file on the binary file object ``fh``."""
    fh.write(RECORD_MAGIC)


def write_record_frame(fh, step: int, id1, id2, fn, ft) -> None:
    """Append one frame of contact records: the pairs' atom ids and the magnitudes of
    their normal and tangential forces, in the order given."""
    rows = np.empty(len(id1), RECORD_DTYPE)
    rows["id1"], rows["id2"], rows["fn"], rows["ft"] = id1, id2, fn, ft
    fh.write(np.array([(step, rows.size)], RECORD_HEADER).tobytes())
    fh.write(rows.tobytes())


def iter_record_frames(path) -> Iterator[tuple[int, np.ndarray]]:
    """(step, RECORD_DTYPE rows) of each frame of a contact record file, in file order.
    Raises DumpError naming the frame where the file is not one."""
    size = os.path.getsize(path)
    with open(path, "rb") as fh:
        if fh.read(len(RECORD_MAGIC)) != RECORD_MAGIC:
            raise DumpError(path, None, f"not a contact record file (it does not start "
                            f"with {RECORD_MAGIC!r})")
        number = 0
        while raw := fh.read(RECORD_HEADER.itemsize):
            number += 1
            if len(raw) < RECORD_HEADER.itemsize:
                raise DumpError(path, number, "the file ends inside the frame's header "
                                "(truncated record file)", "frame")
            step, count = (int(v) for v in np.frombuffer(raw, RECORD_HEADER)[0])
            want = count * RECORD_DTYPE.itemsize
            if count < 0 or fh.tell() + want > size:
                raise DumpError(path, number, f"the frame of step {step} announces {count} "
                                "records, more than the file holds after it (truncated "
                                "record file)", "frame")
            yield step, np.frombuffer(fh.read(want), RECORD_DTYPE)


def _record_blocks(path, columns: Mapping[str, str], block_bytes: int) -> Iterator[Frames]:
    """The frames of a contact record file as Frames of about ``block_bytes`` each;
    ``columns`` maps common names to RECORD_DTYPE fields."""
    missing = [c for c in columns.values() if c not in RECORD_DTYPE.names]
    if missing:
        raise DumpError(path, None, f"a contact record file has the columns "
                        f"{RECORD_DTYPE.names}, not {missing}")
    number = 0
    for batch in _batches_of_bytes(iter_record_frames(path), block_bytes):
        rows = np.concatenate([r for _, r in batch])
        yield Frames(path, np.array([s for s, _ in batch], np.int64),
                     np.array([r.size for _, r in batch], np.int64),
                     number + 1 + np.arange(len(batch)), np.full((len(batch), 3, 2), np.nan),
                     {name: rows[field].astype(np.float64) for name, field in columns.items()},
                     "frame")
        number += len(batch)


def _batches_of_bytes(frames, block_bytes: int):
    """Lists of whole (step, records) frames of about ``block_bytes`` records each."""
    batch, gathered = [], 0
    for frame in frames:
        batch.append(frame)
        gathered += frame[1].nbytes
        if gathered >= block_bytes:
            yield batch
            batch, gathered = [], 0
    if batch:
        yield batch


_NEXT_FRAME = b"\nITEM: TIMESTEP\n"


def _newlines(data: bytes, start: int, stop: int) -> int:
    if stop <= start:
        return 0
    return int(np.count_nonzero(np.frombuffer(data, np.uint8, stop - start, start) == 10))


def _quick_frames(path, data: bytes, first_line: int, kind: str,
                  columns: Mapping[str, str], at_end: bool, line_bytes: list):
    """The fast path of read_blocks: the whole frames at the start of ``data`` that
    are plainly sound, without indexing every newline (that index costs ~10% of the
    parse). A frame is taken when its header passes the checks, its columns are
    those of the first frame, and exactly the announced number of lines lies between
    its header and the next ``ITEM: TIMESTEP`` line (or the end of the file, when
    ``at_end`` says ``data`` reaches it and ends with a newline); the
    rows of all frames taken must then parse. Return (Frames, bytes used, lines
    used), or None when no frame is taken: at the first doubt the frames from there
    on are left to the line-indexed path, which accepts the same frames and words
    every error. ``line_bytes`` holds the mean length of a data line met so far
    (updated): the next header is first looked for where it says, a short search
    instead of one through the whole frame; what is found is checked all the same."""
    pos, lines, size, heads, spans, names = 0, 0, len(data), [], [], None
    while pos < size:
        end = pos
        for _ in range(HEADER_LINES):
            end = data.find(b"\n", end) + 1
            if not end:
                break
        if not end:
            break
        try:
            step, count, box, frame_names = _frame_header(
                path, _Buffer(data[pos:end], first_line + lines), 0, kind)
        except DumpError:
            break
        if names is None:
            if any(c not in frame_names for c in columns.values()):
                break
            names = frame_names
        elif frame_names != names:
            break
        nxt = -1
        if count and line_bytes[0]:  # look where the mean line length says, first
            guess = end + int(count * line_bytes[0])
            slack = 1024 + (guess - end) // 64
            nxt = data.find(_NEXT_FRAME, max(end - 1, guess - slack), guess + slack)
            if nxt >= 0 and _newlines(data, end, nxt + 1) != count:
                nxt = -1
        if nxt < 0:
            nxt = data.find(_NEXT_FRAME, end - 1)
        stop = nxt + 1 if nxt >= 0 else size if at_end else -1
        if stop < 0 or _newlines(data, end, stop) != count:
            break
        if count:
            line_bytes[0] = (stop - end) / count
        heads.append((first_line + lines, step, count, box))
        spans.append((end, stop))
        lines += HEADER_LINES + count
        pos = stop
    if not heads:
        return None
    n_rows = sum(h[2] for h in heads)
    if n_rows:
        first = next(a for a, b in spans if b > a)
        eol = data.find(b"\n", first)
        trailing = data[eol - 1:eol] == b" "
        n_fields = len(names) + trailing
        mv = memoryview(data)
        body = b"".join(mv[a:b] for a, b in spans if b > a)
        try:
            frame = pd.read_csv(io.BytesIO(body), sep=" ", header=None,
                                names=range(n_fields), dtype=np.float64, engine="c",
                                na_filter=trailing,
                                low_memory=len(body) > _ONE_PIECE)
        except (ValueError, pd.errors.ParserError):
            return None
        values = [frame[k].to_numpy() for k in range(len(names))]
        if len(frame) != n_rows or any(np.isnan(v).any() for v in values) or (
                trailing and not np.isnan(frame[n_fields - 1].to_numpy()).all()):
            return None
    else:
        values = [np.empty(0) for _ in names]
    index = {c: names.index(c) for c in columns.values()}
    return Frames(
        path=path,
        steps=np.array([h[1] for h in heads], dtype=np.int64),
        counts=np.array([h[2] for h in heads], dtype=np.int64),
        lines=np.array([h[0] for h in heads], dtype=np.int64),
        boxes=np.array([h[3] for h in heads]),
        columns={name: values[index[col]] for name, col in columns.items()},
    ), pos, lines


def _complete_frames(path, buf: _Buffer, start: int, kind: str,
                     columns: Mapping[str, str]):
    """Parse the whole frames from buffer line ``start`` on that share its first
    frame's column header. Return (Frames, next line) or (None, start) if there is
    no whole frame."""
    i, heads, names = start, [], None
    while i + HEADER_LINES <= buf.n_lines:
        try:
            step, count, box, frame_names = _frame_header(path, buf, i, kind)
        except DumpError as exc:
            if not heads or exc.line != buf.number(i):
                raise
            raise _miscounted(path, buf, heads[-1], exc) from None
        if names is None:
            names = frame_names
            missing = [c for c in columns.values() if c not in names]
            if missing:
                raise DumpError(path, buf.number(i + 8),
                                f"expected column(s) {', '.join(missing)} in the header, "
                                f"which lists: {' '.join(names)}")
        elif frame_names != names:
            break  # a new column layout: parsed on its own in the next round
        if i + HEADER_LINES + count > buf.n_lines:
            break
        heads.append((i, step, count, box))
        i += HEADER_LINES + count
    if not heads:
        return None, start
    frame_lines = [(h[0], h[2]) for h in heads]
    values = _parse_rows(path, buf, frame_lines, names)
    index = {c: names.index(c) for c in columns.values()}
    return Frames(
        path=path,
        steps=np.array([h[1] for h in heads], dtype=np.int64),
        counts=np.array([h[2] for h in heads], dtype=np.int64),
        lines=np.array([buf.number(h[0]) for h in heads], dtype=np.int64),
        boxes=np.array([h[3] for h in heads]),
        columns={name: values[index[col]] for name, col in columns.items()},
    ), i


def _miscounted(path, buf: _Buffer, head, exc: DumpError) -> DumpError:
    """The error for a frame whose successor's header is not where its row count
    says: the frame has fewer rows (a header line among them) or more."""
    i0, step, count, _ = head
    for i in range(i0 + HEADER_LINES, i0 + HEADER_LINES + count):
        if buf.line(i).startswith(b"ITEM:"):
            return DumpError(path, buf.number(i),
                             f"expected {count} data lines in the frame of step {step} "
                             f"(line {buf.number(i0)}), found {i - i0 - HEADER_LINES} "
                             f"before {_text(buf.line(i))!r}")
    return DumpError(path, exc.line, f"{exc.detail}: the frame of step {step} (line "
                     f"{buf.number(i0)}) has more than the {count} rows it announces, or "
                     "this line is garbage")


def _truncated(path, buf: _Buffer, i: int, kind: str) -> DumpError:
    """The error for a file that ends inside the frame starting at buffer line i."""
    left = buf.n_lines - i
    if left < HEADER_LINES:
        if buf.line(i) != b"ITEM: TIMESTEP":
            return DumpError(path, buf.number(i), "expected 'ITEM: TIMESTEP' (start of a "
                             f"frame), found {_text(buf.line(i))!r}")
        return DumpError(path, buf.number(buf.n_lines - 1),
                         f"expected a frame header of {HEADER_LINES} lines from line "
                         f"{buf.number(i)}, the file ends after {left} (truncated dump)")
    step, count, _, _ = _frame_header(path, buf, i, kind)
    return DumpError(path, buf.number(buf.n_lines - 1),
                     f"expected {count} data lines in the frame of step {step} (line "
                     f"{buf.number(i)}), the file ends after {left - HEADER_LINES} "
                     "(truncated dump)")


def read_frame(path, columns: Mapping[str, str], kind: str = "atom") -> Frames:
    """The one frame of a single-frame dump (e.g. the state at the start of the shear),
    per-atom rows in id order (ids 1..N each once, as in read_sequence).

    Raises DumpError unless the file holds exactly one frame."""
    blocks = list(read_blocks(path, columns, kind))
    n = sum(len(b) for b in blocks)
    if n != 1:
        line = int(blocks[-1].lines[-1]) if n else None
        raise DumpError(path, line, f"expected exactly one frame, found {n}")
    frame = blocks[0]
    if kind == "atom" and "id" in frame.columns:
        frame = _sorted_by_id(frame, int(frame.counts[0]))
    return frame


def read_sequence(paths: Sequence, columns: Mapping[str, str], kind: str,
                  steps: Sequence[int], *, rows: int | None = None,
                  block_bytes: int = DEFAULT_BLOCK_BYTES) -> Iterator[Frames]:
    """Stream the frames of consecutive dumps (one per chunk, in chunk order) and check
    that together they hold exactly one frame at each of ``steps``, in order.

    ``steps`` is the expected sequence (a ``range`` typically). A path that does not
    exist counts as a dump without frames: window outputs are only written by the
    chunks that overlap the window, and a file that should have had frames shows up
    as the steps it lacks. ``rows`` fixes the number of data rows of every frame (the
    atom count of per-atom dumps). Per-atom frames with an ``id`` column must hold
    ids 1..rows exactly once each and are returned sorted by id.
    """
    expected_total = len(steps)
    pos, last, silent = 0, None, []  # frames read, (path, last line, step) of the last
    for path in paths:
        if not os.path.exists(path):
            silent.append(f"{os.fspath(path)} (missing)")
            continue
        had_frames = False
        for frames in read_blocks(path, columns, kind, block_bytes=block_bytes):
            had_frames = True
            k = len(frames)
            want = np.asarray(steps[pos:pos + k], dtype=np.int64)
            same = frames.steps[:want.size] == want
            good = want.size if same.all() else int(np.argmin(same))
            if good < k:
                previous = int(frames.steps[good - 1]) if good else (last[2] if last else None)
                expected = steps[pos + good] if pos + good < expected_total else None
                raise frames.error(frames.step_line(good),
                                   _step_message(int(frames.steps[good]), expected, previous,
                                                 [] if good else silent))
            if rows is not None and not np.all(frames.counts == rows):
                bad = int(np.flatnonzero(frames.counts != rows)[0])
                raise DumpError(path, int(frames.lines[bad]) + 3,
                                f"expected {rows} rows in the frame of step "
                                f"{frames.steps[bad]}, the header announces "
                                f"{frames.counts[bad]}")
            if kind == "atom" and rows is not None and "id" in frames.columns:
                frames = _sorted_by_id(frames, rows)
            pos += k
            end_line = int(frames.lines[-1]) + (HEADER_LINES + int(frames.counts[-1]) - 1
                                                 if frames.unit == "line" else 0)
            last, silent = (path, end_line, int(frames.steps[-1]), frames.unit), []
            yield frames
        if not had_frames:
            silent.append(f"{os.fspath(path)} (no frames)")
    if pos < expected_total:
        where, line = (last[0], last[1]) if last else (paths[-1] if paths else "<no dumps>",
                                                       None)
        after = f"after step {last[2]}" if last else "without any frame"
        note = f"; no frames came from {', '.join(silent)}" if silent else ""
        message = (f"expected a frame at step {steps[pos]} next, the dumps end {after} "
                   f"({expected_total - pos} of {expected_total} frames missing){note}")
        raise DumpError(where, line, message, last[3] if last else "line")


def _step_message(found: int, expected: int | None, previous: int | None, silent) -> str:
    if expected is None:
        return (f"expected no more frames after step {previous}, found a frame at step "
                f"{found}")
    if previous is not None and found == previous:
        why = "a duplicated frame"
    elif previous is not None and found < previous:
        why = f"out of order, after step {previous}"
    elif found > expected:
        why = "frames missing in between"
    else:
        why = "not an expected step"
    note = f"; no frames came from {', '.join(silent)}" if silent else ""
    return f"expected a frame at step {expected}, found step {found} ({why}){note}"


def _sorted_by_id(frames: Frames, n: int) -> Frames:
    """Per-atom frames of ``n`` rows in atom-id order; each must hold ids 1..n once."""
    ids = frames.columns["id"].reshape(len(frames), n)
    expected = np.arange(1, n + 1)
    if np.array_equal(ids, np.broadcast_to(expected, ids.shape)):
        return frames
    order = np.argsort(ids, axis=1, kind="stable")
    sorted_ids = np.take_along_axis(ids, order, axis=1)
    wrong = np.flatnonzero((sorted_ids != expected).any(axis=1))
    if wrong.size:
        k = int(wrong[0])
        ids_k = ids[k]
        counts = np.bincount(np.clip(ids_k, 0, n + 1).astype(np.int64), minlength=n + 2)
        dup = np.flatnonzero(counts[1:n + 1] > 1)
        missing = np.flatnonzero(counts[1:n + 1] == 0)
        if dup.size:
            row = int(np.flatnonzero(ids_k == dup[0] + 1)[1])
            what = f"atom id {dup[0] + 1} a second time"
        else:
            row = int(np.flatnonzero((ids_k < 1) | (ids_k > n) | (ids_k != np.round(ids_k)))[0])
            what = f"id {ids_k[row]:g}"
        raise DumpError(frames.path, int(frames.lines[k]) + HEADER_LINES + row,
                        f"expected each atom id 1..{n} once in the frame of step "
                        f"{frames.steps[k]}, found {what}"
                        + (f" (id {missing[0] + 1} is missing)" if missing.size else ""))
    flat = (order + (np.arange(len(frames)) * n)[:, None]).ravel()
    return Frames(frames.path, frames.steps, frames.counts, frames.lines, frames.boxes,
                  {k: v[flat] for k, v in frames.columns.items()})


def read_ave_time(path, columns: Mapping[str, str]):
    """The rows of a ``fix ave/time`` output file (scalar mode): the timesteps, the
    requested columns as ``{common name: values}`` and the 1-based line of each row.

    The column names come from the comment line ``# TimeStep name ...``; every other
    line must be as many numbers. The engine writes one such file per chunk, a few
    rows per cycle, so a file is parsed whole.
    """
    path = os.fspath(path)
    with open_dump(path) as fh:
        data = fh.read()
    if data and not data.endswith(b"\n"):
        raise DumpError(path, data.count(b"\n") + 1, "expected the line to end with a "
                        "newline: the file is cut in the middle of a line (truncated)")
    buf = _Buffer(data, 1)
    comment = np.frombuffer(data, np.uint8)[buf.starts] == ord("#") if buf.n_lines else \
        np.zeros(0, bool)
    names, header = None, None
    for i in np.flatnonzero(comment):
        tokens = buf.line(int(i))[1:].decode(errors="replace").split()
        if tokens and tokens[0] == "TimeStep":
            names, header = tuple(tokens), int(i)
    if names is None:
        raise DumpError(path, 1, "expected a comment line '# TimeStep <column names>'")
    missing = [c for c in columns.values() if c not in names]
    if missing:
        raise DumpError(path, buf.number(header), f"expected column(s) {', '.join(missing)}"
                        f" in the header, which lists: {' '.join(names)}")
    rows = np.flatnonzero(~comment)
    if rows.size and rows[0] < header:
        raise DumpError(path, buf.number(int(rows[0])), "expected the '# TimeStep ...' "
                        f"header before the first row, found {_text(buf.line(rows[0]))!r}")
    # Runs of consecutive data lines, parsed in one call.
    breaks = np.flatnonzero(np.diff(rows) != 1) + 1
    spans = [(int(r[0]), r.size) for r in np.split(rows, breaks) if r.size]
    values = _parse_lines(path, buf, spans, names, lambda: (int(i) for i in rows))
    steps = values[0]
    if not np.array_equal(steps, np.round(steps)):
        r = int(np.flatnonzero(steps != np.round(steps))[0])
        raise DumpError(path, buf.number(int(rows[r])),
                        f"expected an integer timestep, found {steps[r]!r}")
    return (steps.astype(np.int64), {k: values[names.index(c)] for k, c in columns.items()},
            rows + 1)
