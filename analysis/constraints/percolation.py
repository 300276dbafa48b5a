"""Percolation of the network of cycle-averaged contact constraints C-bar^ij (Fig. 4a).

The contacts of one cycle are split into three classes by their C-bar^ij:
``le1`` 0 < C-bar^ij <= 1, ``mid`` 1 < C-bar^ij <= 1.99, ``gt199`` C-bar^ij > 1.99.
A contact with C-bar^ij = 0 never touched during the cycle and is not a contact of
that cycle (the reduction in ``analysis.constraints.reduction`` lists none). For each class, the
largest connected cluster of that class's contacts gives
- ``fraction``: its number of contacts over the number of contacts of all classes;
- ``xextent``: (max x - min x of its particle centres) / ``width`` (the caller's
  reference width, ``analysis.constraints.reduction`` uses the x-span of all mobile centres);
- ``dimension``: its box-counting dimension (``box_counting_dimension``).
Positions in cm.
"""

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

# (lower, upper] bounds of C-bar^ij of each class, in the paper's order.
CONTACT_CLASSES = {"le1": (0.0, 1.0), "mid": (1.0, 1.99), "gt199": (1.99, np.inf)}


def class_mask(cbar, cls):
    """Boolean mask of the contacts of class ``cls``: lower < C-bar^ij <= upper."""
    lower, upper = CONTACT_CLASSES[cls]
    cbar = np.asarray(cbar)
    return (cbar > lower) & (cbar <= upper)


def largest_cluster(i, j, n_nodes):
    """Edges of the largest connected cluster of the graph with edges (i, j).

    "Largest" counts contacts (edges), as Fig. 4a does; ties go to the cluster of
    the lowest-numbered node. Returns a boolean mask over the edges (all False when
    there are none). Connected components by scipy.sparse.csgraph, O(nodes + edges).
    """
    i, j = np.asarray(i), np.asarray(j)
    if i.size == 0:
        return np.zeros(0, dtype=bool)
    graph = coo_matrix((np.ones(i.size, dtype=np.int8), (i, j)), shape=(n_nodes, n_nodes))
    _, label = connected_components(graph, directed=False)
    edge_label = label[i]
    return edge_label == np.argmax(np.bincount(edge_label))


def _occupied_boxes(points, origin, size):
    cell = np.floor((points - origin) / size).astype(np.int64)
    key = np.sort((cell[:, 0] << 32) + cell[:, 1])
    return 1 + np.count_nonzero(key[1:] != key[:-1])


def box_counting_dimension(points, spacing, min_sizes=3):
    """Box-counting dimension of a set of particle centres.

    The bounding square of the set, of side L = (largest span) + ``spacing`` and
    with the particles' extent of spacing / 2 around the outermost centres, is cut
    into 2^m x 2^m boxes of size eps_m = L / 2^m; N(eps_m) counts the boxes holding
    at least one centre, and D is minus the least-squares slope of log N against
    log eps over 2 <= 2^m and eps_m >= 2 * spacing (boxes smaller than two particles
    see single points, and a single box sees nothing). Fewer than ``min_sizes`` such
    scales give NaN. ``spacing``: the typical centre distance (the caller passes the
    median contact length). O(n log n) per scale, log2(L / spacing) scales.

    Exact (to rounding) for sets aligned with the boxes: a chain gives 1, a filled
    square lattice 2, the Sierpinski gasket log 3 / log 2. Known bias: a filled
    region whose boundary is not aligned (a rotated square, an irregular patch)
    reads low, about 1.85 at 128 x 128 particles, from the boxes cut by its
    perimeter (N ~ A / eps^2 + P / eps); chains and gaskets at any orientation stay
    within 0.03.
    """
    pts = np.asarray(points, dtype=float)[:, :2]
    lo = pts.min(axis=0) - spacing / 2
    side = float((pts.max(axis=0) - pts.min(axis=0)).max() + spacing)
    levels = np.arange(1, int(np.floor(np.log2(side / (2 * spacing)))) + 1)
    if levels.size < min_sizes:
        return float("nan")
    sizes = side / 2.0 ** levels
    counts = [_occupied_boxes(pts, lo, s) for s in sizes]
    slope = np.polyfit(np.log(sizes), np.log(counts), 1)[0]
    return float(-slope)


def percolation_statistics(i, j, cbar, positions, width):
    """Largest-cluster statistics of each contact class of one cycle's network.

    i, j, cbar: the cycle's contacts (atom indices, C-bar^ij > 0); positions
    [atom, >= 2] cm; width: the reference width in x (cm). Returns
    {cls: {"fraction", "xextent", "dimension", "n_contacts"}} with fraction =
    contacts in the class's largest cluster / all contacts, xextent = its x-span
    over ``width``, dimension by ``box_counting_dimension`` with the cluster's median
    contact length as spacing; a class with no contact gives 0, 0, NaN, 0.
    """
    i, j, cbar = np.asarray(i), np.asarray(j), np.asarray(cbar)
    xy = np.asarray(positions, dtype=float)[:, :2]
    out = {}
    for cls in CONTACT_CLASSES:
        m = class_mask(cbar, cls)
        ci, cj = i[m], j[m]
        in_cluster = largest_cluster(ci, cj, xy.shape[0])
        ci, cj = ci[in_cluster], cj[in_cluster]
        if ci.size == 0:
            out[cls] = {"fraction": 0.0, "xextent": 0.0, "dimension": float("nan"),
                        "n_contacts": 0}
            continue
        nodes = np.unique(np.concatenate([ci, cj]))
        x = xy[nodes, 0]
        spacing = float(np.median(np.linalg.norm(xy[ci] - xy[cj], axis=1)))
        out[cls] = {"fraction": ci.size / cbar.size,
                    "xextent": float((x.max() - x.min()) / width),
                    "dimension": box_counting_dimension(xy[nodes], spacing),
                    "n_contacts": int(ci.size)}
    return out
