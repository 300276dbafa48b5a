"""Contact states and the streaming constraint reduction, on hand-built histories.

Exact comparisons (==) are used where the quantity is a ratio of small integers
computed by one correctly rounded division; approx with rel=1e-12 where a few such
numbers are summed in floating point.
"""

import json

import numpy as np
import pytest
import xarray as xr
from numpy.testing import assert_array_equal

from analysis.constraints import outputs, reduction
from analysis.constraints.reduction import (ConstraintReducer, constraints_dataset,
                                           constraints_scalars, reduce_contact_chunks,
                                           reduce_contacts)
from analysis.common.contact_states import BROKEN, EPS, LOCKED, SLIDING, contact_states
from analysis.common.declarations import differences
from analysis.store.netcdf import ContactFrames

MU = 0.5
S = 4


def contacts_ds(history, samples_per_cycle, t0=10.0):
    """contacts.nc layout from {sample: [(i, j, fn, ft), ...]} (samples 0..max)."""
    n_samples = max(history) + 1
    rows = [(i, j, fn, ft, s) for s in sorted(history) for (i, j, fn, ft) in history[s]]
    i, j, fn, ft, sample = (np.array(c) for c in zip(*rows)) if rows else [np.zeros(0)] * 5
    t = t0 + np.arange(n_samples) / samples_per_cycle
    return xr.Dataset(
        {"i": ("record", i.astype(np.int32)), "j": ("record", j.astype(np.int32)),
         "fn": ("record", fn.astype(float)), "ft": ("record", ft.astype(float)),
         "sample": ("record", sample.astype(np.int32)),
         "cycle": ("sample", t), "strain": ("sample", 0.05 * np.sin(2 * np.pi * t))})


# Hand-built history: 5 mobile atoms (0..4) and a wall atom 5; S = 4, two cycles,
# samples 0..8 (8 = closing sample). Forces: Fn = 1 dyn.
EDGE = MU * (1 - EPS / 2)  # |Ft| / |Fn| just inside the eps band: sliding
LOCK = 0.1  # well inside the cone: locked
HAND_WALL = np.array([0, 0, 0, 0, 0, 1])


def hand_history():
    A = (0, 1)  # locked at samples 0, 1, then gone: breaks in cycle 0
    B = (1, 2)  # locked, slides once (at the Coulomb edge |Ft| = mu |Fn|) at sample 2
    Cc = (2, 3)  # always locked
    D = (3, 4)  # always at |Ft| = mu (1 - eps/2) |Fn|: sliding
    G = (1, 3)  # locked, absent at sample 1 only: survives by eta, breaks by eta_any
    F = (0, 4)  # appears at sample 5 only, locked
    H = (0, 2)  # listed at sample 6 with Fn = 0: broken, not a contact
    E = (0, 5)  # wall contact: always locked, left out of the network
    hist = {s: [] for s in range(9)}
    for s in range(9):
        if s in (0, 1):
            hist[s].append((*A, 1.0, LOCK))
        hist[s].append((*B, 1.0, MU if s == 2 else LOCK))
        hist[s].append((*Cc, 1.0, LOCK))
        hist[s].append((*D, 1.0, EDGE))
        if s != 1:
            hist[s].append((*G, 1.0, LOCK))
        if s == 5:
            hist[s].append((*F, 1.0, LOCK))
        if s == 6:
            hist[s].append((*H, 0.0, 0.0))
        hist[s].append((*E, 1.0, LOCK))
    return hist


@pytest.fixture(scope="module")
def hand():
    return reduce_contacts(contacts_ds(hand_history(), S), HAND_WALL, MU, S)


def test_states_of_the_hand_history():
    fn = np.array([1.0, 1.0, 1.0, 1.0, 0.0])
    ft = np.array([LOCK, MU, EDGE, MU * (1 - 2 * EPS), 0.0])
    assert_array_equal(contact_states(fn, ft, MU), [LOCKED, SLIDING, SLIDING, LOCKED, BROKEN])


def test_hand_history_eta(hand):
    # cycle 0 starts with A, B, C, D, G: A breaks; B (slid once) and D slide; C and G
    # lock; G was absent at sample 1, so the strict reading breaks A and G.
    # cycle 1 starts with B, C, D, G (F is not there at the start): none breaks, D
    # slides, B (locked all cycle 1), C, G lock.
    assert_array_equal(hand.n_start, [5, 4])
    assert_array_equal(hand.eta_break, [1 / 5, 0 / 4])
    assert_array_equal(hand.eta_slide, [2 / 5, 1 / 4])
    assert_array_equal(hand.eta_lock, [2 / 5, 3 / 4])
    assert_array_equal(hand.eta_break_any, [2 / 5, 0 / 4])


def test_hand_history_cbar_per_contact(hand):
    # C over the samples k = 0..3 of each cycle, divided by S = 4:
    # cycle 0: A 2,2,0,0 -> 1; B 2,2,1,2 -> 7/4; C 2 -> 2; D 1 -> 1; G 2,0,2,2 -> 3/2
    # cycle 1: B, C, G 2 -> 2; D -> 1; F 0,2,0,0 -> 1/2; H (Fn = 0) and E (wall) absent
    got = {(int(c), int(i), int(j)): float(v)
           for c, i, j, v in zip(hand.cycle, hand.i, hand.j, hand.cbar.values)}
    assert got == {
        (10, 0, 1): 1.0, (10, 1, 2): 1.75, (10, 1, 3): 1.5, (10, 2, 3): 2.0, (10, 3, 4): 1.0,
        (11, 0, 4): 0.5, (11, 1, 2): 2.0, (11, 1, 3): 2.0, (11, 2, 3): 2.0, (11, 3, 4): 1.0,
    }


def test_hand_history_cbar_particle_cpp_and_cbar(hand):
    # C-bar^i = sum_j C-bar^ij over mobile-mobile contacts (the wall contact E of
    # atom 0 is not counted).
    assert_array_equal(hand.atom, [0, 1, 2, 3, 4])
    assert_array_equal(hand.cbar_particle, [[1.0, 4.25, 3.75, 4.5, 1.0],
                                            [0.5, 4.0, 4.0, 5.0, 1.5]])
    # C^pp = (1/2N) sum_i C-bar^i: 14.5 / 10 and 15 / 10
    assert_array_equal(hand.cpp, [1.45, 1.5])
    # per sample: contacts 5,4,4,4 | 4,5,4,4 | 4 and constraints 9,7,6,7 | 7,9,7,7 | 7
    assert_array_equal(hand.n_contacts, [5, 4, 4, 4, 4, 5, 4, 4, 4])
    assert_array_equal(hand.n_constraints, [9, 7, 6, 7, 7, 9, 7, 7, 7])
    # C-bar = mean_k C(k): (9/5 + 7/4 + 6/4 + 7/4) / 4 and (7/4 + 9/5 + 7/4 + 7/4) / 4
    assert hand.cbar_system.values == pytest.approx([6.8 / 4, 7.05 / 4], rel=1e-12)
    assert_array_equal(hand.z, [1.7, 1.7])  # 2 * 17 / (5 * 4)
    assert_array_equal(hand.cprime, [29 / 17, 30 / 17])
    assert hand.cpp.values == pytest.approx((hand.z * hand.cprime / 2).values, rel=1e-12)
    # Z and C at gamma = 0 (k = 0) and gamma0 (k = 1)
    assert_array_equal(hand.z_phase, [[2.0, 1.6], [1.6, 2.0]])
    assert_array_equal(hand.cbar_phase, [[9 / 5, 7 / 4], [7 / 4, 9 / 5]])


def test_hand_history_rattlers_count_wall_contacts(hand):
    # sample 0: atom 0 has A and the wall contact E (2), atom 4 only D -> 1 of 5;
    # sample 4: atom 0 has only E, atom 4 only D -> 2 of 5
    assert_array_equal(hand.rattler_fraction, [1 / 5, 2 / 5])


def test_mu_zero_cbar_one_and_cpp_half_zbar():
    history = random_history(n_atoms=60, n_pairs=150, samples_per_cycle=8, cycles=3, seed=3)
    ds = reduce_contacts(contacts_ds(history, 8), np.zeros(60), 0.0, 8)
    assert np.all(ds.c_t.values == 1.0)
    assert np.all(ds.cbar_system.values == 1.0)
    assert np.all(ds.eta_lock.values == 0.0)
    assert_array_equal(ds.cpp, ds.z / 2)
    scalars = constraints_scalars(ds.assign(phi=ds.z * np.nan, **fake_clusters(ds)))
    assert scalars["cbar"] == 1.0
    assert scalars["cpp"] == scalars["zbar"] / 2


@pytest.mark.parametrize("fn", [1e-3, 1.0, 1.2e5, 1e12])
def test_mu_1e_8_decided_by_eps_not_float_noise(fn):
    mu = 1e-8
    ratios = np.array([1.0, 1 - EPS / 2, 1 - EPS + 1e-9, 1 - EPS - 1e-9, 1 - 2 * EPS, 0.0, 2.0])
    ft = mu * ratios * fn
    assert_array_equal(contact_states(np.full(ratios.size, fn), ft, mu),
                       [SLIDING, SLIDING, SLIDING, LOCKED, LOCKED, LOCKED, SLIDING])


def test_mu_zero_every_touching_contact_slides():
    assert_array_equal(contact_states([1.0, 1.0, 0.0, 5.0], [0.0, 3.0, 0.0, 1e-300], 0.0),
                       [SLIDING, SLIDING, BROKEN, SLIDING])


def test_contact_at_the_coulomb_edge_slides():
    fn = np.array([1e-3, 1.0, 1e5, 12345.678901234])
    assert_array_equal(contact_states(fn, 0.3 * fn, 0.3), SLIDING)


def test_contact_states_refuse_nan_and_negative_forces():
    with pytest.raises(ValueError):
        contact_states([1.0, np.nan], [0.0, 0.0], 0.1)
    with pytest.raises(ValueError):
        contact_states([1.0], [-1.0], 0.1)


def test_contact_between_two_samples_is_invisible():
    # A pair touching only between samples never appears in the records: the
    # reduction sees the same history as one without it. A pair seen at a single
    # sample is weighted by one sample interval (1/S of a cycle).
    base = hand_history()
    ds = reduce_contacts(contacts_ds(base, S), HAND_WALL, MU, S)
    single = {s: list(r) for s, r in base.items()}
    single[2].append((2, 4, 1.0, LOCK))
    ds2 = reduce_contacts(contacts_ds(single, S), HAND_WALL, MU, S)
    row = (ds2.i == 2) & (ds2.j == 4)
    assert ds2.cbar.values[row.values].tolist() == [2 / S]
    assert ds2.sizes["contact"] == ds.sizes["contact"] + 1
    assert_array_equal(ds2.eta_break, ds.eta_break)


def random_history(n_atoms, n_pairs, samples_per_cycle, cycles, seed, wall_atoms=0,
                   mu=0.1):
    """Pairs that switch on and off and between sliding and locked at random, with
    some at the Coulomb edge; records in a shuffled (engine-like) order per sample."""
    rng = np.random.default_rng(seed)
    i = rng.integers(0, n_atoms - 1, 4 * n_pairs)
    j = rng.integers(i + 1, n_atoms)
    pairs = np.unique(np.c_[i, j], axis=0)[:n_pairs]
    pairs = pairs[~(np.isin(pairs[:, 0], range(n_atoms - wall_atoms, n_atoms))
                    & np.isin(pairs[:, 1], range(n_atoms - wall_atoms, n_atoms)))]
    on = rng.random(pairs.shape[0]) < 0.8
    history = {}
    for s in range(cycles * samples_per_cycle + 1):
        on ^= rng.random(on.size) < 0.1
        fn = rng.uniform(0.5, 2.0, on.size)
        kind = rng.integers(0, 3, on.size)
        ft = np.select([kind == 0, kind == 1], [0.5 * mu * fn, mu * fn], 2 * mu * fn)
        order = rng.permutation(np.flatnonzero(on))
        history[s] = [(*pairs[k], fn[k], ft[k]) for k in order]
    return history


def fake_clusters(ds):
    shape = (ds.sizes["cycle_start"], 3)
    return {f"cluster_{m}": (("cycle_start", "cluster_class"), np.zeros(shape))
            for m in ("fraction", "xextent", "dimension")} | {
        "cluster_class": ("cluster_class", ["le1", "mid", "gt199"])}


@pytest.fixture(scope="module")
def random_contacts():
    return contacts_ds(random_history(n_atoms=80, n_pairs=300, samples_per_cycle=8,
                                      cycles=4, seed=1, wall_atoms=10), 8)


@pytest.mark.parametrize("block", [50, 500, reduction._BLOCK])
@pytest.mark.parametrize("chunk", [1, 7, 33])
def test_streaming_equals_in_memory(random_contacts, chunk, block, monkeypatch):
    # 33 samples = the whole history; ~240 records a sample, so blocks of 50 records
    # give one block per sample, 500 about two samples (a sample is never split)
    wall = np.r_[np.zeros(70), np.ones(10)]
    whole = reduce_contacts(random_contacts, wall, 0.1, 8, chunk_samples=33)
    monkeypatch.setattr(reduction, "_BLOCK", block)
    part = reduce_contacts(random_contacts, wall, 0.1, 8, chunk_samples=chunk)
    chunks = reduction.iter_contact_chunks(random_contacts, chunk)
    stream = reduce_contact_chunks(iter(list(chunks)), wall, 0.1, 8,
                                   random_contacts.cycle.values,
                                   random_contacts.strain.values)
    for ds in (part, stream):
        assert set(ds.variables) == set(whole.variables)
        for name in whole.variables:
            assert_array_equal(ds[name].values, whole[name].values, err_msg=name)


def test_lazily_opened_file_streams_to_the_same_numbers(random_contacts, tmp_path):
    wall = np.r_[np.zeros(70), np.ones(10)]
    random_contacts.to_netcdf(tmp_path / "contacts.nc")
    with xr.open_dataset(tmp_path / "contacts.nc") as lazy:
        from_file = reduce_contacts(lazy, wall, 0.1, 8, chunk_samples=5)
    in_memory = reduce_contacts(random_contacts, wall, 0.1, 8)
    xr.testing.assert_identical(from_file, in_memory)


def test_reduction_writes_what_it_declares(random_contacts):
    wall = np.r_[np.zeros(70), np.ones(10)]
    ds = reduce_contacts(random_contacts, wall, 0.1, 8)
    assert differences(ds, outputs.REDUCED_NC, force_max=reduction.FORCE_MAX,
                       cbar_particle_max=reduction.CBAR_PARTICLE_MAX) == []
    assert ds.fn_outside.attrs["long_name"].endswith(f"beyond {reduction.FORCE_MAX}")
    assert ds.force_bin.attrs["width"] == reduction.FORCE_BIN_WIDTH
    assert ds.cbar_bin.attrs["width"] == 1 / 8


def test_random_history_invariants(random_contacts):
    wall = np.r_[np.zeros(70), np.ones(10)]
    ds = reduce_contacts(random_contacts, wall, 0.1, 8)
    eta = ds.eta_break + ds.eta_slide + ds.eta_lock
    assert eta.values == pytest.approx(1.0, abs=1e-15)
    assert np.all(ds.eta_break_any >= ds.eta_break)
    # C^pp = (1/2N) sum_i C-bar^i = (1/N) sum_ij C-bar^ij = Z-bar C' / 2
    assert ds.cpp.values == pytest.approx(ds.cbar_particle.sum("atom").values / 140, rel=1e-12)
    per_cycle = [ds.cbar.values[ds.cycle.values == c].sum() / 70 for c in ds.cycle_start.values]
    assert ds.cpp.values == pytest.approx(per_cycle, rel=1e-12)
    assert ds.cpp.values == pytest.approx((ds.z * ds.cprime / 2).values, rel=1e-12)
    assert np.all((ds.cbar > 0) & (ds.cbar <= 2))
    # no wall atom in the network
    assert not np.any(wall[ds.j.values.astype(int)])
    # densities integrate to the fraction inside the range
    width = ds.cbar_bin.attrs["width"]
    inside = float(ds.cbar_particle_pdf.sum()) * width
    assert inside + float(ds.cbar_particle_outside) == pytest.approx(1.0, rel=1e-12)
    fw = ds.force_bin.attrs["width"]
    assert (ds.fn_pdf.sum("force_bin") * fw + ds.fn_outside).values == pytest.approx(1.0)


def test_cbar_particle_pdf_keeps_multiples_of_one_over_s():
    # every C-bar^i is m / S, and lands in the bin centred on m / S
    ds = reduce_contacts(contacts_ds(hand_history(), S), HAND_WALL, MU, S)
    centres = ds.cbar_bin.values[ds.cbar_particle_pdf.values > 0]
    assert_array_equal(np.sort(centres), np.unique(ds.cbar_particle.values))
    # 10 values (2 cycles x 5 particles), one each in bins of width 1/4 except 1.0 (2),
    # 4.0 (2): density = count / (10 * 1/4)
    pdf = ds.cbar_particle_pdf.sel(cbar_bin=[1.0, 4.0, 4.25]).values
    assert_array_equal(pdf, [2 / 2.5, 2 / 2.5, 1 / 2.5])


def test_force_pdfs_in_units_of_the_sample_mean():
    # every sample: Fn 1, 1, 1, 2.2 -> mean 1.3, Fn / mean = 0.769 (x3), 1.692: bins
    # [0.7, 0.8) and [1.6, 1.7) of width 0.1 hold 3/4 and 1/4 of the values.
    hist = {s: [(0, 1, 1.0, 0.1), (1, 2, 1.0, 0.1), (2, 3, 1.0, 0.1), (3, 4, 2.2, 0.9)]
            for s in range(5)}
    ds = reduce_contacts(contacts_ds(hist, 4), np.zeros(5), MU, 4)
    for phase in (0.0, 0.25):
        pdf = ds.fn_pdf.sel(phase=phase)
        assert pdf.sel(force_bin=0.75, method="nearest").item() == pytest.approx(7.5)
        assert pdf.sel(force_bin=1.65, method="nearest").item() == pytest.approx(2.5)
        assert float(pdf.sum()) == pytest.approx(10.0)
    assert ds.fn_mean.values == pytest.approx([1.3, 1.3])
    assert ds.ft_mean.values == pytest.approx([0.3, 0.3])


def test_input_errors_are_refused():
    hist = hand_history()
    ds = contacts_ds(hist, S)
    with pytest.raises(ValueError, match="multiple of 4"):
        reduce_contacts(ds, HAND_WALL, MU, 3)
    r = ConstraintReducer(HAND_WALL, MU, S, ds.cycle.values)
    with pytest.raises(ValueError, match="continue"):
        r.feed(ContactFrames(start=1, stop=2, frame=[], i=[], j=[], fn=[], ft=[]))
    twice = {s: list(v) for s, v in hist.items()}
    twice[3].append(twice[3][0])
    with pytest.raises(ValueError, match="twice"):
        reduce_contacts(contacts_ds(twice, S), HAND_WALL, MU, S)
    swapped = {s: list(v) for s, v in hist.items()}
    swapped[0].append((4, 0, 1.0, 0.1))
    with pytest.raises(ValueError, match="i < j"):
        reduce_contacts(contacts_ds(swapped, S), HAND_WALL, MU, S)
    r = ConstraintReducer(HAND_WALL, MU, S, ds.cycle.values)
    with pytest.raises(ValueError, match="fed"):
        r.finalize()


def traj_for(ds_contacts, positions, radius, wall):
    """traj.nc layout with one identical frame per window cycle start."""
    times = ds_contacts.cycle.values[::S]
    coords = np.repeat(np.c_[positions, np.zeros(len(positions))][None], times.size, 0)
    return xr.Dataset({"coordinates": (("frame", "atom", "spatial"), coords),
                       "time": ("frame", times), "radius": ("atom", radius),
                       "wall": ("atom", wall)})


def test_constraints_dataset_and_scalars_on_the_hand_history(tmp_path):
    cds = contacts_ds(hand_history(), S)
    red = reduce_contacts(cds, HAND_WALL, MU, S)
    # mobile disks of radius 1/2 at x = 0..4 (the last one raised by 1), a wall disk
    # below. Bulk region with margin 0: [0, 4] x [0, 1], area 4, holding a quarter of
    # disks 0 and 4 and half of disks 1..3: phi = (2 pi/16 + 3 pi/8) / 4 = pi / 8.
    xy = np.array([[0.0, 0], [1, 0], [2, 0], [3, 0], [4, 1], [0, -1]])
    traj = traj_for(cds, xy, np.full(6, 0.5), HAND_WALL)
    ds = constraints_dataset(red, traj, bulk_margin=0.0)
    assert ds.phi.values == pytest.approx([np.pi / 8] * 2, rel=1e-14)
    # cycle 0: le1 = {A (0,1), D (3,4)}: two clusters of 1 contact; the first wins.
    # mid = {B (1,2) 1.75, G (1,3) 1.5}: one cluster, atoms 1..3, x-span 2 of 4;
    # gt199 = {C (2,3)}. 5 contacts in all.
    assert_array_equal(ds.cluster_contacts.sel(cycle_start=10.0), [1, 2, 1])
    assert_array_equal(ds.cluster_fraction.sel(cycle_start=10.0), [1 / 5, 2 / 5, 1 / 5])
    assert_array_equal(ds.cluster_xextent.sel(cycle_start=10.0), [1 / 4, 2 / 4, 1 / 4])
    # cycle 1: le1 = {D (3,4), F (0,4) 0.5} joined at atom 4, x-span 4; mid empty;
    # gt199 = the triangle B, C, G on atoms 1..3
    assert_array_equal(ds.cluster_contacts.sel(cycle_start=11.0), [2, 0, 3])
    assert_array_equal(ds.cluster_fraction.sel(cycle_start=11.0), [2 / 5, 0, 3 / 5])
    assert_array_equal(ds.cluster_xextent.sel(cycle_start=11.0), [1.0, 0, 2 / 4])
    assert np.isnan(ds.cluster_dimension).all()  # too small for three box sizes
    ds.to_netcdf(tmp_path / "constraints.nc")
    with xr.open_dataset(tmp_path / "constraints.nc") as back:
        xr.testing.assert_identical(back.load(), ds)
    assert differences(ds, outputs.CONSTRAINTS_NC, force_max=reduction.FORCE_MAX,
                       cbar_particle_max=reduction.CBAR_PARTICLE_MAX) == []
    assert ds.phi.attrs["bulk_margin_cm"] == 0.0
    sc = constraints_scalars(ds)
    assert sorted(sc) == sorted(q.name for q in outputs.SCALARS + outputs.EXTRA_SCALARS)
    assert all(type(v) is float for v in sc.values())
    json.dumps(sc)
    assert sc["zbar"] == 1.7
    assert sc["cpp"] == pytest.approx((1.45 + 1.5) / 2, rel=1e-15)
    assert sc["cprime"] == 59 / 34
    assert sc["eta_break"] == pytest.approx(0.1)
    assert sc["eta_break_any"] == pytest.approx(0.2)
    assert sc["z_gamma0"] == pytest.approx(1.8) and sc["z_gammamax"] == pytest.approx(1.8)
    assert sc["rattler_fraction"] == pytest.approx(0.3)
    assert sc["cluster_fraction_le1"] == pytest.approx(0.3)
    assert sc["phi"] == pytest.approx(np.pi / 8, rel=1e-14)
    with pytest.raises(ValueError, match="bulk"):  # margin 1 leaves [1, 3] x [1, 0]
        constraints_dataset(red, traj, bulk_margin=1.0)


@pytest.mark.parametrize("mu", [1e-8, 0.3, 10.0])
def test_contacts_at_and_just_inside_the_coulomb_edge_as_the_dump_prints_them(mu):
    # The dump writes 12 significant digits (%.12g): an engine contact at the edge,
    # |Ft| = mu |Fn| to the last bit, comes back within ~1e-12 of it, 1e6 times
    # inside the eps = 1e-6 band, and must still slide; one 10 eps inside locks.
    fn = np.array([1e-3, 0.7, 1.0, 98.1, 1e5, 12345.678901234])
    printed = lambda v: np.array([float(f"{x:.12g}") for x in v])  # noqa: E731
    at_edge = contact_states(printed(fn), printed(mu * fn), mu)
    inside_band = contact_states(printed(fn), printed(mu * fn * (1 - EPS / 10)), mu)
    inside = contact_states(printed(fn), printed(mu * fn * (1 - 10 * EPS)), mu)
    assert_array_equal(at_edge, SLIDING)
    assert_array_equal(inside_band, SLIDING)
    assert_array_equal(inside, LOCKED)
