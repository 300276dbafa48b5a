"""studies/redraw_scene.py on a hand-built sweep: the tables the workflow writes, and
the fits under another reading of the runs' cages."""

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.report.claims import HOLDS

from tests.report.test_claims import paper_like_summary

ROOT = Path(__file__).resolve().parents[2]
SPEC = importlib.util.spec_from_file_location("redraw_scene", ROOT / "studies" / "redraw_scene.py")
redraw_scene = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(redraw_scene)


@pytest.fixture
def committed(tmp_path):
    """A scene's summary.csv (zone 0.02..0.2, two seeds) and a zone_check.csv that
    reads every run as the test does but both seeds at mu = 0.3 as caged too."""
    summary = paper_like_summary()
    summary.to_csv(tmp_path / "summary.csv", index=False)
    check = summary[["mu", "seed"]].assign(
        caged_by_single_origins=summary["mu"].between(0.02, 0.3))
    check.to_csv(tmp_path / "zone_check.csv", index=False)
    return tmp_path


def test_the_redraw_writes_the_workflows_tables_and_fig1(committed):
    out = committed / "redrawn"
    redraw_scene.main([str(committed / "summary.csv"), str(out),
                       "--zone-check", str(committed / "zone_check.csv")])
    by_mu = pd.read_csv(out / "summary_by_mu.csv")
    assert by_mu.set_index("mu").loc[[0.0, 0.1], "n_caged"].tolist() == [0, 2]
    claims = pd.read_csv(out / "claims.csv").set_index("claim")
    assert claims.loc["A glass zone exists where the long-time TMSD slope is near 0",
                      "verdict"] == HOLDS
    edges = pd.read_csv(out / "fits.csv").set_index("quantity")
    assert (edges.loc["mu_min", "value"], edges.loc["mu_max", "value"]) == (0.02, 0.2)
    # the other reading moves mu_max to 0.3, its interval to the next mu, 0.4
    other = pd.read_csv(out / "fits_single_origins.csv").set_index("quantity")
    assert other.loc["mu_max", ["value", "lo", "hi"]].tolist() == [0.3, 0.3, 0.4]
    assert (out / "fig1.png").stat().st_size > 10_000
    assert not list(out.glob("*.xxh128"))  # docs/ gets no workflow digests


def test_a_run_the_zone_check_lacks_is_named(committed):
    check = pd.read_csv(committed / "zone_check.csv")
    check[~((check["mu"] == 0.05) & (check["seed"] == 2))].to_csv(
        committed / "zone_check.csv", index=False)
    summary = pd.read_csv(committed / "summary.csv")
    with pytest.raises(SystemExit, match="no single-origin reading of mu 0.05 seed 2"):
        redraw_scene.single_origin_reading(summary, committed / "zone_check.csv")
    assert np.isfinite(summary["mu"]).all()
