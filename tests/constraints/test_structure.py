"""Bulk packing fraction and rattler fraction on hand-placed configurations."""

import numpy as np
import pytest
from scipy.integrate import quad

from analysis.common.packing import bulk_packing_fraction, bulk_region, disk_rectangle_overlap
from analysis.constraints.structure import rattler_fraction


@pytest.mark.parametrize("x, y, expected", [
    (5.0, 5.0, np.pi),            # inside
    (0.0, 5.0, np.pi / 2),        # centre on an edge: half
    (0.0, 0.0, np.pi / 4),        # centre on a corner: a quarter
    (20.0, 5.0, 0.0),             # outside
    (-1.0, 5.0, 0.0),             # tangent from outside
    (0.5, 5.0, np.pi / 2 + 2 * (0.5 * np.sqrt(0.75) / 2 + np.arcsin(0.5) / 2)),  # cut at x = -0.5
])
def test_disk_rectangle_overlap(x, y, expected):
    got = disk_rectangle_overlap([x], [y], [1.0], 0.0, 10.0, 0.0, 10.0)[0]
    assert got == pytest.approx(expected, rel=1e-13, abs=1e-15)


@pytest.mark.parametrize("x, y, r", [(0.3, 9.6, 0.8), (9.9, 0.2, 1.3), (5.0, -0.4, 0.7),
                                     (0.1, 0.05, 12.0)])
def test_overlap_matches_quadrature(x, y, r):
    # area = integral over x of the chord of the disk inside 0 <= y <= 10 (corners,
    # edges and a disk larger than the rectangle)
    def chord(u):
        h = np.sqrt(max(r * r - (u - x) ** 2, 0.0))
        return max(0.0, min(10.0, y + h) - max(0.0, y - h))

    lo, hi = max(0.0, x - r), min(10.0, x + r)
    # kinks of the chord: the centre and where the circle crosses y = 0 and y = 10
    kinks = [x] + [x + sign * np.sqrt(r * r - d * d)
                   for d in (y, 10 - y) if abs(d) < r for sign in (-1, 1)]
    points = [p for p in kinks if lo < p < hi]
    expected = quad(chord, lo, hi, points=points, epsabs=1e-13, epsrel=1e-12, limit=200)[0]
    got = disk_rectangle_overlap([x], [y], [r], 0, 10, 0, 10)[0]
    assert got == pytest.approx(expected, rel=1e-9)


def test_phi_of_a_square_lattice_is_pi_over_four():
    # touching disks of diameter 1 on a unit square lattice, 30 x 30, walls around:
    # a bulk rectangle with integer sides has phi = pi / 4, whatever disks it cuts.
    n = 30
    xy = np.array([[x, y] for x in range(n) for y in range(n)], dtype=float)
    wall = (xy[:, 0] == 0) | (xy[:, 0] == n - 1) | (xy[:, 1] == 0) | (xy[:, 1] == n - 1)
    assert bulk_region(xy, wall, 2.0) == (3.0, 26.0, 3.0, 26.0)
    for margin in (2.0, 2.5, 5.0):  # integer sides: exact for a periodic pack
        assert bulk_packing_fraction(xy, np.full(len(xy), 0.5), wall, margin) == \
            pytest.approx(np.pi / 4, rel=1e-12)


def test_phi_of_hand_placed_disks():
    # mobile disks with centres spanning [0, 10] x [0, 10]; margin 2 -> bulk [2, 8]^2,
    # area 36: one disk of radius 1 at (5, 5) inside, one of radius 0.5 centred on
    # the edge x = 2 (half inside), the corners' disks outside.
    xy = np.array([[0, 0], [10, 0], [0, 10], [10, 10], [5, 5], [2, 5]], dtype=float)
    r = np.array([0.5, 0.5, 0.5, 0.5, 1.0, 0.5])
    phi = bulk_packing_fraction(xy, r, np.zeros(6), margin=2.0)
    assert phi == pytest.approx((np.pi + np.pi * 0.25 / 2) / 36, rel=1e-13)


def test_bulk_region_refuses_an_empty_region():
    with pytest.raises(ValueError, match="bulk"):
        bulk_region(np.array([[0.0, 0], [4, 4]]), np.zeros(2), 2.0)


def test_rattler_fraction_counts_wall_contacts():
    # mobile 0..4, wall 5; contacts 0-1, 1-2, 2-0 (triangle), 3-5 (wall), 3-4:
    # 3 has 2 contacts (one with the wall), 4 has 1 -> 1 rattler of 5
    wall = np.array([0, 0, 0, 0, 0, 1])
    i, j = np.array([0, 1, 0, 3, 3]), np.array([1, 2, 2, 5, 4])
    assert rattler_fraction(i, j, wall) == 1 / 5
    # without the wall contact 3 is a rattler too; without any contact all are
    assert rattler_fraction(i[[0, 1, 2, 4]], j[[0, 1, 2, 4]], wall) == 2 / 5
    assert rattler_fraction(np.zeros(0, int), np.zeros(0, int), wall) == 1.0
