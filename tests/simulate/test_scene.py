"""The generated scene: the preparation spin, and the data file the engines read."""

import numpy as np
import pytest

from shear_workflow import configuration
from analysis.common.data_file import atom_types, write_data
from analysis.simulate.protocol import cycle_period
from analysis.simulate.scene import build_scene


def test_spin_is_seeded_gaussian_on_the_mobile_disks_only():
    scene = build_scene(2000, seed=3, spin=0.25)
    omega, mobile = scene.omega, ~scene.is_wall
    assert np.all(omega[scene.is_wall] == 0)
    # The sample rms of 2000 Gaussians is within 1/sqrt(2 N) = 1.6 % (one sigma) of
    # the rms; 5 % is three sigma. The mean is within 0.25 / sqrt(2000) = 0.0056.
    assert np.sqrt(np.mean(omega[mobile] ** 2)) == pytest.approx(0.25, rel=0.05)
    assert abs(np.mean(omega[mobile])) < 3 * 0.25 / np.sqrt(2000)
    np.testing.assert_array_equal(omega, build_scene(2000, seed=3, spin=0.25).omega)
    assert not np.array_equal(omega, build_scene(2000, seed=4, spin=0.25).omega)


def test_spin_does_not_move_the_disks_of_a_seed():
    still, spinning = build_scene(300, seed=7), build_scene(300, seed=7, spin=1.0)
    assert still.omega is None
    for field in ("x", "y", "radius", "type"):
        np.testing.assert_array_equal(getattr(still, field), getattr(spinning, field))


def test_data_file_carries_the_spins_exactly(tmp_path):
    scene = build_scene(300, seed=7, spin=0.5)
    write_data(scene, tmp_path / "scene.data")
    lines = (tmp_path / "scene.data").read_text().splitlines()
    velocities = np.loadtxt(lines[lines.index("Velocities") + 2:])
    np.testing.assert_array_equal(velocities[:, 0], np.arange(1, scene.n_atoms + 1))
    np.testing.assert_array_equal(velocities[:, 1:6], 0.0)
    np.testing.assert_array_equal(velocities[:, 6], scene.omega)  # %.17g round-trips
    np.testing.assert_array_equal(atom_types(tmp_path / "scene.data"), scene.type)


def test_data_file_of_a_still_scene_has_no_velocities(tmp_path):
    write_data(build_scene(300, seed=7), tmp_path / "scene.data")
    assert "Velocities" not in (tmp_path / "scene.data").read_text()


@pytest.mark.parametrize("spin, expected", [(None, 0.25), (0.0, 0.0), (2.0, 2.0)])
def test_preparation_spin_defaults_to_half_the_strain_rate(spin, expected):
    protocol = {"strain_rate": 0.5, "rate_is": "mean"}
    if spin is not None:
        protocol["spin"] = spin
    assert configuration.preparation_spin(protocol) == expected


def test_a_peak_strain_rate_is_read_as_the_sinusoids_peak():
    """rate_is peak: the drive's mean |d gamma / dt| is 2 / pi of its peak, so the
    paper's 0.1 s^-1 at gamma0 = 0.05 gives T = 2 pi gamma0 / rate = pi s, not 2 s."""
    protocol = {"strain_rate": 0.1, "rate_is": "peak", "strain_amplitude": 0.05}
    mean = configuration.mean_strain_rate(protocol)
    assert mean == pytest.approx(0.2 / np.pi, rel=1e-15)
    assert cycle_period(0.05, mean) == pytest.approx(np.pi, rel=1e-15)
    assert configuration.mean_strain_rate(dict(protocol, rate_is="mean")) == 0.1
