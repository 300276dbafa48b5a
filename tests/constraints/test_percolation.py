"""Percolation of the C-bar^ij network: classes, largest cluster, x-extent and the
box-counting dimension on shapes of known dimension."""

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from analysis.constraints.percolation import (box_counting_dimension, class_mask, largest_cluster,
                                  percolation_statistics)


def sierpinski(generations):
    """Sierpinski gasket as Pascal's triangle mod 2: points (a, b), a & b == 0,
    at unit spacing inside a right triangle of side 2^generations."""
    a, b = np.meshgrid(np.arange(2 ** generations), np.arange(2 ** generations))
    keep = (a & b) == 0
    return np.c_[a[keep], b[keep]].astype(float)


def rotate(points, angle=0.3, shift=0.37):
    c, s = np.cos(angle), np.sin(angle)
    return points @ np.array([[c, -s], [s, c]]).T + shift


CHAIN = np.c_[np.arange(1000.0), np.zeros(1000)]
LATTICE = np.array(np.meshgrid(np.arange(64.0), np.arange(64.0))).reshape(2, -1).T
GASKET = sierpinski(8)  # 6561 points, side 256


def equilateral(points):
    return np.c_[points[:, 0] + points[:, 1] / 2, points[:, 1] * np.sqrt(3) / 2]


@pytest.mark.parametrize("points, dimension", [
    (CHAIN, 1.0), (LATTICE, 2.0), (GASKET, np.log(3) / np.log(2)),
])
def test_box_counting_on_shapes_of_known_dimension(points, dimension):
    assert box_counting_dimension(points, spacing=1.0) == pytest.approx(dimension, abs=0.05)


@pytest.mark.parametrize("points, dimension", [
    (rotate(CHAIN), 1.0), (rotate(GASKET), np.log(3) / np.log(2)),
    (equilateral(GASKET), np.log(3) / np.log(2)),
    (rotate(equilateral(GASKET)), np.log(3) / np.log(2)),
])
def test_box_counting_does_not_need_aligned_shapes(points, dimension):
    assert box_counting_dimension(points, spacing=1.0) == pytest.approx(dimension, abs=0.05)


def test_box_counting_perimeter_bias_of_a_rotated_filled_square_is_as_documented():
    d = box_counting_dimension(rotate(np.array(np.meshgrid(np.arange(128.0), np.arange(128.0)))
                                      .reshape(2, -1).T), spacing=1.0)
    assert 1.8 < d < 1.9


def test_box_counting_too_small_is_nan():
    assert np.isnan(box_counting_dimension(CHAIN[:6], spacing=1.0))


def test_classes_bounds():
    cbar = np.array([0.01, 1.0, 1.01, 1.99, 1.995, 2.0])
    assert_array_equal(class_mask(cbar, "le1"), [1, 1, 0, 0, 0, 0])
    assert_array_equal(class_mask(cbar, "mid"), [0, 0, 1, 1, 0, 0])
    assert_array_equal(class_mask(cbar, "gt199"), [0, 0, 0, 0, 1, 1])
    # 199/100 as the reduction computes it is the float 1.99: in "mid"
    assert class_mask(np.array([199 / 100]), "mid")[0]


def test_largest_cluster_counts_contacts_not_particles():
    # a star of 3 contacts around 0 (4 particles) and a path of 4 contacts (5 particles)
    i = np.array([0, 0, 0, 10, 11, 12, 13])
    j = np.array([1, 2, 3, 11, 12, 13, 14])
    assert_array_equal(largest_cluster(i, j, 20), [0, 0, 0, 1, 1, 1, 1])
    assert largest_cluster(np.zeros(0, int), np.zeros(0, int), 5).size == 0


def test_hand_drawn_network():
    # 12 particles on a 4 x 3 grid of spacing 1 (x = 0..3, y = 0..2), atom = 4 y + x.
    # le1 contacts: the bottom row 0-1-2-3 and the isolated pair 8-9;
    # gt199: a vertical path 1-5-9 and a pair 6-7; mid: none.
    xy = np.array([[x, y] for y in range(3) for x in range(4)], dtype=float)
    i = np.array([0, 1, 2, 8, 1, 5, 6])
    j = np.array([1, 2, 3, 9, 5, 9, 7])
    cbar = np.array([0.5, 1.0, 0.25, 0.75, 2.0, 1.995, 2.0])
    stats = percolation_statistics(i, j, cbar, xy, width=3.0)
    got = {cls: (s["n_contacts"], s["fraction"], s["xextent"]) for cls, s in stats.items()}
    assert got == {"le1": (3, 3 / 7, 1.0),  # the bottom row, x-span 3 of 3
                   "mid": (0, 0.0, 0.0),
                   "gt199": (2, 2 / 7, 0.0)}  # the vertical path 1-5-9: no x-span
    # too small for three box sizes (or empty)
    assert all(np.isnan(s["dimension"]) for s in stats.values())


def test_spanning_chain_network():
    # 200 particles along x in contact, all locked: one cluster spanning the width,
    # dimension 1
    xy = np.c_[np.arange(200.0), np.zeros(200)]
    i = np.arange(199)
    stats = percolation_statistics(i, i + 1, np.full(199, 2.0), xy, width=199.0)
    assert stats["gt199"]["fraction"] == 1.0
    assert stats["gt199"]["xextent"] == 1.0
    assert stats["gt199"]["dimension"] == pytest.approx(1.0, abs=0.05)
