"""The per-mu view of a scene's summary that the claims, the fits and the figures
share: one row per mu, its columns as floats or flags, and the glass zone."""

import numpy as np
import pandas as pd

from analysis.common.statistics import aggregate_by_mu

GLASS_SLOPE = 0.2  # the glass zone: upper 95% bound of the long-time TMSD slope below this


def per_mu(table: pd.DataFrame) -> pd.DataFrame:
    """One row per mu, sorted: ``table`` itself if it is already aggregated (has
    ``n_runs``), else ``aggregate_by_mu(table)``."""
    if table.empty:
        return pd.DataFrame({"mu": []})
    agg = table if "n_runs" in table.columns else aggregate_by_mu(table)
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
    """(n_mu,) bool: the mu whose pack is caged. Both parts hold: the late TMSD slope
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


def glass_zone(agg: pd.DataFrame, threshold: float = GLASS_SLOPE):
    """(mu_min, mu_max) of the glass zone, the smallest and largest caged mu
    (``caged``), or None if no mu is caged. ``agg`` is one row per mu."""
    mu, glassy = column(agg, "mu"), caged(agg, threshold)
    if not glassy.any():
        return None
    return float(mu[glassy].min()), float(mu[glassy].max())
