"""analysis.common.dumps: the streaming LAMMPS-format dump reader and its integrity checks,
on small dumps written out below in the engine's exact text format (header lines as
LAMMPS 29 Sep 2021 writes them; local-dump lines end with a space)."""

import numpy as np
import pytest

from analysis.common.dumps import (DumpError, read_ave_time, read_blocks, read_frame,
                            read_sequence)

BOX = ("ITEM: BOX BOUNDS ff ff pp\n"
       "-7.8907050448999998e+00 2.8675314735800001e+01\n"
       "-2.7999999999999998e+00 4.1872216016000003e+01\n"
       "-5.0000000000000000e-01 5.0000000000000000e-01\n")
ATOM_COLUMNS = {"id": "id", "x": "xu", "y": "yu", "ncontacts": "c_ncontact"}
PAIR_COLUMNS = {"id1": "c_pair_ids[1]", "id2": "c_pair_ids[2]", "fn": "c_pair_forces[1]"}


def atom_frame(step, rows):
    """A ``dump custom ... id xu yu c_ncontact`` frame; rows are (id, x, y, n)."""
    lines = "".join(f"{i} {x:.12g} {y:.12g} {n}\n" for i, x, y, n in rows)
    return (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(rows)}\n{BOX}"
            f"ITEM: ATOMS id xu yu c_ncontact\n{lines}")


def local_frame(step, rows):
    """A ``dump local`` frame of pair ids and forces; note the trailing spaces."""
    lines = "".join(f"{a} {b} {f:.12g} \n" for a, b, f in rows)
    return (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{len(rows)}\n{BOX}"
            f"ITEM: ENTRIES c_pair_ids[1] c_pair_ids[2] c_pair_forces[1] \n{lines}")


def atoms(n, seed):
    """Rows (id, x, y, ncontacts), positions already at the dump's 12 digits."""
    rng = np.random.default_rng(seed)
    return [(i + 1, float(f"{x:.12g}"), float(f"{y:.12g}"), int(c)) for i, (x, y, c) in
            enumerate(zip(rng.uniform(-5, 30, n), rng.uniform(0, 40, n),
                          rng.integers(0, 6, n)))]


@pytest.fixture
def write(tmp_path):
    def write(name, text):
        path = tmp_path / name
        path.write_text(text)
        return path
    return write


def test_atom_frames_values_box_and_lines(write):
    rows = atoms(4, 0)
    path = write("a.dump", atom_frame(100, rows) + atom_frame(200, rows[::-1]))
    (frames,) = read_blocks(path, ATOM_COLUMNS, "atom")
    assert frames.steps.tolist() == [100, 200]
    assert frames.counts.tolist() == [4, 4]
    assert frames.lines.tolist() == [1, 14]
    np.testing.assert_array_equal(frames.boxes[0], [[-7.8907050448999998, 28.675314735800001],
                                                    [-2.7999999999999998, 41.872216016000003],
                                                    [-0.5, 0.5]])
    assert [f"{v:.12g}" for v in frames.columns["x"][:4]] == [f"{r[1]:.12g}" for r in rows]
    assert frames.line_of(5) == 14 + 9 + 1
    np.testing.assert_array_equal(frames.frame(1)["x"], frames.columns["x"][4:])


def test_local_frames_with_trailing_spaces_and_empty_frames(write):
    pairs = [(3, 1, -12.5), (2, 4, 1e5)]
    path = write("c.dump", local_frame(0, pairs) + local_frame(10, []) + local_frame(20, pairs))
    (frames,) = read_blocks(path, PAIR_COLUMNS, "local")
    assert frames.counts.tolist() == [2, 0, 2]
    np.testing.assert_array_equal(frames.columns["id1"], [3, 2, 3, 2])
    np.testing.assert_array_equal(frames.columns["fn"], [-12.5, 1e5, -12.5, 1e5])
    assert frames.offsets.tolist() == [0, 2, 2, 4]


def test_small_blocks_give_the_same_frames(write):
    """Frames cut by block boundaries, and frames larger than a block, parse alike."""
    text = "".join(atom_frame(10 * k, atoms(50, k)) for k in range(7))
    path = write("a.dump", text)
    whole = list(read_blocks(path, ATOM_COLUMNS, "atom"))
    small = list(read_blocks(path, ATOM_COLUMNS, "atom", block_bytes=700))
    assert len(whole) == 1 and len(small) > 3
    assert np.concatenate([f.steps for f in small]).tolist() == whole[0].steps.tolist()
    assert np.concatenate([f.lines for f in small]).tolist() == whole[0].lines.tolist()
    for name in ATOM_COLUMNS:
        np.testing.assert_array_equal(np.concatenate([f.columns[name] for f in small]),
                                      whole[0].columns[name])


@pytest.mark.parametrize("block_bytes", [64, 700, 1 << 20])
def test_quick_path_gives_what_the_line_indexed_path_gives(write, monkeypatch, block_bytes):
    """read_blocks' fast path (frames delimited by the next header) and its
    line-indexed fallback read the same frames, rows and line numbers."""
    import analysis.common.dumps as dumps
    atom_text = "".join(atom_frame(10 * k, atoms(30 * (k % 3), k)) for k in range(6))
    pairs = [(3, 1, -12.5), (2, 4, 1e5)]
    local_text = "".join(local_frame(10 * k, pairs * (k % 2)) for k in range(6))
    for name, text, columns, kind in [("a.dump", atom_text, ATOM_COLUMNS, "atom"),
                                      ("c.dump", local_text, PAIR_COLUMNS, "local")]:
        path = write(name, text)
        quick = list(read_blocks(path, columns, kind, block_bytes=block_bytes))
        with monkeypatch.context() as m:
            m.setattr(dumps, "_quick_frames", lambda *args: None)
            slow = list(read_blocks(path, columns, kind, block_bytes=block_bytes))
        for field in ("steps", "counts", "lines"):
            assert (np.concatenate([getattr(f, field) for f in quick]).tolist() ==
                    np.concatenate([getattr(f, field) for f in slow]).tolist())
        np.testing.assert_array_equal(np.concatenate([f.boxes for f in quick]),
                                      np.concatenate([f.boxes for f in slow]))
        for col in columns:
            np.testing.assert_array_equal(np.concatenate([f.columns[col] for f in quick]),
                                          np.concatenate([f.columns[col] for f in slow]))


def test_column_layout_may_change_between_frames(write):
    extra = atom_frame(20, atoms(3, 1)).replace("c_ncontact\n", "c_ncontact v_extra\n")
    extra = "\n".join(line + (" 7" if line[:1].isdigit() and i > 8 else "")
                      for i, line in enumerate(extra.split("\n")[:-1])) + "\n"
    path = write("a.dump", atom_frame(10, atoms(3, 0)) + extra)
    blocks = list(read_blocks(path, ATOM_COLUMNS, "atom"))
    assert [b.steps.tolist() for b in blocks] == [[10], [20]]


def test_read_frame_needs_exactly_one_frame_and_sorts_ids(write):
    rows = atoms(5, 2)
    frame = read_frame(write("one.dump", atom_frame(8750, rows[::-1])), ATOM_COLUMNS)
    np.testing.assert_array_equal(frame.columns["id"], [1, 2, 3, 4, 5])
    np.testing.assert_array_equal(frame.columns["y"], [r[2] for r in rows])
    with pytest.raises(DumpError, match=r"two\.dump, line 15: expected exactly one frame, "
                                        r"found 2"):
        read_frame(write("two.dump", atom_frame(1, rows) * 2), ATOM_COLUMNS)


def test_sequence_sorts_by_id_and_checks_ids(write):
    rows = atoms(6, 3)
    order = [2, 0, 5, 1, 4, 3]
    path = write("a.dump", atom_frame(5, [rows[k] for k in order]))
    (frames,) = read_sequence([path], ATOM_COLUMNS, "atom", range(5, 6), rows=6)
    np.testing.assert_array_equal(frames.columns["id"], np.arange(1, 7))
    np.testing.assert_array_equal(frames.columns["x"], [r[1] for r in rows])
    doubled = [rows[0], rows[1], rows[1], rows[3], rows[4], rows[5]]
    path = write("b.dump", atom_frame(5, doubled))
    with pytest.raises(DumpError, match=r"b\.dump, line 12: expected each atom id 1\.\.6 "
                                        r"once .*found atom id 2 a second time \(id 3 is "
                                        r"missing\)"):
        list(read_sequence([path], ATOM_COLUMNS, "atom", range(5, 6), rows=6))


@pytest.mark.parametrize("steps, message", [
    ([10, 20, 20, 30], r"line 24: expected a frame at step 30, found step 20 \(a duplicated"),
    ([10, 30, 20], r"line 13: expected a frame at step 20, found step 30 \(frames missing"),
    ([20, 10, 30], r"line 2: expected a frame at step 10, found step 20 \(frames missing"),
    ([10, 20, 10], r"line 24: expected a frame at step 30, found step 10 \(out of order, "
                   r"after step 20\)"),
    ([10, 20, 30, 40], r"line 35: expected no more frames after step 30, found a frame at "
                       r"step 40"),
    ([10, 20], r"line 22: expected a frame at step 30 next, the dumps end after step 20 "
               r"\(1 of 3 frames missing\)"),
])
def test_sequence_step_errors(write, steps, message):
    path = write("s.dump", "".join(atom_frame(s, atoms(2, s)) for s in steps))
    with pytest.raises(DumpError, match=r"s\.dump, " + message):
        list(read_sequence([path], ATOM_COLUMNS, "atom", range(10, 31, 10), rows=2))


def test_sequence_spans_files_and_names_missing_ones(write, tmp_path):
    first = write("c0.dump", atom_frame(10, atoms(2, 0)))
    empty = write("c1.dump", "")
    last = write("c3.dump", atom_frame(20, atoms(2, 1)))
    steps = [f.steps.tolist() for f in read_sequence(
        [first, empty, tmp_path / "c2.dump", last], ATOM_COLUMNS, "atom", range(10, 21, 10),
        rows=2)]
    assert steps == [[10], [20]]
    with pytest.raises(DumpError, match=r"c3\.dump, line 2: expected a frame at step 20, "
                                        r"found step 30 .*no frames came from .*c1\.dump "
                                        r"\(no frames\), .*c2\.dump \(missing\)"):
        list(read_sequence([first, empty, tmp_path / "c2.dump",
                            write("c3.dump", atom_frame(30, atoms(2, 1)))],
                           ATOM_COLUMNS, "atom", range(10, 31, 10), rows=2))


def test_sequence_checks_the_row_count(write):
    path = write("a.dump", atom_frame(10, atoms(3, 0)))
    with pytest.raises(DumpError, match=r"a\.dump, line 4: expected 4 rows in the frame of "
                                        r"step 10, the header announces 3"):
        list(read_sequence([path], ATOM_COLUMNS, "atom", range(10, 11), rows=4))


def corrupt(text, line, replacement):
    """``text`` with its (1-based) line replaced (None: removed)."""
    lines = text.split("\n")
    if replacement is None:
        del lines[line - 1]
    else:
        lines[line - 1] = replacement
    return "\n".join(lines)


GOOD = atom_frame(10, atoms(5, 0)) + atom_frame(20, atoms(5, 1))


@pytest.mark.parametrize("text, message", [
    (GOOD[:-30], r"line 28: expected the line to end with a newline: the file is cut in "
                 r"the middle of a line"),
    ("\n".join(GOOD.split("\n")[:17]) + "\n",
     r"line 17: expected a frame header of 9 lines from line 15, the file ends after 3"),
    ("\n".join(GOOD.split("\n")[:25]) + "\n",
     r"line 25: expected 5 data lines in the frame of step 20 \(line 15\), the file ends "
     r"after 2"),
    (corrupt(GOOD, 11, "3 1.0 2.0 garbage"), r"line 11: expected 4 numbers \(id xu yu "
     r"c_ncontact\) on data line 2 of the 5 announced by the frame of step 10 \(line 1\), "
     r"found '3 1.0 2.0 garbage'"),
    (corrupt(GOOD, 12, "4 1.0 2.0"), r"line 12: expected 4 numbers .* found '4 1.0 2.0'"),
    (corrupt(GOOD, 12, "4 1.0 2.0 3 9"), r"line 12: expected 4 numbers .* found "
                                         r"'4 1.0 2.0 3 9'"),
    (corrupt(GOOD, 12, ""), r"line 12: expected 4 numbers .* found ''"),
    (corrupt(GOOD, 12, None), r"line 14: expected 5 data lines in the frame of step 10 "
                              r"\(line 1\), found 4 before 'ITEM: TIMESTEP'"),
    (corrupt(GOOD, 4, "4"), r"line 14: expected 'ITEM: TIMESTEP' \(start of a frame\), "
                            r"found '5 .*the frame of step 10 \(line 1\) has more than the 4 "
                            r"rows it announces"),
    (corrupt(GOOD, 15, "ITEM: TIMESTEPS"), r"line 15: expected 'ITEM: TIMESTEP'"),
    (corrupt(GOOD, 16, "2O"), r"line 16: expected the timestep \(an integer\), found '2O'"),
    (corrupt(GOOD, 17, "ITEM: NUMBER OF ENTRIES"), r"line 17: expected 'ITEM: NUMBER OF "
                                                   r"ATOMS'"),
    (corrupt(GOOD, 20, "-2.8"), r"line 20: expected the box bounds of axis x"),
    (corrupt(GOOD, 23, "ITEM: ATOMS id xu yu"), r"line 23: expected column\(s\) c_ncontact "
                                                r"in the header, which lists: id xu yu"),
])
def test_corrupt_dumps_name_file_line_and_expectation(write, text, message):
    path = write("bad.dump", text)
    with pytest.raises(DumpError, match=r"bad\.dump, " + message):
        list(read_blocks(path, ATOM_COLUMNS, "atom"))


def test_ave_time_rows_and_errors(write):
    text = ("# Time-averaged data for fix wall_log\n# TimeStep v_wall_pressure v_y_top\n"
            "125 98150.6 19.8023\n250 98312.3 19.8179\n375 98192.9 19.854\n")
    steps, values, lines = read_ave_time(write("w.dat", text), {"p": "v_wall_pressure"})
    assert steps.tolist() == [125, 250, 375]
    assert values["p"].tolist() == [98150.6, 98312.3, 98192.9]
    assert lines.tolist() == [3, 4, 5]
    with pytest.raises(DumpError, match=r"w2\.dat, line 4: expected 3 numbers \(TimeStep "
                                        r"v_wall_pressure v_y_top\), found '250 98312.3'"):
        read_ave_time(write("w2.dat", corrupt(text, 4, "250 98312.3")), {"p": "v_wall_pressure"})
    with pytest.raises(DumpError, match=r"w3\.dat, line 2: expected column\(s\) v_p"):
        read_ave_time(write("w3.dat", text), {"p": "v_p"})
