"""The streamed dynamics analysis (analysis.dynamics.streaming) against hand-built
cases and against the in-memory analysis: exact wherever it claims to be, within the
statistical error elsewhere."""

import math

import os

import numpy as np
import pytest
import xarray as xr

from analysis.dynamics import correlations as dy, grid_store, streaming
from analysis.dynamics.exact import dynamics_dataset
from analysis.dynamics.scalars import dynamics_scalars
from analysis.store import run_files
from test_dynamics import RNG, _grid, brownian, make_run

# Variables the streamed analysis computes exactly at every lag of its grid.
EXACT_AT_EVERY_LAG = ("p_voronoi", "p_voronoi_block", "p_contact", "p_contact_block",
                      "p_contact_origins_block", "n_mobile_block")
AGING = ("z_cycle", "phi_cycle", "tmsd_cycle", "contact_survival_cycle")
# ... and exactly below 2 m lags and within 2 m of the run's length, where every
# origin is kept.
TWO_TIME = ("tmsd", "tmsd_block", "rmsd", "rmsd_block", "overlap", "overlap_block",
            "chi4", "p_voronoi_again", "p_contact_again")


def write_files(tmp_path, traj, contacts):
    paths = tmp_path / "traj.nc", tmp_path / "cycle_contacts.nc"
    traj.to_netcdf(paths[0])
    contacts.to_netcdf(paths[1])
    return paths


def test_banded_lags_by_hand():
    lags, strides = streaming.banded_lags(100, dense=4)
    assert lags.tolist() == [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 16, 20, 24, 28,
                             32, 40, 48, 56, 64, 80, 96, 99]
    assert strides.tolist() == [1] * 8 + [2] * 4 + [4] * 4 + [8] * 4 + [16] * 3 + [2 ** 62]
    assert streaming.banded_lags(5, dense=4)[0].tolist() == [0, 1, 2, 3, 4]


@pytest.fixture(scope="module")
def walkers(tmp_path_factory):
    """400 Brownian disks over 150 frames (as test_dynamics' brownian_run), rotating
    ballistically: disk i turns by omega_i a cycle."""
    T, side = 150, 20
    x = brownian(T, side * side, 0.005, seed=11, start=_grid(side, 1.3, 2.6))
    omega = RNG(3).uniform(-0.2, 0.2, side * side)
    rotation = np.arange(T)[:, None] * omega[None, :]
    traj, contacts = make_run(x, rotation, size=30.0)
    paths = write_files(tmp_path_factory.mktemp("walkers"), traj, contacts)
    return (dynamics_dataset(traj, contacts),
            streaming.streamed_dynamics_dataset(*paths, dense=4), omega)


def test_ballistic_rotor_rmsd_is_exact_at_every_lag(walkers):
    """Every origin of a ballistic rotor gives the same RMSD, omega^2 t^2: the banded
    grid loses nothing however few origins it keeps."""
    _, banded, omega = walkers
    t = banded["t"].values
    np.testing.assert_allclose(banded["rmsd"].values, np.mean(omega ** 2) * t ** 2,
                               rtol=1e-12, atol=1e-15)


def test_brownian_tmsd_is_4dt_on_the_banded_grid(walkers):
    """TMSD = 4 D t at every lag; |dr|^2 of one walker has a relative spread of 1, so
    the mean over 400 walkers and at least one origin is within 5 / sqrt(400) = 25 %
    (5 standard errors) even at the longest lag, which has one origin; at lag 24 the
    126 frames hold 5 windows that do not overlap: within 5 / sqrt(400 x 5) = 11 %."""
    _, banded, _ = walkers
    t = banded["t"].values[1:]
    ratio = banded["tmsd"].values[1:] / (4 * 0.005 * t)
    assert np.all(np.abs(ratio - 1) < 5 / math.sqrt(400))
    assert abs(ratio[t == 24][0] - 1) < 5 / math.sqrt(400 * 5)


def test_streamed_equals_in_memory_where_exact(walkers):
    exact, banded, _ = walkers
    lags = banded["t"].values
    dense = (lags < 8) | (lags >= 150 - 8)
    assert dense.sum() == 9                      # lags 0-7 and 149
    for name in EXACT_AT_EVERY_LAG:
        np.testing.assert_array_equal(banded[name].values,
                                      exact[name].sel(t=lags).values if "t" in exact[name].dims
                                      else exact[name].values, err_msg=name)
    for name in AGING:
        np.testing.assert_allclose(banded[name].values, exact[name].values, rtol=1e-12,
                                   err_msg=name)
    for name in TWO_TIME:
        np.testing.assert_allclose(banded[name].values[..., dense],
                                   exact[name].sel(t=lags[dense]).values, rtol=1e-10,
                                   atol=1e-15, err_msg=name)


def test_streamed_within_the_statistical_error_beyond(walkers):
    """Beyond 2 m lags the banded grid averages fewer origins: the difference from
    the all-origins curve stays within 3 standard errors of the block curves."""
    exact, banded, _ = walkers
    lags = banded["t"].values
    far = lags >= 8
    for name in ("tmsd", "overlap"):
        blocks = exact[f"{name}_block"].sel(t=lags[far]).values
        se = blocks.std(axis=0, ddof=1) / math.sqrt(len(blocks))
        diff = np.abs(banded[name].values[far] - exact[name].sel(t=lags[far]).values)
        assert np.all(diff <= 3 * se + 1e-12), name


def test_short_lags_and_the_period_grid_by_hand():
    """m = 2, P = 16: lags 0-3, then 4, 6 (stride 2), 8, 12 (stride 4), 16, 24 (stride
    8) below the stride of P, the store's; 32, 48 (stride 16) and on are the pass's,
    from the multiples of 16."""
    lags, strides = streaming.short_lags(2, 16)
    assert lags.tolist() == [0, 1, 2, 3, 4, 6, 8, 12, 16, 24]
    assert strides.tolist() == [1, 1, 1, 1, 2, 2, 4, 4, 8, 8]
    assert streaming.short_lags(16, 1)[0].size == 0            # every frame: none
    assert streaming.short_lags(16, 256)[0].size == 32 + 7 * 16   # strides 1 .. 128
    assert np.flatnonzero(run_files.frames_on_period_grid(40, period=16)).tolist() == \
        [0, 16, 32]
    assert run_files.frames_on_period_grid(40, period=1).all()
    for bad in (0, 3, 48):
        with pytest.raises(ValueError, match="power of 2"):
            streaming.short_lags(16, bad)


def pairs_of(schedule: streaming.OriginSchedule, T: int) -> set:
    return {(int(o), int(schedule.lags[i])) for k in range(T)
            for i, o in zip(*schedule.due(k))}


@pytest.mark.parametrize("T", [150, 60, 20])
def test_the_parts_of_the_schedule_are_its_pairs_once_each(T):
    """m = 4, P = 16: the pairs of the store's parts (short, tail) and the pass's (long)
    are disjoint and together those of the banded rule, counted by hand: lag t of
    stride s from every origin that s divides, and from every origin within the run
    at the last 2 m lags. The pass's pairs begin and end on multiples of 16. At
    T = 60 the longest short lag, 56, is in the tail (t >= T - 2 m); T = 20 is all
    tail."""
    m, P = 4, 16
    lags, strides = streaming.banded_lags(T, m)
    by_hand = {(o, int(t)) for t, s in zip(lags, strides) for o in range(T - t)
               if o % s == 0 or t >= T - 2 * m}
    parts = {part: pairs_of(streaming.OriginSchedule(T, m, P, part), T)
             for part in ("short", "tail", "long")}
    assert pairs_of(streaming.OriginSchedule(T, m), T) == by_hand
    assert set().union(*parts.values()) == by_hand
    assert sum(len(p) for p in parts.values()) == len(by_hand)
    assert all(o % P == 0 and t % P == 0 for o, t in parts["long"])


def stored_on_grid(traj: xr.Dataset, keep: np.ndarray, period: int, dense: int = 4,
                   overlap_a: float = dy.OVERLAP_A) -> xr.Dataset:
    """``traj`` as a store on a period grid writes it: every frame read by the store's
    own reader (grid_store.GridReader), the frames of ``keep`` kept, the series and
    sums beside them."""
    T = traj.sizes["frame"]
    reader = grid_store.GridReader(traj["radius"].values, traj["wall"].values == 1,
                                   n_frames=T, period=period, overlap_a=overlap_a,
                                   dense=dense)
    xy, rot = traj["coordinates"].values[:, :, :2], traj["rotation"].values
    blocks = [slice(a, min(a + 64, T)) for a in range(0, T, 64)]
    phi, tmsd, changed = zip(*(reading for _, readings in reader.readings(
        blocks, lambda b: xy[b], lambda b: rot[b]) for reading in readings))
    values, attrs = reader.variables()
    sparse = traj.isel(frame=np.flatnonzero(keep))
    return sparse.assign(
        cycle=("cycle", traj["time"].values), phi_cycle=("cycle", np.array(phi)),
        tmsd_cycle=("cycle", np.r_[tmsd[1:], np.nan]),
        voronoi_changed=(("cycle", "atom"), np.array(changed, dtype=np.int8)),
        **values).assign_attrs(traj_period=period, **attrs)


@pytest.fixture(scope="module")
def on_grid(tmp_path_factory):
    """150 frames of 400 Brownian, diffusively rotating walkers stored on the grid of
    P = 16 at m = 4 with frames 25 and 75 as well (as the window's would be), and
    stored whole."""
    T, side = 150, 20
    x = brownian(T, side * side, 0.005, seed=11, start=_grid(side, 1.3, 2.6))
    rotation = np.cumsum(RNG(8).normal(0, 0.1, (T, side * side)), axis=0)
    traj, contacts = make_run(x, rotation, size=30.0)
    keep = run_files.frames_on_period_grid(T, period=16)
    keep[[25, 75]] = True
    d = tmp_path_factory.mktemp("on_grid")
    sparse = write_files(d, stored_on_grid(traj, keep, 16), contacts)
    whole = write_files(tmp_path_factory.mktemp("whole"), traj, contacts)
    return sparse, whole, traj, contacts, d


def test_a_run_stored_on_a_period_grid_gives_what_every_frame_gives(on_grid):
    """Every variable of the pass over the 12 stored frames and the store's sums equals
    that of the pass over all 150, bit for bit: each lag's pairs are summed in one
    part, in the same order (no short lag reaches the tail at T = 150)."""
    sparse, whole, *_ = on_grid
    grid = streaming.streamed_dynamics_dataset(*sparse, dense=4)
    every = streaming.streamed_dynamics_dataset(*whole, dense=4)
    assert grid.attrs.pop("origin_period") == 16 and every.attrs.pop("origin_period") == 1
    # the two series read off the frames alone are there where the frames are: the
    # wall height at each stored frame, the moving disks where the next one is stored
    # too (not on this grid), NaN elsewhere
    held = np.isfinite(grid["wall_height_cycle"].values)
    assert held.sum() == 12 and np.isnan(grid["moving_cycle"].values).all()
    np.testing.assert_array_equal(grid["wall_height_cycle"].values[held],
                                  every["wall_height_cycle"].values[held])
    frame_read = ["wall_height_cycle", "moving_cycle"]
    xr.testing.assert_identical(grid.drop_vars(frame_read), every.drop_vars(frame_read))


def test_a_short_run_on_a_period_grid_agrees_where_its_parts_meet(tmp_path):
    """T = 60: the short lags of the tail (56) are summed in two parts (the store's
    short and tail), so their sums agree to rounding, the rest exactly."""
    T, side = 60, 10
    x = brownian(T, side * side, 0.005, seed=3, start=_grid(side, 1.3, 2.6))
    traj, contacts = make_run(x, np.cumsum(RNG(3).normal(0, 0.1, (T, side * side)), axis=0),
                              size=16.0)
    keep = run_files.frames_on_period_grid(T, period=16)
    grid = streaming.streamed_dynamics_dataset(*write_files(
        tmp_path, stored_on_grid(traj, keep, 16), contacts), dense=4)
    (tmp_path / "whole").mkdir()
    every = streaming.streamed_dynamics_dataset(*write_files(
        tmp_path / "whole", traj, contacts), dense=4)
    for name in TWO_TIME + EXACT_AT_EVERY_LAG + AGING:
        np.testing.assert_allclose(grid[name].values, every[name].values, rtol=1e-12,
                                   atol=0, err_msg=name)


def test_a_run_on_a_period_grid_takes_the_banded_grid_or_names_the_setting(on_grid,
                                                                           tmp_path):
    """The workflow's pass (m = 16) on a run stored on its grid at P = 64, which the
    exact analysis would fit in memory; the exact analysis, another m or another
    self-overlap distance than the store's are refused by name."""
    sparse, _, traj, contacts, _ = on_grid
    paths = write_files(tmp_path, stored_on_grid(
        traj, run_files.frames_on_period_grid(150, period=64), 64, dense=16), contacts)
    auto = streaming.dynamics_of_run(*paths, memory_gb=4.0)
    assert auto.attrs["lag_grid"] == "banded" and auto.attrs["origin_period"] == 64
    assert auto.attrs["dense_lags"] == streaming.DENSE_LAGS
    with pytest.raises(ValueError, match="set analysis.lag_grid to auto or banded"):
        streaming.dynamics_of_run(*sparse, lag_grid="all")
    with pytest.raises(ValueError, match="at dense_lags 4, and this analysis asks for 16"):
        streaming.streamed_dynamics_dataset(*sparse)
    with pytest.raises(ValueError, match="at overlap_a 0.3, and this analysis asks for 0.5"
                                         ".*store the run again"):
        streaming.streamed_dynamics_dataset(*sparse, 0.5, dense=4)


def test_a_run_on_a_period_grid_lacking_a_frame_or_its_sums_is_named(on_grid, tmp_path):
    _, _, traj, contacts, _ = on_grid
    keep = run_files.frames_on_period_grid(150, period=16)
    keep[48] = False
    paths = write_files(tmp_path, stored_on_grid(traj, keep, 16), contacts)
    with pytest.raises(ValueError, match=r"traj.nc lacks 1 frames of its period-16 grid, "
                                         r"from the kept cycle 58"):
        streaming.streamed_dynamics_dataset(*paths, dense=4)
    old = stored_on_grid(traj, keep | True, 16)
    old = old.drop_vars([v for v in old.variables if v.startswith(("short_", "tail_"))])
    (tmp_path / "old").mkdir()
    paths = write_files(tmp_path / "old", old, contacts)
    with pytest.raises(ValueError, match="without the sums .* store it again"):
        streaming.streamed_dynamics_dataset(*paths, dense=4)


def test_tessellating_processes_change_nothing(tmp_path):
    T, side = 70, 8
    x = brownian(T, side * side, 0.005, seed=2, start=_grid(side, 1.3, 2.6))
    traj, contacts = make_run(x, np.zeros((T, side * side)), size=12.0)
    paths = write_files(tmp_path, traj, contacts)
    alone = streaming.streamed_dynamics_dataset(*paths, dense=4)
    with_workers = streaming.streamed_dynamics_dataset(*paths, dense=4, workers=2)
    xr.testing.assert_identical(alone, with_workers)


def test_contact_survival_of_a_hand_drawn_schedule(tmp_path):
    """Contacts of mobile disks 0-1 at frames 0-5 and 1-2 at frames 0-1 and 4-5: runs
    of 6, 2 and 2 frames, so at lag 1 the pooled survival is (5 + 1 + 1) surviving
    pairs over the 8 contacts at origins 0-4."""
    T = 6
    x = np.broadcast_to(np.array([[5.0, 5.0], [6.5, 5.0], [8.0, 5.0]]), (T, 3, 2)).copy()
    traj, _ = make_run(x, np.zeros((T, 3)), size=12.0)
    schedule = [(0, 1, f) for f in range(6)] + [(1, 2, f) for f in (0, 1, 4, 5)]
    rec = np.array(sorted(schedule, key=lambda r: r[2]))
    contacts = xr.Dataset({"i": ("record", rec[:, 0].astype(np.int32)),
                           "j": ("record", rec[:, 1].astype(np.int32)),
                           "frame": ("record", rec[:, 2].astype(np.int32))})
    banded = streaming.streamed_dynamics_dataset(*write_files(tmp_path, traj, contacts),
                                                 dense=2)
    # frame pairs t apart within one run: run lengths 6, 2, 2
    kept = {t: max(6 - t, 0) + 2 * max(2 - t, 0) for t in range(T)}
    present = np.array([2, 2, 1, 1, 2, 2])
    for t, p in zip(banded["t"].values, banded["p_contact"].values):
        assert p == pytest.approx(kept[t] / present[:T - t].sum(), abs=1e-15)
    assert banded["contact_survival_cycle"].values[:-1].tolist() == [1, 0.5, 1, 1, 1]
    assert banded["z_cycle"].values.tolist() == (2 * present / 3).tolist()
    # Present again: lag 4 is within 2 m of the run's length, so it has every origin,
    # 0 and 1: their two contacts each are present at frame 4 (1-2 came back); lag 3
    # has every origin too: of 0's two,
    # 1's two and 2's one, 0-1 is there 3 frames later each time, 1-2 from origin 1.
    assert banded["t"].values.tolist() == [0, 1, 2, 3, 4, 5]
    assert banded["p_contact_again"].sel(t=4).item() == 1.0
    assert banded["p_contact_again"].sel(t=3).item() == pytest.approx((1 + 2 + 1) / (2 + 2 + 1))


def test_dynamics_of_run_chooses_by_memory(walkers, tmp_path):
    T, side = 40, 6
    x = brownian(T, side * side, 0.005, seed=1, start=_grid(side, 1.3, 2.6))
    traj, contacts = make_run(x, np.zeros((T, side * side)), size=10.0)
    paths = write_files(tmp_path, traj, contacts)
    assert streaming.dynamics_of_run(*paths).attrs["lag_grid"] == "all"
    small = streaming.dynamics_of_run(*paths, memory_gb=1e-9)
    assert small.attrs["lag_grid"] == "banded"
    assert small.sizes["t"] == streaming.banded_lags(T)[0].size
    with pytest.raises(ValueError, match="lag_grid must be one of"):
        streaming.dynamics_of_run(*paths, lag_grid="sparse")


def test_streamed_scalars_equal_the_exact_ones_when_the_grid_is_complete(tmp_path):
    """Below 2 m frames the banded grid is every lag with every origin: the same
    dataset to round-off, so the same scalars."""
    T, side = 30, 12
    x = brownian(T, side * side, 0.01, seed=5, start=_grid(side, 1.3, 2.6))
    traj, contacts = make_run(x, np.zeros((T, side * side)), size=17.0)
    every = dynamics_scalars(dynamics_dataset(traj, contacts), n_boot=50)
    banded = dynamics_scalars(streaming.streamed_dynamics_dataset(
        *write_files(tmp_path, traj, contacts)), n_boot=50)
    assert banded.keys() == every.keys()
    for name, value in every.items():
        if isinstance(value, float):
            assert banded[name] == pytest.approx(value, rel=1e-9, nan_ok=True), name
        else:
            assert banded[name] == value, name


def test_records_out_of_frame_order_are_named(tmp_path):
    T = 4
    x = np.broadcast_to(np.array([[5.0, 5.0], [6.5, 5.0]]), (T, 2, 2)).copy()
    traj, _ = make_run(x, np.zeros((T, 2)), size=12.0)
    contacts = xr.Dataset({"i": ("record", np.array([0, 0], np.int32)),
                           "j": ("record", np.array([1, 1], np.int32)),
                           "frame": ("record", np.array([2, 1], np.int32))})
    paths = write_files(tmp_path, traj, contacts)
    with pytest.raises(ValueError, match="cycle_contacts.nc: records are not in frame order"):
        streaming.streamed_dynamics_dataset(*paths)


@pytest.mark.engine
@pytest.mark.workflow
def test_streamed_agrees_with_the_workflow_on_the_tiny_scene(tiny_run, tiny_config):
    """The real tiny runs (9 frames) on a banded grid of m = 1, so that lags 2 and 4
    average fewer origins (the multiples of the lag: 4 of 7, 2 of 5): exact at every lag
    where the grid claims it, and at lags 2 and 4 the workflow's all-origin value times
    the ratio of the grid's origins' mean to all origins', both worked out by hand from
    traj.nc."""
    from shear_workflow import configuration, layout
    for run in configuration.expand_runs(tiny_config):
        run_dir = tiny_run / layout.run_dir(tiny_config["scene"], run.mu_label, run.seed)
        banded = streaming.streamed_dynamics_dataset(
            run_dir / "traj.nc", run_dir / "cycle_contacts.nc",
            tiny_config["analysis"]["overlap_a"] * tiny_config["model"]["d_small"], dense=1)
        with xr.open_dataset(run_dir / "dynamics.nc") as exact:
            lags = banded["t"].values
            assert lags.tolist() == [0, 1, 2, 4, 8]
            exact_lags = [0, 1, 4]                 # below 2 m, and lag 8 within 2 m of T
            for name in EXACT_AT_EVERY_LAG + AGING:
                np.testing.assert_allclose(
                    banded[name].values, exact[name].sel(t=lags).values
                    if "t" in exact[name].dims else exact[name].values,
                    rtol=1e-12, atol=1e-15, err_msg=f"mu {run.mu}: {name}")
            for name in TWO_TIME:
                np.testing.assert_allclose(banded[name].values[..., exact_lags],
                                           exact[name].sel(t=lags[exact_lags]).values,
                                           rtol=1e-10, atol=1e-15,
                                           err_msg=f"mu {run.mu}: {name}")
            with xr.open_dataset(run_dir / "traj.nc") as traj:
                by_hand = OriginMeans(traj, tiny_config["analysis"]["overlap_a"]
                                      * tiny_config["model"]["d_small"])
            for lag in (2, 4):
                grid_origins = range(0, by_hand.frames - lag, lag)
                every_origin = range(by_hand.frames - lag)
                for name in ("tmsd", "rmsd", "overlap"):
                    ratio = (by_hand.mean(name, lag, grid_origins)
                             / by_hand.mean(name, lag, every_origin))
                    np.testing.assert_allclose(
                        banded[name].sel(t=lag).values, ratio * exact[name].sel(t=lag).values,
                        rtol=1e-10, err_msg=f"mu {run.mu}: {name} at lag {lag}")


class OriginMeans:
    """TMSD, RMSD and self-overlap of the mobile disks of a traj.nc (angstrom, radian)
    at one lag, averaged over chosen origins: the definitions, by hand."""

    def __init__(self, traj, overlap_cm: float):
        mobile = traj["wall"].values == 0
        assert traj["coordinates"].attrs["units"] == "angstrom"
        self.x = traj["coordinates"].values[:, mobile, :2]
        self.theta = traj["rotation"].values[:, mobile]
        self.a = overlap_cm * 1e8
        self.frames = len(self.x)

    def mean(self, name: str, lag: int, origins) -> float:
        def at(o):
            dr2 = ((self.x[o + lag] - self.x[o]) ** 2).sum(-1)
            return {"tmsd": dr2.mean(), "rmsd": ((self.theta[o + lag] - self.theta[o]) ** 2).mean(),
                    "overlap": (dr2 < self.a ** 2).mean()}[name]
        return float(np.mean([at(o) for o in origins]))


@pytest.mark.parametrize("T", [1, 2, 3])
def test_runs_with_very_few_frames_equal_the_exact_analysis(T, tmp_path):
    x = brownian(T, 36, 0.05, seed=T, start=_grid(6, 1.2, 1.0))
    rot = np.cumsum(RNG(T).normal(0, 0.1, (T, 36)), axis=0)
    traj, contacts = make_run(x, rot, size=8.0)
    every = dynamics_dataset(traj, contacts)
    banded = streaming.streamed_dynamics_dataset(*write_files(tmp_path, traj, contacts))
    assert banded["t"].values.tolist() == list(range(T))
    for name in EXACT_AT_EVERY_LAG + AGING + TWO_TIME:
        np.testing.assert_allclose(banded[name].values, every[name].values, rtol=1e-10,
                                   atol=1e-15, err_msg=name)


def test_a_run_without_contacts(tmp_path):
    """Disks far apart: no contact ever, so p_contact is undefined (NaN) at every lag
    with zero origins, as in the exact analysis; Z is 0 and the rest is defined."""
    T, side = 20, 5
    x = np.broadcast_to(_grid(side, 3.0, 2.0), (T, side * side, 2)).copy()
    traj, contacts = make_run(x, np.zeros((T, side * side)), size=16.0)
    keep = np.zeros(contacts.sizes["record"], bool)       # walls' contacts only: none kept
    contacts = contacts.isel(record=keep)
    every = dynamics_dataset(traj, contacts)
    banded = streaming.streamed_dynamics_dataset(*write_files(tmp_path, traj, contacts))
    assert np.isnan(banded["p_contact"].values).all()
    np.testing.assert_array_equal(banded["p_contact"].values,
                                  every["p_contact"].sel(t=banded["t"]).values)
    assert np.isnan(banded["contact_survival_cycle"].values).all()
    assert (banded["p_contact_origins_block"].values == 0).all()
    assert (banded["z_cycle"].values == 0).all()
    np.testing.assert_array_equal(banded["tmsd"].values, every["tmsd"].sel(t=banded["t"]).values)
    np.testing.assert_array_equal(banded["overlap"].values, 1.0)


class Killed(Exception):
    """Stands for the scheduler ending the job."""


def killed_after_first_save(monkeypatch, paths, checkpoint, **settings) -> None:
    """A pass over ``paths`` that the scheduler ends just after its first save."""
    save = streaming.save_checkpoint

    def save_then_die(*args):
        save(*args)
        raise Killed
    monkeypatch.setattr(streaming, "save_checkpoint", save_then_die)
    with pytest.raises(Killed):
        streaming.streamed_dynamics_dataset(*paths, checkpoint=checkpoint,
                                            checkpoint_seconds=0, **settings)
    monkeypatch.setattr(streaming, "save_checkpoint", save)


def frames_read_from(monkeypatch) -> list:
    """The frames traj.nc is read from, by every pass after this call."""
    firsts, frames = [], streaming.traj_frames
    monkeypatch.setattr(streaming, "traj_frames",
                        lambda path, first=0: firsts.append(first) or frames(path, first=first))
    return firsts


@pytest.fixture
def long_run(tmp_path):
    """140 frames of 64 Brownian, diffusively rotating disks: three 64-frame reads, so
    a pass saves its state after frames 64 and 128."""
    T, side = 140, 8
    x = brownian(T, side * side, 0.005, seed=7, start=_grid(side, 1.3, 2.6))
    rot = np.cumsum(RNG(7).normal(0, 0.1, (T, side * side)), axis=0)
    traj, contacts = make_run(x, rot, size=12.0)
    return write_files(tmp_path, traj, contacts)


@pytest.mark.parametrize("stored, first_read", [
    ("long_run", 64),              # every frame: from the checkpoint's
    ("on_grid", 5)])               # before cycle 64: 0, 16, 25, 32 and 48
def test_a_killed_pass_resumes_to_the_uninterrupted_result(stored, first_read, request,
                                                           tmp_path, monkeypatch):
    paths = request.getfixturevalue(stored)
    paths = paths[0] if stored == "on_grid" else paths      # on_grid: (the grid's, ...)
    whole = streaming.streamed_dynamics_dataset(*paths, dense=4)
    checkpoint = tmp_path / "resume.pickle"
    killed_after_first_save(monkeypatch, paths, checkpoint, dense=4)
    read_from = frames_read_from(monkeypatch)
    resumed = streaming.streamed_dynamics_dataset(*paths, dense=4, checkpoint=checkpoint,
                                                  checkpoint_seconds=0)
    assert read_from == [first_read]             # no frame before the checkpoint again
    xr.testing.assert_identical(resumed, whole)


def test_a_checkpoint_of_other_settings_or_files_is_not_taken_up(long_run, tmp_path):
    """A checkpoint is taken up only if made from the same files and settings (the
    killed-pass test shows it is then); a stale state that would skip 100 frames, or
    an unreadable file, leaves the pass to start over."""
    checkpoint = tmp_path / "resume.pickle"
    fresh = streaming.streamed_dynamics_dataset(*long_run, dense=4)
    settings = dict(overlap_a=dy.OVERLAP_A, block_grid=dy.BLOCK_GRID, dense=4)
    key = streaming.checkpoint_key(*long_run, **settings)
    stale = streaming.OnePass(140, dy.OVERLAP_A, dy.BLOCK_GRID, 4)
    stale.frames = 100
    for other in ({**key, "overlap_a": 0.5}, {**key, "dense": 8},
                  {**key, "traj": "another file"}, {**key, "contacts": "another file"}):
        streaming.save_checkpoint(checkpoint, other, stale)
        assert streaming.resumed(checkpoint, key) is None
        xr.testing.assert_identical(streaming.streamed_dynamics_dataset(
            *long_run, dense=4, checkpoint=checkpoint), fresh)
    checkpoint.write_bytes(b"not a pickle")
    assert streaming.resumed(checkpoint, key) is None
    streaming.save_checkpoint(checkpoint, key, stale)
    assert streaming.resumed(checkpoint, key).frames == 100


class _Planted:
    """What a stranger who may write results/ could leave there: a pickle whose
    loading runs a command."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_a_planted_checkpoint_is_never_unpickled(long_run, tmp_path):
    """A pickle planted as the checkpoint, bare or with a signature made with another
    key, is not loaded (its command does not run) and the pass starts over; the pass's
    own signed checkpoint is taken up."""
    import pickle
    checkpoint, marker = tmp_path / ".dynamics.resume.pickle", tmp_path / "ran"
    key = streaming.checkpoint_key(*long_run)
    body = pickle.dumps({"key": key, "state": _Planted(marker)})
    for planted in (body, bytes(32) + body, b"\x01" * 32 + body):
        checkpoint.write_bytes(planted)
        assert streaming.resumed(checkpoint, key) is None
        assert not marker.exists()
    state = streaming.OnePass(140, dy.OVERLAP_A, dy.BLOCK_GRID, 4)
    streaming.save_checkpoint(checkpoint, key, state)
    assert streaming.resumed(checkpoint, key).frames == 0
    assert (streaming.checkpoint_key_file().stat().st_mode & 0o077) == 0


def test_a_file_changed_since_the_checkpoint_changes_its_key(long_run):
    """A rewritten traj.nc (here: its recorded digest) makes its checkpoints stale."""
    from analysis.common import digests
    key = streaming.checkpoint_key(*long_run)
    digests.record(long_run[0])
    recorded = streaming.checkpoint_key(*long_run)
    assert recorded["traj"] == digests.digest(long_run[0]) != key["traj"]
    assert recorded["contacts"] == key["contacts"]


def test_contact_keys_from_a_later_frame(tmp_path):
    """Frames 0-5 with contacts at 0, 1, 3 and 5 only (none at 2 or 4): read from any
    frame on, the keys are those of the whole read from that frame on."""
    rec = np.array([(0, 1, 0), (1, 2, 0), (0, 1, 1), (0, 2, 3), (1, 2, 3), (0, 1, 5)])
    contacts = xr.Dataset({name: ("record", rec[:, c].astype(np.int32))
                           for c, name in enumerate(("i", "j", "frame"))})
    path = tmp_path / "cycle_contacts.nc"
    contacts.to_netcdf(path)
    mobile = np.ones(3, bool)
    whole = list(streaming.contact_keys(path, mobile, 6))
    assert [k.tolist() for k in whole] == [[1, 5], [1], [], [2, 5], [], [1]]
    for first in range(6):
        later = list(streaming.contact_keys(path, mobile, 6, read=2, first=first))
        assert [k.tolist() for k in later] == [k.tolist() for k in whole[first:]], first
    assert [streaming.first_record(rec[:, 2], f) for f in range(7)] == [0, 2, 3, 3, 5, 5, 6]


def test_the_dynamics_script_resumes_and_removes_its_checkpoint(long_run, tmp_path,
                                                                monkeypatch):
    """workflow/scripts/dynamics.py on the banded grid, after a pass killed at frame 64
    had left its checkpoint beside dynamics.nc: it goes on from there, writes what an
    uninterrupted pass gives, and removes the checkpoint."""
    import json
    import runpy
    from pathlib import Path
    from types import SimpleNamespace

    class NamedFiles(list):
        """As Snakemake's input and output: a list whose items have names."""
        def __init__(self, **files):
            super().__init__(files.values())
            self.__dict__.update(files)
    import shutil
    from analysis.common import digests
    script = Path(__file__).parents[2] / "workflow" / "scripts" / "dynamics.py"
    out = tmp_path / "run"
    out.mkdir()
    # the script reads its inputs as a job does: stored files with their digests
    long_run = tuple(Path(shutil.copy(path, out / Path(path).name)) for path in long_run)
    for path in long_run:
        digests.record(path)
    checkpoint = out / ".dynamics.resume.pickle"
    killed_after_first_save(monkeypatch, long_run, checkpoint)
    assert streaming.resumed(checkpoint, streaming.checkpoint_key(
        *long_run, overlap_a=dy.OVERLAP_A, block_grid=dy.BLOCK_GRID,
        dense=streaming.DENSE_LAGS)).frames == 64
    read_from = frames_read_from(monkeypatch)
    job = SimpleNamespace(
        input=NamedFiles(traj=str(long_run[0]), cycle_contacts=str(long_run[1])),
        output=NamedFiles(dataset=str(out / "dynamics.nc"), scalars=str(out / "dynamics.json")),
        log=[str(out / "dynamics.log")], threads=1,
        params=SimpleNamespace(overlap_a=dy.OVERLAP_A, lag_grid="banded", memory_gb=4.0,
                               slope_decades=1.0, cage_size=0.1, age_block=10))
    runpy.run_path(str(script), init_globals={"snakemake": job})
    assert read_from == [64]
    assert not checkpoint.exists()
    whole = streaming.streamed_dynamics_dataset(*long_run, dy.OVERLAP_A)
    with xr.open_dataset(out / "dynamics.nc") as written:
        for name in whole.data_vars:
            np.testing.assert_array_equal(written[name].values, whole[name].values,
                                          err_msg=name)
    assert json.loads((out / "dynamics.json").read_text()).keys() == \
        dynamics_scalars(whole).keys()
