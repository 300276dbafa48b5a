"""Contact record files: what the LAMMPS force-time sampler writes per MPI rank, the
adapter's join of the ranks' files, and the store's reader of the joined file, on
hand-made records."""

import numpy as np
import pytest

from analysis.common.dumps import (RECORD_COLUMNS, RECORD_DTYPE, RECORD_HEADER, RECORD_MAGIC, DumpError,
                            iter_record_frames, read_sequence)
from analysis.simulate.engines import EngineError
from analysis.simulate.engines.shared import merge_rank_records, rank_record_path


def frame(step, pairs):
    """One frame's bytes, as the sampler writes it: header, then the records."""
    rows = np.array([(a, b, fn, ft) for a, b, fn, ft in pairs], RECORD_DTYPE)
    return np.array([(step, rows.size)], RECORD_HEADER).tobytes() + rows.tobytes()


def write_ranks(path, per_rank):
    """Rank files of ``path``: per_rank[r] = [(step, pairs), ...]."""
    for rank, frames in enumerate(per_rank):
        rank_record_path(path, rank).write_bytes(
            RECORD_MAGIC + b"".join(frame(s, p) for s, p in frames))


STEP_A = [(3, 1, 100.0, 5.0), (2, 7, 50.0, 0.25)]
STEP_B = [(1, 2, 80.0, 8.0)]


def test_ranks_join_into_sorted_frames(tmp_path):
    path = tmp_path / "chunk0000.samples"
    write_ranks(path, [[(50, STEP_A[:1]), (100, STEP_B)], [(50, STEP_A[1:]), (100, [])]])
    merge_rank_records(path, 2)
    frames = list(iter_record_frames(path))
    assert [s for s, _ in frames] == [50, 100]
    # id1 < id2 and sorted by (id1, id2), whichever rank sampled the pair
    assert frames[0][1].tolist() == [(1, 3, 100.0, 5.0), (2, 7, 50.0, 0.25)]
    assert frames[1][1].tolist() == [(1, 2, 80.0, 8.0)]
    assert not rank_record_path(path, 0).exists() and not rank_record_path(path, 1).exists()


def test_the_joined_file_does_not_depend_on_the_rank_count(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    write_ranks(one, [[(50, STEP_A), (100, STEP_B)]])
    write_ranks(two, [[(50, STEP_A[1:]), (100, [])], [(50, STEP_A[:1]), (100, STEP_B)]])
    merge_rank_records(one, 1)
    merge_rank_records(two, 2)
    assert one.read_bytes() == two.read_bytes()


def test_no_rank_file_gives_a_file_without_frames(tmp_path):
    path = tmp_path / "chunk0000.samples"  # a chunk outside the window samples nothing
    merge_rank_records(path, 2)
    assert path.read_bytes() == RECORD_MAGIC
    assert list(iter_record_frames(path)) == []


@pytest.mark.parametrize("per_rank, message", [
    ([[(50, STEP_A)], [(50, [(7, 2, 1.0, 0.0)])]], r"pair \(2, 7\) was sampled twice"),
    ([[(50, STEP_A)], [(60, STEP_B)]], r"frames of different steps \[50, 60\]"),
    ([[(50, STEP_A), (100, STEP_B)], [(50, [])]], r"different numbers of frames"),
])
def test_inconsistent_ranks_are_an_engine_error(tmp_path, per_rank, message):
    path = tmp_path / "chunk0000.samples"
    write_ranks(path, per_rank)
    with pytest.raises(EngineError, match=message):
        merge_rank_records(path, len(per_rank))
    assert not path.exists()


def test_a_missing_rank_file_is_an_engine_error(tmp_path):
    path = tmp_path / "chunk0000.samples"
    write_ranks(path, [[(50, STEP_A)]])
    with pytest.raises(EngineError, match=r"rank file\(s\) missing: .*\.rank1"):
        merge_rank_records(path, 2)


def test_the_store_reads_records_like_a_text_dump(tmp_path):
    path = tmp_path / "chunk0000.samples"
    write_ranks(path, [[(50, STEP_A), (100, STEP_B), (150, [])]])
    merge_rank_records(path, 1)
    (block,) = read_sequence([path], RECORD_COLUMNS, "local", range(50, 151, 50))
    assert block.steps.tolist() == [50, 100, 150] and block.counts.tolist() == [2, 1, 0]
    assert block.columns["id1"].tolist() == [1, 2, 1]
    assert block.columns["fn"].tolist() == [100.0, 50.0, 80.0]  # exact float64
    assert block.columns["ft"].tolist() == [5.0, 0.25, 8.0]


def test_a_missing_frame_names_the_record_file_and_frame(tmp_path):
    path = tmp_path / "chunk0000.samples"
    write_ranks(path, [[(50, STEP_A), (150, STEP_B)]])
    merge_rank_records(path, 1)
    with pytest.raises(DumpError, match=r"chunk0000.samples, frame 2: expected a frame at "
                                        r"step 100, found step 150"):
        list(read_sequence([path], RECORD_COLUMNS, "local", range(50, 151, 50)))


@pytest.mark.parametrize("cut, message", [
    (8, r"frame 2: the file ends inside the frame's header"),
    (RECORD_HEADER.itemsize + 8, r"frame 2: the frame of step 100 announces 1 records, "
                                 r"more than the file holds"),
])
def test_a_truncated_record_file_names_the_frame(tmp_path, cut, message):
    path = tmp_path / "chunk0000.samples"
    path.write_bytes(RECORD_MAGIC + frame(50, STEP_A) + frame(100, STEP_B)[:cut])
    with pytest.raises(DumpError, match=message):
        list(iter_record_frames(path))


def test_the_reader_streams_record_files_in_blocks_of_whole_frames(tmp_path):
    path = tmp_path / "chunk0000.samples"
    frames = [(50 * k, [(1, 2 + j, 10.0 * k, 1.0) for j in range(100)]) for k in range(1, 11)]
    write_ranks(path, [frames])
    merge_rank_records(path, 1)
    # 100 records of 24 bytes a frame: blocks of 5000 bytes hold three frames (7200 B)
    blocks = list(read_sequence([path], RECORD_COLUMNS, "local", range(50, 501, 50),
                                block_bytes=5000))
    assert [len(b) for b in blocks] == [3, 3, 3, 1]
    assert [b.lines.tolist() for b in blocks][-1] == [10]  # frames numbered across blocks
    assert np.concatenate([b.columns["fn"] for b in blocks]).tolist() == [
        10.0 * k for k in range(1, 11) for _ in range(100)]
