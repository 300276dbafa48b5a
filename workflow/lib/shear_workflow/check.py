"""Check config files as the workflow reads them, before Snakemake does.

    .venv/bin/shear-check configs/my-sweep.yaml [more.yaml ...]
    .venv/bin/shear-check --engines

Snakemake reads a config file itself before the workflow sees it, and for a YAML
syntax error (a tab, an unclosed bracket) says only "Config file is not valid JSON or
YAML"; a `--config` key with a dot (`sweep.cycles=20`) ends in its traceback. This
reads each file strictly (the file and line of a syntax error, a key given twice, an
alias) and validates it as a run would (the key of a bad value), then says what it
plans: the scene, the engine and the runs. Exit status 0 if every file passes, 2 if
one does not.

``--engines`` checks the engine executables instead, as a run does before its first job
(Debian's ``lmp`` and ``liggghts``, or what SHEAR_LAMMPS / SHEAR_LIGGGHTS name): LAMMPS,
the default engine, must pass (exit 2 if not); a missing LIGGGHTS is a note, since only
scenes with ``engine: liggghts`` need it.
"""

import argparse
import shutil
import sys

from analysis.simulate import ENGINES, EngineError, adapter
from shear_workflow import configuration

REQUIRED_ENGINE = "lammps"  # the default scene's


def describe(cfg: dict) -> str:
    runs = configuration.expand_runs(cfg)
    mus = sorted({run.mu for run in runs})
    span = f"mu {mus[0]:g}" if len(mus) == 1 else f"mu {mus[0]:g} to {mus[-1]:g}"
    count = "1 run" if len(runs) == 1 else f"{len(runs)} runs"
    return (f"scene {cfg['scene']} on {cfg['engine']}: {count}, {span}, "
            f"{max(r.cycles for r in runs)} cycles at most")


def check_engines() -> int:
    """Print what each engine's installation check says; 2 if LAMMPS fails."""
    status = 0
    for engine in ENGINES:
        module = adapter(engine)
        try:
            warnings = module.check_installation()
        except EngineError as err:
            required = engine == REQUIRED_ENGINE
            print(f"{engine}: {'error' if required else 'note'}: {err}"
                  + ("" if required else f" (only scenes with engine: {engine} need it)"))
            status = 2 if required else status
            continue
        print(f"{engine}: {shutil.which(module.BINARY)} passes")
        for message in warnings:
            print(f"{engine}: warning: {message}")
    return status


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="*", help="config files (YAML)")
    parser.add_argument("--engines", action="store_true",
                        help="check the engine executables instead")
    args = parser.parse_args(argv)
    if args.engines:
        return check_engines()
    if not args.configs:
        parser.error("name config files to check, or --engines")
    status = 0
    for path in args.configs:
        try:
            cfg, warnings = configuration.load(path)
        except configuration.ConfigError as err:
            print(err, file=sys.stderr)
            status = 2
            continue
        print(f"{path}: {describe(cfg)}")
        for message in warnings:
            print(f"{path}: warning: {message}")
    return status


if __name__ == "__main__":
    sys.exit(main())
