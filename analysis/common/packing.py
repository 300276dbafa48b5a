"""The bulk packing fraction of a pack: the constraints stage reports it at every
sample, the dynamics stage follows it as the pack ages.

Positions in cm (d_s = 1 cm), 2D (only x and y are used). Pure functions of arrays.
"""

import numpy as np

# Bulk region: the bounding box of the mobile disk centres shrunk by this margin (cm,
# i.e. in units of d_s) on every side; 5 d_s keeps the wall layering out of phi.
BULK_MARGIN = 5.0


def _area_below_left(a, b, r):
    """Area of the disk of radius r centred at the origin with x <= a and y <= b.

    Q(a, b) = int_{-r}^{a'} (min(b, h) + h)^+ dx with h = sqrt(r^2 - x^2) and
    a' = clip(a, -r, r). With w = sqrt(max(r^2 - b^2, 0)) and H(x) = int_{-r}^x h
    = (x h(x) + r^2 asin(x / r)) / 2 + pi r^2 / 4, the integrand is b + h for
    |x| <= w and, only when b >= 0, 2 h for |x| > w (zero there when b < 0):
        Q = [b >= 0] 2 (H(min(a', -w)) + H(max(a', w)) - H(w))
            + H(c) - H(-w) + b (c + w),   c = clip(a', -w, w).
    Vectorised over arrays of a, b, r (r > 0).
    """
    def H(x):
        x = np.clip(x, -r, r)
        return 0.5 * (x * np.sqrt(np.maximum(r * r - x * x, 0.0))
                      + r * r * np.arcsin(x / r)) + 0.25 * np.pi * r * r

    a = np.clip(a, -r, r)
    b = np.clip(b, -r, r)
    w = np.sqrt(np.maximum(r * r - b * b, 0.0))
    c = np.clip(a, -w, w)
    outer = np.where(b >= 0, 2.0 * (H(np.minimum(a, -w)) + H(np.maximum(a, w)) - H(w)), 0.0)
    return outer + H(c) - H(-w) + b * (c + w)


def disk_rectangle_overlap(x, y, r, xlo, xhi, ylo, yhi):
    """Exact area (cm^2) of each disk (centre x, y, radius r) inside the rectangle
    [xlo, xhi] x [ylo, yhi], by inclusion-exclusion of the quarter-plane areas
    Q(a, b) of ``_area_below_left``. O(n) for n disks."""
    x, y, r = (np.asarray(v, dtype=float) for v in (x, y, r))

    def q(cx, cy):
        return _area_below_left(cx - x, cy - y, r)

    return q(xhi, yhi) - q(xlo, yhi) - q(xhi, ylo) + q(xlo, ylo)


def bulk_region(positions, wall, margin=BULK_MARGIN):
    """The bulk rectangle (xlo, xhi, ylo, yhi), cm: the bounding box of the mobile
    (wall == 0) disk centres shrunk by ``margin`` on each side. Raises ValueError if
    nothing is left."""
    xy = np.asarray(positions, dtype=float)[:, :2][~np.asarray(wall, dtype=bool)]
    (xlo, ylo), (xhi, yhi) = xy.min(axis=0) + margin, xy.max(axis=0) - margin
    if xhi <= xlo or yhi <= ylo:
        raise ValueError(f"a margin of {margin} cm leaves no bulk region inside the pack")
    return xlo, xhi, ylo, yhi


def bulk_packing_fraction(positions, radius, wall, margin=BULK_MARGIN):
    """Packing fraction of the bulk: phi = sum_i |disk_i ∩ R| / |R|.

    R is ``bulk_region`` (mobile centres' bounding box shrunk by ``margin`` cm, so
    the disordered layering against the walls is left out); every disk (wall disks
    included, though with a margin of a few d_s none reaches R) contributes its exact
    area inside R, so disks cut by R's edges count partially and phi of a uniformly
    filled plane is exact. positions [atom, >= 2] cm, radius [atom] cm. O(n).
    """
    xy = np.asarray(positions, dtype=float)
    xlo, xhi, ylo, yhi = bulk_region(xy, wall, margin)
    area = disk_rectangle_overlap(xy[:, 0], xy[:, 1], radius, xlo, xhi, ylo, yhi)
    return float(area.sum() / ((xhi - xlo) * (yhi - ylo)))
