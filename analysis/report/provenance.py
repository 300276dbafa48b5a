"""The report's provenance page (provenance.html) and what it gathers:

- config: the validated config as YAML and its sha256 (the hash every run file
  carries in its ``config_sha256`` attribute; a run made with another config is
  flagged);
- software: the engine and its version string from every run's traj.nc attributes
  (taken from the engine's own log by the store step), Python and every installed
  distribution (importlib.metadata), the git commit;
- runs: mu, seed, cycles of summary.csv;
- runtimes: every benchmark file under the scene's benchmarks/ at the time the page
  is written (the rule runs after every figure, so every upstream job's file is
  there), summed per rule;
- disk: bytes of every file of the scene;
- the claims table and the figures (name, size, sha256);
- the machine: CPU model and count, and the Debian package versions of the engines,
  their embedded Python module and MPI (dpkg-query);
- checksums (XXH3-128, as ``xxhsum -c`` checks them) of every result file: the
  scene's tables, figures and each run's netCDF and summary.json files; the digest a
  writer recorded beside its file (``analysis.common.digests``) where there is one, so
  a paper-scale trajectory is not read again, else hashed now;
- the workflow profile used (profiles/default/config.yaml) and the rendered engine
  inputs: every one's checksum, and the text of the first run's preparation and first
  chunk.

Snakemake's own log (``.snakemake/log/``) keeps each invocation's command line; a
job cannot see it without re-running whenever the command line changes.
"""

import hashlib
import html
import importlib.metadata
import os
import platform
import subprocess
import sys
from pathlib import Path

import pandas as pd
import xarray as xr
import yaml

from analysis.report.pages import claims_table, page, table
from analysis.common import digests

BENCHMARK_COLUMNS = ["rule", "jobs", "wall_s_total", "wall_s_max", "cpu_s_total", "max_rss_mb"]
# The result files whose checksums the record lists, relative to the scene directory.
RESULT_FILES = ("*.csv", "report/*.csv", "figures/*", "runs/*/*/*.nc", "runs/*/*/*.json")
# Debian packages the runs rest on: the engines, LAMMPS's Python module (the contact
# sampler), MPI.
DEBIAN_PACKAGES = ("lammps", "python3-lammps", "liggghts", "openmpi-bin")
PROFILE = Path(__file__).resolve().parents[2] / "profiles" / "default" / "config.yaml"


def scene_provenance(*, scene: str, scene_dir, benchmark_dir, config: dict,
                     config_sha256: str, git_commit: str, summary: pd.DataFrame,
                     claims: pd.DataFrame, traj_paths, figure_paths) -> str:
    """provenance.html of the scene whose files are under ``scene_dir``: its runs'
    traj.nc files ``traj_paths``, its figures ``figure_paths``, the benchmark files
    under ``benchmark_dir`` and its disk use, as they are now."""
    figures = figure_files(figure_paths)
    inputs = sorted(Path(scene_dir).glob("runs/*/*/engine/*.in"))
    return provenance_page(
        scene=scene, scene_dir=str(scene_dir), config=config, config_sha256=config_sha256,
        git_commit=git_commit, runs=run_provenance(traj_paths, summary),
        packages=python_packages(),
        runtimes=benchmark_table(sorted(Path(benchmark_dir).glob("**/*.tsv"))),
        disk_bytes=disk_usage(scene_dir), figures=figures, claims=claims,
        machine=machine(), checksums=result_checksums(scene_dir),
        inputs=file_checksums(inputs, scene_dir), shown_inputs=first_inputs(inputs),
        profile=PROFILE.read_text() if PROFILE.exists() else "(no profile)")


def provenance_page(*, scene: str, scene_dir: str, config: dict, config_sha256: str, git_commit: str,
                    runs: pd.DataFrame, packages: pd.DataFrame, runtimes: pd.DataFrame,
                    disk_bytes: int, figures: pd.DataFrame, claims: pd.DataFrame,
                    machine: pd.DataFrame, checksums: pd.DataFrame, inputs: pd.DataFrame,
                    shown_inputs: dict, profile: str,
                    python: str = sys.version.split()[0],
                    system: str = platform.platform()) -> str:
    """provenance.html. ``runs``: mu, seed, cycles, engine, engine_version,
    config_sha256 per run (a run whose hash differs from ``config_sha256`` is marked);
    ``figures``: figure, file, bytes, sha256; ``machine``: what, value;
    ``checksums`` and ``inputs``: file, bytes, xxh128, source; ``shown_inputs``:
    {file: text} of the inputs shown in full; ``profile``: the profile's text."""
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
        ("Disk", f"<p>{html.escape(scene_dir)}: {_bytes(disk_bytes)} "
                 f"({disk_bytes} bytes) when this page was written.</p>"),
        ("Machine", table(machine)),
        ("Checksums of the results (XXH3-128; recorded: by the writer, beside the file)",
         table(checksums)),
        ("Workflow profile", f"<pre>{html.escape(profile)}</pre>"),
        ("Rendered engine inputs", table(inputs) + "".join(
            f"<details><summary>{html.escape(name)}</summary><pre>{html.escape(text)}"
            "</pre></details>" for name, text in shown_inputs.items())),
        ("Python packages", table(packages)),
    ])


def machine() -> pd.DataFrame:
    """The CPU model and count, and the Debian package versions of
    ``DEBIAN_PACKAGES`` ("not installed" for a missing one)."""
    rows = [("CPU", cpu_model()), ("CPUs", str(os.cpu_count()))]
    rows += [(f"Debian {name}", debian_version(name)) for name in DEBIAN_PACKAGES]
    return pd.DataFrame(rows, columns=["what", "value"])


def cpu_model(cpuinfo="/proc/cpuinfo") -> str:
    """The ``model name`` of /proc/cpuinfo, else what platform knows."""
    try:
        for line in Path(cpuinfo).read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def debian_version(package: str) -> str:
    """The installed version of a Debian package, or "not installed"."""
    try:
        proc = subprocess.run(["dpkg-query", "-W", "-f", "${Version}", package],
                              capture_output=True, text=True)
    except FileNotFoundError:  # not a Debian system
        return "unknown (no dpkg-query)"
    return proc.stdout.strip() if proc.returncode == 0 and proc.stdout.strip() \
        else "not installed"


def result_checksums(scene_dir) -> pd.DataFrame:
    """Checksums of the scene's result files (``RESULT_FILES``)."""
    root = Path(scene_dir)
    paths = sorted({p for pattern in RESULT_FILES for p in root.glob(pattern) if p.is_file()})
    return file_checksums(paths, root)


def file_checksums(paths, root) -> pd.DataFrame:
    """file (relative to ``root``), bytes, xxh128 and its source of each path: the
    digest recorded beside the file when there is one, else computed now."""
    rows = []
    for path in map(Path, paths):
        value, source = digests.recorded(path), "recorded"
        if value is None:
            value, source = digests.digest(path), "computed"
        rows.append((str(path.relative_to(root)), path.stat().st_size, value, source))
    return pd.DataFrame(rows, columns=["file", "bytes", "xxh128", "source"])


def first_inputs(inputs) -> dict:
    """{relative name: text} of the first run's preparation and first chunk input."""
    inputs = [Path(p) for p in inputs]
    if not inputs:
        return {}
    engine = inputs[0].parent
    shown = [p for p in (engine / "prepare.in", engine / "chunk0000.in") if p.exists()]
    return {f"{engine.parent.parent.name}/{engine.parent.name}/{p.name}": p.read_text()
            for p in shown}


def run_provenance(traj_paths, summary: pd.DataFrame) -> pd.DataFrame:
    """mu, seed, cycles of summary.csv with each run's engine, engine_version and
    config_sha256 from its traj.nc attributes."""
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


def figure_files(paths) -> pd.DataFrame:
    """figure (the file's stem), file, bytes, sha256 of each figure file."""
    return pd.DataFrame(
        [(Path(p).stem, Path(p).name, os.path.getsize(p), file_digest(p)) for p in paths],
        columns=["figure", "file", "bytes", "sha256"])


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
        return pd.DataFrame(columns=BENCHMARK_COLUMNS)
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
    """sha256 of the file's bytes (what the page shows; the stored files' own digests
    are XXH3, ``analysis.common.digests``)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _bytes(n: int) -> str:
    """A size for reading: B, then kB, MB, GB, TB with one decimal."""
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000.0
