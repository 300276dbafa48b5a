"""Every figure of a scene's report, in one table (``FIGURES``): its name (the files
figures/<name>.png and .pdf), the report's subcategory, the kinds of input it reads,
its caption (workflow/report/<name>.rst) and how it is drawn from a
``FigureInputs``. workflow/rules/figures.smk makes one rule per entry and
workflow/scripts/figures_draw.py draws the entry its rule names.

Adding a figure: a drawing function in the family module it belongs to, one entry
here, and its caption.
"""

from collections.abc import Callable
from dataclasses import dataclass

from matplotlib.figure import Figure

from analysis.report.figures import aging, extended, maps, paper
from analysis.report.figures.inputs import FigureInputs

MAIN, EXTENDED = "Main", "Extended Data"
SUMMARY = "summary"   # the scene's summary.csv; every other kind is each run's <kind>.nc
# What a map reads of a run (contacts.nc, the samples at maximal strain, only where
# the scene keeps them).
MAP_FILES = ("traj", "traj_quarter", "cycle_contacts", "constraints", "d2min", "contacts")


@dataclass(frozen=True)
class FigureEntry:
    """One figure: ``reads`` are ``SUMMARY`` and the kinds of run file its rule
    takes (all the runs' files of each), ``draw`` makes it from them."""
    name: str
    subcategory: str
    reads: tuple[str, ...]
    draw: Callable[[FigureInputs], Figure]

    @property
    def caption(self) -> str:
        """Its caption's file name under workflow/report/."""
        return f"{self.name}.rst"


def _fig3(data: FigureInputs) -> Figure:
    return maps.fig3(data.snapshots(maps.map_mus(data.summary, data.mus)))


def _fig4(data: FigureInputs) -> Figure:
    mu = maps.fig4_map_mu(data.mus)
    return paper.fig4(data.summary, data.snapshots([] if mu is None else [mu]).get(mu))


def _ed_force_network(data: FigureInputs) -> Figure:
    return maps.ed_force_network(data.snapshots(maps.map_mus(data.summary, data.mus)))


FIGURES = {entry.name: entry for entry in (
    FigureEntry("fig1", MAIN, (SUMMARY,), lambda data: paper.fig1(data.summary)),
    FigureEntry("fig2", MAIN, (SUMMARY, "constraints"),
                lambda data: paper.fig2(data.summary, data.by_mu("constraints"))),
    FigureEntry("fig3", MAIN, (SUMMARY, *MAP_FILES), _fig3),
    FigureEntry("fig4", MAIN, (SUMMARY, *MAP_FILES), _fig4),
    FigureEntry("ed_msd", EXTENDED, ("dynamics",),
                lambda data: extended.ed_msd(data.by_mu("dynamics"))),
    FigureEntry("ed_persistence", EXTENDED, ("dynamics",),
                lambda data: extended.ed_persistence(data.by_mu("dynamics"))),
    FigureEntry("ed_structure", EXTENDED, (SUMMARY,),
                lambda data: extended.ed_structure(data.summary)),
    FigureEntry("ed_chi4", EXTENDED, ("dynamics",),
                lambda data: extended.ed_chi4(data.by_mu("dynamics"))),
    FigureEntry("ed_forces", EXTENDED, ("constraints",),
                lambda data: extended.ed_forces(data.by_mu("constraints"))),
    FigureEntry("ed_force_network", EXTENDED, (SUMMARY, *MAP_FILES), _ed_force_network),
    FigureEntry("ed_aging", EXTENDED, ("dynamics",),
                lambda data: aging.ed_aging(data.by_mu("dynamics"))),
)}
