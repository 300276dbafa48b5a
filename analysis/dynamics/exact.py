"""The exact pass: every observable of ``observables.OBSERVABLES`` on every lag and
every time origin, from a run held whole in memory (``streaming`` is the pass for a
run that is not)."""

import numpy as np
import xarray as xr

from analysis.common.declarations import variables
from analysis.dynamics import aging, outputs
from analysis.dynamics.correlations import (BLOCK_GRID, OVERLAP_A, check_one_cycle_apart,
                                            spatial_blocks)
from analysis.dynamics.observables import OBSERVABLES, ExactRun, with_curves


def dynamics_dataset(traj: xr.Dataset, cycle_contacts: xr.Dataset,
                     overlap_a: float = OVERLAP_A, *, block_grid: int = BLOCK_GRID) -> xr.Dataset:
    """All time-correlation functions of one run: the content of ``dynamics.nc``.

    ``traj`` is a ``traj.nc`` Dataset (stroboscopic frames at consecutive integer
    cycles), ``cycle_contacts`` the ``cycle_contacts.nc`` one. Dimension ``t``: integer
    lags in cycles. Each observable's ``exact`` makes its variables (``tmsd`` and
    ``rmsd`` of the mobile disks' unwrapped positions and integrated rotations,
    ``overlap`` and ``chi4`` at threshold ``overlap_a`` cm, the survival functions
    ``p_voronoi`` (walls as generators) and ``p_contact`` (contacts between two mobile
    disks: the walls are a boundary driven by the protocol, not part of the pack's
    contact network, the convention of the coordination number Z too) with their
    "present again" readings), each curve beside its per-block curves
    ``<name>_block`` on dimension ``block`` and their weights (``n_mobile_block``,
    ``p_contact_origins_block``), from which ``scalars.dynamics_scalars`` bootstraps
    confidence intervals; blocks are ``spatial_blocks`` of the first frame on a
    ``block_grid`` square grid. Beside them the aging test's per-cycle series
    (``aging.cycle_series``). Dims, units and long names: ``outputs.DYNAMICS_NC``.
    """
    time = np.asarray(traj["time"].values, dtype=np.float64)
    check_one_cycle_apart(time)
    mobile = np.asarray(traj["wall"].values) == 0
    xy = traj["coordinates"].values[:, :, :2]      # 2D: z = 0; a view, all atoms
    x = xy[:, mobile]                              # a copy, in the stored precision
    T, n_mobile = x.shape[:2]
    blocks = spatial_blocks(x[0], block_grid)
    n_blocks = int(blocks.max()) + 1
    atom_blocks = np.zeros(mobile.size, dtype=np.int64)
    atom_blocks[mobile] = blocks
    ci, cj = (cycle_contacts[v].values.astype(np.int64) for v in ("i", "j"))
    between_mobile = mobile[ci] & mobile[cj]
    contacts = (ci[between_mobile], cj[between_mobile],
                cycle_contacts["frame"].values[between_mobile], T)
    run = ExactRun(x, traj["rotation"].values[:, mobile], xy, traj["radius"].values, mobile,
                   blocks, atom_blocks, contacts, overlap_a)

    made = {"n_mobile_block": np.bincount(blocks, minlength=n_blocks)}
    attributes = {}
    for observable in OBSERVABLES:
        made.update(observable.exact(run))
        attributes.update(observable.exact_attributes(run))
    values = with_curves(made)
    walls = aging.wall_rows(traj["type"].values, traj["type"].attrs["flag_values"],
                            traj["type"].attrs["flag_meanings"])
    values.update(aging.cycle_series(xy, traj["radius"].values, ~mobile, walls,
                                     *contacts[:3]))
    attrs = {k: traj.attrs[k] for k in ("mu", "seed", "scene") if k in traj.attrs}
    attrs.update(n_mobile=n_mobile, overlap_a=overlap_a, block_grid=block_grid,
                 first_cycle=float(time[0]) if time.size else float("nan"))
    coords = {"t": np.arange(T), "block": np.arange(n_blocks), "cycle": time}
    return xr.Dataset(variables(outputs.DYNAMICS_NC, values, attributes, overlap_a=overlap_a),
                      coords=variables(outputs.DYNAMICS_NC, coords), attrs=attrs)
