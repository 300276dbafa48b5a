"""The report's pages (analysis/report/pages.py, analysis/report/provenance.py): the
provenance page names the config hash, the engine version and every figure;
benchmark files are summed per rule; the claims page colours each verdict; the error
page says how to measure what is missing. The workflow has a rule for every figure of
the registry, and a slow test builds the real Snakemake report of the tiny scene."""

import base64
import io
import re
import subprocess
import sys

import pandas as pd
import pytest
from docutils.core import publish_parts
from PIL import Image

from analysis.report import provenance
from analysis.report.claims import evaluate_claims
from analysis.report.fits import fits_table
from analysis.report.figures.registry import FIGURES
from analysis.report.pages import claims_page, error_page, headline_rst, verdict_counts
from analysis.report.speed_vs_error import error_table
from conftest import ROOT, TINY, snakemake
from test_claims import paper_like_summary

SHA = "f74ca6a5db94fcb7ec13043128102262105550d16139c33a199bd4a2977321ca"
ENGINE = "LAMMPS (29 Sep 2021 - Update 2)"


def _page(**changes):
    runs = pd.DataFrame({"mu": [0.0, 0.1], "seed": [1, 2], "cycles": [10, 10],
                         "engine": "lammps", "engine_version": ENGINE,
                         "config_sha256": [SHA, "0" * 64]})
    figs = pd.DataFrame({"figure": list(FIGURES), "file": [f"{f}.png" for f in FIGURES],
                         "bytes": 1000, "sha256": "ab" * 32})
    args = dict(scene="tiny", scene_dir="results/tiny",
                config={"scene": "tiny", "sweep": {"mu": [0, 0.1]}},
                config_sha256=SHA, git_commit="abc123-dirty", runs=runs,
                packages=provenance.python_packages(),
                runtimes=provenance.benchmark_table([]), disk_bytes=12_345_678, figures=figs,
                claims=evaluate_claims(paper_like_summary()),
                machine=pd.DataFrame({"what": ["CPU"], "value": ["Test CPU 9000"]}),
                checksums=pd.DataFrame({"file": ["summary.csv"], "bytes": [10],
                                        "xxh128": ["cd" * 16], "source": ["computed"]}),
                inputs=pd.DataFrame(columns=["file", "bytes", "xxh128", "source"]),
                shown_inputs={"mu0/seed1/prepare.in": "units cgs"}, profile="cores: 2")
    args.update(changes)
    return provenance.provenance_page(**args)


def test_provenance_names_hash_engine_and_every_figure():
    text = _page()
    assert SHA in text and ENGINE in text and "abc123-dirty" in text
    for name in FIGURES:
        assert f"{name}.png" in text
    assert "12.3 MB" in text
    for package in ("numpy", "matplotlib", "snakemake", "xarray"):
        assert f"<td>{package}</td>" in text
    # the second run was made with another config: flagged
    assert text.count("<td>True</td>") == 1 and text.count("<td>False</td>") == 1
    assert "Z-bar falls" in text
    for shown in ("Test CPU 9000", "cd" * 16, "units cgs", "cores: 2"):
        assert shown in text


def test_checksums_take_the_recorded_digest_and_hash_the_rest(tmp_path):
    from analysis.common import digests
    (tmp_path / "runs" / "mu0" / "seed1").mkdir(parents=True)
    stored = tmp_path / "runs" / "mu0" / "seed1" / "traj.nc"
    stored.write_bytes(b"netcdf bytes")
    digests.record(stored)
    stored.write_bytes(b"changed after")  # the record keeps what the writer wrote
    (tmp_path / "summary.csv").write_text("mu,seed\n0,1\n")
    (tmp_path / "runs" / "mu0" / "seed1" / "engine").mkdir()
    (tmp_path / "runs" / "mu0" / "seed1" / "engine" / "chunk0000.restart").write_bytes(b"x")
    table = provenance.result_checksums(tmp_path).set_index("file")
    assert list(table.index) == ["runs/mu0/seed1/traj.nc", "summary.csv"]  # no engine files
    assert table.loc["runs/mu0/seed1/traj.nc", "source"] == "recorded"
    assert table.loc["runs/mu0/seed1/traj.nc", "xxh128"] != digests.digest(stored)
    assert table.loc["summary.csv", "xxh128"] == digests.digest(tmp_path / "summary.csv")


def test_machine_names_the_cpu_and_the_engine_packages(tmp_path, monkeypatch):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nmodel name\t: Test CPU @ 2.0GHz\n")
    assert provenance.cpu_model(info) == "Test CPU @ 2.0GHz"
    # (dpkg-query on an engine's name would count as starting it: the fast tier's guard)
    monkeypatch.setattr(provenance, "debian_version", lambda name: f"v-{name}")
    table = provenance.machine().set_index("what")["value"]
    assert table["Debian lammps"] == "v-lammps" and table["Debian openmpi-bin"] == "v-openmpi-bin"
    assert "CPU" in table.index
    monkeypatch.undo()
    assert provenance.debian_version("no-such-package-here") in ("not installed",
                                                                  "unknown (no dpkg-query)")


def test_provenance_escapes_what_it_shows():
    text = _page(config={"scene": "<script>"}, git_commit="a&b")
    assert "<script>" not in text and "&lt;script&gt;" in text and "a&amp;b" in text


def test_figure_files_name_size_and_sha256(tmp_path):
    path = tmp_path / "fig1.png"
    path.write_bytes(b"abc")
    table = provenance.figure_files([path])
    assert table.to_dict("records") == [dict(
        figure="fig1", file="fig1.png", bytes=3,
        sha256="ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad")]


def test_benchmark_table_sums_per_rule(tmp_path):
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    files = []
    for rule, name, s, rss in (("dynamics", "mu0_seed1.tsv", 2.0, 100.0),
                               ("dynamics", "mu1_seed1.tsv", 3.0, 150.0),
                               ("figure_fig1", "scene.tsv", 5.0, 200.0)):
        path = tmp_path / "benchmarks" / rule / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(header + f"{s}\t0:00:0{s:.0f}\t{rss}\t1\t1\t1\t0\t0\t50\t{s / 2}\n")
        files.append(path)
    (tmp_path / "benchmarks" / "broken").mkdir()
    (tmp_path / "benchmarks" / "broken" / "x.tsv").write_text("")
    table = provenance.benchmark_table(sorted((tmp_path / "benchmarks").glob("**/*.tsv")))
    dyn = table.set_index("rule").loc["dynamics"]
    assert dyn["jobs"] == 2 and dyn["wall_s_total"] == 5.0 and dyn["wall_s_max"] == 3.0
    assert dyn["max_rss_mb"] == 150.0 and dyn["cpu_s_total"] == 2.5
    assert list(table["rule"]) == ["dynamics", "figure_fig1"]
    assert provenance.disk_usage(tmp_path) == sum(p.stat().st_size for p in files)


def test_claims_page_colours_each_verdict():
    summary = paper_like_summary()
    summary["zbar"] = 4.0
    text = claims_page("tiny", evaluate_claims(summary), fits_table(summary))
    assert "class='fails'" in text and "class='holds'" in text
    one = paper_like_summary(mu=[0.1])
    one["steady"] = None   # nothing decidable: every verdict undecided
    text = claims_page("tiny", evaluate_claims(one), fits_table(one))
    assert "class='undecided'" in text and "class='holds'" not in text
    assert "<td>mu_min</td>" in text  # the fits: the zone's edges even with one mu
    caged_nowhere = one.assign(tmsd_slope=1.0, tmsd_slope_lo=0.9, tmsd_slope_hi=1.1)
    text = claims_page("tiny", evaluate_claims(caged_nowhere), fits_table(caged_nowhere))
    assert "No glass zone in this scene" in text


def test_the_headline_renders_as_the_report_renders_its_front_text():
    # docutils as Snakemake's report calls it (an include of the file, raw HTML on):
    # the figure whole, every claim with its verdict coloured, no line refused.
    png = io.BytesIO()
    Image.new("RGB", (300, 100), "white").save(png, format="PNG")
    claims = evaluate_claims(paper_like_summary())
    rst = headline_rst("tiny", claims, png.getvalue())
    assert max(map(len, rst.splitlines())) < 10_000  # docutils' line-length limit
    body = publish_parts(rst, writer="html",
                         settings_overrides={"report_level": 2, "halt_level": 2})["body"]
    (uri,) = re.findall(r"src='data:image/png;base64,([^']+)'", body)
    assert base64.b64decode(re.sub(r"\s", "", uri)) == png.getvalue()
    assert body.count("<tr><td>") == len(claims)
    for verdict in claims["verdict"]:
        assert f"'>{verdict}</td>" in body
    assert verdict_counts(claims) in body


def test_the_verdict_counts_read_alike_for_one_and_for_many():
    claims = pd.DataFrame({"verdict": ["holds", "holds", "does not hold"]})
    assert verdict_counts(claims) == "holds: 2, does not hold: 1, not enough data: 0"


def test_error_page_without_a_table_says_how_to_measure_it():
    text = error_page("tiny", None, "")
    assert "No speed-against-error table yet" in text
    assert "snakemake --cores 2 speed_vs_error" in text


def test_error_page_shows_the_scenes_rows_against_the_reference():
    from test_speed_vs_error import VARIANTS, runs
    records = runs("ref", [3.8, 4.0, 4.2], wall=100.0) + runs("dflt", [4.1, 4.3, 4.2], wall=30.0)
    study = error_table(pd.DataFrame(records), [VARIANTS[0], VARIANTS[3]])
    text = error_page("default", study, "docs/speed-vs-error/table.csv")
    assert "<code>docs/speed-vs-error/table.csv</code>" in text
    assert "This scene against the reference" in text and "not in the study" not in text
    assert "Scene tiny is not in the study" in error_page("tiny", study, "table.csv")


@pytest.mark.workflow
@pytest.mark.engine
def test_every_registered_figure_has_a_rule(tmp_path):
    rules = snakemake(tmp_path, "--list-rules").stdout.split()
    for name in FIGURES:
        assert f"figure_{name}" in rules, name


@pytest.mark.workflow
@pytest.mark.engine
def test_the_snakemake_report_of_the_tiny_scene(tiny_run):
    from shear_workflow import configuration
    from shear_workflow import study
    cfg, _ = configuration.load(TINY)
    sha = configuration.config_sha256(study.host_config(cfg))
    target = tiny_run / "results" / "tiny" / "report.html"
    cmd = [sys.executable, "-m", "snakemake", "--cores", "1", "-s", str(ROOT / "Snakefile"),
           "--directory", str(tiny_run), "--configfile", str(TINY), "--report", str(target)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    text = target.read_text()
    assert sha in text
    for name in FIGURES:
        assert f"{name}.png" in text
    provenance_html = (tiny_run / "results" / "tiny" / "report" / "provenance.html").read_text()
    assert sha in provenance_html and "LAMMPS" in provenance_html
