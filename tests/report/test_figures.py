"""Every figure is drawn and written for a paper-like sweep, a single mu, a sweep with
mu = 0 and NaN values, empty inputs, and the tiny scene's real files when present.

Per-run inputs are small synthetic Datasets in the layouts of outputs.md (a jittered
pack of disks with walls, contacts between neighbours, curves of the right shape), so
the whole module runs in seconds without the engine."""

import io
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from PIL import Image

from analysis.report import figures
from test_claims import paper_like_summary


def synthetic_run(mu: float, seed: int = 1, n_side: int = 12, frames: int = 40,
                  samples_per_cycle: int = 8) -> dict:
    """One run's files as Datasets: traj, traj_quarter, cycle_contacts, contacts,
    constraints, dynamics, d2min (only the variables the figures read)."""
    rng = np.random.default_rng(seed + int(1e6 * mu) % 1000)
    # mobile disks on a jittered grid inside a ring of wall disks
    g = np.arange(n_side, dtype=float) * 1.2
    mx, my = np.meshgrid(g, g)
    mobile_xy = np.c_[mx.ravel(), my.ravel()] + rng.normal(0, 0.05, (n_side ** 2, 2))
    edge = np.arange(-1, n_side + 1) * 1.2
    ring = np.unique(np.r_[np.c_[edge, np.full(edge.size, -1.2)],
                           np.c_[edge, np.full(edge.size, n_side * 1.2)],
                           np.c_[np.full(edge.size, -1.2), edge],
                           np.c_[np.full(edge.size, n_side * 1.2), edge]], axis=0)
    xy = np.r_[mobile_xy, ring]
    n_mob, n = len(mobile_xy), len(xy)
    wall = np.r_[np.zeros(n_mob, np.int8), np.ones(len(ring), np.int8)]
    radius = np.where(rng.random(n) < 2 / 3, 0.5, 0.7)
    steps = rng.normal(0, 0.01 * (1 + 10 * mu), (frames, n, 2)) * (1 - wall)[None, :, None]
    coords = np.zeros((frames, n, 3))
    coords[:, :, :2] = xy[None] + np.cumsum(steps, axis=0)
    times = 2.0 + np.arange(frames)
    traj = xr.Dataset({"coordinates": (("frame", "atom", "spatial"), coords),
                       "radius": ("atom", radius), "wall": ("atom", wall)},
                      coords={"time": ("frame", times)},
                      attrs={"mu": mu, "seed": seed, "engine_version": "LAMMPS (test)"})
    quarter = traj.isel(frame=slice(0, 3)).assign_coords(time=("frame", times[:3] + 0.25))
    # neighbour contacts between mobile disks (grid neighbours)
    k = np.arange(n_mob).reshape(n_side, n_side)
    pairs = np.r_[np.c_[k[:, :-1].ravel(), k[:, 1:].ravel()],
                  np.c_[k[:-1].ravel(), k[1:].ravel()]]
    n_pairs = len(pairs)
    fn = np.abs(rng.normal(1.0, 0.4, (frames, n_pairs))) * 1e4
    cycle_contacts = xr.Dataset({
        "i": ("record", np.tile(pairs[:, 0], frames).astype(np.int32)),
        "j": ("record", np.tile(pairs[:, 1], frames).astype(np.int32)),
        "fn": ("record", fn.ravel()), "ft": ("record", 0.3 * fn.ravel()),
        "frame": ("record", np.repeat(np.arange(frames), n_pairs).astype(np.int32))})
    W, S = 3, samples_per_cycle
    sample_time = 2.0 + np.arange(W * S + 1) / S
    contacts = xr.Dataset({
        "i": ("record", np.tile(pairs[:, 0], W * S + 1).astype(np.int32)),
        "j": ("record", np.tile(pairs[:, 1], W * S + 1).astype(np.int32)),
        "fn": ("record", np.abs(rng.normal(1, 0.4, (W * S + 1) * n_pairs)) * 1e4),
        "ft": ("record", np.abs(rng.normal(0.3, 0.1, (W * S + 1) * n_pairs)) * 1e4)},
        coords={"sample": ("record", np.repeat(np.arange(W * S + 1), n_pairs)),
                "cycle": ("sample", sample_time)})
    locked = min(1.0, mu * 5)
    cbar = np.clip(1 + locked * rng.random((W, n_pairs)), 0, 2)
    force_bin = (np.arange(100) + 0.5) * 0.1
    fn_pdf = np.exp(-((force_bin - 1) ** 2) / (2 * 0.3 * (1 + mu)))
    ft_pdf = np.exp(-force_bin)
    cbar_bin = np.arange(20 * S + 1) / S
    peak = 4 + 4 * locked
    constraints = xr.Dataset({
        "i": ("contact", np.tile(pairs[:, 0], W)), "j": ("contact", np.tile(pairs[:, 1], W)),
        "cycle": ("contact", np.repeat(times[:W], n_pairs)), "cbar": ("contact", cbar.ravel()),
        "fn_pdf": (("phase", "force_bin"), np.vstack([fn_pdf, fn_pdf * 0.9]) / fn_pdf.sum() / 0.1),
        "ft_pdf": (("phase", "force_bin"),
                   np.full((2, 100), np.nan) if mu == 0 else np.vstack([ft_pdf, ft_pdf]) / 1.0),
        "cbar_particle_pdf": ("cbar_bin", np.exp(-(cbar_bin - peak) ** 2 / 0.5) / 1.25)},
        coords={"cycle_start": ("cycle_start", times[:W]), "phase": ("phase", [0.0, 0.25]),
                "force_bin": force_bin, "cbar_bin": cbar_bin})
    t = np.arange(frames, dtype=float)
    glass = 0.02 <= mu <= 0.2
    d = 0.01 if glass else 0.5
    dynamics = xr.Dataset({
        "tmsd": ("t", d * t ** (0.05 if glass else 1.0) * (t > 0)),
        "rmsd": ("t", 0 * t if mu == 0 else 0.02 * t ** 2),
        "overlap": ("t", np.exp(-t / (500 if glass else 5))),
        "p_voronoi": ("t", np.exp(-t / (400 if glass else 4))),
        "p_contact": ("t", np.exp(-t / (300 if glass else 3))),
        "chi4": ("t", 5 * t * np.exp(-t / 8) * (0.1 if glass else 1))},
        coords={"t": t})
    d2 = np.where(wall == 1, 0.0, rng.lognormal(-6, 1.5, n))
    d2[:3] = np.nan
    d2min = xr.Dataset({"d2min_cycle": ("atom", d2), "d2min_quarter": ("atom", 2 * d2)},
                       attrs={"reference_frame": 0})
    return dict(traj=traj, traj_quarter=quarter, cycle_contacts=cycle_contacts,
                contacts=contacts, constraints=constraints, dynamics=dynamics, d2min=d2min)


def snapshot_of(run: dict) -> xr.Dataset:
    return figures.map_snapshot(run["traj"], run["constraints"], run["d2min"],
                                run["cycle_contacts"], run["traj_quarter"], run["contacts"])


def draw_all(summary, runs_by_mu: dict) -> dict:
    """Every figure of the module from a summary and {mu: [run dict, ...]}."""
    dyn = {m: [r["dynamics"] for r in runs] for m, runs in runs_by_mu.items()}
    con = {m: [r["constraints"] for r in runs] for m, runs in runs_by_mu.items()}
    chosen = figures.map_mus(summary, runs_by_mu)
    snaps = {m: snapshot_of(runs_by_mu[m][0]) for m in chosen}
    m4 = figures.fig4_map_mu(list(runs_by_mu))
    fig4_snap = snapshot_of(runs_by_mu[m4][0]) if m4 is not None else None
    return {"fig1": figures.fig1(summary), "fig2": figures.fig2(summary, con),
            "fig3": figures.fig3(snaps), "fig4": figures.fig4(summary, fig4_snap),
            "ed_msd": figures.ed_msd(dyn), "ed_persistence": figures.ed_persistence(dyn),
            "ed_structure": figures.ed_structure(summary), "ed_chi4": figures.ed_chi4(dyn),
            "ed_forces": figures.ed_forces(con),
            "ed_force_network": figures.ed_force_network(snaps)}


def assert_written(figs: dict, tmp_path: Path, dpi: int = 60, min_bytes: int = 3000,
                   pdf: bool = False) -> None:
    """Every figure saved, each file larger than ``min_bytes``, the PNG decodes. PDFs
    (slower) only where ``pdf``."""
    assert set(figs) == set(figures.FIGURES)
    formats = ("png", "pdf") if pdf else ("png",)
    for name, fig in figs.items():
        paths = figures.save(fig, tmp_path / name, dpi=dpi, formats=formats)
        assert [p.suffix for p in paths] == [f".{f}" for f in formats]
        for p in paths:
            assert p.stat().st_size > min_bytes, (name, p.stat().st_size)
        with Image.open(paths[0]) as image:
            image.load()
            assert min(image.size) > 100
        if pdf:
            assert paths[1].read_bytes().startswith(b"%PDF")
    assert not list(tmp_path.glob(".*.part"))


@pytest.fixture(scope="module")
def paper_runs():
    return {m: [synthetic_run(m, s) for s in (1, 2)] for m in (0.0, 1e-3, 0.01, 0.05, 0.1, 1.0)}


def test_paper_like_sweep(tmp_path, paper_runs):
    assert_written(draw_all(paper_like_summary(mu=sorted(paper_runs)), paper_runs), tmp_path,
                   pdf=True)


def test_single_mu(tmp_path):
    runs = {0.1: [synthetic_run(0.1)]}
    assert_written(draw_all(paper_like_summary(mu=[0.1], seeds=(1,)), runs), tmp_path)


def test_single_mu_zero(tmp_path):
    runs = {0.0: [synthetic_run(0.0)]}
    assert_written(draw_all(paper_like_summary(mu=[0.0], seeds=(1,)), runs), tmp_path)


def test_mu_zero_and_nan_values(tmp_path):
    summary = paper_like_summary(mu=[0.0, 0.01, 1.0])
    for name in ("tmsd_slope", "rmsd_1", "cluster_dimension_le1", "tau_qs"):
        summary.loc[summary["mu"] == 0.0, name] = np.nan
    summary["tau_cont_censored"] = True
    runs = {m: [synthetic_run(m)] for m in (0.0, 0.01, 1.0)}
    assert_written(draw_all(summary, runs), tmp_path)


def test_empty_and_missing_inputs(tmp_path):
    empty = pd.DataFrame({"mu": [], "seed": []})
    figs = {"fig1": figures.fig1(empty), "fig2": figures.fig2(empty, {}),
            "fig3": figures.fig3({}), "fig4": figures.fig4(empty, None),
            "ed_msd": figures.ed_msd({0.1: None}), "ed_persistence": figures.ed_persistence({}),
            "ed_structure": figures.ed_structure(empty),
            "ed_chi4": figures.ed_chi4({0.1: [xr.Dataset()]}),
            "ed_forces": figures.ed_forces({0.1: xr.Dataset()}),
            "ed_force_network": figures.ed_force_network({})}
    assert_written(figs, tmp_path, min_bytes=1000)


def test_a_map_without_quarter_frames_or_contact_samples(tmp_path):
    run = synthetic_run(0.1)
    snap = figures.map_snapshot(run["traj"], run["constraints"], None, None, None, None)
    assert np.isnan(snap["xq"]).all() and snap.sizes["fn_contact"] == 0
    assert snap.attrs["cbar_cycle"] == 2.0
    figs = {"fig3": figures.fig3({0.1: snap}), "fig4": figures.fig4(
        paper_like_summary(mu=[0.1]), snap), "ed_force_network": figures.ed_force_network(
        {0.1: snap})}
    for name, fig in figs.items():
        figures.save(fig, tmp_path / name, dpi=60)


def test_map_snapshot_takes_the_reference_frame_and_its_cycle():
    run = synthetic_run(0.5)
    run["d2min"].attrs["reference_frame"] = 1
    snap = snapshot_of(run)
    traj = run["traj"]
    np.testing.assert_array_equal(snap["x"], traj["coordinates"][1, :, 0])
    np.testing.assert_array_equal(snap["xq"], run["traj_quarter"]["coordinates"][1, :, 0])
    assert snap.attrs["time"] == 3.0 and snap.attrs["cbar_cycle"] == 3.0
    cc = run["cycle_contacts"]
    assert snap.sizes["fn_contact"] == int((cc["frame"] == 1).sum())
    np.testing.assert_array_equal(snap["fn"], cc["fn"].values[cc["frame"].values == 1])
    # the gamma0 contacts are those of the sample a quarter cycle after the frame
    s = int(np.argmin(np.abs(run["contacts"]["cycle"].values - 3.25)))
    np.testing.assert_array_equal(snap["fnq"], run["contacts"]["fn"].values[
        run["contacts"]["sample"].values == s])


def test_sorted_slice_bisects():
    values = xr.DataArray(np.array([0, 0, 1, 1, 1, 3, 5, 5]))
    assert figures._sorted_slice(values, 1, 1) == slice(2, 5)
    assert figures._sorted_slice(values, 2, 2) == slice(5, 5)
    assert figures._sorted_slice(values, 5, 5) == slice(6, 8)


def test_map_mus_follow_the_papers_choice():
    summary = paper_like_summary()
    mus = sorted(summary["mu"].unique())
    chosen = figures.map_mus(summary, mus)
    assert chosen[0] == 0.0 and chosen[-1] == 10.0 and len(chosen) == 4
    assert chosen[1] == 0.01                    # the largest below mu_min = 0.02
    assert 0.02 <= chosen[2] <= 0.2             # inside the glass zone
    assert figures.map_mus(summary, [0.0, 1.0]) == [0.0, 1.0]
    assert figures.fig4_map_mu(mus) == 0.1
    assert figures.fig4_map_mu([0.0]) == 0.0 and figures.fig4_map_mu([]) is None


def test_mu_axis_puts_zero_one_decade_below_the_smallest_mu():
    fig = figures.Figure()
    ax = fig.add_subplot()
    ax.plot([0, 1e-3, 1], [1, 2, 3])
    figures.mu_axis(ax, [0, 1e-3, 1])
    assert ax.get_xscale() == "symlog"
    to_px = ax.transData.transform
    decade = to_px((1e-2, 0))[0] - to_px((1e-3, 0))[0]
    assert to_px((1e-3, 0))[0] - to_px((0, 0))[0] == pytest.approx(decade, rel=1e-6)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels[0] == "0"
    for mus, scale in (([1e-3, 1], "log"), ([0.0], "linear")):
        ax = fig.add_subplot()
        figures.mu_axis(ax, mus)
        assert ax.get_xscale() == scale


def test_save_is_atomic_and_reproducible(tmp_path):
    summary = paper_like_summary(mu=[0.0, 0.1, 1.0])
    first = figures.save(figures.ed_structure(summary), tmp_path / "a", dpi=50)
    second = figures.save(figures.ed_structure(summary), tmp_path / "b", dpi=50)
    assert first[1].read_bytes() == second[1].read_bytes()
    assert first[0].read_bytes() == second[0].read_bytes()
    assert Image.open(io.BytesIO(first[0].read_bytes())).format == "PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.pdf", "a.png", "b.pdf", "b.png"]


def tiny_runs(results: Path) -> dict:
    """{mu: [run dict]} of a scene's results directory (lazily opened files)."""
    runs = {}
    for d in sorted(results.glob("runs/mu*/seed*")):
        files = {name: d / f"{name}.nc" for name in (
            "traj", "traj_quarter", "cycle_contacts", "contacts", "constraints", "dynamics",
            "d2min")}
        runs.setdefault(float(d.parent.name[2:]), []).append(
            {k: xr.open_dataset(p) for k, p in files.items() if p.exists()})
    return runs


@pytest.mark.slow
@pytest.mark.workflow
@pytest.mark.engine
def test_tiny_scene_files(tiny_run, tmp_path):
    results = tiny_run / "results" / "tiny"
    runs = tiny_runs(results)
    assert len(runs) == 3
    assert_written(draw_all(pd.read_csv(results / "summary.csv"), runs), tmp_path)
