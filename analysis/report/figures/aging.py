"""The Extended Data figure of aging: ``ed_aging``, the block series of dynamics.nc
(``age_*``, ``analysis.dynamics.aging.age_series``) against the kept cycles, one
column per mu, one row per series, the seeds as lines.

Whether a run has settled is read here: a mobility that falls block after block, a
pack that goes quiet in whole blocks (at N = 1000 it flares up and goes quiet
together), a wall still coming down."""

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.dynamics.aging import QUIET_MOVING
from analysis.report.aging_study import CBAR_DEFINITIONS, cbar_particle_as
from analysis.report.figures.axes import format_mu, log_scale
from analysis.report.figures.curves import curve_mus
from analysis.report.figures.style import (DOUBLE_MM, OKABE_ITO, SINGLE_MM, empty, has_data,
                                           new_figure, styled)

# (variable, y label, log axis) of each row; the wall height is drawn as its change
# from the run's first block, in d_s = 1 cm.
ROWS = (("age_tmsd", "one-cycle\nTMSD (cm$^2$)", True),
        ("age_quiet", "quiet\ncycles", False),
        ("age_broken", "contacts broken\n/ cycle / disk", False),
        ("age_z", "$Z$", False),
        ("age_wall_height", "wall height\nchange (cm)", False))
SEED_COLOURS = tuple(OKABE_ITO[c] for c in ("blue", "vermillion", "green", "purple",
                                            "orange", "sky", "black"))
MAX_COLUMNS = 6        # mu a row of panels holds; more wrap to a second group
CBAR_MAX = 9.0         # C-bar^i axis of the readings at mu = 0 (Z stays below 8)
ROW_MM = 17.0


@styled
def ed_aging(dynamics: Mapping) -> Figure:
    """Extended Data: the aging series of every run, a column per mu (wrapped after
    ``MAX_COLUMNS``), rows ``ROWS``, the seeds coloured by ``_seed_colours``."""
    mus = curve_mus(dynamics)
    groups = max(1, -(-len(mus) // MAX_COLUMNS))
    columns = max(1, -(-len(mus) // groups))
    fig = new_figure(DOUBLE_MM, 14 + groups * len(ROWS) * ROW_MM)
    axes = fig.subplots(groups * len(ROWS), columns, squeeze=False, sharex="col")
    colour, handles, seeds_in_title = _seed_colours({m: dynamics[m] for m in mus})
    for k in range(groups * columns):
        block = axes[(k // columns) * len(ROWS):(k // columns + 1) * len(ROWS), k % columns]
        if k >= len(mus):
            for ax in block:
                ax.set_visible(False)
            continue
        _column(block, mus[k], dynamics[mus[k]], colour)
        seeds = ", ".join(str(seed) for seed in _seeds(dynamics[mus[k]]))
        block[0].set_title(rf"$\mu$ = {format_mu(mus[k])}"
                           + (f"\n{seeds}" if seeds_in_title else ""))
        block[-1].set_xlabel("cycle")
    for row in range(groups * len(ROWS)):
        axes[row, 0].set_ylabel(ROWS[row % len(ROWS)][1])
    if handles:
        notes = [_note("seeds: as each title lists them")] if seeds_in_title else []
        notes.append(_note(f"quiet cycle: fewer than {QUIET_MOVING:.0%} of the disks move "
                           r"more than 0.05 $d_s$"))
        _legend_in_two_rows(fig, handles, notes)
    return fig


def _note(text: str) -> Line2D:
    return Line2D([], [], lw=0, label=text)


def _legend_in_two_rows(fig, top: list, bottom: list) -> None:
    """A legend under the panels, ``top`` its first row and ``bottom`` its second:
    one row of lines and notes together is wider than the figure. (A legend fills
    column by column, so the two rows are interleaved, blanks padding the shorter.)"""
    columns = max(len(top), len(bottom))
    pad = lambda row: row + [_note(" ") for _ in range(columns - len(row))]
    handles = [h for pair in zip(pad(top), pad(bottom)) for h in pair]
    fig.legend(handles=handles, loc="outside lower center", ncols=columns)


def _seeds(runs) -> list[int]:
    return sorted({_seed(ds) for ds in runs})


def _seed_colours(runs_by_mu: Mapping):
    """(colour of each (mu, seed), the legend's handles, whether the titles name the
    seeds). Where every mu runs from few seeds in all (the usual ``seeds: [1, 2]``),
    a seed is one colour across the figure and the legend names it; where the seeds
    are many (a design with its own seeds per mu: the headline scene has 38), the
    colour is the seed's place within its mu, so that the lines of one panel never
    share one, and each column's title names its seeds in that order."""
    seeds = sorted({s for runs in runs_by_mu.values() for s in _seeds(runs)})
    if len(seeds) <= len(SEED_COLOURS):
        colour = {(m, s): SEED_COLOURS[seeds.index(s)]
                  for m, runs in runs_by_mu.items() for s in _seeds(runs)}
        return colour, [Line2D([], [], color=SEED_COLOURS[k], lw=1.0, label=f"seed {s}")
                        for k, s in enumerate(seeds)], False
    colour = {(m, s): SEED_COLOURS[k % len(SEED_COLOURS)]
              for m, runs in runs_by_mu.items() for k, s in enumerate(_seeds(runs))}
    most = max(len(_seeds(runs)) for runs in runs_by_mu.values())
    places = ("1st", "2nd", "3rd")
    handles = [Line2D([], [], color=SEED_COLOURS[k % len(SEED_COLOURS)], lw=1.0,
                      label=f"{places[k] if k < len(places) else f'{k + 1}th'} seed")
               for k in range(most)]
    return colour, handles, True


def _column(block, mu, runs, colour) -> None:
    """The rows of one mu: each run's series as a line of its seed's colour."""
    for ax, (var, _, log) in zip(block, ROWS):
        for ds in runs:
            if var not in ds.variables:
                continue
            x, y = ds["age_cycle"].values, ds[var].values.astype(float)
            if var == "age_wall_height":
                y = y - y[np.isfinite(y)][0] if np.isfinite(y).any() else y
            keep = np.isfinite(y) & (y > 0 if log else True)
            ax.plot(x[keep], y[keep], color=colour[(mu, _seed(ds))], lw=0.8)
        if not has_data(ax):
            empty(ax, "no series")
            continue
        if log:
            log_scale(ax, "y")
        if var == "age_quiet":
            ax.set_ylim(-0.05, 1.05)
        if var == "age_wall_height":
            ax.axhline(0.0, color="0.5", lw=0.6, ls="--", zorder=0.5)


def _seed(ds) -> int:
    return int(ds.attrs.get("seed", ds.coords["seed"].item() if "seed" in ds.coords else 0))


# The study's figure: (variable, y label, log) of each row.
STUDY_ROWS = (("age_tmsd", "one-cycle TMSD (cm$^2$)", True),
              ("age_quiet", "quiet cycles", False),
              ("age_wall_height", "wall height change (cm)", False))


@styled
def study_aging(arms: Mapping) -> Figure:
    """The aging-and-size study: for each arm ({label: [dynamics.nc of each run]}), a
    column of ``STUDY_ROWS`` against the kept cycles, each seed its colour; the rows
    share their y axis across arms, so that arms compare at equal age."""
    labels = list(arms)
    fig = new_figure(DOUBLE_MM, 20 + len(STUDY_ROWS) * 30)
    axes = fig.subplots(len(STUDY_ROWS), max(1, len(labels)), squeeze=False,
                        sharey="row")
    seeds = sorted({_seed(ds) for runs in arms.values() for ds in runs})
    colour = {s: SEED_COLOURS[k % len(SEED_COLOURS)] for k, s in enumerate(seeds)}
    for k, label in enumerate(labels):
        for ax, (var, _, log) in zip(axes[:, k], STUDY_ROWS):
            for ds in arms[label]:
                x, y = ds["age_cycle"].values, ds[var].values.astype(float)
                if var == "age_wall_height" and np.isfinite(y).any():
                    y = y - y[np.isfinite(y)][0]
                keep = np.isfinite(y) & (y > 0 if log else True)
                ax.plot(x[keep], y[keep], color=colour[_seed(ds)], lw=0.7)
            if log and has_data(ax):
                ax.set_yscale("log")
        axes[0, k].set_title(label)
        axes[-1, k].set_xlabel("cycle")
    for ax, (_, ylabel, _) in zip(axes[:, 0], STUDY_ROWS):
        ax.set_ylabel(ylabel)
    if seeds:
        fig.legend(handles=[Line2D([], [], color=colour[s], lw=1.0, label=f"seed {s}")
                            for s in seeds], loc="outside lower center", ncols=len(seeds))
    return fig


@styled
def cbar_early_late(pairs: Mapping) -> Figure:
    """The C-bar^i PDF of the young and the aged pack: for each panel label, (early,
    late) constraints.nc lists, each run's PDF a line (early dashed, late solid)."""
    fig = new_figure(DOUBLE_MM, 60)
    axes = fig.subplots(1, max(1, len(pairs)), squeeze=False)[0]
    for ax, (label, (early, late)) in zip(axes, pairs.items()):
        seeds = sorted({_seed(ds) for ds in (*early, *late)})
        for runs, ls, when in ((early, "--", "early"), (late, "-", "late")):
            for ds in runs:
                ax.plot(ds["cbar_bin"].values, ds["cbar_particle_pdf"].values, ls=ls,
                        color=SEED_COLOURS[seeds.index(_seed(ds)) % len(SEED_COLOURS)],
                        lw=0.8, label=f"seed {_seed(ds)}, {when}")
        ax.set_title(label)
        ax.set_xlabel(r"$\bar C^i$")
        if has_data(ax):
            ax.legend()
        else:
            empty(ax, "no runs")
    axes[0].set_ylabel("PDF")
    return fig


@styled
def cbar_definitions(constraints: Sequence, definitions: Sequence[str]) -> Figure:
    """The C-bar^i PDF of the runs ``constraints`` (constraints.nc datasets, pooled)
    with C-bar^ij read each way of ``definitions``
    (``aging_study.CBAR_DEFINITIONS``): the cycle average a histogram of 0.1 bins,
    the whole-contact counts on the integers."""
    fig = new_figure(SINGLE_MM, 62)
    ax = fig.subplots()
    for index, definition in enumerate(definitions):
        values = np.concatenate([cbar_particle_as(ds, definition) for ds in constraints]) \
            if constraints else np.empty(0)
        if not values.size:
            continue
        colour = SEED_COLOURS[index % len(SEED_COLOURS)]
        if CBAR_DEFINITIONS[definition] is None:
            ax.hist(values, bins=np.arange(0, CBAR_MAX + 0.05, 0.1), density=True, color=colour,
                    alpha=0.5, label=f"{definition} (the project's)")
        else:
            found, counts = np.unique(np.rint(values).astype(int), return_counts=True)
            ax.plot(found, counts / counts.sum(), "o-", color=colour, ms=3, lw=0.8,
                    label=f"present {definition}" if definition != "any" else
                    "present at any sample")
    ax.set_xlim(-0.5, CBAR_MAX)
    ax.set_xlabel(r"$\bar C^i$")
    ax.set_ylabel("PDF (average) or share (counts)")
    if has_data(ax):
        ax.legend()
    else:
        empty(ax, "no runs")
    return fig
