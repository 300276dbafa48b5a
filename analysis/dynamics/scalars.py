"""The scalars of a run's dynamics (summary.json): the long-time slopes, the MSDs at
one cycle, the late TMSD beside the cage size, each observable's relaxation time
(``observables.OBSERVABLES``, their ``tau``), and the aging test; from a
dynamics.nc of either pass, with cluster-bootstrap intervals."""

import numpy as np
import xarray as xr

from analysis.common import statistics
from analysis.dynamics import aging, outputs
from analysis.dynamics.correlations import CAGE, SLOPE_DECADES
from analysis.dynamics.observables import OBSERVABLES


def dynamics_scalars(dyn: xr.Dataset, *, decades: float = SLOPE_DECADES, cage: float = CAGE,
                     n_boot: int = statistics.N_BOOT, seed: int = 0) -> dict:
    """The run's dynamics scalars from a ``dynamics_dataset``: those declared in
    ``outputs.SCALARS`` (outputs.md) and ``outputs.EXTRA_SCALARS``.

    - ``tmsd_slope``, ``rmsd_slope`` (+ ``_lo``, ``_hi``, 95% CI): long-time slope of
      log MSD vs log t over the last ``decades`` decades of lag (config
      ``analysis.slope_decades``; ``statistics.slope_with_ci``), as the paper fits
      its last decades; extras ``<name>_slope_decades`` (decades the fit spans, fewer
      than ``decades`` for a short run), ``<name>_slope_lag_min``, ``_lag_max`` (its
      lags) and ``<name>_zero`` (True for an identically zero curve, whose slope is
      NaN).
    - ``tmsd_late``: the TMSD at the longest lag; ``tmsd_late_decompacted``: less the
      part the pack's affine compaction gives (``aging.compaction_msd`` of the wall
      height); ``tmsd_cage``: ``cage`` (cm^2), the level a caged run stays below.
    - ``quiet_fraction``: the share of quiet cycles (``aging.quiet_fraction``).
    On a period grid (attribute ``origin_period`` > 1) the series read off frames
    alone (``outputs.FRAME_READ_SERIES``) are not there at every cycle: their drifts
    and quiet_fraction are NaN and the steady test goes without them.
    - ``tmsd_1``, ``rmsd_1``: the MSDs at t = 1 (NaN for a run of one frame).
    - each observable's relaxation time (``tau_cont``, ``tau_vor``, ``tau_qs``: first
      fall of p_contact, p_voronoi, overlap to 1/e; ``tau_tmsd``: first rise of the
      TMSD to 0.1 cm^2): the first crossing of its curve's level
      (``statistics.crossing_time_with_ci``), each with ``_lo``, ``_hi`` and
      ``_censored``.
    - ``steady``, ``drift_<series>``, ``drift_<series>_se``: the aging test of
      ``aging.steady_state`` on the per-cycle series.
    Confidence intervals: cluster bootstrap over the spatial blocks, ``n_boot``
    replicates from ``seed``. Values are plain Python floats and bools (None for a
    verdict that cannot be made).
    """
    t = dyn["t"].values
    members = dyn["n_mobile_block"].values
    out = {}
    for name in ("tmsd", "rmsd"):
        fit = statistics.slope_with_ci(t, dyn[name].values, dyn[f"{name}_block"].values,
                                       members, decades=decades,
                                       zero_floor=dyn[name].attrs["zero_floor"],
                                       n_boot=n_boot, seed=seed)
        out.update({f"{name}_slope": fit["slope"], f"{name}_slope_lo": fit["lo"],
                    f"{name}_slope_hi": fit["hi"], f"{name}_slope_decades": fit["decades"],
                    f"{name}_slope_lag_min": fit["lag_min"],
                    f"{name}_slope_lag_max": fit["lag_max"], f"{name}_zero": fit["zero"]})
    out.update(_aged_scalars(dyn, members, decades, n_boot, seed))
    for name in ("tmsd", "rmsd"):
        out[f"{name}_1"] = float(dyn[name].values[1]) if t.size > 1 else float("nan")
    late = float(dyn["tmsd"].values[-1]) if t.size > 1 else float("nan")
    compaction = aging.compaction_msd(dyn["wall_height_cycle"].values, int(t[-1]))
    on_grid = int(dyn.attrs.get("origin_period", 1)) > 1   # frames of some cycles only
    out.update(tmsd_late=late, tmsd_late_decompacted=late - compaction, tmsd_cage=cage,
               quiet_fraction=float("nan") if on_grid else
               aging.quiet_fraction(dyn["moving_cycle"].values))
    for observable in (obs for obs in OBSERVABLES if obs.tau is not None):
        name, tau = observable.name, observable.tau
        res = statistics.crossing_time_with_ci(t, dyn[name].values, dyn[f"{name}_block"].values,
                                               dyn[observable.weights].values, tau.level,
                                               rising=tau.rising, n_boot=n_boot, seed=seed)
        out.update({tau.name: res["tau"], f"{tau.name}_lo": res["lo"],
                    f"{tau.name}_hi": res["hi"], f"{tau.name}_censored": res["censored"]})
    out.update(aging.steady_state(dyn["cycle"].values,
                                  {name: dyn[name].values for name in outputs.AGING_SERIES},
                                  outputs.FRAME_READ_SERIES if on_grid else ()))
    return {k: _plain(v) for k, v in out.items()}


def _aged_scalars(dyn: xr.Dataset, members, decades: float, n_boot: int, seed: int) -> dict:
    """tmsd_aged_slope (+ _lo, _hi), tmsd_aged_late and aged_from; NaN for a
    dynamics.nc from before the aged TMSD was measured, or a run too short for it."""
    nan = float("nan")
    out = dict(tmsd_aged_slope=nan, tmsd_aged_slope_lo=nan, tmsd_aged_slope_hi=nan,
               tmsd_aged_late=nan, aged_from=float(dyn.attrs.get("aged_from", nan)))
    if "tmsd_aged" not in dyn or dyn.sizes["aged_t"] < 3:
        return out
    fit = statistics.slope_with_ci(dyn["aged_t"].values, dyn["tmsd_aged"].values,
                                   dyn["tmsd_aged_block"].values, members, decades=decades,
                                   zero_floor=dyn["tmsd_aged"].attrs["zero_floor"],
                                   n_boot=n_boot, seed=seed)
    out.update(tmsd_aged_slope=fit["slope"], tmsd_aged_slope_lo=fit["lo"],
               tmsd_aged_slope_hi=fit["hi"], tmsd_aged_late=float(dyn["tmsd_aged"].values[-1]))
    return out


def _plain(value):
    """A JSON-ready scalar: bool, None or float."""
    if value is None or isinstance(value, (bool, np.bool_)):
        return value if value is None else bool(value)
    return float(value)
