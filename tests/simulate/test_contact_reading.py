"""The exact contact-state reading on LAMMPS: contact forces taken at force time by the
templates' sampler (templates/lammps/contact_sampler.py.j2), checked on a small sheared
pack against an independent reconstruction from a per-atom dump of the same steps,
against the end-of-step reading it replaces, and across MPI rank counts."""

import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from analysis.common import contact_states as states
from analysis.common.dumps import iter_record_frames
from analysis.simulate.engines import lammps, shared
from analysis.simulate.protocol import RunSpec
from analysis.simulate.scene import box_width
from conftest import ROOT

TEMPLATES = ROOT / "templates/lammps"
EPS = states.EPS
GAMMA_N = 11900.0
PREPARED = dict(data="scene.data", input="prepare.in", log="log.prepare.lammps",
                atoms="initial_atoms.dump", geometry="geometry.json",
                restart="prepared.restart")
pytestmark = [pytest.mark.engine,
              pytest.mark.skipif(shutil.which(lammps.BINARY) is None,
                                 reason="the LAMMPS binary is not installed")]


def spec_at(mu: float, ranks: int = 1) -> RunSpec:
    """100 disks driven fast (T = 500 steps), one cycle of transient and one of
    window with 20 samples: a sheared pack with sliding and locked contacts."""
    return RunSpec(mu=mu, seed=5, cycles=2, n_mobile=100, d_small=1, d_big=1.4,
                   small_fraction=2 / 3, density=1, kn=2e8, gamma_n=GAMMA_N,
                   pressure=98100, strain_amplitude=0.05, strain_rate=5.0, timestep=8e-5,
                   compaction_time=0.2, settle_time=0.02, compaction_mu=0.0, spin=1.0,
                   transient_cycles=1, window_cycles=1, samples_per_cycle=20,
                   chunk_cycles=2, ranks=ranks)


def run_window_chunk(d: Path, spec: RunSpec, prepared: Path) -> SimpleNamespace:
    """The window chunk rendered by the adapter, with the end-of-step dumps added;
    run from the prepared restart in ``d``."""
    d.mkdir()
    for name in ("prepared.restart", "geometry.json"):
        shutil.copy(prepared / name, d / name)
    files = {k: f"chunk0000.{k}" for k in lammps.CHUNK_OUTPUTS}
    files.update(previous_restart="prepared.restart", sampler="chunk0000.sampler.py")
    geometry = json.loads((d / "geometry.json").read_text())
    p = lammps.chunk_params(spec, box_width(spec.n_mobile), 0, geometry, files)
    extra = lammps.end_of_step_reading(spec.steps.per_sample, p.samples.first, "eos.dump",
                                       atoms="atoms.dump")
    text = lammps.render(TEMPLATES, "chunk.in.j2", p).replace("# ---- Run", extra + "# ---- Run")
    (d / "chunk.in").write_text(text)
    (d / files["sampler"]).write_text(
        lammps.render(TEMPLATES, "contact_sampler.py.j2", lammps.sampler_params(p)))
    lammps.run("chunk.in", "log.chunk", ranks=spec.ranks, cwd=d)
    shared.merge_rank_records(d / files["samples"], spec.ranks)
    return SimpleNamespace(dir=d, samples=d / files["samples"], steps=range(
        p.samples.first, p.samples.last + 1, spec.steps.per_sample))


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    """The pack compacted and settled once per mu (the preparation is mu's own)."""
    out = {}
    for mu in (1e-3, 0.1):
        d = tmp_path_factory.mktemp(f"prepare-{mu:g}")
        lammps.run_preparation(d, spec_at(mu), TEMPLATES, PREPARED)
        out[mu] = d
    return out


@pytest.fixture(scope="module")
def window(prepared, tmp_path_factory):
    return {mu: run_window_chunk(tmp_path_factory.mktemp(f"window-{mu:g}") / "one",
                                 spec_at(mu), d) for mu, d in prepared.items()}


def records(path) -> dict[int, np.ndarray]:
    return {step: rows for step, rows in iter_record_frames(path)}


def key(a, b):
    return np.minimum(a, b).astype(np.int64) * 100_000 + np.maximum(a, b)


def text_frames(path, n_columns):
    """{step: rows [n, n_columns]} of a text dump written with %.17g."""
    out, lines = {}, Path(path).read_text().splitlines()
    i = 0
    while i < len(lines):
        step, n = int(lines[i + 1]), int(lines[i + 3])
        rows = np.array([line.split() for line in lines[i + 9:i + 9 + n]], float)
        out[step] = rows.reshape(n, n_columns)
        i += 9 + n
    return out


def ratio(fn, ft, mu):
    with np.errstate(divide="ignore", invalid="ignore"):  # fn = 0: not touching
        return ft / (mu * np.abs(fn))


@pytest.mark.parametrize("mu", [1e-3, 0.1])
def test_sliding_records_sit_on_the_cap(window, mu):
    run = window[mu]
    frames = records(run.samples)
    assert list(frames) == list(run.steps)
    rows = np.concatenate(list(frames.values()))
    touching = rows["fn"] != 0
    r = ratio(rows["fn"][touching], rows["ft"][touching], mu)
    sliding = r >= 1 - EPS
    # Both states are exercised (at mu = 1e-3 about 2% of the samples are locked).
    assert sliding.sum() > 100 and (~sliding).sum() > 20
    # Round-off of the cap fn * mu / |Ft| rescaling: a few ulps, far inside 1e-9.
    np.testing.assert_allclose(r[sliding], 1.0, rtol=0, atol=1e-9)
    # Nothing between: the states separate cleanly at eps = 1e-6.
    assert r[~sliding].max() < 1 - 10 * EPS


@pytest.mark.parametrize("mu", [1e-3, 0.1])
def test_locked_records_equal_a_half_step_reconstruction(window, mu):
    """Below the cap the force-time |Ft| is the end-of-step one with the tangential
    damping evaluated at the half-step velocities v - dt/2 f/m, omega - dt/2 tau/I
    (I = m r^2 / 2), rebuilt here from the per-atom dump of the same step: for mobile
    pairs whose end-of-step value was not clipped (clipped ones lost the spring
    part), and so independent of the sampler's own evaluation."""
    spec, run = spec_at(mu), window[mu]
    dt, gamma_t = spec.timestep, GAMMA_N / 2
    eos, atoms = text_frames(run.dir / "eos.dump", 6), text_frames(run.dir / "atoms.dump", 11)
    sampled = records(run.samples)
    checked = 0
    for step in run.steps:
        a = atoms[step]
        n_mobile = spec.n_mobile  # mobile atoms come first in the data file
        m, rad, x, y, vx, vy, w, fx, fy, tq = (a[:, k] for k in range(1, 11))
        i, j = eos[step][:, 0].astype(int) - 1, eos[step][:, 1].astype(int) - 1
        fn_e, fs1, fs2, ft_e = (eos[step][:, k] for k in (2, 3, 4, 5))
        keep = (i < n_mobile) & (j < n_mobile) & (fn_e != 0) & (ratio(fn_e, ft_e, mu) < 1 - 1e-9)
        i, j, fs1, fs2 = i[keep], j[keep], fs1[keep], fs2[keep]
        dx, dy = x[i] - x[j], y[i] - y[j]
        r = np.hypot(dx, dy)
        meff = m[i] * m[j] / (m[i] + m[j])
        poly = np.sqrt((rad[i] + rad[j] - r) * rad[i] * rad[j] / (rad[i] + rad[j]))

        def vtr(vx, vy, w):
            rvx, rvy = vx[i] - vx[j], vy[i] - vy[j]
            vn = (rvx * dx + rvy * dy) / r**2
            wr = (rad[i] * w[i] + rad[j] * w[j]) / r
            return rvx - vn * dx + dy * wr, rvy - vn * dy - dx * wr

        full = vtr(vx, vy, w)
        half = vtr(vx - dt / 2 * fx / m, vy - dt / 2 * fy / m,
                   w - dt / 2 * tq / (0.5 * m * rad**2))
        ft_half = np.hypot(fs1 - poly * meff * gamma_t * (half[0] - full[0]),
                           fs2 - poly * meff * gamma_t * (half[1] - full[1]))
        s = sampled[step]
        lookup = dict(zip(key(s["id1"], s["id2"]).tolist(), zip(s["fn"], s["ft"])))
        fn_s, ft_s = np.array([lookup[k] for k in key(i + 1, j + 1).tolist()]).T
        locked = ratio(fn_s, ft_s, mu) < 1 - EPS
        # %.17g text and the reconstruction's own round-off: ~1e-13 relative.
        np.testing.assert_allclose(ft_half[locked], ft_s[locked], rtol=1e-9)
        checked += locked.sum()
    # Enough locked samples that the comparison is not vacuous: 8 at mu = 1e-3, where
    # 98% of the samples slide (24 before the disks were created spinning, December
    # 2026: another pack), each to 1e-9.
    assert checked >= 5


@pytest.mark.parametrize("mu", [1e-3, 0.1])
def test_the_end_of_step_reading_misses_sliding_samples(window, mu):
    """The reading this replaces, on the same steps: the same pairs, but far fewer
    of them sliding (about half of the truly sliding ones read as locked)."""
    run = window[mu]
    eos, sampled = text_frames(run.dir / "eos.dump", 6), records(run.samples)
    slid = {"force time": 0, "end of step": 0}
    for step in run.steps:
        e, s = eos[step], sampled[step]
        assert set(key(e[:, 0], e[:, 1]).tolist()) == set(key(s["id1"], s["id2"]).tolist())
        slid["end of step"] += int((ratio(e[:, 2], e[:, 5], mu)[e[:, 2] != 0] >= 1 - EPS).sum())
        slid["force time"] += int((ratio(s["fn"], s["ft"], mu)[s["fn"] != 0] >= 1 - EPS).sum())
    # Measured on the default scene: 46% against 92% at mu = 1e-3, 12% against 24% at
    # mu = 0.1; on this pack 2963 against 3848 sliding samples at mu = 1e-3 (0.77,
    # walls driven as oscillators). A tenth fewer is far outside what round-off could
    # do: one rank and two, apart by round-off, read every state alike (below).
    assert slid["end of step"] < 0.9 * slid["force time"]


def test_one_and_two_ranks_give_the_same_records(prepared, tmp_path):
    """Two MPI ranks each sample their own pairs; joined, they are one rank's records
    and states at every step. The two trajectories part at round-off (another order
    of summation), grown to ~1e-10 of the force scale in 1000 steps."""
    mu = 0.1
    one = run_window_chunk(tmp_path / "one", spec_at(mu, ranks=1), prepared[mu])
    two = run_window_chunk(tmp_path / "two", spec_at(mu, ranks=2), prepared[mu])
    a, b = records(one.samples), records(two.samples)
    assert list(a) == list(b)
    for step in a:
        np.testing.assert_array_equal(a[step][["id1", "id2"]], b[step][["id1", "id2"]])
        state = lambda r: states.contact_states(r["fn"], r["ft"], mu)
        np.testing.assert_array_equal(state(a[step]), state(b[step]))
        scale = np.abs(a[step]["fn"]).max()
        np.testing.assert_allclose(b[step]["ft"], a[step]["ft"], rtol=0, atol=1e-8 * scale)
