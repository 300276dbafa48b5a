"""Seed-determined initial configurations of the shear cell.

The cell follows the paper's Methods: N mobile disks (2:1 small:big by number,
d_s = 1, d_b = 1.4) in a box closed by four walls made of particles. The box width
is the paper's 120 cm scaled with sqrt(N / 10^4), so every scene has the paper's
aspect ratio at its own N.

Walls are *amorphous*: each one is a single row of bidisperse disks drawn with the
same 2:1 size mix, consecutive centres a random 75-95 % of their contact distance
apart (so neighbours overlap and no mobile disk can slip through) and each centre
jittered by up to 0.15 d_s across the row. Each row is then stretched to end
exactly at its corner. The rows are therefore rough on the
scale of a particle and carry no lattice order to nucleate crystals from.

Mobile disks start loose on a jittered triangular lattice (packing fraction ~0.5,
no overlaps by construction) with the two species shuffled; compaction under the
wall pressure then produces the dense, disordered pack. All randomness comes from
one ``numpy.random.Generator`` seeded by the run's seed.
"""

from dataclasses import dataclass

import numpy as np

from analysis.common.atom_types import BIG, BOTTOM, SIDE, SMALL, TOP, WALL_TYPES

PAPER_N = 10_000
PAPER_WIDTH = 120.0  # cm, at PAPER_N


@dataclass(frozen=True)
class Scene:
    """An initial configuration: per-atom arrays in atom-id order (id = index + 1)."""

    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    type: np.ndarray
    width: float  # inner width between the side-wall centre lines, cm
    xlo: float
    xhi: float
    ylo: float
    yhi: float
    omega: np.ndarray | None = None  # initial angular velocity, rad/s; None: at rest

    @property
    def n_atoms(self) -> int:
        return self.x.size

    @property
    def is_wall(self) -> np.ndarray:
        return np.isin(self.type, WALL_TYPES)


def box_width(n_mobile: int) -> float:
    """The paper's 120 cm box width scaled to keep its aspect ratio at n_mobile."""
    return PAPER_WIDTH * np.sqrt(n_mobile / PAPER_N)


def mean_disk_area(d_small: float, d_big: float, small_fraction: float) -> float:
    return np.pi / 4 * (small_fraction * d_small**2 + (1 - small_fraction) * d_big**2)


def dense_height(n_mobile, width, d_small, d_big, small_fraction, phi=0.84) -> float:
    """Height of the pack once compacted to packing fraction ``phi`` (an estimate)."""
    return n_mobile * mean_disk_area(d_small, d_big, small_fraction) / (phi * width)


def _species(rng, n, small_fraction):
    """Exactly round(n * small_fraction) small disks, shuffled."""
    n_small = int(round(n * small_fraction))
    is_small = np.zeros(n, dtype=bool)
    is_small[:n_small] = True
    rng.shuffle(is_small)
    return is_small


def _wall_row(rng, start, stop, d_small, d_big, small_fraction):
    """Centres along one axis from start to stop, and the radii, of one amorphous row."""
    radii, centres = [], []
    pos = start
    r_prev = None
    while pos <= stop:
        r = 0.5 * (d_small if rng.random() < small_fraction else d_big)
        if r_prev is not None:
            pos += (r_prev + r) * rng.uniform(0.75, 0.95)
        if pos > stop:
            break
        centres.append(pos)
        radii.append(r)
        r_prev = r
    centres, radii = np.asarray(centres), np.asarray(radii)
    # Stretch the row so that it ends exactly at ``stop``: an end that stops short
    # would leave a gap at the corner wide enough for a disk to escape.
    if centres.size > 1:
        centres = start + (centres - start) * (stop - start) / (centres[-1] - start)
    jitter = rng.uniform(-0.15, 0.15, centres.size) * d_small
    return centres, jitter, radii


def build_scene(
    n_mobile: int,
    seed: int,
    d_small: float = 1.0,
    d_big: float = 1.4,
    small_fraction: float = 2 / 3,
    strain_amplitude: float = 0.05,
    spin: float = 0.0,
) -> Scene:
    """Loose mobile disks inside four amorphous particle walls.

    The bottom wall extends beyond the side walls by the shear amplitude gamma0 * H
    plus a margin so that its ends never open a gap; the top wall's end disks overlap
    the side walls (wall-wall pairs do not interact), and the side walls rise above
    the loose pack so that it is closed during compaction. The mobile disks spin with
    Gaussian angular velocities of rms ``spin`` (rad/s); the walls do not. The spins
    are drawn last, so a seed's positions do not depend on ``spin``.
    """
    if n_mobile <= 0:
        raise ValueError(f"n_mobile must be positive, got {n_mobile}")
    rng = np.random.default_rng(seed)
    width = box_width(n_mobile)

    # Mobile disks on a jittered triangular lattice, spacing 1.05 d_b.
    spacing = 1.05 * d_big
    row_height = spacing * np.sqrt(3) / 2
    x_first = 0.5 * d_small + 0.5 * d_big + 0.2
    per_row = int((width - 2 * x_first) // spacing) + 1
    k = np.arange(n_mobile)
    row, col = divmod(k, per_row)
    max_jitter = 0.5 * (spacing - d_big)
    mx = x_first + col * spacing + 0.5 * spacing * (row % 2 == 1) * (col < per_row - 1)
    my = d_big + row * row_height
    mx = mx + rng.uniform(-max_jitter, max_jitter, n_mobile)
    my = my + rng.uniform(-max_jitter, max_jitter, n_mobile)
    small = _species(rng, n_mobile, small_fraction)
    m_radius = np.where(small, 0.5 * d_small, 0.5 * d_big)
    loose_top = my.max() + d_big

    dense = dense_height(n_mobile, width, d_small, d_big, small_fraction)
    reach = strain_amplitude * dense + 2 * d_big  # bottom-wall excursion plus margin

    bx, bjit, br = _wall_row(rng, -reach, width + reach, d_small, d_big, small_fraction)
    # The top wall's ends overlap the side walls (walls do not interact), so no gap
    # opens at the top corners for a disk to be squeezed through.
    clearance = 0.6 * d_small
    tx, tjit, tr = _wall_row(rng, clearance, width - clearance, d_small, d_big, small_fraction)
    side_top = loose_top + 3 * d_big
    ly, ljit, lr = _wall_row(rng, d_big, side_top, d_small, d_big, small_fraction)
    ry, rjit, rr = _wall_row(rng, d_big, side_top, d_small, d_big, small_fraction)

    x = np.concatenate([mx, bx, tx, ljit, width + rjit])
    y = np.concatenate([my, bjit, loose_top + tjit, ly, ry])
    radius = np.concatenate([m_radius, br, tr, lr, rr])
    atom_type = np.concatenate([
        np.where(small, SMALL, BIG),
        np.full(bx.size, BOTTOM),
        np.full(tx.size, TOP),
        np.full(ly.size + ry.size, SIDE),
    ])
    # The box must contain the bottom wall at its largest excursion ("Lost atoms"
    # otherwise): its ends at +-reach, moved by up to gamma0 H, where H is at most the
    # loose height (the pivot is measured once the pack is compacted).
    margin = reach + strain_amplitude * side_top + 2 * d_big
    omega = None
    if spin > 0:
        omega = np.zeros(x.size)
        omega[:n_mobile] = rng.normal(0.0, spin, n_mobile)
    return Scene(
        x=x, y=y, radius=radius, type=atom_type.astype(np.int32), width=width,
        xlo=-margin, xhi=width + margin,
        ylo=-2 * d_big, yhi=side_top + 4 * d_big, omega=omega,
    )
