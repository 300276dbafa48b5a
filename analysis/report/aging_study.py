"""The aging-and-size study's measurements (docs/studies/aging-size/): what each run of
an arm says of its age, read off its dynamics.nc, constraints.nc and summary.csv row,
and the verdicts the study draws from them.

Per run (``run_row``): the late-lag TMSD slope, all-origin and of the aged pack, and
the relaxation times with their intervals (summary.csv); the mean one-cycle TMSD in age bins (``AGE_BINS``); the share
of quiet cycles early and late; the longest stretch of cycles whose one-cycle TMSD
stays below ``STUCK_TMSD`` (a pack stuck in a reversible cycle); the aging test over
the cycles from ``settled_from`` on (``aging.drift`` of the log one-cycle TMSD and of
the moving fraction); and the top wall's drift.

The verdicts (``verdicts``), each with the numbers that decide it:

- **aging**: every run of the long mu = 0 arm is steady from ``SETTLED_FROM`` on and its
  late slope is at least ``DIFFUSIVE_SLOPE``;
- **size**: a run of the small pack is stuck (``STUCK_CYCLES`` cycles or more below
  ``STUCK_TMSD``) while no run of the large one is;
- **rate**: the paper-rate run's mean one-cycle TMSD, in each age bin both have, lies
  in the 95 % prediction interval of the small-pack seeds' (log10, Student t over the
  seeds: mean -+ t_{n-1} s sqrt(1 + 1/n)), where a further seed of theirs would lie;
- **glass zone**: every run of the mu = 0.05 arm is caged (``tables.caged`` per run).
"""

import numpy as np
import pandas as pd
from scipy import stats

from analysis.common.statistics import crossing_time
from analysis.dynamics import aging
from analysis.dynamics.correlations import contact_persistence
from analysis.report.tables import caged

AGE_BINS = ((10, 100), (100, 300), (300, 800), (800, 1500), (1500, 3000))
STUCK_TMSD = 1e-4       # cm^2: a cycle whose disks move about 0.01 d_s rms
STUCK_CYCLES = 100
SETTLED_FROM = 1000
DIFFUSIVE_SLOPE = 0.9


def longest_below(values: np.ndarray, level: float) -> int:
    """The longest run of consecutive entries below ``level`` (NaN breaks a run)."""
    below = np.concatenate([[False], np.asarray(values, dtype=float) < level, [False]])
    edges = np.flatnonzero(np.diff(below.astype(np.int8)))
    return int((edges[1::2] - edges[0::2]).max()) if edges.size else 0


def in_bins(cycle: np.ndarray, values: np.ndarray, bins=AGE_BINS) -> dict:
    """{"c0-c1": mean of the finite values at cycles c0 <= cycle < c1} for each bin the
    run reaches; NaN where it has no value there."""
    cycle, values = np.asarray(cycle, float), np.asarray(values, float)
    out = {}
    for c0, c1 in bins:
        keep = (cycle >= c0) & (cycle < c1) & np.isfinite(values)
        out[f"{c0}-{c1}"] = float(values[keep].mean()) if keep.any() else float("nan")
    return out


def settled(cycle: np.ndarray, tmsd_cycle: np.ndarray, moving: np.ndarray,
            start: int = SETTLED_FROM) -> dict:
    """The aging test of ``aging.drift`` over the cycles from ``start`` on: the drift
    of log10 of the one-cycle TMSD (a mobility that decays by a factor shows at any
    level) and of the moving fraction, each with its standard error; ``steady_late``
    True when both are within ``aging.T_LIMIT`` standard errors, None when the run
    does not reach ``start`` by ``aging.BLOCKS`` cycles."""
    cycle = np.asarray(cycle, float)
    late = cycle >= start
    with np.errstate(divide="ignore", invalid="ignore"):
        log_tmsd = np.log10(np.where(np.asarray(tmsd_cycle) > 0, tmsd_cycle, np.nan))
    out, verdicts = {}, []
    for name, series in (("log_tmsd", log_tmsd), ("moving", np.asarray(moving, float))):
        d, se = aging.drift(cycle[late], series[late])
        out[f"late_drift_{name}"], out[f"late_drift_{name}_se"] = d, se
        verdicts.append(None if np.isnan(d) else abs(d) <= aging.T_LIMIT * se)
    out["steady_late"] = None if None in verdicts else bool(all(verdicts))
    return out


# How a contact's constraints over a cycle become C-bar^ij: the cycle average (the
# project's reading, physics.md), or counted whole when the contact is present at
# every sample, at half of them or more, or at any (at mu = 0 a contact is one normal
# constraint, so C-bar^ij is the fraction of the cycle's samples it is present at).
CBAR_DEFINITIONS = {"average": None, "throughout": 1.0, "majority": 0.5, "any": 0.0}


def cbar_particle_as(constraints, definition: str) -> np.ndarray:
    """C-bar^i = sum_j C-bar^ij of every mobile disk that touches another in a window
    cycle, per (cycle, disk), flattened, with C-bar^ij read as ``definition``
    (``CBAR_DEFINITIONS``): from a constraints.nc's per-contact ``cbar`` (dims
    contact; ``i``, ``j``, ``cycle``). A contact counts for both its disks."""
    threshold = CBAR_DEFINITIONS[definition]
    cbar = np.asarray(constraints["cbar"].values, dtype=np.float64)
    if threshold is not None:
        # a full cycle's fraction is 1 up to the reduction's round-off
        cbar = (cbar >= threshold - 1e-9 if threshold > 0 else cbar > 0).astype(np.float64)
    cycles, k = np.unique(constraints["cycle"].values, return_inverse=True)
    n_atoms = constraints.sizes["atom"]
    # each contact's two (cycle, disk) slots, i's then j's
    slots = np.concatenate([k * n_atoms + constraints[disk].values.astype(np.int64)
                            for disk in ("i", "j")])
    per = np.bincount(slots, weights=np.tile(cbar, 2), minlength=cycles.size * n_atoms)
    touched = np.bincount(slots, minlength=per.size) > 0
    return per[touched]


def integer_peaks(values: np.ndarray, count: int = 2) -> list[tuple[int, float]]:
    """The ``count`` most frequent integers of ``values`` (rounded) with their shares,
    most frequent first: where a PDF of C-bar^i peaks when it is integer-valued."""
    found, counts = np.unique(np.rint(values).astype(np.int64), return_counts=True)
    order = np.argsort(-counts, kind="stable")[:count]
    return [(int(found[o]), float(counts[o] / counts.sum())) for o in order]


# Windows of kept cycles (frame indices) over which tau_cont is measured anew: does a
# run's relaxation time depend on the age of the pack it is measured in?
AGE_WINDOW = 400
AGE_WINDOW_STARTS = (0, 400, 1000, 1800, 2590)


def tau_cont_by_age(contacts, mobile: np.ndarray, n_frames: int, starts=AGE_WINDOW_STARTS,
                    width: int = AGE_WINDOW) -> list[dict]:
    """tau_cont measured within each window of ``width`` kept cycles starting at frame
    ``starts`` that the run's ``n_frames`` hold, and in its last ``width`` cycles where
    those start more than half a window after the last of them (so that a run ending
    between two starts, as N = 4000's 800 cycles do, shows its oldest pack too):
    contact persistence (``correlations.contact_persistence``, survival, origins inside
    the window only) of the mobile-mobile contacts of ``contacts`` (a
    cycle_contacts.nc: ``i``, ``j``, ``frame``), its 1/e crossing, censored at
    width - 1, and P_cont at lag 100 (NaN in a window of 100 or fewer)."""
    i, j, frame = (np.asarray(contacts[v].values, dtype=np.int64) for v in ("i", "j", "frame"))
    between = mobile[i] & mobile[j]
    i, j, frame = i[between], j[between], frame[between]
    windows = [start for start in starts if start + width <= n_frames]
    if n_frames >= width and (not windows or n_frames - width - windows[-1] > width / 2):
        windows.append(n_frames - width)
    rows = []
    for start in windows:
        inside = (frame >= start) & (frame < start + width)
        survival, _ = contact_persistence(i[inside], j[inside], frame[inside] - start, width)
        tau, censored = crossing_time(np.arange(width), survival, np.exp(-1.0))
        rows.append({"first_frame": start, "tau_cont": float(tau),
                     "censored": bool(censored),
                     "p_contact_100": float(survival[100]) if width > 100 else np.nan})
    return rows


def run_row(arm: str, summary_row: pd.Series, dyn) -> dict:
    """The study's row of one run: its arm, mu, seed, N, the summary's slope and taus
    with their intervals, and what ``dyn`` (its dynamics.nc) says of its age."""
    cycle = dyn["cycle"].values
    tmsd = dyn["tmsd_cycle"].values
    moving = dyn["moving_cycle"].values
    row = {"arm": arm, "mu": float(summary_row["mu"]), "seed": int(summary_row["seed"]),
           "cycles": int(summary_row["cycles"]), "n_mobile": int(dyn.attrs["n_mobile"])}
    for name in ("tmsd_slope", "tau_cont", "tau_tmsd"):
        for suffix in ("", "_lo", "_hi"):
            row[name + suffix] = float(summary_row[name + suffix])
    # the aged pack, which tables.caged reads (NaN in a summary from before it)
    for name in ("tmsd_aged_slope", "tmsd_aged_slope_lo", "tmsd_aged_slope_hi",
                 "tmsd_aged_late"):
        row[name] = float(summary_row.get(name, np.nan))
    for name in ("tau_cont_censored", "tau_tmsd_censored"):
        row[name] = bool(summary_row[name])
    for name in ("tmsd_1", "tmsd_late", "tmsd_cage", "eta_break", "cbar",
                 "quiet_fraction", "drift_wall_height_cycle", "drift_wall_height_cycle_se"):
        row[name] = float(summary_row[name])
    row.update({f"tmsd_cycle_{k}": v for k, v in in_bins(cycle, tmsd).items()})
    row.update({f"quiet_{k}": v for k, v in
                in_bins(cycle, np.where(np.isfinite(moving),
                                        moving < aging.QUIET_MOVING, np.nan)).items()})
    row["longest_still"] = longest_below(tmsd, STUCK_TMSD)
    row.update(settled(cycle, tmsd, moving))
    row["caged"] = bool(caged(pd.DataFrame([row]))[0])
    return row


def verdicts(table: pd.DataFrame, *, long_arm: str, small: str, large: str, rate: str,
             zone: str) -> pd.DataFrame:
    """One row per question (``question``, ``verdict``, ``numbers``) from the study's
    table of runs (``run_row``), the arms named by their roles."""
    rows = [_aging(table[table.arm == long_arm]),
            _size(table[table.arm == small], table[table.arm == large]),
            _rate(table[table.arm == small], table[table.arm == rate]),
            _zone(table[table.arm == zone])]
    return pd.DataFrame(rows, columns=["question", "verdict", "numbers"])


def _fmt(x) -> str:
    return "nan" if not np.isfinite(x) else f"{x:.3g}"


def _seeds(runs: pd.DataFrame, column: str) -> str:
    return ", ".join(f"seed {s}: {_fmt(v)}" for s, v in zip(runs.seed, runs[column]))


def _aging(runs: pd.DataFrame) -> tuple:
    question = (f"aging: steady from cycle {SETTLED_FROM} on, late slope >= "
                f"{DIFFUSIVE_SLOPE}")
    if runs.empty or runs.steady_late.isna().any():
        return question, "not enough data", f"{len(runs)} runs reach cycle {SETTLED_FROM}"
    steady = bool(runs.steady_late.all())
    diffusive = bool((runs.tmsd_slope >= DIFFUSIVE_SLOPE).all())
    verdict = ("settles" if steady and diffusive else
               "settles, sub-diffusive" if steady else "still ages")
    numbers = (f"late slope {_seeds(runs, 'tmsd_slope')}; drift of log10 one-cycle "
               f"TMSD from cycle {SETTLED_FROM}: {_seeds(runs, 'late_drift_log_tmsd')} "
               f"(se {_seeds(runs, 'late_drift_log_tmsd_se')}); steady: "
               f"{', '.join(str(v) for v in runs.steady_late)}")
    return question, verdict, numbers


def _size(small: pd.DataFrame, large: pd.DataFrame) -> tuple:
    question = (f"size: an N = 1000 seed stuck ({STUCK_CYCLES}+ cycles below "
                f"{STUCK_TMSD:g} cm^2) where N = 4000 is not")
    if small.empty or large.empty:
        return question, "not enough data", f"{len(small)} small, {len(large)} large runs"
    stuck_small = (small.longest_still >= STUCK_CYCLES).any()
    stuck_large = (large.longest_still >= STUCK_CYCLES).any()
    verdict = ("small packs get stuck, large ones do not" if stuck_small and not stuck_large
               else "both get stuck" if stuck_small else
               "only the large pack gets stuck" if stuck_large else "neither gets stuck")
    numbers = (f"longest still stretch (cycles): N = 1000 {_seeds(small, 'longest_still')}; "
               f"N = 4000 {_seeds(large, 'longest_still')} (runs of "
               f"{int(small.cycles.max())} and {int(large.cycles.max())} cycles)")
    return question, verdict, numbers


def _rate(small: pd.DataFrame, paper_rate: pd.DataFrame) -> tuple:
    question = "rate: the paper-rate run inside the N = 1000 seeds' scatter at equal age"
    bins = [f"tmsd_cycle_{c0}-{c1}" for c0, c1 in AGE_BINS]
    if len(small) < 2 or paper_rate.empty:
        return question, "not enough data", f"{len(small)} and {len(paper_rate)} runs"
    got = paper_rate.iloc[0]
    checks, parts = [], []
    for b in bins:
        values = np.log10(small[b].to_numpy(float))
        if not np.isfinite(got[b]) or not np.isfinite(values).all():
            continue
        n = values.size
        half = stats.t.ppf(0.975, n - 1) * values.std(ddof=1) * np.sqrt(1 + 1 / n)
        lo, hi = 10 ** (values.mean() - half), 10 ** (values.mean() + half)
        checks.append(lo <= got[b] <= hi)
        parts.append(f"cycles {b[11:]}: {_fmt(got[b])} against {_fmt(lo)}..{_fmt(hi)}")
    if not checks:
        return question, "not enough data", "no age bin in common"
    verdict = "inside" if all(checks) else "outside"
    return question, verdict, ("mean one-cycle TMSD (cm^2) against the seeds' 95 % "
                               "prediction interval: " + "; ".join(parts))


def _zone(runs: pd.DataFrame) -> tuple:
    question = "glass zone: every mu = 0.05 seed caged once aged"
    if runs.empty:
        return question, "not enough data", "no run"
    verdict = "cages" if runs.caged.all() else "some seeds creep" if runs.caged.any() \
        else "does not cage"
    numbers = (f"aged pack's late slope upper bound {_seeds(runs, 'tmsd_aged_slope_hi')}; "
               f"its late TMSD (cm^2) {_seeds(runs, 'tmsd_aged_late')} against the cage "
               f"{_fmt(runs.tmsd_cage.max())} (all origins: slope upper bound "
               f"{_seeds(runs, 'tmsd_slope_hi')})")
    return question, verdict, numbers
