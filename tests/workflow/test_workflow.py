"""The workflow end to end on the tiny scene: outputs of the contract, and only new
work re-running when a sweep grows."""

import json

import numpy as np

import pandas as pd
import pytest
import xarray as xr

from shear_workflow import configuration
from shear_workflow import run_identity
from shear_workflow import layout
from shear_workflow import study
from analysis.report.summary import RUN_KEYS, SCALARS
from conftest import snakemake

pytestmark = [pytest.mark.workflow, pytest.mark.engine]


def planned_jobs(workdir, config=None, *args):
    """{rule: count} of what a dry run of the workflow would execute."""
    kwargs = {"config": config} if config else {}
    proc = snakemake(workdir, "--dry-run", "--quiet", "rules", *args, **kwargs)
    counts = {}
    for line in proc.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit() and parts[0] not in ("total", "Job"):
            counts[parts[0]] = int(parts[1])
    return counts


def test_tiny_scene_writes_every_contract_file(tiny_run, tiny_config):
    scene = tiny_config["scene"]
    table = pd.read_csv(tiny_run / layout.scene_file("summary.csv", scene))
    assert list(table.columns[:3]) == list(RUN_KEYS)
    assert set(SCALARS) <= set(table.columns)
    assert len(table) == len(configuration.expand_runs(tiny_config))
    for run in configuration.expand_runs(tiny_config):
        run_dir = tiny_run / layout.run_dir(scene, run.mu_label, run.seed)
        engine = tiny_run / layout.engine_dir(scene, run.mu_label, run.seed)
        for name in ("traj.nc", "traj_quarter.nc", "cycle_contacts.nc", "contacts.nc",
                     "dynamics.nc", "constraints.nc", "d2min.nc", "summary.json"):
            assert (run_dir / name).stat().st_size > 0, name
        assert (engine / "prepare.in").exists()
        assert list(engine.glob("*.log.lammps"))
        with xr.open_dataset(run_dir / "traj.nc") as traj:
            assert traj.attrs["Conventions"] == "AMBER"
            assert traj.attrs["config_sha256"] == configuration.config_sha256(study.host_config(tiny_config))
            # who the run is, as its run.json says, for the stages that read its files
            identity = run_identity.recorded(engine.parent)["identity"]
            assert json.loads(traj.attrs["physics"]) == json.loads(json.dumps(identity["physics"]))
            assert traj.attrs["identity_digest"] == run_identity.digest(identity)
            kept = run.cycles - tiny_config["sampling"]["transient_cycles"] + 1
            assert traj.sizes["frame"] == kept
        for name in ("contacts.nc", "cycle_contacts.nc"):  # outputs.md: how forces were read
            with xr.open_dataset(run_dir / name) as records:
                assert records.attrs["contact_reading"].startswith("at force time")
        assert list(engine.glob("chunk*.sampler.py")), "the rendered sampler is kept"
        summary = json.loads((run_dir / "summary.json").read_text())
        assert summary["mu"] == run.mu and summary["seed"] == run.seed


def test_raw_dumps_are_removed_after_conversion(tiny_run, tiny_config):
    engine = tiny_run / layout.engine_dir(tiny_config["scene"], "0", 1)
    assert not list(engine.glob("chunk*.dump")), "dumps are temp() unless keep_dumps"
    assert not list(engine.glob("*.samples.contacts")), "samples too"
    assert not list(engine.glob("*.rank*")), "the ranks' record files are joined and removed"
    assert list(engine.glob("chunk*.restart")), "restarts stay, for resuming and extending"


def test_frictionless_run_has_one_constraint_per_contact(tiny_run, tiny_config):
    table = pd.read_csv(tiny_run / layout.scene_file("summary.csv", tiny_config["scene"]))
    frictionless = table[table["mu"] == 0].iloc[0]
    assert frictionless["cbar"] == 1.0
    assert frictionless["cpp"] == frictionless["zbar"] / 2
    assert frictionless["eta_lock"] == 0.0


def test_frictionless_disks_keep_their_spin(tiny_run, tiny_config):
    # No torque acts at mu = 0, so every disk turns at the angular velocity it was
    # created with: theta_i(t) = omega_i t exactly, RMSD(t) = <omega^2> (t T)^2, a slope
    # of 2 with no noise. The only error is the cycle means of omega printed at %.12g
    # and summed over cycles, far below 1e-9 relative.
    scene = tiny_config["scene"]
    table = pd.read_csv(tiny_run / layout.scene_file("summary.csv", scene))
    frictionless = table[table["mu"] == 0].iloc[0]
    data = tiny_run / layout.engine_dir(scene, "0", 1) / "scene.data"
    omega = spins_in_data_file(data)[:tiny_config["model"]["n_mobile"]]
    spec = configuration.run_spec(study.host_config(tiny_config),
                                  configuration.expand_runs(tiny_config)[0])
    assert np.sqrt(np.mean(omega**2)) == pytest.approx(spec.strain_rate / 2, rel=0.2)
    assert frictionless["rmsd_slope"] == pytest.approx(2.0, abs=1e-9)
    assert frictionless["rmsd_1"] == pytest.approx(np.mean(omega**2) * spec.period**2,
                                                   rel=1e-9)


def spins_in_data_file(path) -> np.ndarray:
    """omega_z of every atom, in id order, from a data file's Velocities section."""
    lines = path.read_text().splitlines()
    start = lines.index("Velocities") + 2
    rows = np.loadtxt(lines[start:])
    return rows[np.argsort(rows[:, 0]), 6]


def test_finished_workflow_has_nothing_to_do(tiny_run):
    assert planned_jobs(tiny_run) == {}


def test_adding_a_mu_runs_only_the_new_run(tiny_run, tiny_config, tmp_path):
    cfg = dict(tiny_config, sweep=dict(tiny_config["sweep"], mu=[*tiny_config["sweep"]["mu"], 0.3]))
    grown = tmp_path / "grown.yaml"
    grown.write_text(json.dumps(cfg))
    jobs = planned_jobs(tiny_run, grown)
    # 10 cycles in chunks of 5: chunk 0 writes the window (cycles 2 to 5) and is a job of
    # its own, chunk 1 the other job
    assert jobs["simulate_prepare"] == 1
    assert jobs["simulate_shear"] == 2
    assert jobs["summary_run"] == 1 and jobs["summary_scene"] == 1


def test_friction_extremes_run_through_the_whole_chain(tiny_config, tmp_path):
    # mu = 1e-8: the Coulomb cap is reached within a step or two, so nearly every
    # contact slides; the eps test must keep float noise from locking any of them.
    # mu = 10: compacted frictionless first, so the pack is as dense as at mu = 0.
    cfg = dict(tiny_config, sweep=dict(tiny_config["sweep"], mu=["1e-8", 10.0]))
    path = tmp_path / "extremes.yaml"
    path.write_text(json.dumps(cfg))
    snakemake(tmp_path, "--until", "summary_scene", config=path)
    table = pd.read_csv(tmp_path / layout.scene_file("summary.csv", cfg["scene"])).set_index("mu")
    scalars = ["zbar", "cbar", "cpp", "phi", "eta_lock", "tmsd_1", "tmsd_slope"]
    assert np.isfinite(table[scalars].to_numpy()).all()
    tiny_mu, big_mu = table.loc[1e-8], table.loc[10.0]
    assert 1.0 <= tiny_mu["cbar"] < 1.05 and tiny_mu["eta_lock"] < 0.02
    assert big_mu["cbar"] > 1.95 and big_mu["phi"] > 0.8


def test_a_runs_files_merge_on_atom_and_runs_stack(tiny_run, tiny_config):
    # issue 18: traj.nc (every atom), d2min.nc (every atom) and constraints.nc (the
    # mobile ones) of one run merge; the dynamics files of every run stack with mu
    scene = tiny_config["scene"]
    one = [tiny_run / layout.run_file(name, scene, "0.1", 1)
           for name in ("traj.nc", "d2min.nc", "constraints.nc")]
    with xr.open_dataset(one[0]) as traj, xr.open_dataset(one[1]) as d2min, \
            xr.open_dataset(one[2]) as constraints:
        merged = xr.merge([traj[["radius", "wall"]], d2min[["d2min_cycle"]],
                           constraints[["cbar_particle"]]], join="outer", compat="no_conflicts")
        n_mobile = tiny_config["model"]["n_mobile"]
        assert merged.sizes["atom"] == traj.sizes["atom"]
        assert np.isnan(merged.cbar_particle.values[:, n_mobile:]).all()
        assert (merged.wall.values[:n_mobile] == 0).all()
        for ds in (d2min, constraints):
            assert ds.attrs["config_sha256"] == traj.attrs["config_sha256"]
            assert ds.attrs["Conventions"] == "CF-1.8"
    runs = [xr.load_dataset(tiny_run / layout.run_file("dynamics.nc", scene, r.mu_label, r.seed))
            for r in configuration.expand_runs(tiny_config)]
    stacked = xr.combine_nested(runs, concat_dim="run")
    assert sorted(stacked.mu.values) == sorted(tiny_config["sweep"]["mu"])


def test_each_runs_slope_is_a_plain_fit_of_its_own_curve_over_its_last_decade(tiny_run,
                                                                              tiny_config):
    """summary.csv's tmsd_slope against an ordinary least-squares line of log tmsd on
    log t over every lag in [t_max / 10, t_max] of the run's dynamics.nc: the shipped
    fit takes 11 log-spaced lags of that decade, which weigh its long end less, so the
    two differ by the curvature over one decade, within 0.06 (the issue's tolerance for
    the default scene); the lags it used are recorded."""
    scene = tiny_config["scene"]
    table = pd.read_csv(tiny_run / layout.scene_file("summary.csv", scene))
    for run in configuration.expand_runs(tiny_config):
        row = table[(table.mu == run.mu) & (table.seed == run.seed)].iloc[0]
        with xr.open_dataset(tiny_run / layout.run_file("dynamics.nc", scene, run.mu_label,
                                                        run.seed)) as dyn:
            t, y = dyn["t"].values, dyn["tmsd"].values
            assert {"age_tmsd", "age_quiet", "moving_cycle"} <= set(dyn.variables)
        late = (t >= t[-1] / 10) & (t >= 1)
        plain = np.polyfit(np.log(t[late]), np.log(y[late]), 1)[0]
        assert abs(row["tmsd_slope"] - plain) < 0.06, run
        assert (row["tmsd_slope_lag_min"], row["tmsd_slope_lag_max"]) == (1, t[-1])
        assert row["tmsd_cage"] == pytest.approx(0.01)


def test_a_scene_folder_that_links_to_another_is_refused_before_any_job(tmp_path):
    """results/tiny as a link to another scene's folder would give tiny that scene's
    runs; results/ itself may be a link (to a scratch disk), and is followed."""
    scratch = tmp_path / "scratch"
    (scratch / "other").mkdir(parents=True)
    work = tmp_path / "work"
    work.mkdir()
    (work / "results").symlink_to(scratch)
    assert snakemake(work, "--dry-run", "--quiet").returncode == 0
    (scratch / "tiny").symlink_to(scratch / "other")
    proc = snakemake(work, "--dry-run", "--quiet", check=False)
    said = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "results/tiny is a link to" in said and "Traceback" not in said, said


@pytest.mark.parametrize("change, said", [
    ({"model": {"n_mobile": 300}}, "n_mobile: 200 -> 300"),
    ({"engine": "liggghts"}, "engine: lammps -> liggghts"),
])
def test_other_physics_over_a_scenes_runs_is_refused_even_without_snakemakes_records(
        tiny_run, tiny_config, tmp_path, change, said):
    """Issue 31: a copy of the results without .snakemake/ (a fresh clone, another
    machine) and a config that changes the physics: refused before any job, with
    what changed and how to name a new scene, never a re-run in place."""
    import shutil
    shutil.copytree(tiny_run / "results", tmp_path / "results")
    assert planned_jobs(tmp_path) == {}, "the same config: nothing to do"
    cfg = {**tiny_config, **{k: {**tiny_config[k], **v} if isinstance(v, dict) else v
                             for k, v in change.items()}}
    path = tmp_path / "changed.yaml"
    path.write_text(json.dumps(cfg))
    proc = snakemake(tmp_path, "--dry-run", "--quiet", config=path, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "Traceback" not in out, out
    assert "hold runs made with other physics" in out and said in out, out
    assert "--config scene=" in out


def test_a_moved_clone_has_nothing_to_do(tiny_run, tiny_config, tmp_path):
    """Issue 31: no job's params hold the clone's absolute path, so a finished scene
    and the clone it was made with, both moved elsewhere, plan nothing."""
    import shutil
    import subprocess
    import sys
    from conftest import ROOT, TINY
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    clone = tmp_path / "clone"
    for name in files:
        if (ROOT / name).is_file():
            (clone / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, clone / name)
    git = ROOT / ".git"  # the same commit: the provenance page names it
    (shutil.copytree if git.is_dir() else shutil.copy2)(git, clone / ".git")
    work = tmp_path / "work"
    shutil.copytree(tiny_run, work, symlinks=True)
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--dry-run", "--quiet", "rules",
                           "--cores", "2", "-s", str(clone / "Snakefile"), "--directory",
                           str(work), "--configfile", str(clone / TINY.relative_to(ROOT))],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr, proc.stdout[-3000:]


def test_a_plan_says_its_cost_and_a_scene_over_budget_does_not_start(tiny_config, tmp_path):
    """Issue 33: every plan prints what is left will cost; a real run estimated above
    execution.max_hours stops before any job, a dry run says it would."""
    dry = snakemake(tmp_path, "--dry-run", "--quiet")
    assert "scene tiny: 3 of 3 runs to simulate, about" in dry.stdout + dry.stderr
    cfg = dict(tiny_config, execution=dict(tiny_config["execution"], max_hours=0.001))
    path = tmp_path / "tight.yaml"
    path.write_text(json.dumps(cfg))
    said = snakemake(tmp_path, "--dry-run", "--quiet", config=path)
    assert "a real run would stop here: scene tiny would take about" in said.stdout + said.stderr
    real = snakemake(tmp_path, config=path, check=False)
    assert real.returncode != 0
    assert "error: scene tiny would take about" in real.stderr and "max_hours" in real.stderr
    assert not (tmp_path / "results").exists(), "stopped before any job"


def test_every_figure_of_the_tiny_scene_is_legible(tiny_run, tiny_config):
    """Issue 33: each registered figure drawn from the tiny scene's real files (as
    its rule gives them) has no text over another and none past the figure's edge."""
    from analysis.report.figures import legibility
    from analysis.report.figures.inputs import FigureInputs
    from analysis.report.figures.registry import FIGURES, SUMMARY
    scene = tiny_config["scene"]
    runs = configuration.expand_runs(tiny_config)
    summary = pd.read_csv(tiny_run / layout.scene_file("summary.csv", scene))
    for name, entry in FIGURES.items():
        files = {kind: [tiny_run / layout.run_file(f"{kind}.nc", scene, r.mu_label, r.seed)
                        for r in runs] for kind in entry.reads if kind != SUMMARY}
        files = {k: v for k, v in files.items() if all(p.exists() for p in v)}
        with FigureInputs(summary, files) as inputs:
            found = legibility.collisions(entry.draw(inputs))
        assert found == [], (name, found)


def test_the_tiny_scenes_tables_have_the_documented_columns(tiny_run, tiny_config):
    """docs/summary-columns.md lists every column of summary.csv and of
    summary_by_mu.csv, in the files' order (issue 33: 41 _std columns were missing)."""
    from analysis.report.summary import by_mu_columns
    scene = tiny_config["scene"]
    by_mu = pd.read_csv(tiny_run / layout.scene_file("summary_by_mu.csv", scene))
    assert list(by_mu.columns) == by_mu_columns()
    assert list(by_mu.mu) == sorted(by_mu.mu)
