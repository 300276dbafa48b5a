"""The walls' drive through both engines' templates: each driven wall disk (bottom and
side walls) sits on x0 + A sin(omega t) at every frame, with A = gamma0 (pivot - y0)
on the side walls and gamma0 (pivot - bottom) on the bottom wall, for both drives
(protocol.wall_drive) and across a chunk's restart."""

import shutil

import numpy as np
import pytest

from analysis.common import dumps
from analysis.simulate.engines import lammps, liggghts
from analysis.simulate.protocol import RunSpec, chunk_bounds, window_outputs
from shear_workflow.scripting import TEMPLATE_ROOT

ENGINES = {"lammps": lammps, "liggghts": liggghts}
BOTTOM, SIDE = 3, 5
# The dumps print 12 significant digits of coordinates up to about 20 cm (2e-11 cm);
# a drive one step out of phase would be A omega dt, about 1e-4 cm here.
ORBIT_TOLERANCE = 1e-9  # cm
pytestmark = pytest.mark.engine


def spec(wall_drive: str) -> RunSpec:
    """100 disks driven fast (T = 500 steps), two chunks of one cycle, both in the
    window: a frame at maximal strain and one at the cycle's end in each chunk."""
    return RunSpec(mu=0.1, seed=3, cycles=2, n_mobile=100, d_small=1, d_big=1.4,
                   small_fraction=2 / 3, density=1, kn=2e8, gamma_n=11900.0,
                   pressure=98100, strain_amplitude=0.05, strain_rate=5.0, timestep=8e-5,
                   compaction_time=0.2, settle_time=0.02, compaction_mu=0.0, spin=1.0,
                   transient_cycles=0, window_cycles=2, samples_per_cycle=4,
                   chunk_cycles=1, wall_drive=wall_drive)


POSITIONS = {k: k for k in ("id", "xu", "yu")}


def frames(path, steps, n_atoms: int) -> list[dict]:
    """The dump's frames, one at each of ``steps`` (read_sequence checks it), each
    {column: values in atom-id order}."""
    return [block.frame(k)
            for block in dumps.read_sequence([path], POSITIONS, "atom", steps, rows=n_atoms)
            for k in range(len(block))]


def names(tag: str) -> dict:
    files = {k: f"{tag}.{k}" for k in (*lammps.CHUNK_OUTPUTS, "data", "input", "log",
                                       "atoms", "geometry")}
    return files


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("wall_drive", ["oscillator", "move"])
def test_driven_walls_follow_the_drive_across_chunks(tmp_path, engine, wall_drive):
    adapter = ENGINES[engine]
    if shutil.which(adapter.BINARY) is None:
        pytest.skip(f"the {engine} binary is not installed")
    s = spec(wall_drive)
    geometry = adapter.run_preparation(tmp_path, s, TEMPLATE_ROOT / engine, names("prepare"))
    previous = "prepare.restart"
    errors = []
    rest = dumps.read_frame(tmp_path / "prepare.atoms", dict(POSITIONS, type="type")).columns
    n_atoms, per_cycle = len(rest["id"]), s.steps.per_cycle
    driven = np.isin(rest["type"], (BOTTOM, SIDE))
    amplitude = s.strain_amplitude * np.where(rest["type"] == BOTTOM, geometry["pivot"] - geometry["bottom"],
                                              geometry["pivot"] - rest["yu"])
    for chunk in range(2):
        files = dict(names(f"chunk{chunk}"), previous_restart=previous)
        adapter.run_chunk(tmp_path, s, TEMPLATE_ROOT / engine, chunk, geometry, files)
        previous = files["restart"]
        c0, c1 = chunk_bounds(s.cycles, s.chunk_cycles)[chunk]
        quarter = window_outputs((c0, c1), s.window, s.steps)[1]
        for kind, phase, steps in (
                ("strobe", 0.0, range((c0 + 1) * per_cycle, c1 * per_cycle + 1, per_cycle)),
                ("quarter", 1.0, range(quarter.first, quarter.last + 1, per_cycle))):
            for f in frames(tmp_path / files[kind], steps, n_atoms):
                moved = f["xu"] - rest["xu"] - phase * amplitude
                errors.append(np.abs(moved[driven]).max())
                # the walls never move in y
                errors.append(np.abs(f["yu"] - rest["yu"])[driven].max())
    assert len(errors) == 2 * (2 + 2)  # a cycle's end and its maximal strain, per chunk
    assert max(errors) < ORBIT_TOLERANCE
