"""How every figure looks: the paper's sizes and fonts, the palette, panel letters,
notes and legends, and writing a figure to disk.

Sizes: the paper's columns (single ``SINGLE_MM`` = 89 mm, double ``DOUBLE_MM`` =
183 mm), fonts 7 pt, constrained layout.

Palette (where the paper is silent): Okabe & Ito's colourblind-safe set for
categories, viridis for the sequence of mu and for C-bar^ij, cividis for forces,
grey levels for D2min (the paper's), with vermillion marking particles where D2min
is undefined (NaN); wall particles pale blue (apart from every grey). The glass zone
is a light grey band (the paper's red lines would read as one more curve among the
coloured ones).

Legends sit under their panel (or along the bottom of the figure for a key of mu),
never over the data. Panels without data are drawn empty with a note, never an
error.
"""

import functools
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib import colors
from matplotlib.figure import Figure

from analysis.common.atomic import atomic_path
from analysis.dynamics.observables import RELAXATION_RULES

SINGLE_MM, DOUBLE_MM = 89.0, 183.0
MM = 1.0 / 25.4
FONT_PT = 7.0
LEGEND_DROP_PT = 24.0  # legends under a panel start this far below its x axis

OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky": "#56B4E9",
             "green": "#009E73", "yellow": "#F0E442", "blue": "#0072B2",
             "vermillion": "#D55E00", "purple": "#CC79A7"}
WALL_COLOUR, DISK_GREY, GLASS_GREY = "#a6d3ef", "#e4e4e4", "#e6e6e6"
D2MIN_CMAP = colors.ListedColormap(mpl.colormaps["Greys"](np.linspace(0.12, 1.0, 256)))
RC = {
    "font.size": FONT_PT, "axes.labelsize": FONT_PT, "axes.titlesize": FONT_PT,
    "xtick.labelsize": FONT_PT, "ytick.labelsize": FONT_PT, "legend.fontsize": FONT_PT,
    "legend.title_fontsize": FONT_PT, "figure.titlesize": FONT_PT,
    "axes.linewidth": 0.6, "lines.linewidth": 1.0, "lines.markersize": 3.5,
    "xtick.major.width": 0.6, "ytick.major.width": 0.6, "xtick.minor.width": 0.4,
    "ytick.minor.width": 0.4, "xtick.major.size": 2.5, "ytick.major.size": 2.5,
    "xtick.minor.size": 1.5, "ytick.minor.size": 1.5, "legend.frameon": False,
    "legend.handlelength": 1.8, "legend.borderaxespad": 0.3, "legend.labelspacing": 0.25,
    "axes.prop_cycle": mpl.cycler(color=list(OKABE_ITO.values())),
    "pdf.fonttype": 42, "savefig.dpi": 300,
}
# How each relaxation time is drawn wherever it appears, (colour, marker, label): as
# its observable's class says (analysis.dynamics.observables).
TAU_STYLES = {rule.name: (OKABE_ITO.get(rule.colour, rule.colour), rule.marker, rule.label)
              for rule in RELAXATION_RULES}


def styled(draw):
    """Run a figure function under the package's rcParams (fonts, lines, palette)."""
    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with mpl.rc_context(RC):
            return draw(*args, **kwargs)
    return wrapper


def new_figure(width_mm: float, height_mm: float) -> Figure:
    """An empty figure of that size in mm, constrained layout, no pyplot."""
    return Figure(figsize=(width_mm * MM, height_mm * MM), layout="constrained")


def save(fig: Figure, stem, dpi: int = 300, formats=("png", "pdf")) -> list[Path]:
    """Write ``stem``.png and ``stem``.pdf atomically (``analysis.common.atomic``).
    Metadata without dates, so the same figure gives the same PDF bytes. Returns the
    paths written."""
    stem = Path(stem)
    written = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        metadata = {"CreationDate": None} if fmt == "pdf" else {}
        with atomic_path(path, digest=False) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)
        written.append(path)
    return written


def panel(ax, letter: str, title: str = "") -> None:
    """The panel's bold letter and title, at its upper left."""
    ax.set_title(f"$\\bf{{{letter}}}$  {title}".rstrip(), loc="left")


def note(ax, text: str) -> None:
    """A note in the middle of the panel."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center",
            color="0.35", wrap=True)


def empty(ax, text: str = "no data") -> None:
    """A panel without data: the note, and no y ticks that would suggest a scale."""
    note(ax, text)
    ax.set_yticks([])


def has_data(ax) -> bool:
    """Whether anything was drawn on ``ax`` (a line with points, or a collection)."""
    return any(len(line.get_xdata()) for line in ax.get_lines()) or bool(ax.collections)


def legend_under(ax, handles) -> None:
    """A legend below the x label of ``ax`` (outside the data, so nothing overlaps;
    constrained layout makes room for it)."""
    offset = mpl.transforms.ScaledTranslation(0, -LEGEND_DROP_PT / 72, ax.figure.dpi_scale_trans)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
              bbox_transform=ax.transAxes + offset, ncols=2 if len(handles) > 3 else 1,
              columnspacing=1.0, handlelength=1.6)

