#!/usr/bin/env bash
# Idempotent set-up: the engines from Debian (as root on Debian 12), a pinned .venv.
# Everything the workflow and the tests need is installed here and nowhere else.
# Usage: bash workflow/setup.sh [--tests | --user]
#   --tests  also what the tests alone need
#   --user   no root and no apt: the .venv only, then a check of the engines the site
#            provides (on PATH as lmp / liggghts, or named by SHEAR_LAMMPS /
#            SHEAR_LIGGGHTS), e.g. on a cluster's login node with its LAMMPS module loaded
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-}
case "$mode" in
  ""|--tests|--user) ;;
  *) echo "setup: unknown option $mode (the options are --tests and --user)" >&2; exit 2 ;;
esac

# python3-lammps and python3-numpy: LAMMPS's embedded Python runs the force-time
# contact sampler (templates/lammps/contact_sampler.py.j2).
apt_packages=(lammps python3-lammps python3-numpy liggghts openmpi-bin python3-venv)
# --tests: also what the tests alone need, Debian's Chromium and its driver (the report
# opened in a real browser, tests/report/test_browser.py).
[ "$mode" = --tests ] && apt_packages+=(chromium chromium-driver)
missing=()
if [ "$mode" != --user ]; then
  for pkg in "${apt_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" != 0 ]; then
    echo "setup: missing Debian packages: ${missing[*]}; installing them needs root." >&2
    echo "setup: without root, run: bash workflow/setup.sh --user (the .venv only, and a" \
         "check of the site's LAMMPS, on PATH or named by SHEAR_LAMMPS)" >&2
    exit 1
  fi
  echo "setup: installing Debian packages: ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if ! python3 -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
  echo "setup: the workflow needs Python >= 3.11; python3 is $(python3 -V 2>&1) (a cluster:" \
       "load a newer Python module first)" >&2
  exit 1
fi
if ! python3 -c 'import ensurepip, venv' 2>/dev/null; then
  echo "setup: this python3 ($(command -v python3)) cannot make a venv (Debian: python3-venv)" >&2
  exit 1
fi

# The venv is rebuilt only when requirements.txt changed since it was last installed.
stamp=.venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing the Python environment into .venv" >&2
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r requirements.txt
  echo "$want" > "$stamp"
fi

# The project's own packages (analysis, shear_workflow; pyproject.toml), installed
# editable so that scripts, tests and benchmarks run this clone's code, and again
# whenever pyproject.toml changed or the clone moved. An older set-up's .pth goes.
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
rm -f "$site/shear_cell_workflow.pth"
project_stamp=.venv/.project.sha256
project=$( (sha256sum pyproject.toml; echo "$PWD") | sha256sum | cut -d' ' -f1)
if [ "$(cat "$project_stamp" 2>/dev/null)" != "$project" ]; then
  if ! .venv/bin/pip install -q --no-deps -e . > .venv/project-install.log 2>&1; then
    cat .venv/project-install.log >&2
    exit 1
  fi
  .venv/bin/python -c 'import analysis, shear_workflow' && echo "$project" > "$project_stamp"
fi

# --user: the engines are the site's, so say now whether they can run the templates.
if [ "$mode" = --user ]; then
  .venv/bin/shear-check --engines
fi
