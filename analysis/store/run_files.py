"""A run's store files from its chunks' dumps: traj.nc and cycle_contacts.nc of its
first ``cycles`` cycles, which frames traj.nc keeps on a period grid, and the rule
that period follows. What the store rules write and a self-extending run's assessment
stores alike (analysis.dynamics.extension)."""

import numpy as np

from analysis.common import data_file
from analysis.store import netcdf


def check_period(period: int) -> None:
    if period < 1 or period & (period - 1):
        raise ValueError(f"the origin period must be a power of 2, got {period}")


def frames_on_period_grid(n_frames: int, period: int = 1) -> np.ndarray:
    """(n_frames,) bool: the frames a pass over a trajectory stored on the grid of
    ``period`` pairs, the multiples of ``period``. The lags of stride ``period`` or
    more take origins that their stride divides and reach frames that it divides;
    every other pair the store sums while it reads every frame
    (analysis.dynamics.grid_store)."""
    check_period(period)
    return np.arange(n_frames) % period == 0


def frames_kept(cycles: int, transient: int, window: tuple[int, int],
                period: int) -> np.ndarray:
    """(kept cycles,) bool: the frames a store on the grid of ``period`` keeps of a run's
    first ``cycles`` cycles: the multiples of ``period``, which the dynamics pass pairs
    (``frames_on_period_grid``), the measurement window's and its end (``window``
    [w0, w1) in cycles: constraints, D2min and the snapshots read them), and the last
    (where an extension of the run goes on from)."""
    kept = np.arange(transient, cycles + 1)
    w0, w1 = window
    keep = frames_on_period_grid(kept.size, period) | ((kept >= w0) & (kept <= w1))
    keep[-1:] = True
    return keep


def store_traj(out, initial, strobe, spec, engine, cycles: int, attrs: dict,
               encoding: netcdf.TrajEncoding = netcdf.AMBER,
               sparse: netcdf.SparseTraj | None = None) -> None:
    """traj.nc of a run's first ``cycles`` cycles from its chunks' stroboscopic dumps
    (``strobe``: an ``analysis.store.one_copy.Sources``), the dump columns those of the
    engine adapter ``engine``; every frame, or with ``sparse`` those of its grid
    (``analysis.dynamics.grid_store.sparse_traj``)."""
    netcdf.write_traj(out, initial, strobe.dumps, static_columns=engine.STATIC_COLUMNS,
                      strobe_columns=engine.STROBE_COLUMNS,
                      steps_per_cycle=spec.steps.per_cycle, transient=spec.transient_cycles,
                      cycles=cycles, period=spec.period, attrs=attrs, head=strobe.head,
                      encoding=encoding, sparse=sparse)


def store_cycle_contacts(out, records, spec, engine, cycles: int, data, attrs: dict,
                         forces: str = "all") -> None:
    """cycle_contacts.nc of a run's first ``cycles`` cycles from its chunks' contact
    records (a Sources; ``data``: the run's scene data file, for the atom count); as
    store_traj. ``forces`` (config sampling.cycle_forces): the frames that keep them,
    all or the measurement window's."""
    w0, w1 = spec.window  # its frames at both ends of its cycles, as frame indices
    window_frames = range(w0 - spec.transient_cycles, w1 - spec.transient_cycles + 1)
    netcdf.write_cycle_contacts(out, records.dumps, columns=engine.CYCLE_CONTACT_COLUMNS,
                                steps_per_cycle=spec.steps.per_cycle,
                                transient=spec.transient_cycles, cycles=cycles,
                                n_atoms=data_file.atom_count(data), attrs=attrs,
                                head=records.head,
                                force_frames=window_frames if forces == "window" else None)
