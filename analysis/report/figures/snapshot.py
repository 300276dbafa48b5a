"""What a map of one run needs (``map_snapshot``), read lazily from its files so that
memory stays that of one frame."""

import numpy as np
import xarray as xr

QUARTER = 0.25        # maximal strain gamma0 is a quarter cycle after gamma = 0
_NO_CONTACTS = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))


def map_snapshot(traj: xr.Dataset, constraints: xr.Dataset | None = None,
                 d2min: xr.Dataset | None = None, cycle_contacts: xr.Dataset | None = None,
                 traj_quarter: xr.Dataset | None = None,
                 contact_samples: xr.Dataset | None = None) -> xr.Dataset:
    """What a map of one run needs, read lazily from its files (any but traj.nc may
    be None): positions at the D2min reference frame (``reference_frame`` attribute
    of d2min.nc, else the frame at the first window cycle) and, from traj_quarter.nc,
    a quarter cycle later; radius, wall; D2min after one cycle and at maximal strain;
    the C-bar^ij of the window cycle that starts closest to that frame; |Fn| of the
    contacts at that frame (cycle_contacts.nc, gamma = 0) and a quarter cycle later
    (contacts.nc, gamma = gamma0, if kept). Contacts between mobile disks only.
    Records are found by bisection on their sorted frame / cycle / sample columns, so
    memory stays that of one frame. Returns a Dataset on dims atom, cbar_contact,
    fn_contact, fnq_contact."""
    times = np.asarray(traj["time"].values, dtype=float)
    frame = _reference_frame(times, constraints, d2min)
    t_ref = float(times[frame])
    xy = np.asarray(traj["coordinates"][frame, :, :2].values, dtype=float)
    wall = np.asarray(traj["wall"].values).astype(bool)
    mobile = ~wall
    attrs = {"mu": float(traj.attrs.get("mu", np.nan)), "frame": frame, "time": t_ref}
    data = {"x": ("atom", xy[:, 0]), "y": ("atom", xy[:, 1]),
            "radius": ("atom", np.asarray(traj["radius"].values, dtype=float)),
            "wall": ("atom", wall)}
    nan = np.full(xy.shape[0], np.nan)
    (xq, yq), found = _quarter_positions(traj_quarter, t_ref, nan)
    attrs.update(found)
    data["xq"], data["yq"] = ("atom", xq), ("atom", yq)
    for name in ("d2min_cycle", "d2min_quarter"):
        values = d2min[name].values if d2min is not None and name in d2min else nan
        data[name] = ("atom", np.asarray(values, dtype=float))
    cbar, found = _cbar_contacts(constraints, t_ref, mobile)
    attrs.update(found)
    fn = _frame_contacts(cycle_contacts, frame, mobile)
    fnq, found = _quarter_contacts(contact_samples, t_ref, mobile)
    attrs.update(found)
    for prefix, dim, (ci, cj, value), name in (
            ("cbar", "cbar_contact", cbar, "cbar"), ("fn", "fn_contact", fn, "fn"),
            ("fnq", "fnq_contact", fnq, "fnq")):
        data[f"{prefix}_i"], data[f"{prefix}_j"] = (dim, ci), (dim, cj)
        data[name] = (dim, value)
    return xr.Dataset(data, attrs=attrs)


def _reference_frame(times, constraints, d2min) -> int:
    """D2min's reference frame, else the frame at the first window cycle, else 0."""
    if d2min is not None and "reference_frame" in d2min.attrs:
        return int(d2min.attrs["reference_frame"])
    if constraints is not None and constraints.sizes.get("cycle_start", 0):
        first = float(constraints["cycle_start"].values[0])
        return int(np.argmin(np.abs(times - first)))
    return 0


def _quarter_positions(traj_quarter, t_ref: float, nan):
    """((x, y) a quarter cycle after ``t_ref``, {"quarter_time": its time}); (nan,
    nan) and no attribute when traj_quarter.nc has no frame within 0.1 cycle of it."""
    if traj_quarter is None or not traj_quarter.sizes.get("frame", 0):
        return (nan, nan), {}
    q_times = np.asarray(traj_quarter["time"].values, dtype=float)
    k = int(np.argmin(np.abs(q_times - (t_ref + QUARTER))))
    if not abs(q_times[k] - (t_ref + QUARTER)) < 0.1:
        return (nan, nan), {}
    q = np.asarray(traj_quarter["coordinates"][k, :, :2].values, dtype=float)
    return (q[:, 0], q[:, 1]), {"quarter_time": float(q_times[k])}


def _cbar_contacts(constraints, t_ref: float, mobile):
    """((i, j, C-bar^ij) of the window cycle starting closest to ``t_ref``,
    {"cbar_cycle": its start})."""
    if constraints is None or not constraints.sizes.get("cycle_start", 0) \
            or not constraints.sizes.get("contact", 0):
        return _NO_CONTACTS, {}
    starts = np.asarray(constraints["cycle_start"].values, dtype=float)
    cycle = float(starts[np.argmin(np.abs(starts - t_ref))])
    rows = sorted_slice(constraints["cycle"], cycle - 1e-6, cycle + 1e-6)
    return _contacts_between(constraints, rows, mobile, "cbar"), {"cbar_cycle": cycle}


def _frame_contacts(cycle_contacts, frame: int, mobile):
    """(i, j, |Fn|) of the contacts at ``frame`` (gamma = 0)."""
    if cycle_contacts is None or not cycle_contacts.sizes.get("record", 0):
        return _NO_CONTACTS
    rows = sorted_slice(cycle_contacts["frame"], frame, frame)
    return _contacts_between(cycle_contacts, rows, mobile, "fn")


def _quarter_contacts(contact_samples, t_ref: float, mobile):
    """((i, j, |Fn|) of the contact sample a quarter cycle after ``t_ref``,
    {"fnq_time": its time}); none when no sample falls exactly there."""
    if contact_samples is None or not contact_samples.sizes.get("record", 0):
        return _NO_CONTACTS, {}
    s_times = np.asarray(contact_samples["cycle"].values, dtype=float)
    s = int(np.argmin(np.abs(s_times - (t_ref + QUARTER))))
    if not abs(s_times[s] - (t_ref + QUARTER)) < 1e-6:
        return _NO_CONTACTS, {}
    rows = sorted_slice(contact_samples["sample"], s, s)
    return _contacts_between(contact_samples, rows, mobile, "fn"), {"fnq_time": float(s_times[s])}


def sorted_slice(values: xr.DataArray, low: float, high: float) -> slice:
    """Records whose non-decreasing ``values`` lie in [low, high], found by bisection
    with O(log n) single-element reads: a lazily opened netCDF column is never read
    whole."""
    n = values.size

    def first(pred):
        a, b = 0, n
        while a < b:
            mid = (a + b) // 2
            if pred(float(values[mid].values)):
                b = mid
            else:
                a = mid + 1
        return a
    return slice(first(lambda v: v >= low), first(lambda v: v > high))


def _contacts_between(ds, rows: slice, mobile, force: str):
    """(i, j, ``force``) of the records ``rows`` of ``ds`` between two mobile disks."""
    i = np.asarray(ds["i"][rows].values, dtype=np.int64)
    j = np.asarray(ds["j"][rows].values, dtype=np.int64)
    keep = mobile[i] & mobile[j]
    return [i[keep], j[keep], np.asarray(ds[force][rows].values, dtype=float)[keep]]
