"""Run the workflow and make its report, in one command.

    .venv/bin/shear-run --cores 2 [--configfile configs/relaxation.yaml] [snakemake options]

Snakemake makes a report in a second call that names the scene's folder
(``snakemake --report results/<scene>/report.html``, with the same ``--configfile``):
the scene typed twice, and a mismatch ends in "marked for report but does not exist".
This runs Snakemake with the options given and, after a run that succeeded, the report
of the scene those options select, in the same process (``--report-after-run``). A dry
run, or a call that asks for a report or a summary itself, is passed on unchanged.
"""

import argparse
import os
import sys
from pathlib import Path

from shear_workflow import configuration, layout

# Snakemake calls that make no run for a report to follow.
NO_RUN = ("dry_run", "report", "summary", "detailed_summary", "list_rules", "lint",
          "unlock", "dag", "rulegraph")


def scene_of(configfiles: list[str], overrides: list[str], default_config: str) -> str:
    """The scene Snakemake will run: ``--config scene=...`` if given, else the last
    config file that names one (``--configfile`` replaces config.yaml). ConfigError
    if none does (the workflow would refuse it too: the key is required)."""
    for item in reversed(overrides):
        key, _, value = item.partition("=")
        if key == "scene" and value:
            return value
    for path in reversed(configfiles or [default_config]):
        raw = configuration.read_yaml(path) or {}
        if "scene" in raw:
            return str(raw["scene"])
    raise configuration.ConfigError(
        f"scene: no config file names the scene ({', '.join(configfiles or [default_config])}); "
        "add 'scene: <name>' to it or give --config scene=<name>")


def _parser() -> argparse.ArgumentParser:
    """Only the options that choose the scene or make no run; the rest pass through."""
    parser = argparse.ArgumentParser(add_help=False, allow_abbrev=False)
    parser.add_argument("--configfile", "--configfiles", nargs="+", default=[])
    parser.add_argument("--config", "-C", nargs="+", action="extend", default=[])
    parser.add_argument("--dry-run", "--dryrun", "-n", action="store_true")
    for name in NO_RUN[1:]:
        parser.add_argument(f"--{name.replace('_', '-')}", nargs="?", const=True)
    return parser


def snakemake_argv(argv: list[str], default_config: str = "config.yaml") -> list[str]:
    """The Snakemake arguments for ``argv``: with the scene's report after the run."""
    known, _ = _parser().parse_known_args(argv)
    if any(getattr(known, name) for name in NO_RUN):
        return list(argv)
    scene = scene_of(known.configfile, known.config, default_config)
    return [*argv, "--report", layout.scene_file("report.html", scene), "--report-after-run"]


def main(argv=None) -> int:
    """Replace this process by Snakemake; 2 if the options name no scene."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        args = snakemake_argv(argv)
    except configuration.ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    snakemake = Path(sys.executable).with_name("snakemake")
    os.execv(snakemake, [str(snakemake), *args])  # does not return


if __name__ == "__main__":
    sys.exit(main())
