"""The per-mu view of a scene's summary that the claims, the fits and the figures
share: one row per mu, its columns as floats or flags, and the glass zone.

The zone is read run by run: each run is caged or not on its own (``caged``), and a
mu is in the zone when every run of it is (``in_zone``, the count ``n_caged`` beside
``n_runs``). Seeds are independent samples of one pack; a per-mu interval over two or
three of them that disagree in slope by 0.2 reaches past any threshold, so it could
not decide a zone that each seed shows (docs/model-choices.md, "The glass zone, run by
run")."""

import numpy as np
import pandas as pd

from analysis.common.statistics import aggregate_by_mu

GLASS_SLOPE = 0.2  # the glass zone: upper 95% bound of the long-time TMSD slope below this


def per_mu(table: pd.DataFrame, caged_runs: np.ndarray | None = None) -> pd.DataFrame:
    """One row per mu, sorted: ``table`` itself if it is already aggregated (has
    ``n_runs``), else ``aggregate_by_mu(table)`` with ``n_caged``, the number of its
    runs that are caged, after ``n_runs``. ``caged_runs`` (one flag per row of
    ``table``) is another reading of the runs to count, an independent check's;
    ``caged(table)`` by default."""
    if table.empty:
        return pd.DataFrame({"mu": []})
    if "n_runs" in table.columns:
        agg = table
    else:
        agg = aggregate_by_mu(table)
        flags = caged(table) if caged_runs is None else np.asarray(caged_runs, dtype=bool)
        counts = pd.Series(flags, index=table.index).groupby(table["mu"]).sum()
        agg.insert(agg.columns.get_loc("n_runs") + 1, "n_caged",
                   counts.reindex(agg["mu"]).to_numpy(dtype=int))
    return agg.sort_values("mu", kind="stable").reset_index(drop=True)


def column(agg: pd.DataFrame, name: str) -> np.ndarray:
    """A column as floats, all NaN if the table lacks it."""
    if name not in agg.columns:
        return np.full(len(agg), np.nan)
    return pd.to_numeric(agg[name], errors="coerce").to_numpy(dtype=float)


def flag(agg: pd.DataFrame, name: str) -> np.ndarray:
    """A boolean column, all False if the table lacks it."""
    if name not in agg.columns:
        return np.zeros(len(agg), dtype=bool)
    return agg[name].fillna(False).astype(bool).to_numpy()


def caged(agg: pd.DataFrame, threshold: float = GLASS_SLOPE) -> np.ndarray:
    """(n_rows,) bool: the rows (runs, or mu of an aggregate) whose pack is caged.
    Both parts hold: the late TMSD slope
    is near 0, the upper end of its 95% interval (the slope itself where a run gives
    none) below ``threshold``, and the disks stay in their cages, the late TMSD
    (``tmsd_late``) below the cage size squared (``tmsd_cage``, config
    analysis.cage_size): a slow creep far past the cage has a small slope too. A
    summary from before tmsd_late was measured is judged by the slope alone.

    Both are read off the aged pack, the TMSD from origins in the second half of the
    kept cycles (``tmsd_aged_*``), where it was measured: the all-origin TMSD's
    longest lags start at the youngest origins only, and a run that flares up early
    and freezes later reads as diffusive there (docs/model-choices.md)."""
    aged = np.isfinite(column(agg, "tmsd_aged_slope"))
    name = lambda key: np.where(aged, column(agg, f"tmsd_aged_{key}"),
                                column(agg, f"tmsd_{key}"))
    slope, hi = name("slope"), name("slope_hi")
    bound = np.where(np.isfinite(hi), hi, slope)
    late, cage = name("late"), column(agg, "tmsd_cage")
    in_cage = ~np.isfinite(cage) | (late < cage)
    return np.isfinite(bound) & (bound < threshold) & in_cage


def in_zone(agg: pd.DataFrame) -> np.ndarray:
    """(n_mu,) bool: the mu of the glass zone, those where every run is caged
    (``n_caged`` == ``n_runs``, both of ``per_mu``). An aggregate without
    ``n_caged`` (written before it was counted) is judged by its per-mu row."""
    if "n_caged" not in agg.columns:
        return caged(agg)
    n_runs = column(agg, "n_runs")
    return (n_runs > 0) & (column(agg, "n_caged") == n_runs)


def glass_zone(agg: pd.DataFrame):
    """(mu_min, mu_max) of the glass zone, the smallest and largest mu of ``in_zone``,
    or None if there is none. ``agg`` is one row per mu (``per_mu``)."""
    mu, glassy = column(agg, "mu"), in_zone(agg)
    if not glassy.any():
        return None
    return float(mu[glassy].min()), float(mu[glassy].max())
