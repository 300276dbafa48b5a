"""Text a reader cannot read: labels that overlap one another, or that the figure's
edge cuts off. ``collisions(fig)`` lays the figure out as it is saved and names each
such text, so a test can hold every figure to it (a squeezed inset's tick labels
running together, a fit's note over the data's labels, a legend past the edge).

Tick labels are taken from the ticks the axis draws (``Axis._update_ticks``, the
ticks inside the view): the axis keeps label objects of other ticks, never drawn.
"""

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.text import Text

TOUCH_PX = 1.0  # boxes closer than this (at 100 dpi) are allowed to touch


def _tick_labels(ax) -> tuple[list[Text], set[int]]:
    """(the drawn tick labels of ``ax``, the ids of all its tick labels)."""
    drawn, every = [], set()
    for axis in (ax.xaxis, ax.yaxis):
        for tick in axis.get_major_ticks() + axis.get_minor_ticks():
            every.update((id(tick.label1), id(tick.label2)))
        for tick in axis._update_ticks():
            drawn += [label for label in (tick.label1, tick.label2) if label.get_visible()]
    return drawn, every


def drawn_texts(fig) -> list[Text]:
    """Every text of ``fig`` that is drawn and says something, laid out as saved (the
    figures are made without pyplot: they get a canvas here, as savefig gives them)."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    texts, ticks = [], set()
    for ax in fig.axes:
        drawn, every = _tick_labels(ax)
        texts += drawn
        ticks |= every
    texts += [t for t in fig.findobj(Text) if id(t) not in ticks and t.get_visible()]
    return [t for t in texts if t.get_text().strip() and (t.get_alpha() is None or t.get_alpha() > 0)]


def _name(text: Text) -> str:
    return repr(text.get_text()[:40])


def _outside(extents, edge, scale):
    """Whether boxes (x0, y0, x1, y1) reach more than a pixel (at 100 dpi) past
    ``edge``'s."""
    x0, y0, x1, y1 = extents
    return ((x0 < edge[0] - scale) | (y0 < edge[1] - scale) | (x1 > edge[2] + scale)
            | (y1 > edge[3] + scale))


def collisions(fig) -> list[str]:
    """Each pair of drawn texts whose boxes overlap, and each text or legend the
    figure's edge cuts, as "'a' overlaps 'b'" / "'a' is cut by the figure's edge"."""
    texts = drawn_texts(fig)
    renderer = fig.canvas.get_renderer()
    boxes = np.array([t.get_window_extent(renderer).extents for t in texts]).reshape(-1, 4)
    scale = fig.dpi / 100
    edge = fig.bbox.extents
    found = []
    cut = _outside(boxes.T, edge, scale)
    found += [f"{_name(texts[k])} is cut by the figure's edge" for k in np.flatnonzero(cut)]
    for k, ax in enumerate(fig.axes):  # a legend's markers and frame too
        legend = ax.get_legend()
        if legend is not None and _outside(legend.get_window_extent(renderer).extents, edge,
                                           scale):
            found.append(f"the legend under axes {k} ({ax.get_title(loc='left')!r}) is cut "
                         "by the figure's edge")
    inner = boxes + np.array([1, 1, -1, -1]) * TOUCH_PX * scale / 2
    x0, y0, x1, y1 = (inner[:, k] for k in range(4))
    overlap = ((x0[:, None] < x1[None, :]) & (x0[None, :] < x1[:, None])
               & (y0[:, None] < y1[None, :]) & (y0[None, :] < y1[:, None]))
    for i, j in zip(*np.nonzero(np.triu(overlap, k=1))):
        found.append(f"{_name(texts[i])} overlaps {_name(texts[j])}")
    return found
