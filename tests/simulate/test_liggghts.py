"""LIGGGHTS cross-validated against LAMMPS: the contact law and the disk mechanics
through both engines' templates, and the tiny scene on both engines."""

import json
import re
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from shear_workflow import configuration
from shear_workflow import layout
from analysis.simulate.engines import EngineError, lammps, liggghts
from conftest import ROOT, TINY, snakemake
from shear_workflow.scripting import TEMPLATE_ROOT
from test_engine_contact import (DT, SPIN_PROBE, assert_disk_mass_and_inertia,
                                 hertz_collision, read_dump)

TINY_LIGGGHTS = ROOT / "configs" / "tiny-liggghts.yaml"

# Seed-to-seed standard deviation of one run's Z-bar and phi on the tiny scene: the
# largest over mu = 0, 0.1, 1 and both engines, 4 seeds each
# (studies/compare_engines.py; docs/engines.md).
SEED_SD = {"zbar": 0.083, "phi": 0.0143}


def probe(engine, tmp_path, mode, mu, **kw):
    """Run the two-disk probe of ``engine`` (module) in ``tmp_path``; the per-step atom
    columns as {name: [step, atom]} and the pair dump's path."""
    files = {"atoms": "atoms.dump", "pair": "pair.dump"}
    params = engine.probe_params(mode, mu, files, timestep=DT, **kw)
    name = engine.__name__.rsplit(".", 1)[-1]
    (tmp_path / "probe.in").write_text(
        engine.render(TEMPLATE_ROOT / name, "probe.in.j2", params))
    engine.run("probe.in", f"log.{name}", cwd=tmp_path)
    cols, atoms = read_dump(tmp_path / "atoms.dump")
    return {c: atoms[:, :, k] for k, c in enumerate(cols)}, tmp_path / "pair.dump"


def liggghts_pair_forces(pair_dump):
    """(|Fn|, |Ft|) per step of the probe's single contact (LIGGGHTS dumps vectors)."""
    _, forces = read_dump(pair_dump)
    return np.hypot(forces[:, 0, 0], forces[:, 0, 1]), np.hypot(forces[:, 0, 2], forces[:, 0, 3])


@pytest.mark.engine
def test_head_on_collision_is_the_same_on_both_engines(tmp_path):
    d, speed = 1.0, 10.0
    runs = {}
    for engine in (lammps, liggghts):
        workdir = tmp_path / engine.__name__.rsplit(".", 1)[-1]
        workdir.mkdir()
        runs[engine], _ = probe(engine, workdir, "collision", 0.5, d1=d, d2=d, speed=speed,
                                steps=2000)
    a, b = runs[lammps], runs[liggghts]
    for column in ("x", "vx"):
        scale = np.abs(a[column]).max()
        np.testing.assert_allclose(b[column], a[column], rtol=0, atol=1e-9 * scale)
    # ... and that trajectory is the independent integration of the force law.
    gap = b["x"][:, 1] - b["x"][:, 0] - d
    t = np.arange(gap.size) * DT
    crossings = np.flatnonzero(np.diff(np.sign(gap)) != 0)
    assert crossings.size == 2, "exactly one contact, entered and left"
    t_in, t_out = (t[k] - gap[k] * DT / (gap[k + 1] - gap[k]) for k in crossings)
    duration, restitution = hertz_collision(d, speed)
    assert t_out - t_in == pytest.approx(duration, rel=0.01)
    assert (b["vx"][-1, 1] - b["vx"][-1, 0]) / speed == pytest.approx(restitution, rel=0.01)


@pytest.mark.engine
def test_liggghts_2d_disks_have_disk_mass_and_disk_inertia(tmp_path):
    atoms, _ = probe(liggghts, tmp_path, "spin", 0.5, **SPIN_PROBE)
    assert_disk_mass_and_inertia(atoms)


@pytest.mark.engine
def test_liggghts_frictionless_contact_has_no_tangential_force(tmp_path):
    # At mu = 0 the templates switch tangential damping off; what is left is the
    # round-off of the dump's split of the total force into normal and tangential.
    _, pair = probe(liggghts, tmp_path, "slide", 0.0, overlap=0.002, speed=5.0, steps=500)
    fn, ft = liggghts_pair_forces(pair)
    assert np.all(fn > 0)
    assert np.all(ft <= 1e-12 * fn)


@pytest.mark.engine
def test_liggghts_sliding_contact_reaches_the_coulomb_cap(tmp_path):
    # The spring part is capped at mu |Fn|: |Ft| never falls below the cap once
    # sliding, and exceeds it only by the tangential damping LIGGGHTS adds on top.
    mu = 0.1
    _, pair = probe(liggghts, tmp_path, "slide", mu, overlap=0.002, speed=5.0, steps=3000)
    fn, ft = liggghts_pair_forces(pair)
    ratio = ft[-1000:] / (mu * fn[-1000:])
    assert ratio.min() == pytest.approx(1.0, rel=1e-6)
    assert np.isclose(ratio, 1.0, rtol=1e-6).any() and ratio.max() > 1.01


@pytest.mark.engine
def test_liggghts_error_fails_the_run_with_its_message(tmp_path):
    # Under two MPI ranks too: errors raised through MPI_Abort reach the caller only
    # because the adapter runs the binary unbuffered.
    (tmp_path / "bad.in").write_text("units cgs\nno_such_command 1\n")
    for ranks in (1, 2):
        with pytest.raises(EngineError, match="ERROR: Unknown command"):
            liggghts.run("bad.in", f"log{ranks}", ranks=ranks, cwd=tmp_path)


def test_liggghts_blow_up_is_refused_from_the_thermo_output(tmp_path):
    # LIGGGHTS has no fix halt: the adapter reads the ke_per_atom column instead.
    log = tmp_path / "log"
    log.write_text("    Step Time ke_mobil y_top wall_pre ke_per_a \n"
                   "       0    0    0 27.04 1.3e-11 0 \n"
                   "    1000 0.05 5.9e5 23.71 92373.1 2987.5 \n")
    with pytest.raises(EngineError, match="unstable: kinetic energy 2.99e\\+03 erg per disk "
                                          "at step 1000"):
        liggghts.check_kinetic_energy(log, SimpleNamespace(ke_limit=1000.0))
    liggghts.check_kinetic_energy(log, SimpleNamespace(ke_limit=3000.0))


@pytest.fixture(scope="session")
def tiny_liggghts_run(tmp_path_factory):
    """The tiny scene on LIGGGHTS, once through the whole workflow; its directory."""
    workdir = tmp_path_factory.mktemp("tiny-liggghts")
    snakemake(workdir, config=TINY_LIGGGHTS)
    return workdir


def summary(workdir, config):
    """The scene table of ``config`` (a config file) run in ``workdir``, by mu."""
    cfg, _ = configuration.load(config)
    return scene_table(workdir, cfg["scene"])


def scene_table(workdir, scene):
    return pd.read_csv(workdir / layout.scene_file("summary.csv", scene)).set_index("mu")


@pytest.mark.workflow
@pytest.mark.engine
def test_tiny_scene_on_liggghts_writes_the_same_contract(tiny_liggghts_run, tiny_run):
    cfg, _ = configuration.load(TINY_LIGGGHTS)
    ours, theirs = summary(tiny_liggghts_run, TINY_LIGGGHTS), summary(tiny_run, TINY)
    assert list(ours.columns) == list(theirs.columns)
    # The pressure control works the same: the pack's reaction balances P.
    np.testing.assert_allclose(ours["wall_pressure"], cfg["protocol"]["pressure"], rtol=0.02)
    for run in configuration.expand_runs(cfg):
        run_dir = tiny_liggghts_run / layout.run_dir(cfg["scene"], run.mu_label, run.seed)
        for name in ("traj.nc", "traj_quarter.nc", "cycle_contacts.nc", "contacts.nc",
                     "dynamics.nc", "constraints.nc", "d2min.nc", "summary.json"):
            assert (run_dir / name).stat().st_size > 0, name
        assert (tiny_liggghts_run / layout.engine_file("log.prepare.liggghts", cfg["scene"],
                                                     run.mu_label, run.seed)).exists()
        with xr.open_dataset(run_dir / "traj.nc") as traj:
            assert traj.attrs["engine"] == "liggghts"
            assert traj.attrs["engine_version"].startswith("LIGGGHTS (Version LIGGGHTS-PUBLIC")
        assert json.loads((run_dir / "summary.json").read_text())["mu"] == run.mu


_READING = re.compile(r"^# contact samples rebuilt at force time, mu = ([0-9.e+-]+): (\d+) "
                      r"records, ([0-9.]+) sliding; the end-of-step dump would misread "
                      r"([0-9.]+) .*force check residual ([0-9.e+-]+)$", re.M)


@pytest.mark.workflow
@pytest.mark.engine
def test_tiny_scene_liggghts_samples_are_the_forces_applied(tiny_liggghts_run):
    # Each chunk with samples logs how its rebuilt force-time contact forces sum up
    # on every mobile disk against the force and torque the engine applied: measured
    # 7.7e-12 relative to the largest (round-off of ~10 contacts of forces up to
    # 1e5 dyn); a wrong state or a wrong velocity would leave the damping term,
    # 1e-5 to 1e-2 of the force (engine's end-of-step reading against force time).
    cfg, _ = configuration.load(TINY_LIGGGHTS)
    for run in configuration.expand_runs(cfg):
        where = dict(scene=cfg["scene"], mu=run.mu_label, seed=run.seed)
        logs = sorted((tiny_liggghts_run / layout.engine_dir(**where)).glob("chunk*.log.liggghts"))
        lines = [m for log in logs for m in _READING.findall(log.read_text())]
        if run.mu == 0:
            continue
        assert lines, f"no reading line in the logs of mu = {run.mu}"
        for mu, records, sliding, misread, residual in lines:
            assert float(mu) == run.mu and int(records) > 1000
            assert float(residual) < 1e-9
            assert 0 < float(sliding) < 1
            # the engine's own end-of-step values misread a fraction of the states
            # (measured 0.3-0.5 % on this scene); the rebuilt ones are what we store
            assert float(misread) < 0.05
        with xr.open_dataset(tiny_liggghts_run / layout.run_file("contacts.nc", **where)) as ds:
            ratio = ds["ft"].values / (run.mu * ds["fn"].values)
        # the spring part sits on the cap when sliding, below it else. The ratio is
        # rebuilt (the cap from the rebuilt normal force, whose damping takes the
        # walls' velocities as the rebuild models them): 1e-12 typically, 1.1e-9 at
        # worst measured; 1e-8 is still 100 times inside eps = 1e-6.
        sliding = ratio >= 1 - 1e-6
        assert ratio.max() < 1 + 1e-8
        np.testing.assert_allclose(ratio[sliding], 1.0, rtol=1e-8)
        assert ratio[~sliding].max() < 1 - 1e-6


@pytest.mark.workflow
@pytest.mark.engine
def test_tiny_scene_agrees_between_engines(tiny_liggghts_run, tiny_run):
    # One run per engine and mu: two independent runs differ by sqrt(2) times the
    # seed-to-seed spread, so 3 sqrt(2) SEED_SD fails a true agreement 0.3 % of the
    # time per quantity. C-bar = 1 at mu = 0 exactly on both.
    ours, theirs = summary(tiny_liggghts_run, TINY_LIGGGHTS), summary(tiny_run, TINY)
    for key, sd in SEED_SD.items():
        np.testing.assert_array_less(np.abs(ours[key] - theirs[key]), 3 * np.sqrt(2) * sd,
                                     err_msg=key)
    assert ours.loc[0.0, "cbar"] == 1.0 and theirs.loc[0.0, "cbar"] == 1.0


@pytest.mark.slow
@pytest.mark.workflow
@pytest.mark.engine
def test_tiny_scene_agrees_between_engines_over_seeds(tmp_path):
    # Four seeds per engine: the means of Z-bar and phi per mu agree within three
    # standard errors of their difference, from the spread measured here. C-bar and
    # the etas are not compared: the Coulomb caps differ (docs/engines.md), which this run
    # shows as contact samples over the cap on LIGGGHTS and none on LAMMPS.
    seeds = [1, 2, 3, 4]
    tables = {}
    for name, config in (("lammps", TINY), ("liggghts", TINY_LIGGGHTS)):
        cfg, _ = configuration.load(config)
        cfg = dict(cfg, sweep=dict(cfg["sweep"], seeds=seeds))
        path = tmp_path / f"{name}.yaml"
        path.write_text(json.dumps(cfg))
        snakemake(tmp_path, "--until", "summary_scene", config=path)
        tables[name] = scene_table(tmp_path, cfg["scene"])
        over = [over_cap_fraction(tmp_path, cfg["scene"], run)
                for run in configuration.expand_runs(cfg) if run.mu > 0]
        # LIGGGHTS samples carry the spring part, capped at mu |Fn| (force time).
        assert not any(over)
        assert (tables[name].loc[0.0, "cbar"] == 1.0).all()
    for key in SEED_SD:
        a, b = (tables[name][key].groupby(level="mu") for name in ("lammps", "liggghts"))
        se = np.hypot(a.std() / np.sqrt(a.count()), b.std() / np.sqrt(b.count()))
        np.testing.assert_array_less(np.abs(a.mean() - b.mean()), 3 * se, err_msg=key)


def over_cap_fraction(workdir, scene, run, eps=1e-6):
    """Fraction of a run's window contact samples with |Ft| > mu |Fn| (1 + eps)."""
    path = workdir / layout.run_file("contacts.nc", scene, run.mu_label, run.seed)
    with xr.open_dataset(path) as ds:
        return float(np.mean(ds["ft"].values > run.mu * ds["fn"].values * (1 + eps)))
