"""Every figure of the registry drawn from synthetic runs, and what it draws checked
against the data it came from: a series against mu plots the summary's mean per mu,
a curve is its dataset's curve, a map draws one disk per particle and one segment
per contact of its triangle. The figures are also drawn for a single mu, for mu = 0
with NaN values, for empty inputs and from the tiny scene's real files when present.

Per-run inputs are small synthetic Datasets in the layouts of outputs.md (a jittered
pack of disks with walls, contacts between neighbours, curves of the right shape), so
the whole module runs in seconds without the engine."""

import io
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from matplotlib import colors
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure
from PIL import Image

from analysis.constraints.percolation import CONTACT_CLASSES
from analysis.dynamics.outputs import TAUS
from analysis.report import claims
from analysis.report.figures import aging, axes, extended, maps, paper, series, snapshot, style
from analysis.report.figures.axes import format_mu, mu_axis
from analysis.report.figures.inputs import FigureInputs
from analysis.report.figures.registry import FIGURES, SUMMARY
from analysis.report.figures.style import TAU_STYLES
from analysis.report.fits import fits_table
from analysis.common.statistics import aggregate_by_mu
from analysis.store.netcdf import open_run_file
from conftest import ROOT
from test_claims import paper_like_summary

VERMILLION = colors.to_rgba(style.OKABE_ITO["vermillion"])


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
    aged_t = np.r_[0.0, np.geomspace(2, frames // 2, 6).round()]
    glass = 0.02 <= mu <= 0.2
    d = 0.01 if glass else 0.5
    dynamics = xr.Dataset({
        "tmsd": ("t", d * t ** (0.05 if glass else 1.0) * (t > 0)),
        # the aged pack: frozen in the zone, diffusive elsewhere
        "tmsd_aged": ("aged_t", (d * aged_t ** (0.0 if glass else 1.0)) * (aged_t > 0)),
        "rmsd": ("t", 0 * t if mu == 0 else 0.02 * t ** 2),
        "overlap": ("t", np.exp(-t / (500 if glass else 5))),
        "p_voronoi": ("t", np.exp(-t / (400 if glass else 4))),
        "p_contact": ("t", np.exp(-t / (300 if glass else 3))),
        "chi4": ("t", 5 * t * np.exp(-t / 8) * (0.1 if glass else 1)),
        # the aging series in blocks: a glassy pack slows down and goes quiet
        "age_cycle": ("age", 10 + 10 * np.arange(4) + 4.5),
        "age_tmsd": ("age", (1e-4 if glass else 1e-2) * np.array([4, 2, 1, 1.0])),
        "age_quiet": ("age", np.array([0, 0.3, 0.8, 0.9]) if glass else np.zeros(4)),
        "age_broken": ("age", np.full(4, 0.01 if glass else 0.4)),
        "age_z": ("age", np.full(4, 3.5)),
        "age_wall_height": ("age", 31.0 - 0.001 * np.arange(4))},
        coords={"t": t, "aged_t": aged_t})
    d2 = np.where(wall == 1, 0.0, rng.lognormal(-6, 1.5, n))
    d2[:3] = np.nan
    d2min = xr.Dataset({"d2min_cycle": ("atom", d2), "d2min_quarter": ("atom", 2 * d2)},
                       attrs={"reference_frame": 0})
    files = dict(traj=traj, traj_quarter=quarter, cycle_contacts=cycle_contacts,
                 contacts=contacts, constraints=constraints, dynamics=dynamics, d2min=d2min)
    return {kind: file.assign_attrs(mu=mu, seed=seed) for kind, file in files.items()}


def snapshot_of(run: dict) -> xr.Dataset:
    return snapshot.map_snapshot(run["traj"], run["constraints"], run["d2min"],
                                 run["cycle_contacts"], run["traj_quarter"], run["contacts"])


def inputs_for(entry, summary, runs_by_mu: dict) -> FigureInputs:
    """What the entry's rule gives it: the summary if it reads it, and every run's
    file of each kind it reads (of the kinds every run has)."""
    runs = [(mu, run) for mu, of_mu in runs_by_mu.items() for run in of_mu]
    kinds = [k for k in entry.reads if k != SUMMARY and all(k in run for _, run in runs)]
    return FigureInputs(summary if SUMMARY in entry.reads else None,
                        {k: [run[k] for _, run in runs] for k in kinds})


def draw_all(summary, runs_by_mu: dict) -> dict:
    """Every figure of the registry from a summary and {mu: [run dict, ...]}."""
    return {name: entry.draw(inputs_for(entry, summary, runs_by_mu))
            for name, entry in FIGURES.items()}


def assert_written(figs: dict, tmp_path: Path, dpi: int = 60, pdf: bool = False) -> None:
    """Every figure of the registry saved; the PNG decodes, the PDF (slower, only
    where ``pdf``) is one; nothing half-written left behind."""
    assert set(figs) == set(FIGURES)
    formats = ("png", "pdf") if pdf else ("png",)
    for name, fig in figs.items():
        paths = style.save(fig, tmp_path / name, dpi=dpi, formats=formats)
        assert [p.suffix for p in paths] == [f".{f}" for f in formats]
        with Image.open(paths[0]) as image:
            image.load()
            assert min(image.size) > 100
        if pdf:
            assert paths[1].read_bytes().startswith(b"%PDF")
    assert not list(tmp_path.glob(".*.part"))


# ------------------------------------------------------------ reading figures
def panel_axes(fig: Figure, letter: str, title: str = ""):
    """The axes whose panel title (``style.panel``) is ``letter`` and ``title``."""
    want = f"$\\bf{{{letter}}}$  {title}".rstrip()
    found = [ax for ax in fig.axes if ax.get_title(loc="left") == want]
    assert len(found) == 1, (want, [ax.get_title(loc="left") for ax in fig.axes])
    return found[0]


def labelled(ax, label: str):
    """The one line of ``ax`` with that legend label."""
    found = [line for line in ax.lines if line.get_label() == label]
    assert len(found) == 1, (label, [line.get_label() for line in ax.lines])
    return found[0]


def styled_line(ax, color, ls: str, marker: str):
    """The one line of ``ax`` drawn with that colour, line style and marker."""
    found = [line for line in ax.lines if line.get_color() == color
             and line.get_linestyle() == ls and line.get_marker() == marker]
    assert len(found) == 1, (color, ls, marker)
    return found[0]


def curves(ax) -> list:
    """The unlabelled data curves of ``ax`` (not guides, levels or error-bar caps)."""
    return [line for line in ax.lines if line.get_label().startswith("_")
            and len(line.get_xdata()) > 2 and line.get_linestyle() != "None"]


def legend_texts(fig: Figure) -> list[str]:
    legends = [ax.get_legend() for ax in fig.axes] + list(fig.legends)
    return [t.get_text() for leg in legends if leg is not None for t in leg.get_texts()]


def assert_plots(line, expected: pd.Series) -> None:
    """``line`` plots ``expected`` (values indexed by mu) and nothing else."""
    np.testing.assert_allclose(line.get_xdata(), expected.index.to_numpy(dtype=float))
    np.testing.assert_allclose(line.get_ydata(), expected.to_numpy(dtype=float))


def mean_by_mu(summary: pd.DataFrame, column: str) -> pd.Series:
    """The column's mean over the runs of each mu (NaN runs skipped), defined mu only."""
    return summary.groupby("mu")[column].mean().dropna()


def assert_curves(ax, expected: list) -> None:
    """The data curves of ``ax`` are ``expected`` [(x, y), ...], in that order."""
    drawn = curves(ax)
    assert len(drawn) == len(expected)
    for line, (x, y) in zip(drawn, expected):
        np.testing.assert_allclose(line.get_xdata(), x)
        np.testing.assert_allclose(line.get_ydata(), y)


def assert_map(ax, snap: xr.Dataset, network: str, d2min: str, quarter: bool) -> None:
    """One disk per particle at its position; one segment per ``network`` contact
    whose midpoint lies in the upper-left triangle of the frame, coloured by its
    value (|Fn| over the panel's mean for forces); vermillion exactly for the mobile
    disks of the lower-right triangle whose D2min is undefined."""
    x = snap["xq" if quarter else "x"].values
    y = snap["yq" if quarter else "y"].values
    disks = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    assert len(disks) == 1
    np.testing.assert_allclose(disks[0].get_offsets(), np.c_[x, y])
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()

    def upper(px, py):
        return (py - y0) / (y1 - y0) > (px - x0) / (x1 - x0)

    ci, cj = snap[f"{network}_i"].values, snap[f"{network}_j"].values
    shown = upper((x[ci] + x[cj]) / 2, (y[ci] + y[cj]) / 2)
    value = snap[network].values
    if network != "cbar":
        value = value / value.mean()
    lines = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(lines) == 1 and 0 < shown.sum() < ci.size
    assert len(lines[0].get_segments()) == shown.sum()
    np.testing.assert_allclose(lines[0].get_array(), value[shown])
    wall = snap["wall"].values.astype(bool)
    undefined = ~upper(x, y) & ~wall & np.isnan(snap[d2min].values)
    is_vermillion = np.all(disks[0].get_facecolor() == VERMILLION, axis=1)
    assert undefined.any()
    np.testing.assert_array_equal(is_vermillion, undefined)


# ------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def paper_runs():
    return {m: [synthetic_run(m, s) for s in (1, 2)] for m in (0.0, 1e-3, 0.01, 0.05, 0.1, 1.0)}


@pytest.fixture(scope="module")
def paper_summary(paper_runs):
    return paper_like_summary(mu=sorted(paper_runs))


@pytest.fixture(scope="module")
def paper_figures(paper_summary, paper_runs):
    return draw_all(paper_summary, paper_runs)


# ------------------------------------------------------------ the registry
def test_every_figure_has_its_caption_and_reads_files_of_the_contract():
    # (that each draws from no more than it reads: every figure below is drawn from
    # FigureInputs holding only its entry's kinds, and by_mu refuses any other)
    for name, entry in FIGURES.items():
        assert (ROOT / "workflow" / "report" / entry.caption).is_file(), name
        assert entry.subcategory in ("Main", "Extended Data")
        assert set(entry.reads) <= {SUMMARY, "traj", "traj_quarter", "cycle_contacts",
                                    "contacts", "constraints", "dynamics", "d2min"}


def test_a_figure_is_refused_a_kind_it_does_not_read():
    with pytest.raises(KeyError, match="no dynamics files"):
        FigureInputs(paper_like_summary(mu=[0.1])).by_mu("dynamics")


def test_figure_inputs_open_a_path_only_when_it_is_read(tmp_path):
    run = synthetic_run(0.1)
    path = tmp_path / "dynamics.nc"
    run["dynamics"].to_netcdf(path)
    files = {"dynamics": [path, run["dynamics"]], "traj": [tmp_path / "never.nc"] * 2}
    with FigureInputs(files=files) as data:
        opened, given = data.by_mu("dynamics")[0.1]
        assert given is run["dynamics"]
        np.testing.assert_array_equal(opened["tmsd"], run["dynamics"]["tmsd"])
        assert data.snapshots([]) == {}   # no map asked for: traj.nc never opened


def test_figure_inputs_read_each_run_s_mu_from_its_files(tmp_path):
    # No list of mu travels beside the files: each file says whose run it is.
    runs = [synthetic_run(mu, seed) for mu, seed in ((0.5, 1), (0.01, 1), (0.5, 2))]
    paths = []
    for k, run in enumerate(runs):
        paths.append(tmp_path / f"dynamics{k}.nc")
        run["dynamics"].to_netcdf(paths[-1])
    with FigureInputs(files={"dynamics": paths, "traj": [r["traj"] for r in runs]}) as data:
        assert data.mus == [0.5, 0.01, 0.5]
        grouped = data.by_mu("traj")
        assert [len(grouped[mu]) for mu in (0.5, 0.01)] == [2, 1]
        assert grouped[0.5][1] is runs[2]["traj"]
    with pytest.raises(ValueError, match="one entry per run"):
        FigureInputs(files={"dynamics": paths, "traj": paths[:2]})


# ------------------------------------------------------- what is drawn: Main
def test_the_mu_whose_runs_are_not_steady_are_named_in_figs_1_2_and_ed(paper_summary):
    # one seed of mu = 0.1 drifted: Fig. 1 says so once, under panel c, for the whole
    # figure; a steady sweep says nothing
    summary = paper_summary.copy()
    assert not any("not steady" in t for t in legend_texts(paper.fig1(summary)))
    summary["steady"] = ~((summary["mu"] == 0.1) & (summary["seed"] == 2))
    texts = legend_texts(paper.fig1(summary))
    assert texts.count(r"not steady: $\mu$ = 0.1") == 1
    # and Fig. 2 (its eta panel) and the Extended Data times over tau_cont
    for fig in (paper.fig2(summary, {}), extended.ed_structure(summary)):
        assert legend_texts(fig).count(r"not steady: $\mu$ = 0.1") == 1


def test_fig1_plots_the_summarys_slopes_msd_and_relaxation_times(paper_figures, paper_summary):
    fig, summary = paper_figures["fig1"], paper_summary
    a, b, c = (panel_axes(fig, k) for k in "abc")
    assert_plots(labelled(a, "TMSD"), mean_by_mu(summary, "tmsd_slope"))
    assert_plots(labelled(a, "RMSD"), mean_by_mu(summary, "rmsd_slope"))  # NaN at mu = 0
    assert r"no RMSD slope: $\mu$ = 0" in legend_texts(fig)
    tmsd_1, rmsd_1 = mean_by_mu(summary, "tmsd_1"), mean_by_mu(summary, "rmsd_1")
    assert_plots(labelled(b, r"TMSD (cm$^2$)"), tmsd_1)
    assert_plots(labelled(b, r"RMSD (rad$^2$)"), rmsd_1[rmsd_1 > 0])   # log axis: 0 left out
    # TMSD(t = 1)'s bars: one standard deviation over the runs
    std = summary.groupby("mu")["tmsd_1"].std()
    bars = {s[0, 0]: (s[0, 1], s[1, 1]) for s in b.containers[0].lines[2][0].get_segments()}
    for mu, (low, high) in bars.items():
        assert (low, high) == pytest.approx((tmsd_1[mu] - std[mu], tmsd_1[mu] + std[mu]))
    for name in TAUS:
        assert_plots(labelled(c, style.TAU_STYLES[name][2]), mean_by_mu(summary, name))
    # the censored times (mu = 0.05) drawn open: one marker per time
    open_markers = [line for line in c.lines if line.get_markerfacecolor() == "white"]
    assert len(open_markers) == len(TAUS)
    assert all(list(line.get_xdata()) == [0.05] for line in open_markers)


def test_fig1_draws_the_aged_pack_s_slope_where_it_was_measured(paper_summary):
    """Caged in the zone's mu once aged, diffusive elsewhere: panel a draws the aged
    pack's per-mu mean beside the all-origin slopes; a summary without it, nothing."""
    glass = paper_summary["mu"].between(0.02, 0.2)
    slope = np.where(glass, 0.0, 1.0) + 0.01 * paper_summary["seed"]
    aged = paper_summary.assign(tmsd_aged_slope=slope, tmsd_aged_slope_lo=slope - 0.05,
                                tmsd_aged_slope_hi=slope + 0.05)
    a = panel_axes(paper.fig1(aged), "a")
    assert_plots(labelled(a, "aged TMSD"), mean_by_mu(aged, "tmsd_aged_slope"))
    assert "aged TMSD" not in [line.get_label()
                                     for line in panel_axes(paper.fig1(paper_summary), "a").lines]


def test_fig1_shows_each_run_and_the_papers_zone(paper_figures, paper_summary):
    a, b = panel_axes(paper_figures["fig1"], "a"), panel_axes(paper_figures["fig1"], "b")
    blue = colors.to_rgba(style.OKABE_ITO["blue"])
    faint = [line for line in a.lines if line.get_linestyle() == "None"
             and line.get_markersize() == series.SEED_MARKER
             and colors.to_rgba(line.get_markeredgecolor()) == blue]
    points = sorted(zip(np.concatenate([p.get_xdata() for p in faint]),
                        np.concatenate([p.get_ydata() for p in faint])))
    want = sorted(zip(paper_summary["mu"], paper_summary["tmsd_slope"]))
    np.testing.assert_allclose(points, want)  # two seeds at each mu, each its own marker
    for ax in (a, b):  # the paper's edges: vertical dashed lines at 0.02 and 0.2
        edges = [line.get_xdata()[0] for line in ax.lines
                 if line.get_color() == axes.PAPER_COLOUR and len(line.get_xdata()) == 2]
        assert edges == [claims.PAPER_MU_MIN, claims.PAPER_MU_MAX]
    assert r"paper's $\mu_{\min}$, $\mu_{\max}$" in legend_texts(paper_figures["fig1"])
    aggregated = paper.fig1(aggregate_by_mu(paper_summary))  # no runs left: no markers
    assert not [line for line in panel_axes(aggregated, "a").lines
                if line.get_markersize() == series.SEED_MARKER]


def test_fig2_plots_coordination_eta_and_the_cbar_pdf_of_the_runs(paper_figures,
                                                                   paper_summary, paper_runs):
    fig, summary = paper_figures["fig2"], paper_summary
    a, b, c = (panel_axes(fig, k) for k in "abc")
    ok = style.OKABE_ITO
    for colour, marker, column in ((ok["blue"], "o", "zbar"), (ok["vermillion"], "s", "cpp"),
                                   (ok["green"], "^", "cbar")):
        assert_plots(styled_line(a, colour, "-", marker), mean_by_mu(summary, column))
    assert_plots(styled_line(a, ok["blue"], "--", "none"), mean_by_mu(summary, "z_gamma0"))
    mean_field = mean_by_mu(summary, "zbar") * mean_by_mu(summary, "cbar") / 2
    assert_plots(styled_line(a, "0.4", "-.", "none"), mean_field)
    for name, label in (("eta_break", r"$\eta_{\rm break}$"), ("eta_slide", r"$\eta_{\rm slide}$"),
                        ("eta_lock", r"$\eta_{\rm lock}$")):
        assert_plots(labelled(b, label), mean_by_mu(summary, name))
    # one PDF per mu (six at most), the mean over its runs
    expected = [(runs[0]["constraints"]["cbar_bin"],
                 np.mean([r["constraints"]["cbar_particle_pdf"] for r in runs], axis=0))
                for _, runs in sorted(paper_runs.items())]
    assert_curves(c, expected)


def test_fig3_maps_the_networks_and_d2min_of_the_chosen_runs(paper_figures, paper_summary,
                                                              paper_runs):
    fig = paper_figures["fig3"]
    chosen = maps.map_mus(paper_summary, paper_runs)
    assert len(chosen) == maps.MAP_MU
    for letter, mu in zip("abcd", chosen):
        ax = panel_axes(fig, letter, rf"$\mu$ = {format_mu(mu)}")
        assert_map(ax, snapshot_of(paper_runs[mu][0]), "cbar", "d2min_cycle", quarter=False)


def test_fig4_plots_percolation_per_contact_class_and_maps_maximal_strain(
        paper_figures, paper_summary, paper_runs):
    fig, summary = paper_figures["fig4"], paper_summary
    a, dim = panel_axes(fig, "a"), panel_axes(fig, "a", "dimension")
    labels = [paper.class_label(cls) for cls in CONTACT_CLASSES]
    assert labels == [r"$\overline{C^{ij}} \leq 1$", r"$1 < \overline{C^{ij}} \leq 1.99$",
                      r"$\overline{C^{ij}} > 1.99$"]
    assert legend_texts(fig)[:3] == labels
    for cls, label in zip(CONTACT_CLASSES, labels):
        assert_plots(labelled(a, label), mean_by_mu(summary, f"cluster_fraction_{cls}"))
        assert_plots(styled_line(dim, paper.CLASS_COLOURS[cls], ":", "^"),
                     mean_by_mu(summary, f"cluster_dimension_{cls}"))
    mu = maps.fig4_map_mu(paper_runs)
    b = panel_axes(fig, "b", rf"$\mu$ = {format_mu(mu)}, maximal strain")
    assert_map(b, snapshot_of(paper_runs[mu][0]), "cbar", "d2min_quarter", quarter=True)


# ---------------------------------------------- what is drawn: Extended Data
def lag_curve(runs, var, lag="t"):
    """(t, y) of ``var`` averaged over ``runs``' dynamics, at t >= 1 where positive."""
    t = runs[0]["dynamics"][lag].values
    y = np.mean([r["dynamics"][var].values for r in runs], axis=0)
    keep = (t >= 1) & (y > 0)
    return t[keep], y[keep]


def test_ed_msd_plots_every_runs_msd_and_leaves_out_a_zero_rmsd(paper_figures, paper_runs):
    fig = paper_figures["ed_msd"]
    by_mu = sorted(paper_runs.items())
    assert_curves(panel_axes(fig, "a"), [lag_curve(runs, "tmsd") for _, runs in by_mu])
    assert_curves(panel_axes(fig, "b"), [lag_curve(runs, "rmsd") for m, runs in by_mu if m > 0])
    assert r"RMSD $\equiv$ 0, not shown: $\mu$ = 0" in legend_texts(fig)
    assert_curves(panel_axes(fig, "c"), [lag_curve(runs, "tmsd_aged", "aged_t")
                                         for _, runs in by_mu])


def test_ed_persistence_and_chi4_plot_the_runs_curves(paper_figures, paper_runs):
    by_mu = sorted(paper_runs.items())
    for letter, var in zip("abc", ("overlap", "p_voronoi", "p_contact")):
        assert_curves(panel_axes(paper_figures["ed_persistence"], letter),
                      [lag_curve(runs, var) for _, runs in by_mu])
    chi4 = paper_figures["ed_chi4"].axes[0]
    assert_curves(chi4, [lag_curve(runs, "chi4") for _, runs in by_mu])


def test_ed_forces_plot_the_force_pdfs_at_both_phases(paper_figures, paper_runs):
    fig = paper_figures["ed_forces"]
    for letter, var, phase in (("a", "fn_pdf", 0), ("b", "ft_pdf", 0), ("c", "fn_pdf", 1),
                               ("d", "ft_pdf", 1)):
        expected = []
        for _, runs in sorted(paper_runs.items()):
            con = runs[0]["constraints"]
            y = np.mean([r["constraints"][var].values[phase] for r in runs], axis=0)
            if np.isfinite(y).any():   # ft_pdf is undefined at mu = 0
                expected.append((con["force_bin"].values[y > 0], y[y > 0]))
        strain = r"$\gamma$ = 0" if phase == 0 else r"$\gamma = \gamma_0$"
        assert_curves(panel_axes(fig, letter, strain), expected)
    assert r"$|F_t|$ undefined: $\mu$ = 0" in legend_texts(fig)


def test_ed_structure_plots_phi_rattlers_and_the_times_over_tau_cont(paper_figures,
                                                                     paper_summary):
    fig, summary = paper_figures["ed_structure"], paper_summary
    assert_plots(curves(panel_axes(fig, "a"))[0], mean_by_mu(summary, "phi"))
    assert_plots(curves(panel_axes(fig, "b"))[0], mean_by_mu(summary, "rattler_fraction"))
    c = panel_axes(fig, "c")
    uncensored = ~summary.groupby("mu")["tau_cont_censored"].any()
    for name in TAUS[1:]:
        ratio = mean_by_mu(summary, name) / mean_by_mu(summary, "tau_cont")
        label = style.TAU_STYLES[name][2] + r"$/\tau_{\rm cont}$"
        assert_plots(labelled(c, label), ratio[uncensored])


def test_ed_force_network_maps_the_forces_at_both_phases(paper_figures, paper_summary,
                                                          paper_runs):
    fig = paper_figures["ed_force_network"]
    chosen = maps.map_mus(paper_summary, paper_runs)
    letters = iter("abcdefgh")
    for network, d2min, quarter, strain in maps.FORCE_ROWS:
        for mu in chosen:
            ax = panel_axes(fig, next(letters), rf"$\mu$ = {format_mu(mu)}, {strain}")
            assert_map(ax, snapshot_of(paper_runs[mu][0]), network, d2min, quarter)


# -------------------------------------------------------- every case drawn
def test_paper_like_sweep_is_written(tmp_path, paper_figures):
    assert_written(paper_figures, tmp_path, pdf=True)


def test_single_mu(tmp_path):
    summary = paper_like_summary(mu=[0.1], seeds=(1,))
    figs = draw_all(summary, {0.1: [synthetic_run(0.1)]})
    assert_plots(labelled(panel_axes(figs["fig1"], "a"), "TMSD"),
                 mean_by_mu(summary, "tmsd_slope"))
    assert_written(figs, tmp_path)


def test_single_mu_zero(tmp_path):
    runs = {0.0: [synthetic_run(0.0)]}
    figs = draw_all(paper_like_summary(mu=[0.0], seeds=(1,)), runs)
    assert panel_axes(figs["fig1"], "a").get_xscale() == "linear"
    assert_written(figs, tmp_path)


def test_mu_zero_and_nan_values(tmp_path):
    summary = paper_like_summary(mu=[0.0, 0.01, 1.0])
    for name in ("tmsd_slope", "rmsd_1", "cluster_dimension_le1", "tau_qs"):
        summary.loc[summary["mu"] == 0.0, name] = np.nan
    summary["tau_cont_censored"] = True
    runs = {m: [synthetic_run(m)] for m in (0.0, 0.01, 1.0)}
    figs = draw_all(summary, runs)
    assert_plots(labelled(panel_axes(figs["fig1"], "a"), "TMSD"), mean_by_mu(summary, "tmsd_slope"))
    texts = [t.get_text() for ax in figs["ed_structure"].axes for t in ax.texts]
    assert "no ratio:\n" + r"$\tau_{\rm cont}$ censored at every $\mu$" in texts
    assert_written(figs, tmp_path)


def test_empty_and_missing_inputs_draw_notes_not_data(tmp_path):
    empty = pd.DataFrame({"mu": [], "seed": []})
    figs = {"fig1": paper.fig1(empty), "fig2": paper.fig2(empty, {}),
            "fig3": maps.fig3({}), "fig4": paper.fig4(empty, None),
            "ed_msd": extended.ed_msd({0.1: None}), "ed_persistence": extended.ed_persistence({}),
            "ed_structure": extended.ed_structure(empty),
            "ed_chi4": extended.ed_chi4({0.1: [xr.Dataset()]}),
            "ed_forces": extended.ed_forces({0.1: xr.Dataset()}),
            "ed_force_network": maps.ed_force_network({}),
            "ed_aging": aging.ed_aging({0.1: [xr.Dataset()]})}
    for name, fig in figs.items():
        assert not any(style.has_data(ax) for ax in fig.axes), name
        assert any(ax.texts for ax in fig.axes) or legend_texts(fig), name
    assert_written(figs, tmp_path)


def test_a_map_without_quarter_frames_or_contact_samples(tmp_path):
    run = synthetic_run(0.1)
    snap = snapshot.map_snapshot(run["traj"], run["constraints"], None, None, None, None)
    assert np.isnan(snap["xq"]).all() and snap.sizes["fn_contact"] == 0
    assert snap.attrs["cbar_cycle"] == 2.0
    figs = {"fig3": maps.fig3({0.1: snap}), "fig4": paper.fig4(paper_like_summary(mu=[0.1]), snap),
            "ed_force_network": maps.ed_force_network({0.1: snap})}
    texts = {name: [t.get_text() for ax in fig.axes for t in ax.texts]
             for name, fig in figs.items()}
    assert "no frame at maximal strain" in texts["fig4"]
    assert "no contacts stored" in texts["ed_force_network"]
    for name, fig in figs.items():
        style.save(fig, tmp_path / name, dpi=60)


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
    assert snapshot.sorted_slice(values, 1, 1) == slice(2, 5)
    assert snapshot.sorted_slice(values, 2, 2) == slice(5, 5)
    assert snapshot.sorted_slice(values, 5, 5) == slice(6, 8)


def test_map_mus_follow_the_papers_choice():
    summary = paper_like_summary()
    mus = sorted(summary["mu"].unique())
    chosen = maps.map_mus(summary, mus)
    assert chosen[0] == 0.0 and chosen[-1] == 10.0 and len(chosen) == 4
    assert chosen[1] == 0.01                    # the largest below mu_min = 0.02
    assert 0.02 <= chosen[2] <= 0.2             # inside the glass zone
    assert maps.map_mus(summary, [0.0, 1.0]) == [0.0, 1.0]
    assert maps.fig4_map_mu(mus) == 0.1
    assert maps.fig4_map_mu([0.0]) == 0.0 and maps.fig4_map_mu([]) is None


def test_mu_axis_puts_zero_one_decade_below_the_smallest_mu():
    fig = Figure()
    ax = fig.add_subplot()
    ax.plot([0, 1e-3, 1], [1, 2, 3])
    mu_axis(ax, [0, 1e-3, 1])
    assert ax.get_xscale() == "symlog"
    to_px = ax.transData.transform
    decade = to_px((1e-2, 0))[0] - to_px((1e-3, 0))[0]
    assert to_px((1e-3, 0))[0] - to_px((0, 0))[0] == pytest.approx(decade, rel=1e-6)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels[0] == "0"
    for mus, scale in (([1e-3, 1], "log"), ([0.0], "linear")):
        ax = fig.add_subplot()
        mu_axis(ax, mus)
        assert ax.get_xscale() == scale


def test_save_is_atomic_and_reproducible(tmp_path):
    summary = paper_like_summary(mu=[0.0, 0.1, 1.0])
    first = style.save(FIGURES["ed_structure"].draw(FigureInputs(summary)), tmp_path / "a", dpi=50)
    second = style.save(FIGURES["ed_structure"].draw(FigureInputs(summary)), tmp_path / "b", dpi=50)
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
            {k: open_run_file(p) for k, p in files.items() if p.exists()})
    return runs


@pytest.mark.slow
@pytest.mark.workflow
@pytest.mark.engine
def test_tiny_scene_files(tiny_run, tmp_path):
    results = tiny_run / "results" / "tiny"
    runs = tiny_runs(results)
    assert len(runs) == 3
    assert_written(draw_all(pd.read_csv(results / "summary.csv"), runs), tmp_path)


def test_fig1_insets_draw_the_fitted_branches():
    # The dashed line of tau_cont in each inset is the fit of fits.csv, point by point
    # (the full paper-like sweep: three mu above the zone for the power law).
    summary = paper_like_summary()
    fig, fitted = paper.fig1(summary), fits_table(summary).set_index(["quantity", "tau"])
    colour = TAU_STYLES["tau_cont"][0]
    for title, quantity, law in (
            (r"small $\mu$", "growth_rate", lambda x, a, p: p * np.exp(a * x)),
            (r"$\mu > \mu_{\max}$", "decay_exponent", lambda x, a, p: p * x ** -a)):
        ax = panel_axes(fig, "c", title)
        (line,) = [ln for ln in ax.get_lines()
                   if ln.get_linestyle() == "--" and ln.get_color() == colour]
        row = fitted.loc[(quantity, "tau_cont")]
        x, y = line.get_data()
        np.testing.assert_allclose(y, law(np.asarray(x), row["value"], row["prefactor"]),
                                   rtol=1e-12)
        assert any("paper" in t.get_text() for t in ax.texts)


def test_ed_aging_draws_a_column_per_mu_and_a_line_per_run(paper_figures, paper_runs):
    fig = paper_figures["ed_aging"]
    mus = sorted(paper_runs)
    visible = [ax for ax in fig.axes if ax.get_visible() and ax.get_lines()]
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert len(titles) == len(mus)
    runs = sum(len(paper_runs[m]) for m in mus)
    # five rows; the wall height row has its zero line besides the runs' lines
    assert sum(len(ax.get_lines()) for ax in visible) == 5 * runs + len(mus)
    wall = [ax for ax in visible if "wall" in ax.get_ylabel()]
    assert wall and all(line.get_ydata()[0] == 0 for line in wall[0].get_lines()[:-1])


def _aging_run(mu: float, seed: int) -> xr.Dataset:
    cycles = 10.0 + 10 * np.arange(4)
    return xr.Dataset({"age_cycle": ("age", cycles), "age_tmsd": ("age", np.full(4, 1e-3)),
                       "age_quiet": ("age", np.zeros(4)), "age_broken": ("age", np.ones(4)),
                       "age_z": ("age", np.full(4, 4.0)),
                       "age_wall_height": ("age", np.full(4, 30.0))},
                      attrs={"mu": mu, "seed": seed})


def test_ed_aging_keeps_a_seed_one_colour_where_the_seeds_are_few():
    from analysis.report.figures import aging
    fig = aging.ed_aging({m: [_aging_run(m, 1), _aging_run(m, 2)] for m in (0.0, 0.1)})
    colours = [[line.get_color() for line in ax.get_lines()]
               for ax in fig.axes if ax.get_title()]
    assert colours[0] == colours[1] and len(set(colours[0])) == 2
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert [label for label in labels if label.startswith("seed")] == ["seed 1", "seed 2"]


def test_ed_aging_of_a_design_with_its_own_seeds_per_mu_is_legible():
    # the headline scene: 16 mu, 38 seeds, two or three a mu; 38 seeds cannot each
    # have a colour, nor fit a legend, so the titles name them
    from analysis.report.figures import aging, legibility
    mus = (0, 0.001, 0.002, 0.003, 0.006, 0.01, 0.015, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4,
           0.5, 0.7, 1.0)
    counts = [3 if m in (0, 0.006, 0.01, 0.02, 0.2, 0.3) else 2 for m in mus]
    first = np.cumsum([0] + counts[:-1])
    runs = {m: [_aging_run(m, int(s)) for s in range(f, f + c)]
            for m, f, c in zip(mus, first, counts)}
    fig = aging.ed_aging(runs)
    tops = [ax for ax in fig.axes if ax.get_title()]
    assert len(tops) == len(mus)
    for ax, m in zip(tops, mus):
        colours = [line.get_color() for line in ax.get_lines()]
        assert len(set(colours)) == len(runs[m])
        seeds = ", ".join(str(int(ds.attrs["seed"])) for ds in runs[m])
        assert ax.get_title().endswith(f"\n{seeds}")
    assert legibility.collisions(fig) == []


# ------------------------------------------------------------ legibility
def test_the_legibility_check_finds_overlapping_and_cut_text():
    from analysis.report.figures import legibility
    fig = style.new_figure(60, 40)
    ax = fig.add_subplot()
    ax.text(0.5, 0.5, "first label", transform=ax.transAxes)
    ax.text(0.52, 0.5, "second label", transform=ax.transAxes)
    assert any("'first label' overlaps 'second label'" in f or
               "'second label' overlaps 'first label'" in f for f in legibility.collisions(fig))
    ax.texts[1].set_position((0.5, 0.2))
    assert legibility.collisions(fig) == []
    ax.text(1.3, 0.9, "past the edge", transform=ax.transAxes)
    assert legibility.collisions(fig) == ["'past the edge' is cut by the figure's edge"]


def test_every_figure_of_a_synthetic_sweep_is_legible(paper_figures):
    from analysis.report.figures import legibility
    found = {name: legibility.collisions(fig) for name, fig in paper_figures.items()}
    assert not any(found.values()), {k: v for k, v in found.items() if v}


@pytest.mark.parametrize("summary", ["default-scene/summary.csv", "relaxation/summary.csv"])
def test_fig1_of_a_real_scene_is_legible(summary):
    """The committed summaries: the default scene's has a glass zone, fitted branches
    and their notes in the insets (once over the data and past the figure's edge, with
    the inset's tick labels run together); the relaxation scene's has eleven mu."""
    from analysis.report.figures import legibility
    from conftest import ROOT
    fig = paper.fig1(pd.read_csv(ROOT / "docs" / summary))
    assert legibility.collisions(fig) == []
