"""Radical Voronoi neighbours: the ordinary tessellation for equal radii, a
hand-checked neighbour change for unequal ones, and the set hashes."""

import multiprocessing

import numpy as np
import pytest
from scipy.spatial import Delaunay, Voronoi

from analysis.dynamics import voronoi as vor


def _pairs(pairs):
    return {tuple(p) for p in np.asarray(pairs).tolist()}


@pytest.fixture
def points():
    return np.random.default_rng(4).uniform(0, 20, size=(300, 2))


def test_equal_radii_give_the_ordinary_tessellation(points):
    got = _pairs(vor.radical_neighbour_pairs(points, np.full(len(points), 0.5)))
    ridges = _pairs(np.sort(Voronoi(points).ridge_points, axis=1))
    tri = Delaunay(points).simplices
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [0, 2]]])
    delaunay = _pairs(np.sort(edges, axis=1))
    assert got == ridges == delaunay


def test_uniform_shift_of_squared_radii_changes_nothing(points):
    # The power distance |p - x|^2 - r^2 shifts by the same constant for every disk when
    # r^2 -> r^2 + c, so the cells, and the neighbours, do not change.
    radii = np.random.default_rng(5).uniform(0.3, 0.8, len(points))
    base = _pairs(vor.radical_neighbour_pairs(points, radii))
    shifted = _pairs(vor.radical_neighbour_pairs(points, np.sqrt(radii ** 2 + 0.7)))
    assert base == shifted
    assert base != _pairs(vor.radical_neighbour_pairs(points, np.full(len(points), 0.5)))


# A, B on the x axis 2 apart, C and D above and below their midpoint.
#   A = (0, 0), B = (2, 0), C = (1, 0.8), D = (1, -0.8); radii a for A, B and c for C, D.
# Lifted points z = x^2 + y^2 - r^2: A' = (0, 0, -a^2), B' = (2, 0, 4 - a^2),
# C' = (1, 0.8, 1.64 - c^2), D' = (1, -0.8, 1.64 - c^2). The plane z = 2x + b y - a^2
# through A', B', C' has b = (a^2 - c^2 - 0.36) / 0.8 and at D predicts
# 2.36 - 2 a^2 + c^2. A-B is an edge of the lower hull (A, B neighbours, C, D not)
# exactly when D' lies above that plane: 1.64 - c^2 > 2.36 - 2 a^2 + c^2, i.e.
# a^2 - c^2 > 0.36. Equal radii: 0 < 0.36, so C-D is the edge (|CD| = 1.6 < |AB| = 2,
# the Delaunay answer). a = 0.7, c = 0.1: 0.48 > 0.36, the big disks become neighbours.
QUAD = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.8], [1.0, -0.8]])


def test_hand_checked_unequal_radii_change_a_neighbour():
    equal = vor.neighbour_sets(vor.radical_neighbour_pairs(QUAD, np.full(4, 0.5)), 4)
    assert equal == [{2, 3}, {2, 3}, {0, 1, 3}, {0, 1, 2}]
    big_ab = np.array([0.7, 0.7, 0.1, 0.1])
    unequal = vor.neighbour_sets(vor.radical_neighbour_pairs(QUAD, big_ab), 4)
    assert unequal == [{1, 2, 3}, {0, 2, 3}, {0, 1}, {0, 1}]
    # just below the threshold (0.6^2 - 0.3^2 = 0.27 < 0.36) C, D stay neighbours
    near = vor.neighbour_sets(vor.radical_neighbour_pairs(QUAD, np.array([0.6, 0.6, 0.3, 0.3])), 4)
    assert near == equal


def test_set_hash_equal_iff_same_set():
    keys = vor.set_hash_keys(6)
    assert keys.dtype == np.uint64 and len(np.unique(keys)) == 6
    np.testing.assert_array_equal(keys, vor.set_hash_keys(6))     # fixed seed
    a = vor.neighbour_set_hash(np.array([[0, 1], [0, 2], [3, 4]]), keys)
    b = vor.neighbour_set_hash(np.array([[0, 2], [1, 0], [3, 5]]), keys)   # 0's set equal
    assert a[0] == b[0] and a[3] != b[3] and a[5] == 0 and b[5] != 0


def test_neighbour_set_hashes_per_frame():
    # frame 0: the equal-radius quad geometry; frame 1: C, D pulled apart (|CD| = 2.4 > 2),
    # so A-B becomes the Delaunay edge and all four sets change; frame 2 = frame 0.
    far = QUAD * [1.0, 1.5]
    h = vor.neighbour_set_hashes(np.stack([QUAD, far, QUAD]), np.full(4, 0.5), np.arange(4))
    assert h.shape == (3, 4)
    np.testing.assert_array_equal(h[0], h[2])
    assert np.all(h[0] != h[1])
    # selecting disks keeps their columns
    np.testing.assert_array_equal(
        vor.neighbour_set_hashes(np.stack([QUAD, far]), np.full(4, 0.5), np.array([2]))[:, 0],
        h[:2, 2])


@pytest.mark.parametrize("workers", [0, 1, 3])
def test_hashed_ahead_gives_each_block_its_hashes_in_order(workers):
    """Blocks of 1 to 4 frames of 60 random disks, fewer blocks than processes at the
    end: each comes back, in order and untouched, with its frames' hashes as one call
    gives them, whether the processes tessellate them or the caller does."""
    rng = np.random.default_rng(7)
    radii = rng.uniform(0.3, 0.6, 60)
    select = np.arange(0, 60, 3)
    blocks = [(k, rng.uniform(0, 10, (size, 60, 2))) for k, size in enumerate([1, 4, 2, 3, 1])]
    got = list(vor.hashed_ahead(iter(blocks), lambda block: block[1], radii, select, workers))
    assert [block for block, _ in got] == blocks
    for (_, xy), (_, hashes) in zip(blocks, got):
        np.testing.assert_array_equal(hashes, vor.neighbour_set_hashes(xy, radii, select))


def test_hashed_ahead_stops_with_its_caller():
    """A caller that stops early (an error in the store) leaves no block unread that
    it did not ask for and no process behind."""
    rng = np.random.default_rng(8)
    blocks = (rng.uniform(0, 10, (2, 30, 2)) for _ in range(50))
    ahead = vor.hashed_ahead(blocks, lambda xy: xy, np.full(30, 0.4), np.arange(30), 2)
    first, _ = next(ahead)
    ahead.close()
    assert first.shape == (2, 30, 2)
    assert len(list(blocks)) == 50 - 3      # the one given and the two tessellating
    assert not multiprocessing.active_children()


# Fewer than four disks, or all on one line: qhull cannot build the lifted hull,
# and the neighbours follow from the 1D power diagram (slabs across the line).
@pytest.mark.parametrize("centres, radii, expected", [
    ([[0.0, 0.0]], [0.5], []),
    ([[0.0, 0.0], [3.0, 1.0]], [0.5, 0.2], [(0, 1)]),
    ([[0.0, 0.0], [1.0, 0.0], [0.5, 0.9]], [0.5, 0.5, 0.5], [(0, 1), (0, 2), (1, 2)]),
    # a chain given out of order: neighbours are the consecutive disks along it
    ([[3.0, 3.0], [2.0, 2.0], [0.0, 0.0], [1.0, 1.0]], [0.5] * 4, [(0, 1), (1, 3), (2, 3)]),
    # a big disk between two small ones owns its slab ...
    ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], [0.1, 1.5, 0.1], [(0, 1), (1, 2)]),
    # ... a tiny one between two big ones owns none (its lifted point lies above the
    # chord: power -0.01 at t = 0 against -1.25 at t = +-1), so they are neighbours
    ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], [1.5, 0.1, 1.5], [(0, 2)]),
])
def test_degenerate_generator_sets(centres, radii, expected):
    pairs = vor.radical_neighbour_pairs(np.array(centres), np.array(radii))
    assert [tuple(p) for p in pairs.tolist()] == expected


def test_a_rattler_in_its_cage_keeps_its_neighbour_set():
    # a small disk rattling inside a ring of eight big ones: its cell changes shape
    # but not its neighbours, so its Voronoi persistence never decays
    ring = 2.0 * np.c_[np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)]
    radii = np.r_[np.full(8, 0.9), 0.3]
    frames = np.stack([np.vstack([ring, [[dx, dy]]]) for dx, dy in
                       [(0.0, 0.0), (0.4, 0.1), (-0.3, -0.35), (0.1, 0.5)]])
    hashes = vor.neighbour_set_hashes(frames, radii, np.array([8]))
    assert (hashes == hashes[0]).all()
    pairs = vor.radical_neighbour_pairs(frames[1], radii)
    assert vor.neighbour_sets(pairs, 9)[8] == set(range(8))
