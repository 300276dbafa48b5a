"""Static structure of the contact network: contacts per atom and rattler fraction.
(The bulk packing fraction, which the dynamics reads too, is ``analysis.common.packing``.)
"""

import numpy as np

# A rattler has fewer than this many touching contacts (the paper's "fewer than 2").
RATTLER_MAX_CONTACTS = 2


def contacts_per_atom(i, j, n_atoms):
    """Number of listed contacts of each atom: bincount of i plus bincount of j."""
    return (np.bincount(i, minlength=n_atoms) + np.bincount(j, minlength=n_atoms))


def rattler_fraction(i, j, wall):
    """Fraction of mobile particles with fewer than 2 contacts.

    i, j: the touching contacts of one configuration (atom indices, any order; the
    caller drops records with Fn = 0, the broken state), wall-mobile contacts
    included: a mobile disk resting on a wall disk is held by it. wall [atom] marks
    wall atoms, which are not counted. O(contacts + atoms).
    """
    wall = np.asarray(wall, dtype=bool)
    n = contacts_per_atom(np.asarray(i), np.asarray(j), wall.size)[~wall]
    return float(np.count_nonzero(n < RATTLER_MAX_CONTACTS) / n.size)
