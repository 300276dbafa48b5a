"""The tiny scene, simulated by the real workflow: does the cell do what the Methods say?"""

import json

import numpy as np
import pytest

import configuration
from analysis.protocol import chunk_bounds


def run_dirs(tiny_run, cfg):
    for run in configuration.expand_runs(cfg):
        yield run, tiny_run / "results" / cfg["scene"] / "runs" / f"mu{run.mu_label}" / f"seed{run.seed}"


def table(paths):
    """Rows of fix ave/time text files (comment lines skipped), concatenated."""
    return np.concatenate([np.loadtxt(p, comments="#", ndmin=2) for p in paths])


def chunk_files(run_dir, cfg, run, suffix):
    n = len(chunk_bounds(run.cycles, cfg["execution"]["chunk_cycles"]))
    return [run_dir / "engine" / f"chunk{k:04d}{suffix}" for k in range(n)]


def test_top_wall_pressure_is_the_imposed_pressure(tiny_run, tiny_config):
    # The control pushes with P; the pack's reaction, averaged over the kept cycles
    # (after the transient), must balance it: 2 % allows for the wall's residual
    # acceleration over so short a run.
    pressure = tiny_config["protocol"]["pressure"]
    per_cycle = 4000
    for run, run_dir in run_dirs(tiny_run, tiny_config):
        rows = table(chunk_files(run_dir, tiny_config, run, ".wall.dat"))
        kept = rows[rows[:, 0] > tiny_config["sampling"]["transient_cycles"] * per_cycle]
        assert kept[:, 1].mean() == pytest.approx(pressure, rel=0.02), run


def test_bottom_wall_follows_the_sinusoidal_drive(tiny_run, tiny_config):
    protocol = tiny_config["protocol"]
    period = 4 * protocol["strain_amplitude"] / protocol["strain_rate"]
    for run, run_dir in run_dirs(tiny_run, tiny_config):
        geometry = json.loads((run_dir / "engine" / "geometry.json").read_text())
        amplitude = protocol["strain_amplitude"] * (geometry["pivot"] - geometry["bottom"])
        rows = table(chunk_files(run_dir, tiny_config, run, ".drive.dat"))
        t, x = rows[:, 1], rows[:, 2]
        expected = geometry["bottom_x"] + amplitude * np.sin(2 * np.pi * t / period)
        # 1e-9 of the amplitude: the wall is moved exactly, the only error is the
        # 15 digits of the log and the centre-of-mass sum.
        np.testing.assert_allclose(x - geometry["bottom_x"], expected - geometry["bottom_x"],
                                   rtol=0, atol=1e-9 * amplitude)
        assert np.abs(x - geometry["bottom_x"]).max() == pytest.approx(amplitude, rel=1e-3)
        assert t[-1] == pytest.approx(run.cycles * period)
