"""Maps of the packing: Fig. 3 (C-bar^ij network and D2min after one cycle), Fig. 4b
(the same at maximal strain, ``strain_map``) and the Extended Data force networks.
Each panel draws one ``snapshot.map_snapshot``.

Choices where the paper is silent: the box is split along its diagonal, the contact
network drawn in the upper-left triangle (contacts whose midpoint lies there) over
light grey disks, the D2min of the disks whose centre lies in the lower right; wall
particles pale blue. Only contacts between two mobile disks are drawn, as they are
analysed. The frame is the pack plus one wall layer. Colour scales are shared by the
panels of a figure (D2min: log scale between the 2nd and 98th percentiles of the
positive values shown). Line width follows the disk size in the panel; in force
networks it grows with |Fn| / <|Fn|>. Fig. 3 and the force networks show the mu of
``map_mus``, Fig. 4b that of ``fig4_map_mu``.
"""

from collections.abc import Mapping

import matplotlib as mpl
import numpy as np
import pandas as pd
import xarray as xr
from matplotlib import colors
from matplotlib.cm import ScalarMappable
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure

from analysis.report.tables import glass_zone, per_mu
from analysis.report.figures.axes import format_mu
from analysis.report.figures.curves import choose_mus
from analysis.report.figures.style import (D2MIN_CMAP, DISK_GREY, DOUBLE_MM, OKABE_ITO,
                                           SINGLE_MM, WALL_COLOUR, new_figure, note, panel,
                                           styled)

MAP_MU = 4            # Fig. 3, Extended Data force networks
PAPER_FIG4_MU = 0.14  # Fig. 4b: the paper's mu (inside its glass zone)
# Extended Data force networks: (contacts, D2min, at maximal strain, title) per row.
FORCE_ROWS = (("fn", "d2min_cycle", False, r"$\gamma$ = 0"),
              ("fnq", "d2min_quarter", True, r"$\gamma = \gamma_0$"))


def _cbar_scale():
    """(norm, colour map) of C-bar^ij in every map."""
    return colors.Normalize(0, 2), mpl.colormaps["viridis"]


def _force_scale():
    """(norm, colour map) of |Fn| / <|Fn|> in the force networks."""
    return colors.Normalize(0, 3), mpl.colormaps["cividis"]


# ------------------------------------------------------------ which mu to map
def map_mus(summary: pd.DataFrame, available, n: int = MAP_MU) -> list[float]:
    """The mu of Fig. 3's panels, like the paper's: the smallest, the largest below
    mu_min (approaching the glass zone), the one inside the zone closest (in log) to
    its geometric centre, and the largest. Without a glass zone, or to fill up when
    those coincide, mu spread by rank. At most ``n``, sorted."""
    mus = sorted(set(float(m) for m in available))
    if len(mus) <= n:
        return mus
    zone = glass_zone(per_mu(summary))
    picks = [mus[0]]
    if zone is not None:
        below = [m for m in mus if m < zone[0]]
        inside = [m for m in mus if zone[0] <= m <= zone[1] and m > 0]
        if below:
            picks.append(below[-1])
        if inside:
            centre = np.sqrt(zone[0] * zone[1]) if zone[0] > 0 else zone[1]
            picks.append(min(inside, key=lambda m: abs(np.log(m / centre))))
    picks.append(mus[-1])
    picks = sorted(set(picks))[:n]
    for m in choose_mus(mus, n) + mus:  # fill up: spread by rank, then in order
        if len(picks) >= n:
            break
        if m not in picks:
            picks.append(m)
    return sorted(picks)


def fig4_map_mu(available) -> float | None:
    """Fig. 4b's mu: the available positive mu closest in log to the paper's 0.14."""
    positive = [float(m) for m in available if float(m) > 0]
    if positive:
        return min(positive, key=lambda m: abs(np.log(m / PAPER_FIG4_MU)))
    return float(min(available)) if len(available) else None


# ------------------------------------------------------------------ one panel
def _map_panel(ax, snap, *, network: str, d2min_var: str, quarter: bool, lw: float,
               net_norm, net_cmap, d2_norm) -> bool:
    """Network in the upper-left triangle, D2min in the lower right; False (and a
    note) when the snapshot lacks the positions asked for."""
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ax.spines.values():
        side.set_visible(False)
    x = snap["xq" if quarter else "x"].values
    y = snap["yq" if quarter else "y"].values
    if not np.isfinite(x).any():
        note(ax, "no frame at maximal strain" if quarter else "no positions")
        return False
    r, wall = snap["radius"].values, snap["wall"].values.astype(bool)
    x0, x1, y0, y1 = _pack_box(x, y, r, wall)
    upper = (y - y0) / (y1 - y0) > (x - x0) / (x1 - x0)
    face = _disk_colours(snap[d2min_var].values, upper, wall, d2_norm)
    ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy",
                                        offsets=np.c_[x, y], offset_transform=ax.transData,
                                        facecolors=face, edgecolors="none", zorder=1))
    _contact_lines(ax, snap, x, y, (x0, x1, y0, y1), network, lw, net_norm, net_cmap)
    ax.plot([x0, x1], [y0, y1], color="black", lw=0.5, zorder=3)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    return True


def _disk_colours(d2, upper, wall, d2_norm):
    """RGBA per disk: grey in the upper-left triangle, D2min below it (vermillion
    where undefined), pale blue for the walls."""
    face = np.empty((d2.size, 4))
    face[:] = colors.to_rgba(DISK_GREY)
    lower = ~upper & ~wall
    defined = lower & np.isfinite(d2)
    face[defined] = D2MIN_CMAP(d2_norm(np.where(d2[defined] > 0, d2[defined], d2_norm.vmin)))
    face[lower & ~np.isfinite(d2)] = colors.to_rgba(OKABE_ITO["vermillion"])
    face[wall] = colors.to_rgba(WALL_COLOUR)
    return face


def _contact_lines(ax, snap, x, y, box, network: str, lw: float, norm, cmap) -> None:
    """The ``network`` contacts whose midpoint lies in the upper-left triangle of
    ``box``, coloured by their value; force chains wider for larger |Fn| / <|Fn|>."""
    ci, cj = snap[f"{network}_i"].values, snap[f"{network}_j"].values
    value = snap[network].values
    if not ci.size:
        return
    x0, x1, y0, y1 = box
    mid_u = ((x[ci] + x[cj]) / 2 - x0) / (x1 - x0)
    mid_v = ((y[ci] + y[cj]) / 2 - y0) / (y1 - y0)
    keep = (mid_v > mid_u) & np.isfinite(value)
    segments = np.stack([np.c_[x[ci], y[ci]], np.c_[x[cj], y[cj]]], axis=1)[keep]
    widths = lw
    if network != "cbar":
        widths = lw * np.clip(value[keep] / norm.vmax * 2, 0.3, 2.5)
    lines = LineCollection(segments, cmap=cmap, norm=norm, linewidths=widths,
                           capstyle="round", zorder=2)
    lines.set_array(value[keep])
    ax.add_collection(lines)


def _d2min_norm(snaps, *d2min_vars):
    """Shared log norm of the D2min variables of the snapshots' mobile disks."""
    values = [s[v].values[~s["wall"].values.astype(bool)] for s in snaps for v in d2min_vars]
    values = np.concatenate(values) if values else np.zeros(0)
    positive = values[np.isfinite(values) & (values > 0)]
    if positive.size:
        lo, hi = np.percentile(positive, [2, 98])
        hi = hi if hi > lo else lo * 10
        return colors.LogNorm(lo, hi, clip=True)
    return colors.LogNorm(1e-6, 1.0, clip=True)


def _line_width(ax_width_mm: float, box_width_cm: float) -> float:
    """Contact line width (pt): a quarter of a small disk's diameter in the panel."""
    pt_per_cm = ax_width_mm / 25.4 * 72 / max(box_width_cm, 1e-9)
    return float(np.clip(0.25 * pt_per_cm, 0.15, 2.5))


def _pack_box(x, y, r, wall):
    """The map's frame: the mobile disks' extent plus a wall layer's thickness (the
    side walls reach higher than the pack; the frame stops at its top)."""
    mobile = ~wall & np.isfinite(x)
    if not mobile.any():
        mobile = np.isfinite(x)
    margin = 2 * float(np.nanmax(r[mobile]))
    return (float(np.nanmin(x[mobile])) - margin, float(np.nanmax(x[mobile])) + margin,
            float(np.nanmin(y[mobile])) - margin, float(np.nanmax(y[mobile])) + margin)


def _snapshot_box(snap):
    return _pack_box(snap["x"].values, snap["y"].values, snap["radius"].values,
                    snap["wall"].values.astype(bool))


def _box_width(snap) -> float:
    """Width of a snapshot's frame at gamma = 0 (1 if it has no positions)."""
    if not np.isfinite(snap["x"].values).any():
        return 1.0
    x0, x1, _, _ = _snapshot_box(snap)
    return x1 - x0


def _box_aspect(snaps) -> float:
    """Height over width of the first snapshot's frame (1 if there is none)."""
    for snap in snaps:
        if np.isfinite(snap["x"].values).any():
            x0, x1, y0, y1 = _snapshot_box(snap)
            return float(np.clip((y1 - y0) / (x1 - x0), 0.3, 3.0))
    return 1.0


# ------------------------------------------------------------- figure layout
def _map_key(fig, cax, mappable, label):
    """A horizontal colour key in ``cax``."""
    bar = fig.colorbar(mappable, cax=cax, orientation="horizontal")
    bar.set_label(label)
    return bar


def _map_grid(fig, keys, n_cols):
    """Panels ``keys`` in rows of ``n_cols`` (each two mosaic columns wide, so any
    layout has a left and a right half) over a row of two colour keys, k1 and k2."""
    rows = []
    for k in range(0, len(keys), n_cols):
        row = [key for key in keys[k:k + n_cols] for _ in (0, 1)]
        rows.append(row + ["."] * (2 * n_cols - len(row)))
    mosaic = rows + [["k1"] * n_cols + ["k2"] * n_cols]
    return fig.subplot_mosaic(mosaic, height_ratios=[1] * len(rows) + [0.05],
                              empty_sentinel=".")


def _by_mu(snapshots: Mapping):
    """The snapshots that exist, by float mu in increasing order."""
    return {float(m): s for m, s in sorted(snapshots.items()) if s is not None}


def _no_maps(fig) -> Figure:
    ax = fig.add_subplot()
    ax.set_axis_off()
    note(ax, "no maps: no run with a trajectory")
    return fig


# ------------------------------------------------------------------- figures
@styled
def fig3(snapshots: Mapping) -> Figure:
    """Fig. 3: C-bar^ij network (upper left) and D2min after one cycle (lower right),
    one panel per mu of ``snapshots`` (``map_snapshot`` Datasets; use ``map_mus``)."""
    snaps = _by_mu(snapshots)
    n = len(snaps)
    n_cols = 1 if n <= 1 else 2
    width = 120 if n > 1 else SINGLE_MM
    rows = max(1, -(-n // n_cols))
    fig = new_figure(width, 24 + 0.95 * width / n_cols * _box_aspect(snaps.values()) * rows)
    if not snaps:
        return _no_maps(fig)
    letters = [chr(ord("a") + k) for k in range(n)]
    axd = _map_grid(fig, letters, n_cols)
    net_norm, net_cmap = _cbar_scale()
    d2_norm = _d2min_norm(snaps.values(), "d2min_cycle")
    for letter, (m, snap) in zip(letters, snaps.items()):
        ax = axd[letter]
        _map_panel(ax, snap, network="cbar", d2min_var="d2min_cycle", quarter=False,
                   lw=_line_width(width / n_cols, _box_width(snap)), net_norm=net_norm,
                   net_cmap=net_cmap, d2_norm=d2_norm)
        panel(ax, letter, rf"$\mu$ = {format_mu(m)}")
    _map_key(fig, axd["k1"], ScalarMappable(net_norm, net_cmap), r"$\overline{C^{ij}}$")
    _map_key(fig, axd["k2"], ScalarMappable(d2_norm, D2MIN_CMAP),
             r"$D^2_{\min}$, one cycle (cm$^2$)" "\nvermillion: undefined")
    return fig


def strain_map(fig, ax, key_ax, snapshot: xr.Dataset | None, width_mm: float) -> None:
    """Fig. 4b on ``ax`` (``width_mm`` wide): the C-bar^ij network and D2min at
    maximal strain of ``snapshot``, a D2min colour bar beside it and the C-bar^ij key
    in ``key_ax``; a note when there is no snapshot."""
    title = "no map"
    net_norm, net_cmap = _cbar_scale()
    if snapshot is not None:
        d2_norm = _d2min_norm([snapshot], "d2min_quarter")
        _map_panel(ax, snapshot, network="cbar", d2min_var="d2min_quarter", quarter=True,
                   lw=_line_width(width_mm, _box_width(snapshot)), net_norm=net_norm,
                   net_cmap=net_cmap, d2_norm=d2_norm)
        title = rf"$\mu$ = {format_mu(snapshot.attrs.get('mu', np.nan))}, maximal strain"
        bar = fig.colorbar(ScalarMappable(d2_norm, D2MIN_CMAP), ax=ax, location="right",
                           shrink=0.7, pad=0.02)
        bar.set_label(r"$D^2_{\min}$, quarter cycle (cm$^2$)")
        _map_key(fig, key_ax, ScalarMappable(net_norm, net_cmap), r"$\overline{C^{ij}}$")
    else:
        ax.set_axis_off()
        key_ax.set_axis_off()
        note(ax, "no map: no run with a trajectory")
    panel(ax, "b", title)


@styled
def ed_force_network(snapshots: Mapping) -> Figure:
    """Extended Data: normal-force network (upper left; colour and width from
    |Fn| / <|Fn|> of the panel) and D2min (lower right) for each mu of ``snapshots``,
    at gamma = 0 (first row, D2min after one cycle) and at gamma = gamma0 (second
    row, contacts from contacts.nc and D2min at maximal strain; drawn when kept)."""
    snaps = _by_mu(snapshots)
    n = max(1, len(snaps))
    width = DOUBLE_MM if n > 2 else 120 if n == 2 else SINGLE_MM
    fig = new_figure(width, 26 + 2 * 0.95 * width / n * _box_aspect(snaps.values()))
    if not snaps:
        return _no_maps(fig)
    keys = [[f"r{row}c{k}" for k in range(n)] for row in (0, 1)]
    axd = _map_grid(fig, keys[0] + keys[1], n)
    f_norm, f_cmap = _force_scale()
    d2_norm = _d2min_norm(list(snaps.values()), "d2min_cycle", "d2min_quarter")
    letters = iter("abcdefghijklmnop")
    for row, (network, d2, quarter, strain) in enumerate(FORCE_ROWS):
        for k, (m, snap) in enumerate(snaps.items()):
            ax = axd[keys[row][k]]
            lw = 0.6 * _line_width(width / n, _box_width(snap))
            _force_panel(ax, snap, network, d2, quarter, lw, f_norm, f_cmap, d2_norm)
            panel(ax, next(letters), rf"$\mu$ = {format_mu(m)}, {strain}")
    _map_key(fig, axd["k1"], ScalarMappable(f_norm, f_cmap),
             r"$|F_n| / \langle |F_n| \rangle$")
    _map_key(fig, axd["k2"], ScalarMappable(d2_norm, D2MIN_CMAP),
             r"$D^2_{\min}$ (cm$^2$)" "\ntop: one cycle, bottom: quarter\nvermillion: undefined")
    return fig


def _force_panel(ax, snap, network, d2, quarter, lw, f_norm, f_cmap, d2_norm) -> None:
    """One force-network map: |Fn| scaled by its mean over the panel's contacts, and
    a note where no contacts were stored."""
    mean = np.nanmean(snap[network].values) if snap[network].size else np.nan
    scaled = snap.assign({network: snap[network] / mean}) if np.isfinite(mean) else snap
    drawn = _map_panel(ax, scaled, network=network, d2min_var=d2, quarter=quarter, lw=lw,
                       net_norm=f_norm, net_cmap=f_cmap, d2_norm=d2_norm)
    if drawn and not snap[network].size:
        ax.text(0.02, 0.98, "no contacts stored\n(keep_contact_samples)"
                if quarter else "no contacts stored", transform=ax.transAxes,
                va="top", color="0.3")
