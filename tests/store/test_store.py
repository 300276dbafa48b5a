"""analysis.store.netcdf: engine dumps to traj.nc, traj_quarter.nc, cycle_contacts.nc and
contacts.nc (outputs.md), and the wall pressure.

Two kinds of input: dumps written by the engine itself (a tiny LAMMPS run through the
project's templates, skipped where ``lmp`` is not installed), checked against a plain
text reading of the same files; and synthetic dumps in the engine's exact text format
with hand-made values (known rotation series, shuffled atom order, corrupt files).
"""

import functools
import math
import shutil
import warnings
from pathlib import Path
from types import SimpleNamespace

import netCDF4
import numpy as np
import pytest
import xarray as xr

from analysis.dynamics import aging, grid_store, streaming
from analysis.dynamics.voronoi import neighbour_set_hashes
from analysis.common import data_file
from analysis.store import netcdf, run_files
from analysis.common.dumps import RECORD_COLUMNS, DumpError, is_record_file, iter_record_frames
from analysis.simulate.engines import lammps

ROOT = Path(__file__).resolve().parents[2]
ATTRS = dict(mu=0.5, seed=3, scene="test", engine="lammps",
             engine_version="LAMMPS (29 Sep 2021 - Update 2)", config_sha256="0" * 64,
             git_commit="0123abcd", pressure=98100.0, strain_amplitude=0.05,
             strain_rate=5.0, timestep=8e-5, n_mobile=8)
# The columns of a text dump local of contacts, as LIGGGHTS (and LAMMPS before its
# force-time sampler) writes them; the engine run below writes record files instead.
TEXT_CONTACTS = {"id1": "c_pair_ids[1]", "id2": "c_pair_ids[2]",
                 "fn": "c_pair_forces[1]", "ft": "c_pair_forces[2]"}


# ---------------------------------------------------------------- plain-text reading

def text_frames(path):
    """Frames of a dump read the simplest possible way (independent of the reader
    under test): [(step, column names, rows as lists of tokens)]. A contact record
    file comes back as if it were the text dump of TEXT_CONTACTS."""
    if is_record_file(path):
        return [(step, list(TEXT_CONTACTS.values()),
                 [[repr(r[k].item()) for k in TEXT_CONTACTS] for r in rows])
                for step, rows in iter_record_frames(path)]
    lines = Path(path).read_text().split("\n")
    frames, k = [], 0
    while k < len(lines) and lines[k] == "ITEM: TIMESTEP":
        n = int(lines[k + 3])
        names = lines[k + 8].split()[2:]
        frames.append((int(lines[k + 1]), names, [l.split() for l in lines[k + 9:k + 9 + n]]))
        k += 9 + n
    return frames


def column(frame, name):
    step, names, rows = frame
    return [r[names.index(name)] for r in rows]


def by_id(frame, name):
    """A per-atom column in atom-index order, as tokens."""
    ids = [int(t) for t in column(frame, "id")]
    values = column(frame, name)
    out = [None] * len(ids)
    for i, v in zip(ids, values):
        out[i - 1] = v
    return out


def g12(values):
    """Numbers as the dump writes them (format float %.12g)."""
    return [f"{float(v):.12g}" for v in np.ravel(values)]


# ---------------------------------------------------------------- a real engine run

@pytest.fixture(scope="module")
def engine_run(tmp_path_factory):
    """A tiny LAMMPS run (40 mobile disks, 4 cycles of 500 steps, two chunks) rendered
    from templates/lammps through the adapter, as the workflow runs it."""
    if shutil.which(lammps.BINARY) is None:
        pytest.skip("the LAMMPS binary is not installed")
    from analysis.simulate.protocol import RunSpec, chunk_bounds
    d = tmp_path_factory.mktemp("lammps")
    spec = RunSpec(mu=0.5, seed=3, cycles=4, n_mobile=40, d_small=1, d_big=1.4,
                   small_fraction=2 / 3, density=1, kn=2e8, gamma_n=11900, pressure=98100,
                   strain_amplitude=0.05, strain_rate=5.0, timestep=8e-5,
                   compaction_time=0.2, settle_time=0.02, compaction_mu=0.0, spin=1.0,
                   transient_cycles=1, window_cycles=2, samples_per_cycle=10,
                   chunk_cycles=2)
    templates = ROOT / "templates/lammps"
    geometry = lammps.run_preparation(d, spec, templates, dict(
        data="scene.data", input="prepare.in", log="log.prepare.lammps",
        atoms="initial_atoms.dump", geometry="geometry.json", restart="prepared.restart"))
    chunks = chunk_bounds(spec.cycles, spec.chunk_cycles)
    previous = "prepared.restart"
    for k in range(len(chunks)):
        f = {n: f"chunk{k:04d}.{n}.dump" for n in ("strobe", "cycle_contacts", "quarter",
                                                    "samples")}
        f.update(wall=f"chunk{k:04d}.wall.dat", drive=f"chunk{k:04d}.drive.dat",
                 restart=f"chunk{k:04d}.restart", previous_restart=previous,
                 input=f"chunk{k:04d}.in", log=f"log.chunk{k:04d}.lammps")
        lammps.run_chunk(d, spec, templates, k, geometry, f)
        previous = f["restart"]
    return SimpleNamespace(dir=d, spec=spec, n_chunks=len(chunks), n_atoms=data_file.atom_count(d / "scene.data"))


def convert(d, out, *, P, S, transient, cycles, window, period, gamma0, n_chunks, n_atoms,
            attrs=ATTRS, contact_columns=TEXT_CONTACTS):
    """All four files from the dumps in ``d`` (the workflow's file names). The initial
    contact dump is needed (and made by the synthetic cases) only when the transient
    or the window starts at cycle 0."""
    chunk = lambda kind: [d / f"chunk{k:04d}.{kind}.dump" for k in range(n_chunks)]
    initial = d / "initial_contacts.dump" if (d / "initial_contacts.dump").exists() else None
    netcdf.write_traj(out / "traj.nc", d / "initial_atoms.dump", chunk("strobe"),
                     static_columns=lammps.STATIC_COLUMNS,
                     strobe_columns=lammps.STROBE_COLUMNS, steps_per_cycle=P,
                     transient=transient, cycles=cycles, period=period, attrs=attrs)
    netcdf.write_traj_quarter(out / "traj_quarter.nc", chunk("quarter"), out / "traj.nc",
                             columns=lammps.QUARTER_COLUMNS, steps_per_cycle=P,
                             window=window, period=period)
    netcdf.write_cycle_contacts(out / "cycle_contacts.nc", chunk("cycle_contacts"),
                               columns=contact_columns, steps_per_cycle=P,
                               transient=transient, cycles=cycles, n_atoms=n_atoms,
                               attrs=attrs, initial=initial)
    netcdf.write_contacts(out / "contacts.nc", chunk("samples"), columns=contact_columns,
                         steps_per_cycle=P, samples_per_cycle=S, window=window, gamma0=gamma0,
                         n_atoms=n_atoms, attrs=attrs, initial=initial)


def check_against_text(d, out, *, P, S, transient, cycles, window, period, gamma0, n_chunks):
    """Every value of the four files equals the dumps' text, read plainly."""
    chunk = lambda kind: [d / f"chunk{k:04d}.{kind}.dump" for k in range(n_chunks)]
    frames = lambda kind: [f for p in chunk(kind) if p.exists() for f in text_frames(p)]
    (initial,) = text_frames(d / "initial_atoms.dump")
    strobe = {f[0]: f for f in frames("strobe")}
    strobe[0] = initial
    traj = netCDF4.Dataset(out / "traj.nc")
    traj.set_auto_maskandscale(False)  # as stored: cm and cycles
    kept = range(transient, cycles + 1)
    assert traj["time"][:].tolist() == list(kept)
    assert g12(traj["radius"][:]) == g12(by_id(initial, "radius"))
    assert g12(traj["mass"][:]) == g12(by_id(initial, "mass"))
    types = [int(t) for t in by_id(initial, "type")]
    assert traj["type"][:].tolist() == types
    assert traj["wall"][:].tolist() == [int(t in (3, 4, 5)) for t in types]
    theta = np.zeros(len(types))
    for f, t in enumerate(kept):
        frame = strobe[t * P]
        xyz = traj["coordinates"][f]
        assert g12(xyz[:, 0]) == g12(by_id(frame, "xu"))  # the dump's 12 digits, exactly
        assert g12(xyz[:, 1]) == g12(by_id(frame, "yu"))
        assert not xyz[:, 2].any()
        assert traj["ncontacts"][f].tolist() == [int(float(v)) for v in by_id(frame, "c_ncontact")]
        if t > transient:
            theta = theta + np.array(by_id(frame, "f_omega_cycle"), float) * period
        np.testing.assert_allclose(traj["rotation"][f], theta, rtol=1e-12, atol=1e-15)
    quarter = netCDF4.Dataset(out / "traj_quarter.nc")
    quarter.set_auto_maskandscale(False)
    qframes = {f[0]: f for f in frames("quarter")}
    assert quarter["time"][:].tolist() == [k + 0.25 for k in range(*window)]
    for f, k in enumerate(range(*window)):
        frame = qframes[k * P + P // 4]
        assert g12(quarter["coordinates"][f][:, 0]) == g12(by_id(frame, "xu"))
        omega = np.array(by_id(frame, "f_omega_quarter"), float)
        np.testing.assert_allclose(quarter["rotation"][f],
                                   traj["rotation"][k - transient] + omega * period / 4,
                                   rtol=1e-12, atol=1e-15)
    contacts = {f[0]: f for f in frames("cycle_contacts")}
    if (d / "initial_contacts.dump").exists():
        (contacts[0],) = text_frames(d / "initial_contacts.dump")
    cyc = netCDF4.Dataset(out / "cycle_contacts.nc")
    check_records(cyc, "frame", [contacts[t * P] for t in kept])
    samples = {f[0]: f for f in frames("samples")}
    if 0 in contacts:
        samples[0] = contacts[0]
    steps = range(window[0] * P, window[1] * P + 1, P // S)
    con = netCDF4.Dataset(out / "contacts.nc")
    assert con.dimensions["sample"].size == (window[1] - window[0]) * S + 1
    np.testing.assert_allclose(con["cycle"][:], np.array(steps) / P, rtol=0, atol=1e-15)
    np.testing.assert_allclose(con["strain"][:], gamma0 * np.sin(2 * np.pi * np.array(steps) / P),
                               rtol=0, atol=1e-15)
    check_records(con, "sample", [samples[s] for s in steps])
    for ds in (traj, quarter, cyc, con):
        ds.close()


def check_records(ds, index_name, frames):
    """Records of frame k in dump order: i, j = sorted ids - 1, fn, ft magnitudes."""
    index = ds[index_name][:]
    assert np.all(np.diff(index) >= 0)
    assert np.bincount(index, minlength=len(frames)).tolist() == [len(f[2]) for f in frames]
    id1 = [int(t) for f in frames for t in column(f, "c_pair_ids[1]")]
    id2 = [int(t) for f in frames for t in column(f, "c_pair_ids[2]")]
    assert ds["i"][:].tolist() == [min(a, b) - 1 for a, b in zip(id1, id2)]
    assert ds["j"][:].tolist() == [max(a, b) - 1 for a, b in zip(id1, id2)]
    assert np.all(ds["i"][:] < ds["j"][:])
    fn = [t.lstrip("-") for f in frames for t in column(f, "c_pair_forces[1]")]
    assert g12(ds["fn"][:]) == g12(fn)
    assert g12(ds["ft"][:]) == g12([t for f in frames for t in column(f, "c_pair_forces[2]")])


@pytest.mark.engine
def test_round_trip_of_engine_dumps(engine_run, tmp_path):
    """Dumps written by LAMMPS through the templates come back value for value."""
    spec, d = engine_run.spec, engine_run.dir
    steps = spec.steps
    kw = dict(P=steps.per_cycle, S=spec.samples_per_cycle, transient=spec.transient_cycles,
              cycles=spec.cycles, window=spec.window, period=spec.period,
              gamma0=spec.strain_amplitude, n_chunks=engine_run.n_chunks)
    attrs = dict(ATTRS, engine_version=lammps.engine_version(
        (d / "log.prepare.lammps").read_text()))
    convert(d, tmp_path, **kw, n_atoms=engine_run.n_atoms, attrs=attrs,
            contact_columns=RECORD_COLUMNS)
    check_against_text(d, tmp_path, **kw)
    with netcdf.open_traj(tmp_path / "traj.nc") as traj:
        assert traj.attrs["engine_version"].startswith("LAMMPS (")
    walls = [d / f"chunk{k:04d}.wall.dat" for k in range(engine_run.n_chunks)]
    rows = np.concatenate([np.loadtxt(w, ndmin=2) for w in walls])
    kept = rows[rows[:, 0] > spec.transient_cycles * steps.per_cycle]
    assert netcdf.wall_pressure(walls, steps_per_cycle=steps.per_cycle,
                               samples_per_cycle=spec.samples_per_cycle,
                               transient=spec.transient_cycles,
                               cycles=spec.cycles) == pytest.approx(kept[:, 1].mean(), rel=1e-12)


# ---------------------------------------------------------------- synthetic dumps

BOX = ("ITEM: BOX BOUNDS ff ff pp\n"
       "-7.8907050448999998e+00 2.8675314735800001e+01\n"
       "-2.7999999999999998e+00 4.1872216016000003e+01\n"
       "-5.0000000000000000e-01 5.0000000000000000e-01\n")


def atom_dump(frames):
    """LAMMPS ``dump custom`` text; frames are (step, {column: values}), integer
    columns as %d and the rest as %.12g."""
    out = []
    for step, cols in frames:
        names = list(cols)
        n = len(cols[names[0]])
        out.append(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n{BOX}"
                   f"ITEM: ATOMS {' '.join(names)}\n")
        for r in range(n):
            out.append(" ".join(f"{v[r]:d}" if np.issubdtype(np.asarray(v).dtype, np.integer)
                                else f"{v[r]:.12g}" for v in cols.values()) + "\n")
    return "".join(out)


def local_dump(frames):
    """LAMMPS ``dump local`` text of pair ids and forces; frames are (step, rows of
    (id1, id2, fn, ft)). Lines end with a space, as the engine writes them."""
    out = []
    for step, rows in frames:
        out.append(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{len(rows)}\n{BOX}"
                   "ITEM: ENTRIES c_pair_ids[1] c_pair_ids[2] c_pair_forces[1] "
                   "c_pair_forces[2] \n")
        out.extend(f"{a} {b} {fn:.12g} {ft:.12g} \n" for a, b, fn, ft in rows)
    return "".join(out)


def synthetic_run(d, *, P=100, S=4, cycles=5, transient=2, window=(2, 4), chunk_cycles=2,
                  seed=0):
    """The dumps of a 12-atom run (8 mobile disks, 4 wall particles) under the
    workflow's file names, chunk by chunk as the templates write them; atoms in a
    shuffled order in every frame. Returns the protocol numbers and the hand-made
    angular velocities {step: omega in id order}."""
    rng = np.random.default_rng(seed)
    n = 12
    types = np.array([1, 2, 1, 1, 2, 1, 2, 1, 3, 3, 4, 5])
    radius = np.where(types == 2, 0.7, 0.5)

    def shuffled(cols):
        order = rng.permutation(n)
        return {k: np.asarray(v)[order] for k, v in cols.items()}

    def positions():
        return rng.uniform(-5, 30, n), rng.uniform(0, 40, n), rng.integers(0, 5, n)

    def pairs():
        k = int(rng.integers(3, 9))
        a = rng.integers(1, n + 1, k)
        b = (a + rng.integers(0, n - 1, k)) % n + 1
        return list(zip(a, b, rng.normal(1e5, 5e4, k), rng.uniform(0, 2e4, k)))

    x, y, c = positions()
    (d / "initial_atoms.dump").write_text(atom_dump([(8750, shuffled(dict(
        id=np.arange(1, n + 1), type=types, radius=radius, mass=np.pi * radius**2, xu=x,
        yu=y, c_ncontact=c.astype(float))))]))
    (d / "initial_contacts.dump").write_text(local_dump([(8750, pairs())]))
    omega = {}
    ps, pq = P // S, P // 4
    for k, c0 in enumerate(range(0, cycles, chunk_cycles)):
        c1 = min(c0 + chunk_cycles, cycles)
        name = lambda kind: d / f"chunk{k:04d}.{kind}"
        strobe = []
        for t in range(c0 + 1, c1 + 1):
            # A hand-made series: omega of atom a over cycle t is 0.01 (a + 1) t (-1)^a.
            omega[t * P] = 0.01 * (np.arange(n) + 1) * t * (-1.0) ** np.arange(n)
            x, y, c = positions()
            strobe.append((t * P, shuffled(dict(id=np.arange(1, n + 1), xu=x, yu=y,
                                                 c_ncontact=c.astype(float),
                                                 f_omega_cycle=omega[t * P]))))
        name("strobe.dump").write_text(atom_dump(strobe))
        name("cycle_contacts.dump").write_text(local_dump([(s, pairs()) for s, _ in strobe]))
        quarter = []
        for t in range(max(c0, window[0]), min(c1, window[1])):
            omega[t * P + pq] = -0.5 * omega[(t + 1) * P]
            x, y, c = positions()
            quarter.append((t * P + pq, shuffled(dict(id=np.arange(1, n + 1), xu=x, yu=y,
                                                      c_ncontact=c.astype(float),
                                                      f_omega_quarter=omega[t * P + pq]))))
        samples = range(max(c0 * P + ps, window[0] * P), min(c1, window[1]) * P + 1, ps)
        if quarter:  # outside the window the files are absent (chunk 0) or empty (last)
            name("quarter.dump").write_text(atom_dump(quarter))
        elif k:
            name("quarter.dump").write_text("")
        if len(samples):
            name("samples.dump").write_text(local_dump([(s, pairs()) for s in samples]))
        wall = "".join(f"{s} {98100 + 10 * math.sin(s):.6g} {19.8 + s * 1e-5:.6g}\n"
                       for s in range(c0 * P + ps, c1 * P + 1, ps))
        name("wall.dat").write_text("# Time-averaged data for fix wall_log\n"
                                    "# TimeStep v_wall_pressure v_y_top\n" + wall)
    return SimpleNamespace(P=P, S=S, cycles=cycles, transient=transient, window=window,
                           period=2.0, gamma0=0.05, n_chunks=k + 1, n_atoms=n, omega=omega)


@pytest.fixture
def run(tmp_path):
    d = tmp_path / "dumps"
    d.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    return d, out, synthetic_run(d)


def kwargs(r):
    return dict(P=r.P, S=r.S, transient=r.transient, cycles=r.cycles, window=r.window,
                period=r.period, gamma0=r.gamma0, n_chunks=r.n_chunks)


def test_round_trip_of_synthetic_dumps(run):
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    check_against_text(d, out, **kwargs(r))


def test_rotation_integrates_the_hand_made_omega_series(run):
    """theta(transient) = 0, theta(t) = theta(t-1) + omega(t) T, quarter frames add
    omega_quarter T / 4; written out by hand for the 0.01 (a + 1) t (-1)^a series."""
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    a = np.arange(r.n_atoms)
    sign = (-1.0) ** a
    with netcdf.open_traj(out / "traj.nc") as traj, \
            netcdf.open_traj(out / "traj_quarter.nc") as quarter:
        # t = 2 (first kept) .. 5: sums of 0.01 (a+1) s (-1)^a T over s = 3 .. t.
        for f, t in enumerate(range(2, 6)):
            expected = 0.01 * (a + 1) * sign * r.period * sum(range(3, t + 1))
            np.testing.assert_allclose(traj.rotation[f], expected, rtol=1e-13, atol=1e-15)
        for f, t in enumerate((2, 3)):
            base = 0.01 * (a + 1) * sign * r.period * sum(range(3, t + 1))
            q = -0.5 * 0.01 * (a + 1) * (t + 1) * sign
            np.testing.assert_allclose(quarter.rotation[f], base + q * r.period / 4,
                                       rtol=1e-13, atol=1e-15)


def test_transient_zero_takes_frame_and_sample_zero_from_the_initial_dumps(tmp_path):
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, transient=0, window=(0, 2), cycles=3)
    convert(d, tmp_path, **kwargs(r), n_atoms=r.n_atoms)
    check_against_text(d, tmp_path, **kwargs(r))
    with netcdf.open_traj(tmp_path / "traj.nc") as traj:
        assert traj.time.values.tolist() == [0, 1, 2, 3]
        assert not traj.rotation[0].any()


# The AMBER NetCDF Trajectory/Restart Convention, ConventionVersion 1.0, Revision C
# (https://ambermd.org/netcdf/nctraj.xhtml), as it applies to a trajectory file:
# - encoding: the netCDF "64-bit offset" format, not the HDF5-based netCDF-4 one;
# - global attributes are character strings of at most 80 characters: Conventions (a
#   list of tokens that includes AMBER), ConventionVersion "1.0", program and
#   programVersion (required), title and application (optional);
# - dimensions: frame (the unlimited dimension), spatial (3), atom (the number of
#   atoms); with the cell: cell_spatial (3), cell_angular (3) and label (the length of
#   the longest label string);
# - label variables: char spatial(spatial) "xyz", char cell_spatial(cell_spatial)
#   "abc", char cell_angular(cell_angular, label) "alpha", "beta", "gamma";
# - data variables, each with a units attribute: float time(frame) "picosecond",
#   float coordinates(frame, atom, spatial) "angstrom", double cell_lengths(frame,
#   cell_spatial) "angstrom", double cell_angles(frame, cell_angular) "degree".
AMBER_DIMS = {"frame": None, "spatial": 3, "cell_spatial": 3, "cell_angular": 3, "label": 5}
AMBER_LABELS = {"spatial": (("spatial",), ["x", "y", "z"]),
                "cell_spatial": (("cell_spatial",), ["a", "b", "c"]),
                "cell_angular": (("cell_angular", "label"), ["alpha", "beta", "gamma"])}
AMBER_DATA = {"time": (("frame",), "f4", "picosecond"),
              "coordinates": (("frame", "atom", "spatial"), "f4", "angstrom"),
              "cell_lengths": (("frame", "cell_spatial"), "f8", "angstrom"),
              "cell_angles": (("frame", "cell_angular"), "f8", "degree")}
# Where outputs.md widens the convention: float64 where float32 would lose the dumps'
# 12 significant digits (analysis.store.netcdf's docstring).
CONTRACT = {"time": "f8", "coordinates": "f8", "cell_lengths": "f8", "cell_angles": "f8"}


@pytest.mark.parametrize("name", ["traj.nc", "traj_quarter.nc"])
def test_amber_layout_follows_the_convention(run, name):
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    with netCDF4.Dataset(out / name) as ds:
        assert ds.data_model == "NETCDF3_64BIT_OFFSET"
        assert "AMBER" in ds.Conventions.replace(",", " ").split()
        assert ds.ConventionVersion == "1.0"
        for key in ("Conventions", "ConventionVersion", "program", "programVersion", "title"):
            value = ds.getncattr(key)
            assert isinstance(value, str) and 0 < len(value) <= 80, key
        for dim, size in AMBER_DIMS.items():
            assert ds.dimensions[dim].isunlimited() == (size is None), dim
            if size is not None:
                assert ds.dimensions[dim].size == size, dim
        assert ds.dimensions["atom"].size == r.n_atoms
        assert ds.dimensions["frame"].size == (len(range(*r.window)) if "quarter" in name
                                               else r.cycles - r.transient + 1)
        for var, (dims, labels) in AMBER_LABELS.items():
            v = ds[var]
            assert v.dimensions == dims and v.dtype == np.dtype("S1"), var
            v.set_auto_chartostring(False)
            v.set_auto_mask(False)
            chars = v[:].reshape(len(labels), -1)
            assert [b"".join(row).decode().rstrip("\0") for row in chars] == labels, var
        for var, (dims, amber_type, amber_units) in AMBER_DATA.items():
            v = ds[var]
            assert v.dimensions == dims, var
            dtype = CONTRACT[var]
            assert v.dtype == np.dtype(dtype), var
            assert v.units == amber_units, var
            assert amber_type == "f8" or dtype == "f8"  # only widened, never narrowed
        assert np.all(ds["cell_angles"][:] == 90.0)


@pytest.mark.parametrize("name", ["traj.nc", "traj_quarter.nc"])
def test_every_reader_sees_the_convention_s_units_and_the_workflow_its_own(run, name):
    """MDAnalysis (which refuses any length but angstrom and any time but picosecond)
    and the netCDF4 library read angstrom and ps through the scale factors; the stored
    values and open_traj are cm and cycles, bit for bit; frame_cycle is the cycle."""
    from MDAnalysis.coordinates.TRJ import NCDFReader
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    path = out / name
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_maskandscale(False)
        cm, cycles = ds["coordinates"][:], ds["time"][:]
        box = ds["cell_lengths"][:]
        np.testing.assert_array_equal(ds["frame_cycle"][:], cycles)
    assert cycles[0] == (r.window[0] + 0.25 if "quarter" in name else r.transient)
    ps_per_cycle = r.period * 1e12
    with netCDF4.Dataset(path) as ds:  # the library's default: scale factors applied
        np.testing.assert_array_equal(ds["coordinates"][:], cm * 1e8)
        np.testing.assert_array_equal(ds["time"][:], cycles * ps_per_cycle)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # not one complaint about the file
        reader = NCDFReader(str(path))
    try:
        assert (reader.n_atoms, reader.n_frames) == (r.n_atoms, len(cycles))
        for f, ts in enumerate(reader):
            # float32 positions in angstrom (MDAnalysis's own precision)
            np.testing.assert_allclose(ts.positions, cm[f] * 1e8, rtol=1e-6)
            np.testing.assert_allclose(ts.dimensions[:3], box[f] * 1e8, rtol=1e-6)
            assert ts.time == pytest.approx(cycles[f] * ps_per_cycle, rel=1e-12)
    finally:
        reader.close()
    with netcdf.open_traj(path) as traj:
        np.testing.assert_array_equal(traj["coordinates"].values, cm)
        np.testing.assert_array_equal(traj["time"].values, cycles)
        assert (traj["coordinates"].units, traj["time"].units) == ("centimeter", "cycle")
        assert "scale_factor" not in traj["coordinates"].attrs
    with xr.open_dataset(path) as traj:  # a user's plain read: the file's own units
        assert traj["coordinates"].units == "angstrom"
        np.testing.assert_array_equal(traj["frame_cycle"].values, cycles)


def test_extra_variables_and_attributes_of_the_contract(run):
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    with netcdf.open_traj(out / "traj.nc") as traj:
        assert "time" in traj.coords and traj.time.dims == ("frame",)
        assert {v: traj[v].dims for v in ("radius", "mass", "type", "wall")} == \
            dict.fromkeys(("radius", "mass", "type", "wall"), ("atom",))
        assert traj.rotation.dims == traj.ncontacts.dims == ("frame", "atom")
        assert traj.radius.units == "centimeter" and traj.mass.units == "gram"
        assert traj.rotation.units == "radian"
        for key, value in ATTRS.items():
            assert traj.attrs[key] == value, key
        # issue 18: an atom coordinate to merge on, CF flags for the categories, and
        # units and a long name on every variable that holds numbers
        np.testing.assert_array_equal(traj.atom.values, np.arange(r.n_atoms))
        assert traj.wall.flag_meanings == "mobile wall"
        assert list(traj.type.flag_values) == [1, 2, 3, 4, 5]
        assert traj.type.flag_meanings.split()[0] == "small_disk"
        numeric = [v for v in traj.variables if traj[v].dtype.kind in "biuf"]
        assert all("units" in traj[v].attrs and "long_name" in traj[v].attrs for v in numeric)
    for name in ("cycle_contacts.nc", "contacts.nc"):
        with xr.open_dataset(out / name) as ds:
            assert {k: ds.attrs[k] for k in ATTRS} == ATTRS
            assert ds.fn.units == ds.ft.units == "dyn"
            assert ds.attrs["Conventions"] == "CF-1.8" and ds.i.units == "1"


def test_contacts_layout_and_streaming_iterator(run):
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    samples = [d / f"chunk{k:04d}.samples.dump" for k in range(r.n_chunks)]
    with xr.open_dataset(out / "contacts.nc") as ds:
        assert ds.sizes["sample"] == (r.window[1] - r.window[0]) * r.S + 1
        assert ds.cycle.dims == ds.strain.dims == ("sample",)
        assert "cycle" in ds.coords
        assert ds.cycle.values[0] == r.window[0] and ds.cycle.values[-1] == r.window[1]
        assert ds["sample"].dims == ("record",)
        assert np.all(np.diff(ds["sample"].values) >= 0)
        assert np.all(ds.i.values < ds.j.values)
        blocks = list(netcdf.iter_contact_samples(
            samples, columns=TEXT_CONTACTS, steps_per_cycle=r.P,
            samples_per_cycle=r.S, window=r.window, n_atoms=r.n_atoms))
        for name in ("i", "j", "fn", "ft"):
            np.testing.assert_array_equal(np.concatenate([getattr(b, name) for b in blocks]),
                                          ds[name].values)
        np.testing.assert_array_equal(np.concatenate([b.frame for b in blocks]),
                                      ds["sample"].values)
        # the blocks cover the samples 0 .. n - 1 in order, none left out
        assert [b.start for b in blocks] == [0] + [b.stop for b in blocks[:-1]]
        assert blocks[-1].stop == ds.sizes["sample"]


def test_contact_records_are_stored_compressed_and_read_back_exactly(run):
    # The round trips above compare every value with the dumps' text; here the
    # compression itself: shuffle + zlib on every record variable of both files.
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    for name in ("contacts.nc", "cycle_contacts.nc"):
        with netCDF4.Dataset(out / name) as ds:
            for var in ("i", "j", "fn", "ft"):
                filters = ds[var].filters()
                assert filters["zlib"] and filters["shuffle"] and filters["complevel"] == 1


def test_analysis_files_are_compressed_and_read_back_identically(tmp_path):
    from analysis.common.atomic import write_netcdf
    rng = np.random.default_rng(0)
    ds = xr.Dataset({"curve": (("t",), rng.normal(size=500)),
                     "count": (("atom",), rng.integers(0, 9, 300).astype(np.int32)),
                     "label": ((), "scalar text")},
                    coords={"t": np.arange(500)}, attrs={"mu": 0.1})
    write_netcdf(ds, tmp_path / "packed.nc")
    ds.to_netcdf(tmp_path / "plain.nc")
    with xr.open_dataset(tmp_path / "packed.nc") as packed, \
            xr.open_dataset(tmp_path / "plain.nc") as plain:
        xr.testing.assert_identical(packed.load(), plain.load())
        assert packed["curve"].encoding["zlib"] and packed["count"].encoding["shuffle"]


def test_streamed_samples_reduce_as_contacts_nc_does(run):
    # the reduction of a scene without contacts.nc, straight from the dumps, gives
    # the constraints of one that keeps the file
    from analysis.constraints import reduction
    d, out, r = run
    convert(d, out, **kwargs(r), n_atoms=r.n_atoms)
    samples = [d / f"chunk{k:04d}.samples.dump" for k in range(r.n_chunks)]
    wall = np.arange(r.n_atoms) >= 8
    blocks = netcdf.iter_contact_samples(
        samples, columns=TEXT_CONTACTS, steps_per_cycle=r.P, samples_per_cycle=r.S,
        window=r.window, n_atoms=r.n_atoms)
    with xr.open_dataset(out / "contacts.nc") as ds:
        from_file = reduction.reduce_contacts(ds, wall, 0.5, r.S)
        streamed = reduction.reduce_contact_chunks(blocks, wall, 0.5, r.S, ds.cycle.values,
                                                   ds.strain.values)
    xr.testing.assert_identical(streamed, from_file)


def test_wall_pressure_averages_the_kept_cycles_and_checks_rows(run):
    d, out, r = run
    walls = [d / f"chunk{k:04d}.wall.dat" for k in range(r.n_chunks)]
    steps = np.arange(r.transient * r.P + r.P // r.S, r.cycles * r.P + 1, r.P // r.S)
    expected = np.mean([float(f"{98100 + 10 * math.sin(s):.6g}") for s in steps])
    kw = dict(steps_per_cycle=r.P, samples_per_cycle=r.S, transient=r.transient,
              cycles=r.cycles)
    assert netcdf.wall_pressure(walls, **kw) == pytest.approx(expected, rel=1e-14)
    lines = walls[1].read_text().split("\n")
    del lines[5]
    walls[1].write_text("\n".join(lines))
    with pytest.raises(DumpError, match=r"chunk0001\.wall\.dat, line 6: expected step 300, "
                                        r"found a row at step 325"):
        netcdf.wall_pressure(walls, **kw)


# ---------------------------------------------------------------- corrupt dumps

def edit_lines(path, edit):
    lines = path.read_text().split("\n")
    path.write_text("\n".join(edit(lines)))


def frame_starts(path):
    return [k for k, l in enumerate(path.read_text().split("\n")) if l == "ITEM: TIMESTEP"]


def cut_mid_frame(path):
    """Keep the file up to the middle of its last frame's atom lines."""
    start = frame_starts(path)[-1]
    edit_lines(path, lambda lines: lines[:start + 9 + 5] + [""])


def swap_last_frames(path):
    a, b = frame_starts(path)[-2:]
    edit_lines(path, lambda lines: lines[:a] + lines[b:-1] + lines[a:b] + [""])


def duplicate_first_frame(path):
    a, b = frame_starts(path)[:2]
    edit_lines(path, lambda lines: lines[:b] + lines[a:b] + lines[b:])


def drop_first_frame(path):
    b = frame_starts(path)[1]
    edit_lines(path, lambda lines: lines[b:])


def replace_line(k, text):
    return lambda path: edit_lines(path, lambda lines: lines[:k] + [text] + lines[k + 1:])


def one_atom_less(path):
    edit_lines(path, lambda lines: lines[:3] + ["11"] + lines[4:12] + lines[13:])


STROBE1 = r"chunk0001\.strobe\.dump, line "
CORRUPTIONS = {
    "truncated mid-frame": ("traj", "chunk0001.strobe.dump", cut_mid_frame,
                            STROBE1 + r"\d+: expected 12 data lines in the frame of step 400 "
                                      r"\(line 22\), the file ends after 5"),
    "cut mid-line": ("contacts", "chunk0001.samples.dump",
                     lambda p: p.write_bytes(p.read_bytes()[:-7]),
                     r"chunk0001\.samples\.dump, line \d+: expected the line to end with a "
                     r"newline"),
    "garbage line": ("cycle_contacts", "chunk0000.cycle_contacts.dump",
                     replace_line(10, "3 4 x1.5e5 12.0"),
                     r"chunk0000\.cycle_contacts\.dump, line 11: expected 4 numbers "
                     r"\(c_pair_ids\[1\] .*found '3 4 x1.5e5 12.0'"),
    "missing column": ("quarter", "chunk0001.quarter.dump",
                       replace_line(8, "ITEM: ATOMS id xu yu c_ncontact"),
                       r"chunk0001\.quarter\.dump, line 9: expected column\(s\) "
                       r"f_omega_quarter in the header"),
    "out of order": ("contacts", "chunk0001.samples.dump", swap_last_frames,
                     r"chunk0001\.samples\.dump, line \d+: expected a frame at step 375, "
                     r"found step 400 \(frames missing"),
    "duplicated frame": ("traj", "chunk0001.strobe.dump", duplicate_first_frame,
                         STROBE1 + r"\d+: expected a frame at step 400, found step 300 "
                                   r"\(a duplicated frame\)"),
    "missing frame": ("traj", "chunk0001.strobe.dump", drop_first_frame,
                      STROBE1 + r"2: expected a frame at step 300, found step 400 "
                                r"\(frames missing in between\)"),
    "wrong atom count": ("traj", "chunk0001.strobe.dump", one_atom_less,
                         STROBE1 + r"4: expected 12 rows in the frame of step 300, the "
                                   r"header announces 11"),
    "missing chunk": ("traj", "chunk0001.strobe.dump", Path.unlink,
                      r"chunk0002\.strobe\.dump, line 2: expected a frame at step 300, found "
                      r"step 500 .*no frames came from .*chunk0001\.strobe\.dump \(missing\)"),
    "atom id out of range": ("cycle_contacts", "chunk0000.cycle_contacts.dump",
                             replace_line(9, "13 2 1000 10 "),
                             r"chunk0000\.cycle_contacts\.dump, line 10: expected two "
                             r"different atom ids in 1\.\.12, found 13 and 2"),
}


@pytest.mark.parametrize("case", list(CORRUPTIONS))
def test_corrupt_dump_fails_with_its_message_and_leaves_no_output(run, case):
    d, out, r = run
    writer, name, damage, message = CORRUPTIONS[case]
    P, chunks = r.P, range(r.n_chunks)
    files = lambda kind: [d / f"chunk{k:04d}.{kind}.dump" for k in chunks]
    before = set()
    if writer == "quarter":  # needs a good traj.nc
        convert_traj(d, out, r)
        before = {"traj.nc", "traj.nc.xxh128"}
    damage(d / name)
    with pytest.raises(DumpError, match=message):
        if writer == "traj":
            convert_traj(d, out, r)
        elif writer == "quarter":
            netcdf.write_traj_quarter(out / "traj_quarter.nc", files("quarter"), out / "traj.nc",
                                     columns=lammps.QUARTER_COLUMNS, steps_per_cycle=P,
                                     window=r.window, period=r.period)
        elif writer == "cycle_contacts":
            netcdf.write_cycle_contacts(out / "cycle_contacts.nc", files("cycle_contacts"),
                                       columns=TEXT_CONTACTS, steps_per_cycle=P,
                                       transient=r.transient, cycles=r.cycles,
                                       n_atoms=r.n_atoms, attrs=ATTRS)
        else:
            netcdf.write_contacts(out / "contacts.nc", files("samples"),
                                 columns=TEXT_CONTACTS, steps_per_cycle=P,
                                 samples_per_cycle=r.S, window=r.window, gamma0=r.gamma0,
                                 n_atoms=r.n_atoms, attrs=ATTRS)
    assert {p.name for p in out.iterdir()} == before  # neither target nor temporary file


def convert_traj(d, out, r, attrs=ATTRS):
    netcdf.write_traj(out / "traj.nc", d / "initial_atoms.dump",
                     [d / f"chunk{k:04d}.strobe.dump" for k in range(r.n_chunks)],
                     static_columns=lammps.STATIC_COLUMNS, strobe_columns=lammps.STROBE_COLUMNS,
                     steps_per_cycle=r.P, transient=r.transient, cycles=r.cycles,
                     period=r.period, attrs=attrs)


def test_missing_attributes_are_refused_without_output(run):
    d, out, r = run
    with pytest.raises(ValueError, match=r"attrs lacks the contract's global attribute\(s\): "
                                         r"\['config_sha256'\]"):
        convert_traj(d, out, r, attrs={k: v for k, v in ATTRS.items() if k != "config_sha256"})
    assert not list(out.iterdir())


# -- a store extended from an earlier one of the same run (config keep_cycle_dumps false)

def store_pair(d, out, r, chunks, cycles, head=None, transient=None):
    """traj.nc and cycle_contacts.nc in ``out`` of the run's first ``cycles`` cycles
    from the dumps of ``chunks``, after the frames ``head`` (of each kind) holds."""
    out.mkdir(exist_ok=True)
    transient = r.transient if transient is None else transient
    dumps = lambda kind: [d / f"chunk{k:04d}.{kind}.dump" for k in chunks]
    initial = d / "initial_contacts.dump"
    netcdf.write_traj(out / "traj.nc", d / "initial_atoms.dump", dumps("strobe"),
                     static_columns=lammps.STATIC_COLUMNS, strobe_columns=lammps.STROBE_COLUMNS,
                     steps_per_cycle=r.P, transient=transient, cycles=cycles,
                     period=r.period, attrs=ATTRS, head=head and head["traj"])
    netcdf.write_cycle_contacts(out / "cycle_contacts.nc", dumps("cycle_contacts"),
                               columns=TEXT_CONTACTS, steps_per_cycle=r.P, transient=transient,
                               cycles=cycles, n_atoms=r.n_atoms, attrs=ATTRS, initial=initial,
                               head=head and head["contacts"])
    return out


def heads(out, cycles):
    return {"traj": netcdf.Head(out / "traj.nc", cycles),
            "contacts": netcdf.Head(out / "cycle_contacts.nc", cycles)}


def assert_same_store(got, want):
    for name in ("traj.nc", "cycle_contacts.nc"):
        opener = netcdf.open_traj if name.startswith("traj") else xr.open_dataset
        with opener(got / name) as a, opener(want / name) as b:
            xr.testing.assert_identical(a, b)


@pytest.mark.parametrize("transient", [0, 2, 3])
@pytest.mark.parametrize("held", [2, 3, 4])  # chunks of 2 cycles: through cycle 4, 6, 7
def test_a_store_extended_from_an_earlier_one_equals_one_from_every_dump(tmp_path, transient,
                                                                         held):
    """The frames an earlier store holds are taken as stored, the rest from the dumps
    after them: every value, rotation included, is what a store of every dump gives."""
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, cycles=7, transient=transient, window=(3, 5))
    through = min(2 * held, r.cycles)
    want = store_pair(d, tmp_path / "all", r, range(r.n_chunks), r.cycles)
    earlier = store_pair(d, tmp_path / "earlier", r, range(held), through)
    got = store_pair(d, tmp_path / "extended", r, range(held, r.n_chunks), r.cycles,
                     head=heads(earlier, through))
    assert_same_store(got, want)
    with netCDF4.Dataset(got / "cycle_contacts.nc") as ds:
        assert ds.frames == r.cycles - transient + 1


def test_a_head_from_another_layout_or_too_short_is_refused(tmp_path):
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, cycles=7, transient=2, window=(3, 5))
    earlier = store_pair(d, tmp_path / "earlier", r, range(2), 4)
    with pytest.raises(ValueError, match=r"stored with steps_per_cycle, transient_cycles, "
                                         r"atoms \(100, 2, 12\), not \(100, 3, 12\)"):
        store_pair(d, tmp_path / "other", r, range(2, 4), 7, head=heads(earlier, 4),
                   transient=3)
    with pytest.raises(ValueError, match=r"holds 3 frames, not the 5 through cycle 6"):
        store_pair(d, tmp_path / "short", r, range(3, 4), 7, head=heads(earlier, 6))
    assert not (tmp_path / "other" / "traj.nc").exists()
    assert not (tmp_path / "short" / "traj.nc").exists()


def test_an_extended_store_copies_its_head_in_slabs(tmp_path, monkeypatch):
    """Heads longer than a read or write slab (2 frames, 5 records here) are copied
    whole: the slab loops' edges."""
    monkeypatch.setattr(netcdf, "WRITE_FRAME_BYTES", 36 * 12 * 2)
    monkeypatch.setattr(netcdf, "READ_RECORDS", 5)
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, cycles=7, transient=0, window=(3, 5))
    want = store_pair(d, tmp_path / "all", r, range(r.n_chunks), r.cycles)
    earlier = store_pair(d, tmp_path / "earlier", r, range(3), 6)
    got = store_pair(d, tmp_path / "extended", r, [3], r.cycles, head=heads(earlier, 6))
    assert_same_store(got, want)


@pytest.mark.parametrize("held", [None, 2])
def test_forces_kept_for_the_window_frames_only_leave_every_pair_as_it_was(tmp_path, held):
    """sampling.cycle_forces window: fn and ft outside the window's frames (here frames
    2..4 of 6, a window that is neither at the start nor at the end) are NaN, whether
    written at once or after a head; i, j and frame are untouched."""
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, cycles=7, transient=2, window=(2, 4))
    kept = range(2, 5)
    write = lambda out, chunks, cycles, head=None, force_frames=kept: \
        netcdf.write_cycle_contacts(
            out, [d / f"chunk{k:04d}.cycle_contacts.dump" for k in chunks],
            columns=TEXT_CONTACTS, steps_per_cycle=r.P, transient=2, cycles=cycles,
            n_atoms=r.n_atoms, attrs=ATTRS, head=head, force_frames=force_frames)
    write(tmp_path / "all.nc", range(r.n_chunks), 7, force_frames=None)
    if held:
        write(tmp_path / "earlier.nc", range(held), 4)
        write(tmp_path / "window.nc", range(held, r.n_chunks), 7,
              netcdf.Head(tmp_path / "earlier.nc", 4))
    else:
        write(tmp_path / "window.nc", range(r.n_chunks), 7)
    with xr.open_dataset(tmp_path / "all.nc") as every, \
            xr.open_dataset(tmp_path / "window.nc") as window:
        assert (every.force_first_frame, every.force_frames) == (0, 6)
        assert (window.force_first_frame, window.force_frames) == (2, 3)
        for name in ("i", "j", "frame"):
            np.testing.assert_array_equal(window[name], every[name])
        inside = np.isin(every["frame"].values, kept)
        for name in ("fn", "ft"):
            np.testing.assert_array_equal(window[name][inside], every[name][inside])
            assert np.isnan(window[name][~inside]).all() and inside.any()
            assert (every["frame"].values < 2).any() and (every["frame"].values > 4).any()
    # a head that dropped forces that the store it would head keeps is refused
    write(tmp_path / "short.nc", range(3), 6)
    with pytest.raises(ValueError, match=r"keeps the forces of its frames range\(2, 5\), "
                                         r"not range\(0, 5\) of the 5 it would give"):
        write(tmp_path / "every.nc", [3], 7, netcdf.Head(tmp_path / "short.nc", 6), None)


# -- traj.nc encodings (config sampling.traj_format, sampling.traj_bits)

def traj_in(run, name, encoding=netcdf.AMBER):
    """The synthetic run's traj.nc written as ``name`` in ``encoding``."""
    d, out, r = run
    netcdf.write_traj(out / name, d / "initial_atoms.dump",
                      [d / f"chunk{k:04d}.strobe.dump" for k in range(r.n_chunks)],
                      static_columns=lammps.STATIC_COLUMNS, strobe_columns=lammps.STROBE_COLUMNS,
                      steps_per_cycle=r.P, transient=r.transient, cycles=r.cycles,
                      period=r.period, attrs=ATTRS, encoding=encoding)
    return out / name


def cycle_contacts_in(d, out, r):
    """The synthetic run's cycle_contacts.nc."""
    netcdf.write_cycle_contacts(out / "cycle_contacts.nc",
                                [d / f"chunk{k:04d}.cycle_contacts.dump" for k in range(r.n_chunks)],
                                columns=TEXT_CONTACTS, steps_per_cycle=r.P,
                                transient=r.transient, cycles=r.cycles, n_atoms=r.n_atoms,
                                attrs=ATTRS, initial=d / "initial_contacts.dump")
    return out / "cycle_contacts.nc"


def test_the_compressed_encoding_reads_back_every_value_of_the_amber_one(run):
    out = run[1]
    traj_in(run, "amber.nc")
    traj_in(run, "compressed.nc", netcdf.TrajEncoding(compressed=True))
    with netCDF4.Dataset(out / "amber.nc") as a, netCDF4.Dataset(out / "compressed.nc") as c:
        assert (a.data_model, c.data_model) == ("NETCDF3_64BIT_OFFSET", "NETCDF4")
        assert c["coordinates"].filters()["zlib"] and c["coordinates"].filters()["shuffle"]
        assert c["coordinates"].dtype == np.float64
    with netcdf.open_traj(out / "amber.nc") as a, netcdf.open_traj(out / "compressed.nc") as c:
        xr.testing.assert_identical(a, c)


@pytest.mark.parametrize("bits", [10, 23])
def test_significant_bits_round_the_coordinates_within_half_their_last_bit(run, bits):
    """BitRound keeps ``bits`` mantissa bits: |x - x'| <= 2^-(bits + 1) |x|, rounding
    to nearest; every other variable is as stored, the rotation too."""
    exact = traj_in(run, "exact.nc")
    rounded = traj_in(run, "rounded.nc", netcdf.TrajEncoding(compressed=True,
                                                             significant_bits=bits))
    with netcdf.open_traj(exact) as exact, netcdf.open_traj(rounded) as got:
        err = np.abs(got["coordinates"].values - exact["coordinates"].values)
        assert (err <= 2.0 ** -(bits + 1) * np.abs(exact["coordinates"].values)).all()
        assert err.max() > 0
        for name in ("time", "cell_lengths", "cell_origin", "rotation", "ncontacts", "radius"):
            xr.testing.assert_identical(got[name], exact[name])


def test_significant_bits_need_the_compressed_encoding():
    with pytest.raises(ValueError, match="significant_bits needs the compressed encoding"):
        netcdf.TrajEncoding(significant_bits=20)


@pytest.mark.parametrize("encoding", [netcdf.TrajEncoding(compressed=True),
                                      netcdf.TrajEncoding(compressed=True, significant_bits=20)])
def test_a_compressed_store_extends_from_its_head_exact_or_rounded_alike(tmp_path, encoding):
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, cycles=7, transient=2, window=(3, 5))
    kw = dict(static_columns=lammps.STATIC_COLUMNS, strobe_columns=lammps.STROBE_COLUMNS,
              steps_per_cycle=r.P, transient=2, period=r.period, attrs=ATTRS)
    strobe = lambda chunks: [d / f"chunk{k:04d}.strobe.dump" for k in chunks]
    initial = d / "initial_atoms.dump"
    netcdf.write_traj(tmp_path / "all.nc", initial, strobe(range(4)), cycles=7,
                      encoding=encoding, **kw)
    netcdf.write_traj(tmp_path / "earlier.nc", initial, strobe(range(2)), cycles=4,
                      encoding=encoding, **kw)
    head = netcdf.Head(tmp_path / "earlier.nc", 4)
    netcdf.write_traj(tmp_path / "extended.nc", initial, strobe(range(2, 4)), cycles=7,
                      encoding=encoding, head=head, **kw)
    with netcdf.open_traj(tmp_path / "all.nc") as a, netcdf.open_traj(tmp_path / "extended.nc") as b:
        xr.testing.assert_identical(a, b)
    if encoding.significant_bits:  # rounded frames cannot head an exact store ...
        with pytest.raises(ValueError, match=r"earlier.nc holds coordinates rounded to 20 "
                                             r"bits, which a store in TrajEncoding\(compressed"
                                             r"=False, significant_bits=None\) cannot take"):
            netcdf.write_traj(tmp_path / "amber.nc", initial, strobe(range(2, 4)), cycles=7,
                              head=head, **kw)
    # ... but exact ones head any: a run's traj_format can change after it was stored
    netcdf.write_traj(tmp_path / "amber.nc", initial, strobe(range(2)), cycles=4, **kw)
    netcdf.write_traj(tmp_path / "re-encoded.nc", initial, strobe(range(2, 4)), cycles=7,
                      encoding=encoding, head=netcdf.Head(tmp_path / "amber.nc", 4), **kw)
    with netcdf.open_traj(tmp_path / "all.nc") as a, \
            netcdf.open_traj(tmp_path / "re-encoded.nc") as b:
        xr.testing.assert_identical(a, b)


# -- traj.nc on a period grid (config sampling.traj_period)

class HandSeries:
    """A stand-in for analysis.dynamics.grid_store.GridReader with answers known from
    the frames alone: phi = the mean x of the frame, the TMSD = the mean squared move
    of every atom from the frame before, changed = x above 10; and one more variable,
    the sum of every frame's rotations, which a store that extends the file goes on
    from."""

    def __init__(self, radius, wall, n_frames):
        self.previous, self.turned = None, np.zeros(len(radius))

    def __call__(self, xy, rotation):
        tmsd = np.nan if self.previous is None else ((xy - self.previous) ** 2).sum(1).mean()
        self.previous = xy
        self.turned = self.turned + rotation
        return xy[:, 0].mean(), tmsd, xy[:, 0] > 10

    def readings(self, blocks, xy_of, rotation_of):
        for block in blocks:
            yield block, [self(*frame) for frame in zip(xy_of(block), rotation_of(block))]

    def variables(self):
        return {"turned": (("atom",), self.turned)}, {"hand_series": 1}

    def resume(self, ds, cycles):
        self.turned = np.asarray(ds["turned"][:])
        self.previous = np.asarray(ds["coordinates"][-1, :, :2])


SPARSE_RUN = dict(cycles=30, transient=2, window=(2, 4), chunk_cycles=10)
COMPRESSED = netcdf.TrajEncoding(compressed=True)


def sparse_store(d, out, chunks, cycles, keep, head=None, encoding=COMPRESSED, period=8,
                 series=HandSeries):
    kw = dict(static_columns=lammps.STATIC_COLUMNS, strobe_columns=lammps.STROBE_COLUMNS,
              steps_per_cycle=100, transient=2, period=2.0, attrs=ATTRS)
    netcdf.write_traj(out, d / "initial_atoms.dump",
                      [d / f"chunk{k:04d}.strobe.dump" for k in chunks], cycles=cycles,
                      encoding=encoding, head=head,
                      sparse=netcdf.SparseTraj(keep, series, period), **kw)
    return out


def keep_of(n_kept):
    """Kept cycles 0-3, every third after, and each chunk's last (cycles 10, 20, 30)."""
    k = np.arange(n_kept)
    return (k < 4) | (k % 3 == 0) | ((k + 2) % 10 == 0) | (k == n_kept - 1)


def test_a_store_on_a_period_grid_keeps_its_frames_and_every_cycles_series(tmp_path):
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, **SPARSE_RUN)
    every = traj_in((d, tmp_path, r), "every.nc", COMPRESSED)
    keep = keep_of(29)
    sparse = sparse_store(d, tmp_path / "sparse.nc", range(3), 30, keep)
    with netcdf.open_traj(every) as a, netcdf.open_traj(sparse) as b:
        kept = a.isel(frame=np.flatnonzero(keep))
        for name in ("coordinates", "time", "rotation", "ncontacts", "cell_lengths"):
            xr.testing.assert_identical(b[name], kept[name])
        np.testing.assert_array_equal(b["cycle"], np.arange(2, 31))
        xy = a["coordinates"].values[:, :, :2]
        np.testing.assert_array_equal(b["phi_cycle"], xy[:, :, 0].mean(axis=1))
        np.testing.assert_array_equal(b["tmsd_cycle"][:-1],
                                      ((xy[1:] - xy[:-1]) ** 2).sum(2).mean(1))
        assert np.isnan(b["tmsd_cycle"][-1])
        np.testing.assert_array_equal(b["voronoi_changed"], xy[:, :, 0] > 10)
        np.testing.assert_allclose(b["turned"], a["rotation"].sum("frame"), rtol=1e-12)
        assert b.attrs["traj_period"] == 8 and b.attrs["hand_series"] == 1


def test_a_store_on_a_period_grid_extends_from_its_head(tmp_path):
    """Through cycle 20 first, then to 30 from that file and the last chunk's dumps:
    the same file as one store of every dump, the series going on across the join."""
    d = tmp_path / "dumps"
    d.mkdir()
    synthetic_run(d, **SPARSE_RUN)
    whole = sparse_store(d, tmp_path / "whole.nc", range(3), 30, keep_of(29))
    earlier = sparse_store(d, tmp_path / "earlier.nc", range(2), 20, keep_of(19))
    extended = sparse_store(d, tmp_path / "extended.nc", [2], 30, keep_of(29),
                            head=netcdf.Head(earlier, 20))
    with netcdf.open_traj(whole) as a, netcdf.open_traj(extended) as b:
        xr.testing.assert_identical(a, b)
    with pytest.raises(ValueError, match=r"earlier.nc holds frames on the grid of period 8, "
                                         r"not 16 \(sampling.traj_period\)"):
        sparse_store(d, tmp_path / "other.nc", [2], 30, keep_of(29),
                     head=netcdf.Head(earlier, 20), period=16)
    dropped = keep_of(19)
    dropped[-1] = False
    sparse_store(d, tmp_path / "no-end.nc", range(2), 20, dropped)
    with pytest.raises(ValueError, match="no-end.nc holds no frame at cycle 20"):
        sparse_store(d, tmp_path / "other.nc", [2], 30, keep_of(29),
                     head=netcdf.Head(tmp_path / "no-end.nc", 20))


def grid_reader(workers=0):
    """The store's own reader at m = 2 (short lags up to 12 at P = 8: pairs across
    the join at cycle 20 of an extended store), ``workers`` tessellating processes."""
    return functools.partial(grid_store.GridReader, period=8, overlap_a=0.05, dense=2,
                             workers=workers)


BITS = netcdf.TrajEncoding(compressed=True, significant_bits=20)


def grid_keep(n_kept):
    """The multiples of 8, the window's frames and the last (the workflow's rule,
    analysis.store.run_files.frames_kept): the frame 18 of a store through cycle 20
    is no longer kept once the run goes on to 30."""
    k = np.arange(n_kept)
    return run_files.frames_on_period_grid(n_kept, 8) | (k < 3) | (k == n_kept - 1)


def test_a_store_on_a_period_grid_tessellates_in_processes_as_in_one(tmp_path):
    """The store's own reader (a tessellation of every frame, the pairs' sums) with two
    processes tessellating ahead writes the file it writes alone, and its series
    are those of the frames read one by one from the every-frame file."""
    d = tmp_path / "dumps"
    d.mkdir()
    every = traj_in((d, tmp_path, synthetic_run(d, **SPARSE_RUN)), "every.nc", COMPRESSED)
    stores = {workers: sparse_store(d, tmp_path / f"workers{workers}.nc", range(3), 30,
                                    keep_of(29), series=grid_reader(workers))
              for workers in (0, 2)}
    with netcdf.open_traj(stores[0]) as alone, netcdf.open_traj(stores[2]) as ahead, \
            netcdf.open_traj(every) as a:
        xr.testing.assert_identical(alone, ahead)
        one_by_one = aging.CycleSeries(a["radius"].values, a["wall"].values == 1)
        mobile = np.flatnonzero(a["wall"].values == 0)
        xy = a["coordinates"].values[:, :, :2]
        labels = neighbour_set_hashes(xy, a["radius"].values, mobile)
        phi, tmsd, changed = zip(*(one_by_one.add(*frame) for frame in zip(xy, labels)))
        np.testing.assert_array_equal(alone["phi_cycle"], phi)
        np.testing.assert_array_equal(alone["tmsd_cycle"][:-1], tmsd[1:])
        flags = np.zeros(xy.shape[:2], dtype=bool)
        for k, moved in enumerate(changed):
            flags[k, mobile[moved]] = True
        np.testing.assert_array_equal(alone["voronoi_changed"], flags)
        assert alone["voronoi_changed"].values.any()
        assert alone["short_origins"][0] == 29 and alone.attrs["pair_overlap_a"] == 0.05
        assert alone.sizes["held"] == grid_store.frames_held(29, 8, dense=2)


def test_a_store_on_a_period_grid_extends_its_sums_from_its_head(tmp_path):
    """The store's own reader, coordinates rounded to 20 bits: through cycle 20 first,
    then to 30 from that file and the last chunk's dumps gives the file of one store
    of every dump, sums and held frames included; its pass equals the pass over the
    every-frame file (the sums come from the positions as stored)."""
    d = tmp_path / "dumps"
    d.mkdir()
    r = synthetic_run(d, **SPARSE_RUN)
    keep29, keep19 = (grid_keep(n) for n in (29, 19))
    store = functools.partial(sparse_store, d, encoding=BITS, series=grid_reader())
    whole = store(tmp_path / "whole.nc", range(3), 30, keep29)
    earlier = store(tmp_path / "earlier.nc", range(2), 20, keep19)
    extended = store(tmp_path / "extended.nc", [2], 30, keep29, head=netcdf.Head(earlier, 20))
    with netcdf.open_traj(whole) as a, netcdf.open_traj(extended) as b:
        xr.testing.assert_identical(a, b)
        assert a.sizes["frame"] == keep29.sum() < 29
    exact = store(tmp_path / "exact.nc", range(2), 20, keep19, encoding=COMPRESSED)
    with pytest.raises(ValueError, match="exact.nc is on a period grid with coordinates "
                                         "at 52 bits, .* only at the same"):
        store(tmp_path / "other.nc", [2], 30, keep29, head=netcdf.Head(exact, 20))
    every = traj_in((d, tmp_path, r), "every.nc", BITS)
    contacts = cycle_contacts_in(d, tmp_path, r)
    on_grid = streaming.streamed_dynamics_dataset(whole, contacts, 0.05, dense=2)
    at_every = streaming.streamed_dynamics_dataset(every, contacts, 0.05, dense=2)
    assert on_grid.attrs.pop("origin_period") == 8
    at_every.attrs.pop("origin_period")
    frame_read = ["moving_cycle", "wall_height_cycle"]  # there where the frames are only
    xr.testing.assert_allclose(on_grid.drop_vars(frame_read), at_every.drop_vars(frame_read),
                               rtol=1e-12, atol=0)
    assert (on_grid["tmsd"].values[1:] > 0).all()


def test_a_store_on_a_period_grid_needs_the_compressed_encoding(tmp_path):
    d = tmp_path / "dumps"
    d.mkdir()
    synthetic_run(d, **SPARSE_RUN)
    with pytest.raises(ValueError, match="needs the compressed encoding"):
        sparse_store(d, tmp_path / "amber.nc", range(3), 30, keep_of(29),
                     encoding=netcdf.AMBER)
    assert not (tmp_path / "amber.nc").exists()


def test_the_zone_checks_positions_are_in_cm(run):
    # The synthetic dumps place every disk at x in [-5, 30] cm, y in [0, 40] cm; read
    # through the AMBER scale factor they would be 1e8 times that (the zone check's
    # first reader did so: every MSD 1e16 too large, every run mobile).
    from analysis.report.zone_check import mobile_positions
    d, out, r = run
    convert_traj(d, out, r)
    xy = mobile_positions(out / "traj.nc")
    assert xy.shape[1:] == (8, 2)
    assert xy[..., 0].min() >= -5 and xy[..., 0].max() <= 30
    assert xy[..., 1].min() >= 0 and xy[..., 1].max() <= 40
