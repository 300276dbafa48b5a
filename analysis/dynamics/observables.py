"""The observables of the dynamics stage, one class each: what it stores, how each
pass over a run's frames makes it, and the relaxation time read off it.

An observable is a time-correlation function of the stroboscopic trajectory (one
frame a cycle, lags in cycles) measured per spatial block, as ``correlations``
explains. Its class declares

- ``curve``: the curve's Quantity (dim ``t``); ``<curve>_block`` (dims ``block``, ``t``)
  is stored beside it, and the curve is the mean of the block curves weighted by
  the variable ``weights`` names (``n_mobile_block``: its disks; or one it makes);
- ``extras``: the other variables of dynamics.nc it makes (chi4, a second reading);
- ``tau``: its relaxation time (a ``RelaxationTime``: the level its curve first
  crosses, the way it is drawn), or None;
- ``pair_sums``: the sums over pairs of frames (origin, origin + lag) it needs from
  the banded pass (``PairSum``), which also sums them at store time on a period
  grid (``analysis.dynamics.grid_store``), and ``pair_values``, each pair's terms;

and computes

- ``exact(run)``: its variables from the whole run in memory, on every lag and
  origin (the exact pass, ``analysis.dynamics.exact``);
- ``streamed(run)``: its variables on the banded lags from the pass's sums and
  survival counts (``analysis.dynamics.streaming``).

The passes are drivers over ``OBSERVABLES``; dynamics.nc's declarations, the
summary's relaxation times, the crossing rules of the scalars, the figures' styles
and the config's choices of extension.until all come from that list. Adding one is
the recipe of docs/code-layout.md, "Adding an observable".
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from analysis.common import statistics
from analysis.common.declarations import Quantity
from analysis.dynamics.correlations import (TMSD_LEVEL, contact_persistence,
                                            label_persistence, msd, precision_floor,
                                            self_overlap, voronoi_hashes, zero_floor)

E_FOLD = float(np.exp(-1.0))


@dataclass(frozen=True)
class RelaxationTime:
    """The time at which an observable's curve first crosses ``level`` (falling, or
    ``rising``), interpolated (``statistics.crossing_time_with_ci``), and how it is
    drawn: ``colour`` a name of the figures' Okabe-Ito palette or a matplotlib
    colour, ``marker`` and ``label`` (TeX) its marker and legend text."""

    name: str
    long_name: str
    level: float
    rising: bool
    colour: str
    marker: str
    label: str

    @property
    def quantity(self) -> Quantity:
        return Quantity(self.name, "cycle", self.long_name)


@dataclass(frozen=True)
class PairSum:
    """A sum over the frame pairs of each lag: per spatial block and lag (``per``
    "block", dims block x lag) or per lag over every disk ("lag"). ``pair_values``
    gives its terms: (pairs, disks) values or flags for "block", (pairs,) totals for
    "lag"."""

    per: str
    dtype: type


class ExactRun:
    """What the exact pass gives every observable: the run's frames in memory.

    ``x`` (T, n_mobile, 2) the mobile disks' positions and ``rotation`` (T, n_mobile)
    their integrated rotations, in the stored precision; ``xy`` (T, n_atoms, 2) and
    ``radius`` (n_atoms,) every atom's, the walls included; ``mobile`` (n_atoms,)
    bool; ``blocks`` the mobile disks' spatial blocks, ``atom_blocks`` every atom's
    (0 for walls); ``contacts`` (i, j, frame, T) the records of mobile-mobile contacts;
    ``overlap_a`` the self-overlap distance (cm)."""

    def __init__(self, x, rotation, xy, radius, mobile, blocks, atom_blocks, contacts,
                 overlap_a: float):
        self.x, self.rotation, self.xy, self.radius = x, rotation, xy, radius
        self.mobile, self.blocks, self.atom_blocks = mobile, blocks, atom_blocks
        self.contacts, self.overlap_a = contacts, overlap_a

    @cached_property
    def hashes(self) -> np.ndarray:
        """(T, n_mobile) neighbour-set hashes: one tessellation a frame, made once."""
        return voronoi_hashes(self.xy, self.radius, self.mobile)


class FramePairs:
    """The pairs of frames (origin, k) that frame k ends in the banded pass: the
    mobile disks' positions ``xy`` (n, 2), rotations ``rot`` (n,) and neighbour-set
    hashes ``labels`` (n,) at k, and ``origins`` [(xy, rot, labels)] of the pairs'
    origins. What several observables read is computed once, on first use."""

    def __init__(self, origins, xy, rot, labels, overlap_a: float):
        self.origins, self.xy, self.rot, self.labels = origins, xy, rot, labels
        self.a2 = overlap_a * overlap_a

    @cached_property
    def d2(self) -> np.ndarray:
        """(p, n) squared displacements from each origin."""
        xy0 = np.stack([origin[0] for origin in self.origins])
        return ((self.xy[None] - xy0) ** 2).sum(axis=2)

    @cached_property
    def dr2(self) -> np.ndarray:
        """(p, n) squared rotations from each origin."""
        return (self.rot[None] - np.stack([origin[1] for origin in self.origins])) ** 2

    @cached_property
    def same_label(self) -> np.ndarray:
        """(p, n) True where a disk's neighbour set is the origin's."""
        return np.stack([origin[2] for origin in self.origins]) == self.labels[None]


@dataclass
class StreamedRun:
    """What the banded pass gives every observable at its end: ``sums`` over the
    frame pairs of each lag (``PairSum`` names, and ``origins``: the pairs a lag
    counted), ``largest`` (max |x|, max |rotation|) over the frames, the survival
    accumulators ``voronoi`` (``streaming.LabelSurvival``), ``contact_runs``
    (``streaming.ContactSurvival``) and ``contact_pairs`` (``streaming.ContactPairs``),
    and the lags' grid."""

    n_frames: int
    lags: np.ndarray
    members: np.ndarray            # (n_blocks,) mobile disks a block
    sums: dict
    largest: np.ndarray
    voronoi: object
    contact_runs: object
    contact_pairs: object

    @property
    def n_mobile(self) -> int:
        return int(self.members.sum())

    @property
    def per_block(self) -> np.ndarray:
        """(n_blocks, lags) disk-origin pairs a block's sum at a lag counted."""
        return self.members[:, None] * self.sums["origins"][None, :]

    @property
    def n_origins(self) -> np.ndarray:
        return self.sums["origins"].astype(np.float64)


class Observable:
    """One time-correlation function (module docstring). A subclass sets the class
    attributes and overrides ``exact`` and ``streamed``, and ``pair_values`` if it has
    ``pair_sums``. The returned dicts hold ``<curve>_block`` and the extras it makes;
    the driver adds the curve itself (the weighted block mean). ``attributes`` are
    the variables' attributes beyond their declaration."""

    curve: Quantity
    extras: tuple[Quantity, ...] = ()
    tau: RelaxationTime | None = None
    weights = "n_mobile_block"
    pair_sums: dict[str, PairSum] = {}

    @property
    def name(self) -> str:
        return self.curve.name

    @property
    def block_curve(self) -> Quantity:
        return Quantity(f"{self.name}_block", self.curve.units, self.curve.long_name,
                        ("block", *self.curve.dims))

    def declarations(self) -> tuple[Quantity, ...]:
        return (self.curve, self.block_curve, *self.extras)

    def exact(self, run: ExactRun) -> dict:
        raise NotImplementedError

    def streamed(self, run: StreamedRun) -> dict:
        raise NotImplementedError

    def pair_values(self, pairs: FramePairs) -> dict:
        return {}

    def exact_attributes(self, run: ExactRun) -> dict:
        return {}

    def streamed_attributes(self, run: StreamedRun) -> dict:
        return {}


class MeanSquared(Observable):
    """A mean squared displacement of the mobile disks' ``trajectory`` (an ExactRun
    attribute: ``x``, ``rotation``; ``dims`` components, ``largest`` its index in the
    pass's largest magnitudes): exact by FFT over every origin (``correlations.msd``),
    banded from the block sums of the pairs' ``squares`` (a FramePairs attribute).
    Its ``zero_floor`` attribute is the level below which it is indistinguishable
    from no motion at the stored precision."""

    def __init__(self, curve: Quantity, *, trajectory: str, squares: str, dims: int,
                 largest: int, tau: RelaxationTime | None = None):
        self.curve, self.tau = curve, tau
        self.trajectory, self.squares, self.dims, self.largest = trajectory, squares, dims, largest
        self.pair_sums = {curve.name: PairSum("block", np.float64)}

    def exact(self, run: ExactRun) -> dict:
        return {f"{self.name}_block": msd(getattr(run, self.trajectory), run.blocks)}

    def pair_values(self, pairs: FramePairs) -> dict:
        return {self.name: getattr(pairs, self.squares)}

    def streamed(self, run: StreamedRun) -> dict:
        return {f"{self.name}_block": run.sums[self.name] / run.per_block}

    def _floor(self, floor: float) -> dict:
        return {self.name: {"zero_floor": floor}, f"{self.name}_block": {"zero_floor": floor}}

    def exact_attributes(self, run: ExactRun) -> dict:
        return self._floor(zero_floor(getattr(run, self.trajectory)))

    def streamed_attributes(self, run: StreamedRun) -> dict:
        return self._floor(precision_floor(run.largest[self.largest], self.dims))


TRANSLATIONAL_MSD = MeanSquared(
    Quantity("tmsd", "centimeter^2", "translational mean squared displacement", ("t",)),
    trajectory="x", squares="d2", dims=2, largest=0,
    tau=RelaxationTime("tau_tmsd", "time at which tmsd first rises to the level tmsd_level",
                       TMSD_LEVEL, True, "black", "D", r"$\tau_{\rm TMSD}$"))
ROTATIONAL_MSD = MeanSquared(
    Quantity("rmsd", "radian^2", "rotational mean squared displacement", ("t",)),
    trajectory="rotation", squares="dr2", dims=1, largest=1)


class SelfOverlap(Observable):
    """Q_s(t), the fraction of disks within ``overlap_a`` of where they were, and its
    dynamic susceptibility chi4 (``correlations.self_overlap``)."""

    curve = Quantity("overlap", "1", "self-overlap Q_s, threshold {overlap_a} cm", ("t",))
    extras = (Quantity("chi4", "1", "dynamic susceptibility N_mobile Var_t0 Q(t0, t)",
                       ("t",)),)
    tau = RelaxationTime("tau_qs", "time at which overlap (Q_s) first falls to 1/e",
                         E_FOLD, False, "blue", "^", r"$\tau_{\rm qs}$")
    pair_sums = {"hits": PairSum("block", np.int64), "q2": PairSum("lag", np.int64)}

    def exact(self, run: ExactRun) -> dict:
        block, chi4 = self_overlap(run.x, run.overlap_a, run.blocks)
        return {"overlap_block": block, "chi4": chi4}

    def pair_values(self, pairs: FramePairs) -> dict:
        near = pairs.d2 < pairs.a2
        q = near.sum(axis=1)
        return {"hits": near, "q2": q * q}

    def streamed(self, run: StreamedRun) -> dict:
        hits = run.sums["hits"]
        q1 = hits.sum(axis=0)
        chi4 = (run.n_origins * run.sums["q2"] - q1 * q1) / (run.n_origins ** 2 * run.n_mobile)
        return {"overlap_block": hits / run.per_block, "chi4": chi4}


class VoronoiPersistence(Observable):
    """P_vor(t), the survival of the radical Voronoi neighbour sets (walls as
    generators), and the "present again" reading: equal at the two ends."""

    curve = Quantity("p_voronoi", "1", "radical Voronoi neighbour-set persistence: "
                     "fraction of sets unchanged since the origin", ("t",))
    extras = (Quantity("p_voronoi_again", "1", "fraction of neighbour sets equal at the "
                       "origin and at lag t", ("t",)),)
    tau = RelaxationTime("tau_vor", "time at which p_voronoi first falls to 1/e", E_FOLD,
                         False, "purple", "s", r"$\tau_{\rm vor}$")
    pair_sums = {"same_set": PairSum("lag", np.int64)}

    def exact(self, run: ExactRun) -> dict:
        return {"p_voronoi_block": label_persistence(run.hashes, run.blocks),
                "p_voronoi_again": label_persistence(run.hashes, returns=True)}

    def pair_values(self, pairs: FramePairs) -> dict:
        return {"same_set": pairs.same_label.sum(axis=1)}

    def streamed(self, run: StreamedRun) -> dict:
        T = run.n_frames
        survived = run.voronoi.counts() / (run.members[:, None] * (T - np.arange(T)))
        return {"p_voronoi_block": survived[:, run.lags],
                "p_voronoi_again": run.sums["same_set"] / (run.n_mobile * run.n_origins)}


class ContactPersistence(Observable):
    """P_cont(t), the survival of the mobile-mobile contacts pooled over origins
    (``correlations.contact_persistence``), weighted by the contacts its origins
    held, and the "present again" reading."""

    curve = Quantity("p_contact", "1", "mobile-mobile contact persistence: fraction of "
                     "the origin's contacts intact since the origin", ("t",))
    extras = (Quantity("p_contact_again", "1", "fraction of the origin's contacts present "
                       "at lag t", ("t",)),
              Quantity("p_contact_origins_block", "1",
                       "sum over origins of the contacts present at the origin",
                       ("block", "t")))
    tau = RelaxationTime("tau_cont", "time at which p_contact first falls to 1/e", E_FOLD,
                         False, "green", "o", r"$\tau_{\rm cont}$")
    weights = "p_contact_origins_block"

    def exact(self, run: ExactRun) -> dict:
        block, origins = contact_persistence(*run.contacts, run.atom_blocks)
        return {"p_contact_block": block, "p_contact_origins_block": origins,
                "p_contact_again": contact_persistence(*run.contacts, returns=True)[0]}

    def streamed(self, run: StreamedRun) -> dict:
        runs, T = run.contact_runs, run.n_frames
        n_blocks = runs.present.shape[0]
        cum = np.concatenate([np.zeros((n_blocks, 1), np.int64),
                              np.cumsum(runs.present, axis=1)], axis=1)
        origins = cum[:, T - run.lags]
        at_origin = run.contact_pairs.at_origin
        with np.errstate(divide="ignore", invalid="ignore"):
            block = np.where(origins > 0, runs.counts()[:, run.lags] / origins, np.nan)
            again = run.contact_pairs.again / np.where(at_origin > 0, at_origin, np.nan)
        return {"p_contact_block": block, "p_contact_origins_block": origins,
                "p_contact_again": again}


# The order is that of the relaxation times in the summary and the figures.
OBSERVABLES: tuple[Observable, ...] = (ContactPersistence(), VoronoiPersistence(),
                                       SelfOverlap(), TRANSLATIONAL_MSD, ROTATIONAL_MSD)
# Every sum the banded pass makes over frame pairs: the pairs counted, then the
# observables' in their order (the names traj.nc's stored sums carry on a period grid).
PAIR_SUMS: dict[str, PairSum] = {"origins": PairSum("lag", np.int64),
                                 **{name: spec for obs in OBSERVABLES
                                    for name, spec in obs.pair_sums.items()}}
RELAXATION_RULES: tuple[RelaxationTime, ...] = tuple(obs.tau for obs in OBSERVABLES
                                                     if obs.tau is not None)


def with_curves(made: dict) -> dict:
    """The variables the observables ``made`` (the ``exact`` or ``streamed`` dicts of
    every observable merged, with ``n_mobile_block``), each curve added as the mean of
    its block curves weighted by its ``weights``, before its block curves."""
    out = {}
    for obs in OBSERVABLES:
        block = made[f"{obs.name}_block"]
        out[obs.name] = statistics.block_means(np.ones((1, len(block))), block,
                                               made[obs.weights])[0]
        out[f"{obs.name}_block"] = block
    return {**out, **{name: value for name, value in made.items() if name not in out}}
