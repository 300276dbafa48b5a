"""The contact law and the disk mechanics as the Debian LAMMPS runs them, through the
project's own templates, against independent calculations."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analysis.simulate.engines import lammps
from shear_workflow.scripting import TEMPLATE_ROOT

pytestmark = pytest.mark.engine

KN, GAMMA_N, RHO = 2e8, 11900.0, 1.0
DT = 4e-5


def read_dump(path):
    """(columns, frames): frames is an array [frame, row, column] of a LAMMPS dump
    whose frames all have the same number of rows (true for the probe)."""
    lines = path.read_text().splitlines()
    n = int(lines[3])
    columns = lines[8].split()[2:]
    frame_len = 9 + n
    frames = [np.loadtxt(lines[k + 9:k + frame_len], ndmin=2)
              for k in range(0, len(lines), frame_len)]
    return columns, np.array(frames)


def run_probe(tmp_path, mode, mu, **kw):
    files = {"atoms": "atoms.dump", "pair": "pair.dump"}
    params = lammps.probe_params(mode, mu, files, timestep=DT, **kw)
    (tmp_path / "probe.in").write_text(
        lammps.render(TEMPLATE_ROOT / "lammps", "probe.in.j2", params))
    lammps.run("probe.in", "log.lammps", cwd=tmp_path)
    cols, atoms = read_dump(tmp_path / "atoms.dump")
    atoms = {c: atoms[:, :, k] for k, c in enumerate(cols)}
    return params, atoms, tmp_path / "pair.dump"


def hertz_collision(d, speed):
    """Independent integration of the paper's normal law for two equal disks meeting
    head-on: m_eff delta'' = -sqrt(R* delta) (kn delta + m_eff gamma_n delta').
    Returns (contact duration, restitution coefficient)."""
    m_eff = RHO * np.pi * d**2 / 4 / 2
    r_eff = d / 4

    def rhs(t, y):
        delta, rate = y
        force = np.sqrt(r_eff * max(delta, 0.0)) * (KN * delta + m_eff * GAMMA_N * rate)
        return [rate, -force / m_eff]

    def separated(t, y):
        return y[0]
    separated.terminal, separated.direction = True, -1
    sol = solve_ivp(rhs, (0, 1e-2), [0.0, speed], events=separated, rtol=1e-11,
                    atol=1e-14, first_step=1e-9, max_step=1e-6)
    t_end = sol.t_events[0][0]
    return t_end, -sol.y_events[0][0][1] / speed


def test_head_on_collision_matches_independent_hertz_integration(tmp_path):
    d, speed = 1.0, 10.0
    _, atoms, _ = run_probe(tmp_path, "collision", 0.5, d1=d, d2=d, speed=speed,
                            steps=2000)
    gap = atoms["x"][:, 1] - atoms["x"][:, 0] - d  # < 0 while in contact
    t = np.arange(gap.size) * DT
    crossings = np.flatnonzero(np.diff(np.sign(gap)) != 0)
    assert crossings.size == 2, "exactly one contact, entered and left"
    # Linear interpolation of the zero crossings: O(dt^2), far below the 1 % asked.
    t_in, t_out = (t[k] - gap[k] * DT / (gap[k + 1] - gap[k]) for k in crossings)
    v_rel_after = atoms["vx"][-1, 1] - atoms["vx"][-1, 0]
    duration, restitution = hertz_collision(d, speed)
    assert t_out - t_in == pytest.approx(duration, rel=0.01)
    assert v_rel_after / speed == pytest.approx(restitution, rel=0.01)
    # engine-notes.md: about 8.8e-4 s and 0.908 on both engines
    assert duration == pytest.approx(8.8e-4, rel=0.02)
    assert restitution == pytest.approx(0.908, abs=0.005)


@pytest.mark.parametrize("mu", [0.1, 10.0])
def test_tangential_force_saturates_at_coulomb_limit(tmp_path, mu):
    # Disk 2 is carried round disk 1 at constant overlap: once the tangential spring
    # has stretched to mu |Fn| / kt, the contact slides and |Ft| = mu |Fn| exactly.
    _, _, pair = run_probe(tmp_path, "slide", mu, overlap=0.002, speed=5.0, steps=3000)
    _, forces = read_dump(pair)
    fn, ft = forces[:, 0, 0], forces[:, 0, 1]
    assert np.all(fn > 0)
    ratio = ft / (mu * fn)
    assert ratio.max() <= 1 + 1e-9
    sliding = ratio > 0.5
    assert sliding[-1000:].all(), "the drive is long enough to reach sliding"
    np.testing.assert_allclose(ratio[-1000:], 1.0, rtol=1e-6)


def test_frictionless_contact_has_no_tangential_force(tmp_path):
    _, _, pair = run_probe(tmp_path, "slide", 0.0, overlap=0.002, speed=5.0, steps=500)
    _, forces = read_dump(pair)
    assert np.all(forces[:, 0, 0] > 0)
    assert np.all(forces[:, 0, 1] == 0.0)


# the spin probe: a 1.4 cm disk spun against a 1 cm one
SPIN_PROBE = dict(d1=1.4, overlap=0.002, speed=5.0, steps=400)


def assert_disk_mass_and_inertia(atoms, d1=SPIN_PROBE["d1"]):
    """Masses rho pi r^2 (to 1e-12) and, from the spin probe's torque and angular
    velocity, inertia m r^2 / 2 (to 1e-6) of the first disk."""
    r = d1 / 2
    mass = atoms["mass"][0, 0]
    assert mass == pytest.approx(RHO * np.pi * r**2, rel=1e-12)
    assert atoms["mass"][0, 1] == pytest.approx(RHO * np.pi * 0.5**2, rel=1e-12)
    # Velocity Verlet: omega(n+1) - omega(n) = dt (tq(n) + tq(n+1)) / (2 I).
    omega, torque = atoms["omegaz"][:, 0], atoms["tqz"][:, 0]
    impulse = DT * 0.5 * (torque[1:] + torque[:-1])
    used = np.abs(impulse) > 1e-3 * np.abs(impulse).max()
    np.testing.assert_allclose(impulse[used] / np.diff(omega)[used], mass * r**2 / 2,
                               rtol=1e-6)


def test_engine_uses_disk_mass_and_disk_inertia(tmp_path):
    _, atoms, _ = run_probe(tmp_path, "spin", 0.5, **SPIN_PROBE)
    assert_disk_mass_and_inertia(atoms)
