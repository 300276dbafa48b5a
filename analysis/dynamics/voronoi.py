"""Radical (power, radius-weighted) Voronoi neighbours of disks in a non-periodic 2D box.

The power distance of a point p to disk i is |p - x_i|^2 - r_i^2; the power (radical
Voronoi) cell of i is where that is smallest, so the boundary between two touching
disks is their common tangent line, whatever their radii. Two disks are neighbours when
their cells share an edge. The dual of the power diagram is the regular (weighted
Delaunay) triangulation, which is the projection of the *lower convex hull* of the
points lifted to z = x^2 + y^2 - r^2 (Aurenhammer 1987): its edges are exactly the
neighbour pairs. The hull is computed by qhull (``scipy.spatial.ConvexHull``), the
library behind ``scipy.spatial.Delaunay``/``Voronoi``; with equal radii the lifted
points lie on a paraboloid and the result is the ordinary Delaunay triangulation.

Why this route: freud needs a periodic box and has no radii, and the engine's own
``voronoi/atom`` would need extra engine dumps; the lifting is a few lines on a
maintained library.

Non-periodic box: every neighbour relation lies inside the convex hull of the
generators. The pack is enclosed by wall particles, which take part as generators, so
the outermost cells (with unbounded edges) belong to wall particles and every mobile
particle's neighbour set is complete. A disk whose power cell is empty (it is covered
by its neighbours' weights, which needs overlaps of the order of the radius) is not a
vertex of the lower hull and has no neighbours.

Cost: one qhull call per frame, O(n log n); about 40 ms for 1.1e4 disks.
"""

from collections import deque
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy.spatial import ConvexHull

HASH_SEED = 20240917  # fixed: set hashes must agree between frames and calls


def radical_neighbour_pairs(points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Neighbour pairs (i < j) of the radical Voronoi tessellation of disks.

    ``points`` (n, 2) centres, ``radii`` (n,). Returns an (m, 2) int64 array of unique
    pairs sorted by (i, j). Facets of the lifted hull whose outward normal points down
    (normal z < 0) form the lower hull; vertical facets, from collinear points on the
    hull of the generators, are not part of it.
    """
    points = np.asarray(points, dtype=np.float64)
    centred = points - points.mean(axis=0)  # smaller lifted z, better conditioned hull
    power = (centred ** 2).sum(axis=1) - np.asarray(radii, dtype=np.float64) ** 2
    n = len(points)
    if n < 4 or np.linalg.matrix_rank(centred, tol=1e-9 * max(np.abs(centred).max(), 1)) < 2:
        return _degenerate_pairs(centred, power)  # qhull needs a full 3D simplex
    hull = ConvexHull(np.column_stack([centred, power]))
    triangles = hull.simplices[hull.equations[:, 2] < 0]
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]],
                                    triangles[:, [0, 2]]]), axis=1).astype(np.int64)
    keys = np.sort(edges[:, 0] * n + edges[:, 1])     # np.sort: np.unique is 15x slower
    keys = keys[np.r_[True, keys[1:] != keys[:-1]]]
    return np.column_stack([keys // n, keys % n])


def _degenerate_pairs(centred: np.ndarray, power: np.ndarray) -> np.ndarray:
    """Neighbour pairs when the lifted points span no 3D simplex: fewer than four
    disks, or all centres on one line.

    Three disks off a line: the lifted triangle is the whole lower hull, so every
    pair is a neighbour. Disks on a line (through the origin, as the centres are
    centred): the cells are slabs across it, and a disk owns one exactly when its
    lifted point (t, t^2 - r^2) is a vertex of the lower hull of those points in
    the plane; consecutive vertices are the neighbours."""
    n = len(centred)
    if n == 3 and np.linalg.matrix_rank(centred) == 2:
        return np.array([[0, 1], [0, 2], [1, 2]], dtype=np.int64)
    if n < 2:
        return np.empty((0, 2), dtype=np.int64)
    far = centred[np.argmax((centred ** 2).sum(axis=1))]
    t = centred @ (far / np.linalg.norm(far)) if far.any() else np.zeros(n)
    chain = _lower_chain(t, power)
    pairs = np.sort(np.column_stack([chain[:-1], chain[1:]]), axis=1).astype(np.int64)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def _lower_chain(t: np.ndarray, z: np.ndarray) -> list[int]:
    """Indices of the vertices of the lower convex hull of points (t, z), by t
    (Andrew's monotone chain; at equal t only the lowest point can be a vertex)."""
    chain: list[int] = []
    for k in np.lexsort((z, t)):
        if chain and t[chain[-1]] == t[k]:
            continue  # same t, higher z: its cell is empty
        while len(chain) >= 2:
            a, b = chain[-2], chain[-1]
            if (t[b] - t[a]) * (z[k] - z[a]) - (z[b] - z[a]) * (t[k] - t[a]) > 0:
                break   # a left turn: b stays a vertex
            chain.pop()
        chain.append(int(k))
    return chain


def neighbour_sets(pairs: np.ndarray, n: int) -> list[set]:
    """The neighbour set of each of ``n`` points from a pair list (for inspection and
    tests; the persistence analysis compares hashes instead)."""
    sets = [set() for _ in range(n)]
    for i, j in pairs:
        sets[i].add(int(j))
        sets[j].add(int(i))
    return sets


def set_hash_keys(n: int) -> np.ndarray:
    """One random 64-bit key per point, from a fixed seed (the same for every call)."""
    return np.random.default_rng(HASH_SEED).integers(
        0, np.iinfo(np.uint64).max, size=n, dtype=np.uint64, endpoint=True)


def neighbour_set_hash(pairs: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Hash of each point's neighbour set: the XOR of its neighbours' keys.

    Equal sets give equal hashes; two different sets collide with probability 2^-64
    (for the ~1e6 distinct sets of a long run, a chance of ~1e-7 that any one pair of
    them collides). An empty set hashes to 0. O(m) for m pairs.
    """
    h = np.zeros(len(keys), dtype=np.uint64)
    np.bitwise_xor.at(h, pairs[:, 0], keys[pairs[:, 1]])
    np.bitwise_xor.at(h, pairs[:, 1], keys[pairs[:, 0]])
    return h


def neighbour_set_hashes(positions: np.ndarray, radii: np.ndarray,
                         select: np.ndarray) -> np.ndarray:
    """Radical-Voronoi neighbour-set hash of the ``select``-ed disks in every frame.

    ``positions`` (T, n, 2) of all generators (mobile and wall), ``radii`` (n,),
    ``select`` indices of the disks to report. Returns uint64 (T, len(select)); two
    frames give equal values for a disk exactly when its neighbour set is the same
    (up to the collision odds of ``neighbour_set_hash``). One tessellation per frame.
    """
    keys = set_hash_keys(positions.shape[1])
    out = np.empty((len(positions), len(select)), dtype=np.uint64)
    for k, frame in enumerate(positions):
        out[k] = neighbour_set_hash(radical_neighbour_pairs(frame, radii), keys)[select]
    return out


def hashed_ahead(blocks, xy_of, radii: np.ndarray, select: np.ndarray, workers: int = 0):
    """(block, ``neighbour_set_hashes(xy_of(block), radii, select)``) for each of
    ``blocks`` in order. The tessellation is most of the time of whatever reads a
    trajectory frame by frame (the streamed dynamics pass, a store on a period grid),
    and each frame's is independent: with ``workers`` > 0 that many processes
    tessellate up to ``workers`` blocks ahead of the caller while it works on the
    one before. ``xy_of`` runs in the caller; the positions go to the processes."""
    if workers <= 0:
        for block in blocks:
            yield block, neighbour_set_hashes(xy_of(block), radii, select)
        return
    with ProcessPoolExecutor(workers) as pool:
        ahead = deque()
        for block in blocks:
            ahead.append((block, pool.submit(neighbour_set_hashes, xy_of(block), radii, select)))
            if len(ahead) > workers:
                done, hashes = ahead.popleft()
                yield done, hashes.result()
        while ahead:
            done, hashes = ahead.popleft()
            yield done, hashes.result()
