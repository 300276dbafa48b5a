"""Question: What do a scene's claims, fits and Fig. 1 read from its committed
    summary.csv under today's definitions, without its raw runs?
Command:  .venv/bin/python studies/redraw_scene.py SUMMARY.csv OUTDIR [--zone-check ZONE.csv]
    (the headline scene: docs/headline/summary.csv docs/headline
     --zone-check docs/headline/zone_check.csv)
Answer:   OUTDIR/summary_by_mu.csv, claims.csv, fits.csv and fig1.png, as the
    workflow's summary, report and figure rules write them (the same library calls);
    with --zone-check, also fits_single_origins.csv: the fits with each run read as
    caged or not by its single-origin MSDs (studies/zone_check.py) instead of the
    zone test, the independent reading of the zone's edges.
"""

import argparse
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis.common.atomic import write_csv  # noqa: E402
from analysis.report.claims import evaluate_claims  # noqa: E402
from analysis.report.figures import paper  # noqa: E402
from analysis.report.figures.style import save  # noqa: E402
from analysis.report.fits import fits_table  # noqa: E402
from analysis.report.tables import per_mu  # noqa: E402


def single_origin_reading(summary: pd.DataFrame, zone_check: Path):
    """Each run of ``summary`` caged or not by zone_check.csv's single origins; a run
    the check lacks is an error (its traj.nc was missing when the check ran)."""
    check = pd.read_csv(zone_check)[["mu", "seed", "caged_by_single_origins"]]
    merged = summary[["mu", "seed"]].merge(check, on=["mu", "seed"], how="left")
    missing = merged["caged_by_single_origins"].isna()
    if missing.any():
        runs = ", ".join(f"mu {m:g} seed {s}" for m, s in
                         merged.loc[missing, ["mu", "seed"]].itertuples(index=False))
        raise SystemExit(f"{zone_check}: no single-origin reading of {runs}")
    return merged["caged_by_single_origins"].astype(bool).to_numpy()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("summary", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--zone-check", type=Path,
                        help="zone_check.csv of the same runs (studies/zone_check.py)")
    args = parser.parse_args(argv)
    summary = pd.read_csv(args.summary)
    args.out.mkdir(parents=True, exist_ok=True)
    # no digest files beside them: these land in docs/
    write_csv(per_mu(summary), args.out / "summary_by_mu.csv", digest=False)
    write_csv(evaluate_claims(summary), args.out / "claims.csv", digest=False)
    fits = fits_table(summary)
    write_csv(fits, args.out / "fits.csv", digest=False)
    save(paper.fig1(summary), args.out / "fig1", formats=("png",))
    print(fits.to_string(index=False))
    if args.zone_check:
        other = fits_table(summary, single_origin_reading(summary, args.zone_check))
        write_csv(other, args.out / "fits_single_origins.csv", digest=False)
        print("\nthe zone read by single origins:\n" + other.to_string(index=False))


if __name__ == "__main__":
    main()
