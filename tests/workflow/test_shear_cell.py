"""The tiny scene, simulated by the real workflow: does the cell do what the Methods say?"""

import json

import numpy as np
import pytest
import xarray as xr
import yaml

from shear_workflow import configuration
from shear_workflow import layout
from shear_workflow import study
from analysis.simulate.protocol import chunk_bounds
from conftest import snakemake

pytestmark = [pytest.mark.workflow, pytest.mark.engine]


def runs(cfg):
    """(run, its layout fields: scene, mu, seed) of every run of ``cfg``."""
    for run in configuration.expand_runs(cfg):
        yield run, dict(scene=cfg["scene"], mu=run.mu_label, seed=run.seed)


def table(paths):
    """Rows of fix ave/time text files (comment lines skipped), concatenated."""
    return np.concatenate([np.loadtxt(p, comments="#", ndmin=2) for p in paths])


def chunk_files(workdir, cfg, run, where, suffix):
    n = len(chunk_bounds(run.cycles, cfg["execution"]["chunk_cycles"]))
    return [workdir / layout.chunk_file(suffix, chunk=k, **where) for k in range(n)]


def test_top_wall_pressure_is_the_imposed_pressure(tiny_run, tiny_config):
    # The control pushes with P; the pack's reaction, averaged over the kept cycles
    # (after the transient), must balance it: 2 % allows for the wall's residual
    # acceleration over so short a run.
    pressure = tiny_config["protocol"]["pressure"]
    per_cycle = 4000
    for run, where in runs(tiny_config):
        rows = table(chunk_files(tiny_run, tiny_config, run, where, ".wall.dat"))
        kept = rows[rows[:, 0] > tiny_config["sampling"]["transient_cycles"] * per_cycle]
        assert kept[:, 1].mean() == pytest.approx(pressure, rel=0.02), run


def test_bottom_wall_follows_the_sinusoidal_drive(tiny_run, tiny_config):
    protocol = tiny_config["protocol"]
    period = 4 * protocol["strain_amplitude"] / protocol["strain_rate"]
    for run, where in runs(tiny_config):
        geometry = json.loads((tiny_run / layout.engine_file("geometry.json", **where)).read_text())
        amplitude = protocol["strain_amplitude"] * (geometry["pivot"] - geometry["bottom"])
        rows = table(chunk_files(tiny_run, tiny_config, run, where, ".drive.dat"))
        t, x = rows[:, 1], rows[:, 2]
        expected = geometry["bottom_x"] + amplitude * np.sin(2 * np.pi * t / period)
        # 1e-9 of the amplitude: the wall is moved exactly, the only error is the
        # 15 digits of the log and the centre-of-mass sum.
        np.testing.assert_allclose(x - geometry["bottom_x"], expected - geometry["bottom_x"],
                                   rtol=0, atol=1e-9 * amplitude)
        assert np.abs(x - geometry["bottom_x"]).max() == pytest.approx(amplitude, rel=1e-3)
        assert t[-1] == pytest.approx(run.cycles * period)


def test_unstable_run_fails_with_the_engines_message(tmp_path, tiny_config):
    # dt = 4e-4 s is t_c / 1.3: refused by the guard, run anyway with the override.
    # The pack blows up during compaction; the job must fail with LAMMPS's own words
    # and leave no output that looks complete.
    cfg = json.loads(json.dumps(tiny_config))
    cfg["protocol"].update(timestep=4.0e-4, strain_rate=0.125, allow_unstable_timestep=True)
    cfg["sweep"]["mu"] = [1.0]
    path = tmp_path / "unstable.yaml"
    path.write_text(json.dumps(cfg))
    proc = snakemake(tmp_path, config=path, check=False)
    assert proc.returncode != 0
    assert "LAMMPS failed on prepare.in" in proc.stderr
    engine = tmp_path / layout.engine_dir(cfg["scene"], "1.0", 1)
    engine_errors = [line for line in (engine / "log.prepare.lammps").read_text().splitlines()
                     if line.startswith("ERROR") or "Fix halt condition" in line]
    assert engine_errors and all(line in proc.stderr for line in engine_errors)
    assert any(word in " ".join(engine_errors) for word in ("Lost atoms", "halt"))
    assert not (engine / "prepared.restart").exists()


def test_engine_jobs_use_mpi_ranks_when_given_cores(tmp_path, tiny_config):
    cfg = json.loads(json.dumps(tiny_config))
    cfg["execution"]["ranks"] = 2
    cfg["sweep"].update(mu=[0.1], cycles=6)
    path = tmp_path / "mpi.yaml"
    path.write_text(json.dumps(cfg))
    snakemake(tmp_path, config=path)
    where = dict(scene=cfg["scene"], mu="0.1", seed=1)
    log = (tmp_path / layout.chunk_file(".log.lammps", chunk=1, **where)).read_text()
    assert "with 2 MPI tasks" in log
    chunk_input = (tmp_path / layout.chunk_file(".in", chunk=1, **where)).read_text()
    assert "fix             rebalance all balance" in chunk_input
    with xr.open_dataset(tmp_path / layout.run_file("traj.nc", **where)) as traj:
        assert traj.sizes["frame"] == 6 - cfg["sampling"]["transient_cycles"] + 1


def test_the_largest_timestep_the_guard_allows_is_stable_at_the_friction_extremes(
        tmp_path, tiny_config):
    # The guard lets through dt <= t_c / 4; benchmarks/stability.py measured the
    # cell stable up to t_c / 4.2 and losing atoms at t_c / 3.6, at mu = 0 and 10
    # alike, in the compaction where the overlaps are largest. Here: the largest dt
    # the guard accepts that still divides the tiny scene's cycle (t_c / 4.02), at
    # both extremes, through compaction, settling and a chunk of shear.
    from analysis.simulate.protocol import DT_REFUSE_FRACTION, hertz_contact_time
    cfg = json.loads(json.dumps(study.host_config(tiny_config)))
    protocol, model = cfg["protocol"], cfg["model"]
    limit = DT_REFUSE_FRACTION * hertz_contact_time(protocol["pressure"], model["kn"],
                                                   model["density"], model["d_small"])
    period = 4 * protocol["strain_amplitude"] / protocol["strain_rate"]
    steps = 20 * int(np.ceil(period / limit / 20))  # divisible by 4 and by 20 samples
    protocol["timestep"] = period / steps
    cfg["sweep"].update(mu=[0, 10.0], cycles=5)
    path = tmp_path / "limit.yaml"
    path.write_text(yaml.safe_dump(cfg))  # PyYAML reads JSON's 1e-06 as a string
    configuration.load(path)  # accepted by the guard (it warns: above t_c / 6)
    targets = [layout.run_file("traj.nc", cfg["scene"], mu, 1) for mu in ("0", "10.0")]
    snakemake(tmp_path, *targets, config=path)
    for target in targets:
        with xr.open_dataset(tmp_path / target) as traj:
            assert traj.sizes["frame"] == 5 - cfg["sampling"]["transient_cycles"] + 1
            assert np.isfinite(traj["coordinates"].values).all()
