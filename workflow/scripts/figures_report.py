"""The report's tables: the claims (rule ``claims``: claims.csv and claims.html) and
the provenance (rule ``provenance``: provenance.html).

The page builders are plain functions of their data, importable without Snakemake
(tests/report/test_report.py); the Snakemake entry at the bottom only gathers that data:

- config: the validated config as YAML and its sha256 (the hash every run file
  carries in its ``config_sha256`` attribute; a run made with another config is
  flagged);
- software: the engine and its version string from every run's traj.nc attributes
  (taken from the engine's own log by the store step), Python and every installed
  distribution (importlib.metadata), the git commit;
- runs: mu, seed, cycles of summary.csv;
- runtimes: every benchmark file under results/{scene}/benchmarks at the time the
  page is written (the rule runs after every figure, so every upstream job's file
  is there), summed per rule;
- disk: bytes of every file under results/{scene};
- the claims table and the figures (name, size, sha256).
"""

import hashlib
import html
import importlib.metadata
import os
import platform
import sys
from pathlib import Path

import pandas as pd
import yaml

from analysis.report.pages import page, table

VERDICT_CLASS = {"holds": "holds", "does not hold": "fails", "not enough data": "undecided"}


def claims_table(claims: pd.DataFrame) -> str:
    """The claims as an HTML table, verdict cells coloured."""
    head = "".join(f"<th>{h}</th>" for h in ("claim", "verdict", "evidence", "tolerance"))
    rows = []
    for row in claims.itertuples(index=False):
        cls = VERDICT_CLASS.get(row.verdict, "undecided")
        cells = [f"<td>{html.escape(str(row.claim))}</td>",
                 f"<td class='{cls}'>{html.escape(str(row.verdict))}</td>",
                 f"<td>{html.escape(str(row.evidence))}</td>",
                 f"<td>{html.escape(str(row.tolerance))}</td>"]
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>\n" + "\n".join(rows) + "\n</table>"


def claims_page(scene: str, claims: pd.DataFrame) -> str:
    counts = claims["verdict"].value_counts()
    summary = ", ".join(f"{counts.get(v, 0)} {v}" for v in VERDICT_CLASS)
    return page(f"Claims of the paper on scene {scene}", [
        ("Verdicts", f"<p>{html.escape(summary)}. Each verdict is computed from this "
                     "scene's summary.csv (analysis/report/claims.py); the tolerance column says "
                     "what counts.</p>\n" + claims_table(claims))])


def benchmark_table(paths) -> pd.DataFrame:
    """Snakemake benchmark files summed per rule (the directory under benchmarks/):
    jobs, total and longest wall time (s), total CPU time (s), largest max_rss (MB)."""
    rows = []
    for path in paths:
        path = Path(path)
        try:
            bench = pd.read_csv(path, sep="\t")
        except (pd.errors.EmptyDataError, pd.errors.ParserError):
            continue
        rule = path.parent.name if path.parent.name != "benchmarks" else path.stem
        for rec in bench.to_dict("records"):
            rows.append(dict(rule=rule, s=rec.get("s"), cpu_time=rec.get("cpu_time"),
                             max_rss=rec.get("max_rss")))
    if not rows:
        return pd.DataFrame(columns=["rule", "jobs", "wall_s_total", "wall_s_max",
                                     "cpu_s_total", "max_rss_mb"])
    frame = pd.DataFrame(rows)
    for col in ("s", "cpu_time", "max_rss"):
        frame[col] = pd.to_numeric(frame[col], errors="coerce")
    return frame.groupby("rule", sort=True).agg(
        jobs=("s", "size"), wall_s_total=("s", "sum"), wall_s_max=("s", "max"),
        cpu_s_total=("cpu_time", "sum"), max_rss_mb=("max_rss", "max")).reset_index()


def disk_usage(root) -> int:
    """Bytes of the regular files under ``root`` (symbolic links not followed)."""
    total = 0
    for base, _, names in os.walk(root):
        for name in names:
            path = os.path.join(base, name)
            if not os.path.islink(path):
                total += os.lstat(path).st_size
    return total


def python_packages() -> pd.DataFrame:
    """Every installed distribution of this Python, sorted by name."""
    found = {}
    for dist in importlib.metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            found[name.lower()] = (name, dist.version)
    return pd.DataFrame(sorted(found.values(), key=lambda nv: nv[0].lower()),
                        columns=["package", "version"])


def file_digest(path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _bytes(n: int) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000.0


def provenance_page(*, scene: str, config: dict, config_sha256: str, git_commit: str,
                    runs: pd.DataFrame, packages: pd.DataFrame, runtimes: pd.DataFrame,
                    disk_bytes: int, figures: pd.DataFrame, claims: pd.DataFrame,
                    python: str = sys.version.split()[0],
                    system: str = platform.platform()) -> str:
    """provenance.html. ``runs``: mu, seed, cycles, engine, engine_version,
    config_sha256 per run (a run whose hash differs from ``config_sha256`` is marked);
    ``figures``: figure, file, bytes, sha256."""
    runs = runs.copy()
    if "config_sha256" in runs:
        runs["same config"] = runs["config_sha256"] == config_sha256
    engines = sorted({f"{e} {v}" for e, v in zip(runs.get("engine", []),
                                                 runs.get("engine_version", []))})
    software = pd.DataFrame(
        [("engine", "; ".join(engines) or "unknown"), ("python", python),
         ("system", system), ("git commit", git_commit)], columns=["what", "version"])
    config_yaml = yaml.safe_dump(config, sort_keys=True, default_flow_style=False)
    return page(f"Provenance of scene {scene}", [
        ("Config", f"<p>sha256 of the validated config: <code>{html.escape(config_sha256)}"
                   f"</code></p>\n<pre>{html.escape(config_yaml)}</pre>"),
        ("Software", table(software)),
        ("Runs and seeds", table(runs)),
        ("Claims", claims_table(claims)),
        ("Figures", table(figures)),
        ("Runtimes per rule (Snakemake benchmark files)", table(runtimes)),
        ("Disk", f"<p>results/{html.escape(scene)}: {_bytes(disk_bytes)} "
                 f"({disk_bytes} bytes) when this page was written.</p>"),
        ("Python packages", table(packages)),
    ])


def run_provenance(traj_paths, summary: pd.DataFrame) -> pd.DataFrame:
    """mu, seed, cycles of summary.csv with each run's engine, engine_version and
    config_sha256 from its traj.nc attributes."""
    import xarray as xr
    rows = []
    for path in traj_paths:
        with xr.open_dataset(path) as traj:
            attrs = traj.attrs
            rows.append(dict(mu=float(attrs.get("mu")), seed=int(attrs.get("seed")),
                             engine=str(attrs.get("engine", "")),
                             engine_version=str(attrs.get("engine_version", "")),
                             config_sha256=str(attrs.get("config_sha256", ""))))
    files = pd.DataFrame(rows, columns=["mu", "seed", "engine", "engine_version",
                                        "config_sha256"])
    return summary[["mu", "seed", "cycles"]].merge(files, on=["mu", "seed"], how="outer")


def main(smk) -> None:
    from analysis.report.claims import evaluate_claims
    from scripting import script_log
    from analysis.store.atomic import atomic_path, write_csv

    scene = smk.config.get("scene", "")
    with script_log(smk.log[0], smk.input):
        summary = pd.read_csv(smk.input.summary)
        if smk.rule == "claims":
            claims = evaluate_claims(summary)
            write_csv(claims, smk.output.table)
            text = claims_page(scene, claims)
        else:
            results = Path(smk.input.summary).parent  # results/{scene}
            figures = pd.DataFrame(
                [(Path(p).stem, Path(p).name, os.path.getsize(p), file_digest(p))
                 for p in smk.input.figures], columns=["figure", "file", "bytes", "sha256"])
            text = provenance_page(
                scene=scene, config=smk.params.config, config_sha256=smk.params.config_sha256,
                git_commit=smk.params.git_commit,
                runs=run_provenance(smk.input.traj, summary), packages=python_packages(),
                runtimes=benchmark_table(sorted(results.glob("benchmarks/**/*.tsv"))),
                disk_bytes=disk_usage(results), figures=figures,
                claims=pd.read_csv(smk.input.claims))
        output = smk.output.html if smk.rule == "claims" else smk.output[0]
        with atomic_path(output) as tmp:
            tmp.write_text(text)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821 (defined by Snakemake's script directive)
